#include "commander/StateMachine.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

namespace commander {

namespace {

bool inRange(float v) { return std::isfinite(v) && v >= -1.f && v <= 1.f; }

double seconds(uint64_t us) { return static_cast<double>(us) * 1e-6; }

// now - then in seconds, "infinitely old" when `then` is 0 (never) or in the future.
double secondsSince(uint64_t now, uint64_t then) {
  if (then == 0 || then > now) return then == 0 ? 1e12 : 0.0;
  return seconds(now - then);
}

}  // namespace

const char *toString(NavState s) {
  switch (s) {
    case NavState::kPosctl: return "position";
    case NavState::kHold: return "hold";
    case NavState::kDescend: return "descend";
    case NavState::kAltitude: return "altitude";
    case NavState::kOffboard: return "offboard";
    case NavState::kTakeoff: return "takeoff";
    case NavState::kLand: return "land";
  }
  return "?";
}

const char *toString(FailsafeCause c) {
  switch (c) {
    case FailsafeCause::kNone: return "none";
    case FailsafeCause::kVision: return "vision or position estimate lost";
    case FailsafeCause::kRc: return "RC lost";
    case FailsafeCause::kOffboard: return "offboard setpoints lost";
    case FailsafeCause::kArmChain: return "arm chain silent with the probe on the wall";
    case FailsafeCause::kWallForce: return "over-force on the wall";
    case FailsafeCause::kBatteryCritical: return "battery critical";
    case FailsafeCause::kBatteryEmergency: return "battery emergency";
    case FailsafeCause::kServo: return "tilt servo failed";
  }
  return "?";
}

BatteryLevel batteryLevel(float remaining, int driver_warning, float low, float critical, float emergency) {
  int level = std::clamp(driver_warning, 0, 3);
  if (std::isfinite(remaining)) {
    if (remaining < emergency) level = std::max(level, 3);
    else if (remaining < critical) level = std::max(level, 2);
    else if (remaining < low) level = std::max(level, 1);
  }
  return static_cast<BatteryLevel>(level);
}

bool parseNavState(std::string_view name, NavState &out) {
  if (name == "position" || name == "posctl") out = NavState::kPosctl;
  else if (name == "hold" || name == "loiter") out = NavState::kHold;
  else if (name == "offboard") out = NavState::kOffboard;
  else if (name == "takeoff") out = NavState::kTakeoff;
  else if (name == "land") out = NavState::kLand;
  else return false;
  return true;
}

std::string describeChecks(uint32_t bits) {
  static constexpr std::pair<uint32_t, const char *> kNames[] = {
      {kCheckEstimateStale, "no recent position estimate"},
      {kCheckPositionXy, "horizontal position invalid"},
      {kCheckPositionZ, "vertical position invalid"},
      {kCheckVision, "vision lost"},
      {kCheckRc, "RC missing"},
      {kCheckKillSwitch, "kill switch engaged"},
      {kCheckOffboard, "offboard selected without offboard setpoints"},
      {kCheckFailsafe, "failsafe active"},
      {kCheckRecovering, "vision/estimate recovering"},
      {kCheckChain, "controller or allocator silent, or a rotor or tilt servo failed"},
      {kCheckBattery, "battery critical"},
  };
  std::string text;
  for (const auto &[bit, name] : kNames) {
    if (bits & bit) {
      if (!text.empty()) text += ", ";
      text += name;
    }
  }
  return text.empty() ? "none" : text;
}

bool manualInputUsable(const ManualInput &m) {
  return m.valid && inRange(m.roll) && inRange(m.pitch) && inRange(m.yaw) && inRange(m.throttle) && inRange(m.aux1) &&
         inRange(m.aux2) && inRange(m.aux3);
}

StateMachine::StateMachine(const Config &config) { setConfig(config); }

void StateMachine::setConfig(const Config &config) {
  config_ = config;
  land_detector_.setConfig(config.land);
}

std::vector<std::string> StateMachine::takeMessages() { return std::exchange(messages_, {}); }

void StateMachine::message(std::string text) {
  if (messages_.size() < 64) messages_.push_back(std::move(text));  // bounded if nobody drains
}

int StateMachine::modeSlot(float aux2) { return aux2 < -0.5f ? -1 : (aux2 > 0.5f ? 1 : 0); }

static NavState slotMode(int slot) {
  return slot == 1 ? NavState::kOffboard : (slot == 0 ? NavState::kHold : NavState::kPosctl);
}

void StateMachine::update(const Inputs &in) {
  in_ = in;
  const uint64_t now = in.now_us;

  // RC presence: a usable sample within the timeout. Unusable samples (NaN, out of range,
  // valid=false) count as no signal.
  const bool rc_usable_sample = in.rc_new && manualInputUsable(in.rc);
  if (rc_usable_sample) {
    last_rc_ = in.rc;
    last_rc_usable_us_ = in.rc.timestamp_us != 0 ? in.rc.timestamp_us : now;
  }
  const bool rc_lost = secondsSince(now, last_rc_usable_us_) > static_cast<double>(config_.rc_loss_timeout_s);
  if (rc_lost && !status_.rc_lost) {
    status_.rc_lost_since_us = now;
    message("RC lost");
  } else if (!rc_lost && status_.rc_lost && last_rc_usable_us_ != 0) {
    message(rc_seen_ ? "RC regained" : "RC found");
    rc_seen_ = true;
  }
  status_.rc_lost = rc_lost;

  status_.estimate_lost = secondsSince(now, in.estimate_timestamp_us) > static_cast<double>(config_.estimate_timeout_s) ||
                          !in.xy_valid || !in.z_valid;
  const bool vision_stale =
      in.vision_timestamp_us != 0 && secondsSince(now, in.vision_timestamp_us) > static_cast<double>(config_.vision_loss_timeout_s);
  status_.vision_lost = vision_stale || in.dead_reckoning;
  // The descend failsafe latches until vision and the estimate have been good for a while,
  // so a flickering feed does not toggle the mode at the feed rate.
  if (status_.vision_lost || status_.estimate_lost) {
    if (!vision_failsafe_ && status_.armed) message(status_.vision_lost ? "vision lost" : "position estimate lost");
    vision_failsafe_ = true;
    vision_good_since_us_ = 0;
  } else if (vision_failsafe_) {
    if (vision_good_since_us_ == 0) vision_good_since_us_ = now;
    if (secondsSince(now, vision_good_since_us_) >= static_cast<double>(config_.vision_recover_s)) {
      vision_failsafe_ = false;
      if (status_.armed) message("vision and position estimate recovered");
    }
  }
  status_.offboard_lost = secondsSince(now, in.offboard_timestamp_us) > static_cast<double>(config_.offboard_timeout_s);

  // The chain estimate -> controller -> allocator -> actuators. A link that fell silent leaves
  // the actuators holding (or the ESCs dropping) its last command: nothing can fly the vehicle,
  // so the defined action is flight termination (disarm: motors off), with the link named.
  // All rotors failed is the same, and is said so instead of ending as a "landing".
  const double chain_timeout = static_cast<double>(config_.chain_timeout_s);
  const bool controller_silent = in.controller_timestamp_us != 0 && secondsSince(now, in.controller_timestamp_us) > chain_timeout;
  const bool allocator_silent = in.actuator_timestamp_us != 0 && secondsSince(now, in.actuator_timestamp_us) > chain_timeout;
  const uint16_t all_rotors = static_cast<uint16_t>((1u << std::clamp(in.rotor_count, 1, 16)) - 1u);
  const bool all_rotors_failed = (in.failed_rotor_mask & all_rotors) == all_rotors;
  if (in.failed_rotor_mask != status_.failed_rotors) {
    char text[80];
    std::snprintf(text, sizeof(text), "rotor failure: mask 0x%02x%s", static_cast<unsigned>(in.failed_rotor_mask),
                  in.failed_rotor_mask == 0 ? " (all rotors back)" : "");
    message(text);
    status_.failed_rotors = in.failed_rotor_mask;
  }
  // A failed tilt servo: the allocator holds the unit where it is; flying on with less authority
  // near a wall and people is not worth an inspection: the cycle ends and the vehicle lands
  // (selectFailsafe). In flight the mask only grows.
  const uint8_t servos = status_.armed ? static_cast<uint8_t>(status_.failed_servos | in.failed_servo_mask)
                                       : in.failed_servo_mask;
  if (servos != status_.failed_servos) {
    char text[128];
    const bool flying = status_.armed && !status_.landed;
    std::snprintf(text, sizeof(text), "tilt servo failure: mask 0x%02x%s", static_cast<unsigned>(servos),
                  servos == 0 ? " (all servos back)" : flying ? ": NDT cycle aborted, landing after the back-off" : "");
    message(text);
    if (flying && (servos & ~status_.failed_servos) != 0) ++status_.ndt_abort_sequence;
    status_.failed_servos = servos;
  }
  status_.chain_lost = controller_silent || allocator_silent;
  if (status_.armed && (status_.chain_lost || all_rotors_failed)) {
    char why[160];
    if (all_rotors_failed) {
      std::snprintf(why, sizeof(why), "flight termination: all %d rotors failed", in.rotor_count);
    } else {
      // The controller runs on the estimate: both silent for as long means the estimator stopped.
      const bool estimate_silent = secondsSince(now, in.estimate_timestamp_us) > chain_timeout;
      const char *link = estimate_silent     ? "estimator (vehicle_local_position)"
                         : controller_silent ? "controller (vehicle_thrust_setpoint)"
                                             : "allocator (actuator_motors)";
      std::snprintf(why, sizeof(why), "flight termination: %s silent > %.2f s", link, chain_timeout);
    }
    message(std::string("failsafe: ") + why);
    disarm(why);
  }

  if (rc_usable_sample) handleSwitches(in.rc);

  // Landed detection.
  const bool was_landed = status_.landed;
  LandDetectorInput ld;
  ld.now_us = now;
  ld.armed = status_.armed;
  // During the no-position descent the estimate dead-reckons and drifts (it once read 0.9 m/s
  // of sliding on the ground): the detector then judges by thrust and IMU instead.
  ld.estimate_ok = !status_.estimate_lost && in.v_z_valid && in.v_xy_valid && !vision_failsafe_;
  const double chain_timeout_s = static_cast<double>(config_.chain_timeout_s);
  ld.thrust_ok = std::isfinite(in.thrust_z) && secondsSince(now, in.controller_timestamp_us) <= chain_timeout_s;
  ld.thrust_z = in.thrust_z;
  ld.inertial_ok = secondsSince(now, in.imu_timestamp_us) <= chain_timeout_s;
  ld.specific_force_m_s2 = in.specific_force_m_s2;
  ld.rate_rad_s = in.rate_rad_s;
  ld.altitude_m = status_.home_z - in.z;
  ld.vz_m_s = in.vz;
  ld.vxy_m_s = std::hypot(in.vx, in.vy);
  ld.descent_commanded = status_.nav_state == NavState::kLand || status_.nav_state == NavState::kDescend;
  status_.landed = land_detector_.update(ld);
  if (status_.armed && was_landed && !status_.landed) {
    status_.takeoff_time_us = now;
    has_flown_ = true;
    message("airborne");
  } else if (status_.armed && !was_landed && status_.landed) {
    message("landed");
  }

  // Takeoff completes at the target altitude: hold there (PX4 goes to loiter).
  if (status_.armed && status_.user_intention == NavState::kTakeoff && !status_.estimate_lost &&
      in.z <= status_.takeoff_z + config_.takeoff_accept_m) {
    status_.user_intention = NavState::kHold;
    message("takeoff complete: hold");
  }

  // Auto-disarm on the ground.
  if (status_.armed && status_.landed) {
    if (has_flown_ && config_.disarm_land_s > 0.f &&
        secondsSince(now, land_detector_.landedSinceUs()) >= static_cast<double>(config_.disarm_land_s)) {
      disarm("auto-disarm after landing");
    } else if (!has_flown_ && config_.disarm_preflight_s > 0.f &&
               secondsSince(now, status_.armed_time_us) >= static_cast<double>(config_.disarm_preflight_s)) {
      disarm("auto-disarm: no takeoff");
    }
  }

  updateArm();
  updateBattery();
  {
    NavState wanted = status_.user_intention;
    FailsafeCause cause = FailsafeCause::kNone;
    const bool failsafe = status_.armed && selectFailsafe(status_.user_intention, false, wanted, cause);
    advanceDescentGate(failsafe && cause != FailsafeCause::kBatteryEmergency &&
                           (wanted == NavState::kDescend || wanted == NavState::kLand),
                       cause);
  }

  status_.checks_failed = evaluateChecks();
  evaluateNavState();
}

void StateMachine::updateArm() {
  const uint64_t now = in_.now_us;
  const double stale = static_cast<double>(config_.arm_stale_s);
  const bool arm_seen = in_.arm_status_timestamp_us != 0;
  const bool arm_fresh = arm_seen && secondsSince(now, in_.arm_status_timestamp_us) <= stale;
  const bool ft_fresh = in_.ft_timestamp_us == 0 || secondsSince(now, in_.ft_timestamp_us) <= stale;
  const bool flying = status_.armed && !status_.landed;
  if (arm_fresh && ft_fresh) {
    // A force that is not finite says nothing: the contact flag alone decides then.
    const float f = in_.arm_contact_force_n;
    const bool pushing = in_.arm_contact || (std::isfinite(f) && f >= config_.probe_free_force_n);
    if (pushing) {
      probe_free_since_us_ = 0;
      status_.probe_on_wall = true;
    } else {
      if (probe_free_since_us_ == 0) probe_free_since_us_ = now;
      const bool releasing = secondsSince(now, probe_free_since_us_) < static_cast<double>(config_.probe_free_time_s);
      status_.probe_on_wall = status_.probe_on_wall && releasing;
    }
    const float *a = in_.approach_axis;
    const float norm = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    if (status_.probe_on_wall && in_.approach_axis_valid && std::isfinite(norm) && norm > 0.5f) {
      for (int k = 0; k < 3; ++k) axis_[k] = a[k] / norm;
      have_axis_ = true;
    }
    if (status_.arm_chain_lost) {
      status_.arm_chain_lost = false;
      message("arm chain back (arm_status and F/T fresh)");
    }
  } else if (arm_seen && status_.probe_on_wall && !status_.arm_chain_lost) {
    // Silent while the last word was "pushing": nothing will retract the probe, so the vehicle
    // must take it off the wall. The last known state stays (probe_on_wall) until the chain is back.
    status_.arm_chain_lost = true;
    char why[96];
    std::snprintf(why, sizeof(why), "%s silent > %.2f s with the probe on the wall",
                  !arm_fresh ? "arm_status (arm_controller)" : "F/T wrench (ft_sensor)", stale);
    message(std::string("failsafe: ") + why);
    if (flying) requestBackoff(why);
  }

  // The NDT cycle aborted for over-force: something pushes the vehicle into the wall (a gust);
  // the retract alone leaves the airframe free to follow it, so back off and hold.
  if (in_.ndt_timestamp_us != 0) {
    const bool abort_entered = in_.ndt_phase == kNdtPhaseAbort && last_ndt_phase_ != kNdtPhaseAbort;
    // In offboard the companion (or the sortie) flies the vehicle and handles its own aborts.
    const bool offboard = status_.user_intention == NavState::kOffboard;
    if (abort_entered && in_.ndt_last_reason == kNdtReasonForceLimit && flying && !offboard) {
      message("failsafe: NDT cycle aborted for over-force");
      requestBackoff("over-force on the wall");
      wall_backoff_until_us_ = now + static_cast<uint64_t>((backoffDuration_s() + 1.0) * 1e6);
    }
    last_ndt_phase_ = in_.ndt_phase;
  }
  if (wall_backoff_until_us_ != 0) {
    const uint64_t wait_us = static_cast<uint64_t>(static_cast<double>(config_.arm_retract_wait_s) * 1e6);
    const bool active = now < wall_backoff_until_us_ || (status_.probe_on_wall && now < wall_backoff_until_us_ + wait_us);
    if (!active || !flying) wall_backoff_until_us_ = 0;
  }
}

double StateMachine::backoffDuration_s() const {
  if (!(config_.backoff_m > 0.f) || !(config_.backoff_speed_m_s > 0.f)) return 0.0;
  return static_cast<double>(config_.backoff_m / config_.backoff_speed_m_s);
}

bool StateMachine::requestBackoff(const char *why) {
  if (!(config_.backoff_m > 0.f) || !(config_.backoff_speed_m_s > 0.f)) {
    message(std::string("no back-off (COM_BACKOFF_D 0): holding (") + why + ")");
    return false;
  }
  // Horizontal only: the altitude stays, and an axis pointing mostly up or down gives no
  // direction away from a wall.
  const float h = std::hypot(axis_[0], axis_[1]);
  if (!have_axis_ || !(h > 0.3f)) {
    message(std::string("approach axis unknown: holding without back-off (") + why + ")");
    return false;
  }
  status_.backoff_offset[0] = -axis_[0] / h * config_.backoff_m;
  status_.backoff_offset[1] = -axis_[1] / h * config_.backoff_m;
  status_.backoff_speed_m_s = config_.backoff_speed_m_s;
  ++status_.backoff_sequence;
  char text[160];
  std::snprintf(text, sizeof(text), "backing off %.2f m from the wall at %.2f m/s (%s)",
                static_cast<double>(config_.backoff_m), static_cast<double>(config_.backoff_speed_m_s), why);
  message(text);
  return true;
}

void StateMachine::advanceDescentGate(bool wants_descent, FailsafeCause cause) {
  const uint64_t now = in_.now_us;
  if (!wants_descent || !status_.armed) {
    gate_ = DescentGate::kIdle;
    return;
  }
  if (status_.landed) {  // on the ground: nothing to wait for
    gate_ = DescentGate::kOpen;
    return;
  }
  if (gate_ == DescentGate::kIdle) {
    gate_since_us_ = now;
    if (!status_.probe_on_wall) {
      gate_ = DescentGate::kOpen;
      return;
    }
    gate_ = DescentGate::kWaitingForRetract;
    char text[160];
    std::snprintf(text, sizeof(text), "failsafe (%s): the probe is on the wall, holding up to %.1f s for the arm to retract",
                  toString(cause), static_cast<double>(config_.arm_retract_wait_s));
    message(text);
  }
  if (gate_ == DescentGate::kWaitingForRetract) {
    if (!status_.probe_on_wall) {
      // Without a position estimate there is nothing to back off with: descend.
      if (!status_.estimate_lost && requestBackoff("before the failsafe descent")) {
        gate_ = DescentGate::kBackingOff;
        gate_since_us_ = now;
      } else {
        gate_ = DescentGate::kOpen;
      }
    } else if (secondsSince(now, gate_since_us_) >= static_cast<double>(config_.arm_retract_wait_s)) {
      message("the probe is still on the wall: descending anyway (COM_ARM_RETR_T)");
      gate_ = DescentGate::kOpen;
    }
  }
  if (gate_ == DescentGate::kBackingOff) {
    if (status_.estimate_lost || secondsSince(now, gate_since_us_) >= backoffDuration_s() + 0.5) gate_ = DescentGate::kOpen;
  }
}

void StateMachine::updateBattery() {
  if (in_.battery_timestamp_us == 0) return;
  const BatteryLevel level = batteryLevel(in_.battery_remaining, in_.battery_warning, config_.bat_low_thr,
                                          config_.bat_crit_thr, config_.bat_emergen_thr);
  // In flight a level never improves (the voltage recovers under less load); on the ground it follows.
  const BatteryLevel next = status_.armed ? std::max(status_.battery, level) : level;
  if (next > status_.battery && status_.armed) {
    char text[128];
    const double pct = std::isfinite(in_.battery_remaining) ? 100.0 * static_cast<double>(in_.battery_remaining) : std::nan("");
    const bool act = config_.low_bat_action != 0;
    std::snprintf(text, sizeof(text), "battery %s (%.0f %%)%s",
                  next == BatteryLevel::kLow ? "low" : next == BatteryLevel::kCritical ? "critical" : "emergency", pct,
                  next == BatteryLevel::kLow        ? ": no new NDT cycles"
                  : !act                            ? " (COM_LOW_BAT_ACT 0: warning only)"
                  : next == BatteryLevel::kCritical ? ": landing once the arm is off the wall"
                                                    : ": landing now");
    message(text);
  }
  status_.battery = next;
}

void StateMachine::handleSwitches(const ManualInput &m) {
  const bool kill = m.aux3 > 0.5f;
  if (kill && !status_.killed) {
    status_.killed = true;
    message("kill switch engaged: motors stopped");
    if (status_.armed) disarm("kill switch");
  } else if (!kill && status_.killed) {
    status_.killed = false;
    message("kill switch released");
  }
  // The arm switch acts on changes only: a switch already at "arm" at power-up must be cycled.
  if (m.arm_switch != last_arm_switch_) {
    if (last_arm_switch_ != 0) {
      if (m.arm_switch == 2) requestArm(true, false, "RC switch");
      else if (m.arm_switch == 1) requestArm(false, false, "RC switch");
    }
    last_arm_switch_ = m.arm_switch;
  }
  const int slot = modeSlot(m.aux2);
  if (slot != last_mode_slot_) {
    last_mode_slot_ = slot;
    requestMode(slotMode(slot), "RC switch");
  }
}

uint32_t StateMachine::evaluateChecks() const {
  uint32_t bits = 0;
  if (secondsSince(in_.now_us, in_.estimate_timestamp_us) > static_cast<double>(config_.estimate_timeout_s)) {
    bits |= kCheckEstimateStale;
  } else {
    if (!in_.xy_valid) bits |= kCheckPositionXy;
    if (!in_.z_valid) bits |= kCheckPositionZ;
  }
  if (status_.vision_lost) bits |= kCheckVision;
  if (status_.rc_lost) bits |= kCheckRc;
  if (status_.killed) bits |= kCheckKillSwitch;
  if (vision_failsafe_ && !status_.vision_lost && !status_.estimate_lost) bits |= kCheckRecovering;
  if (status_.user_intention == NavState::kOffboard && status_.offboard_lost) bits |= kCheckOffboard;
  if (status_.chain_lost || status_.failed_rotors != 0 || status_.failed_servos != 0) bits |= kCheckChain;
  if (status_.battery >= BatteryLevel::kCritical) bits |= kCheckBattery;
  NavState nav;
  FailsafeCause cause;
  if (selectFailsafe(status_.user_intention, true, nav, cause)) bits |= kCheckFailsafe;
  return bits;
}

bool StateMachine::selectFailsafe(NavState intention, bool gated, NavState &nav, FailsafeCause &cause) const {
  auto set = [&](NavState n, FailsafeCause c) {
    nav = n;
    cause = c;
    return true;
  };
  // A descent waits until the probe is off the wall and the vehicle backed off: holding, or
  // without a position estimate (vision lost for longer than the estimator's dead reckoning)
  // level at a constant height (altitude).
  auto descent = [&](NavState n) {
    if (!gated || gate_ == DescentGate::kOpen) return n;
    return status_.estimate_lost ? NavState::kAltitude : NavState::kHold;
  };
  const bool battery_act = config_.low_bat_action != 0;
  if (battery_act && status_.battery >= BatteryLevel::kEmergency) return set(NavState::kLand, FailsafeCause::kBatteryEmergency);
  if (vision_failsafe_) return set(descent(NavState::kDescend), FailsafeCause::kVision);  // level, slow descent
  // The pilot's landing wins over a back-off: the vehicle is off the wall or the pilot judged it.
  if (status_.arm_chain_lost && intention != NavState::kLand) return set(NavState::kHold, FailsafeCause::kArmChain);
  if (wall_backoff_until_us_ != 0 && intention != NavState::kLand) return set(NavState::kHold, FailsafeCause::kWallForce);
  if (status_.failed_servos != 0) return set(descent(NavState::kLand), FailsafeCause::kServo);
  if (battery_act && status_.battery >= BatteryLevel::kCritical) {
    return set(descent(NavState::kLand), FailsafeCause::kBatteryCritical);
  }
  const bool offboard_ok = intention == NavState::kOffboard && !status_.offboard_lost;
  if (status_.rc_lost && intention != NavState::kLand && !(offboard_ok && config_.rc_loss_offboard_exempt)) {
    const double lost_for = secondsSince(in_.now_us, status_.rc_lost_since_us);
    return set(lost_for >= static_cast<double>(config_.rc_loss_land_s) ? descent(NavState::kLand) : NavState::kHold,
               FailsafeCause::kRc);
  }
  if (intention == NavState::kOffboard && status_.offboard_lost) return set(NavState::kHold, FailsafeCause::kOffboard);
  nav = intention;
  cause = FailsafeCause::kNone;
  return false;
}

void StateMachine::evaluateNavState() {
  NavState nav = status_.user_intention;
  FailsafeCause cause = FailsafeCause::kNone;
  // selectFailsafe leaves the intention and no cause when it finds no failsafe.
  const bool failsafe = status_.armed && selectFailsafe(status_.user_intention, true, nav, cause);
  status_.failsafe_cause = cause;
  if (failsafe && !status_.failsafe) message(std::string("failsafe: ") + toString(nav));
  if (failsafe && status_.failsafe && nav != status_.nav_state) message(std::string("failsafe: ") + toString(nav));
  if (!failsafe && status_.failsafe && status_.armed) message(std::string("failsafe cleared: ") + toString(nav));
  if (nav != status_.nav_state) {
    ++status_.mode_sequence;
  }
  status_.nav_state = nav;
  status_.failsafe = failsafe;
  uint8_t bits = 0;
  if (status_.rc_lost) bits |= kFailureRcLost;
  if (status_.vision_lost) bits |= kFailureVisionLost;
  if (status_.estimate_lost) bits |= kFailureEstimate;
  if (status_.chain_lost || status_.failed_rotors != 0 || status_.failed_servos != 0) bits |= kFailureActuator;
  if (status_.arm_chain_lost) bits |= kFailureArmChain;
  if (status_.battery >= BatteryLevel::kCritical) bits |= kFailureBattery;
  status_.failure_bits = bits;
}

Result StateMachine::requestArm(bool arm, bool force, const char *source) {
  auto refuse = [&](std::string why) {
    message(why);
    return Result{false, std::move(why)};
  };
  if (arm) {
    if (status_.armed) return {true, {}};
    const uint32_t checks = evaluateChecks();
    status_.checks_failed = checks;
    if (checks != 0) return refuse(std::string("arming refused (") + source + "): " + describeChecks(checks));
    status_.armed = true;
    status_.armed_time_us = in_.now_us;
    status_.takeoff_time_us = 0;
    status_.home_z = in_.z;
    status_.takeoff_z = in_.z;
    status_.landed = true;
    land_detector_.reset(in_.now_us);
    has_flown_ = false;
    message(std::string("armed (") + source + ")");
    evaluateNavState();
    return {true, {}};
  }
  if (!status_.armed) return {true, {}};
  if (!status_.landed && !force) return refuse(std::string("disarm refused (") + source + "): not landed");
  disarm(source);
  return {true, {}};
}

void StateMachine::disarm(const char *why) {
  status_.armed = false;
  status_.armed_time_us = 0;
  status_.landed = true;
  land_detector_.reset(in_.now_us);
  if (status_.user_intention == NavState::kTakeoff || status_.user_intention == NavState::kLand) {
    status_.user_intention = last_mode_slot_ == -2 ? NavState::kPosctl : slotMode(last_mode_slot_);
  }
  message(std::string("disarmed (") + why + ")");
  evaluateNavState();
}

Result StateMachine::requestMode(NavState intention, const char *source) {
  auto refuse = [&](const std::string &why) {
    std::string text = std::string(toString(intention)) + " refused (" + source + "): " + why;
    message(text);
    return Result{false, text};
  };
  switch (intention) {
    case NavState::kDescend:
      return refuse("descend is a failsafe, not a selectable mode");
    case NavState::kAltitude:
      return refuse("altitude is a failsafe, not a selectable mode");
    case NavState::kTakeoff:
      return requestTakeoff(config_.takeoff_alt_m, source);
    case NavState::kLand:
      if (!status_.armed) return refuse("disarmed");
      break;
    case NavState::kPosctl:
      if (status_.armed && status_.rc_lost) return refuse("RC missing");
      if (status_.armed && status_.estimate_lost) return refuse("position estimate invalid");
      break;
    case NavState::kHold:
      if (status_.armed && status_.estimate_lost) return refuse("position estimate invalid");
      break;
    case NavState::kOffboard:
      if (status_.offboard_lost) return refuse("no recent offboard setpoint");
      break;
  }
  if (status_.user_intention != intention) {
    status_.user_intention = intention;
    message(std::string("mode ") + toString(intention) + " (" + source + ")");
  }
  evaluateNavState();
  return {true, {}};
}

Result StateMachine::requestTakeoff(float altitude_m, const char *source) {
  auto refuse = [&](const std::string &why) {
    std::string text = std::string("takeoff refused (") + source + "): " + why;
    message(text);
    return Result{false, text};
  };
  if (std::isnan(altitude_m)) altitude_m = config_.takeoff_alt_m;
  if (!std::isfinite(altitude_m) || altitude_m <= 0.f || altitude_m > 50.f) {
    char buf[64];
    std::snprintf(buf, sizeof(buf), "altitude %g m outside (0, 50]", static_cast<double>(altitude_m));
    return refuse(buf);
  }
  if (!status_.armed) return refuse("disarmed");
  if (!status_.landed) return refuse("already flying");
  if (status_.estimate_lost) return refuse("position estimate invalid");
  status_.takeoff_z = status_.home_z - altitude_m;
  status_.user_intention = NavState::kTakeoff;
  ++status_.mode_sequence;  // a new target is a new takeoff even if the mode was takeoff already
  char buf[80];
  std::snprintf(buf, sizeof(buf), "takeoff to %.2f m (%s)", static_cast<double>(altitude_m), source);
  message(buf);
  evaluateNavState();
  return {true, {}};
}

Result StateMachine::command(const Command &cmd) {
  switch (cmd.command) {
    case kCmdArmDisarm:
      return requestArm(cmd.param1 > 0.5f, cmd.param2 == kForceDisarmMagic, "command");
    case kCmdNavTakeoff:
      return requestTakeoff(cmd.param7, "command");
    case kCmdNavLand:
      return requestMode(NavState::kLand, "command");
    case kCmdDoSetMode: {
      const long main = std::isfinite(cmd.param2) ? std::lround(cmd.param2) : -1;
      const long sub = std::isfinite(cmd.param3) ? std::lround(cmd.param3) : -1;
      if (main == kMainModePosctl) return requestMode(NavState::kPosctl, "command");
      if (main == kMainModeOffboard) return requestMode(NavState::kOffboard, "command");
      if (main == kMainModeAuto && sub == kSubModeLoiter) return requestMode(NavState::kHold, "command");
      if (main == kMainModeAuto && sub == kSubModeLand) return requestMode(NavState::kLand, "command");
      if (main == kMainModeAuto && sub == kSubModeTakeoff) return requestTakeoff(NAN, "command");
      std::string text = "set mode refused: unsupported mode " + std::to_string(main) + "/" + std::to_string(sub);
      message(text);
      return {false, text};
    }
    default: {
      std::string text = "command " + std::to_string(cmd.command) + " unsupported";
      message(text);
      return {false, text};
    }
  }
}

}  // namespace commander
