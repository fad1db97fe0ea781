#include "commander/SetpointGenerator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace commander {

namespace {

float wrapPi(float a) {
  constexpr float kPi = std::numbers::pi_v<float>;
  if (!std::isfinite(a)) return 0.f;
  a = std::fmod(a + kPi, 2.f * kPi);
  if (a < 0.f) a += 2.f * kPi;
  return a - kPi;
}

bool positiveFinite(float v) { return std::isfinite(v) && v > 0.f; }

// Down is +z (NED): the positive acceleration limit is the downward one.
AxisLimits verticalLimits(const GeneratorConfig &c, float jerk, float up_speed, float down_speed) {
  return AxisLimits{jerk, c.acc_down, c.acc_up, down_speed, up_speed};
}
AxisLimits horizontalLimits(const GeneratorConfig &c, float jerk) {
  return AxisLimits{jerk, c.acc_hor, c.acc_hor, c.vel_xy_max, c.vel_xy_max};
}

bool estimateUsable(const Estimate &e) {
  return e.xy_valid && e.z_valid && std::isfinite(e.x) && std::isfinite(e.y) && std::isfinite(e.z);
}

}  // namespace

Setpoint emptySetpoint() {
  Setpoint s;
  for (int i = 0; i < 3; ++i) s.position[i] = s.velocity[i] = s.acceleration[i] = NAN;
  s.yaw = s.yawspeed = NAN;
  return s;
}

float applyDeadband(float stick, float deadband) {
  if (!std::isfinite(stick)) return 0.f;
  const float x = std::clamp(stick, -1.f, 1.f);
  const float dz = std::clamp(deadband, 0.f, 0.99f);
  if (std::fabs(x) <= dz) return 0.f;
  return std::copysign((std::fabs(x) - dz) / (1.f - dz), x);
}

bool offboardSetpointSane(const Setpoint &sp) {
  bool any = false;
  auto check = [&](float v) {
    if (std::isinf(v)) return false;
    any |= std::isfinite(v);
    return true;
  };
  for (int i = 0; i < 3; ++i) {
    if (!check(sp.position[i]) || !check(sp.velocity[i]) || !check(sp.acceleration[i])) return false;
  }
  if (std::isinf(sp.yaw) || std::isinf(sp.yawspeed)) return false;
  return any;
}

omnindt::Status validate(const GeneratorConfig &c) {
  using omnindt::Status;  // commander::Status is the vehicle's status
  if (!(std::isfinite(c.deadband) && c.deadband >= 0.f && c.deadband < 1.f)) {
    return Status::failure("deadband must be in [0, 1)");
  }
  if (!positiveFinite(c.vel_xy_max) || !positiveFinite(c.vel_up_max) || !positiveFinite(c.vel_down_max) ||
      !positiveFinite(c.yawrate_max))
    return Status::failure("stick speeds must be finite and > 0");
  if (!positiveFinite(c.ref_max_xy) || !positiveFinite(c.ref_max_z)) {
    return Status::failure("reference lead limits must be finite and > 0");
  }
  if (!positiveFinite(c.jerk_manual) || !positiveFinite(c.jerk_auto)) {
    return Status::failure("jerk limits must be finite and > 0");
  }
  if (!positiveFinite(c.acc_hor) || !positiveFinite(c.acc_up) || !positiveFinite(c.acc_down))
    return Status::failure("acceleration limits must be finite and > 0");
  if (!positiveFinite(c.takeoff_speed) || !positiveFinite(c.land_speed) || !positiveFinite(c.descend_speed))
    return Status::failure("takeoff, land and descend speeds must be finite and > 0");
  return Status::success();
}

omnindt::Status SetpointGenerator::setConfig(const GeneratorConfig &config) {
  omnindt::Status status = validate(config);
  if (status) {
    config_ = config;
    applyModeLimits();  // a running trajectory goes on under the new limits
  }
  return status;
}

