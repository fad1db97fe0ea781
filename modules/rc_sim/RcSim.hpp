#pragma once
// rc_sim: the scripted pilot. Plays a scenario (RcScenario.hpp) and publishes
// manual_control_setpoint at 50 Hz (nothing during an rc_loss event, like a receiver that lost
// its link); takeoff/land events go out as vehicle_command (the pilot's ground station).
// Without a scenario it is an idle RC: sticks centred, disarm, position mode, kill off.

#include <ostream>
#include <string>

#include "platform/module.hpp"
#include "util/Expected.hpp"
#include "rc_sim/RcScenario.hpp"
#include "uorb/Publication.hpp"
#include "uorb/topics/manual_control_setpoint.hpp"
#include "uorb/topics/vehicle_command.hpp"

namespace omnindt {

class RcSim final : public platform::ModuleBase, public platform::ScheduledWorkItem {
 public:
  RcSim();
  ~RcSim() override;

  static std::unique_ptr<RcSim> create(platform::Shell &shell, const platform::Args &args, std::string &error);
  // Loads a scenario file (a path, or a name under ROMFS/scenarios/) and plays it from now.
  Status play(const std::string &file);
  // Plays scenario text from now (tests).
  Status playText(const std::string &text, const std::string &name);
  void start();
  platform::WorkItem *work_item() override { return this; }
  void print_status(std::ostream &out) const override;
  int custom_command(platform::Shell &shell, const platform::Args &args) override;

  const rc_sim::RcState &state() const { return state_; }
  uint32_t published() const { return published_; }

 private:
  void Run() override;

  rc_sim::ScenarioPlayer player_;
  rc_sim::RcState state_{};
  bool playing_{false};
  uint32_t published_{0};
  std::vector<rc_sim::CommandRequest> commands_;
  uORB::Publication<manual_control_setpoint_s> manual_pub_{ORB_ID(manual_control_setpoint)};
  uORB::Publication<vehicle_command_s> command_pub_{ORB_ID(vehicle_command)};
};

}  // namespace omnindt
