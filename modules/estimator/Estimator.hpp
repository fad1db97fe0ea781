#pragma once
// estimator: sensor_combined (every sample) + vehicle_visual_odometry (delayed, ≈30 Hz) →
// vehicle_attitude, vehicle_local_position, vehicle_odometry, vehicle_angular_velocity and
// estimator_status, once per IMU sample. vehicle_angular_velocity is what the rate loop flies
// on: the bias-corrected gyro through lib/sensors' notch and low-pass (IMU_* parameters, PX4's
// names) and its derivative through the D-term low-pass; vehicle_odometry's angular velocity
// stays unfiltered (PX4's convention). The filter lives in lib/estimator (Ekf); this module
// converts messages and frames, owns the EKF_* parameters and never publishes a non-finite value.

#include <ostream>
#include <string>

#include "estimator/Ekf.hpp"
#include "sensors/AngularVelocityFilter.hpp"
#include "parameters/param.hpp"
#include "platform/module.hpp"
#include "util/Expected.hpp"
#include "uorb/Publication.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/SubscriptionCallback.hpp"
#include "uorb/topics/estimator_status.hpp"
#include "uorb/topics/parameter_update.hpp"
#include "uorb/topics/sensor_combined.hpp"
#include "uorb/topics/vehicle_angular_velocity.hpp"
#include "uorb/topics/vehicle_attitude.hpp"
#include "uorb/topics/vehicle_local_position.hpp"
#include "uorb/topics/vehicle_odometry.hpp"

namespace omnindt {

using namespace time_literals;

/// vehicle_visual_odometry → library sample. Returns false (and counts in frame_rejected) when
/// no group is usable because of an unknown frame. NaN groups are "not provided"; partially
/// non-finite groups are passed on flagged, for the filter to count and skip.
bool visionFromOdometry(const vehicle_odometry_s &msg, estimator::VisionSample &out, std::uint32_t &frame_rejected);

class Estimator final : public platform::ModuleBase, public platform::ScheduledWorkItem, public ModuleParams {
 public:
  Estimator();
  ~Estimator() override;

  static std::unique_ptr<Estimator> create(platform::Shell &shell, const platform::Args &args, std::string &error);
  Status init();
  platform::WorkItem *work_item() override { return this; }
  void print_status(std::ostream &out) const override;

  const estimator::Ekf &ekf() const { return ekf_; }

 private:
  void Run() override;
  void updateParams() override;
  void publish(hrt_abstime now);

  estimator::Ekf ekf_;
  hrt_abstime last_imu_us_{0};
  std::uint32_t frame_rejected_{0};
  float compute_time_us_{0.f};
  sensors::AngularVelocityFilter rate_filter_;  // vehicle_angular_velocity for the rate loop
  hrt_abstime last_rate_us_{0};

  uORB::SubscriptionCallbackWorkItem imu_sub_{this, ORB_ID(sensor_combined)};
  uORB::Subscription vision_sub_{ORB_ID(vehicle_visual_odometry)};
  uORB::SubscriptionInterval parameter_update_sub_{ORB_ID(parameter_update), 100_ms};
  uORB::Publication<vehicle_attitude_s> attitude_pub_{ORB_ID(vehicle_attitude)};
  uORB::Publication<vehicle_local_position_s> local_position_pub_{ORB_ID(vehicle_local_position)};
  uORB::Publication<vehicle_odometry_s> odometry_pub_{ORB_ID(vehicle_odometry)};
  uORB::Publication<vehicle_angular_velocity_s> angular_velocity_pub_{ORB_ID(vehicle_angular_velocity)};
  uORB::Publication<estimator_status_s> status_pub_{ORB_ID(estimator_status)};

  platform::PerfCounter step_perf_{platform::PerfCounter::Type::Elapsed, "estimator: IMU step"};

  ParamFloat<params::EKF_GYR_NOISE> param_gyr_noise_{this};
  ParamFloat<params::EKF_ACC_NOISE> param_acc_noise_{this};
  ParamFloat<params::EKF_GYR_B_NOISE> param_gyr_b_noise_{this};
  ParamFloat<params::EKF_ACC_B_NOISE> param_acc_b_noise_{this};
  ParamInt<params::EKF_EV_CTRL> param_ev_ctrl_{this};
  ParamFloat<params::EKF_EVP_NOISE> param_evp_noise_{this};
  ParamFloat<params::EKF_EVA_NOISE> param_eva_noise_{this};
  ParamFloat<params::EKF_EVV_NOISE> param_evv_noise_{this};
  ParamFloat<params::EKF_EVP_GATE> param_evp_gate_{this};
  ParamFloat<params::EKF_EVA_GATE> param_eva_gate_{this};
  ParamFloat<params::EKF_EVV_GATE> param_evv_gate_{this};
  ParamFloat<params::EKF_DELAY_MAX> param_delay_max_{this};
  ParamFloat<params::EKF_PRED_DT> param_pred_dt_{this};
  ParamFloat<params::EKF_EV_LOST_T> param_ev_lost_t_{this};
  ParamFloat<params::EKF_NOAID_T> param_noaid_t_{this};
  ParamFloat<params::EKF_REJ_RST_T> param_rej_rst_t_{this};
  ParamFloat<params::IMU_GYRO_CUTOFF> param_gyro_cutoff_{this};
  ParamFloat<params::IMU_DGYRO_CUTOFF> param_dgyro_cutoff_{this};
  ParamFloat<params::IMU_GYRO_NF0_FRQ> param_notch_frq_{this};
  ParamFloat<params::IMU_GYRO_NF0_BW> param_notch_bw_{this};
};

}  // namespace omnindt
