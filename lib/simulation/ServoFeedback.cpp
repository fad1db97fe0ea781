#include "simulation/ServoFeedback.hpp"

#include <algorithm>
#include <cmath>

namespace omnindt::sim {

ServoFeedbackModel::ServoFeedbackModel(const ServoFeedbackParams& params) : params_(params), rng_(params.seed) {
  const ServoFeedbackParams defaults;
  if (!(std::isfinite(params_.rate_hz) && params_.rate_hz > 0.0)) params_.rate_hz = defaults.rate_hz;
  if (!(std::isfinite(params_.latency_s) && params_.latency_s >= 0.0)) params_.latency_s = defaults.latency_s;
  if (!(std::isfinite(params_.noise_sigma_rad) && params_.noise_sigma_rad >= 0.0)) {
    params_.noise_sigma_rad = defaults.noise_sigma_rad;
  }
  if (!(std::isfinite(params_.quantisation_rad) && params_.quantisation_rad >= 0.0)) {
    params_.quantisation_rad = defaults.quantisation_rad;
  }
  period_us_ = std::max<std::uint32_t>(1, static_cast<std::uint32_t>(std::lround(1e6 / params_.rate_hz)));
  latency_us_ = static_cast<std::uint32_t>(std::lround(1e6 * std::min(params_.latency_s, 1.0)));
}

bool ServoFeedbackModel::update(std::uint64_t time_us, const std::array<double, kTiltUnitCount>& true_angle_rad,
                                ServoFeedbackSample& out) {
  if (!started_ || time_us >= next_us_) {
    next_us_ = started_ ? next_us_ + period_us_ : time_us + period_us_;
    if (next_us_ <= time_us) next_us_ = time_us + period_us_;
    started_ = true;
    // Noise is drawn for every sample, delivered or not: later samples do not depend on a silence.
    ServoFeedbackSample s;
    s.timestamp_sample_us = time_us;
    s.timestamp_us = time_us + latency_us_;
    const double q = params_.quantisation_rad;
    for (int j = 0; j < kTiltUnitCount; ++j) {
      const double measured = true_angle_rad[j] + params_.noise_sigma_rad * rng_.normal();
      s.angle_rad[j] = q > 0.0 ? q * std::round(measured / q) : measured;
    }
    if (!silent_) {
      if (size_ == kCapacity) {  // latency longer than kCapacity periods: lose the oldest
        head_ = (head_ + 1) % kCapacity;
        --size_;
      }
      queue_[(head_ + size_) % kCapacity] = s;
      ++size_;
    }
  }
  if (size_ > 0 && queue_[head_].timestamp_us <= time_us) {
    out = queue_[head_];
    out.timestamp_us = time_us;
    head_ = (head_ + 1) % kCapacity;
    --size_;
    return true;
  }
  return false;
}

}  // namespace omnindt::sim
