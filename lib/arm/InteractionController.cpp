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

std::string validate(const InteractionConfig &c) {
  if (!positive(c.dt) || c.dt > 0.1) return "dt must be in (0, 0.1] s";
  for (int i = 0; i < 6; ++i) {
    if (!positive(c.impedanceMass[i])) return "impedance mass must be > 0";
    if (!nonNegative(c.impedanceDamping[i])) return "impedance damping must be >= 0";
    if (!nonNegative(c.impedanceStiffness[i])) return "impedance stiffness must be >= 0";
  }
  if (!nonNegative(c.forceGainP) || !nonNegative(c.forceGainD)) return "force gains must be >= 0";
  if (!positive(c.forceLoopGain)) return "force loop gain must be > 0";
  if (!positive(c.stiffnessMin) || !(c.stiffnessMax >= c.stiffnessMin) || !std::isfinite(c.stiffnessMax) ||
      !(c.stiffnessInitial >= c.stiffnessMin && c.stiffnessInitial <= c.stiffnessMax))
    return "stiffness bounds must satisfy 0 < min <= initial <= max";
  if (!(c.stiffnessFreezeFraction > 0.0 && c.stiffnessFreezeFraction <= 1.0)) return "stiffness freeze fraction must be in (0, 1]";
  if (!nonNegative(c.stiffnessMinForce)) return "stiffness estimator force threshold must be >= 0";
  if (!positive(c.stiffnessMinForceSpan)) return "stiffness estimator force span must be > 0";
  if (!positive(c.forceRateCutoff) || c.forceRateCutoff >= 0.5 / c.dt) return "force rate cutoff must be in (0, Nyquist)";
  if (!positive(c.releaseBandwidth) || c.releaseBandwidth * c.dt > 0.5) return "release bandwidth must be in (0, 0.5/dt)";
  if (!positive(c.approachSpeedLimit) || !positive(c.releaseSpeed)) return "approach/release speeds must be > 0";
  if (!nonNegative(c.blendTime) || !nonNegative(c.contactLossBlendTime) || !nonNegative(c.releaseBlendTime)) return "blend times must be >= 0";
  if (!positive(c.forceRiseRate) || !positive(c.forceReleaseRate)) return "force ramp rates must be > 0";
  if (!positive(c.contactForce) || !nonNegative(c.contactLossForce) || !(c.contactLossForce < c.contactForce))
    return "need 0 <= contact loss force < contact force";
  if (!nonNegative(c.contactLossTime) || !nonNegative(c.gainFilterTime)) return "times must be >= 0";
  if (!(c.taskWeights.array() > 0.0).all() || !c.taskWeights.allFinite()) return "task weights must be > 0";
  if (!nonNegative(c.stiffnessSmoothing)) return "stiffness smoothing must be >= 0";
  if (!positive(c.singularThreshold) || !nonNegative(c.maxDamping)) return "pseudo-inverse damping settings invalid";
  if (!positive(c.abortForce) || !positive(c.abortTorque)) return "abort limits must be > 0";
  if (!nonNegative(c.jointLimitMargin)) return "joint limit margin must be >= 0";
  return {};
}

InteractionController::Gains InteractionController::gainsOf(const InteractionConfig &c) {
  return Gains{c.impedanceMass, c.impedanceDamping, c.impedanceStiffness, c.forceGainP, c.forceGainD, c.forceLoopGain};
}

InteractionController::InteractionController(const ArmModel &model, const InteractionConfig &config)
    : model_(model), target_(config), gains_(gainsOf(config)), stiffness_(config.stiffnessInitial),
      scheduledStiffness_(config.stiffnessInitial) {}

