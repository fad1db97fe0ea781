#include "control/SetpointHandler.hpp"

#include <algorithm>
#include <cmath>

namespace omnindt::control {
namespace {

// Finite or NaN ("unused") in every component; Inf is bad input.
bool finiteOrUnused(const Eigen::Vector3d &v) { return (v.array().isFinite() || v.array().isNaN()).all(); }

double yawOf(const Eigen::Quaterniond &attitude) {
  const Eigen::Vector3d forward = attitude.normalized() * Eigen::Vector3d::UnitX();
  return std::atan2(forward.y(), forward.x());
}

}  // namespace

CycleInputs SetpointHandler::prepare(uint64_t now, const EstimateInput &estimate, const FilteredRateInput &rate,
                                     const TrajectoryInput &trajectory, const AttitudeInput &attitude,
                                     std::span<const WrenchFeedforwardInput> feedforward,
                                     const AllocatorFeedbackInput &allocator) {
  CycleInputs in;
  in.estimate = estimateToFlyOn(now, estimate, rate);
  followEstimatorReset(estimate, trajectory);
  anchorHold(in.estimate);
  in.setpoint = trackTrajectory(now, trajectory);
  in.setpoint.attitude = attitudeToHold(now, attitude);
  addFeedforward(now, feedforward, in.estimate.attitude, in);
  if (fresh(allocator.timestamp, now, timeouts_.allocator_feedback_us)) {
    in.unallocated = allocator.unallocated;
  }
  in.dt = cycleDt(estimate.timestamp_sample);
  return in;
}

// The rate loop flies on the sensor pipeline's filtered rate and acceleration; on the
// estimate's own (unfiltered) rate only until the first filtered sample, or if it stops.
VehicleEstimate SetpointHandler::estimateToFlyOn(uint64_t now, const EstimateInput &estimate,
                                                 const FilteredRateInput &rate) const {
  VehicleEstimate est;
  est.position = estimate.position;
  est.velocity = estimate.velocity;
  est.attitude = estimate.attitude;
  est.angular_velocity = estimate.angular_velocity;
  if (fresh(rate.timestamp, now, timeouts_.filtered_rate_us)) {
    est.angular_velocity = rate.angular_velocity;
    est.angular_acceleration = rate.angular_acceleration;
  }
  return est;
}

void SetpointHandler::followEstimatorReset(const EstimateInput &estimate, const TrajectoryInput &trajectory) {
  if (have_prev_estimate_ && estimate.reset_counter != prev_reset_counter_ && estimate.position.allFinite()) {
    // The jump is what the estimate moved beyond where the previous one was heading.
    const double dt_prev = static_cast<double>(estimate.timestamp_sample - prev_sample_) * 1e-6;
    const Eigen::Vector3d jump = estimate.position - (prev_position_ + prev_velocity_ * dt_prev);
    reset_shift_ += jump;
    hold_position_ += jump;
    reset_trajectory_stamp_ = trajectory.timestamp;
    ++resets_seen_;
  }
  if (estimate.position.allFinite() && estimate.velocity.allFinite()) {
    have_prev_estimate_ = true;
    prev_reset_counter_ = estimate.reset_counter;
    prev_position_ = estimate.position;
    prev_velocity_ = estimate.velocity;
    prev_sample_ = estimate.timestamp_sample;
  }
  if (trajectory.timestamp > reset_trajectory_stamp_) {
    reset_shift_.setZero();  // the source has seen the reset
  }
}

void SetpointHandler::anchorHold(const VehicleEstimate &estimate) {
  if (!hold_valid_ && estimate.position.allFinite()) {
    hold_position_ = estimate.position;
    hold_yaw_ = yawOf(estimate.attitude);
    hold_valid_ = true;
  }
}

Setpoint SetpointHandler::trackTrajectory(uint64_t now, const TrajectoryInput &trajectory) {
  Setpoint sp;
  if (fresh(trajectory.timestamp, now, timeouts_.trajectory_us)) {
    sp.position = trajectory.position + reset_shift_;
    sp.velocity = trajectory.velocity;
    sp.acceleration = trajectory.acceleration;
    if (std::isfinite(trajectory.yaw)) hold_yaw_ = trajectory.yaw;
    if (sp.position.allFinite()) hold_position_ = sp.position;
  } else {
    sp.position = hold_position_;  // no setpoint source: hold
  }
  if (!(finiteOrUnused(sp.position) && finiteOrUnused(sp.velocity) && finiteOrUnused(sp.acceleration))) {
    ++rejected_;
    sp = Setpoint{};
    sp.position = hold_position_;
  }
  return sp;
}

// The attitude setpoint is optional; a stale or malformed one (non-finite, not unit norm) is
// ignored and the vehicle stays level at the held yaw. A malformed one counts once.
Eigen::Quaterniond SetpointHandler::attitudeToHold(uint64_t now, const AttitudeInput &attitude) {
  const bool is_fresh = fresh(attitude.timestamp, now, timeouts_.attitude_us);
  const bool is_valid =
      attitude.q.coeffs().allFinite() && std::abs(attitude.q.norm() - 1.0) < kAttitudeNormTolerance;
  if (is_fresh && !is_valid && attitude.timestamp != last_rejected_attitude_) {
    last_rejected_attitude_ = attitude.timestamp;
    ++rejected_;
  }
  return is_fresh && is_valid ? attitude.q.normalized()
                              : Eigen::Quaterniond(Eigen::AngleAxisd(hold_yaw_, Eigen::Vector3d::UnitZ()));
}

void SetpointHandler::addFeedforward(uint64_t now, std::span<const WrenchFeedforwardInput> feedforward,
                                     const Eigen::Quaterniond &attitude, CycleInputs &in) {
  for (const WrenchFeedforwardInput &w : feedforward) {
    if (!w.valid || !fresh(w.timestamp, now, timeouts_.wrench_feedforward_us)) continue;
    if (w.force.allFinite() && w.torque.allFinite()) {
      in.feedforward_force += w.force;
      in.feedforward_torque += w.torque;
    }
    if (w.compliant_axis.allFinite() && w.compliant_axis.norm() > 0.5) {
      in.setpoint.compliant_axis = attitude.normalized() * w.compliant_axis;  // body -> NED
      in.setpoint.compliant_scale = contact_scale_;
    }
  }
  // Cut the sum to the limits along its own direction (what the vehicle would be asked to cancel).
  const double force = in.feedforward_force.norm();
  const double torque = in.feedforward_torque.norm();
  const bool limited = force > ff_force_max_n_ || torque > ff_torque_max_nm_;
  if (force > ff_force_max_n_) in.feedforward_force *= ff_force_max_n_ / force;
  if (torque > ff_torque_max_nm_) in.feedforward_torque *= ff_torque_max_nm_ / torque;
  if (limited) ++feedforward_limited_;
}

void SetpointHandler::addContactOffset(uint64_t now, const ContactOffsetInput &offset, CycleInputs &in) const {
  const double n = offset.axis.norm();
  if (!contact_measurement_ || !offset.valid || !fresh(offset.timestamp, now, timeouts_.wrench_feedforward_us) ||
      !offset.axis.allFinite() || !(n > 0.5 && n < 1.5) || !std::isfinite(offset.offset_m) ||
      !std::isfinite(offset.rate_m_s)) {
    return;
  }
  in.setpoint.compliant_axis = in.estimate.attitude.normalized() * (offset.axis / n);  // body -> NED
  in.setpoint.contact_measured = true;
  in.setpoint.contact_offset_m = offset.offset_m;
  in.setpoint.contact_rate_m_s = offset.rate_m_s;
}

double SetpointHandler::cycleDt(uint64_t timestamp_sample) const {
  if (last_sample_ == 0 || timestamp_sample <= last_sample_) return kFirstCycleDtS;
  return std::min(static_cast<double>(timestamp_sample - last_sample_) * 1e-6, kMaxCycleDtS);
}

}  // namespace omnindt::control
