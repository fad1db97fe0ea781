#pragma once
// dds_bridge: the vehicle's topics to and from companion computers over DDS (Fast DDS 2.9),
// ROS 2-compatible (rt/ names, -typeros2 type names, plain CDR, RIHS01 type hashes).
//
// Runs on its own work queue (wq:dds_bridge, low priority), woken by every publication of a topic
// it sends (at most at the topic's rate limit) and every sample a companion sends, plus a tick at
// DDS_RATE_HZ: it copies the uORB topics of ROMFS/dds/dds_topics.yaml to their DataWriters
// (queued topics such as thickness_measurement sample by sample; a rate-limited one keeps its
// newest sample until its slot) and publishes what companions sent. Fast DDS delivers inbound
// samples on its own threads; they only land in a bounded queue per topic, stamped with their
// arrival time, and are checked, converted to vehicle time and published here
// (lib/dds/InboundChecks.hpp), so the bus sees them from the bridge's thread and, in lockstep,
// in a deterministic order. Writers never block (lib/dds/DdsParticipant.hpp), so a
// stalled or vanished companion costs dropped samples, never a late control loop.
//
// Time sync: a companion sends timesync_request (msg/Timesync.msg); the bridge answers on
// timesync_reply and estimates the offset itself from the companion's next request, publishes
// timesync_status, and uses the offset to convert inbound timestamps.
//
// `dds_bridge status` prints the participant, every topic (samples, matched peers, refusals by
// reason), the time sync and the longest write(); dds_bridge_status carries the same at 1 Hz.

#include <array>
#include <atomic>
#include <deque>
#include <memory>
#include <mutex>
#include <ostream>
#include <string>
#include <vector>

#include "dds/DdsParticipant.hpp"
#include "dds/InboundChecks.hpp"
#include "dds/TimeSync.hpp"
#include "dds/TopicTable.hpp"
#include "parameters/param.hpp"
#include "platform/module.hpp"
#include "uorb/DeviceNode.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/SubscriptionCallback.hpp"
#include "uorb/topics/dds_bridge_status.hpp"
#include "uorb/topics/timesync.hpp"
#include "uorb/topics/timesync_status.hpp"

namespace omnindt {

inline constexpr platform::wq_config_t kDdsBridgeQueue{"wq:dds_bridge", 30};

struct DdsBridgeOptions {
  int domain_id{-1};          // -1: DDS_DOM_ID
  std::string ns;             // with ns_set: overrides DDS_NS_IDX
  bool ns_set{false};
  std::string topics_file;    // empty: ROMFS/dds/dds_topics.yaml
  std::string xml_file;       // empty: DDS_NET_PROF decides
  std::string xml_profile{"omnindt_network"};
};

class DdsBridge final : public platform::ModuleBase, public platform::ScheduledWorkItem, public ModuleParams {
 public:
  DdsBridge();
  ~DdsBridge() override;

  static std::unique_ptr<DdsBridge> create(platform::Shell &shell, const platform::Args &args, std::string &error);
  omnindt::Status init(const DdsBridgeOptions &options);
  platform::WorkItem *work_item() override { return this; }
  void print_status(std::ostream &out) const override;
  int custom_command(platform::Shell &shell, const platform::Args &args) override;

  const std::string &ns() const { return ns_; }
  int domain_id() const { return domain_id_; }
  uint64_t rejected(dds::Reject r) const { return rejects_[static_cast<size_t>(r)].load(); }
  uint64_t accepted() const { return accepted_.load(); }
  // The codec a publication writes with (fill values resolved), nullptr if not bridged.
  const dds::CdrCodec *outbound_codec(const std::string &wire_name) const;

 private:
  // Wakes the bridge when a topic it sends is published (at most once per `min_interval`).
  class WakeOnPublish final : public uORB::SubscriptionCallback {
   public:
    WakeOnPublish(platform::WorkItem *item, const orb_metadata *meta, hrt_abstime min_interval, uint8_t instance)
        : SubscriptionCallback(meta, min_interval, instance), item_(item) {}
    void call() override {
      if (interval_elapsed()) item_->ScheduleNow();
    }

