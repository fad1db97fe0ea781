#include "ndt/NdtMission.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>

namespace omnindt::ndt {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double seconds(uint64_t from_us, uint64_t to_us) { return to_us > from_us ? 1e-6 * static_cast<double>(to_us - from_us) : 0.0; }

bool fresh(uint64_t received_us, uint64_t now_us, double timeout) {
  return received_us != 0 && received_us <= now_us && seconds(received_us, now_us) <= timeout;
}

double moveTowards(double value, double target, double step) {
  return value < target ? std::min(value + step, target) : std::max(value - step, target);
}

double clamp01(double v) { return std::isfinite(v) ? std::clamp(v, 0.0, 1.0) : 0.0; }

std::string format(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
std::string format(const char *fmt, ...) {
  char buf[200];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof(buf), fmt, args);
  va_end(args);
  return buf;
}

bool orthonormal(const Eigen::Matrix3d &r) {
  return r.allFinite() && (r.transpose() * r - Eigen::Matrix3d::Identity()).norm() < 1e-6 && r.determinant() > 0.0;
}

}  // namespace

const char *toString(Phase phase) {
  static const char *const names[] = {"IDLE", "HOME", "PRIME", "TARE", "APPROACH", "CONTACT", "MEASURE", "RETRACT", "ABORT"};
  const auto i = static_cast<size_t>(phase);
  return i < std::size(names) ? names[i] : "?";
}

const char *toString(Reason reason) {
  static const char *const names[] = {"none",         "contact_lost", "force_limit", "ft_stale",     "ft_saturated",
                                      "no_reading",   "rc_loss",      "vision_loss", "base_drift",   "low_battery",
                                      "pilot_abort",  "command_abort", "arm_fault",  "tare_failed",  "pump_failed",
                                      "not_flying",   "no_contact"};
  const auto i = static_cast<size_t>(reason);
  return i < std::size(names) ? names[i] : "?";
}

const char *toString(Source source) {
  static const char *const names[] = {"none", "rc", "command", "shell", "sortie"};
  const auto i = static_cast<size_t>(source);
  return i < std::size(names) ? names[i] : "?";
}

omnindt::Status validate(const Config &c) {
  using omnindt::Status;  // ndt::Status is the mission's status
  const double values[] = {c.stale_timeout_s, c.home_timeout_s, c.still_speed_m_s, c.settle_time_s, c.prime_duration_s, c.pump_timeout_s,
                           c.tare_timeout_s, c.touch_force_n, c.touch_time_s, c.approach_timeout_s, c.approach_distance_m,
                           c.force_setpoint_n, c.force_rate_n_s, c.force_tolerance_n, c.seat_time_s, c.contact_timeout_s, c.window_s, c.settled_band_n, c.settled_wait_s,
                           c.thickness_tolerance_mm, c.measure_timeout_s, c.reseat_drop_n, c.free_force_n, c.position_tolerance_m,
                           c.retract_timeout_s, c.force_max_n, c.loss_force_n, c.loss_time_s, c.drift_max_m, c.battery_min,
                           c.arm_hold_time_s, c.hover_speed_m_s, c.point_radius_m};
  for (double v : values) {
    if (!std::isfinite(v) || v < 0.0) {
      return Status::failure("every time, force, distance and threshold must be finite and >= 0");
    }
  }
  if (c.stale_timeout_s <= 0 || c.home_timeout_s <= 0 || c.still_speed_m_s <= 0 || c.pump_timeout_s <= 0 || c.tare_timeout_s <= 0 ||
      c.approach_timeout_s <= 0 || c.approach_distance_m <= 0 || c.force_rate_n_s <= 0 || c.force_tolerance_n <= 0 ||
      c.contact_timeout_s <= 0 || c.window_s <= 0 || c.measure_timeout_s <= 0 || c.free_force_n <= 0 ||
      c.position_tolerance_m <= 0 || c.retract_timeout_s <= 0 || c.drift_max_m <= 0 || c.hover_speed_m_s <= 0) {
    return Status::failure("timeouts, speeds, rates, tolerances and limits must be > 0");
  }
  if (c.force_setpoint_n <= 0) return Status::failure("F_D must be > 0");
  if (c.touch_force_n <= 0 || c.touch_force_n > c.force_setpoint_n) return Status::failure("touch force must be in (0, F_D]");
  if (c.loss_force_n >= c.touch_force_n) return Status::failure("contact loss force must be below the touch force");
  if (c.reseat_drop_n >= c.force_setpoint_n) return Status::failure("re-seat drop must be below F_D");
  if (c.force_max_n <= c.force_setpoint_n + c.force_tolerance_n) {
    return Status::failure("force limit must exceed F_D + tolerance");
  }
  if (c.tare_tries < 1) return Status::failure("tare tries must be >= 1");
  if (c.samples_required < 1) return Status::failure("samples required must be >= 1");
  if (c.min_echoes < 0 || c.min_echoes > 3) return Status::failure("minimum echo count must be in [0, 3]");
  if (c.reseats < 0) return Status::failure("re-seats must be >= 0");
  if (c.battery_min >= 1.0) return Status::failure("battery minimum must be below 1");
  if (c.battery_warning < 0 || c.battery_warning > 4) return Status::failure("battery warning level must be in [0, 4]");
  if (!c.mount_translation_m.allFinite() || !orthonormal(c.mount_rotation) || !orthonormal(c.ft_to_tool)) {
    return Status::failure("mount pose or F/T rotation not finite / not a rotation");
  }
  return Status::success();
}

