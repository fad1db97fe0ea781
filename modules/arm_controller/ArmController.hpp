#pragma once
// arm_controller: the arm's interaction control loop (ARM_RATE_HZ on wq:arm_ctrl). Inputs
// arm_joint_state, ft_sensor_wrench, arm_setpoint; runs lib/arm InteractionController (the
// parallel force-impedance law) and publishes arm_joint_setpoint, arm_status and the arm's
// non-gravity reaction on the body as an external_wrench_feedforward instance (the weight's
// torque is the balancer's instance). Limits: the law integrates its own command (ideal servos);
// the measured joints only seed it (start, IDLE, leaving HOLD). A streamed arm_setpoint (two
// samples within ARM_SP_TMO) in approach or contact that stops for ARM_SP_TMO turns into a
// retract to its pose; one-off setpoints (the shell's, a script's) are not watched.
// From the shell, `setpoint <mode> [force]` publishes arm_setpoint for a person (or a script) to
// drive the arm: the desired tip pose is the current tip, latched at the first command that needs
// a pose (approach, contact, retract) and kept until home or idle.

#include <memory>
#include <ostream>
#include <string>

#include "armmod/ArmCommon.hpp"
#include "arm/ArmModel.hpp"
#include "arm/ContactBaseOffset.hpp"
#include "arm/InteractionController.hpp"
#include "parameters/param.hpp"
#include "platform/module.hpp"
#include "uorb/Publication.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/topics/arm_contact_offset.hpp"
#include "uorb/topics/arm_joint_setpoint.hpp"
#include "uorb/topics/arm_joint_state.hpp"
#include "uorb/topics/arm_setpoint.hpp"
#include "uorb/topics/arm_status.hpp"
#include "uorb/topics/external_wrench_feedforward.hpp"
#include "uorb/topics/ft_sensor_wrench.hpp"
#include "uorb/topics/parameter_update.hpp"
#include "uorb/topics/vehicle_attitude.hpp"

namespace omnindt {

using namespace time_literals;

// The module's parameters as the law's configuration (dt from ARM_RATE_HZ).
arm::InteractionConfig interactionConfigFrom(double rate_hz, double ma_t, double ma_r, double kpa_t, double kpa_r,
                                               double kda_t, double kda_r, double kpf, double kdf, double c_gain);

class ArmController final : public platform::ModuleBase, public platform::ScheduledWorkItem, public ModuleParams {
 public:
  explicit ArmController(std::unique_ptr<arm::ArmModel> model);
  ~ArmController() override;
  static std::unique_ptr<ArmController> create(platform::Shell &shell, const platform::Args &args, std::string &error);
  platform::WorkItem *work_item() override { return this; }
  void print_status(std::ostream &out) const override;
  // `arm_controller setpoint home|approach|contact [force_N]|retract|hold|idle`
  int custom_command(platform::Shell &shell, const platform::Args &args) override;

  const arm::InteractionController &controller() const { return *controller_; }
  const arm::ArmModel &model() const { return *model_; }

 private:
  void Run() override;
  void updateParams() override;
  arm::InteractionConfig buildConfig() const;
  void publish(hrt_abstime now, hrt_abstime sample, const arm::InteractionOutput &out, bool commanding,
               const Eigen::Vector3d &gravity_base);

  std::unique_ptr<arm::ArmModel> model_;
  std::unique_ptr<arm::InteractionController> controller_;
  arm::Pose mount_{arm::Pose::Identity()};
  arm::JointVector home_{arm::JointVector::Zero()};
  arm::JointVector measured_{arm::JointVector::Zero()};
  bool have_joints_{false};
  bool synced_{false};  // the law's command state was seeded from the measured joints
  uint8_t mode_{arm_setpoint_s::MODE_IDLE};
  uint8_t last_mode_{arm_setpoint_s::MODE_IDLE};
  arm_setpoint_s setpoint_{};
  ft_sensor_wrench_s wrench_{};
  Eigen::Quaterniond attitude_{Eigen::Quaterniond::Identity()};
  std::string config_error_;
  uint8_t hold_reason_{arm_status_s::HOLD_NOT_INITIALISED};
  uint64_t holds_{0};
  uint64_t reach_limited_cycles_{0};
  bool was_reach_limited_{false};
  int rate_hz_{500};
  arm::Vector6 ff_previous_{arm::Vector6::Zero()};  // last non-gravity reaction (body), for the lead
  arm::Vector6 ff_rate_{arm::Vector6::Zero()};      // its low-passed rate
  bool ff_have_previous_{false};
  double desired_force_n_{0.0};           // F_D requested (after the ARM_FD cap)
  arm::ContactBaseOffset contact_offset_;  // the base along the contact normal, from the arm