std::string InteractionController::setConfig(const InteractionConfig &config) {
  std::string error = validate(config);
  if (error.empty()) {
    target_ = config;
    stiffness_ = std::clamp(stiffness_, config.stiffnessMin, config.stiffnessMax);
    scheduledStiffness_ = std::clamp(scheduledStiffness_, config.stiffnessMin, config.stiffnessMax);
  }
  return error;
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

const InteractionOutput &InteractionController::update(const InteractionSetpoint &sp, const InteractionInput &in) {
  const InteractionConfig &c = target_;
  if (!initialised_) return hold("not initialised");
  if (!in.ftValid) return hold("F/T wrench invalid");
  if (!in.ftWrench.allFinite()) return hold("F/T wrench not finite");
  if (!in.gravityBase.allFinite()) return hold("gravity not finite");
  if (!isRotation(sp.desiredTool.linear()) || !sp.desiredTool.translation().allFinite() ||
      !sp.desiredVelocity.allFinite() || !sp.desiredAcceleration.allFinite())
    return hold("setpoint pose/velocity/acceleration invalid");
  if (!nonNegative(sp.desiredForce)) return hold("desired force invalid");

  // Live gain changes reach the law through a first-order filter (no step in u).
  const double alpha = c.gainFilterTime > 0.0 ? 1.0 - std::exp(-c.dt / c.gainFilterTime) : 1.0;
  const Gains target = gainsOf(c);
  gains_.mass += alpha * (target.mass - gains_.mass);
  gains_.damping += alpha * (target.damping - gains_.damping);
  gains_.stiffness += alpha * (target.stiffness - gains_.stiffness);
  gains_.forceP += alpha * (target.forceP - gains_.forceP);
  gains_.forceD += alpha * (target.forceD - gains_.forceD);
  gains_.loopGain += alpha * (target.loopGain - gains_.loopGain);

  Kinematics kin;
  model_.computeKinematics(q_, qd_, kin);
  const Eigen::Matrix3d rTask = sp.desiredTool.linear();
  const Eigen::Vector3d tip = kin.toolPose.translation();

  // Errors in the task frame.
  Vector6 e;
  const Eigen::AngleAxisd rotationError(sp.desiredTool.linear() * kin.toolPose.linear().transpose());
  e << rTask.transpose() * (sp.desiredTool.translation() - tip),
      rTask.transpose() * (rotationError.angle() * rotationError.axis());
  const Vector6 velocityTask = rotateToTask(rTask, kin.jacobian * qd_);
  const Vector6 edot = sp.desiredVelocity - velocityTask;

  // Measured wrench: environment on tool at the F/T origin -> tool on environment at the tip.
  const Eigen::Matrix3d rFt = kin.ftPose.linear();
  Vector6 contactBase;  // environment on tool, base frame, moment about the tip
  contactBase.head<3>() = rFt * in.ftWrench.head<3>();
  contactBase.tail<3>() = rFt * in.ftWrench.tail<3>() + (kin.ftPose.translation() - tip).cross(contactBase.head<3>());
  const Vector6 fExt = -rotateToTask(rTask, contactBase);

  const ForceSelection sf = forceSelection();
  const ImpedanceSelection sv = impedanceSelection();
  const Eigen::Matrix<double, 1, 6> sfPinv = selectionPinv<1>(sf);
  const Eigen::Matrix<double, 5, 6> svPinv = selectionPinv<5>(sv);
  const double lambda = (sfPinv * fExt).value();
  const double approachPosition = (rTask.transpose() * tip).x();

  updateStiffnessEstimate(approachPosition, lambda);
  // Identify k_e while the contact loads up, then freeze: near the setpoint the arm's motion is
  // driven by the force noise itself, and a closed-loop estimate from it would be biased.
  if (phase_ == InteractionPhase::Contact && lambda >= c.stiffnessFreezeFraction * sp.desiredForce) {
    stiffnessFrozen_ = true;
  }
  if (havePrevious_) {
    const double rawRate = (lambda - previousLambda_) / c.dt;
    lambdaRate_ += (1.0 - std::exp(-2.0 * M_PI * c.forceRateCutoff * c.dt)) * (rawRate - lambdaRate_);
  }
  previousLambda_ = lambda;
  previousApproachPosition_ = approachPosition;
  havePrevious_ = true;

  // Latched abort on excessive contact wrench: force control backs off as in Retract until
  // clearAbort() (or reset()).
  if (fExt.head<3>().norm() > c.abortForce || fExt.tail<3>().norm() > c.abortTorque) {
    aborted_ = true;
  }
  InteractionSetpoint effective = sp;
  if (aborted_ && effective.requested == InteractionPhase::Contact) {
    effective.requested = InteractionPhase::Retract;
  }
  const InteractionPhase phaseBefore = phase_;
  updatePhase(effective, lambda);
  // Leaving force control, the approach-axis impedance starts from where the arm is, and its
  // reference then moves to the setpoint at the approach speed limit (no bump on release).
  // After a contact loss it stays where contact was lost while Contact is still requested.
  const bool forceReleased = phase_ == InteractionPhase::Approach ||
                             (phase_ == InteractionPhase::Retract && forceReleased_);
  if (!forceReleased) {
    holdApproachPosition_ = false;
  } else if (!holdApproachPosition_ && (blend_ > 0.0 || phaseBefore != phase_)) {
    holdApproachPosition_ = true;
    heldApproachPosition_ = approachPosition;
    heldApproachRate_ = 0.0;
  }
  Vector6 eApproach = e;
  if (holdApproachPosition_) {
    // Critically damped second-order reference (no kink at start or end), speed limited.
    const double setpointPosition = (rTask.transpose() * sp.desiredTool.translation()).x();
    if (!(contactLost_ && sp.requested == InteractionPhase::Contact)) {
      const double omega = c.releaseBandwidth;
      heldApproachRate_ += c.dt * (omega * omega * (setpointPosition - heldApproachPosition_) - 2.0 * omega * heldApproachRate_);
      heldApproachRate_ = std::clamp(heldApproachRate_, -c.releaseSpeed, c.releaseSpeed);
      heldApproachPosition_ += c.dt * heldApproachRate_;
    }
    eApproach[0] = heldApproachPosition_ - approachPosition;
    if (phase_ == InteractionPhase::Approach && std::abs(setpointPosition - heldApproachPosition_) < 1e-5 &&
        std::abs(heldApproachRate_) < 1e-4) {
      holdApproachPosition_ = false;
    }
  }

  // Approach: impedance in all six directions (S_v = I).
  const Vector6 aApproach =
      sp.desiredAcceleration + impedanceCorrection<6>(eApproach, edot, fExt, gains_.mass, gains_.damping,
                                                      gains_.stiffness, c.dt, c.implicitImpedance);
  // Contact: the parallel law.
  const Eigen::Matrix<double, 5, 1> s5 =
      impedanceCorrection<5>(svPinv * e, svPinv * edot, svPinv * fExt, svPinv * gains_.mass, svPinv * gains_.damping,
                             svPinv * gains_.stiffness, c.dt, c.implicitImpedance);
  const Vector6 aImpedance = sv * (svPinv * sp.desiredAcceleration + s5);
  Matrix6 compliance = Matrix6::Zero();
  // Only C_xx survives (I − S_v S_v⁺) C S_f; it is scheduled on the estimated contact stiffness.
  compliance(0, 0) = gains_.loopGain / scheduledStiffness_;
  const Vector6 forceErrorWrench = sf * forceSetpoint_ - fExt;
  const double forceLaw = gains_.forceP * (sfPinv * forceErrorWrench).value() - gains_.forceD * lambdaRate_;
  const Vector6 aForce = (Matrix6::Identity() - sv * svPinv) * compliance * sf * forceLaw;

  // Smoothstep: the blend weight starts and ends with zero slope (no kink in u).
  const double w = blend_ * blend_ * (3.0 - 2.0 * blend_);
  Vector6 aTask = (1.0 - w) * aApproach + w * (aImpedance + aForce);
  if (w > 0.0) {
    const double next = velocityTask[0] + aTask[0] * c.dt;
    if (std::abs(next) > c.approachSpeedLimit) {
      aTask[0] = (std::copysign(c.approachSpeedLimit, next) - velocityTask[0]) / c.dt;
    }
  }

  // Weighted damped least squares in the task frame: J_W = W^½ J_task, u = J_W⁺ W^½ (a − J̇q̇).
  Jacobian jTask;
  jTask << rTask.transpose() * kin.jacobian.topRows<3>(), rTask.transpose() * kin.jacobian.bottomRows<3>();
  const Vector6 sqrtWeights = c.taskWeights.cwiseSqrt();
  const Jacobian jWeighted = sqrtWeights.asDiagonal() * jTask;
  const PseudoInverseResult pinv = dampedPseudoInverse(jWeighted, c.singularThreshold, c.maxDamping);
  const Vector6 demand = aTask - rotateToTask(rTask, kin.jacobianDotQdot);
  const JointVector u = pinv.pinv * sqrtWeights.asDiagonal() * demand;

  // Double integration with the joint limits.
  const JointLimits &limits = model_.limits();
  JointVector qdNext = qd_ + u * c.dt;
  JointVector qNext;
  for (int i = 0; i < kJoints; ++i) {
    qdNext[i] = std::clamp(qdNext[i], -limits.velocity[i], limits.velocity[i]);
    const double lo = std::min(limits.lower[i] + c.jointLimitMargin, q_[i]);
    const double hi = std::max(limits.upper[i] - c.jointLimitMargin, q_[i]);
    qNext[i] = std::clamp(q_[i] + qdNext[i] * c.dt, lo, hi);
    qdNext[i] = (qNext[i] - q_[i]) / c.dt;
  }
  const JointVector applied = (qdNext - qd_) / c.dt;
  q_ = qNext;
  qd_ = qdNext;

  out_.position = q_;
  out_.velocity = qd_;
  out_.acceleration = applied;
  out_.hold = false;
  out_.holdReason = {};
  out_.phase = phase_;
  out_.blend = w;
  out_.forceSetpoint = forceSetpoint_;
  out_.contactForce = lambda;
  out_.forceError = forceSetpoint_ - lambda;
  out_.contact = w > 0.0 && lambda >= c.contactForce && !contactLost_;
  out_.contactLost = contactLost_;
  out_.aborted = aborted_;
  out_.stiffnessEstimate = stiffness_;
  out_.compliance = compliance(0, 0);
  const bool loaded = phase_ != InteractionPhase::Approach && w > 0.0 && touchRecorded_ && !contactLost_ &&
                      lambda > c.stiffnessMinForce;
  out_.contactForceRate =
      loaded ? scheduledStiffness_ * (rTask.transpose() * (kin.jacobian.topRows<3>() * qd_)).x() : 0.0;
  out_.smallestSingularValue = pinv.smallestSingularValue;
  out_.toolPose = kin.toolPose;
  out_.taskError = e;
  out_.contactWrenchTask = fExt;
  // The reaction from this step's kinematics (the pose before the step's motion: 2 ms apart)
  // with the motion just commanded: no second forward pass.
  model_.evaluatePlant(kin, qd_, applied, in.gravityBase, contactBase, plant_, false);
  out_.baseReaction = plant_.reaction;
  out_.centerOfMass = plant_.composite.com;
  return out_;
}

}  // namespace omnindt::arm
