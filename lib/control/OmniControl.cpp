#include "control/OmniControl.hpp"

#include <algorithm>
#include <cmath>

namespace omnindt::control {
namespace {

bool finite(const Eigen::Quaterniond &q) { return q.coeffs().allFinite(); }

double clampd(double v, double lo, double hi) { return std::min(std::max(v, lo), hi); }

// Anti-windup: may the integrator on this axis grow by `delta`? Not if the allocator left
// force (or torque) unproduced in the direction the integrator pushes.
bool mayIntegrate(double delta, double unallocated, double threshold) {
  return !(std::abs(unallocated) > threshold && delta * unallocated > 0.0);
}

// The unit contact axis, or zero (none, or malformed).
Eigen::Vector3d contactAxis(const Setpoint &sp) {
  const double n = sp.compliant_axis.norm();
  return n > 0.5 && n < 1.5 ? Eigen::Vector3d(sp.compliant_axis / n) : Eigen::Vector3d::Zero();
}

// The unit contact axis along which feedback yields, or zero (none, or a malformed request).
Eigen::Vector3d compliantAxis(const Setpoint &sp) {
  const bool usable = std::isfinite(sp.compliant_scale) && sp.compliant_scale >= 0.0 && sp.compliant_scale < 1.0;
  return usable ? contactAxis(sp) : Eigen::Vector3d::Zero();
}

// The axis along which the arm measures the base, or zero (no measurement, or malformed).
Eigen::Vector3d measuredAxis(const Setpoint &sp) {
  const bool usable = sp.contact_measured && std::isfinite(sp.contact_offset_m) && std::isfinite(sp.contact_rate_m_s);
  return usable ? contactAxis(sp) : Eigen::Vector3d::Zero();
}

}  // namespace

Eigen::Vector3d attitudeRateSetpoint(const Eigen::Quaterniond &q, const Eigen::Quaterniond &q_sp,
                                       const Eigen::Vector3d &gain, const Eigen::Vector3d &max_rate) {
  Eigen::Quaterniond qe = q.conjugate() * q_sp;
  qe.normalize();
  const double sign = qe.w() >= 0.0 ? 1.0 : -1.0;  // shortest rotation
  Eigen::Vector3d rate = 2.0 * sign * gain.cwiseProduct(qe.vec());
  for (int k = 0; k < 3; ++k) {
    rate(k) = clampd(rate(k), -max_rate(k), max_rate(k));
  }
  return rate;
}

bool OmniController::update(const VehicleEstimate &est, const Setpoint &sp, const Eigen::Vector3d &external_force_body,
                            const Eigen::Vector3d &external_torque_body, const Eigen::Matrix<double, 6, 1> &unallocated,
                            double dt, Output &out) {
  if (!(dt > 0.0) || !std::isfinite(dt) || !est.position.allFinite() || !est.velocity.allFinite() ||
      !est.angular_acceleration.allFinite() || !finite(est.attitude) || !est.angular_velocity.allFinite() ||
      !finite(sp.attitude) || !sp.compliant_axis.allFinite() || !external_force_body.allFinite() ||
      !external_torque_body.allFinite() ||
      !unallocated.allFinite()) {
    return false;
  }
  // A setpoint with neither position nor velocity on an axis holds velocity zero on it.
  Output o;
  const Eigen::Matrix3d R = est.attitude.normalized().toRotationMatrix();  // body -> NED

  // Position P -> velocity setpoint (with feed-forward), limited.
  Eigen::Vector3d position_feedback = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k) {
    if (std::isfinite(sp.position(k))) position_feedback(k) = pos_.pos_p(k) * (sp.position(k) - est.position(k));
    o.velocity_setpoint(k) = std::isfinite(sp.velocity(k)) ? sp.velocity(k) : 0.0;
  }
  // Along a contact axis the arm measures the base against the surface: fly on that there.
  const Eigen::Vector3d measured = measuredAxis(sp);
  Eigen::Vector3d velocity = est.velocity;
  if (!measured.isZero()) {
    const double gain = measured.dot(pos_.pos_p.cwiseProduct(measured));
    position_feedback += (gain * -sp.contact_offset_m - position_feedback.dot(measured)) * measured;
    velocity += (sp.contact_rate_m_s - velocity.dot(measured)) * measured;
  }
  // The yield guards the force from estimate noise; the arm's measurement has none to speak of.
  const Eigen::Vector3d axis = measured.isZero() ? compliantAxis(sp) : Eigen::Vector3d::Zero();
  const double yield = 1.0 - sp.compliant_scale;
  position_feedback -= yield * position_feedback.dot(axis) * axis;
  o.velocity_setpoint += position_feedback;
  const double vxy = o.velocity_setpoint.head<2>().norm();
  if (vxy > pos_.max_speed_xy) {
    o.velocity_setpoint.head<2>() *= pos_.max_speed_xy / vxy;
  }
  o.velocity_setpoint.z() = clampd(o.velocity_setpoint.z(), -pos_.max_speed_up, pos_.max_speed_down);