void SetpointGenerator::applyModeLimits() {
  const GeneratorConfig &c = config_;
  switch (mode_) {
    case NavState::kPosctl:
      axes_[0].setLimits(horizontalLimits(c, c.jerk_manual));
      axes_[1].setLimits(horizontalLimits(c, c.jerk_manual));
      axes_[2].setLimits(verticalLimits(c, c.jerk_manual, c.vel_up_max, c.vel_down_max));
      break;
    default:
      axes_[0].setLimits(horizontalLimits(c, c.jerk_auto));
      axes_[1].setLimits(horizontalLimits(c, c.jerk_auto));
      if (mode_ == NavState::kTakeoff) {
        axes_[2].setLimits(verticalLimits(c, c.jerk_auto, c.takeoff_speed, c.vel_down_max));
      } else if (mode_ == NavState::kLand) {
        axes_[2].setLimits(verticalLimits(c, c.jerk_auto, c.vel_up_max, c.land_speed));
      } else {
        axes_[2].setLimits(verticalLimits(c, c.jerk_auto, c.vel_up_max, c.vel_down_max));
      }
      break;
  }
  // A back-off in progress keeps its own (lower) horizontal speed until the mode changes:
  // a parameter update must not speed it up to the hold's limits.
  if (backoff_active_ && mode_ == NavState::kHold) applyBackoffLimits();
}

void SetpointGenerator::applyBackoffLimits() {
  const float speed = std::min(backoff_speed_, config_.vel_xy_max);
  for (int i = 0; i < 2; ++i) {
    const float share = backoff_direction_[i] * speed;
    axes_[i].setLimits(AxisLimits{config_.jerk_auto, config_.acc_hor, config_.acc_hor, share, share});
  }
}

bool SetpointGenerator::enter(const GeneratorInput &in) {
  const Estimate &e = in.estimate;
  const NavState previous = mode_;
  const bool continuing = initialised_ && trajectory_;
  switch (in.nav_state) {
    case NavState::kDescend:
    case NavState::kAltitude:
    case NavState::kOffboard:
      // No trajectory: the next mode that needs one starts from the estimate.
      trajectory_ = false;
      yaw_ref_ = std::isfinite(e.heading) ? e.heading : 0.f;
      if (in.nav_state == NavState::kOffboard) have_offboard_ = false;
      break;
    default:
      if (!continuing) {
        if (!estimateUsable(e)) return false;
        // From where the vehicle is, moving as it moves (at rest on the ground).
        const bool vxy = e.v_xy_valid && !in.landed && std::isfinite(e.vx) && std::isfinite(e.vy);
        const bool vz = e.v_z_valid && !in.landed && std::isfinite(e.vz);
        axes_[0].reset(e.x, vxy ? e.vx : 0.f);
        axes_[1].reset(e.y, vxy ? e.vy : 0.f);
        axes_[2].reset(e.z, vz ? e.vz : 0.f);
        yaw_ref_ = std::isfinite(e.heading) ? e.heading : 0.f;
        trajectory_ = true;
      }
      break;
  }
  mode_ = in.nav_state;
  sequence_ = in.mode_sequence;
  backoff_active_ = false;  // a new mode ends a back-off
  applyModeLimits();
  if (trajectory_) {
    // Hold after takeoff keeps the takeoff column and target; otherwise the targets are where
    // the trajectory stops when it brakes now under this mode's limits.
    const bool after_takeoff = continuing && previous == NavState::kTakeoff && mode_ == NavState::kHold;
    if (!after_takeoff) {
      for (int i = 0; i < 3; ++i) target_[i] = axes_[i].stoppingPosition();
    }
  }
  initialised_ = true;
  last_est_ = e;
  return true;
}

void SetpointGenerator::applyEstimatorReset(const Estimate &e) {
  // The estimate jumped: move the trajectory and its targets with it so the vehicle does not.
  if (e.xy_reset_counter != last_est_.xy_reset_counter && std::isfinite(e.x - last_est_.x) &&
      std::isfinite(e.y - last_est_.y)) {
    const double d[2] = {e.x - last_est_.x, e.y - last_est_.y};
    for (int i = 0; i < 2; ++i) {
      axes_[i].shift(d[i]);
      target_[i] += d[i];
    }
  }
  if (e.z_reset_counter != last_est_.z_reset_counter && std::isfinite(e.z - last_est_.z)) {
    const double dz = e.z - last_est_.z;
    axes_[2].shift(dz);
    target_[2] += dz;
  }
}

