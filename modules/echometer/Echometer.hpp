#pragma once
// echometer: the ultrasonic thickness gauge driver. Every ECHO_POLL_MS it drains the gauge's
// serial port without blocking (lib/echometer SerialPort), feeds the bytes to the protocol parser
// (lib/echometer, `-p cygnus`) and publishes one thickness_sample per packet, scaled from the
// gauge's reference velocity to ECHO_VEL. A missing, failing or vanished device is reported once
// per change (OMNI_WARN) and reopened every ECHO_RETRY_MS; nothing it reads can stop it.
// In SITL the device is gauge_sim's pseudo-terminal, so the same parser runs as on the vehicle.
// Limits: timestamp_sample is the time of the read that completed a packet (up to ECHO_POLL_MS
// late, plus the line time: 29 ms for 7 bytes at 2400 baud); inch readings are published as not
// valid (thickness NaN) because the thickness_sample contract is millimetres.

#include <array>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "echometer/GaugeProtocol.hpp"
#include "echometer/SerialPort.hpp"
#include "parameters/param.hpp"
#include "platform/module.hpp"
#include "uorb/Publication.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/topics/parameter_update.hpp"
#include "uorb/topics/thickness_sample.hpp"

namespace omnindt {

using namespace time_literals;

class Echometer final : public platform::ModuleBase, public platform::ScheduledWorkItem, public ModuleParams {
 public:
  struct Options {
    std::string device;
    int baud_override{0};  // -b; 0: ECHO_BAUD
    std::string protocol{"cygnus"};
  };

  Echometer(Options options, std::unique_ptr<echometer::GaugeParser> parser);
  ~Echometer() override;
  static std::unique_ptr<Echometer> create(platform::Shell &shell, const platform::Args &args, std::string &error);
  platform::WorkItem *work_item() override { return this; }
  void print_status(std::ostream &out) const override;

  const echometer::ParserCounters &counters() const { return parser_->counters(); }
  bool isOpen() const { return port_.has_value(); }
  uint64_t deviceErrors() const { return device_errors_; }

 private:
  void Run() override;
  void updateParams() override;
  int baud() const { return options_.baud_override > 0 ? options_.baud_override : param_baud_.get(); }
  void tryOpen(hrt_abstime now);
  void lost(const std::string &why, hrt_abstime now);
  void publish(const echometer::GaugePacket &p);

  Options options_;
  std::unique_ptr<echometer::GaugeParser> parser_;
  std::optional<echometer::SerialPort> port_;
  hrt_abstime next_open_{0};
  std::string last_problem_;     // the last device problem reported (reported again only when it changes)
  uint64_t device_errors_{0};    // failed opens, hang-ups, read errors
  uint64_t opens_{0};
  int poll_ms_{0};
  std::array<uint8_t, 512> buffer_{};
  std::vector<echometer::GaugePacket> packets_;
  thickness_sample_s last_{};
  bool have_last_{false};
  hrt_abstime last_valid_{0};

  uORB::SubscriptionInterval parameter_update_sub_{ORB_ID(parameter_update), 100_ms};
  uORB::Publication<thickness_sample_s> sample_pub_{ORB_ID(thickness_sample)};

  ParamFloat<params::ECHO_VEL> param_vel_{this};
  ParamInt<params::ECHO_BAUD> param_baud_{this};
  ParamInt<params::ECHO_POLL_MS> param_poll_{this};
  ParamInt<params::ECHO_RETRY_MS> param_retry_{this};
  ParamInt<params::ECHO_GAP_MS> param_gap_{this};
};

}  // namespace omnindt
