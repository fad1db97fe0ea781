#pragma once
// arm_sim: the SITL arm (1 kHz on wq:sim, after the simulator). Five position servos (first
// order, rate limited) follow arm_joint_setpoint; the probe tip (ArmModel FK, mounting pose
// ARM_MNT_*, vehicle ground truth) meets a contact plane (spring-damper normal, stick-slip
// Coulomb friction); the F/T sensor reads contact + payload weight + bias drift + noise; the
// battery carriage moves along body X. Publishes arm_joint_state, sensor_ft_raw and
// sim_arm_body_load (which the simulator applies to the vehicle).
// Limits: servos are kinematic (contact forces do not deflect them); payload inertial forces and
// the vehicle's acceleration are not in the F/T reading; the tip is a point (no contact moments).

#include <memory>
#include <ostream>
#include <random>
#include <string>

#include "arm_controller/ArmCommon.hpp"
#include "arm/ArmModel.hpp"
#include "parameters/param.hpp"
#include "platform/module.hpp"
#include "uorb/Publication.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/topics/arm_joint_setpoint.hpp"
#include "uorb/topics/arm_joint_state.hpp"
#include "uorb/topics/battery_carriage.hpp"
#include "uorb/topics/parameter_update.hpp"
#include "uorb/topics/sensor_ft_raw.hpp"
#include "uorb/topics/sim_arm_body_load.hpp"
#include "uorb/topics/vehicle_odometry.hpp"

namespace omnindt {

class ArmSim final : public platform::ModuleBase, public platform::ScheduledWorkItem, public ModuleParams {
 public:
  static constexpr hrt_abstime kStepUs = 1000;

  explicit ArmSim(arm::ArmModel model);
  ~ArmSim() override;
  static std::unique_ptr<ArmSim> create(platform::Shell &shell, const platform::Args &args, std::string &error);
  platform::WorkItem *work_item() override { return this; }
  void print_status(std::ostream &out) const override;
  int custom_command(platform::Shell &shell, const platform::Args &args) override;

  const arm::JointVector &joints() const { return q_; }
  const sim_arm_body_load_s &load() const { return load_; }

 private:
  enum class FtFault { kNone, kNan, kStale };
  void Run() override;
  void updateParams() override;
  void readSurface();

  arm::ArmModel model_;
  arm::JointVector q_{arm::JointVector::Zero()}, qd_{arm::JointVector::Zero()}, target_{arm::JointVector::Zero()};
  arm::Pose mount_{arm::Pose::Identity()};
  bool surface_on_{false};
  Eigen::Vector3d surf_point_{Eigen::Vector3d::Zero()}, surf_normal_{-Eigen::Vector3d::UnitX()};
  bool touching_{false};
  Eigen::Vector3d anchor_{Eigen::Vector3d::Zero()};  // stick point of the friction spring (world)
  Eigen::Vector3d last_tip_{Eigen::Vector3d::Zero()};
  bool have_tip_{false};
  Eigen::Vector3d push_{Eigen::Vector3d::Zero()};  // world NED force on the probe tip
  hrt_abstime push_until_{0};
  FtFault ft_fault_{FtFault::kNone};
  arm::Vector6 bias_{arm::Vector6::Zero()};
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  double carriage_{0.0}, carriage_sp_{0.0};
  bool have_truth_{false};
  vehicle_odometry_s truth_{};
  sim_arm_body_load_s load_{};

  uORB::Subscription setpoint_sub_{ORB_ID(arm_joint_setpoint)};
  uORB::Subscription truth_sub_{ORB_ID(vehicle_ground_truth_odometry)};
  uORB::Subscription carriage_sub_{ORB_ID(battery_carriage)};
  uORB::SubscriptionInterval parameter_update_sub_{ORB_ID(parameter_update), 100000};
  uORB::Publication<arm_joint_state_s> state_pub_{ORB_ID(arm_joint_state)};
  uORB::Publication<sensor_ft_raw_s> ft_pub_{ORB_ID(sensor_ft_raw)};
  uORB::Publication<sim_arm_body_load_s> load_pub_{ORB_ID(sim_arm_body_load)};

  armmod::ArmGeometryParams arm_geometry_{this};
  ParamFloat<params::ASIM_SRV_TAU> param_srv_tau_{this};
  ParamFloat<params::ASIM_SRV_RMAX> param_srv_rmax_{this};
  ParamBool<params::ASIM_SURF_EN> param_surf_en_{this};
  ParamFloat<params::ASIM_SURF_N> param_surf_n_{this};
  ParamFloat<params::ASIM_SURF_E> param_surf_e_{this};
  ParamFloat<params::ASIM_SURF_D> param_surf_d_{this};
  ParamFloat<params::ASIM_SURF_NX> param_surf_nx_{this};
  ParamFloat<params::ASIM_SURF_NY> param_surf_ny_{this};
  ParamFloat<params::ASIM_SURF_NZ> param_surf_nz_{this};
  ParamFloat<params::ASIM_SURF_K> param_surf_k_{this};
  ParamFloat<params::ASIM_SURF_C> param_surf_c_{this};
  ParamFloat<params::ASIM_SURF_MU> param_surf_mu_{this};
  ParamFloat<params::ASIM_FT_NF> param_ft_nf_{this};
  ParamFloat<params::ASIM_FT_NT> param_ft_nt_{this};
  ParamFloat<params::ASIM_FT_BIAS_F> param_ft_bias_{this};
  ParamFloat<params::ASIM_FT_DRIFT> param_ft_drift_{this};
  ParamInt<params::ASIM_SEED> param_seed_{this};
  ParamFloat<params::ASIM_BAT_MASS> param_bat_mass_{this};
  ParamFloat<params::ASIM_BAT_X0> param_bat_x0_{this};
  ParamFloat<params::ASIM_BAT_Z> param_bat_z_{this};
  ParamFloat<params::ASIM_BAT_RATE> param_bat_rate_{this};
  ParamFloat<params::ASIM_BAT_TAU> param_bat_tau_{this};
};

}  // namespace omnindt