  // Velocity PID -> acceleration setpoint (NED). The D term acts on the filtered derivative of
  // the measured velocity (not of the error: a setpoint step must not kick).
  const double hz = 1.0 / dt;
  if (derivative_sample_hz_ <= 0.0 || std::abs(hz - derivative_sample_hz_) > 0.1 * derivative_sample_hz_) {
    derivative_sample_hz_ = hz;
    velocity_derivative_.setCutoff(hz, pos_.velocity_derivative_cutoff_hz);
  }
  const Eigen::Vector3d velocity_rate =
      have_prev_velocity_ ? Eigen::Vector3d((velocity - prev_velocity_) / dt) : Eigen::Vector3d::Zero();
  if (!have_prev_velocity_) velocity_derivative_.reset(Eigen::Vector3d::Zero());
  const Eigen::Vector3d acceleration = velocity_derivative_.apply(velocity_rate);
  prev_velocity_ = velocity;
  have_prev_velocity_ = true;
  Eigen::Vector3d vel_err = o.velocity_setpoint - velocity;
  vel_err -= yield * vel_err.dot(axis) * axis;
  const Eigen::Vector3d unalloc_force_world = R * unallocated.head<3>();
  const double force_threshold = 0.05 * vehicle_.mass_kg;  // ignore numerical dust
  Eigen::Vector3d acc = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k) {
    const double delta = pos_.vel_i(k) * vel_err(k) * dt;
    // The integrator pushes force along +delta (world); the unallocated force is in newtons.
    if (mayIntegrate(delta, unalloc_force_world(k), force_threshold)) {
      vel_int_(k) = clampd(vel_int_(k) + delta, -pos_.integrator_limit, pos_.integrator_limit);
    }
    acc(k) = pos_.vel_p(k) * vel_err(k) + vel_int_(k) - pos_.vel_d(k) * acceleration(k) +
             (std::isfinite(sp.acceleration(k)) ? sp.acceleration(k) : 0.0);
  }
  const double axy = acc.head<2>().norm();
  if (axy > pos_.max_accel_xy) {
    acc.head<2>() *= pos_.max_accel_xy / axy;
  }
  acc.z() = clampd(acc.z(), -pos_.max_accel_z, pos_.max_accel_z);
  o.acceleration_setpoint = acc;

  // Force: m (a - g) in NED, minus what external bodies already push, into the body frame.
  const Eigen::Vector3d gravity(0.0, 0.0, vehicle_.gravity);
  const Eigen::Vector3d force_world = vehicle_.mass_kg * (acc - gravity);
  o.force_body = R.transpose() * force_world - external_force_body;

  // Attitude P -> rate setpoint -> rate PID -> torque (with gyroscopic feed-forward).
  o.rate_setpoint = attitudeRateSetpoint(est.attitude, sp.attitude, att_.att_p, att_.max_rate);
  const Eigen::Vector3d &w = est.angular_velocity;
  const Eigen::Vector3d rate_err = o.rate_setpoint - w;
  const Eigen::Vector3d &rate_deriv = est.angular_acceleration;
  const Eigen::Vector3d J = vehicle_.inertia_kg_m2;
  Eigen::Vector3d ang_acc;
  for (int k = 0; k < 3; ++k) {
    const double delta = att_.rate_i(k) * rate_err(k) * dt;
    if (mayIntegrate(delta, unallocated(3 + k), 1e-3)) {
      rate_int_(k) = clampd(rate_int_(k) + delta, -att_.integrator_limit, att_.integrator_limit);
    }
    ang_acc(k) = att_.rate_p(k) * rate_err(k) + rate_int_(k) - att_.rate_d(k) * rate_deriv(k);
  }
  o.torque_body = J.cwiseProduct(ang_acc) + w.cross(J.cwiseProduct(w)) - external_torque_body;
  o.velocity_integral = vel_int_;
  o.rate_integral = rate_int_;
  out = o;
  return true;
}

}  // namespace omnindt::control
