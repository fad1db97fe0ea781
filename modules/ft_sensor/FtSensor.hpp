#pragma once
// ft_sensor: sensor_ft_raw -> ft_sensor_wrench through lib/arm FtProcessor (tare with the stored
// payload gravity wrench, compensation from the URDF payload and the F/T frame's attitude, low-pass,
// continuous deadband, stale/saturated/NaN flags). Runs on every raw sample and on a 10 ms check
// (so a silent sensor is reported stale). `ft_sensor tare` or an ft_sensor_command starts a tare
// (refused while moving; the command's id comes back in ft_sensor_wrench.tare_command_id).
// Limits: gravity from the vehicle attitude only (no vehicle/arm acceleration compensation).

#include <memory>
#include <ostream>
#include <string>

#include "armmod/ArmCommon.hpp"
#include "arm/ArmModel.hpp"
#include "arm/FtProcessor.hpp"
#include "parameters/param.hpp"
#include "platform/module.hpp"
#include "uorb/Publication.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/SubscriptionCallback.hpp"
#include "uorb/topics/arm_joint_state.hpp"
#include "uorb/topics/ft_sensor_command.hpp"
#include "uorb/topics/ft_sensor_wrench.hpp"
#include "uorb/topics/parameter_update.hpp"
#include "uorb/topics/sensor_ft_raw.hpp"
#include "uorb/topics/vehicle_attitude.hpp"

namespace omnindt {

using namespace time_literals;

class FtSensor final : public platform::ModuleBase, public platform::ScheduledWorkItem, public ModuleParams {
 public:
  static constexpr hrt_abstime kCheckUs = 10_ms;

  explicit FtSensor(std::unique_ptr<arm::ArmModel> model);
  ~FtSensor() override;
  static std::unique_ptr<FtSensor> create(platform::Shell &shell, const platform::Args &args, std::string &error);
  platform::WorkItem *work_item() override { return this; }
  void print_status(std::ostream &out) const override;
  int custom_command(platform::Shell &shell, const platform::Args &args) override;

  const arm::FtProcessor &processor() const { return *processor_; }

 private:
  void Run() override;
  void updateParams() override;
  arm::FtConfig buildConfig() const;
  void publish(const arm::FtOutput &out, hrt_abstime sample);

  std::unique_ptr<arm::ArmModel> model_;
  std::unique_ptr<arm::FtProcessor> processor_;
  arm::Pose mount_{arm::Pose::Identity()};
  arm::JointVector q_{arm::JointVector::Zero()};
  double joint_speed_{0.0};
  bool have_joints_{false};
  Eigen::Quaterniond attitude_{Eigen::Quaterniond::Identity()};
  std::string config_error_;
  uint64_t samples_{0};
  uint32_t tare_command_id_{0};  // the last ft_sensor_command tare acted on

  uORB::SubscriptionCallbackWorkItem raw_sub_{this, ORB_ID(sensor_ft_raw)};
  uORB::Subscription joint_sub_{ORB_ID(arm_joint_state)};
  uORB::Subscription command_sub_{ORB_ID(ft_sensor_command)};
  uORB::Subscription attitude_sub_{ORB_ID(vehicle_attitude)};
  uORB::SubscriptionInterval parameter_update_sub_{ORB_ID(parameter_update), 100_ms};
  uORB::Publication<ft_sensor_wrench_s> wrench_pub_{ORB_ID(ft_sensor_wrench)};

  armmod::ArmGeometryParams arm_geometry_{this};
  ParamFloat<params::FTS_LP_HZ> param_lp_{this};
  ParamFloat<params::FTS_DB_F> param_db_f_{this};
  ParamFloat<params::FTS_DB_T> param_db_t_{this};
  ParamInt<params::FTS_STALE_MS> param_stale_{this};
  ParamFloat<params::FTS_SAT_F> param_sat_f_{this};
  ParamFloat<params::FTS_SAT_T> param_sat_t_{this};
  ParamInt<params::FTS_TARE_N> param_tare_n_{this};
  ParamFloat<params::FTS_TARE_QD> param_tare_qd_{this};
  ParamFloat<params::FTS_TARE_FSTD> param_tare_fstd_{this};
  ParamFloat<params::FTS_TARE_TSTD> param_tare_tstd_{this};
  ParamFloat<params::FTS_TARE_BLND> param_tare_blend_{this};
};

}  // namespace omnindt
