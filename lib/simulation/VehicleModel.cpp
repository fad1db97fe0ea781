#include "simulation/VehicleModel.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace omnindt::sim {

namespace {

Eigen::Matrix3d parallelAxis(double m, const Eigen::Vector3d& c) {
  return m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
}

}  // namespace

VehicleModel::VehicleModel(const VehicleParams& params, const WindParams& wind) : params_(params), wind_(wind) {
  if (const Status valid = validate(params_); !valid) {
    throw std::invalid_argument(valid.error());
  }
  base_.mass_kg = params_.mass_kg;
  base_.com_m = params_.com_m;
  base_.inertia_o_kg_m2 = params_.inertia_kg_m2 + parallelAxis(params_.mass_kg, params_.com_m);
  dt_s_ = 1e-6 * static_cast<double>(params_.step_us);
  for (int i = 0; i < kRotorCount; ++i) {
    lag_up_[i] = 1.0 - std::exp(-dt_s_ / params_.rotors[i].time_constant_up_s);
    lag_down_[i] = 1.0 - std::exp(-dt_s_ / params_.rotors[i].time_constant_down_s);
  }
  for (int j = 0; j < kTiltUnitCount; ++j) {
    servo_lag_[j] = 1.0 - std::exp(-dt_s_ / params_.units[j].time_constant_s);
    axis_[j] = params_.units[j].tilt_axis.normalized();
  }
  reset(RigidBodyState{});
}

void VehicleModel::reset(const RigidBodyState& initial) {
  state_ = initial;
  state_.attitude.normalize();
  omega_.fill(0.0);
  alpha_.fill(0.0);
  alpha_drive_.fill(0.0);
  alpha_target_.fill(0.0);
  wind_.reset();
  wind_now_ = wind_.wind();
  truth_ = VehicleTruth{};
  mass_dirty_ = true;
  updateMassProperties();
  rotor_wrench_ = rotorWrench(omega_, alpha_);
  updateTruth();
}

RigidBodyState VehicleModel::restingState(double north_m, double east_m, double yaw_rad) const {
  RigidBodyState s;
  s.attitude = Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()));
  const GroundParams& g = params_.ground;
  double lowest = 0.0;
  for (int i = 0; i < g.gear_count; ++i) {
    lowest = std::max(lowest, g.gear_points_m[i].z());
  }
  // Equal load on all feet (CoM centred): each spring carries m g / n.
  double deflection = 0.0;
  if (g.gear_count > 0 && g.stiffness_n_m > 0.0) {
    deflection = body_.massProperties().mass_kg * params_.gravity_m_s2 / (g.gear_count * g.stiffness_n_m);
  }
  s.position_m = {north_m, east_m, g.ground_z_m - lowest + deflection};
  return s;
}

bool VehicleModel::setExternalWrench(int slot, const ExternalWrench& w) {
  if (slot < 0 || slot >= kMaxExternalWrenches || !w.force_n.allFinite() || !w.torque_nm.allFinite() ||
      !w.point_body_m.allFinite()) {
    ++rejections_.external_wrench;
    return false;
  }
  wrenches_[slot] = w;
  wrench_active_[slot] = true;
  return true;
}

void VehicleModel::clearExternalWrench(int slot) {
  if (slot >= 0 && slot < kMaxExternalWrenches) {
    wrench_active_[slot] = false;
  }
}

bool VehicleModel::setAttachedBody(int slot, const AttachedBody& b) {
  if (slot < 0 || slot >= kMaxAttachedBodies || !std::isfinite(b.mass_kg) || b.mass_kg < 0.0 ||
      !b.com_body_m.allFinite() || !b.inertia_com_kg_m2.allFinite()) {
    ++rejections_.attached_body;
    return false;
  }
  attached_[slot] = b;
  attached_active_[slot] = true;
  mass_dirty_ = true;
  return true;
}