bool Status::sameAs(const Status &o) const {
  return phase == o.phase && point_id == o.point_id && cycle == o.cycle && cycles_ok == o.cycles_ok &&
         cycles_failed == o.cycles_failed && reseats == o.reseats && source == o.source && last_reason == o.last_reason &&
         active == o.active;
}

RcSwitch::Edge RcSwitch::update(bool available, double value) {
  if (!available || !std::isfinite(value)) {
    level_ = Level::Unknown;  // after a loss an edge needs a seen opposite level again
    return Edge::None;
  }
  const Level next = value > 0.5 ? Level::On : value < -0.5 ? Level::Off : level_;
  const Level before = level_;
  level_ = next;
  if (before == Level::Off && next == Level::On) return Edge::Rising;
  if (before == Level::On && next == Level::Off) return Edge::Falling;
  return Edge::None;
}

// What the step's input says, judged once.
struct NdtMission::Health {
  bool arm_ok{false};        // fresh and finite
  bool ft_fresh{false};      // fresh, not stale, finite
  bool ft_saturated{false};
  bool status_fresh{false};
  bool flying{false};       // armed, in the air, position held by a position mode
  bool pose_ok{false};       // fresh and finite
  bool slow{false};         // |v| below hover_speed_m_s
  bool rc_lost{false};
  bool vision_lost{false};
  bool battery_low{false};
  bool rc_available{false};
  std::string battery_text;
};

NdtMission::NdtMission(const Config &config) {
  if (validate(config)) pending_ = config;
  c_ = pending_;
}

omnindt::Status NdtMission::setConfig(const Config &config) {
  omnindt::Status status = validate(config);
  if (status) pending_ = config;
  return status;
}

NdtMission::Health NdtMission::assess(const Input &in) const {
  const Config &c = status_.active ? c_ : pending_;
  const uint64_t now = in.now_us;
  Health h;
  const ArmInput &a = in.arm;
  h.arm_ok = fresh(a.received_us, now, c.stale_timeout_s) && a.tip_position_m.allFinite() &&
            a.tip_orientation.coeffs().allFinite() && std::abs(a.tip_orientation.norm() - 1.0) < 0.1 &&
            std::isfinite(a.contact_force_n);
  const FtInput &f = in.ft;
  h.ft_fresh = fresh(f.received_us, now, c.stale_timeout_s) && !f.stale && !f.not_finite && f.force.allFinite();
  h.ft_saturated = fresh(f.received_us, now, c.stale_timeout_s) && f.saturated;
  const VehicleInput &v = in.vehicle;
  h.status_fresh = fresh(v.status_received_us, now, c.stale_timeout_s);
  h.flying = h.status_fresh && v.armed && !v.landed && v.position_mode;
  h.rc_lost = h.status_fresh && v.rc_lost;
  h.vision_lost = h.status_fresh && v.vision_lost;
  h.pose_ok = fresh(v.pose_received_us, now, c.stale_timeout_s) && v.position.allFinite() && v.velocity.allFinite() &&
             v.attitude.coeffs().allFinite() && std::abs(v.attitude.norm() - 1.0) < 0.1;
  h.slow = h.pose_ok && v.velocity.norm() < c.hover_speed_m_s;
  if (v.battery_received_us != 0) {
    if (std::isfinite(v.battery_remaining) && v.battery_remaining < c.battery_min) {
      h.battery_low = true;
      h.battery_text = format("%.0f %% remaining", 100.0 * v.battery_remaining);
    } else if (c.battery_warning > 0 && v.battery_warning >= c.battery_warning) {
      h.battery_low = true;
      h.battery_text = format("battery warning %d", v.battery_warning);
    }
  }
  h.rc_available = fresh(in.rc.received_us, now, c.stale_timeout_s) && in.rc.valid && !h.rc_lost;
  return h;
}

