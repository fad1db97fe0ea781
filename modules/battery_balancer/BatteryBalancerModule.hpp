#pragma once
// battery_balancer: arm_status (arm CoM in the body) -> battery_carriage (x_batt = x0 + K (x_g -
// x_g,ref), stroke and speed limited, lib/arm BatteryBalancer) and the residual CoM gravity torque
// as its own external_wrench_feedforward instance (torque only). x_g,ref is the arm CoM in the
// home pose (ARM_HOME_Q*). Limits: quasi-static; no carriage position feedback (open loop).

#include <memory>
#include <ostream>
#include <string>

#include "armmod/ArmCommon.hpp"
#include "vehicle/VehicleDescriptionParams.hpp"
#include "arm/ArmModel.hpp"
#include "arm/BatteryBalancer.hpp"
#include "parameters/param.hpp"
#include "platform/module.hpp"
#include "uorb/Publication.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/topics/arm_status.hpp"
#include "uorb/topics/battery_carriage.hpp"
#include "uorb/topics/external_wrench_feedforward.hpp"
#include "uorb/topics/parameter_update.hpp"
#include "uorb/topics/vehicle_attitude.hpp"

namespace omnindt {

using namespace time_literals;

class BatteryBalancerModule final : public platform::ModuleBase, public platform::ScheduledWorkItem, public ModuleParams {
 public:
  explicit BatteryBalancerModule(std::unique_ptr<arm::ArmModel> model);
  ~BatteryBalancerModule() override;
  static std::unique_ptr<BatteryBalancerModule> create(platform::Shell &shell, const platform::Args &args, std::string &error);
  platform::WorkItem *work_item() override { return this; }
  void print_status(std::ostream &out) const override;

 private:
  void Run() override;
  void updateParams() override;
  arm::BalancerConfig buildConfig() const;

  std::unique_ptr<arm::ArmModel> model_;
  std::unique_ptr<arm::BatteryBalancer> balancer_;
  arm::BalancerOutput out_{};
  arm_status_s status_{};
  Eigen::Quaterniond attitude_{Eigen::Quaterniond::Identity()};
  hrt_abstime last_run_{0};
  std::string config_error_;
  int rate_hz_{50};

  uORB::Subscription status_sub_{ORB_ID(arm_status)};
  uORB::Subscription attitude_sub_{ORB_ID(vehicle_attitude)};
  uORB::SubscriptionInterval parameter_update_sub_{ORB_ID(parameter_update), 100_ms};
  uORB::Publication<battery_carriage_s> carriage_pub_{ORB_ID(battery_carriage)};
  uORB::PublicationMulti<external_wrench_feedforward_s> wrench_ff_pub_{ORB_ID(external_wrench_feedforward)};

  armmod::ArmGeometryParams arm_geometry_{this};
  ParamInt<params::BAL_RATE_HZ> param_rate_{this};
  ParamBool<params::BAL_K_AUTO> param_k_auto_{this};
  ParamFloat<params::BAL_K> param_k_{this};
  vehicle::VehicleDescriptionParams description_{this};  // the carriage: VEH_BAT_*
  ParamInt<params::BAL_TMO_MS> param_tmo_{this};
};

}  // namespace omnindt