bool VehicleModel::setMovingPart(int slot, const AttachedBody& b) {
  if (slot < 0 || slot >= kMaxAttachedBodies || !std::isfinite(b.mass_kg) || b.mass_kg < 0.0 ||
      !b.com_body_m.allFinite() || !b.inertia_com_kg_m2.allFinite()) {
    ++rejections_.attached_body;
    return false;
  }
  if (!is_part_[slot] && !rebuildBase(slot, &b)) {
    ++rejections_.attached_body;
    return false;
  }
  // A part that has moved by less than kPartTolerance keeps its last mass properties: the arm
  // and carriage move a little at every step, and refactoring the body's 6x6 inertia for a
  // 0.1 mm shift of a 1.5 kg arm (a 0.02 mm CoM change) costs a fifth of the step.
  const AttachedBody& current = attached_[slot];
  const bool moved = !attached_active_[slot] || current.mass_kg != b.mass_kg ||
                     (current.com_body_m - b.com_body_m).norm() > kPartTolerance_m ||
                     (current.inertia_com_kg_m2 - b.inertia_com_kg_m2).cwiseAbs().maxCoeff() > kPartInertiaTolerance;
  if (!moved) return true;
  attached_[slot] = b;
  attached_active_[slot] = true;
  mass_dirty_ = true;
  return true;
}

// The base is the described vehicle without its moving parts, each as it was when first seen.
bool VehicleModel::rebuildBase(int slot, const AttachedBody* reference) {
  MassProperties base;
  base.mass_kg = params_.mass_kg;
  Eigen::Vector3d first_moment = params_.mass_kg * params_.com_m;
  base.inertia_o_kg_m2 = params_.inertia_kg_m2 + parallelAxis(params_.mass_kg, params_.com_m);
  for (int k = 0; k < kMaxAttachedBodies; ++k) {
    const AttachedBody* r = k == slot ? reference : (is_part_[k] ? &part_reference_[k] : nullptr);
    if (!r) continue;
    base.mass_kg -= r->mass_kg;
    first_moment -= r->mass_kg * r->com_body_m;
    base.inertia_o_kg_m2 -= r->inertia_com_kg_m2 + parallelAxis(r->mass_kg, r->com_body_m);
  }
  if (!(base.mass_kg > 0.05 * params_.mass_kg)) return false;
  base.com_m = first_moment / base.mass_kg;
  // About the base's own CoM the inertia must stay positive definite.
  const Eigen::Matrix3d about_com = base.inertia_o_kg_m2 - parallelAxis(base.mass_kg, base.com_m);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(about_com, Eigen::EigenvaluesOnly);
  if (!(eig.eigenvalues().minCoeff() > 0.0)) return false;
  base_ = base;
  if (reference) {
    part_reference_[slot] = *reference;
    is_part_[slot] = true;
  }
  return true;
}

void VehicleModel::clearAttachedBody(int slot) {
  if (slot >= 0 && slot < kMaxAttachedBodies && attached_active_[slot]) {
    attached_active_[slot] = false;
    mass_dirty_ = true;
  }
}

void VehicleModel::setRotorSpeeds(const std::array<double, kRotorCount>& omega) {
  for (int i = 0; i < kRotorCount; ++i) {
    omega_[i] = std::isfinite(omega[i]) ? std::clamp(omega[i], 0.0, params_.rotors[i].max_speed_rad_s) : 0.0;
  }
  rotor_wrench_ = rotorWrench(omega_, alpha_);
  updateTruth();
}

void VehicleModel::setTiltAngles(const std::array<double, kTiltUnitCount>& alpha) {
  for (int j = 0; j < kTiltUnitCount; ++j) {
    const TiltUnitParams& u = params_.units[j];
    alpha_[j] = std::isfinite(alpha[j]) ? std::clamp(alpha[j], u.angle_min_rad, u.angle_max_rad) : alpha_[j];
    alpha_drive_[j] = alpha_target_[j] = alpha_[j];
  }
  rotor_wrench_ = rotorWrench(omega_, alpha_);
  updateTruth();
}

void VehicleModel::updateMassProperties() {
  if (!mass_dirty_) {
    return;
  }
  MassProperties mp = base_;
  Eigen::Vector3d first_moment = base_.mass_kg * base_.com_m;
  for (int k = 0; k < kMaxAttachedBodies; ++k) {
    if (!attached_active_[k]) {
      continue;
    }
    const AttachedBody& b = attached_[k];
    mp.mass_kg += b.mass_kg;
    first_moment += b.mass_kg * b.com_body_m;
    mp.inertia_o_kg_m2 += b.inertia_com_kg_m2 + parallelAxis(b.mass_kg, b.com_body_m);
  }
  mp.com_m = first_moment / mp.mass_kg;
  body_.setMassProperties(mp);
  mass_dirty_ = false;
}

