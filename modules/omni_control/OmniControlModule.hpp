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
  uORB::SubscriptionInterval parameter_update_sub_{ORB_ID(parameter_update), 100000};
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

  ParamFloat<params::OC_XY_P> p_xy_p_{this};
  ParamFloat<params::OC_Z_P> p_z_p_{this};
  ParamFloat<params::OC_XY_VEL_P> p_xy_vel_p_{this};
  ParamFloat<params::OC_Z_VEL_P> p_z_vel_p_{this};
  ParamFloat<params::OC_XY_VEL_I> p_xy_vel_i_{this};
  ParamFloat<params::OC_Z_VEL_I> p_z_vel_i_{this};
  ParamFloat<params::OC_XY_VEL_D> p_xy_vel_d_{this};
  ParamFloat<params::OC_Z_VEL_D> p_z_vel_d_{this};
  ParamFloat<params::OC_XY_VEL_MAX> p_xy_vel_max_{this};
  ParamFloat<params::OC_Z_VEL_MAX_UP> p_z_vel_up_{this};
  ParamFloat<params::OC_Z_VEL_MAX_DN> p_z_vel_dn_{this};
  ParamFloat<params::OC_ACC_XY_MAX> p_acc_xy_{this};
  ParamFloat<params::OC_ACC_Z_MAX> p_acc_z_{this};
  ParamFloat<params::OC_ROLL_P> p_roll_p_{this};
  ParamFloat<params::OC_PITCH_P> p_pitch_p_{this};
  ParamFloat<params::OC_YAW_P> p_yaw_p_{this};
  ParamFloat<params::OC_RR_P> p_rr_p_{this};
  ParamFloat<params::OC_PR_P> p_pr_p_{this};
  ParamFloat<params::OC_YR_P> p_yr_p_{this};
  ParamFloat<params::OC_RR_I> p_rr_i_{this};
  ParamFloat<params::OC_PR_I> p_pr_i_{this};
  ParamFloat<params::OC_YR_I> p_yr_i_{this};
  ParamFloat<params::OC_RR_D> p_rr_d_{this};
  ParamFloat<params::OC_PR_D> p_pr_d_{this};
  ParamFloat<params::OC_RATE_MAX_RP> p_rate_max_rp_{this};
  ParamFloat<params::OC_RATE_MAX_Y> p_rate_max_y_{this};
  ParamFloat<params::OC_VELD_LP> p_veld_lp_{this};
  ParamFloat<params::OC_CONT_SCL> p_cont_scl_{this};
  vehicle::VehicleDescriptionParams description_{this};
};

}  // namespace omnindt
