#include "allocation/ServoHealthMonitor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace omnindt::allocation {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Low-pass of the measured angle per sample (≈ 50 ms at 100 Hz): the hold angle of a stuck unit
// without the encoder's noise.
constexpr double kMeasuredFilter = 0.2;
// The feedback's clock offset to ours changing by more than this between two samples is a jump
// (a stall of its source, or a sample that waited for us). A real-time simulator that keeps up
// only part of the time changes it by ~1-2 ms a sample; the allocator's cycle adds 2 ms of jitter.
constexpr std::int64_t kClockJumpUs = 5000;
// After a jump, how long the restarted model is given before a unit's timer may end.
constexpr double kResyncS = 0.03;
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
    have_model_ = false;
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
  // A clock that went back (a restarted source of time) would break the history's order.
  if (history_size_ > 0 && now_us < newest(0).time_us) history_size_ = 0;
  Command& c = history_[history_head_];
  c.time_us = now_us;
  c.angle_rad = command_;
  history_head_ = (history_head_ + 1) % kHistory;
  history_size_ = std::min(history_size_ + 1, kHistory);
}

const ServoHealthMonitor::Command& ServoHealthMonitor::commandAt(std::uint64_t time_us) const {
  for (int age = 0; age < history_size_; ++age) {
    if (newest(age).time_us <= time_us) return newest(age);
  }
  return newest(history_size_ - 1);
}

void ServoHealthMonitor::stepModel(const std::array<double, kMaxTiltUnits>& command, double dt_s) {
  // A position loop: the step a first-order lag would make, at most the rate limit's (as a servo
  // whose speed saturates). Sub-steps of at most 2 ms, as the allocator's cycle.
  const int steps = std::max(1, static_cast<int>(std::ceil(dt_s / 0.002)));
  const double dt = dt_s / steps;
  const double lag = config_.time_constant_s > 0.0 ? 1.0 - std::exp(-dt / config_.time_constant_s) : 1.0;
  for (int k = 0; k < steps; ++k) {
    for (int j = 0; j < unit_count_; ++j) {
      const ServoUnitModel& u = units_[j];
      const double step = u.rate_limit_rad_s * dt;
      expected_[j] = std::clamp(expected_[j] + std::clamp((command[j] - expected_[j]) * lag, -step, step),
                                u.angle_min_rad, u.angle_max_rad);
    }
  }
}

void ServoHealthMonitor::advanceModel(std::uint64_t from_us, std::uint64_t to_us, double dt_s) {
  if (dt_s <= 0.0) return;
  if (to_us <= from_us) {  // no time of ours passed: the command in force then
    stepModel(commandAt(to_us).angle_rad, dt_s);
    return;
  }
  const double scale = dt_s / static_cast<double>(to_us - from_us);
  // Oldest first: each command holds from its time (or from_us) to the next one's (or to_us).
  int age = history_size_ - 1;
  while (age > 0 && newest(age - 1).time_us <= from_us) --age;  // the one in force at from_us
  std::uint64_t t = from_us;
  while (true) {
    const Command& in_force = newest(age);
    const std::uint64_t end = age > 0 ? std::min(newest(age - 1).time_us, to_us) : to_us;
    if (end > t) stepModel(in_force.angle_rad, scale * static_cast<double>(end - t));
    t = std::max(t, end);
    if (age == 0 || t >= to_us) break;
    --age;
  }
}

void ServoHealthMonitor::measurement(std::uint64_t now_us, std::uint64_t timestamp_us, std::uint64_t sample_us,
                                     const std::array<double, kMaxTiltUnits>& angle_rad) {
  for (int j = 0; j < unit_count_; ++j) {
    const double m = angle_rad[j];
    if (!std::isfinite(m)) continue;
    measured_[j] = heard_us_[j] != 0 ? measured_[j] + kMeasuredFilter * (m - measured_[j]) : m;
    heard_us_[j] = now_us;
  }
  if (history_size_ == 0) return;  // nothing commanded yet: nothing to compare with
  // The sample's moment in our clock: its receipt less the delay its source reports (at most 1 s).
  const std::uint64_t delay_us = std::min<std::uint64_t>(timestamp_us > sample_us ? timestamp_us - sample_us : 0, 1'000'000);
  std::uint64_t at_us = now_us > delay_us ? now_us - delay_us : 0;
  if (!have_model_) {
    // Start from where the units are measured to be (else from their command); compare from the next sample.
    const Command& c = commandAt(at_us);
    for (int j = 0; j < unit_count_; ++j) {
      expected_[j] = std::isfinite(angle_rad[j]) ? angle_rad[j] : c.angle_rad[j];
    }
    have_model_ = true;
    clock_offset_us_ = static_cast<std::int64_t>(now_us) - static_cast<std::int64_t>(timestamp_us);
    model_sample_us_ = sample_us;
    model_command_us_ = at_us;
    return;
  }
  if (sample_us <= model_sample_us_) return;  // a repeated or reordered sample: the model is past it
  // The feedback's clock against ours; a jump (its source stalled, or this sample waited for us)
  // leaves unknown when, in its time, the commands of the jump took effect.
  const auto offset_us = static_cast<std::int64_t>(now_us) - static_cast<std::int64_t>(timestamp_us);
  const bool clock_jumped = std::llabs(offset_us - clock_offset_us_) > kClockJumpUs;
  clock_offset_us_ = offset_us;
  at_us = std::clamp(at_us, model_command_us_, std::max(model_command_us_, now_us));
  // The servos moved for the feedback's time between the samples (capped: a longer gap is a silence).
  advanceModel(model_command_us_, at_us, std::min(seconds(sample_us, model_sample_us_), 0.1));
  model_sample_us_ = sample_us;
  model_command_us_ = at_us;
  if (clock_jumped) {
    // Restart the model from the measured angles; a unit's timer neither starts nor ends until
    // the model has had kResyncS to show again whether the unit follows.
    for (int j = 0; j < unit_count_; ++j) {
      if (std::isfinite(angle_rad[j])) expected_[j] = angle_rad[j];
    }
    resync_until_us_ = sample_us + static_cast<std::uint64_t>(kResyncS * 1e6);
    return;
  }
  const bool resyncing = sample_us < resync_until_us_;
  for (int j = 0; j < unit_count_; ++j) {
    const double m = angle_rad[j];
    if (!std::isfinite(m)) continue;
    const double error = m - expected_[j];
    error_[j] = error;
    const auto bit = static_cast<std::uint16_t>(1u << j);
    if (stuck_mask_ & bit) continue;
    if (std::fabs(error) <= config_.error_max_rad) {
      if (!resyncing) over_since_us_[j] = 0;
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
  // Silence is judged over time we were watching: after a gap in our own calls longer than half
  // the timeout (our cycle starved, or the whole real-time image with the plant behind it), a
  // sample still missing now gives its source a full timeout from here.
  const bool we_were_away =
      last_update_us_ != 0 && seconds(now_us, last_update_us_) > 0.5 * config_.feedback_timeout_s;
  last_update_us_ = now_us;
  for (int j = 0; j < unit_count_; ++j) {
    const auto bit = static_cast<std::uint16_t>(1u << j);
    if (heard_us_[j] == 0 || (silent_mask_ & bit)) continue;
    if (we_were_away) heard_us_[j] = std::max(heard_us_[j], now_us);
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
  have_model_ = false;  // restart the model from the measured angles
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