   private:
    platform::WorkItem *item_;
  };
  struct Outbound {
    dds::TopicEntry entry;
    std::unique_ptr<WakeOnPublish> sub;
    std::unique_ptr<dds::DdsWriter> writer;
    std::vector<uint64_t> buffer;
    bool pending{false};          // buffer holds a sample its rate limit has not let out yet
    dds::RateLimiter limiter;     // the topic's rate limit, in sample time
    hrt_abstime interval{0};      // 1 / rate limit (0: every sample)
  };
  struct InboundSample {
    hrt_abstime arrival;
    dds::SampleMeta meta;
    std::vector<uint64_t> data;
  };
  struct Inbound {
    dds::TopicEntry entry;
    std::unique_ptr<dds::DdsReader> reader;
    uORB::DeviceNode *node{nullptr};  // where accepted samples are published (none for timesync)
    dds::RateLimiter limiter;
    std::mutex mutex;
    std::deque<InboundSample> queue;  // filled on Fast DDS threads, drained in Run()
    std::atomic<uint32_t> overflow{0};  // samples dropped because the queue was full
    bool closed{false};                 // (under mutex) the bridge is stopping: take nothing more
    std::atomic<uint64_t> accepted{0};
    std::atomic<uint64_t> rejected{0};
    std::array<std::atomic<uint32_t>, static_cast<size_t>(dds::Reject::Count)> rejects{};
  };
  static constexpr size_t kInboundQueue = 32;

  void Run() override;
  void updateParams() override;
  void drain(Inbound &in, hrt_abstime now);
  void reject(Inbound &in, dds::Reject r);
  void answer_timesync(const timesync_s &request, hrt_abstime arrival, hrt_abstime now);
  void send(Outbound &out, hrt_abstime now);
  void publish_status(hrt_abstime now);
  dds::InboundClock clock_at(hrt_abstime arrival) const;

  std::string ns_;
  int domain_id_{0};
  std::string profile_;  // "loopback" or the XML file and profile
  // Destruction order matters: endpoints before the participant (members are destroyed last first).
  std::unique_ptr<dds::DdsParticipant> participant_;
  std::vector<std::unique_ptr<Outbound>> outbound_;
  std::vector<std::unique_ptr<Inbound>> inbound_;
  Outbound *timesync_reply_{nullptr};

  dds::InboundChecker checker_;
  dds::TimeSyncEstimator timesync_;
  uint32_t timesync_client_{0};
  timesync_s last_reply_{};
  bool have_reply_{false};
  timesync_status_s timesync_status_{};

  std::atomic<uint64_t> accepted_{0};
  std::atomic<uint64_t> rejected_total_{0};
  std::array<std::atomic<uint64_t>, static_cast<size_t>(dds::Reject::Count)> rejects_{};
  hrt_abstime last_status_{0};
  bool status_sent_{false};
  std::atomic<bool> ready_{false};
  mutable std::mutex snapshot_mutex_;
  dds_bridge_status_s snapshot_{};  // the last status, for `dds_bridge status` on the shell's thread
  int snapshot_samples_{0};  // init() complete: the tables are not changed any more
  uORB::DeviceNode *status_node_{nullptr};
  uORB::DeviceNode *timesync_status_node_{nullptr};

  ParamInt<params::DDS_DOM_ID> param_domain_{this};
  ParamInt<params::DDS_NS_IDX> param_ns_idx_{this};
  ParamInt<params::DDS_SYS_ID> param_sys_id_{this};
  ParamBool<params::DDS_NET_PROF> param_net_prof_{this};
  ParamFloat<params::DDS_IN_STALE> param_stale_{this};
  ParamFloat<params::DDS_IN_FUTURE> param_future_{this};
  ParamFloat<params::DDS_SP_POS_MAX> param_pos_max_{this};
  ParamFloat<params::DDS_SP_VEL_MAX> param_vel_max_{this};
  ParamFloat<params::DDS_SP_ACC_MAX> param_acc_max_{this};
  ParamInt<params::DDS_RATE_HZ> param_rate_{this};
  uORB::SubscriptionInterval parameter_update_sub_;
};

}  // namespace omnindt
