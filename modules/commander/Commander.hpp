#pragma once
// commander: manual_control_setpoint, vehicle_local_position, vehicle_visual_odometry,
// offboard_trajectory_setpoint, vehicle_command, and for the failsafes near the wall arm_status,
// ft_sensor_wrench, vehicle_attitude, ndt_mission_status, battery_status -> vehicle_status
// (failsafe_cause says why), vehicle_control_mode, commander_status (the back-off request for
// flight_mode_manager). Runs at 50 Hz; publishes on every change and at least at 10 Hz.
// The approach axis of a back-off is the probe tip's x axis of the last arm_status in contact
// (arm base frame), through the arm's mounting (VEH_ARM_*) and the attitude into NED.
// The law lives in lib/commander (StateMachine); this module gathers inputs, owns the COM_*
// parameters, reports refusals (log_message) and offers `commander arm|disarm|takeoff|land|mode`.

#include <deque>
#include <ostream>
#include <string>

#include "armmod/ArmCommon.hpp"
#include "commander/StateMachine.hpp"
#include "parameters/param.hpp"
#include "platform/module.hpp"
#include "uorb/Publication.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/topics/actuator_motors.hpp"
#include "uorb/topics/arm_status.hpp"
#include "uorb/topics/battery_status.hpp"
#include "uorb/topics/ft_sensor_wrench.hpp"
#include "uorb/topics/ndt_mission_status.hpp"
#include "uorb/topics/vehicle_attitude.hpp"
#include "uorb/topics/commander_status.hpp"
#include "uorb/topics/failure_detector_status.hpp"
#include "uorb/topics/manual_control_setpoint.hpp"
#include "uorb/topics/offboard_trajectory_setpoint.hpp"
#include "uorb/topics/sensor_combined.hpp"
#include "uorb/topics/parameter_update.hpp"
#include "uorb/topics/vehicle_command.hpp"
#include "uorb/topics/vehicle_control_mode.hpp"
#include "uorb/topics/vehicle_local_position.hpp"
#include "uorb/topics/vehicle_odometry.hpp"
#include "uorb/topics/vehicle_status.hpp"
#include "uorb/topics/vehicle_thrust_setpoint.hpp"

namespace omnindt {

using namespace time_literals;

// vehicle_control_mode flags for a state (pure; tested).
vehicle_control_mode_s controlModeFor(const commander::Status &status);

class Commander final : public platform::ModuleBase, public platform::ScheduledWorkItem, public ModuleParams {
 public:
  Commander();
  ~Commander() override;

  static std::unique_ptr<Commander> create(platform::Shell &shell, const platform::Args &args, std::string &error);
  void start();
  platform::WorkItem *work_item() override { return this; }
  void print_status(std::ostream &out) const override;
  int custom_command(platform::Shell &shell, const platform::Args &args) override;

  const commander::StateMachine &stateMachine() const { return sm_; }
  const std::deque<std::string> &recentMessages() const { return recent_; }

 private:
  void Run() override;
  void updateParams() override;
  void publish(hrt_abstime now);

  commander::StateMachine sm_;
  commander::Inputs inputs_{};
  std::deque<std::string> recent_;  // last messages, for `commander status`
  hrt_abstime last_publish_{0};
  vehicle_status_s last_status_{};
  bool published_once_{false};
  uint32_t last_backoff_sequence_{0};
  uint32_t last_ndt_abort_sequence_{0};

