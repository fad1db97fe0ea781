#pragma once
// The SITL arm as a plant: five position servos, the battery carriage, the probe's contact with
// a plane and the 6-axis F/T sensor, and what all of it does to the vehicle body.
//
// Physically smooth by construction, so that nothing alternates from one step to the next:
// - servos are second-order position loops (critically damped, ω = 2/τ, acceleration and rate
//   limited) following the command interpolated with its velocity (a first-order hold, as servo
//   drives interpolate bus commands); q̈ is the loop's own acceleration, never a finite difference;
// - the carriage is the same kind of loop along body X;
// - the contact (spring-damper normal that never pulls, stick-slip Coulomb friction through an
//   anchored tangential spring) is evaluated on `substeps` sub-steps per step, with the tip
//   moving at its analytic velocity (vehicle motion + J q̇) within the step;
// - the F/T sensor averages the wrench over its sample interval (an integrating, anti-aliased
//   sensor) and adds the payload's weight and inertia (vehicle acceleration), a drifting bias
//   and white noise;
// - the body load is the step's mean: contact through the stiff servos, the links' and the
//   carriage's motion (Newton-Euler), plus the arm's and the carriage's mass properties for the
//   vehicle's attached bodies (their weights act there).
// One forward pass of the arm model per step (ArmModel::evaluatePlant).
// Limits: servos are not deflected by contact forces; the tip is a point (no contact moments);
// the vehicle attitude is held over a step.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>

#include "arm/ArmModel.hpp"
#include "simulation/Random.hpp"

namespace omnindt::sim {

struct JointServoParams {
  double time_constant_s{0.02};  ///< lag of the position loop (ω = 2/τ, ζ = 1): a ramp trails by τ·rate
  double max_rate_rad_s{3.0};    ///< the URDF velocity limit applies too
  double max_accel_rad_s2{100.0};
};

struct CarriagePlantParams {
  double mass_kg{1.75};
  double z_m{-0.06};  ///< body Z of the battery CoM
  double x_min_m{-0.45};
  double x_max_m{0.05};
  double max_rate_m_s{0.25};
  double time_constant_s{0.05};
  double start_x_m{-0.314};
};

struct ContactPlane {
  bool enabled{false};
  Eigen::Vector3d point_ned{Eigen::Vector3d(0.7, 0.0, -1.5)};
  Eigen::Vector3d normal_ned{-Eigen::Vector3d::UnitX()};  ///< outward, into free space
  double stiffness_n_m{1e4};
  double damping_n_s_m{20.0};
  double friction_coefficient{0.0};
};

struct FtSensorPlantParams {
  double rate_hz{1000.0};          ///< output rate; each sample averages over its interval
  double force_noise_n{0.01};      ///< σ per sample at 1 kHz (white: less at a lower rate)
  double torque_noise_nm{0.0005};
  double initial_bias_n{0.3};      ///< per channel, signs from the seed; torque bias 2 % of it (N m)
  double bias_drift_n_sqrt_s{0.001};
  double full_scale_force_n{100.0};   ///< what a saturated channel reads (fault injection)
  double full_scale_torque_nm{5.0};
};

struct ArmPlantParams {
  Eigen::Isometry3d mount{Eigen::Isometry3d::Identity()};  ///< arm base in body FRD
  JointServoParams servo{};
  CarriagePlantParams carriage{};
  FtSensorPlantParams ft{};
  int substeps{4};
  double gravity_m_s2{9.80665};
  std::uint64_t seed{1};
};

/// The vehicle body at the start of a step (ground truth), NED / FRD.
struct BodyKinematics {
  Eigen::Vector3d position_m{Eigen::Vector3d::Zero()};
  Eigen::Vector3d velocity_m_s{Eigen::Vector3d::Zero()};
  Eigen::Vector3d acceleration_m_s2{Eigen::Vector3d::Zero()};
  Eigen::Quaterniond attitude{Eigen::Quaterniond::Identity()};
  Eigen::Vector3d angular_velocity_rad_s{Eigen::Vector3d::Zero()};
};

/// What the arm does to the body over the last step (body FRD).
struct ArmBodyLoad {
  Eigen::Vector3d force_n{Eigen::Vector3d::Zero()};   ///< at point, not counting weights
  Eigen::Vector3d torque_nm{Eigen::Vector3d::Zero()}; ///< pure couple
  Eigen::Vector3d point_m{Eigen::Vector3d::Zero()};   ///< the arm base
  arm::MassProperties arm{};                          ///< body frame (inertia about its CoM)
  double carriage_mass_kg{0.0};
  Eigen::Vector3d carriage_com_m{Eigen::Vector3d::Zero()};
  double carriage_x_m{0.0};
};

struct ContactTruth {
  Eigen::Vector3d force_ned_n{Eigen::Vector3d::Zero()};  ///< surface on the tip (mean of the step)
  double normal_force_n{0.0};
  Eigen::Vector3d tip_ned_m{Eigen::Vector3d::Zero()};
  Eigen::Vector3d probe_axis_ned{Eigen::Vector3d::UnitX()};  ///< approach axis, out of the tip
  double penetration_m{0.0};
  bool in_contact{false};
};

struct FtReading {
  std::uint64_t time_us{0};
  arm::Vector6 wrench{arm::Vector6::Zero()};  ///< [force; torque] in the F/T frame, raw
};

class ArmPlant {
 public:
  ArmPlant(arm::ArmModel model, const ArmPlantParams &params, const arm::JointVector &q0);

