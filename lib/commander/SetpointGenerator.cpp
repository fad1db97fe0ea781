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

// Signed stopping distance from speed v at deceleration a.
float stopping(float v, float a) { return a > 0.f && std::isfinite(v) ? v * std::fabs(v) / (2.f * a) : 0.f; }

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

bool SetpointGenerator::enter(const GeneratorInput &in) {
  const Estimate &e = in.estimate;
  // Takeoff completes just short of the target: hold the takeoff column and finish the climb
  // ramp to the target, rather than the climbing vehicle's stopping point (an overshoot).
  hold_ramp_ = false;
  if (initialised_ && mode_ == NavState::kTakeoff && in.nav_state == NavState::kHold && std::isfinite(in.takeoff_z)) {
    mode_ = in.nav_state;
    sequence_ = in.mode_sequence;
    ref_[2] = takeoff_z_sp_;
    hold_ramp_ = true;
    last_est_ = e;
    return true;
  }
  mode_ = in.nav_state;
  sequence_ = in.mode_sequence;
  yaw_ref_ = std::isfinite(e.heading) ? e.heading : 0.f;
  switch (in.nav_state) {
    case NavState::kDescend:
    case NavState::kOffboard:
      break;  // no position needed
    default:
      if (!e.xy_valid || !e.z_valid || !std::isfinite(e.x) || !std::isfinite(e.y) || !std::isfinite(e.z)) {
        return false;
      }
      ref_[0] = e.x;
      ref_[1] = e.y;
      ref_[2] = e.z;
      if (in.nav_state == NavState::kHold || in.nav_state == NavState::kLand) {
        // Hold where a braking vehicle would stop, not where it was: no snap-back.
        if (e.v_xy_valid) {
          ref_[0] += stopping(e.vx, config_.brake_acc);
          ref_[1] += stopping(e.vy, config_.brake_acc);
        }
        if (in.nav_state == NavState::kHold && e.v_z_valid) ref_[2] += stopping(e.vz, config_.brake_acc);
      }
      takeoff_z_sp_ = e.z;
      break;
  }
  if (in.nav_state == NavState::kOffboard) have_offboard_ = false;
  initialised_ = true;
  last_est_ = e;
  return true;
}

void SetpointGenerator::applyEstimatorReset(const Estimate &e) {
  // The estimate jumped: move the references with it so the vehicle does not.
  if (e.xy_reset_counter != last_est_.xy_reset_counter && std::isfinite(e.x - last_est_.x) &&
      std::isfinite(e.y - last_est_.y)) {
    ref_[0] += e.x - last_est_.x;
    ref_[1] += e.y - last_est_.y;
  }
  if (e.z_reset_counter != last_est_.z_reset_counter && std::isfinite(e.z - last_est_.z)) {
    const float dz = e.z - last_est_.z;
    ref_[2] += dz;
    takeoff_z_sp_ += dz;
  }
}

bool SetpointGenerator::step(const GeneratorInput &in, Setpoint &out) {
  if (!initialised_ || in.nav_state != mode_ || in.mode_sequence != sequence_) {
    if (!enter(in)) return false;
  } else {
    applyEstimatorReset(in.estimate);
  }
  const float dt = std::isfinite(in.dt_s) ? std::clamp(in.dt_s, 0.f, 0.1f) : 0.f;  // a pause is no leap
  out = emptySetpoint();
  switch (mode_) {
    case NavState::kPosctl:
      positionMode(in, out);
      break;
    case NavState::kHold:
      for (int i = 0; i < 3; ++i) {
        out.position[i] = ref_[i];
        out.velocity[i] = 0.f;
      }
      if (hold_ramp_) {
        const float step_z = config_.takeoff_speed * dt;
        hold_ramp_ = ref_[2] > in.takeoff_z + step_z;
        ref_[2] = hold_ramp_ ? ref_[2] - step_z : in.takeoff_z;
        out.position[2] = ref_[2];
        out.velocity[2] = hold_ramp_ ? -config_.takeoff_speed : 0.f;
      }
      out.yaw = yaw_ref_;
      break;
    case NavState::kTakeoff: {
      const float target = in.takeoff_z;
      const float step_z = config_.takeoff_speed * dt;
      const bool climbing = takeoff_z_sp_ > target + step_z;
      takeoff_z_sp_ = climbing ? takeoff_z_sp_ - step_z : target;
      out.position[0] = ref_[0];
      out.position[1] = ref_[1];
      out.position[2] = takeoff_z_sp_;
      out.velocity[0] = out.velocity[1] = 0.f;
      out.velocity[2] = climbing ? -config_.takeoff_speed : 0.f;
      out.yaw = yaw_ref_;
      break;
    }
    case NavState::kLand:
      out.position[0] = ref_[0];
      out.position[1] = ref_[1];
      out.velocity[0] = out.velocity[1] = 0.f;
      out.velocity[2] = config_.land_speed;
      out.yaw = yaw_ref_;
      break;
    case NavState::kDescend:
      // No position: keep the attitude level (no horizontal acceleration) and sink slowly.
      out.velocity[2] = config_.descend_speed;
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
      } else if (in.estimate.xy_valid && in.estimate.z_valid) {
        // Nothing sane yet: hold where we are.
        out.position[0] = in.estimate.x;
        out.position[1] = in.estimate.y;
        out.position[2] = in.estimate.z;
        out.yaw = yaw_ref_;
      } else {
        out.velocity[0] = out.velocity[1] = out.velocity[2] = 0.f;
      }
      break;
  }
  last_est_ = in.estimate;
  return true;
}

void SetpointGenerator::positionMode(const GeneratorInput &in, Setpoint &out) {
  const Estimate &e = in.estimate;
  const float dt = std::isfinite(in.dt_s) ? std::clamp(in.dt_s, 0.f, 0.1f) : 0.f;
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
  ref_[0] += vn * dt;
  ref_[1] += ve * dt;
  ref_[2] += vz * dt;

  // No windup: the reference never runs further than ref_max from where the vehicle is.
  if (e.xy_valid && std::isfinite(e.x) && std::isfinite(e.y)) {
    const float dx = ref_[0] - e.x, dy = ref_[1] - e.y;
    const float d = std::hypot(dx, dy);
    if (d > config_.ref_max_xy && d > 0.f) {
      ref_[0] = e.x + dx * config_.ref_max_xy / d;
      ref_[1] = e.y + dy * config_.ref_max_xy / d;
    }
  }
  if (e.z_valid && std::isfinite(e.z)) {
    ref_[2] = std::clamp(ref_[2], e.z - config_.ref_max_z, e.z + config_.ref_max_z);
    if (in.landed) ref_[2] = std::min(ref_[2], e.z);
  }

  out.position[0] = ref_[0];
  out.position[1] = ref_[1];
  out.position[2] = ref_[2];
  out.velocity[0] = vn;
  out.velocity[1] = ve;
  out.velocity[2] = vz;
  out.yaw = yaw_ref_;
  out.yawspeed = yawrate;
}

}  // namespace commander
