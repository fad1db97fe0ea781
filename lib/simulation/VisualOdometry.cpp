#include "simulation/VisualOdometry.hpp"

#include <algorithm>
#include <cmath>

namespace omnindt::sim {

namespace {
std::uint32_t toUs(double s, double fallback_s) {
  const double v = (std::isfinite(s) && s >= 0.0) ? s : fallback_s;
  return static_cast<std::uint32_t>(std::round(1e6 * v));
}
}  // namespace

VisualOdometryModel::VisualOdometryModel(const VisualOdometryParams& params) : params_(params), rng_(params.seed) {
  const double rate = (std::isfinite(params_.rate_hz) && params_.rate_hz > 0.0) ? params_.rate_hz : 30.0;
  period_us_ = std::max<std::uint32_t>(1, toUs(1.0 / rate, 1.0 / 30.0));
  latency_us_ = toUs(params_.latency_s, 0.04);
}

bool VisualOdometryModel::addDropout(const DropoutWindow& window) {
  if (!std::isfinite(window.start_s) || !(window.end_s >= window.start_s)) return false;
  params_.dropouts.push_back(window);
  return true;
}

void VisualOdometryModel::endDropoutsAt(double t_s) {
  for (DropoutWindow& w : params_.dropouts) {
    if (w.start_s <= t_s && t_s < w.end_s) w.end_s = t_s;
  }
}

bool VisualOdometryModel::dropped(std::uint64_t t_us) {
  const double t = 1e-6 * static_cast<double>(t_us);
  for (const DropoutWindow& w : params_.dropouts) {
    if (t >= w.start_s && t < w.end_s) {
      return true;
    }
  }
  if (t_us < random_dropout_until_us_) {
    return true;
  }
  // Poisson onsets: probability rate·period per sample (always drawn, so a schedule does not
  // shift the random sequence).
  const double p = std::clamp(params_.random_dropout_rate_hz * 1e-6 * period_us_, 0.0, 1.0);
  if (rng_.uniform() < p) {
    random_dropout_until_us_ = t_us + toUs(params_.random_dropout_duration_s, 0.0);
    return true;
  }
  return false;
}

void VisualOdometryModel::take(const VehicleTruth& truth) {
  ++taken_;
  const double dt = started_ ? 1e-6 * static_cast<double>(truth.time_us - last_take_us_) : 0.0;
  last_take_us_ = truth.time_us;
  // Draw every noise term for every sample, dropped or not: the numbers of later samples do
  // not depend on the dropout schedule.
  Eigen::Vector3d n_p, n_q, n_v, n_w;
  for (int i = 0; i < 3; ++i) {
    drift_[i] += params_.position_random_walk_m_sqrt_s * std::sqrt(dt) * rng_.normal();
    n_p[i] = params_.position_sigma_m * rng_.normal();
    n_q[i] = params_.attitude_sigma_rad * rng_.normal();
    n_v[i] = params_.velocity_sigma_m_s * rng_.normal();
    n_w[i] = params_.angular_velocity_sigma_rad_s * rng_.normal();
  }
  in_dropout_ = dropped(truth.time_us);
  if (in_dropout_) {
    ++dropped_;
    return;
  }
  OdometrySample s;
  s.timestamp_sample_us = truth.time_us;
  s.timestamp_us = truth.time_us + latency_us_;
  s.position_ned_m = truth.body.position_m + drift_ + n_p;
  const double angle = n_q.norm();
  const Eigen::Quaterniond dq =
      angle > 0.0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, n_q / angle)) : Eigen::Quaterniond::Identity();
  s.attitude = (truth.body.attitude * dq).normalized();
  s.velocity_ned_m_s = truth.body.velocity_m_s + n_v;
  s.angular_velocity_body_rad_s = truth.body.angular_velocity_rad_s + n_w;
  s.position_variance.setConstant(params_.position_sigma_m * params_.position_sigma_m);
  s.orientation_variance.setConstant(params_.attitude_sigma_rad * params_.attitude_sigma_rad);
  s.velocity_variance.setConstant(params_.velocity_sigma_m_s * params_.velocity_sigma_m_s);
  if (size_ == kCapacity) {  // latency longer than kCapacity periods: lose the oldest
    head_ = (head_ + 1) % kCapacity;
    --size_;
    ++overflowed_;
  }
  queue_[(head_ + size_) % kCapacity] = s;
  ++size_;
}

bool VisualOdometryModel::update(const VehicleTruth& truth, OdometrySample& out) {
  if (!started_ || truth.time_us >= next_us_) {
    take(truth);
    next_us_ = started_ ? next_us_ + period_us_ : truth.time_us + period_us_;
    started_ = true;
    if (next_us_ <= truth.time_us) {
      next_us_ = truth.time_us + period_us_;
    }
  }
  if (size_ > 0 && queue_[head_].timestamp_us <= truth.time_us) {
    out = queue_[head_];
    out.timestamp_us = truth.time_us;  // delivered now (later than due only if called late)
    head_ = (head_ + 1) % kCapacity;
    --size_;
    return true;
  }
  return false;
}

}  // namespace omnindt::sim