  uORB::Subscription manual_sub_{ORB_ID(manual_control_setpoint)};
  uORB::Subscription local_pos_sub_{ORB_ID(vehicle_local_position)};
  uORB::Subscription vision_sub_{ORB_ID(vehicle_visual_odometry)};
  uORB::Subscription offboard_sub_{ORB_ID(offboard_trajectory_setpoint)};
  uORB::Subscription command_sub_{ORB_ID(vehicle_command)};
  // The control chain's outputs, watched for silence (arrival time only).
  uORB::Subscription thrust_sp_sub_{ORB_ID(vehicle_thrust_setpoint)};
  uORB::Subscription motors_sub_{ORB_ID(actuator_motors)};
  uORB::Subscription failure_sub_{ORB_ID(failure_detector_status)};
  uORB::Subscription imu_sub_{ORB_ID(sensor_combined)};
  uORB::Subscription arm_status_sub_{ORB_ID(arm_status)};
  uORB::Subscription wrench_sub_{ORB_ID(ft_sensor_wrench)};
  uORB::Subscription attitude_sub_{ORB_ID(vehicle_attitude)};
  uORB::Subscription ndt_status_sub_{ORB_ID(ndt_mission_status)};
  uORB::Subscription battery_sub_{ORB_ID(battery_status)};
  Eigen::Quaterniond attitude_{Eigen::Quaterniond::Identity()};
  bool have_attitude_{false};
  float accel_lp_[3]{0.f, 0.f, 0.f};  // low-passed specific force (body, m/s^2)
  bool accel_lp_init_{false};
  uORB::SubscriptionInterval parameter_update_sub_{ORB_ID(parameter_update), 100_ms};
  uORB::Publication<vehicle_status_s> status_pub_{ORB_ID(vehicle_status)};
  uORB::Publication<vehicle_control_mode_s> control_mode_pub_{ORB_ID(vehicle_control_mode)};
  uORB::Publication<commander_status_s> commander_status_pub_{ORB_ID(commander_status)};
  uORB::Publication<vehicle_command_s> command_pub_{ORB_ID(vehicle_command)};  // shell commands, NDT aborts

  ParamFloat<params::COM_RC_LOSS_T> param_rc_loss_t_{this};
  ParamFloat<params::COM_RCL_LAND_T> param_rcl_land_t_{this};
  ParamBool<params::COM_RCL_OFFB> param_rcl_offb_{this};
  ParamFloat<params::COM_VIS_LOSS_T> param_vis_loss_t_{this};
  ParamFloat<params::COM_VIS_REC_T> param_vis_rec_t_{this};
  ParamFloat<params::COM_POS_STALE_T> param_pos_stale_t_{this};
  ParamFloat<params::COM_OF_LOSS_T> param_of_loss_t_{this};
  ParamFloat<params::COM_CHAIN_T> param_chain_t_{this};
  ParamFloat<params::COM_DISARM_LAND> param_disarm_land_{this};
  ParamFloat<params::COM_DISARM_PRFLT> param_disarm_prflt_{this};
  ParamFloat<params::COM_TKO_ALT> param_tko_alt_{this};
  ParamFloat<params::COM_TKO_ACC> param_tko_acc_{this};
  ParamFloat<params::COM_LND_VZ> param_lnd_vz_{this};
  ParamFloat<params::COM_LND_VXY> param_lnd_vxy_{this};
  ParamFloat<params::COM_LND_ALT> param_lnd_alt_{this};
  ParamFloat<params::COM_LND_TRIG> param_lnd_trig_{this};
  ParamFloat<params::COM_ARM_RETR_T> param_arm_retr_t_{this};
  ParamFloat<params::COM_ARM_STALE_T> param_arm_stale_t_{this};
  ParamFloat<params::COM_BACKOFF_D> param_backoff_d_{this};
  ParamFloat<params::COM_BACKOFF_V> param_backoff_v_{this};
  ParamInt<params::COM_LOW_BAT_ACT> param_low_bat_act_{this};
  ParamFloat<params::COM_BAT_LOW_THR> param_bat_low_thr_{this};
  ParamFloat<params::COM_BAT_CRIT_THR> param_bat_crit_thr_{this};
  ParamFloat<params::COM_BAT_EMRG_THR> param_bat_emrg_thr_{this};
  armmod::ArmGeometryParams arm_geometry_{this};  // the arm's mounting, for the approach axis
};

}  // namespace omnindt