const Output &NdtMission::step(const Input &in, const std::vector<CommandRequest> &commands) {
  dt_ = last_now_us_ != 0 ? seconds(last_now_us_, in.now_us) : 0.0;
  last_now_us_ = std::max(last_now_us_, in.now_us);
  in_ = in;
  in_.now_us = last_now_us_;  // time never goes backwards inside the machine
  out_.pump.publish = false;
  out_.tare.publish = false;
  out_.record.reset();
  out_.results.clear();
  out_.log.clear();
  pending_record_.reset();

  const Health h = assess(in_);
  updateStillness();

  std::vector<CommandRequest> requests;
  switch (rc_.update(h.rc_available, in_.rc.ndt_switch)) {
    case RcSwitch::Edge::Rising:
      if (!status_.active) {
        const bool same_point = any_cycle_ && have_cycle_base_ && h.pose_ok &&
                               (in_.vehicle.position - cycle_base_).norm() <= pending_.point_radius_m;
        requests.push_back({same_point ? Action::Next : Action::Start, Source::Rc, -1, 0});
      }
      break;
    case RcSwitch::Edge::Falling:
      if (status_.active) requests.push_back({Action::Abort, Source::Rc, -1, 0});
      break;
    case RcSwitch::Edge::None:
      break;
  }
  requests.insert(requests.end(), commands.begin(), commands.end());
  for (const CommandRequest &r : requests) out_.results.push_back(handle(r, h));

  if (status_.active) {
    if (const std::optional<Reason> reason = abortCheck(h)) abort(*reason, last_detail_);
  }
  if (status_.active) runPhase(h);
  composeOutputs(h);
  return out_;
}

void NdtMission::updateStillness() {
  const ArmInput &a = in_.arm;
  const bool usable = a.received_us != 0 && a.tip_position_m.allFinite();
  if (!usable) {
    still_for_s_ = 0.0;
    have_last_tip_ = false;
    return;
  }
  if (have_last_tip_ && dt_ > 0.0) {
    const double speed = (a.tip_position_m - last_tip_).norm() / dt_;
    const double limit = (status_.active ? c_ : pending_).still_speed_m_s;
    still_for_s_ = speed < limit ? still_for_s_ + dt_ : 0.0;
  }
  last_tip_ = a.tip_position_m;
  have_last_tip_ = true;
}

std::optional<Reason> NdtMission::startRefusal(const Health &h) {
  const Config &c = pending_;
  const ArmInput &a = in_.arm;
  const auto fail = [&](Reason reason, std::string detail) {
    last_detail_ = std::move(detail);
    return std::optional<Reason>(reason);
  };
  if (c.require_flying) {
    if (h.rc_lost) return fail(Reason::RcLoss, "RC lost");
    if (h.vision_lost) return fail(Reason::VisionLoss, "vision lost");
    if (!h.pose_ok) return fail(Reason::VisionLoss, "no fresh, finite position estimate");
    if (!h.status_fresh) return fail(Reason::NotFlying, "no vehicle status");
    if (!h.flying) return fail(Reason::NotFlying, "not flying in a position mode");
    if (!h.slow) return fail(Reason::NotFlying, format("moving at %.2f m/s", in_.vehicle.velocity.norm()));
  }
  if (h.battery_low) return fail(Reason::LowBattery, h.battery_text);
  if (!h.arm_ok) return fail(Reason::ArmFault, a.received_us == 0 ? "no arm status" : "arm status stale or not finite");
  if (h.ft_saturated) return fail(Reason::FtSaturated, "F/T saturated");
  if (!h.ft_fresh) return fail(Reason::FtStale, "F/T wrench stale or not finite");
  return std::nullopt;
}

CommandResult NdtMission::handle(const CommandRequest &req, const Health &h) {
  CommandResult r;
  r.tag = req.tag;
  r.action = req.action;
  r.source = req.source;
  if (req.action == Action::Abort) {
    r.accepted = true;
    if (!status_.active) {
      r.message = "no cycle running";
    } else if (status_.phase == Phase::Abort) {
      r.message = "already aborting";
    } else if (final_leg_) {
      r.message = "cycle complete, the arm is already going home";
    } else {
      abort(req.source == Source::Rc ? Reason::PilotAbort : Reason::CommandAbort,
            std::string("by ") + toString(req.source));
      r.message = "aborting";
    }
    return r;
  }
  if (status_.active) {
    r.message = std::string("busy: a cycle is running (") + toString(status_.phase) + ")";
    out_.log.push_back({true, "ndt: " + std::string(req.action == Action::Start ? "start" : "next") + " refused, " + r.message});
    return r;
  }
  if (req.point_id > static_cast<int64_t>(std::numeric_limits<uint32_t>::max())) {
    r.message = "point id out of range";
    out_.log.push_back({true, "ndt: start refused, " + r.message});
    return r;
  }
  if (const std::optional<Reason> refusal = startRefusal(h)) {
    r.reason = *refusal;
    status_.last_reason = *refusal;
    r.message = std::string("refused: ") + toString(*refusal) + " (" + last_detail_ + ")";
    out_.log.push_back({true, "ndt: start " + r.message});
    return r;
  }
  uint32_t point = 0;
  bool same = false;
  if (req.point_id >= 0) {
    point = static_cast<uint32_t>(req.point_id);
    same = any_cycle_ && point == status_.point_id;
  } else if (req.action == Action::Next) {
    point = any_cycle_ ? status_.point_id : 0;
    same = any_cycle_;
  } else {
    point = any_cycle_ ? status_.point_id + 1 : 0;
  }
  startCycle(req.source, point, same);
  r.accepted = true;
  r.message = format("cycle %u on point %u started", status_.cycle, status_.point_id);
  return r;
}