BodyWrench VehicleModel::rotorWrench(const std::array<double, kRotorCount>& omega,
                                     const std::array<double, kTiltUnitCount>& alpha) const {
  std::array<Eigen::Matrix3d, kTiltUnitCount> rot;
  for (int j = 0; j < kTiltUnitCount; ++j) {
    rot[j] = Eigen::AngleAxisd(alpha[j], axis_[j]).toRotationMatrix();
  }
  BodyWrench w;
  for (int i = 0; i < kRotorCount; ++i) {
    const RotorParams& r = params_.rotors[i];
    const int j = r.tilt_unit;
    const Eigen::Vector3d dir = -rot[j].col(2);  // R * (0, 0, -1)
    const Eigen::Vector3d hub = params_.units[j].pivot_m + rot[j] * (r.position_m - params_.units[j].pivot_m);
    const double thrust = r.thrust_efficiency * r.thrust_coefficient * omega[i] * omega[i];
    const Eigen::Vector3d f = thrust * dir;
    w.force_n += f;
    w.torque_nm += hub.cross(f) - (r.spin_direction * r.moment_ratio_m * thrust) * dir;
  }
  return w;
}

VehicleModel::Evaluation VehicleModel::evaluate(const RigidBodyState& s) const {
  const MassProperties& mp = body_.massProperties();
  const Eigen::Matrix3d r_wb = s.attitude.toRotationMatrix();  // body -> world
  Evaluation e;
  BodyWrench& w = e.wrench;
  w = rotor_wrench_;

  // Gravity on the total CoM (including attached bodies).
  const Eigen::Vector3d weight_body = r_wb.transpose() * Eigen::Vector3d(0.0, 0.0, mp.mass_kg * params_.gravity_m_s2);
  w.force_n += weight_body;
  w.torque_nm += mp.com_m.cross(weight_body);

  // Body drag on the air-relative velocity (body axes, per-axis coefficients).
  const DragParams& d = params_.drag;
  const Eigen::Vector3d v_air = r_wb.transpose() * (s.velocity_m_s - wind_now_);
  w.force_n -= d.linear_n_s_m.cwiseProduct(v_air) + d.quadratic_n_s2_m2.cwiseProduct(v_air.cwiseAbs().cwiseProduct(v_air));
  w.torque_nm -= d.angular_nm_s_rad.cwiseProduct(s.angular_velocity_rad_s);

  // Ground: unilateral spring-damper per foot, regularised Coulomb friction in the plane.
  const GroundParams& g = params_.ground;
  if (g.enabled) {
    for (int i = 0; i < g.gear_count; ++i) {
      const Eigen::Vector3d& foot = g.gear_points_m[i];
      const Eigen::Vector3d lever_w = r_wb * foot;
      const double depth = s.position_m.z() + lever_w.z() - g.ground_z_m;
      if (!(depth > 0.0)) {
        continue;
      }
      const Eigen::Vector3d v_foot = s.velocity_m_s + r_wb * s.angular_velocity_rad_s.cross(foot);
      const double c = (v_foot.z() > 0.0 ? g.damping_n_s_m : g.rebound_damping_n_s_m) *
                       (depth < g.damping_depth_m ? depth / g.damping_depth_m : 1.0);
      const double normal = g.stiffness_n_m * depth + c * v_foot.z();
      ++e.contacts;
      if (!(normal > 0.0)) {
        continue;  // separating faster than the spring pushes: the ground never pulls
      }
      Eigen::Vector3d f_w(-g.friction_damping_n_s_m * v_foot.x(), -g.friction_damping_n_s_m * v_foot.y(), -normal);
      const double tangential = std::hypot(f_w.x(), f_w.y());
      const double limit = g.friction_coefficient * normal;
      if (tangential > limit) {
        f_w.head<2>() *= limit / tangential;
      }
      e.ground_force_ned += f_w;
      const Eigen::Vector3d f_b = r_wb.transpose() * f_w;
      w.force_n += f_b;
      w.torque_nm += foot.cross(f_b);
    }
  }

  // External wrenches at body points.
  for (int k = 0; k < kMaxExternalWrenches; ++k) {
    if (!wrench_active_[k]) {
      continue;
    }
    const ExternalWrench& x = wrenches_[k];
    const bool world = (x.frame == WrenchFrame::kWorld);
    const Eigen::Vector3d f_b = world ? Eigen::Vector3d(r_wb.transpose() * x.force_n) : x.force_n;
    const Eigen::Vector3d t_b = world ? Eigen::Vector3d(r_wb.transpose() * x.torque_nm) : x.torque_nm;
    w.force_n += f_b;
    w.torque_nm += x.point_body_m.cross(f_b) + t_b;
  }
  return e;
}

