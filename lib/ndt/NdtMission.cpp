#include "ndt/NdtMission.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>

namespace omnindt::ndt {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double seconds(uint64_t fromUs, uint64_t toUs) { return toUs > fromUs ? 1e-6 * static_cast<double>(toUs - fromUs) : 0.0; }

bool fresh(uint64_t receivedUs, uint64_t nowUs, double timeout) {
  return receivedUs != 0 && receivedUs <= nowUs && seconds(receivedUs, nowUs) <= timeout;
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
  const double values[] = {c.staleTimeout, c.homeTimeout, c.stillSpeed, c.settleTime, c.primeDuration, c.pumpTimeout,
                           c.tareTimeout, c.touchForce, c.touchTime, c.approachTimeout, c.approachDistance,
                           c.forceSetpoint, c.forceRate, c.forceTolerance, c.seatTime, c.contactTimeout, c.window,
                           c.thicknessTolerance, c.measureTimeout, c.reseatDrop, c.freeForce, c.positionTolerance,
                           c.retractTimeout, c.forceMax, c.lossForce, c.lossTime, c.driftMax, c.batteryMin,
                           c.armHoldTime, c.hoverSpeed, c.pointRadius};
  for (double v : values) {
    if (!std::isfinite(v) || v < 0.0) {
      return Status::failure("every time, force, distance and threshold must be finite and >= 0");
    }
  }
  if (c.staleTimeout <= 0 || c.homeTimeout <= 0 || c.stillSpeed <= 0 || c.pumpTimeout <= 0 || c.tareTimeout <= 0 ||
      c.approachTimeout <= 0 || c.approachDistance <= 0 || c.forceRate <= 0 || c.forceTolerance <= 0 ||
      c.contactTimeout <= 0 || c.window <= 0 || c.measureTimeout <= 0 || c.freeForce <= 0 ||
      c.positionTolerance <= 0 || c.retractTimeout <= 0 || c.driftMax <= 0 || c.hoverSpeed <= 0) {
    return Status::failure("timeouts, speeds, rates, tolerances and limits must be > 0");
  }
  if (c.forceSetpoint <= 0) return Status::failure("F_D must be > 0");
  if (c.touchForce <= 0 || c.touchForce > c.forceSetpoint) return Status::failure("touch force must be in (0, F_D]");
  if (c.lossForce >= c.touchForce) return Status::failure("contact loss force must be below the touch force");
  if (c.reseatDrop >= c.forceSetpoint) return Status::failure("re-seat drop must be below F_D");
  if (c.forceMax <= c.forceSetpoint + c.forceTolerance) {
    return Status::failure("force limit must exceed F_D + tolerance");
  }
  if (c.tareTries < 1) return Status::failure("tare tries must be >= 1");
  if (c.samplesRequired < 1) return Status::failure("samples required must be >= 1");
  if (c.minEchoes < 0 || c.minEchoes > 3) return Status::failure("minimum echo count must be in [0, 3]");
  if (c.reseats < 0) return Status::failure("re-seats must be >= 0");
  if (c.batteryMin >= 1.0) return Status::failure("battery minimum must be below 1");
  if (c.batteryWarning < 0 || c.batteryWarning > 4) return Status::failure("battery warning level must be in [0, 4]");
  if (!c.mountTranslation.allFinite() || !orthonormal(c.mountRotation) || !orthonormal(c.ftToTool)) {
    return Status::failure("mount pose or F/T rotation not finite / not a rotation");
  }
  return Status::success();
}

bool Status::sameAs(const Status &o) const {
  return phase == o.phase && pointId == o.pointId && cycle == o.cycle && cyclesOk == o.cyclesOk &&
         cyclesFailed == o.cyclesFailed && reseats == o.reseats && source == o.source && lastReason == o.lastReason &&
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
  bool armOk{false};        // fresh and finite
  bool ftFresh{false};      // fresh, not stale, finite
  bool ftSaturated{false};
  bool statusFresh{false};
  bool flying{false};       // armed, in the air, position held by a position mode
  bool poseOk{false};       // fresh and finite
  bool slow{false};         // |v| below hoverSpeed
  bool rcLost{false};
  bool visionLost{false};
  bool batteryLow{false};
  bool rcAvailable{false};
  std::string batteryText;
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
  const uint64_t now = in.nowUs;
  Health h;
  const ArmInput &a = in.arm;
  h.armOk = fresh(a.receivedUs, now, c.staleTimeout) && a.tipPosition.allFinite() &&
            a.tipOrientation.coeffs().allFinite() && std::abs(a.tipOrientation.norm() - 1.0) < 0.1 &&
            std::isfinite(a.contactForce);
  const FtInput &f = in.ft;
  h.ftFresh = fresh(f.receivedUs, now, c.staleTimeout) && !f.stale && !f.notFinite && f.force.allFinite();
  h.ftSaturated = fresh(f.receivedUs, now, c.staleTimeout) && f.saturated;
  const VehicleInput &v = in.vehicle;
  h.statusFresh = fresh(v.statusReceivedUs, now, c.staleTimeout);
  h.flying = h.statusFresh && v.armed && !v.landed && v.positionMode;
  h.rcLost = h.statusFresh && v.rcLost;
  h.visionLost = h.statusFresh && v.visionLost;
  h.poseOk = fresh(v.poseReceivedUs, now, c.staleTimeout) && v.position.allFinite() && v.velocity.allFinite() &&
             v.attitude.coeffs().allFinite() && std::abs(v.attitude.norm() - 1.0) < 0.1;
  h.slow = h.poseOk && v.velocity.norm() < c.hoverSpeed;
  if (v.batteryReceivedUs != 0) {
    if (std::isfinite(v.batteryRemaining) && v.batteryRemaining < c.batteryMin) {
      h.batteryLow = true;
      h.batteryText = format("%.0f %% remaining", 100.0 * v.batteryRemaining);
    } else if (c.batteryWarning > 0 && v.batteryWarning >= c.batteryWarning) {
      h.batteryLow = true;
      h.batteryText = format("battery warning %d", v.batteryWarning);
    }
  }
  h.rcAvailable = fresh(in.rc.receivedUs, now, c.staleTimeout) && in.rc.valid && !h.rcLost;
  return h;
}

const Output &NdtMission::step(const Input &in, const std::vector<CommandRequest> &commands) {
  dt_ = lastNowUs_ != 0 ? seconds(lastNowUs_, in.nowUs) : 0.0;
  lastNowUs_ = std::max(lastNowUs_, in.nowUs);
  in_ = in;
  in_.nowUs = lastNowUs_;  // time never goes backwards inside the machine
  out_.pump.publish = false;
  out_.tare.publish = false;
  out_.record.reset();
  out_.results.clear();
  out_.log.clear();
  pendingRecord_.reset();

  const Health h = assess(in_);
  updateStillness();

  std::vector<CommandRequest> requests;
  switch (rc_.update(h.rcAvailable, in_.rc.ndtSwitch)) {
    case RcSwitch::Edge::Rising:
      if (!status_.active) {
        const bool samePoint = anyCycle_ && haveCycleBase_ && h.poseOk &&
                               (in_.vehicle.position - cycleBase_).norm() <= pending_.pointRadius;
        requests.push_back({samePoint ? Action::Next : Action::Start, Source::Rc, -1, 0});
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
    if (const std::optional<Reason> reason = abortCheck(h)) abort(*reason, lastDetail_);
  }
  if (status_.active) runPhase(h);
  composeOutputs(h);
  return out_;
}

void NdtMission::updateStillness() {
  const ArmInput &a = in_.arm;
  const bool usable = a.receivedUs != 0 && a.tipPosition.allFinite();
  if (!usable) {
    stillFor_ = 0.0;
    haveLastTip_ = false;
    return;
  }
  if (haveLastTip_ && dt_ > 0.0) {
    const double speed = (a.tipPosition - lastTip_).norm() / dt_;
    const double limit = (status_.active ? c_ : pending_).stillSpeed;
    stillFor_ = speed < limit ? stillFor_ + dt_ : 0.0;
  }
  lastTip_ = a.tipPosition;
  haveLastTip_ = true;
}

std::optional<Reason> NdtMission::startRefusal(const Health &h) {
  const Config &c = pending_;
  const ArmInput &a = in_.arm;
  const auto fail = [&](Reason reason, std::string detail) {
    lastDetail_ = std::move(detail);
    return std::optional<Reason>(reason);
  };
  if (c.requireFlying) {
    if (h.rcLost) return fail(Reason::RcLoss, "RC lost");
    if (h.visionLost) return fail(Reason::VisionLoss, "vision lost");
    if (!h.poseOk) return fail(Reason::VisionLoss, "no fresh, finite position estimate");
    if (!h.statusFresh) return fail(Reason::NotFlying, "no vehicle status");
    if (!h.flying) return fail(Reason::NotFlying, "not flying in a position mode");
    if (!h.slow) return fail(Reason::NotFlying, format("moving at %.2f m/s", in_.vehicle.velocity.norm()));
  }
  if (h.batteryLow) return fail(Reason::LowBattery, h.batteryText);
  if (!h.armOk) return fail(Reason::ArmFault, a.receivedUs == 0 ? "no arm status" : "arm status stale or not finite");
  if (h.ftSaturated) return fail(Reason::FtSaturated, "F/T saturated");
  if (!h.ftFresh) return fail(Reason::FtStale, "F/T wrench stale or not finite");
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
    } else if (finalLeg_) {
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
  if (req.pointId > static_cast<int64_t>(std::numeric_limits<uint32_t>::max())) {
    r.message = "point id out of range";
    out_.log.push_back({true, "ndt: start refused, " + r.message});
    return r;
  }
  if (const std::optional<Reason> refusal = startRefusal(h)) {
    r.reason = *refusal;
    status_.lastReason = *refusal;
    r.message = std::string("refused: ") + toString(*refusal) + " (" + lastDetail_ + ")";
    out_.log.push_back({true, "ndt: start " + r.message});
    return r;
  }
  uint32_t point = 0;
  bool same = false;
  if (req.pointId >= 0) {
    point = static_cast<uint32_t>(req.pointId);
    same = anyCycle_ && point == status_.pointId;
  } else if (req.action == Action::Next) {
    point = anyCycle_ ? status_.pointId : 0;
    same = anyCycle_;
  } else {
    point = anyCycle_ ? status_.pointId + 1 : 0;
  }
  startCycle(req.source, point, same);
  r.accepted = true;
  r.message = format("cycle %u on point %u started", status_.cycle, status_.pointId);
  return r;
}

void NdtMission::startCycle(Source source, uint32_t pointId, bool samePoint) {
  c_ = pending_;
  status_.active = true;
  status_.pointId = pointId;
  status_.cycle = samePoint ? static_cast<uint16_t>(status_.cycle + 1) : 1;
  status_.reseats = 0;
  status_.source = source;
  everActive_ = true;
  anyCycle_ = true;
  cycleStartUs_ = in_.nowUs;
  finalLeg_ = mayTouch_ = contactMade_ = haveLatched_ = haveContactBase_ = false;
  driftMax_ = 0.0;
  haveCycleBase_ = in_.vehicle.position.allFinite() && in_.vehicle.poseReceivedUs != 0;
  if (haveCycleBase_) cycleBase_ = in_.vehicle.position;
  contactFor_ = lowForceFor_ = holdFor_ = modeMismatchFor_ = settleFor_ = 0.0;
  forceCommand_ = 0.0;
  tareTry_ = 0;
  pumpRunning_ = sawPumpRun_ = false;
  reseatsDone_ = 0;
  accepted_.clear();
  rejectedUs_.clear();
  forces_.clear();
  measureStartUs_ = 0;
  status_.phase = Phase::Idle;
  enter(Phase::Home, Sub::None, std::string("start by ") + toString(source));
}

void NdtMission::enter(Phase phase, Sub sub, const std::string &note, bool warning) {
  const Phase from = status_.phase;
  status_.phase = phase;
  sub_ = sub;
  phaseStartUs_ = subStartUs_ = tryStartUs_ = in_.nowUs;
  settleFor_ = contactFor_ = 0.0;
  std::string line = format("ndt p%u c%u: %s -> %s", status_.pointId, status_.cycle, toString(from), toString(phase));
  if (!note.empty()) line += " (" + note + ")";
  out_.log.push_back({warning, line});

  switch (phase) {
    case Phase::Prime:
      ++pumpId_;
      out_.pump = {true, pumpId_, true, c_.primeDuration};
      pumpRunning_ = true;
      sawPumpRun_ = false;
      break;
    case Phase::Tare:
      tareTry_ = 1;
      sub_ = Sub::WaitStill;
      break;
    case Phase::Approach:
      latchedPosition_ = in_.arm.tipPosition;
      latchedOrientation_ = in_.arm.tipOrientation.normalized();
      haveLatched_ = true;
      mayTouch_ = true;
      forceCommand_ = c_.touchForce;
      break;
    case Phase::Measure:
      accepted_.clear();
      rejectedUs_.clear();
      forces_.clear();
      measureStartUs_ = in_.nowUs;
      break;
    default:
      break;
  }
}

void NdtMission::finish(const std::string &note, bool warning) {
  if (pumpRunning_) {
    ++pumpId_;
    out_.pump = {true, pumpId_, false, 0.0};
    pumpRunning_ = false;
  }
  enter(Phase::Idle, Sub::None, note, warning);
  status_.active = false;
}

void NdtMission::abort(Reason reason, const std::string &detail) {
  if (!status_.active || status_.phase == Phase::Abort || finalLeg_) return;
  const Phase from = status_.phase;
  status_.lastReason = reason;
  emitRecord(false, reason);
  ++status_.cyclesFailed;
  if (pumpRunning_) {
    ++pumpId_;
    out_.pump = {true, pumpId_, false, 0.0};
    pumpRunning_ = false;
  }
  enter(Phase::Abort, mayTouch_ ? Sub::AbortRetract : Sub::AbortHome,
        std::string(toString(reason)) + " in " + toString(from) + (detail.empty() ? "" : ": " + detail), true);
}

std::optional<Reason> NdtMission::abortCheck(const Health &h) {
  if (status_.phase == Phase::Abort || finalLeg_) return std::nullopt;
  const auto fail = [&](Reason reason, std::string detail) {
    lastDetail_ = std::move(detail);
    return std::optional<Reason>(reason);
  };
  const Phase p = status_.phase;
  const ArmInput &a = in_.arm;
  const bool forcePhase = p == Phase::Approach || p == Phase::Contact || p == Phase::Measure;
  const bool touching = (p == Phase::Contact || p == Phase::Measure) && contactMade_;
  const bool freeAir = p == Phase::Home || p == Phase::Prime || p == Phase::Tare;

  // Timers first, so that each check reads this step's value.
  const bool excusedHold = a.holdReason == ArmHoldReason::FtInvalid && !in_.ft.tared && freeAir;
  holdFor_ = h.armOk && a.hold && !excusedHold ? holdFor_ + dt_ : 0.0;
  modeMismatchFor_ = h.armOk && a.mode != lastCommandedMode_ ? modeMismatchFor_ + dt_ : 0.0;
  lowForceFor_ = touching && h.armOk && a.contactForce < c_.lossForce ? lowForceFor_ + dt_ : 0.0;
  if (touching && haveContactBase_ && h.poseOk) {
    driftMax_ = std::max(driftMax_, (in_.vehicle.position - contactBase_).norm());
  }

  if (forcePhase && (a.aborted || (h.armOk && a.contactForce > c_.forceMax))) {
    return fail(Reason::ForceLimit, a.aborted ? "the arm latched an over-force abort" : format("%.2f N", a.contactForce));
  }
  if (h.ftSaturated) return fail(Reason::FtSaturated, "F/T saturated");
  if (!h.ftFresh) return fail(Reason::FtStale, "F/T wrench stale or not finite");
  if (!h.armOk) return fail(Reason::ArmFault, "arm status stale or not finite");
  if (holdFor_ > c_.armHoldTime) return fail(Reason::ArmFault, format("arm holding (reason %u)", static_cast<unsigned>(a.holdReason)));
  if (modeMismatchFor_ > c_.staleTimeout) {
    return fail(Reason::ArmFault, format("arm in mode %u, commanded %u", static_cast<unsigned>(a.mode),
                                         static_cast<unsigned>(lastCommandedMode_)));
  }
  if (touching && (a.contactLost || lowForceFor_ >= c_.lossTime)) {
    return fail(Reason::ContactLost, format("%.2f N", a.contactForce));
  }
  if (h.visionLost) return fail(Reason::VisionLoss, "vision lost");
  if (c_.requireFlying && !h.poseOk) return fail(Reason::VisionLoss, "position estimate stale or not finite");
  if (h.rcLost) return fail(Reason::RcLoss, "RC lost");
  if (c_.requireFlying && !h.flying) return fail(Reason::NotFlying, "not flying in a position mode");
  if (touching && driftMax_ > c_.driftMax) return fail(Reason::BaseDrift, format("%.3f m", driftMax_));
  if (h.batteryLow) return fail(Reason::LowBattery, h.batteryText);
  return std::nullopt;
}

double NdtMission::stillSince(uint64_t sinceUs) const { return std::min(stillFor_, seconds(sinceUs, in_.nowUs)); }

bool NdtMission::released() const {
  const ArmInput &a = in_.arm;
  return a.contactForce < c_.freeForce && !a.contact && (a.tipPosition - latchedPosition_).norm() <= c_.positionTolerance;
}

void NdtMission::tareTryFailed(const std::string &why) {
  if (tareTry_ >= c_.tareTries) {
    abort(Reason::TareFailed, format("%d tries, last: %s", tareTry_, why.c_str()));
    return;
  }
  out_.log.push_back({true, format("ndt p%u c%u: tare try %d failed (%s), retrying", status_.pointId, status_.cycle,
                                   tareTry_, why.c_str())});
  ++tareTry_;
  sub_ = Sub::WaitStill;
  tryStartUs_ = in_.nowUs;
}

void NdtMission::runPhase(const Health &h) {
  const uint64_t now = in_.nowUs;
  const ArmInput &a = in_.arm;
  const double inPhase = seconds(phaseStartUs_, now);
  switch (status_.phase) {
    case Phase::Home: {
      if (a.mode == ArmMode::Home && stillSince(phaseStartUs_) >= c_.settleTime) {
        if (finalLeg_) {
          finish("cycle complete", false);
        } else if (c_.primeDuration > 0.0) {
          enter(Phase::Prime, Sub::None, "");
        } else {
          enter(Phase::Tare, Sub::None, "no priming");
        }
      } else if (inPhase > c_.homeTimeout) {
        if (finalLeg_) {
          finish(format("arm not settled at home after %.1f s", c_.homeTimeout), true);
        } else {
          abort(Reason::ArmFault, format("not settled at home after %.1f s", c_.homeTimeout));
        }
      }
      break;
    }
    case Phase::Prime: {
      const PumpInput &p = in_.pump;
      const bool heard = p.receivedUs != 0 && p.receivedUs >= phaseStartUs_;
      if (heard && p.empty) {
        abort(Reason::PumpFailed, "reservoir empty");
      } else if (heard && p.commandId == pumpId_ && p.running) {
        sawPumpRun_ = true;
      } else if (heard && p.commandId == pumpId_ && !p.running && (sawPumpRun_ || p.ranFor >= 0.9 * c_.primeDuration)) {
        pumpRunning_ = false;
        enter(Phase::Tare, Sub::None, format("dose %.1f s", p.ranFor));
      } else if (inPhase > c_.primeDuration + c_.pumpTimeout) {
        abort(Reason::PumpFailed, "no dose reported");
      }
      break;
    }
    case Phase::Tare: {
      const FtInput &f = in_.ft;
      if (sub_ == Sub::WaitStill) {
        if (stillSince(tryStartUs_) >= c_.settleTime) {
          ++tareId_;
          out_.tare = {true, tareId_};
          sub_ = Sub::TareRequested;
        }
      } else if (f.tareCommandId == tareId_) {
        if (f.tareState == TareState::Done) {
          enter(Phase::Approach, Sub::None, format("tare done, try %d", tareTry_));
          break;
        }
        if (f.tareState == TareState::RefusedMoving || f.tareState == TareState::RefusedNoisy) {
          tareTryFailed(f.tareState == TareState::RefusedMoving ? "refused: arm moving" : "refused: wrench noisy");
          break;
        }
      }
      if (status_.phase == Phase::Tare && seconds(tryStartUs_, now) > c_.tareTimeout) {
        tareTryFailed(sub_ == Sub::WaitStill ? "arm never still" : "no result");
      }
      break;
    }
    case Phase::Approach: {
      contactFor_ = a.contact ? contactFor_ + dt_ : 0.0;
      const double travel = (a.tipPosition - latchedPosition_).dot(latchedOrientation_ * Eigen::Vector3d::UnitX());
      if (contactFor_ >= c_.touchTime && a.contact) {
        contactMade_ = true;
        haveContactBase_ = h.poseOk;
        if (haveContactBase_) contactBase_ = in_.vehicle.position;
        rampTarget_ = c_.forceSetpoint;
        enter(Phase::Contact, Sub::RampUp, format("touch at %.2f N, %.3f m travel", a.contactForce, travel));
      } else if (travel > c_.approachDistance) {
        abort(Reason::NoContact, format("no surface within %.2f m", c_.approachDistance));
      } else if (inPhase > c_.approachTimeout) {
        abort(Reason::NoContact, format("no surface in %.1f s", c_.approachTimeout));
      }
      break;
    }
    case Phase::Contact: {
      const double step = c_.forceRate * dt_;
      if (sub_ == Sub::RampDown) {
        forceCommand_ = moveTowards(forceCommand_, rampTarget_, step);
        if (forceCommand_ == rampTarget_) {
          sub_ = Sub::RampUp;
          rampTarget_ = c_.forceSetpoint;
        }
      } else if (sub_ == Sub::RampUp) {
        forceCommand_ = moveTowards(forceCommand_, rampTarget_, step);
        if (forceCommand_ == rampTarget_) {
          sub_ = Sub::Seat;
          subStartUs_ = now;
          settleFor_ = 0.0;
        }
      } else {
        settleFor_ = std::abs(a.contactForce - c_.forceSetpoint) <= c_.forceTolerance ? settleFor_ + dt_ : 0.0;
        if (settleFor_ >= c_.seatTime) {
          enter(Phase::Measure, Sub::None, format("seated at %.2f N", a.contactForce));
        } else if (seconds(subStartUs_, now) > c_.contactTimeout) {
          enter(Phase::Measure, Sub::None, format("force not settled: %.2f N", a.contactForce), true);
        }
      }
      break;
    }
    case Phase::Measure: {
      forces_.push_back({now, a.contactForce, in_.ft.force});
      const GaugeInput &g = in_.gauge;
      if (g.fresh) {
        const bool good = g.valid && std::isfinite(g.thickness) && g.thickness > 0.0 && std::isfinite(g.velocity) &&
                          g.echoCount >= c_.minEchoes &&
                          std::abs(a.contactForce - c_.forceSetpoint) <= c_.forceTolerance;
        if (good) {
          accepted_.push_back({now, g.thickness, g.echoCount, g.velocity});
        } else {
          rejectedUs_.push_back(now);
        }
      }
      const uint64_t windowUs = static_cast<uint64_t>(c_.window * 1e6);
      const uint64_t from = now > windowUs ? now - windowUs : 0;
      std::erase_if(accepted_, [&](const GaugeReading &r) { return r.timeUs < from; });
      std::erase_if(rejectedUs_, [&](uint64_t t) { return t < from; });
      std::erase_if(forces_, [&](const ForceSample &f) { return f.timeUs < from; });
      if (static_cast<int>(accepted_.size()) >= c_.samplesRequired) {
        const auto [lo, hi] = std::minmax_element(accepted_.begin(), accepted_.end(),
                                                  [](const GaugeReading &x, const GaugeReading &y) { return x.thickness < y.thickness; });
        if (hi->thickness - lo->thickness <= c_.thicknessTolerance) {
          emitRecord(true, Reason::None);
          ++status_.cyclesOk;
          finalLeg_ = true;
          const inspection::MeasurementRecord &r = *pendingRecord_;
          enter(Phase::Retract, Sub::None,
                format("%.2f mm, std %.3f, n %u, F %.2f N", r.thickness_mean_mm, r.thickness_std_mm, r.sample_count, r.force_mean_n));
          break;
        }
      }
      if (seconds(measureStartUs_, now) > c_.measureTimeout) {
        if (reseatsDone_ < c_.reseats) {
          ++reseatsDone_;
          status_.reseats = reseatsDone_;
          rampTarget_ = std::max(c_.forceSetpoint - c_.reseatDrop, 0.0);
          enter(Phase::Contact, Sub::RampDown,
                format("re-seat %u: no stable reading in %.1f s", static_cast<unsigned>(reseatsDone_), c_.measureTimeout), true);
        } else {
          abort(Reason::NoReading, format("%zu good samples, %u re-seats", accepted_.size(), static_cast<unsigned>(reseatsDone_)));
        }
      }
      break;
    }
    case Phase::Retract: {
      if (h.armOk && a.mode == ArmMode::Retract && released()) {
        enter(Phase::Home, Sub::None, "released");
      } else if (inPhase > c_.retractTimeout) {
        enter(Phase::Home, Sub::None, format("retract incomplete after %.1f s", c_.retractTimeout), true);
      }
      break;
    }
    case Phase::Abort: {
      if (sub_ == Sub::AbortRetract) {
        if ((h.armOk && a.mode == ArmMode::Retract && released()) || seconds(subStartUs_, now) > c_.retractTimeout) {
          sub_ = Sub::AbortHome;
          subStartUs_ = now;
        }
      } else if ((h.armOk && a.mode == ArmMode::Home && stillSince(subStartUs_) >= c_.settleTime) ||
                 seconds(subStartUs_, now) > c_.homeTimeout) {
        const bool home = h.armOk && a.mode == ArmMode::Home;
        finish(home ? std::string("abort: ") + toString(status_.lastReason) + ", arm home"
                    : std::string("abort: ") + toString(status_.lastReason) + ", arm not confirmed home",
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
  const uint64_t now = in_.nowUs;
  r.timestamp_us = now;
  r.cycle_start_us = cycleStartUs_;
  r.point_id = status_.pointId;
  r.cycle = status_.cycle;
  r.ok = ok;
  r.reason_code = static_cast<uint8_t>(reason);
  r.reason = toString(reason);
  r.source = toString(status_.source);
  r.force_setpoint_n = c_.forceSetpoint;
  r.reseats = reseatsDone_;
  if (measureStartUs_ != 0) {
    r.window_start_us = accepted_.empty() ? std::max(measureStartUs_, forces_.empty() ? now : forces_.front().timeUs)
                                        : accepted_.front().timeUs;
    r.window_end_us = now;
    const ThicknessStats t = thicknessStats(accepted_);
    r.sample_count = static_cast<uint16_t>(std::min<size_t>(accepted_.size(), 65535));
    r.no_reading_count = static_cast<uint16_t>(std::count_if(rejectedUs_.begin(), rejectedUs_.end(),
                                                           [&](uint64_t tu) { return tu >= r.window_start_us; }));
    r.echo_count = t.minEchoCount;
    r.velocity_m_s = t.velocity;
    if (ok) {
      r.thickness_mean_mm = t.mean;
      r.thickness_std_mm = t.std;
      r.thickness_min_mm = t.min;
      r.thickness_max_mm = t.max;
    }
    const ForceStats f = forceStats(forces_, r.window_start_us, r.window_end_us, c_.forceSetpoint);
    r.force_mean_n = f.mean;
    r.force_std_n = f.std;
    r.force_rmse_n = f.rmse;
    r.alignment_error_deg = alignmentErrorDeg(c_.ftToTool * f.meanFtForce);
  }
  const ArmInput &a = in_.arm;
  const VehicleInput &v = in_.vehicle;
  const bool pose = v.poseReceivedUs != 0 && v.position.allFinite() && v.attitude.coeffs().allFinite() &&
                    v.attitude.norm() > 0.5;
  if (pose) {
    const Eigen::Quaterniond qb = v.attitude.normalized();
    r.base_position_ned_m = {v.position.x(), v.position.y(), v.position.z()};
    r.base_q_ned = {qb.w(), qb.x(), qb.y(), qb.z()};
    if (a.tipPosition.allFinite() && a.tipOrientation.coeffs().allFinite() && a.tipOrientation.norm() > 0.5) {
      const Eigen::Vector3d tip = v.position + qb * (c_.mountTranslation + c_.mountRotation * a.tipPosition);
      const Eigen::Quaterniond qt = (qb * Eigen::Quaterniond(c_.mountRotation) * a.tipOrientation.normalized()).normalized();
      r.ee_position_ned_m = {tip.x(), tip.y(), tip.z()};
      r.ee_q_ned = {qt.w(), qt.x(), qt.y(), qt.z()};
    }
  }
  r.base_drift_max_m = haveContactBase_ ? driftMax_ : kNaN;
  pendingRecord_ = std::move(r);
}

double NdtMission::progress() const {
  const ArmInput &a = in_.arm;
  const double fd = c_.forceSetpoint;
  switch (status_.phase) {
    case Phase::Home:
      return clamp01(stillFor_ / std::max(c_.settleTime, 1e-9));
    case Phase::Prime:
      return clamp01(seconds(phaseStartUs_, in_.nowUs) / std::max(c_.primeDuration, 1e-9));
    case Phase::Tare:
      return sub_ == Sub::WaitStill ? 0.5 * clamp01(stillFor_ / std::max(c_.settleTime, 1e-9))
                                    : (in_.ft.tareCommandId == tareId_ && in_.ft.tareState == TareState::Collecting ? 0.75 : 0.5);
    case Phase::Approach:
      return clamp01((a.tipPosition - latchedPosition_).dot(latchedOrientation_ * Eigen::Vector3d::UnitX()) /
                     c_.approachDistance);
    case Phase::Contact:
      return sub_ == Sub::Seat ? 0.5 + 0.5 * clamp01(settleFor_ / std::max(c_.seatTime, 1e-9)) : 0.5 * clamp01(forceCommand_ / fd);
    case Phase::Measure:
      return clamp01(static_cast<double>(accepted_.size()) / c_.samplesRequired);
    case Phase::Retract:
      return 1.0 - clamp01(a.contactForce / fd);
    case Phase::Abort:
      return sub_ == Sub::AbortRetract ? 0.5 * (1.0 - clamp01(a.contactForce / fd))
                                       : 0.5 + 0.5 * clamp01(stillFor_ / std::max(c_.settleTime, 1e-9));
    case Phase::Idle:
      return 0.0;
  }
  return 0.0;
}

void NdtMission::composeOutputs(const Health &) {
  ArmSetpoint &s = out_.arm;
  s.publish = everActive_;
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
  if (haveLatched_ && latchedPosition_.allFinite() && latchedOrientation_.coeffs().allFinite()) {
    s.position = latchedPosition_;
    s.orientation = latchedOrientation_;
  } else {
    s.position.setZero();
    s.orientation.setIdentity();
  }
  const bool forceMode = s.mode == ArmMode::Contact;
  s.force = forceMode && std::isfinite(forceCommand_) ? std::clamp(forceCommand_, 0.0, c_.forceSetpoint) : 0.0;
  if (s.mode != lastCommandedMode_) modeMismatchFor_ = 0.0;
  lastCommandedMode_ = s.mode;

  status_.progress = progress();
  out_.status = status_;
  out_.statusChanged = !status_.sameAs(lastPublished_) || (out_.log.size() > 0);
  lastPublished_ = status_;
  if (pendingRecord_) out_.record = pendingRecord_;
}

}  // namespace omnindt::ndt