void NdtMission::startCycle(Source source, uint32_t point_id, bool same_point) {
  c_ = pending_;
  status_.active = true;
  status_.point_id = point_id;
  status_.cycle = same_point ? static_cast<uint16_t>(status_.cycle + 1) : 1;
  status_.reseats = 0;
  status_.source = source;
  ever_active_ = true;
  any_cycle_ = true;
  cycle_start_us_ = in_.now_us;
  final_leg_ = may_touch_ = contact_made_ = have_latched_ = have_contact_base_ = false;
  drift_max_m_ = 0.0;
  have_cycle_base_ = in_.vehicle.position.allFinite() && in_.vehicle.pose_received_us != 0;
  if (have_cycle_base_) cycle_base_ = in_.vehicle.position;
  contact_for_s_ = low_force_for_s_ = hold_for_s_ = mode_mismatch_for_s_ = settle_for_s_ = 0.0;
  force_command_n_ = 0.0;
  tare_try_ = 0;
  pump_running_ = saw_pump_run_ = false;
  reseats_done_ = 0;
  accepted_.clear();
  rejected_us_.clear();
  forces_.clear();
  measure_start_us_ = 0;
  status_.phase = Phase::Idle;
  enter(Phase::Home, Sub::None, std::string("start by ") + toString(source));
}

void NdtMission::enter(Phase phase, Sub sub, const std::string &note, bool warning) {
  const Phase from = status_.phase;
  status_.phase = phase;
  sub_ = sub;
  phase_start_us_ = sub_start_us_ = try_start_us_ = in_.now_us;
  settle_for_s_ = contact_for_s_ = 0.0;
  std::string line = format("ndt p%u c%u: %s -> %s", status_.point_id, status_.cycle, toString(from), toString(phase));
  if (!note.empty()) line += " (" + note + ")";
  out_.log.push_back({warning, line});

  switch (phase) {
    case Phase::Prime:
      ++pump_id_;
      out_.pump = {true, pump_id_, true, c_.prime_duration_s};
      pump_running_ = true;
      saw_pump_run_ = false;
      break;
    case Phase::Tare:
      tare_try_ = 1;
      sub_ = Sub::WaitStill;
      break;
    case Phase::Approach:
      latched_position_ = in_.arm.tip_position_m;
      latched_orientation_ = in_.arm.tip_orientation.normalized();
      have_latched_ = true;
      may_touch_ = true;
      force_command_n_ = c_.touch_force_n;
      break;
    case Phase::Measure:
      accepted_.clear();
      rejected_us_.clear();
      forces_.clear();
      measure_start_us_ = in_.now_us;
      break;
    default:
      break;
  }
}

void NdtMission::finish(const std::string &note, bool warning) {
  if (pump_running_) {
    ++pump_id_;
    out_.pump = {true, pump_id_, false, 0.0};
    pump_running_ = false;
  }
  enter(Phase::Idle, Sub::None, note, warning);
  status_.active = false;
}

void NdtMission::abort(Reason reason, const std::string &detail) {
  if (!status_.active || status_.phase == Phase::Abort || final_leg_) return;
  const Phase from = status_.phase;
  status_.last_reason = reason;
  emitRecord(false, reason);
  ++status_.cycles_failed;
  if (pump_running_) {
    ++pump_id_;
    out_.pump = {true, pump_id_, false, 0.0};
    pump_running_ = false;
  }
  enter(Phase::Abort, may_touch_ ? Sub::AbortRetract : Sub::AbortHome,
        std::string(toString(reason)) + " in " + toString(from) + (detail.empty() ? "" : ": " + detail), true);
}