bool VehicleModel::setServoStuck(int unit, bool stuck) {
  if (unit < 0 || unit >= kTiltUnitCount) return false;
  servo_stuck_[static_cast<size_t>(unit)] = stuck;
  return true;
}

void VehicleModel::step(const ActuatorCommand& cmd) {
  // Motors: exact discretisation of the first-order lag, separate up/down constants.
  for (int i = 0; i < kRotorCount; ++i) {
    const RotorParams& r = params_.rotors[i];
    double u = cmd.motors[i];
    if (std::isinf(u)) {
      ++rejections_.motor_command;
    }
    u = std::isfinite(u) ? std::clamp(u, 0.0, 1.0) : 0.0;
    const double target =
        (params_.motor_mapping == MotorCommandMapping::kThrustLinear ? std::sqrt(u) : u) * r.max_speed_rad_s;
    omega_[i] += (target - omega_[i]) * (target > omega_[i] ? lag_up_[i] : lag_down_[i]);
  }
  // Servos: first-order towards the target, step clipped by the rate limit, range clamped.
  for (int j = 0; j < kTiltUnitCount; ++j) {
    const TiltUnitParams& p = params_.units[j];
    const double s = cmd.servos[j];
    if (std::isfinite(s)) {
      const double c = std::clamp(s, -1.0, 1.0);
      const double angle = p.servo_min_rad + 0.5 * (c + 1.0) * (p.servo_max_rad - p.servo_min_rad);
      alpha_target_[j] = std::clamp(angle, p.angle_min_rad, p.angle_max_rad);
    } else {
      ++rejections_.servo_command;
    }
    if (servo_stuck_[j]) continue;  // a seized servo: motor and output side stay where they are
    // The motor side lags and is rate limited; the output follows it through the gear play.
    const double max_step = p.rate_limit_rad_s * dt_s_;
    const double delta = std::clamp((alpha_target_[j] - alpha_drive_[j]) * servo_lag_[j], -max_step, max_step);
    alpha_drive_[j] = std::clamp(alpha_drive_[j] + delta, p.angle_min_rad, p.angle_max_rad);
    const double half_play = 0.5 * p.backlash_rad;
    alpha_[j] = std::clamp(alpha_[j], alpha_drive_[j] - half_play, alpha_drive_[j] + half_play);
  }
  rotor_wrench_ = rotorWrench(omega_, alpha_);

  const double t_s = 1e-6 * static_cast<double>(truth_.time_us);
  wind_now_ = wind_.update(t_s, dt_s_);
  updateMassProperties();

  body_.step(state_, dt_s_, [this](const RigidBodyState& s) { return evaluate(s).wrench; });
  truth_.time_us += params_.step_us;
  updateTruth();
}

void VehicleModel::updateTruth() {
  const Evaluation e = evaluate(state_);
  const RigidBodyAcceleration acc = body_.acceleration(state_, e.wrench);
  truth_.body = state_;
  truth_.acceleration_ned_m_s2 = acc.linear_m_s2;
  truth_.angular_acceleration_rad_s2 = acc.angular_rad_s2;
  truth_.specific_force_body_m_s2 =
      state_.attitude.conjugate() * (acc.linear_m_s2 - Eigen::Vector3d(0.0, 0.0, params_.gravity_m_s2));
  truth_.wind_ned_m_s = wind_now_;
  truth_.ground_force_ned_n = e.ground_force_ned;
  truth_.gear_contacts = e.contacts;
  truth_.rotor_speed_rad_s = omega_;
  for (int i = 0; i < kRotorCount; ++i) {
    const RotorParams& r = params_.rotors[i];
    truth_.rotor_thrust_n[i] = r.thrust_efficiency * r.thrust_coefficient * omega_[i] * omega_[i];
  }
  truth_.tilt_angle_rad = alpha_;
  truth_.rotor_wrench_body = rotor_wrench_;
  truth_.mass = body_.massProperties();
}

}  // namespace omnindt::sim
