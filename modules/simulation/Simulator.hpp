#pragma once
// simulator: the SITL vehicle. Steps the lib/simulation dynamics at 1 kHz on the highest-priority
// work queue, which in lockstep makes it the owner of time. The plant is the vehicle description
// (VEH_*) with the explicit SIM_* errors (thrust constant, mass, CoM, inertia, servo lag and
// backlash) and an integrating IMU with noise, bias and rotor vibration. Reads actuator_motors and
// actuator_servos as the ESCs and servos would (stopped unless vehicle_control_mode says armed),
// and publishes the IMU (sensor_combined), the companion's visual odometry
// (vehicle_visual_odometry, delayed), the measured tilt angles (actuator_servos_status, SIM_SRV_FB_*)
// and ground truth. `simulator fail <rotor>` injects a rotor failure (the rotor stops;
// failure_detector_status reports it as a perfect detector would, keeping the servo bits the
// allocator's monitor published); `servo stuck <unit>`, `servo feedback off|on`, `gust`,
// `vision off|on` and `battery` are the other plant faults.

#include <memory>
#include <ostream>
#include <string>

#include "parameters/param.hpp"
#include "platform/module.hpp"
#include "util/Expected.hpp"
#include "simulation/Imu.hpp"
#include "simulation/ServoFeedback.hpp"
#include "simulation/VehicleModel.hpp"
#include "simulation/VisualOdometry.hpp"
#include "uorb/Publication.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/topics/actuator_motors.hpp"
#include "uorb/topics/actuator_servos.hpp"
#include "uorb/topics/actuator_servos_status.hpp"
#include "uorb/topics/battery_status.hpp"
#include "uorb/topics/failure_detector_status.hpp"
#include "uorb/topics/sensor_combined.hpp"
#include "uorb/topics/sim_arm_body_load.hpp"
#include "uorb/topics/vehicle_attitude.hpp"
#include "uorb/topics/vehicle_control_mode.hpp"
#include "uorb/topics/vehicle_local_position.hpp"
#include "uorb/topics/vehicle_odometry.hpp"
#include "uorb/topics/wind.hpp"
#include "vehicle/VehicleDescriptionParams.hpp"

namespace omnindt {

using namespace time_literals;

class Simulator final : public platform::ModuleBase, public platform::ScheduledWorkItem, public ModuleParams {
 public:
  static constexpr hrt_abstime kStepUs = 1_ms;
  static constexpr int kPushSlot = 3;
  static constexpr int kArmSlot = 0;  // arm_sim: wrench slot 0, attached bodies 0 (arm) and 1 (batteries)

  Simulator();
  ~Simulator() override;
  static std::unique_ptr<Simulator> create(platform::Shell &shell, const platform::Args &args, std::string &error);
  Status init();
  platform::WorkItem *work_item() override { return this; }
  void print_status(std::ostream &out) const override;
  int custom_command(platform::Shell &shell, const platform::Args &args) override;

  sim::VehicleModel &model() { return *model_; }
  // Fails (true) or repairs (false) a rotor.
  bool setRotorFailed(int rotor, bool failed);

 private:
  void Run() override;
  void publishImu(const sim::ImuSample &s);
  void publishVision(const sim::OdometrySample &s);
  void publishGroundTruth();
  void publishServoFeedback();
  void updateBattery(hrt_abstime now);
  int servoCommand(platform::Shell &shell, const platform::Args &args);
  int gustCommand(platform::Shell &shell, const platform::Args &args);
  int visionCommand(platform::Shell &shell, const platform::Args &args);
  unsigned stuckServos() const {
    unsigned mask = 0;
    for (int j = 0; j < sim::kTiltUnitCount; ++j) mask |= model_->servoStuck(j) ? 1u << j : 0u;
    return mask;
  }

  std::unique_ptr<sim::VehicleModel> model_;
  std::unique_ptr<sim::ImuModel> imu_;
  std::unique_ptr<sim::VisualOdometryModel> vio_;
  std::unique_ptr<sim::ServoFeedbackModel> servo_feedback_;  // null: SIM_SRV_FB_RATE 0
  hrt_abstime t0_{0};
  hrt_abstime gt_period_us_{4_ms};
  hrt_abstime next_gt_{0};
  uint16_t failed_rotors_{0};
  static constexpr hrt_abstime kEscSignalTimeout = 100_ms;  // without actuator_motors
  hrt_abstime motors_received_at_{0};
  bool esc_signal_lost_{false};
  bool armed_{false};
  uint64_t steps_{0};
  hrt_abstime push_until_{0};
  Eigen::Vector3d vision_offset_{Eigen::Vector3d::Zero()};
  uint8_t vision_reset_counter_{0};
  double battery_{1.0};  // remaining fraction
  hrt_abstime battery_last_{0}, next_battery_{0};