std::optional<Reason> NdtMission::abortCheck(const Health &h) {
  if (status_.phase == Phase::Abort || final_leg_) return std::nullopt;
  const auto fail = [&](Reason reason, std::string detail) {
    last_detail_ = std::move(detail);
    return std::optional<Reason>(reason);
  };
  const Phase p = status_.phase;
  const ArmInput &a = in_.arm;
  const bool force_phase = p == Phase::Approach || p == Phase::Contact || p == Phase::Measure;
  const bool touching = (p == Phase::Contact || p == Phase::Measure) && contact_made_;
  const bool free_air = p == Phase::Home || p == Phase::Prime || p == Phase::Tare;

  // Timers first, so that each check reads this step's value.
  const bool excused_hold = a.hold_reason == ArmHoldReason::FtInvalid && !in_.ft.tared && free_air;
  hold_for_s_ = h.arm_ok && a.hold && !excused_hold ? hold_for_s_ + dt_ : 0.0;
  mode_mismatch_for_s_ = h.arm_ok && a.mode != last_commanded_mode_ ? mode_mismatch_for_s_ + dt_ : 0.0;
  low_force_for_s_ = touching && h.arm_ok && a.contact_force_n < c_.loss_force_n ? low_force_for_s_ + dt_ : 0.0;
  if (touching && have_contact_base_ && h.pose_ok) {
    drift_max_m_ = std::max(drift_max_m_, (in_.vehicle.position - contact_base_).norm());
  }

  if (force_phase && (a.aborted || (h.arm_ok && a.contact_force_n > c_.force_max_n))) {
    return fail(Reason::ForceLimit, a.aborted ? "the arm latched an over-force abort" : format("%.2f N", a.contact_force_n));
  }
  if (h.ft_saturated) return fail(Reason::FtSaturated, "F/T saturated");
  if (!h.ft_fresh) return fail(Reason::FtStale, "F/T wrench stale or not finite");
  if (!h.arm_ok) return fail(Reason::ArmFault, "arm status stale or not finite");
  if (hold_for_s_ > c_.arm_hold_time_s) return fail(Reason::ArmFault, format("arm holding (reason %u)", static_cast<unsigned>(a.hold_reason)));
  if (mode_mismatch_for_s_ > c_.stale_timeout_s) {
    return fail(Reason::ArmFault, format("arm in mode %u, commanded %u", static_cast<unsigned>(a.mode),
                                         static_cast<unsigned>(last_commanded_mode_)));
  }
  if (touching && (a.contact_lost || low_force_for_s_ >= c_.loss_time_s)) {
    return fail(Reason::ContactLost, format("%.2f N", a.contact_force_n));
  }
  if (h.vision_lost) return fail(Reason::VisionLoss, "vision lost");
  if (c_.require_flying && !h.pose_ok) return fail(Reason::VisionLoss, "position estimate stale or not finite");
  if (h.rc_lost) return fail(Reason::RcLoss, "RC lost");
  if (c_.require_flying && !h.flying) return fail(Reason::NotFlying, "not flying in a position mode");
  if (touching && drift_max_m_ > c_.drift_max_m) return fail(Reason::BaseDrift, format("%.3f m", drift_max_m_));
  if (h.battery_low) return fail(Reason::LowBattery, h.battery_text);
  return std::nullopt;
}

double NdtMission::settledBand(double in_measure_s) const {
  constexpr double kNone = std::numeric_limits<double>::infinity();
  if (c_.settled_band_n <= 0.0 || c_.settled_band_n >= c_.force_tolerance_n) return kNone;
  if (in_measure_s < c_.settled_wait_s) return c_.settled_band_n;
  // Widening, not dropped at once (gusts: the force never settles in the band; the window that
  // starts as the wait ends starts right after the last unsettled force, and no better).
  const double widen_s = c_.measure_timeout_s - c_.settled_wait_s;
  if (widen_s <= 0.0 || in_measure_s >= c_.measure_timeout_s) return kNone;
  return c_.settled_band_n + (c_.force_tolerance_n - c_.settled_band_n) * (in_measure_s - c_.settled_wait_s) / widen_s;
}

double NdtMission::stillSince(uint64_t since_us) const { return std::min(still_for_s_, seconds(since_us, in_.now_us)); }

bool NdtMission::released() const {
  const ArmInput &a = in_.arm;
  return a.contact_force_n < c_.free_force_n && !a.contact && (a.tip_position_m - latched_position_).norm() <= c_.position_tolerance_m;
}

void NdtMission::tareTryFailed(const std::string &why) {
  if (tare_try_ >= c_.tare_tries) {
    abort(Reason::TareFailed, format("%d tries, last: %s", tare_try_, why.c_str()));
    return;
  }
  out_.log.push_back({true, format("ndt p%u c%u: tare try %d failed (%s), retrying", status_.point_id, status_.cycle,
                                   tare_try_, why.c_str())});
  ++tare_try_;
  sub_ = Sub::WaitStill;
  try_start_us_ = in_.now_us;
}

