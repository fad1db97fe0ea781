#include "simulation/ArmPlant.hpp"

#include <algorithm>
#include <cmath>

namespace omnindt::sim {

using arm::JointVector;
using arm::Vector6;
using Eigen::Vector3d;

namespace {
// A command older than this is held, not extrapolated with its velocity (a silent controller).
constexpr double kCommandHoldS = 0.01;
}  // namespace

ArmPlant::ArmPlant(arm::ArmModel model, const ArmPlantParams &params, const JointVector &q0)
    : model_(std::move(model)), params_(params), rng_(params.seed * 7919u + 17u) {
  const arm::JointLimits &lim = model_.limits();
  q_ = q0.cwiseMax(lim.lower).cwiseMin(lim.upper);
  qd_.setZero();
  q_cmd_ = q_;
  x_ = x_cmd_ = std::clamp(params_.carriage.start_x_m, params_.carriage.x_min_m, params_.carriage.x_max_m);
  const double b = params_.ft.initial_bias_n;
  for (int i = 0; i < 6; ++i) bias_[i] = (rng_.uniform() < 0.5 ? -1.0 : 1.0) * (i < 3 ? b : 0.02 * b);
}

void ArmPlant::setParams(const ArmPlantParams &params) {
  const std::uint64_t seed = params_.seed;
  params_ = params;
  params_.seed = seed;  // the noise stream continues
  params_.substeps = std::max(1, params_.substeps);
}

void ArmPlant::commandJoints(const JointVector &q, const JointVector &qd, std::uint64_t time_us) {
  const arm::JointLimits &lim = model_.limits();
  for (int i = 0; i < arm::kJoints; ++i) {
    if (!std::isfinite(q[i])) continue;
    q_cmd_[i] = std::clamp(q[i], lim.lower[i], lim.upper[i]);
    qd_cmd_[i] = std::isfinite(qd[i]) ? std::clamp(qd[i], -lim.velocity[i], lim.velocity[i]) : 0.0;
  }
  cmd_time_us_ = time_us;
}

void ArmPlant::commandCarriage(double x_m) {
  if (std::isfinite(x_m)) x_cmd_ = std::clamp(x_m, params_.carriage.x_min_m, params_.carriage.x_max_m);
}

void ArmPlant::setSurface(const ContactPlane &plane) {
  if (!plane.point_ned.allFinite() || !plane.normal_ned.allFinite() || plane.normal_ned.norm() < 1e-6 ||
      !(plane.stiffness_n_m > 0.0) || !(plane.damping_n_s_m >= 0.0) || !(plane.friction_coefficient >= 0.0)) {
    return;  // refused: the previous surface stays
  }
  const bool moved = plane.point_ned != plane_.point_ned || plane.normal_ned != plane_.normal_ned;
  plane_ = plane;
  plane_.normal_ned.normalize();
  if (moved || !plane_.enabled) touching_ = false;
}

// Critically damped position loop towards the command interpolated with its velocity.
void ArmPlant::stepServos(double h, double t_since_cmd, JointVector &qdd) {
  const arm::JointLimits &lim = model_.limits();
  const JointServoParams &s = params_.servo;
  const double w = 2.0 / std::max(s.time_constant_s, 1e-4);
  const double hold = std::clamp(t_since_cmd, 0.0, kCommandHoldS);
  for (int i = 0; i < arm::kJoints; ++i) {
    const double target = std::clamp(q_cmd_[i] + qd_cmd_[i] * hold, lim.lower[i], lim.upper[i]);
    const double vmax = std::min(s.max_rate_rad_s, lim.velocity[i]);
    double a = std::clamp(w * w * (target - q_[i]) - 2.0 * w * qd_[i], -s.max_accel_rad_s2, s.max_accel_rad_s2);
    double v = std::clamp(qd_[i] + a * h, -vmax, vmax);
    double q = q_[i] + 0.5 * (qd_[i] + v) * h;
    if (q < lim.lower[i] || q > lim.upper[i]) {  // a mechanical stop: the joint stops there
      q = std::clamp(q, lim.lower[i], lim.upper[i]);
      v = 0.0;
    }
    qdd[i] = (v - qd_[i]) / h;  // the acceleration the integration applied
    qd_[i] = v;
    q_[i] = q;
  }
}

void ArmPlant::setCarriageStuck(bool stuck) {
  carriage_stuck_ = stuck;
  if (stuck) xd_ = 0.0;
}

double ArmPlant::stepCarriage(double h) {
  const CarriagePlantParams &c = params_.carriage;
  if (carriage_stuck_) return 0.0;
  const double w = 2.0 / std::max(c.time_constant_s, 1e-4);
  const double a = w * w * (x_cmd_ - x_) - 2.0 * w * xd_;
  const double v = std::clamp(xd_ + a * h, -c.max_rate_m_s, c.max_rate_m_s);
  const double applied = (v - xd_) / h;
  x_ = std::clamp(x_ + 0.5 * (xd_ + v) * h, c.x_min_m, c.x_max_m);
  xd_ = v;
  return applied;
}

Vector3d ArmPlant::contactForce(const Vector3d &tip, const Vector3d &tip_velocity, double &normal, double &depth) {
  normal = 0.0;
  depth = 0.0;
  const double s = (tip - plane_.point_ned).dot(plane_.normal_ned);
  if (!plane_.enabled || !(s < 0.0)) {
    touching_ = false;
    return Vector3d::Zero();
  }
  depth = -s;
  const double k = plane_.stiffness_n_m;
  normal = std::max(0.0, k * depth - plane_.damping_n_s_m * tip_velocity.dot(plane_.normal_ned));
  if (!touching_) anchor_ = tip;
  touching_ = true;
  Vector3d slip = tip - anchor_;
  slip -= slip.dot(plane_.normal_ned) * plane_.normal_ned;
  Vector3d tangential = -k * slip;
  const double limit = plane_.friction_coefficient * normal;
  const double magnitude = tangential.norm();
  if (magnitude > limit) {  // sliding: the anchor follows, friction at mu F_n
    const Vector3d direction = magnitude > 0.0 ? Vector3d(slip / slip.norm()) : Vector3d::Zero();
    tangential = -limit * direction;
    anchor_ = tip - (limit / k) * direction;
  }
  return normal * plane_.normal_ned + tangential;
}

bool ArmPlant::step(std::uint64_t time_us, double dt, const BodyKinematics &body) {
  const Eigen::Matrix3d r_wb = body.attitude.normalized().toRotationMatrix();
  const Eigen::Matrix3d &r_mount = params_.mount.linear();
  const Eigen::Matrix3d r_world_base = r_wb * r_mount;
  const Vector3d g_base = r_world_base.transpose() * Vector3d(0.0, 0.0, params_.gravity_m_s2);
  if (!have_eval_) {
    model_.evaluatePlant(q_, qd_, JointVector::Zero(), g_base, Vector6::Zero(), eval_);
    have_eval_ = true;
    next_ft_us_ = time_us + static_cast<std::uint64_t>(std::llround(1e6 / params_.ft.rate_hz));
  }
  // The tip over the step: from the last evaluation, moving at its analytic velocity.
  const Vector3d tip_body = params_.mount * eval_.tool_pose.translation();
  const Vector3d tip_rate_body = r_mount * eval_.tip_velocity;
  const Vector3d tip0 = body.position_m + r_wb * tip_body;
  const Vector3d tip_velocity = body.velocity_m_s + r_wb * (body.angular_velocity_rad_s.cross(tip_body) + tip_rate_body);

  const int n = std::max(1, params_.substeps);
  const double h = dt / n;
  const double since_cmd = cmd_time_us_ != 0 && time_us >= cmd_time_us_ ? 1e-6 * static_cast<double>(time_us - cmd_time_us_) : 0.0;
  JointVector qd_sum = JointVector::Zero(), qdd_sum = JointVector::Zero(), qdd;
  Vector3d force_sum = Vector3d::Zero();
  double normal_sum = 0.0, carriage_acc_sum = 0.0, depth = 0.0;
  for (int k = 0; k < n; ++k) {
    stepServos(h, since_cmd + (k + 1) * h, qdd);
    qd_sum += qd_;
    qdd_sum += qdd;
    carriage_acc_sum += stepCarriage(h);
    double normal = 0.0;
    const Vector3d f = contactForce(tip0 + tip_velocity * ((k + 0.5) * h), tip_velocity, normal, depth);
    force_sum += f;
    normal_sum += normal;
    ft_force_sum_ += (f + push_) * h;
    ft_accel_sum_ += body.acceleration_m_s2 * h;
    ft_time_ += h;
  }
  const Vector3d f_mean = force_sum / n;

  contact_.force_ned_n = f_mean;
  contact_.normal_force_n = normal_sum / n;
  contact_.tip_ned_m = tip0 + tip_velocity * dt;
  contact_.probe_axis_ned = r_world_base * eval_.tool_pose.linear().col(0);
  contact_.penetration_m = depth;
  contact_.in_contact = depth > 0.0;

  // The step's mean motion and contact, transmitted to the arm base (weights excluded: the
  // vehicle carries them as attached masses).
  Vector6 tool_wrench;
  tool_wrench << r_world_base.transpose() * (f_mean + push_), Vector3d::Zero();
  // The composite inertia and the holding torques move slowly: made with each F/T sample.
  const std::uint64_t end_us = time_us + static_cast<std::uint64_t>(std::llround(dt * 1e6));
  const bool sample_due = end_us >= next_ft_us_ && ft_time_ > 0.0;
  model_.evaluatePlant(q_, qd_sum / n, qdd_sum / n, g_base, tool_wrench, eval_, sample_due);
  const arm::MassProperties &arm = eval_.composite;
  const Vector3d weight = arm.mass * g_base;
  const Vector3d force_base = eval_.reaction.head<3>() - weight;
  const Vector3d moment_base = eval_.reaction.tail<3>() - arm.com.cross(weight);
  load_.point_m = params_.mount.translation();
  load_.force_n = r_mount * force_base;
  load_.torque_nm = r_mount * moment_base;
  // The carriage accelerating along body X pushes the body the other way, at its CoM.
  const CarriagePlantParams &c = params_.carriage;
  load_.carriage_mass_kg = c.mass_kg;
  load_.carriage_x_m = x_;
  load_.carriage_com_m = Vector3d(x_, 0.0, c.z_m);
  const Vector3d f_carriage(-c.mass_kg * carriage_acc_sum / n, 0.0, 0.0);
  load_.force_n += f_carriage;
  load_.torque_nm += (load_.carriage_com_m - load_.point_m).cross(f_carriage);
  load_.arm.mass = arm.mass;
  load_.arm.com = params_.mount * arm.com;
  if (sample_due) load_.arm.inertia = r_mount * arm.inertia * r_mount.transpose();

  // The F/T sensor: the interval's mean wrench, with the payload's weight and inertia.
  if (!sample_due) return false;
  const Eigen::Matrix3d r_world_ft = r_world_base * eval_.ft_pose.linear();
  const Vector3d f_ft = r_world_ft.transpose() * (ft_force_sum_ / ft_time_);
  const Vector3d tip_in_ft = eval_.ft_pose.inverse() * eval_.tool_pose.translation();
  const Vector3d apparent_gravity =
      r_world_ft.transpose() * (Vector3d(0.0, 0.0, params_.gravity_m_s2) - ft_accel_sum_ / ft_time_);
  const arm::MassProperties &payload = model_.ftPayload();
  const FtSensorPlantParams &p = params_.ft;
  const double drift = p.bias_drift_n_sqrt_s * std::sqrt(ft_time_);
  Vector6 raw;
  raw.head<3>() = f_ft + payload.mass * apparent_gravity;
  raw.tail<3>() = tip_in_ft.cross(f_ft) + payload.com.cross(payload.mass * apparent_gravity);
  // The noise figures are per sample at 1 kHz: a sensor that averages over a longer interval
  // has less (white noise: sigma scales with the square root of the rate).
  const double noise_scale = std::sqrt(std::min(1.0, 1e-3 / ft_time_));
  for (int i = 0; i < 6; ++i) {
    bias_[i] += (i < 3 ? drift : 0.02 * drift) * rng_.normal();
    raw[i] += bias_[i] + noise_scale * (i < 3 ? p.force_noise_n : p.torque_noise_nm) * rng_.normal();
  }
  ft_.time_us = end_us;
  ft_.wrench = raw;
  ft_force_sum_.setZero();
  ft_accel_sum_.setZero();
  ft_time_ = 0.0;
  const auto period = static_cast<std::uint64_t>(std::llround(1e6 / std::max(p.rate_hz, 1.0)));
  next_ft_us_ += period;
  if (next_ft_us_ <= end_us) next_ft_us_ = end_us + period;
  return true;
}

}  // namespace omnindt::sim
