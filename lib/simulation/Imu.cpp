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

bool ImuModel::update(const VehicleTruth& truth, ImuSample& out) {
  if (started_ && truth.time_us < next_us_) {
    return false;
  }
  // Nominal dt for the first sample; afterwards the real spacing of taken samples.
  const double dt = started_ ? 1e-6 * static_cast<double>(truth.time_us - last_us_) : 1e-6 * period_us_;
  // The grid starts at the first sample. A period that is not a multiple of the simulation step
  // gives the real (jittered) spacing in dt_s, as a sensor polled by a scheduler would.
  next_us_ = started_ ? next_us_ + period_us_ : truth.time_us + period_us_;
  started_ = true;
  last_us_ = truth.time_us;
  if (next_us_ <= truth.time_us) {
    next_us_ = truth.time_us + period_us_;  // resynchronise after a gap instead of bursting
  }
  out.timestamp_us = truth.time_us;
  out.dt_s = dt;
  out.gyro_rad_s = measure(truth.body.angular_velocity_rad_s, params_.gyro, gyro_bias_, dt);
  out.accel_m_s2 = measure(truth.specific_force_body_m_s2, params_.accel, accel_bias_, dt);
  return true;
}

}  // namespace omnindt::sim
