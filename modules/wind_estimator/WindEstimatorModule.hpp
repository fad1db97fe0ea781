#pragma once
// wind_estimator: the horizontal wind from the body drag (lib/estimator WindEstimator) -> wind at
// ~10 Hz. Inputs: vehicle_odometry + vehicle_local_position (the EKF's attitude, ground velocity
// and bias-corrected acceleration, every IMU sample), tilt_allocator_status (the rotors' force),
// external_wrench_feedforward (the arm's reaction, every instance), arm_status (the probe is
// loaded: the wall's force is not wind, the estimate is held) and vehicle_status (landed; also
// held while the rotors carry less than 80 % of the weight: touchdown, lift-off). Inputs
// are averaged over each 20 ms update. Parameters use PX4's names (EKF2_BCOEF_X/Y, EKF2_MCOEF,
// EKF2_DRAG_NOISE, EKF2_WIND_NSD, EKF2_DRAG_CTRL); the mass is VEH_MASS. Never publishes a
// non-finite wind: not estimated is NaN with source SOURCE_NONE.

#include <memory>
#include <ostream>
#include <string>

#include "estimator/WindEstimator.hpp"
#include "parameters/param.hpp"
#include "platform/module.hpp"
#include "uorb/Publication.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/SubscriptionCallback.hpp"
#include "uorb/SubscriptionMultiArray.hpp"
#include "uorb/topics/arm_status.hpp"
#include "uorb/topics/external_wrench_feedforward.hpp"
#include "uorb/topics/parameter_update.hpp"
#include "uorb/topics/tilt_allocator_status.hpp"
#include "uorb/topics/vehicle_local_position.hpp"
#include "uorb/topics/vehicle_odometry.hpp"
#include "uorb/topics/vehicle_status.hpp"
#include "uorb/topics/wind.hpp"
#include "util/Expected.hpp"

namespace omnindt {

using namespace time_literals;

class WindEstimatorModule final : public platform::ModuleBase, public platform::ScheduledWorkItem, public ModuleParams {
 public:
  WindEstimatorModule();
  ~WindEstimatorModule() override;
  static std::unique_ptr<WindEstimatorModule> create(platform::Shell &shell, const platform::Args &args, std::string &error);
  Status init();
  platform::WorkItem *work_item() override { return this; }
  void print_status(std::ostream &out) const override;
  const estimator::WindEstimator &estimator() const { return estimator_; }

  static constexpr hrt_abstime kUpdateInterval = 20_ms;   // one drag measurement
  static constexpr hrt_abstime kPublishInterval = 100_ms;
  static constexpr float kLoadedForceN = 0.3f;  // arm_status contact force above this: the probe is loaded
  static constexpr hrt_abstime kInputTimeout = 200_ms;  // allocator / arm older than this: held
  static constexpr double kLiftFraction = 0.8;  // rotors' upward force below this times the weight: on the ground

 private:
  void Run() override;
  void updateParams() override;
  void publish(hrt_abstime now, hrt_abstime sample);

  estimator::WindEstimator estimator_;
  std::string config_error_;
  Eigen::Vector3d specific_sum_{Eigen::Vector3d::Zero()}, rotor_sum_{Eigen::Vector3d::Zero()};
  int specific_n_{0}, rotor_n_{0};
  hrt_abstime interval_start_{0}, last_publish_{0}, allocator_at_{0}, arm_at_{0};
  bool probe_loaded_{false}, landed_{true}, armed_{false};
  bool loaded_seen_{false};  // loaded at any sample of the interval

  uORB::SubscriptionCallbackWorkItem odometry_sub_{this, ORB_ID(vehicle_odometry)};
  uORB::Subscription local_position_sub_{ORB_ID(vehicle_local_position)};
  uORB::Subscription allocator_sub_{ORB_ID(tilt_allocator_status)};
  uORB::Subscription arm_status_sub_{ORB_ID(arm_status)};
  uORB::Subscription vehicle_status_sub_{ORB_ID(vehicle_status)};
  static constexpr uint8_t kWrenchSources = uORB::ORB_MULTI_MAX_INSTANCES;
  uORB::SubscriptionMultiArray<external_wrench_feedforward_s, kWrenchSources> wrench_ff_sub_{
      ORB_ID(external_wrench_feedforward)};
  external_wrench_feedforward_s wrench_ff_[kWrenchSources]{};
  uORB::SubscriptionInterval parameter_update_sub_{ORB_ID(parameter_update), 100_ms};
  uORB::Publication<wind_s> wind_pub_{ORB_ID(wind)};

  ParamInt<params::EKF2_DRAG_CTRL> param_ctrl_{this};
  ParamFloat<params::EKF2_BCOEF_X> param_bcoef_x_{this};
  ParamFloat<params::EKF2_BCOEF_Y> param_bcoef_y_{this};
  ParamFloat<params::EKF2_MCOEF> param_mcoef_{this};
  ParamFloat<params::EKF2_DRAG_NOISE> param_drag_noise_{this};
  ParamFloat<params::EKF2_WIND_NSD> param_wind_nsd_{this};
  ParamFloat<params::VEH_MASS> param_mass_{this};
};

}  // namespace omnindt