  /// Servo setpoints (clamped to the joint limits; non-finite entries keep the previous one).
  void commandJoints(const arm::JointVector &q, const arm::JointVector &qd, std::uint64_t time_us);
  void commandCarriage(double x_m);
  /// A jammed belt: the carriage stays where it is, whatever it is commanded (fault injection).
  void setCarriageStuck(bool stuck);
  bool carriageStuck() const { return carriage_stuck_; }
  void setSurface(const ContactPlane &plane);
  const ContactPlane &surface() const { return plane_; }
  /// An external force on the probe tip (world NED), e.g. a test disturbance.
  void setTipForce(const Eigen::Vector3d &force_ned) { push_ = force_ned.allFinite() ? force_ned : push_; }
  void setParams(const ArmPlantParams &params);

  /// Advances by dt from time_us with the body as it is at the start of the step. Returns true
  /// when an F/T sample was completed (see ft()).
  bool step(std::uint64_t time_us, double dt_s, const BodyKinematics &body);

  const arm::JointVector &q() const { return q_; }
  const arm::JointVector &qd() const { return qd_; }
  const arm::JointVector &effort() const { return eval_.gravity_torques; }  ///< holding torques
  const FtReading &ft() const { return ft_; }
  const ArmBodyLoad &load() const { return load_; }
  const ContactTruth &contact() const { return contact_; }
  const arm::ArmModel &model() const { return model_; }
  const ArmPlantParams &params() const { return params_; }
  double carriageX() const { return x_; }

 private:
  void stepServos(double h, double t_since_cmd, arm::JointVector &qdd);
  double stepCarriage(double h);
  Eigen::Vector3d contactForce(const Eigen::Vector3d &tip, const Eigen::Vector3d &tip_velocity, double &normal,
                               double &depth);

  arm::ArmModel model_;
  ArmPlantParams params_;
  Rng rng_;
  arm::JointVector q_, qd_, qdd_{arm::JointVector::Zero()};
  arm::JointVector q_cmd_, qd_cmd_{arm::JointVector::Zero()};
  std::uint64_t cmd_time_us_{0};
  double x_{0.0}, xd_{0.0}, x_cmd_{0.0};
  bool carriage_stuck_{false};
  ContactPlane plane_{};
  bool touching_{false};
  Eigen::Vector3d anchor_{Eigen::Vector3d::Zero()};
  Eigen::Vector3d push_{Eigen::Vector3d::Zero()};
  arm::Vector6 bias_{arm::Vector6::Zero()};
  arm::PlantEvaluation eval_{};  // at the end of the last step (= start of the next)
  bool have_eval_{false};
  Eigen::Vector3d ft_force_sum_{Eigen::Vector3d::Zero()};  // tip force (world) summed over sub-steps
  Eigen::Vector3d ft_accel_sum_{Eigen::Vector3d::Zero()};
  double ft_time_{0.0};
  std::uint64_t next_ft_us_{0};
  FtReading ft_{};
  ArmBodyLoad load_{};
  ContactTruth contact_{};
};

}  // namespace omnindt::sim
