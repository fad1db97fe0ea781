#include "simulation/Imu.hpp"

#include <algorithm>
#include <cmath>

namespace omnindt::sim {

ImuModel::ImuModel(const ImuParams& params) : params_(params), rng_(params.seed) {
  const double rate = (std::isfinite(params_.rate_hz) && params_.rate_hz > 0.0) ? params_.rate_hz : 400.0;
  period_us_ = static_cast<std::uint32_t>(std::max(1.0, std::round(1e6 / rate)));
  for (int i = 0; i < 3; ++i) {
    gyro_bias_[i] = params_.gyro.constant_bias[i] + params_.gyro.turn_on_bias_sigma * rng_.normal();
    accel_bias_[i] = params_.accel.constant_bias[i] + params_.accel.turn_on_bias_sigma * rng_.normal();
  }
  for (int i = 0; i < kRotorCount; ++i) {  // rotors start out of phase
    phase_[i] = 2.0 * std::numbers::pi * rng_.uniform();
    phase_sin_[i] = std::sin(phase_[i]);
    phase_cos_[i] = std::cos(phase_[i]);
  }
  for (Eigen::Vector3d& a : params_.vibration.tilt_axis) {
    if (a.norm() > 1e-9) a.normalize();
  }
}

Eigen::Vector3d ImuModel::measure(const Eigen::Vector3d& truth, const ImuAxisNoise& n, Eigen::Vector3d& bias,
                                  double dt) {
  const double white = n.noise_density / std::sqrt(dt);  // density·√(sample rate)
  const double walk = n.bias_random_walk * std::sqrt(dt);
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) {
    bias[i] += walk * rng_.normal();
    out[i] = truth[i] + bias[i] + white * rng_.normal();
    if (n.range > 0.0) {
      out[i] = std::clamp(out[i], -n.range, n.range);
    }
  }
  return out;
}

// ∫ a (cos φ(t) e1 + sin φ(t) e2) dt over the step with φ advancing at the rotor speed: exact,
// so a rotor tone above the IMU's Nyquist rate is attenuated as a real integrating IMU does.
void ImuModel::integrateVibration(const VehicleTruth& truth, double dt, Eigen::Vector3d& dv, Eigen::Vector3d& dtheta) {
  const ImuVibration& v = params_.vibration;
  if (v.accel_m_s2 == 0.0 && v.gyro_rad_s == 0.0) return;
  // Each tilt unit's rotor plane, once per step: its tilt axis and the axis across it.
  std::array<Eigen::Vector3d, kTiltUnitCount> across;
  for (int j = 0; j < kTiltUnitCount; ++j) across[j].setZero();
  std::array<bool, kTiltUnitCount> have{};
  for (int i = 0; i < kRotorCount; ++i) {
    const double w = 0.5 * (truth.rotor_speed_rad_s[i] + last_speed_[i]);
    last_speed_[i] = truth.rotor_speed_rad_s[i];
    // sin and cos of the phase are carried from step to step: one sincos per rotor and step.
    const double phi1 = std::fmod(phase_[i] + w * dt, 2.0 * std::numbers::pi);
    const double s0 = phase_sin_[i], c0 = phase_cos_[i];
    const double s1 = std::sin(phi1), c1 = std::cos(phi1);
    phase_[i] = phi1;
    phase_sin_[i] = s1;
    phase_cos_[i] = c1;
    const double s = (w / v.max_speed_rad_s) * (w / v.max_speed_rad_s);
    if (s <= 0.0) continue;
    double ic = 0.0, is = 0.0;  // ∫cos φ dt, ∫sin φ dt
    if (w * dt > 1e-6) {
      ic = (s1 - s0) / w;
      is = (c0 - c1) / w;
    } else {
      ic = c0 * dt;
      is = s0 * dt;
    }
    const int j = std::clamp(v.unit[i], 0, kTiltUnitCount - 1);
    const Eigen::Vector3d& e1 = v.tilt_axis[i];
    if (!have[j]) {
      // t(α) = cos α (−Z) + sin α (a × −Z); across = t × a.
      const Eigen::Vector3d minus_z(0.0, 0.0, -1.0);
      const double a = truth.tilt_angle_rad[j];
      const Eigen::Vector3d t = std::cos(a) * minus_z + std::sin(a) * e1.cross(minus_z);
      across[j] = t.cross(e1);
      have[j] = true;
    }
    const Eigen::Vector3d shake = ic * e1 + is * across[j];
    dv += (v.accel_m_s2 * s) * shake;
    dtheta += (v.gyro_rad_s * s) * shake;
  }
}

bool ImuModel::update(const VehicleTruth& truth, ImuSample& out) {
  const double g = params_.gravity_m_s2;
  if (!started_) {
    // No previous state: the instantaneous rate and specific force stand for the first interval.
    started_ = true;
    last_us_ = truth.time_us;
    last_q_ = truth.body.attitude;
    last_v_ = truth.body.velocity_m_s;
    last_speed_ = truth.rotor_speed_rad_s;
    next_us_ = truth.time_us + period_us_;
    const double dt = 1e-6 * period_us_;
    out.timestamp_us = truth.time_us;
    out.dt_s = dt;
    out.gyro_rad_s = measure(truth.body.angular_velocity_rad_s, params_.gyro, gyro_bias_, dt);
    out.accel_m_s2 = measure(truth.specific_force_body_m_s2, params_.accel, accel_bias_, dt);
    return true;
  }
  if (truth.time_us <= last_us_) return false;
  const double dt = 1e-6 * static_cast<double>(truth.time_us - last_us_);
  // This step's attitude change and velocity change, in the body frame at mid-step. The step's
  // rotation is a few mrad: its rotation vector is 2 vec(dq) to 1e-6 relative (θ²/24), and the
  // mid-step attitude is the normalised mean of the two ends.
  Eigen::Quaterniond dq = last_q_.conjugate() * truth.body.attitude;
  if (dq.w() < 0.0) dq.coeffs() = -dq.coeffs();
  delta_angle_ += 2.0 * dq.vec();
  Eigen::Quaterniond mid(last_q_.coeffs() + (last_q_.coeffs().dot(truth.body.attitude.coeffs()) < 0.0 ? -1.0 : 1.0) *
                                               truth.body.attitude.coeffs());
  mid.normalize();
  delta_velocity_ += mid.conjugate() * (truth.body.velocity_m_s - last_v_ - Eigen::Vector3d(0.0, 0.0, g * dt));
  integrateVibration(truth, dt, delta_velocity_, delta_angle_);
  last_q_ = truth.body.attitude;
  last_v_ = truth.body.velocity_m_s;
  last_us_ = truth.time_us;
  interval_us_ += static_cast<std::uint64_t>(std::llround(dt * 1e6));
  // Samples on the rate grid; a period that is not a multiple of the simulation step gives the
  // real (jittered) interval in dt_s, as a sensor polled by a scheduler would.
  if (truth.time_us < next_us_) return false;
  next_us_ += period_us_;
  if (next_us_ <= truth.time_us) next_us_ = truth.time_us + period_us_;  // after a gap: no burst

  const double interval = 1e-6 * static_cast<double>(interval_us_);
  out.timestamp_us = truth.time_us;
  out.dt_s = interval;
  out.gyro_rad_s = measure(delta_angle_ / interval, params_.gyro, gyro_bias_, interval);
  out.accel_m_s2 = measure(delta_velocity_ / interval, params_.accel, accel_bias_, interval);
  delta_angle_.setZero();
  delta_velocity_.setZero();
  interval_us_ = 0;
  return true;
}

}  // namespace omnindt::sim