void NdtMission::runPhase(const Health &h) {
  const uint64_t now = in_.now_us;
  const ArmInput &a = in_.arm;
  const double in_phase = seconds(phase_start_us_, now);
  switch (status_.phase) {
    case Phase::Home: {
      if (a.mode == ArmMode::Home && stillSince(phase_start_us_) >= c_.settle_time_s) {
        if (final_leg_) {
          finish("cycle complete", false);
        } else if (c_.prime_duration_s > 0.0) {
          enter(Phase::Prime, Sub::None, "");
        } else {
          enter(Phase::Tare, Sub::None, "no priming");
        }
      } else if (in_phase > c_.home_timeout_s) {
        if (final_leg_) {
          finish(format("arm not settled at home after %.1f s", c_.home_timeout_s), true);
        } else {
          abort(Reason::ArmFault, format("not settled at home after %.1f s", c_.home_timeout_s));
        }
      }
      break;
    }
    case Phase::Prime: {
      const PumpInput &p = in_.pump;
      const bool heard = p.received_us != 0 && p.received_us >= phase_start_us_;
      if (heard && p.empty) {
        abort(Reason::PumpFailed, "reservoir empty");
      } else if (heard && p.command_id == pump_id_ && p.running) {
        saw_pump_run_ = true;
      } else if (heard && p.command_id == pump_id_ && !p.running && (saw_pump_run_ || p.ran_for_s >= 0.9 * c_.prime_duration_s)) {
        pump_running_ = false;
        enter(Phase::Tare, Sub::None, format("dose %.1f s", p.ran_for_s));
      } else if (in_phase > c_.prime_duration_s + c_.pump_timeout_s) {
        abort(Reason::PumpFailed, "no dose reported");
      }
      break;
    }
    case Phase::Tare: {
      const FtInput &f = in_.ft;
      if (sub_ == Sub::WaitStill) {
        if (stillSince(try_start_us_) >= c_.settle_time_s) {
          ++tare_id_;
          out_.tare = {true, tare_id_};
          sub_ = Sub::TareRequested;
        }
      } else if (f.tare_command_id == tare_id_) {
        if (f.tare_state == TareState::Done) {
          enter(Phase::Approach, Sub::None, format("tare done, try %d", tare_try_));
          break;
        }
        if (f.tare_state == TareState::RefusedMoving || f.tare_state == TareState::RefusedNoisy) {
          tareTryFailed(f.tare_state == TareState::RefusedMoving ? "refused: arm moving" : "refused: wrench noisy");
          break;
        }
      }
      if (status_.phase == Phase::Tare && seconds(try_start_us_, now) > c_.tare_timeout_s) {
        tareTryFailed(sub_ == Sub::WaitStill ? "arm never still" : "no result");
      }
      break;
    }
    case Phase::Approach: {
      contact_for_s_ = a.contact ? contact_for_s_ + dt_ : 0.0;
      const double travel = (a.tip_position_m - latched_position_).dot(latched_orientation_ * Eigen::Vector3d::UnitX());
      if (contact_for_s_ >= c_.touch_time_s && a.contact) {
        contact_made_ = true;
        have_contact_base_ = h.pose_ok;
        if (have_contact_base_) contact_base_ = in_.vehicle.position;
        ramp_target_n_ = c_.force_setpoint_n;
        enter(Phase::Contact, Sub::RampUp, format("touch at %.2f N, %.3f m travel", a.contact_force_n, travel));
      } else if (a.contact_lost && a.mode == ArmMode::Contact) {
        // The probe bounced off at its first touch, shorter than touch_time_s: the arm holds where
        // it lost the contact until the next contact request, so waiting for the approach timeout
        // would only spend it (15 s) and then name a surface that is there "no contact".
        abort(Reason::ContactLost, format("bounced off at the first touch, %.3f m travel", travel));
      } else if (travel > c_.approach_distance_m) {
        abort(Reason::NoContact, format("no surface within %.2f m", c_.approach_distance_m));
      } else if (in_phase > c_.approach_timeout_s) {
        abort(Reason::NoContact, format("no surface in %.1f s", c_.approach_timeout_s));
      }
      break;
    }
    case Phase::Contact: {
      const double step = c_.force_rate_n_s * dt_;
      if (sub_ == Sub::RampDown) {
        force_command_n_ = moveTowards(force_command_n_, ramp_target_n_, step);
        if (force_command_n_ == ramp_target_n_) {
          sub_ = Sub::RampUp;
          ramp_target_n_ = c_.force_setpoint_n;
        }
      } else if (sub_ == Sub::RampUp) {
        force_command_n_ = moveTowards(force_command_n_, ramp_target_n_, step);
        if (force_command_n_ == ramp_target_n_) {
          sub_ = Sub::Seat;
          sub_start_us_ = now;
          settle_for_s_ = 0.0;
        }
      } else {
        settle_for_s_ = std::abs(a.contact_force_n - c_.force_setpoint_n) <= c_.force_tolerance_n ? settle_for_s_ + dt_ : 0.0;
        if (settle_for_s_ >= c_.seat_time_s) {
          enter(Phase::Measure, Sub::None, format("seated at %.2f N", a.contact_force_n));
        } else if (seconds(sub_start_us_, now) > c_.contact_timeout_s) {
          enter(Phase::Measure, Sub::None, format("force not settled: %.2f N", a.contact_force_n), true);
        }
      }
      break;
    }
    case Phase::Measure: {
      forces_.push_back({now, a.contact_force_n, in_.ft.force});
      // An unsettled force: the window starts again (it is decided now, never trimmed afterwards).
      const double in_measure = seconds(measure_start_us_, now);
      if (c_.settled_band_n > 0.0 && in_measure < c_.settled_wait_s &&
          !(std::abs(a.contact_force_n - c_.force_setpoint_n) <= c_.settled_band_n)) {
        accepted_.clear();
        rejected_us_.clear();
      }
      const GaugeInput &g = in_.gauge;
      if (g.fresh) {
        const bool good = g.valid && std::isfinite(g.thickness) && g.thickness > 0.0 && std::isfinite(g.velocity) &&
                          g.echo_count >= c_.min_echoes &&
                          std::abs(a.contact_force_n - c_.force_setpoint_n) <= c_.force_tolerance_n;
        if (good) {
          accepted_.push_back({now, g.thickness, g.echo_count, g.velocity});
        } else {
          rejected_us_.push_back(now);
        }
      }
      const uint64_t window_us = static_cast<uint64_t>(c_.window_s * 1e6);
      const uint64_t from = now > window_us ? now - window_us : 0;
      std::erase_if(accepted_, [&](const GaugeReading &r) { return r.time_us < from; });
      std::erase_if(rejected_us_, [&](uint64_t t) { return t < from; });
      std::erase_if(forces_, [&](const ForceSample &f) { return f.time_us < from; });
      if (static_cast<int>(accepted_.size()) >= c_.samples_required) {
        const auto [lo, hi] = std::minmax_element(accepted_.begin(), accepted_.end(),
                                                  [](const GaugeReading &x, const GaugeReading &y) { return x.thickness < y.thickness; });
        // While the band widens, the window's force RMSE about F_D must be within it.
        const double band = settledBand(in_measure);
        const bool settled = !std::isfinite(band) || in_measure < c_.settled_wait_s ||
                             forceStats(forces_, accepted_.front().time_us, now, c_.force_setpoint_n).rmse <= band;
        if (hi->thickness - lo->thickness <= c_.thickness_tolerance_mm && settled) {
          emitRecord(true, Reason::None);
          ++status_.cycles_ok;
          final_leg_ = true;
          const inspection::MeasurementRecord &r = *pending_record_;
          enter(Phase::Retract, Sub::None,
                format("%.2f mm, std %.3f, n %u, F %.2f N", r.thickness_mean_mm, r.thickness_std_mm, r.sample_count, r.force_mean_n));
          break;
        }
      }
      if (seconds(measure_start_us_, now) > c_.measure_timeout_s) {
        if (reseats_done_ < c_.reseats) {
          ++reseats_done_;
          status_.reseats = reseats_done_;
          ramp_target_n_ = std::max(c_.force_setpoint_n - c_.reseat_drop_n, 0.0);
          enter(Phase::Contact, Sub::RampDown,
                format("re-seat %u: no stable reading in %.1f s", static_cast<unsigned>(reseats_done_), c_.measure_timeout_s), true);
        } else {
          abort(Reason::NoReading, format("%zu good samples, %u re-seats", accepted_.size(), static_cast<unsigned>(reseats_done_)));
        }
      }
      break;
    }
    case Phase::Retract: {
      if (h.arm_ok && a.mode == ArmMode::Retract && released()) {
        enter(Phase::Home, Sub::None, "released");
      } else if (in_phase > c_.retract_timeout_s) {
        enter(Phase::Home, Sub::None, format("retract incomplete after %.1f s", c_.retract_timeout_s), true);
      }
      break;
    }
    case Phase::Abort: {
      if (sub_ == Sub::AbortRetract) {
        if ((h.arm_ok && a.mode == ArmMode::Retract && released()) || seconds(sub_start_us_, now) > c_.retract_timeout_s) {
          sub_ = Sub::AbortHome;
          sub_start_us_ = now;
        }
      } else if ((h.arm_ok && a.mode == ArmMode::Home && stillSince(sub_start_us_) >= c_.settle_time_s) ||
                 seconds(sub_start_us_, now) > c_.home_timeout_s) {
        const bool home = h.arm_ok && a.mode == ArmMode::Home;
        finish(home ? std::string("abort: ") + toString(status_.last_reason) + ", arm home"
                    : std::string("abort: ") + toString(status_.last_reason) + ", arm not confirmed home",
               !home);
      }
      break;
    }
    case Phase::Idle:
      break;
  }
}