void SetpointGenerator::writeTrajectory(Setpoint &out) const {
  for (int i = 0; i < 3; ++i) {
    const MotionState &s = axes_[i].state();
    out.position[i] = static_cast<float>(s.x);
    out.velocity[i] = static_cast<float>(s.v);
    out.acceleration[i] = static_cast<float>(s.a);
  }
  out.yaw = yaw_ref_;
}

bool SetpointGenerator::step(const GeneratorInput &in, Setpoint &out) {
  if (!initialised_ || in.nav_state != mode_ || in.mode_sequence != sequence_) {
    if (!enter(in)) return false;
  } else {
    applyEstimatorReset(in.estimate);
  }
  const float dt = std::isfinite(in.dt_s) ? std::clamp(in.dt_s, 0.f, 0.1f) : 0.f;  // a pause is no leap
  trackBackoff(in, dt);
  const Estimate &e = in.estimate;
  out = emptySetpoint();
  switch (mode_) {
    case NavState::kPosctl:
      positionMode(in, dt, out);
      break;
    case NavState::kHold:
      applyBackoff(in);
      for (int i = 0; i < 3; ++i) axes_[i].stepPosition(target_[i], dt);
      writeTrajectory(out);
      break;
    case NavState::kTakeoff:
      if (std::isfinite(in.takeoff_z)) target_[2] = in.takeoff_z;  // else hold the altitude
      for (int i = 0; i < 3; ++i) axes_[i].stepPosition(target_[i], dt);
      writeTrajectory(out);
      break;
    case NavState::kLand:
      // Vertical velocity only: the trajectory's z follows the estimate, so that a mode after
      // land starts where the vehicle is, at the trajectory's velocity.
      if (e.z_valid && std::isfinite(e.z)) axes_[2].shift(static_cast<double>(e.z) - axes_[2].state().x);
      axes_[0].stepPosition(target_[0], dt);
      axes_[1].stepPosition(target_[1], dt);
      axes_[2].stepVelocity(config_.land_speed, dt);
      writeTrajectory(out);
      out.position[2] = NAN;
      break;
    case NavState::kDescend:
    case NavState::kAltitude:
      // No position: keep the attitude level (no horizontal acceleration) and sink slowly.
      out.velocity[2] = mode_ == NavState::kAltitude ? 0.f : config_.descend_speed;
      out.acceleration[0] = out.acceleration[1] = 0.f;
      out.yawspeed = 0.f;
      break;
    case NavState::kOffboard:
      if (in.offboard_new) {
        if (offboardSetpointSane(in.offboard)) {
          offboard_ = in.offboard;
          have_offboard_ = true;
        } else {
          ++rejected_offboard_;
        }
      }
      if (have_offboard_) {
        out = offboard_;
      } else if (e.xy_valid && e.z_valid) {
        // Nothing sane yet: hold where we are.
        out.position[0] = e.x;
        out.position[1] = e.y;
        out.position[2] = e.z;
        out.yaw = yaw_ref_;
      } else {
        out.velocity[0] = out.velocity[1] = out.velocity[2] = 0.f;
      }
      break;
  }
  last_est_ = e;
  return true;
}

void SetpointGenerator::trackBackoff(const GeneratorInput &in, float dt) {
  // The first sequence seen is the state at start-up, not a request. A request waits for hold
  // a little (the mode and the request may arrive a step apart), never for a later hold.
  if (backoff_seen_ && in.backoff_sequence != backoff_sequence_) {
    backoff_pending_ = true;
    backoff_pending_s_ = 0.f;
  } else if (backoff_pending_) {
    backoff_pending_s_ += dt;
    if (backoff_pending_s_ > 0.2f) backoff_pending_ = false;
  }
  backoff_seen_ = true;
  backoff_sequence_ = in.backoff_sequence;
}

