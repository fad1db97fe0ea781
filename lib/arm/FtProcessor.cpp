#include "arm/FtProcessor.hpp"

#include <algorithm>
#include <cmath>

namespace omnindt::arm {

namespace {
bool positive(double v) { return std::isfinite(v) && v > 0.0; }
bool nonNegative(double v) { return std::isfinite(v) && v >= 0.0; }
}  // namespace

Status validate(const FtConfig &c) {
  if (!positive(c.lowPassCutoff)) return Status::failure("low-pass cutoff must be > 0");
  if (!nonNegative(c.forceDeadband) || !nonNegative(c.torqueDeadband)) return Status::failure("deadbands must be >= 0");
  if (!positive(c.staleTimeout)) return Status::failure("stale timeout must be > 0");
  if (!(c.saturation.array() > 0.0).all() || !c.saturation.allFinite()) {
    return Status::failure("saturation limits must be > 0");
  }
  if (c.tareSamples < 2) return Status::failure("tare needs at least 2 samples");
  if (!nonNegative(c.tareMaxJointSpeed) || !nonNegative(c.tareMaxForceStd) || !nonNegative(c.tareMaxTorqueStd))
    return Status::failure("tare thresholds must be >= 0");
  if (!nonNegative(c.tareBlendTime)) return Status::failure("tare blend time must be >= 0");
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
  tareState_ = TareState::Collecting;
  tareCount_ = 0;
  tareSum_.setZero();
  tareSumSquares_.setZero();
  tareGravitySum_.setZero();
}

Vector6 FtProcessor::payloadGravityWrench(const Eigen::Vector3d &gravity) const {
  Vector6 w;
  const Eigen::Vector3d weight = payload_.mass * gravity;
  w << weight, payload_.com.cross(weight);
  return w;
}

Vector6 FtProcessor::offset(const Eigen::Vector3d &gravity) const {
  const Vector6 weight = payloadGravityWrench(gravity);
  const Vector6 current = bias_ + weight - tareGravityWrench_;
  const Vector6 previous = previousBias_ + weight - previousTareGravityWrench_;
  return tareBlend_ * current + (1.0 - tareBlend_) * previous;
}

const FtOutput &FtProcessor::update(const FtSample &s) {
  const double dt =
      haveSample_ && s.timestampUs > lastSampleUs_ ? 1e-6 * static_cast<double>(s.timestampUs - lastSampleUs_) : 0.0;
  const bool gap = !haveSample_ || dt > config_.staleTimeout;
  haveSample_ = true;
  lastSampleUs_ = s.timestampUs;
  out_.timestampUs = s.timestampUs;
  out_.flags = 0;

  if (!s.raw.allFinite() || !s.gravity.allFinite() || !std::isfinite(s.jointSpeed)) {
    out_.flags |= kFtNotFinite;
  } else if ((s.raw.cwiseAbs().array() >= config_.saturation.array()).any()) {
    out_.flags |= kFtSaturated;
  }
  if (out_.flags != 0) {
    if (tareState_ == TareState::Collecting) {
      tareState_ = TareState::RefusedNoisy;
    }
    if (!tared_) out_.flags |= kFtNotTared;
    out_.valid = false;
    filterInitialised_ = false;  // restart the filter from the next good sample
    return out_;
  }

  if (tareState_ == TareState::Collecting) {
    if (s.jointSpeed > config_.tareMaxJointSpeed) {
      tareState_ = TareState::RefusedMoving;
    } else {
      tareSum_ += s.raw;
      tareSumSquares_ += s.raw.cwiseProduct(s.raw);
      tareGravitySum_ += s.gravity;
      if (++tareCount_ >= config_.tareSamples) {
        const double n = static_cast<double>(tareCount_);
        const Vector6 mean = tareSum_ / n;
        const Vector6 variance = (tareSumSquares_ / n - mean.cwiseProduct(mean)).cwiseMax(0.0) * (n / (n - 1.0));
        const double forceStd = std::sqrt(variance.head<3>().maxCoeff());
        const double torqueStd = std::sqrt(variance.tail<3>().maxCoeff());
        if (forceStd > config_.tareMaxForceStd || torqueStd > config_.tareMaxTorqueStd) {
          tareState_ = TareState::RefusedNoisy;
        } else {
          previousBias_ = bias_;
          previousTareGravityWrench_ = tareGravityWrench_;
          bias_ = mean;
          tareGravityWrench_ = payloadGravityWrench(tareGravitySum_ / n);
          // First tare: nothing valid was published before, take it at once (and restart the
          // filter, which held uncompensated data); a re-tare blends in.
          tareBlend_ = (tared_ && config_.tareBlendTime > 0.0) ? 0.0 : 1.0;
          if (!tared_) {
            filterInitialised_ = false;
          }
          tared_ = true;
          tareState_ = TareState::Done;
        }
      }
    }
  }
  if (tareBlend_ < 1.0) {
    tareBlend_ = std::min(1.0, tareBlend_ + dt / config_.tareBlendTime);
  }

  const Vector6 compensated = s.raw - offset(s.gravity);
  if (!filterInitialised_ || gap) {
    filtered_ = compensated;
    filterInitialised_ = true;
  } else {
    // Rate-independent first order: the same time constant whatever the sample period.
    const double alpha = 1.0 - std::exp(-2.0 * M_PI * config_.lowPassCutoff * dt);
    filtered_ += alpha * (compensated - filtered_);
  }
  for (int i = 0; i < 6; ++i) {
    out_.wrench[i] = deadband(filtered_[i], i < 3 ? config_.forceDeadband : config_.torqueDeadband);
  }
  if (!tared_) out_.flags |= kFtNotTared;
  out_.valid = out_.flags == 0;
  return out_;
}

const FtOutput &FtProcessor::check(uint64_t nowUs) {
  if (!haveSample_ || (nowUs > lastSampleUs_ && 1e-6 * static_cast<double>(nowUs - lastSampleUs_) > config_.staleTimeout)) {
    out_.flags |= kFtStale;
    out_.valid = false;
  }
  return out_;
}

}  // namespace omnindt::arm