void NdtMission::emitRecord(bool ok, Reason reason) {
  inspection::MeasurementRecord r;
  const uint64_t now = in_.now_us;
  r.timestamp_us = now;
  r.cycle_start_us = cycle_start_us_;
  r.point_id = status_.point_id;
  r.cycle = status_.cycle;
  r.ok = ok;
  r.reason_code = static_cast<uint8_t>(reason);
  r.reason = toString(reason);
  r.source = toString(status_.source);
  r.force_setpoint_n = c_.force_setpoint_n;
  r.reseats = reseats_done_;
  if (measure_start_us_ != 0) {
    r.window_start_us = accepted_.empty() ? std::max(measure_start_us_, forces_.empty() ? now : forces_.front().time_us)
                                        : accepted_.front().time_us;
    r.window_end_us = now;
    const ThicknessStats t = thicknessStats(accepted_);
    r.sample_count = static_cast<uint16_t>(std::min<size_t>(accepted_.size(), 65535));
    r.no_reading_count = static_cast<uint16_t>(std::count_if(rejected_us_.begin(), rejected_us_.end(),
                                                           [&](uint64_t tu) { return tu >= r.window_start_us; }));
    r.echo_count = t.min_echo_count;
    r.velocity_m_s = t.velocity;
    if (ok) {
      r.thickness_mean_mm = t.mean;
      r.thickness_std_mm = t.std;
      r.thickness_min_mm = t.min;
      r.thickness_max_mm = t.max;
    }
    const ForceStats f = forceStats(forces_, r.window_start_us, r.window_end_us, c_.force_setpoint_n);
    r.force_mean_n = f.mean;
    r.force_std_n = f.std;
    r.force_rmse_n = f.rmse;
    r.alignment_error_deg = alignmentErrorDeg(c_.ft_to_tool * f.mean_ft_force_n);
  }
  const ArmInput &a = in_.arm;
  const VehicleInput &v = in_.vehicle;
  const bool pose = v.pose_received_us != 0 && v.position.allFinite() && v.attitude.coeffs().allFinite() &&
                    v.attitude.norm() > 0.5;
  if (pose) {
    const Eigen::Quaterniond qb = v.attitude.normalized();
    r.base_position_ned_m = {v.position.x(), v.position.y(), v.position.z()};
    r.base_q_ned = {qb.w(), qb.x(), qb.y(), qb.z()};
    if (a.tip_position_m.allFinite() && a.tip_orientation.coeffs().allFinite() && a.tip_orientation.norm() > 0.5) {
      const Eigen::Vector3d tip = v.position + qb * (c_.mount_translation_m + c_.mount_rotation * a.tip_position_m);
      const Eigen::Quaterniond qt = (qb * Eigen::Quaterniond(c_.mount_rotation) * a.tip_orientation.normalized()).normalized();
      r.ee_position_ned_m = {tip.x(), tip.y(), tip.z()};
      r.ee_q_ned = {qt.w(), qt.x(), qt.y(), qt.z()};
    }
  }
  r.base_drift_max_m = have_contact_base_ ? drift_max_m_ : kNaN;
  pending_record_ = std::move(r);
}

