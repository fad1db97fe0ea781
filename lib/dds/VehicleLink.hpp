#pragma once
// The companion side of one vehicle's bridge (ndt_monitor, the test companion, the benchmark):
// its topics under the vehicle's namespace, the time-sync client, and commands stamped with the
// companion's clock once the sync has converged. Built on DdsParticipant, so no Fast DDS header
// here either. The companion clock is CLOCK_MONOTONIC in microseconds.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <vector>

#include "dds/DdsParticipant.hpp"
#include "dds/TimeSync.hpp"
#include "uorb/topics/timesync.hpp"
#include "uorb/topics/vehicle_command.hpp"

namespace omnindt::dds {

uint64_t companion_clock_us();

class VehicleLink {
 public:
  VehicleLink(DdsParticipant &participant, std::string ns);
  // Readers first: their callbacks (Fast DDS threads) use the members below.
  ~VehicleLink() { readers_.clear(); }

  const std::string &ns() const { return ns_; }
  // "rt/<ns>/fmu/out/<name>" and "rt/<ns>/fmu/in/<name>".
  std::string out_topic(const std::string &name) const;
  std::string in_topic(const std::string &name) const;

  // Subscribes to a vehicle topic, decoded into the uORB struct of `uorb_message` (wire type
  // `wire_type`, e.g. "px4_msgs/msg/VehicleStatus"). Callbacks run on Fast DDS threads.
  Expected<bool> subscribe(const std::string &name, const char *uorb_message, const char *wire_type, const QosSpec &qos,
                           std::function<void(const void *sample)> callback, const MappingOptions &mapping = {});
  // A writer to a vehicle's inbound topic.
  Expected<DdsWriter *> publisher(const std::string &name, const char *uorb_message, const char *wire_type,
                                  const QosSpec &qos = QosSpec{true, false, 8});

  // Subscriptions that have matched at least one of the vehicle's writers.
  int matched_subscriptions() const;

  // Time sync: sends one request (call it at a few Hz); replies update the estimate.
  Expected<bool> start_timesync();
  void send_timesync_request();
  // Both ends have a converged offset: stamped samples will be accepted.
  bool synced() const;
  int64_t offset_us() const;  // companion minus vehicle
  // Vehicle time (us since its boot) to companion time, with the current offset.
  int64_t to_companion(uint64_t vehicle_us) const;

  // Sends a vehicle command stamped with the companion clock (0 before the sync converged).
  bool send_command(vehicle_command_s cmd);

 private:
  void on_reply(const timesync_s &reply);

  DdsParticipant &participant_;
  std::string ns_;
  std::vector<std::unique_ptr<CdrCodec>> codecs_;
  std::vector<std::unique_ptr<DdsReader>> readers_;
  std::vector<std::unique_ptr<DdsWriter>> writers_;
  DdsWriter *timesync_writer_{nullptr};
  DdsWriter *command_writer_{nullptr};
  mutable std::mutex mutex_;
  TimeSyncEstimator estimator_;
  uint32_t client_id_;
  uint32_t seq_{0};
  uint32_t last_reply_seq_{0};
  uint64_t last_reply_receive_{0};
};

}  // namespace omnindt::dds