void SetpointGenerator::applyBackoff(const GeneratorInput &in) {
  if (!backoff_pending_) return;
  backoff_pending_ = false;
  const float dn = in.backoff_offset[0], de = in.backoff_offset[1], v = in.backoff_speed;
  if (!std::isfinite(dn) || !std::isfinite(de) || std::hypot(dn, de) > 5.f || !positiveFinite(v)) return;
  target_[0] += static_cast<double>(dn);
  target_[1] += static_cast<double>(de);
  // Gentle: the speed limit of both horizontal axes, split so the path is straight; kept
  // (applyModeLimits) until the mode changes.
  const float n = std::max(std::hypot(dn, de), 1e-3f);
  for (int i = 0; i < 2; ++i) backoff_direction_[i] = std::max(std::fabs(in.backoff_offset[i]) / n, 0.05f);
  backoff_speed_ = v;
  backoff_active_ = true;
  applyBackoffLimits();
  ++backoffs_applied_;
}

void SetpointGenerator::positionMode(const GeneratorInput &in, float dt, Setpoint &out) {
  const Sticks s = in.sticks.usable ? in.sticks : Sticks{};
  // Body-frame velocity demand: pitch forward, roll right, throttle up.
  float vf = applyDeadband(s.pitch, config_.deadband) * config_.vel_xy_max;
  float vr = applyDeadband(s.roll, config_.deadband) * config_.vel_xy_max;
  const float norm = std::hypot(vf, vr);
  if (norm > config_.vel_xy_max && norm > 0.f) {  // diagonal stick: same top speed
    vf *= config_.vel_xy_max / norm;
    vr *= config_.vel_xy_max / norm;
  }
  const float thr = applyDeadband(s.throttle, config_.deadband);
  float vz = thr > 0.f ? -thr * config_.vel_up_max : -thr * config_.vel_down_max;
  const float yawrate = applyDeadband(s.yaw, config_.deadband) * config_.yawrate_max;

  yaw_ref_ = wrapPi(yaw_ref_ + yawrate * dt);
  const float c = std::cos(yaw_ref_), sn = std::sin(yaw_ref_);
  const float vn = c * vf - sn * vr, ve = sn * vf + c * vr;
  if (in.landed && vz >= 0.f) vz = 0.f;  // on the ground: never push the reference into it

  stepVelocitySynchronised(axes_[0], axes_[1], vn, ve, dt);
  axes_[2].stepVelocity(vz, dt);
  keepNearEstimate(in);

  writeTrajectory(out);
  out.yawspeed = yawrate;
}

void SetpointGenerator::keepNearEstimate(const GeneratorInput &in) {
  // No windup: the trajectory never runs further than ref_max from where the vehicle is.
  const Estimate &e = in.estimate;
  if (e.xy_valid && std::isfinite(e.x) && std::isfinite(e.y)) {
    const double dx = axes_[0].state().x - static_cast<double>(e.x);
    const double dy = axes_[1].state().x - static_cast<double>(e.y);
    const double d = std::hypot(dx, dy), lead = static_cast<double>(config_.ref_max_xy);
    if (d > lead) {
      const double keep = lead / d;
      axes_[0].shift(dx * (keep - 1.0));
      axes_[1].shift(dy * (keep - 1.0));
    }
  }
  if (e.z_valid && std::isfinite(e.z)) {
    const double z = axes_[2].state().x, ez = static_cast<double>(e.z), lead = static_cast<double>(config_.ref_max_z);
    const double lo = ez - lead, hi = in.landed ? ez : ez + lead;
    if (z < lo) axes_[2].shift(lo - z);
    if (z > hi) {
      axes_[2].shift(hi - z);
      if (in.landed && axes_[2].state().v > 0.0) axes_[2].halt();  // the ground stops it
    }
  }
}

}  // namespace commander