  uORB::Subscription joint_sub_{ORB_ID(arm_joint_state)};
  uORB::Subscription wrench_sub_{ORB_ID(ft_sensor_wrench)};
  uORB::Subscription setpoint_sub_{ORB_ID(arm_setpoint)};
  uORB::Subscription attitude_sub_{ORB_ID(vehicle_attitude)};
  uORB::SubscriptionInterval parameter_update_sub_{ORB_ID(parameter_update), 100_ms};
  uORB::Publication<arm_joint_setpoint_s> joint_sp_pub_{ORB_ID(arm_joint_setpoint)};
  uORB::Publication<arm_status_s> status_pub_{ORB_ID(arm_status)};
  uORB::PublicationMulti<external_wrench_feedforward_s> wrench_ff_pub_{ORB_ID(external_wrench_feedforward)};
  uORB::Publication<arm_setpoint_s> shell_setpoint_pub_{ORB_ID(arm_setpoint)};
  uORB::Publication<arm_contact_offset_s> contact_offset_pub_{ORB_ID(arm_contact_offset)};
  bool shell_pose_latched_{false};
  hrt_abstime shell_setpoint_stamp_{0};  // timestamp of the last setpoint the shell published
  hrt_abstime setpoint_received_{0};
  bool setpoint_stale_{false};
  bool setpoint_streamed_{false};  // the last two setpoints came within ARM_SP_TMO
  arm::Pose shell_pose_{arm::Pose::Identity()};

  ParamInt<params::ARM_RATE_HZ> param_rate_{this};
  armmod::ArmGeometryParams arm_geometry_{this};
  ParamFloat<params::ARM_MA_T> param_ma_t_{this};
  ParamFloat<params::ARM_MA_R> param_ma_r_{this};
  ParamFloat<params::ARM_KPA_T> param_kpa_t_{this};
  ParamFloat<params::ARM_KPA_R> param_kpa_r_{this};
  ParamFloat<params::ARM_KDA_T> param_kda_t_{this};
  ParamFloat<params::ARM_KDA_R> param_kda_r_{this};
  ParamFloat<params::ARM_KPF> param_kpf_{this};
  ParamFloat<params::ARM_KDF> param_kdf_{this};
  ParamFloat<params::ARM_FD> param_fd_{this};
  ParamFloat<params::ARM_C_GAIN> param_c_gain_{this};
  ParamFloat<params::ARM_K_INIT> param_k_init_{this};
  ParamFloat<params::ARM_F_RISE> param_f_rise_{this};
  ParamFloat<params::ARM_F_REL> param_f_rel_{this};
  ParamFloat<params::ARM_BLEND_T> param_blend_t_{this};
  ParamFloat<params::ARM_V_APPR> param_v_appr_{this};
  ParamFloat<params::ARM_V_TOUCH> param_v_touch_{this};
  ParamInt<params::ARM_RETOUCH> param_retouch_{this};
  ParamFloat<params::FTS_DB_F> param_fts_db_f_{this};  // ft_sensor's deadband, restored along the force axis
  ParamFloat<params::ARM_F_CONTACT> param_f_contact_{this};
  ParamFloat<params::ARM_F_LOSS> param_f_loss_{this};
  ParamFloat<params::ARM_T_LOSS> param_t_loss_{this};
  ParamFloat<params::ARM_F_ABORT> param_f_abort_{this};
  ParamFloat<params::ARM_M_ABORT> param_m_abort_{this};
  ParamFloat<params::ARM_GAIN_TAU> param_gain_tau_{this};
  ParamInt<params::ARM_FT_TMO> param_ft_tmo_{this};
  ParamInt<params::ARM_SP_TMO> param_sp_tmo_{this};
  ParamFloat<params::ARM_FF_LEAD> param_ff_lead_{this};
  ParamFloat<params::ARM_FF_PRED> param_ff_pred_{this};
  ParamFloat<params::ARM_OFS_READY> param_ofs_ready_{this};
};

}  // namespace omnindt
