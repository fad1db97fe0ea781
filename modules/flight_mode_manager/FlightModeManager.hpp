#pragma once
// flight_mode_manager: vehicle_status + commander_status + vehicle_local_position +
// manual_control_setpoint + offboard_trajectory_setpoint -> trajectory_setpoint (position,
// velocity and acceleration of a jerk-limited trajectory), at 50 Hz while armed (nothing while
// disarmed or killed). The setpoint law is lib/commander's SetpointGenerator; this module
// gathers inputs and owns the FMM_* parameters.

#include <ostream>
#include <string>

#include "commander/SetpointGenerator.hpp"
#include "parameters/param.hpp"
#include "platform/module.hpp"
#include "uorb/Publication.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/topics/commander_status.hpp"
#include "uorb/topics/manual_control_setpoint.hpp"
#include "uorb/topics/offboard_trajectory_setpoint.hpp"
#include "uorb/topics/parameter_update.hpp"
#include "uorb/topics/trajectory_setpoint.hpp"
#include "uorb/topics/vehicle_local_position.hpp"
#include "uorb/topics/vehicle_status.hpp"

namespace omnindt {

using namespace time_literals;

class FlightModeManager final : public platform::ModuleBase, public platform::ScheduledWorkItem, public ModuleParams {
 public:
  FlightModeManager();
  ~FlightModeManager() override;

  static std::unique_ptr<FlightModeManager> create(platform::Shell &shell, const platform::Args &args,
                                                   std::string &error);
  void start();
  platform::WorkItem *work_item() override { return this; }
  void print_status(std::ostream &out) const override;

 private:
  void Run() override;
  void updateParams() override;

  commander::SetpointGenerator generator_;
  commander::GeneratorInput input_{};
  commander::Setpoint last_sp_{commander::emptySetpoint()};
  hrt_abstime last_run_{0};
  hrt_abstime manual_received_{0};
  bool active_{false};
  uint32_t published_{0};

  uORB::Subscription status_sub_{ORB_ID(vehicle_status)};
  uORB::Subscription commander_status_sub_{ORB_ID(commander_status)};
  uORB::Subscription local_pos_sub_{ORB_ID(vehicle_local_position)};
  uORB::Subscription manual_sub_{ORB_ID(manual_control_setpoint)};
  uORB::Subscription offboard_sub_{ORB_ID(offboard_trajectory_setpoint)};
  uORB::SubscriptionInterval parameter_update_sub_{ORB_ID(parameter_update), 100_ms};
  uORB::Publication<trajectory_setpoint_s> setpoint_pub_{ORB_ID(trajectory_setpoint)};
  vehicle_status_s status_{};
  manual_control_setpoint_s manual_{};

  ParamFloat<params::FMM_HOLD_DZ> param_deadband_{this};
  ParamFloat<params::FMM_VEL_XY> param_vel_xy_{this};
  ParamFloat<params::FMM_VEL_UP> param_vel_up_{this};
  ParamFloat<params::FMM_VEL_DN> param_vel_dn_{this};
  ParamFloat<params::FMM_YAWRATE> param_yawrate_{this};
  ParamFloat<params::FMM_REF_XY> param_ref_xy_{this};
  ParamFloat<params::FMM_REF_Z> param_ref_z_{this};
  ParamFloat<params::FMM_JERK_MAX> param_jerk_max_{this};
  ParamFloat<params::FMM_JERK_AUTO> param_jerk_auto_{this};
  ParamFloat<params::FMM_ACC_HOR> param_acc_hor_{this};
  ParamFloat<params::FMM_ACC_UP> param_acc_up_{this};
  ParamFloat<params::FMM_ACC_DOWN> param_acc_down_{this};
  ParamFloat<params::FMM_TKO_SPD> param_tko_spd_{this};
  ParamFloat<params::FMM_LAND_SPD> param_land_spd_{this};
  ParamFloat<params::FMM_DESC_SPD> param_desc_spd_{this};
};

}  // namespace omnindt
