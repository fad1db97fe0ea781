#include "allocation/ServoHealthMonitor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace omnindt::allocation {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Low-pass of the measured angle per sample (≈ 50 ms at 100 Hz): the hold angle of a stuck unit
// without the encoder's noise.
constexpr double kMeasuredFilter = 0.2;
double seconds(std::uint64_t later_us, std::uint64_t earlier_us) {
  return later_us > earlier_us ? 1e-6 * static_cast<double>(later_us - earlier_us) : 0.0;
}
}  // namespace

Status ServoMonitorConfig::validate() const {
  const bool finite = std::isfinite(time_constant_s) && std::isfinite(error_max_rad) && std::isfinite(error_time_s) &&
                      std::isfinite(feedback_timeout_s);
  if (!finite || !(error_max_rad > 0.0) || !(error_time_s >= 0.0) || !(feedback_timeout_s > 0.0) ||
      !(time_constant_s >= 0.0)) {
    return Status::failure("servo monitor: bound > 0, times >= 0 (timeout > 0), all finite");
  }
  return Status::success();
}

const char* toString(ServoHealth health) {
  switch (health) {
    case ServoHealth::kUnmonitored: return "unmonitored";
    case ServoHealth::kOk: return "ok";
    case ServoHealth::kStuck: return "stuck";
    case ServoHealth::kSilent: return "feedback silent";
  }
  return "?";
}

ServoHealthMonitor::ServoHealthMonitor() {
  error_.fill(kNaN);
  measured_.fill(kNaN);
}

Status ServoHealthMonitor::configure(const ServoMonitorConfig& config, int unit_count,
                                     const std::array<ServoUnitModel, kMaxTiltUnits>& units) {
  if (Status valid = config.validate(); !valid) return valid;
  if (unit_count < 0 || unit_count > kMaxTiltUnits) return Status::failure("servo monitor: unit count out of range");
  for (int j = 0; j < unit_count; ++j) {
    const ServoUnitModel& u = units[j];
    if (!(std::isfinite(u.rate_limit_rad_s) && u.rate_limit_rad_s > 0.0 && std::isfinite(u.angle_min_rad) &&
          std::isfinite(u.angle_max_rad) && u.angle_min_rad < u.angle_max_rad)) {
      return Status::failure("servo monitor: unit limits must be finite, rate > 0, min < max");
    }
  }
  config_ = config;
  if (unit_count != unit_count_) {
    have_command_ = false;
    history_size_ = 0;
  }
  unit_count_ = unit_count;
  units_ = units;
  return Status::success();
}

void ServoHealthMonitor::command(std::uint64_t now_us, const std::array<double, kMaxTiltUnits>& angle_rad) {
  for (int j = 0; j < unit_count_; ++j) {
    if (std::isfinite(angle_rad[j])) command_[j] = angle_rad[j];
  }
  if (!have_command_) {
    // Start from where the unit is measured to be, else from the command.
    for (int j = 0; j < unit_count_; ++j) {
      const double start = heard_us_[j] != 0 ? measured_[j] : command_[j];
      lagged_[j] = expected_[j] = start;
    }
    have_command_ = true;
  } else {
    const double dt = std::min(seconds(now_us, last_command_us_), 0.1);
    const double lag = config_.time_constant_s > 0.0 ? 1.0 - std::exp(-dt / config_.time_constant_s) : 1.0;
    for (int j = 0; j < unit_count_; ++j) {
      const ServoUnitModel& u = units_[j];
      lagged_[j] += (command_[j] - lagged_[j]) * lag;
      const double step = u.rate_limit_rad_s * dt;
      expected_[j] = std::clamp(expected_[j] + std::clamp(lagged_[j] - expected_[j], -step, step), u.angle_min_rad,
                                u.angle_max_rad);
    }
  }
  last_command_us_ = now_us;
  Entry& e = history_[history_head_];
  e.time_us = now_us;
  e.expected = expected_;
  history_head_ = (history_head_ + 1) % kHistory;
  history_size_ = std::min(history_size_ + 1, kHistory);
}

const ServoHealthMonitor::Entry* ServoHealthMonitor::expectedAt(std::uint64_t sample_us) const {
  // Newest entry not after the sample.
  for (int k = 1; k <= history_size_; ++k) {
    const Entry& e = history_[(history_head_ - k + kHistory) % kHistory];
    if (e.time_us <= sample_us) return &e;
  }
  return nullptr;
}

void ServoHealthMonitor::measurement(std::uint64_t now_us, std::uint64_t sample_us,
                                     const std::array<double, kMaxTiltUnits>& angle_rad) {
  const Entry* expected = have_command_ ? expectedAt(sample_us) : nullptr;
  for (int j = 0; j < unit_count_; ++j) {
    const double m = angle_rad[j];
    if (!std::isfinite(m)) continue;
    measured_[j] = heard_us_[j] != 0 ? measured_[j] + kMeasuredFilter * (m - measured_[j]) : m;
    heard_us_[j] = now_us;
    // A sample older than the history (or before the first command) is not compared.
    if (expected == nullptr) continue;
    const double error = m - expected->expected[j];
    error_[j] = error;
    const auto bit = static_cast<std::uint16_t>(1u << j);
    if (stuck_mask_ & bit) continue;
    if (std::fabs(error) <= config_.error_max_rad) {
      over_since_us_[j] = 0;
      continue;
    }
    if (over_since_us_[j] == 0) over_since_us_[j] = sample_us;
    if (seconds(sample_us, over_since_us_[j]) >= config_.error_time_s) {
      stuck_mask_ |= bit;
      if (failed_at_us_[j] == 0) failed_at_us_[j] = sample_us;
    }
  }
}

void ServoHealthMonitor::update(std::uint64_t now_us) {
  for (int j = 0; j < unit_count_; ++j) {
    const auto bit = static_cast<std::uint16_t>(1u << j);
    if (heard_us_[j] == 0 || (silent_mask_ & bit)) continue;
    if (seconds(now_us, heard_us_[j]) > config_.feedback_timeout_s) {
      silent_mask_ |= bit;
      if (failed_at_us_[j] == 0) failed_at_us_[j] = now_us;
    }
  }
}

void ServoHealthMonitor::clearFailures() {
  stuck_mask_ = silent_mask_ = 0;
  over_since_us_.fill(0);
  failed_at_us_.fill(0);
  heard_us_.fill(0);
  have_command_ = false;  // restart the model from the measured angles
  history_size_ = 0;
}

ServoHealth ServoHealthMonitor::health(int unit) const {
  if (unit < 0 || unit >= unit_count_) return ServoHealth::kUnmonitored;
  const auto bit = static_cast<std::uint16_t>(1u << unit);
  if (stuck_mask_ & bit) return ServoHealth::kStuck;
  if (silent_mask_ & bit) return ServoHealth::kSilent;
  return heard_us_[unit] != 0 ? ServoHealth::kOk : ServoHealth::kUnmonitored;
}

double ServoHealthMonitor::error(int unit) const {
  return unit >= 0 && unit < unit_count_ && heard_us_[unit] != 0 ? error_[unit] : kNaN;
}

double ServoHealthMonitor::measuredAngle(int unit) const {
  return unit >= 0 && unit < unit_count_ && heard_us_[unit] != 0 ? measured_[unit] : kNaN;
}

std::uint64_t ServoHealthMonitor::failedAtUs(int unit) const {
  return unit >= 0 && unit < unit_count_ ? failed_at_us_[unit] : 0;
}

}  // namespace omnindt::allocation
