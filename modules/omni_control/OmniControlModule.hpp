#pragma once
// omni_control: the flight controller of the fully actuated vehicle. On every new estimate
// (vehicle_odometry; the rate loop reads the filtered vehicle_angular_velocity published with
// it) runs the lib/control cascade and publishes vehicle_thrust_setpoint and
// vehicle_torque_setpoint, with mass, inertia and normalisation from the vehicle description.
// Setpoints: trajectory_setpoint (position/velocity/acceleration, NaN = unused, yaw), an
// optional vehicle_attitude_setpoint (e.g. a pitch to face a slanted wall; level otherwise),
// and external_wrench_feedforward (the arm's reaction, the balancer's residual torque).

#include <memory>
#include <ostream>
#include <string>

#include "control/OmniControl.hpp"
#include "control/SetpointHandler.hpp"
#include "parameters/param.hpp"
#include "platform/module.hpp"
#include "util/Expected.hpp"
#include "uorb/Publication.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/SubscriptionCallback.hpp"
#include "uorb/SubscriptionMultiArray.hpp"
#include "uorb/topics/arm_contact_offset.hpp"
#include "uorb/topics/external_wrench_feedforward.hpp"
#include "uorb/topics/parameter_update.hpp"
#include "uorb/topics/tilt_allocator_status.hpp"
#include "uorb/topics/trajectory_setpoint.hpp"
#include "uorb/topics/vehicle_attitude_setpoint.hpp"
#include "uorb/topics/vehicle_control_mode.hpp"
#include "uorb/topics/vehicle_odometry.hpp"
#include "uorb/topics/vehicle_rates_setpoint.hpp"
#include "uorb/topics/vehicle_thrust_setpoint.hpp"
#include "uorb/topics/vehicle_angular_velocity.hpp"
#include "uorb/topics/vehicle_torque_setpoint.hpp"
#include "vehicle/VehicleDescriptionParams.hpp"

namespace omnindt {

using namespace time_literals;

class OmniControlModule final : public platform::ModuleBase, public platform::ScheduledWorkItem, public ModuleParams {
 public:
  OmniControlModule();
  ~OmniControlModule() override;
  static std::unique_ptr<OmniControlModule> create(platform::Shell &shell, const platform::Args &args, std::string &error);
  Status init();
  platform::WorkItem *work_item() override { return this; }
  void print_status(std::ostream &out) const override;

 private:
  void Run() override;
  void updateParams() override;
  void publish(const control::Output &out, hrt_abstime sample);

  control::OmniController controller_;
  control::SetpointHandler setpoints_;
  control::Output last_out_{};
  bool armed_{false};
  bool have_mode_{false};
  uint32_t refused_by_cascade_{0};
  uint32_t ff_limited_reported_{0};
  hrt_abstime ff_limited_warned_{0};

  uORB::SubscriptionCallbackWorkItem odometry_sub_{this, ORB_ID(vehicle_odometry)};
  uORB::Subscription angular_velocity_sub_{ORB_ID(vehicle_angular_velocity)};
  uORB::Subscription trajectory_sub_{ORB_ID(trajectory_setpoint)};
  uORB::Subscription attitude_sp_sub_{ORB_ID(vehicle_attitude_setpoint)};
  uORB::Subscription allocator_sub_{ORB_ID(tilt_allocator_status)};
  uORB::Subscription control_mode_sub_{ORB_ID(vehicle_control_mode)};
  // Every feed-forward source (the arm, the battery balancer, ...), one instance each.
  static constexpr uint8_t kWrenchSources = uORB::ORB_MULTI_MAX_INSTANCES;
  uORB::SubscriptionMultiArray<external_wrench_feedforward_s, kWrenchSources> wrench_ff_sub_{
      ORB_ID(external_wrench_feedforward)};
  uORB::SubscriptionInterval parameter_update_sub_{ORB_ID(parameter_update), 100_ms};
  uORB::Publication<vehicle_thrust_setpoint_s> thrust_pub_{ORB_ID(vehicle_thrust_setpoint)};
  uORB::Publication<vehicle_torque_setpoint_s> torque_pub_{ORB_ID(vehicle_torque_setpoint)};
  uORB::Publication<vehicle_rates_setpoint_s> rates_pub_{ORB_ID(vehicle_rates_setpoint)};
  trajectory_setpoint_s trajectory_{};
  vehicle_angular_velocity_s angular_velocity_{};
  allocation::WrenchScale scale_{};
  std::string config_error_;
  vehicle_attitude_setpoint_s attitude_sp_{};
  tilt_allocator_status_s allocator_{};
  external_wrench_feedforward_s wrench_ff_[kWrenchSources]{};
  uORB::Subscription contact_offset_sub_{ORB_ID(arm_contact_offset)};
  arm_contact_offset_s contact_offset_{};

  ParamFloat<params::OC_XY_P> param_xy_p_{this};
  ParamFloat<params::OC_Z_P> param_z_p_{this};
  ParamFloat<params::OC_XY_VEL_P> param_xy_vel_p_{this};
  ParamFloat<params::OC_Z_VEL_P> param_z_vel_p_{this};
  ParamFloat<params::OC_XY_VEL_I> param_xy_vel_i_{this};
  ParamFloat<params::OC_Z_VEL_I> param_z_vel_i_{this};
  ParamFloat<params::OC_XY_VEL_D> param_xy_vel_d_{this};
  ParamFloat<params::OC_Z_VEL_D> param_z_vel_d_{this};
  ParamFloat<params::OC_XY_VEL_MAX> param_xy_vel_max_{this};
  ParamFloat<params::OC_Z_VEL_MAX_UP> param_z_vel_up_{this};
  ParamFloat<params::OC_Z_VEL_MAX_DN> param_z_vel_dn_{this};
  ParamFloat<params::OC_ACC_XY_MAX> param_acc_xy_{this};
  ParamFloat<params::OC_ACC_Z_MAX> param_acc_z_{this};
  ParamFloat<params::OC_ROLL_P> param_roll_p_{this};
  ParamFloat<params::OC_PITCH_P> param_pitch_p_{this};
  ParamFloat<params::OC_YAW_P> param_yaw_p_{this};
  ParamFloat<params::OC_RR_P> param_rr_p_{this};
  ParamFloat<params::OC_PR_P> param_pr_p_{this};
  ParamFloat<params::OC_YR_P> param_yr_p_{this};
  ParamFloat<params::OC_RR_I> param_rr_i_{this};
  ParamFloat<params::OC_PR_I> param_pr_i_{this};
  ParamFloat<params::OC_YR_I> param_yr_i_{this};
  ParamFloat<params::OC_RR_D> param_rr_d_{this};
  ParamFloat<params::OC_PR_D> param_pr_d_{this};
  ParamFloat<params::OC_RATE_MAX_RP> param_rate_max_rp_{this};
  ParamFloat<params::OC_RATE_MAX_Y> param_rate_max_y_{this};
  ParamFloat<params::OC_VELD_LP> param_veld_lp_{this};
  ParamFloat<params::OC_CONT_SCL> param_cont_scl_{this};
  ParamInt<params::OC_CONT_ARM> param_cont_arm_{this};
  ParamFloat<params::OC_FF_FMAX> param_ff_fmax_{this};
  ParamFloat<params::OC_FF_MMAX> param_ff_mmax_{this};
  vehicle::VehicleDescriptionParams description_{this};
};

}  // namespace omnindt