double NdtMission::progress() const {
  const ArmInput &a = in_.arm;
  const double fd = c_.force_setpoint_n;
  switch (status_.phase) {
    case Phase::Home:
      return clamp01(still_for_s_ / std::max(c_.settle_time_s, 1e-9));
    case Phase::Prime:
      return clamp01(seconds(phase_start_us_, in_.now_us) / std::max(c_.prime_duration_s, 1e-9));
    case Phase::Tare:
      return sub_ == Sub::WaitStill ? 0.5 * clamp01(still_for_s_ / std::max(c_.settle_time_s, 1e-9))
                                    : (in_.ft.tare_command_id == tare_id_ && in_.ft.tare_state == TareState::Collecting ? 0.75 : 0.5);
    case Phase::Approach:
      return clamp01((a.tip_position_m - latched_position_).dot(latched_orientation_ * Eigen::Vector3d::UnitX()) /
                     c_.approach_distance_m);
    case Phase::Contact:
      return sub_ == Sub::Seat ? 0.5 + 0.5 * clamp01(settle_for_s_ / std::max(c_.seat_time_s, 1e-9)) : 0.5 * clamp01(force_command_n_ / fd);
    case Phase::Measure:
      return clamp01(static_cast<double>(accepted_.size()) / c_.samples_required);
    case Phase::Retract:
      return 1.0 - clamp01(a.contact_force_n / fd);
    case Phase::Abort:
      return sub_ == Sub::AbortRetract ? 0.5 * (1.0 - clamp01(a.contact_force_n / fd))
                                       : 0.5 + 0.5 * clamp01(still_for_s_ / std::max(c_.settle_time_s, 1e-9));
    case Phase::Idle:
      return 0.0;
  }
  return 0.0;
}

void NdtMission::composeOutputs(const Health &) {
  ArmSetpoint &s = out_.arm;
  s.publish = ever_active_;
  switch (status_.phase) {
    case Phase::Idle: s.mode = ArmMode::Idle; break;
    case Phase::Home:
    case Phase::Prime:
    case Phase::Tare: s.mode = ArmMode::Home; break;
    case Phase::Approach:
    case Phase::Contact:
    case Phase::Measure: s.mode = ArmMode::Contact; break;
    case Phase::Retract: s.mode = ArmMode::Retract; break;
    case Phase::Abort: s.mode = sub_ == Sub::AbortRetract ? ArmMode::Retract : ArmMode::Home; break;
  }
  if (have_latched_ && latched_position_.allFinite() && latched_orientation_.coeffs().allFinite()) {
    s.position = latched_position_;
    s.orientation = latched_orientation_;
  } else {
    s.position.setZero();
    s.orientation.setIdentity();
  }
  const bool force_mode = s.mode == ArmMode::Contact;
  s.force = force_mode && std::isfinite(force_command_n_) ? std::clamp(force_command_n_, 0.0, c_.force_setpoint_n) : 0.0;
  if (s.mode != last_commanded_mode_) mode_mismatch_for_s_ = 0.0;
  last_commanded_mode_ = s.mode;

  status_.progress = progress();
  out_.status = status_;
  out_.status_changed = !status_.sameAs(last_published_) || (out_.log.size() > 0);
  last_published_ = status_;
  if (pending_record_) out_.record = pending_record_;
}

}  // namespace omnindt::ndt