  uORB::Subscription motors_sub_{ORB_ID(actuator_motors)};
  uORB::Subscription servos_sub_{ORB_ID(actuator_servos)};
  uORB::Subscription control_mode_sub_{ORB_ID(vehicle_control_mode)};
  uORB::Subscription arm_load_sub_{ORB_ID(sim_arm_body_load)};
  uORB::Subscription failure_sub_{ORB_ID(failure_detector_status)};  // the servo bits to keep
  actuator_motors_s motors_{};
  actuator_servos_s servos_{};
  uORB::Publication<sensor_combined_s> imu_pub_{ORB_ID(sensor_combined)};
  uORB::Publication<vehicle_odometry_s> vio_pub_{ORB_ID(vehicle_visual_odometry)};
  uORB::Publication<vehicle_odometry_s> gt_odom_pub_{ORB_ID(vehicle_ground_truth_odometry)};
  uORB::Publication<vehicle_local_position_s> gt_lpos_pub_{ORB_ID(vehicle_local_position_groundtruth)};
  uORB::Publication<vehicle_attitude_s> gt_att_pub_{ORB_ID(vehicle_attitude_groundtruth)};
  uORB::Publication<failure_detector_status_s> failure_pub_{ORB_ID(failure_detector_status)};
  uORB::Publication<wind_s> gt_wind_pub_{ORB_ID(wind_groundtruth)};  // what wind_estimator is measured against
  uORB::Publication<battery_status_s> battery_pub_{ORB_ID(battery_status)};
  uORB::Publication<actuator_servos_status_s> servo_feedback_pub_{ORB_ID(actuator_servos_status)};

  vehicle::VehicleDescriptionParams description_{this};
  ParamInt<params::SIM_SEED> param_seed_{this};
  ParamFloat<params::SIM_KF_ERR> param_kf_err_{this};
  ParamFloat<params::SIM_KF_SPREAD> param_kf_spread_{this};
  ParamFloat<params::SIM_MASS_ERR> param_mass_err_{this};
  ParamFloat<params::SIM_COM_X> param_com_x_{this};
  ParamFloat<params::SIM_COM_Y> param_com_y_{this};
  ParamFloat<params::SIM_COM_Z> param_com_z_{this};
  ParamFloat<params::SIM_I_ERR> param_i_err_{this};
  ParamFloat<params::SIM_SRV_TAU> param_srv_tau_{this};
  ParamFloat<params::SIM_SRV_BLASH> param_srv_blash_{this};
  ParamFloat<params::SIM_SRV_FB_RATE> param_srv_fb_rate_{this};
  ParamFloat<params::SIM_SRV_FB_LAT> param_srv_fb_lat_{this};
  ParamFloat<params::SIM_SRV_FB_NOISE> param_srv_fb_noise_{this};
  ParamFloat<params::SIM_SRV_FB_RES> param_srv_fb_res_{this};
  ParamFloat<params::SIM_VIB_ACC> param_vib_acc_{this};
  ParamFloat<params::SIM_VIB_GYR> param_vib_gyr_{this};
  ParamFloat<params::SIM_WIND_N> param_wind_n_{this};
  ParamFloat<params::SIM_WIND_E> param_wind_e_{this};
  ParamFloat<params::SIM_WIND_TURB> param_wind_turb_{this};
  ParamFloat<params::SIM_GUST_T> param_gust_t_{this};
  ParamFloat<params::SIM_GUST_DUR> param_gust_dur_{this};
  ParamFloat<params::SIM_GUST_N> param_gust_n_{this};
  ParamFloat<params::SIM_GUST_E> param_gust_e_{this};
  ParamFloat<params::SIM_IMU_RATE> param_imu_rate_{this};
  ParamFloat<params::SIM_VIO_RATE> param_vio_rate_{this};
  ParamFloat<params::SIM_VIO_LAT> param_vio_lat_{this};
  ParamFloat<params::SIM_VIO_NOISE> param_vio_noise_{this};
  ParamFloat<params::SIM_VIO_DROP_T> param_vio_drop_t_{this};
  ParamFloat<params::SIM_VIO_DROP_D> param_vio_drop_d_{this};
  ParamFloat<params::SIM_GT_RATE> param_gt_rate_{this};
  ParamFloat<params::SIM_BAT_START> param_bat_start_{this};
  ParamFloat<params::SIM_BAT_T> param_bat_t_{this};
};

}  // namespace omnindt
