#include "arm/FtProcessor.hpp"

#include <algorithm>
#include <cmath>

namespace omnindt::arm {

namespace {
bool positive(double v) { return std::isfinite(v) && v > 0.0; }
bool nonNegative(double v) { return std::isfinite(v) && v >= 0.0; }
}  // namespace

Status validate(const FtConfig &c) {
  if (!positive(c.low_pass_cutoff_hz)) return Status::failure("low-pass cutoff must be > 0");
  if (!nonNegative(c.force_deadband_n) || !nonNegative(c.torque_deadband_nm)) return Status::failure("deadbands must be >= 0");
  if (!positive(c.stale_timeout_s)) return Status::failure("stale timeout must be > 0");
  if (!(c.saturation.array() > 0.0).all() || !c.saturation.allFinite()) {
    return Status::failure("saturation limits must be > 0");
  }
  if (c.tare_samples < 2) return Status::failure("tare needs at least 2 samples");
  if (!nonNegative(c.tare_max_joint_speed_rad_s) || !nonNegative(c.tare_max_force_std_n) || !nonNegative(c.tare_max_torque_std_nm))
    return Status::failure("tare thresholds must be >= 0");
  if (!nonNegative(c.tare_blend_time_s)) return Status::failure("tare blend time must be >= 0");
  return Status::success();
}

FtProcessor::FtProcessor(const MassProperties &payload, const FtConfig &config) : payload_(payload), config_(config) {}

Status FtProcessor::setConfig(const FtConfig &config) {
  Status status = validate(config);
  if (status) {
    config_ = config;
  }
  return status;
}

void FtProcessor::startTare() {
  tare_state_ = TareState::Collecting;
  tare_count_ = 0;
  tare_sum_.setZero();
  tare_sum_squares_.setZero();
  tare_gravity_sum_.setZero();
}

Vector6 FtProcessor::payloadGravityWrench(const Eigen::Vector3d &gravity) const {
  Vector6 w;
  const Eigen::Vector3d weight = payload_.mass * gravity;
  w << weight, payload_.com.cross(weight);
  return w;
}

Vector6 FtProcessor::offset(const Eigen::Vector3d &gravity) const {
  const Vector6 weight = payloadGravityWrench(gravity);
  const Vector6 current = bias_ + weight - tare_gravity_wrench_;
  const Vector6 previous = previous_bias_ + weight - previous_tare_gravity_wrench_;
  return tare_blend_ * current + (1.0 - tare_blend_) * previous;
}

const FtOutput &FtProcessor::update(const FtSample &s) {
  const double dt =
      have_sample_ && s.timestamp_us > last_sample_us_ ? 1e-6 * static_cast<double>(s.timestamp_us - last_sample_us_) : 0.0;
  const bool gap = !have_sample_ || dt > config_.stale_timeout_s;
  have_sample_ = true;
  last_sample_us_ = s.timestamp_us;
  out_.timestamp_us = s.timestamp_us;
  out_.flags = 0;

  if (!s.raw.allFinite() || !s.gravity.allFinite() || !std::isfinite(s.joint_speed_rad_s)) {
    out_.flags |= kFtNotFinite;
  } else if ((s.raw.cwiseAbs().array() >= config_.saturation.array()).any()) {
    out_.flags |= kFtSaturated;
  }
  if (out_.flags != 0) {
    if (tare_state_ == TareState::Collecting) {
      tare_state_ = TareState::RefusedNoisy;
    }
    if (!tared_) out_.flags |= kFtNotTared;
    out_.valid = false;
    filter_initialised_ = false;  // restart the filter from the next good sample
    return out_;
  }

  if (tare_state_ == TareState::Collecting) {
    if (s.joint_speed_rad_s > config_.tare_max_joint_speed_rad_s) {
      tare_state_ = TareState::RefusedMoving;
    } else {
      tare_sum_ += s.raw;
      tare_sum_squares_ += s.raw.cwiseProduct(s.raw);
      tare_gravity_sum_ += s.gravity;
      if (++tare_count_ >= config_.tare_samples) {
        const double n = static_cast<double>(tare_count_);
        const Vector6 mean = tare_sum_ / n;
        const Vector6 variance = (tare_sum_squares_ / n - mean.cwiseProduct(mean)).cwiseMax(0.0) * (n / (n - 1.0));
        const double force_std = std::sqrt(variance.head<3>().maxCoeff());
        const double torque_std = std::sqrt(variance.tail<3>().maxCoeff());
        if (force_std > config_.tare_max_force_std_n || torque_std > config_.tare_max_torque_std_nm) {
          tare_state_ = TareState::RefusedNoisy;
        } else {
          previous_bias_ = bias_;
          previous_tare_gravity_wrench_ = tare_gravity_wrench_;
          bias_ = mean;
          tare_gravity_wrench_ = payloadGravityWrench(tare_gravity_sum_ / n);
          // First tare: nothing valid was published before, take it at once (and restart the
          // filter, which held uncompensated data); a re-tare blends in.
          tare_blend_ = (tared_ && config_.tare_blend_time_s > 0.0) ? 0.0 : 1.0;
          if (!tared_) {
            filter_initialised_ = false;
          }
          tared_ = true;
          tare_state_ = TareState::Done;
        }
      }
    }
  }
  if (tare_blend_ < 1.0) {
    tare_blend_ = std::min(1.0, tare_blend_ + dt / config_.tare_blend_time_s);
  }

  const Vector6 compensated = s.raw - offset(s.gravity);
  if (!filter_initialised_ || gap) {
    filtered_ = compensated;
    filter_initialised_ = true;
  } else {
    // Rate-independent first order: the same time constant whatever the sample period.
    const double alpha = 1.0 - std::exp(-2.0 * M_PI * config_.low_pass_cutoff_hz * dt);
    filtered_ += alpha * (compensated - filtered_);
  }
  for (int i = 0; i < 6; ++i) {
    out_.wrench[i] = deadband(filtered_[i], i < 3 ? config_.force_deadband_n : config_.torque_deadband_nm);
  }
  if (!tared_) out_.flags |= kFtNotTared;
  out_.valid = out_.flags == 0;
  return out_;
}

const FtOutput &FtProcessor::check(uint64_t now_us) {
  if (!have_sample_ || (now_us > last_sample_us_ && 1e-6 * static_cast<double>(now_us - last_sample_us_) > config_.stale_timeout_s)) {
    out_.flags |= kFtStale;
    out_.valid = false;
  }
  return out_;
}

}  // namespace omnindt::arm
