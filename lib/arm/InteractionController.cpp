#include "arm/InteractionController.hpp"

#include <algorithm>
#include <cmath>

#include "arm/DampedPseudoInverse.hpp"
#include "arm/Selection.hpp"

namespace omnindt::arm {

namespace {

bool positive(double v) { return std::isfinite(v) && v > 0.0; }
bool nonNegative(double v) { return std::isfinite(v) && v >= 0.0; }

double approach(double value, double target, double maxStep) {
  return value + std::clamp(target - value, -maxStep, maxStep);
}

// Impedance correction s = ẍ_cmd − ẍ_D per axis, for diagonal gains. Implicit: the reference
// expression M⁻¹(K_D ė⁺ + K_P e⁺ − F) evaluated at the end of the step, with ė⁺ = ė − dt·s and
// e⁺ = e + dt·ė⁺ (the semi-implicit double integrator that produces the joint commands).
template <int N>
Eigen::Matrix<double, N, 1> impedanceCorrection(const Eigen::Matrix<double, N, 1> &e,
                                                const Eigen::Matrix<double, N, 1> &edot,
                                                const Eigen::Matrix<double, N, 1> &force,
                                                const Eigen::Matrix<double, N, 1> &mass,
                                                const Eigen::Matrix<double, N, 1> &damping,
                                                const Eigen::Matrix<double, N, 1> &stiffness, double dt,
                                                bool implicit) {
  if (!implicit) {
    return ((damping.cwiseProduct(edot) + stiffness.cwiseProduct(e) - force).array() / mass.array()).matrix();
  }
  const Eigen::Matrix<double, N, 1> numerator =
      damping.cwiseProduct(edot) + stiffness.cwiseProduct(e + dt * edot) - force;
  const Eigen::Matrix<double, N, 1> denominator = mass + dt * damping + dt * dt * stiffness;
  return (numerator.array() / denominator.array()).matrix();
}

Vector6 rotateToTask(const Eigen::Matrix3d &rTask, const Vector6 &baseVector) {
  Vector6 out;
  out << rTask.transpose() * baseVector.head<3>(), rTask.transpose() * baseVector.tail<3>();
  return out;
}

bool isRotation(const Eigen::Matrix3d &r) {
  return r.allFinite() && (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6 &&
         r.determinant() > 0.0;
}

}  // namespace

Status validate(const InteractionConfig &c) {
  if (!positive(c.dt) || c.dt > 0.1) return Status::failure("dt must be in (0, 0.1] s");
  for (int i = 0; i < 6; ++i) {
    if (!positive(c.impedanceMass[i])) return Status::failure("impedance mass must be > 0");
    if (!nonNegative(c.impedanceDamping[i])) return Status::failure("impedance damping must be >= 0");
    if (!nonNegative(c.impedanceStiffness[i])) return Status::failure("impedance stiffness must be >= 0");
  }
  if (!nonNegative(c.forceGainP) || !nonNegative(c.forceGainD)) return Status::failure("force gains must be >= 0");
  if (!positive(c.forceLoopGain)) return Status::failure("force loop gain must be > 0");
  if (!positive(c.stiffnessMin) || !(c.stiffnessMax >= c.stiffnessMin) || !std::isfinite(c.stiffnessMax) ||
      !(c.stiffnessInitial >= c.stiffnessMin && c.stiffnessInitial <= c.stiffnessMax))
    return Status::failure("stiffness bounds must satisfy 0 < min <= initial <= max");
  if (!(c.stiffnessFreezeFraction > 0.0 && c.stiffnessFreezeFraction <= 1.0)) {
    return Status::failure("stiffness freeze fraction must be in (0, 1]");
  }
  if (!nonNegative(c.stiffnessMinForce)) return Status::failure("stiffness estimator force threshold must be >= 0");
  if (!positive(c.stiffnessMinForceSpan)) return Status::failure("stiffness estimator force span must be > 0");
  if (!positive(c.forceRateCutoff) || c.forceRateCutoff >= 0.5 / c.dt) {
    return Status::failure("force rate cutoff must be in (0, Nyquist)");
  }
  if (!positive(c.releaseBandwidth) || c.releaseBandwidth * c.dt > 0.5) {
    return Status::failure("release bandwidth must be in (0, 0.5/dt)");
  }
  if (!positive(c.approachSpeedLimit) || !positive(c.releaseSpeed)) {
    return Status::failure("approach/release speeds must be > 0");
  }
  if (!nonNegative(c.blendTime) || !nonNegative(c.contactLossBlendTime) || !nonNegative(c.releaseBlendTime)) {
    return Status::failure("blend times must be >= 0");
  }
  if (!positive(c.forceRiseRate) || !positive(c.forceReleaseRate)) {
    return Status::failure("force ramp rates must be > 0");
  }
  if (!positive(c.contactForce) || !nonNegative(c.contactLossForce) || !(c.contactLossForce < c.contactForce))
    return Status::failure("need 0 <= contact loss force < contact force");
  if (!nonNegative(c.contactLossTime) || !nonNegative(c.gainFilterTime)) return Status::failure("times must be >= 0");
  if (!(c.taskWeights.array() > 0.0).all() || !c.taskWeights.allFinite()) {
    return Status::failure("task weights must be > 0");
  }
  if (!nonNegative(c.stiffnessSmoothing)) return Status::failure("stiffness smoothing must be >= 0");
  if (!positive(c.singularThreshold) || !nonNegative(c.maxDamping)) {
    return Status::failure("pseudo-inverse damping settings invalid");
  }
  if (!positive(c.reachSingularValue)) {
    return Status::failure("reach singular value must be > 0");
  }
  if (!positive(c.abortForce) || !positive(c.abortTorque)) return Status::failure("abort limits must be > 0");
  if (!nonNegative(c.jointLimitMargin)) return Status::failure("joint limit margin must be >= 0");
  return Status::success();
}

InteractionController::Gains InteractionController::gainsOf(const InteractionConfig &c) {
  return Gains{c.impedanceMass, c.impedanceDamping, c.impedanceStiffness, c.forceGainP, c.forceGainD, c.forceLoopGain};
}

InteractionController::InteractionController(const ArmModel &model, const InteractionConfig &config)
    : model_(model), target_(config), gains_(gainsOf(config)), stiffness_(config.stiffnessInitial),
      scheduledStiffness_(config.stiffnessInitial) {}

Status InteractionController::setConfig(const InteractionConfig &config) {
  Status status = validate(config);
  if (status) {
    target_ = config;
    stiffness_ = std::clamp(stiffness_, config.stiffnessMin, config.stiffnessMax);
    scheduledStiffness_ = std::clamp(scheduledStiffness_, config.stiffnessMin, config.stiffnessMax);
  }
  return status;
}

void InteractionController::reset(const JointVector &measuredPosition) {
  q_ = measuredPosition;
  qd_.setZero();
  initialised_ = measuredPosition.allFinite();
  phase_ = InteractionPhase::Approach;
  lastRequested_ = InteractionPhase::Approach;
  blend_ = 0.0;
  forceSetpoint_ = 0.0;
  contactMade_ = contactLost_ = false;
  lossTimer_ = 0.0;
  holdApproachPosition_ = false;
  havePrevious_ = false;
  lambdaRate_ = 0.0;
  touchRecorded_ = false;
  stiffnessFrozen_ = false;
  aborted_ = false;
  stiffness_ = scheduledStiffness_ = target_.stiffnessInitial;
  gains_ = gainsOf(target_);
  out_ = InteractionOutput{};
  out_.position = q_;
  out_.hold = !initialised_;
}

const InteractionOutput &InteractionController::hold(std::string_view reason) {
  // Keep the last position command; the servos stop there.
  qd_.setZero();
  havePrevious_ = false;
  out_.position = q_;
  out_.velocity.setZero();
  out_.acceleration.setZero();
  out_.hold = true;
  out_.holdReason = reason;
  return out_;
}

void InteractionController::updateStiffnessEstimate(double approachPosition, double lambda) {
  const double dt = target_.dt;
  // C_xx follows the estimate smoothly (in log k: the range spans three decades).
  const double smoothing = target_.stiffnessSmoothing > 0.0 ? 1.0 - std::exp(-dt / target_.stiffnessSmoothing) : 1.0;
  scheduledStiffness_ *= std::exp(smoothing * std::log(stiffness_ / scheduledStiffness_));
  if (stiffnessFrozen_) {
    return;
  }
  // Secant stiffness from the touch point: large spans of force and (noise-free, commanded)
  // position, so sensor noise and the loop's own noise-driven motion do not bias it.
  if (!touchRecorded_) {
    // Touch = two consecutive samples above the threshold (a lone noise spike is not a touch).
    if (havePrevious_ && lambda > target_.stiffnessMinForce && previousLambda_ > target_.stiffnessMinForce) {
      touchRecorded_ = true;
      touchPosition_ = approachPosition;
      touchForce_ = lambda;
    }
    return;
  }
  const double span = lambda - touchForce_;
  const double travel = approachPosition - touchPosition_;
  if (span >= target_.stiffnessMinForceSpan && travel > 1e-9) {
    stiffness_ = std::clamp(span / travel, target_.stiffnessMin, target_.stiffnessMax);
  }
}

void InteractionController::updatePhase(const InteractionSetpoint &sp, double lambda) {
  const InteractionConfig &c = target_;
  const bool newContactRequest =
      sp.requested == InteractionPhase::Contact && lastRequested_ != InteractionPhase::Contact;
  lastRequested_ = sp.requested;
  const double blendRate = c.blendTime > 0.0 ? c.dt / c.blendTime : 1.0;
  const double lossBlendRate = c.contactLossBlendTime > 0.0 ? c.dt / c.contactLossBlendTime : 1.0;

  switch (phase_) {
    case InteractionPhase::Approach:
      if (sp.requested == InteractionPhase::Contact && (!contactLost_ || newContactRequest)) {
        phase_ = InteractionPhase::Contact;
        contactLost_ = false;
        contactMade_ = false;
        lossTimer_ = 0.0;
        forceSetpoint_ = std::max(lambda, 0.0);  // continue from the force already there
        stiffnessFrozen_ = false;
        touchRecorded_ = false;
        blendRate_ = blendRate;
      }
      break;
    case InteractionPhase::Contact:
      if (sp.requested != InteractionPhase::Contact) {
        phase_ = InteractionPhase::Retract;
        forceReleased_ = false;
        blendRate_ = blendRate;
        break;
      }
      if (lambda >= c.contactForce) {
        contactMade_ = true;
      }
      lossTimer_ = (contactMade_ && lambda < c.contactLossForce) ? lossTimer_ + c.dt : 0.0;
      if (contactMade_ && lossTimer_ >= c.contactLossTime) {
        phase_ = InteractionPhase::Approach;
        contactLost_ = true;
        forceSetpoint_ = 0.0;
        blendRate_ = lossBlendRate;
      }
      break;
    case InteractionPhase::Retract:
      if (sp.requested == InteractionPhase::Contact) {
        phase_ = InteractionPhase::Contact;
        blendRate_ = blendRate;
        forceReleased_ = false;
      } else if (forceSetpoint_ <= 0.0 && blend_ <= 0.0 && forceReleased_) {
        phase_ = InteractionPhase::Approach;
      }
      break;
  }

  switch (phase_) {
    case InteractionPhase::Contact:
      forceSetpoint_ = forceSetpoint_ < sp.desiredForce ? approach(forceSetpoint_, sp.desiredForce, c.forceRiseRate * c.dt)
                                                         : approach(forceSetpoint_, sp.desiredForce, c.forceReleaseRate * c.dt);
      blend_ = approach(blend_, 1.0, blendRate_);
      break;
    case InteractionPhase::Retract:
      forceSetpoint_ = approach(forceSetpoint_, 0.0, c.forceReleaseRate * c.dt);
      // Force control is released only once F_D has ramped down and the force has followed.
      if (!forceReleased_ && forceSetpoint_ <= 0.0 && lambda < c.contactLossForce) {
        forceReleased_ = true;
        blendRate_ = c.releaseBlendTime > 0.0 ? c.dt / c.releaseBlendTime : 1.0;
      }
      blend_ = forceReleased_ ? approach(blend_, 0.0, blendRate_) : approach(blend_, 1.0, blendRate_);
      break;
    case InteractionPhase::Approach:
      forceSetpoint_ = 0.0;
      blend_ = approach(blend_, 0.0, blendRate_);
      break;
  }
}

namespace {

// S_f, S_v and their pseudo-inverses: constants of the law, built once.
struct Selections {
  ForceSelection sf{forceSelection()};
  ImpedanceSelection sv{impedanceSelection()};
  Eigen::Matrix<double, 1, 6> sfPinv{selectionPinv<1>(sf)};
  Eigen::Matrix<double, 5, 6> svPinv{selectionPinv<5>(sv)};
};
const Selections &selections() {
  static const Selections s;
  return s;
}

}  // namespace

// One control step, in the order the law needs its pieces:
//   refuse bad input -> filter live gains -> measure in the task frame -> learn the contact
//   (stiffness, force rate) -> abort and phase logic -> approach-axis reference -> task
//   acceleration (approach impedance blended with the parallel law) -> joint acceleration
//   (weighted damped least squares) -> double integration within the joint limits -> output.
const InteractionOutput &InteractionController::update(const InteractionSetpoint &sp, const InteractionInput &in) {
  if (const std::string_view reason = inputRefusal(sp, in); !reason.empty()) return hold(reason);
  filterGains();

  Kinematics kin;
  model_.computeKinematics(q_, qd_, kin);
  const TaskMeasurement m = measureInTaskFrame(sp, in, kin);
  learnContact(sp, m);

  const InteractionPhase phaseBefore = phase_;
  updatePhase(withAbort(sp, m.contactWrench), m.lambda);
  const Vector6 eApproach = approachAxisError(sp, m, phaseBefore);
  const TaskCommand command = taskAcceleration(sp, m, eApproach);

  const PseudoInverseResult pinv = weightedPseudoInverse(m.rTask, kin);
  const Vector6 demand = command.acceleration - rotateToTask(m.rTask, kin.jacobianDotQdot);
  const JointVector u = pinv.pinv * target_.taskWeights.cwiseSqrt().asDiagonal() * demand;
  const JointVector applied = integrateWithinJointLimits(u, m.rTask, pinv.smallestSingularValue);

  writeOutput(in, kin, m, command, applied, pinv.smallestSingularValue);
  return out_;
}

std::string_view InteractionController::inputRefusal(const InteractionSetpoint &sp, const InteractionInput &in) const {
  if (!initialised_) return "not initialised";
  if (!in.ftValid) return "F/T wrench invalid";
  if (!in.ftWrench.allFinite()) return "F/T wrench not finite";
  if (!in.gravityBase.allFinite()) return "gravity not finite";
  if (!isRotation(sp.desiredTool.linear()) || !sp.desiredTool.translation().allFinite() ||
      !sp.desiredVelocity.allFinite() || !sp.desiredAcceleration.allFinite())
    return "setpoint pose/velocity/acceleration invalid";
  if (!nonNegative(sp.desiredForce)) return "desired force invalid";
  return {};
}

// Live gain changes reach the law through a first-order filter (no step in u).
void InteractionController::filterGains() {
  const InteractionConfig &c = target_;
  const double alpha = c.gainFilterTime > 0.0 ? 1.0 - std::exp(-c.dt / c.gainFilterTime) : 1.0;
  const Gains target = gainsOf(c);
  gains_.mass += alpha * (target.mass - gains_.mass);
  gains_.damping += alpha * (target.damping - gains_.damping);
  gains_.stiffness += alpha * (target.stiffness - gains_.stiffness);
  gains_.forceP += alpha * (target.forceP - gains_.forceP);
  gains_.forceD += alpha * (target.forceD - gains_.forceD);
  gains_.loopGain += alpha * (target.loopGain - gains_.loopGain);
}

InteractionController::TaskMeasurement InteractionController::measureInTaskFrame(const InteractionSetpoint &sp,
                                                                                 const InteractionInput &in,
                                                                                 const Kinematics &kin) const {
  TaskMeasurement m;
  m.rTask = sp.desiredTool.linear();
  m.tip = kin.toolPose.translation();

  // Errors in the task frame.
  const Eigen::AngleAxisd rotationError(sp.desiredTool.linear() * kin.toolPose.linear().transpose());
  m.error << m.rTask.transpose() * (sp.desiredTool.translation() - m.tip),
      m.rTask.transpose() * (rotationError.angle() * rotationError.axis());
  m.velocity = rotateToTask(m.rTask, kin.jacobian * qd_);
  m.errorRate = sp.desiredVelocity - m.velocity;

  // Measured wrench: environment on tool at the F/T origin -> tool on environment at the tip.
  const Eigen::Matrix3d rFt = kin.ftPose.linear();
  m.contactBase.head<3>() = rFt * in.ftWrench.head<3>();
  m.contactBase.tail<3>() = rFt * in.ftWrench.tail<3>() + (kin.ftPose.translation() - m.tip).cross(m.contactBase.head<3>());
  m.contactWrench = -rotateToTask(m.rTask, m.contactBase);

  m.lambda = (selections().sfPinv * m.contactWrench).value();
  m.approachPosition = (m.rTask.transpose() * m.tip).x();
  return m;
}

// The contact stiffness estimate, its freeze, and the filtered rate of the contact force.
void InteractionController::learnContact(const InteractionSetpoint &sp, const TaskMeasurement &m) {
  const InteractionConfig &c = target_;
  updateStiffnessEstimate(m.approachPosition, m.lambda);
  // Identify k_e while the contact loads up, then freeze: near the setpoint the arm's motion is
  // driven by the force noise itself, and a closed-loop estimate from it would be biased.
  if (phase_ == InteractionPhase::Contact && m.lambda >= c.stiffnessFreezeFraction * sp.desiredForce) {
    stiffnessFrozen_ = true;
  }
  if (havePrevious_) {
    const double rawRate = (m.lambda - previousLambda_) / c.dt;
    lambdaRate_ += (1.0 - std::exp(-2.0 * M_PI * c.forceRateCutoff * c.dt)) * (rawRate - lambdaRate_);
  }
  previousLambda_ = m.lambda;
  previousApproachPosition_ = m.approachPosition;
  havePrevious_ = true;
}

// Latched abort on excessive contact wrench: force control backs off as in Retract until
// clearAbort() (or reset()).
InteractionSetpoint InteractionController::withAbort(const InteractionSetpoint &sp, const Vector6 &contactWrench) {
  if (contactWrench.head<3>().norm() > target_.abortForce || contactWrench.tail<3>().norm() > target_.abortTorque) {
    aborted_ = true;
  }
  InteractionSetpoint effective = sp;
  if (aborted_ && effective.requested == InteractionPhase::Contact) {
    effective.requested = InteractionPhase::Retract;
  }
  return effective;
}

// Leaving force control, the approach-axis impedance starts from where the arm is, and its
// reference then moves to the setpoint at the approach speed limit (no bump on release).
// After a contact loss it stays where contact was lost while Contact is still requested.
Vector6 InteractionController::approachAxisError(const InteractionSetpoint &sp, const TaskMeasurement &m,
                                                 InteractionPhase phaseBefore) {
  const InteractionConfig &c = target_;
  const bool forceReleased = phase_ == InteractionPhase::Approach ||
                             (phase_ == InteractionPhase::Retract && forceReleased_);
  if (!forceReleased) {
    holdApproachPosition_ = false;
  } else if (!holdApproachPosition_ && (blend_ > 0.0 || phaseBefore != phase_)) {
    holdApproachPosition_ = true;
    heldApproachPosition_ = m.approachPosition;
    heldApproachRate_ = 0.0;
  }
  Vector6 eApproach = m.error;
  if (holdApproachPosition_) {
    // Critically damped second-order reference (no kink at start or end), speed limited.
    const double setpointPosition = (m.rTask.transpose() * sp.desiredTool.translation()).x();
    if (!(contactLost_ && sp.requested == InteractionPhase::Contact)) {
      const double omega = c.releaseBandwidth;
      heldApproachRate_ += c.dt * (omega * omega * (setpointPosition - heldApproachPosition_) - 2.0 * omega * heldApproachRate_);
      heldApproachRate_ = std::clamp(heldApproachRate_, -c.releaseSpeed, c.releaseSpeed);
      heldApproachPosition_ += c.dt * heldApproachRate_;
    }
    eApproach[0] = heldApproachPosition_ - m.approachPosition;
    if (phase_ == InteractionPhase::Approach && std::abs(setpointPosition - heldApproachPosition_) < 1e-5 &&
        std::abs(heldApproachRate_) < 1e-4) {
      holdApproachPosition_ = false;
    }
  }
  return eApproach;
}

// The approach impedance (all six directions) blended into the parallel law by the phase's
// blend weight, with the approach-axis speed limited while force control has any weight.
InteractionController::TaskCommand InteractionController::taskAcceleration(const InteractionSetpoint &sp,
                                                                           const TaskMeasurement &m,
                                                                           const Vector6 &eApproach) const {
  const InteractionConfig &c = target_;
  const Selections &sel = selections();
  // Approach: impedance in all six directions (S_v = I).
  const Vector6 aApproach =
      sp.desiredAcceleration + impedanceCorrection<6>(eApproach, m.errorRate, m.contactWrench, gains_.mass,
                                                      gains_.damping, gains_.stiffness, c.dt, c.implicitImpedance);
  // Contact: the parallel law.
  const Eigen::Matrix<double, 5, 1> s5 = impedanceCorrection<5>(
      sel.svPinv * m.error, sel.svPinv * m.errorRate, sel.svPinv * m.contactWrench, sel.svPinv * gains_.mass,
      sel.svPinv * gains_.damping, sel.svPinv * gains_.stiffness, c.dt, c.implicitImpedance);
  const Vector6 aImpedance = sel.sv * (sel.svPinv * sp.desiredAcceleration + s5);
  Matrix6 compliance = Matrix6::Zero();
  // Only C_xx survives (I − S_v S_v⁺) C S_f; it is scheduled on the estimated contact stiffness.
  compliance(0, 0) = gains_.loopGain / scheduledStiffness_;
  const Vector6 forceErrorWrench = sel.sf * forceSetpoint_ - m.contactWrench;
  const double forceLaw = gains_.forceP * (sel.sfPinv * forceErrorWrench).value() - gains_.forceD * lambdaRate_;
  const Vector6 aForce = (Matrix6::Identity() - sel.sv * sel.svPinv) * compliance * sel.sf * forceLaw;

  // Smoothstep: the blend weight starts and ends with zero slope (no kink in u).
  TaskCommand command;
  command.blendWeight = blend_ * blend_ * (3.0 - 2.0 * blend_);
  command.compliance = compliance(0, 0);
  const double w = command.blendWeight;
  command.acceleration = (1.0 - w) * aApproach + w * (aImpedance + aForce);
  if (w > 0.0) {
    const double next = m.velocity[0] + command.acceleration[0] * c.dt;
    if (std::abs(next) > c.approachSpeedLimit) {
      command.acceleration[0] = (std::copysign(c.approachSpeedLimit, next) - m.velocity[0]) / c.dt;
    }
  }
  return command;
}

// J_W = W^½ J_task: the geometric Jacobian in the task frame, weighted.
Jacobian InteractionController::weightedTaskJacobian(const Eigen::Matrix3d &rTask, const Jacobian &jacobian) const {
  Jacobian jTask;
  jTask << rTask.transpose() * jacobian.topRows<3>(), rTask.transpose() * jacobian.bottomRows<3>();
  return target_.taskWeights.cwiseSqrt().asDiagonal() * jTask;
}

// Weighted damped least squares in the task frame: u = J_W⁺ W^½ (a − J̇q̇).
PseudoInverseResult InteractionController::weightedPseudoInverse(const Eigen::Matrix3d &rTask,
                                                                 const Kinematics &kin) const {
  return dampedPseudoInverse(weightedTaskJacobian(rTask, kin.jacobian), target_.singularThreshold, target_.maxDamping);
}

// Double integration of u into the joint commands, within the velocity limits and the position
// limits less the margin (a joint already beyond it may stay, never go further), and never deeper
// into a singularity once σ_min is below reachSingularValue (the arm stops there instead).
// Returns the acceleration actually applied.
JointVector InteractionController::integrateWithinJointLimits(const JointVector &u, const Eigen::Matrix3d &rTask,
                                                              double sigmaNow) {
  const double dt = target_.dt;
  const JointLimits &limits = model_.limits();
  JointVector qdNext = qd_ + u * dt;
  JointVector qNext;
  for (int i = 0; i < kJoints; ++i) {
    qdNext[i] = std::clamp(qdNext[i], -limits.velocity[i], limits.velocity[i]);
    const double lo = std::min(limits.lower[i] + target_.jointLimitMargin, q_[i]);
    const double hi = std::max(limits.upper[i] - target_.jointLimitMargin, q_[i]);
    qNext[i] = std::clamp(q_[i] + qdNext[i] * dt, lo, hi);
    qdNext[i] = (qNext[i] - q_[i]) / dt;
  }
  reachLimited_ = false;
  if (sigmaNow < 2.0 * target_.reachSingularValue) {  // far from it the check costs nothing
    const double sigmaNext = taskSingularValue(rTask, qNext);
    if (sigmaNext < target_.reachSingularValue && sigmaNext < sigmaNow) {
      qNext = q_;
      qdNext.setZero();
      reachLimited_ = true;
    }
  }
  const JointVector applied = (qdNext - qd_) / dt;
  q_ = qNext;
  qd_ = qdNext;
  return applied;
}

// σ_min of the weighted task Jacobian at q (the one weightedPseudoInverse inverts).
double InteractionController::taskSingularValue(const Eigen::Matrix3d &rTask, const JointVector &q) const {
  const Jacobian jWeighted = weightedTaskJacobian(rTask, model_.jacobian(q));
  return smallestSingularValueOfGram(jWeighted.transpose() * jWeighted);
}

void InteractionController::writeOutput(const InteractionInput &in, const Kinematics &kin, const TaskMeasurement &m,
                                        const TaskCommand &command, const JointVector &applied,
                                        double smallestSingularValue) {
  const InteractionConfig &c = target_;
  const double w = command.blendWeight;
  out_.position = q_;
  out_.velocity = qd_;
  out_.acceleration = applied;
  out_.hold = false;
  out_.holdReason = {};
  out_.phase = phase_;
  out_.blend = w;
  out_.forceSetpoint = forceSetpoint_;
  out_.contactForce = m.lambda;
  out_.forceError = forceSetpoint_ - m.lambda;
  out_.contact = w > 0.0 && m.lambda >= c.contactForce && !contactLost_;
  out_.contactLost = contactLost_;
  out_.aborted = aborted_;
  out_.stiffnessEstimate = stiffness_;
  out_.compliance = command.compliance;
  const bool loaded = phase_ != InteractionPhase::Approach && w > 0.0 && touchRecorded_ && !contactLost_ &&
                      m.lambda > c.stiffnessMinForce;
  out_.contactForceRate =
      loaded ? scheduledStiffness_ * (m.rTask.transpose() * (kin.jacobian.topRows<3>() * qd_)).x() : 0.0;
  out_.smallestSingularValue = smallestSingularValue;
  out_.reachLimited = reachLimited_;
  out_.toolPose = kin.toolPose;
  out_.taskError = m.error;
  out_.contactWrenchTask = m.contactWrench;
  // The reaction from this step's kinematics (the pose before the step's motion: 2 ms apart)
  // with the motion just commanded: no second forward pass.
  model_.evaluatePlant(kin, qd_, applied, in.gravityBase, m.contactBase, plant_, false);
  out_.baseReaction = plant_.reaction;
  out_.centerOfMass = plant_.composite.com;
}

}  // namespace omnindt::arm
