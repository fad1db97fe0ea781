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

Vector6 rotateToTask(const Eigen::Matrix3d &r_task, const Vector6 &base_vector) {
  Vector6 out;
  out << r_task.transpose() * base_vector.head<3>(), r_task.transpose() * base_vector.tail<3>();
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
    if (!positive(c.impedance_mass[i])) return Status::failure("impedance mass must be > 0");
    if (!nonNegative(c.impedance_damping[i])) return Status::failure("impedance damping must be >= 0");
    if (!nonNegative(c.impedance_stiffness[i])) return Status::failure("impedance stiffness must be >= 0");
  }
  if (!nonNegative(c.force_gain_p) || !nonNegative(c.force_gain_d)) return Status::failure("force gains must be >= 0");
  if (!positive(c.force_loop_gain)) return Status::failure("force loop gain must be > 0");
  if (!positive(c.stiffness_min_n_m) || !(c.stiffness_max_n_m >= c.stiffness_min_n_m) || !std::isfinite(c.stiffness_max_n_m) ||
      !(c.stiffness_initial_n_m >= c.stiffness_min_n_m && c.stiffness_initial_n_m <= c.stiffness_max_n_m))
    return Status::failure("stiffness bounds must satisfy 0 < min <= initial <= max");
  if (!(c.stiffness_freeze_fraction > 0.0 && c.stiffness_freeze_fraction <= 1.0)) {
    return Status::failure("stiffness freeze fraction must be in (0, 1]");
  }
  if (!nonNegative(c.stiffness_min_force_n)) return Status::failure("stiffness estimator force threshold must be >= 0");
  if (!positive(c.stiffness_min_force_span_n)) return Status::failure("stiffness estimator force span must be > 0");
  if (!positive(c.force_rate_cutoff_hz) || c.force_rate_cutoff_hz >= 0.5 / c.dt) {
    return Status::failure("force rate cutoff must be in (0, Nyquist)");
  }
  if (!positive(c.release_bandwidth_rad_s) || c.release_bandwidth_rad_s * c.dt > 0.5) {
    return Status::failure("release bandwidth must be in (0, 0.5/dt)");
  }
  if (!positive(c.approach_speed_limit_m_s) || !positive(c.release_speed_m_s)) {
    return Status::failure("approach/release speeds must be > 0");
  }
  if (!nonNegative(c.touch_speed_m_s) || c.touch_speed_m_s > c.approach_speed_limit_m_s ||
      !positive(c.touch_acceleration_m_s2)) {
    return Status::failure("touch speed must be in [0, the approach speed limit] and its acceleration > 0");
  }
  if (!nonNegative(c.blend_time_s) || !nonNegative(c.contact_loss_blend_time_s) || !nonNegative(c.release_blend_time_s)) {
    return Status::failure("blend times must be >= 0");
  }
  if (!positive(c.force_rise_rate_n_s) || !positive(c.force_release_rate_n_s)) {
    return Status::failure("force ramp rates must be > 0");
  }
  if (!positive(c.contact_force_n) || !nonNegative(c.contact_loss_force_n) || !(c.contact_loss_force_n < c.contact_force_n))
    return Status::failure("need 0 <= contact loss force < contact force");
  if (!nonNegative(c.contact_loss_time_s) || !nonNegative(c.gain_filter_time_s)) return Status::failure("times must be >= 0");
  if (!(c.task_weights.array() > 0.0).all() || !c.task_weights.allFinite()) {
    return Status::failure("task weights must be > 0");
  }
  if (!nonNegative(c.stiffness_smoothing_s)) return Status::failure("stiffness smoothing must be >= 0");
  if (!nonNegative(c.retouch_window_s) || c.max_retouches < 0 || c.max_retouches > 10 || !nonNegative(c.retouch_travel_m)) {
    return Status::failure("re-touch window and travel must be >= 0 and re-touches in [0, 10]");
  }
  if (!positive(c.singular_threshold) || !nonNegative(c.max_damping)) {
    return Status::failure("pseudo-inverse damping settings invalid");
  }
  if (!positive(c.reach_singular_value)) {
    return Status::failure("reach singular value must be > 0");
  }
  if (!positive(c.abort_force_n) || !positive(c.abort_torque_nm)) return Status::failure("abort limits must be > 0");
  if (!nonNegative(c.joint_limit_margin_rad)) return Status::failure("joint limit margin must be >= 0");
  return Status::success();
}

InteractionController::Gains InteractionController::gainsOf(const InteractionConfig &c) {
  return Gains{c.impedance_mass, c.impedance_damping, c.impedance_stiffness, c.force_gain_p, c.force_gain_d, c.force_loop_gain};
}

InteractionController::InteractionController(const ArmModel &model, const InteractionConfig &config)
    : model_(model), target_(config), gains_(gainsOf(config)), stiffness_n_m_(config.stiffness_initial_n_m),
      scheduled_stiffness_n_m_(config.stiffness_initial_n_m) {}

Status InteractionController::setConfig(const InteractionConfig &config) {
  Status status = validate(config);
  if (status) {
    target_ = config;
    stiffness_n_m_ = std::clamp(stiffness_n_m_, config.stiffness_min_n_m, config.stiffness_max_n_m);
    scheduled_stiffness_n_m_ = std::clamp(scheduled_stiffness_n_m_, config.stiffness_min_n_m, config.stiffness_max_n_m);
  }
  return status;
}

void InteractionController::reset(const JointVector &measured_position) {
  q_ = measured_position;
  qd_.setZero();
  initialised_ = measured_position.allFinite();
  phase_ = InteractionPhase::Approach;
  last_requested_ = InteractionPhase::Approach;
  blend_ = 0.0;
  force_setpoint_n_ = 0.0;
  contact_made_ = contact_lost_ = false;
  loss_timer_s_ = 0.0;
  contact_age_s_ = 0.0;
  retouches_ = 0;
  hold_approach_position_ = false;
  have_previous_ = false;
  lambda_rate_n_s_ = 0.0;
  touch_recorded_ = false;
  stiffness_frozen_ = false;
  stiffness_measured_ = false;
  aborted_ = false;
  stiffness_n_m_ = scheduled_stiffness_n_m_ = target_.stiffness_initial_n_m;
  gains_ = gainsOf(target_);
  out_ = InteractionOutput{};
  out_.position = q_;
  out_.hold = !initialised_;
}

const InteractionOutput &InteractionController::hold(std::string_view reason) {
  // Keep the last position command; the servos stop there.
  qd_.setZero();
  have_previous_ = false;
  out_.position = q_;
  out_.velocity.setZero();
  out_.acceleration.setZero();
  out_.hold = true;
  out_.hold_reason = reason;
  return out_;
}

void InteractionController::updateStiffnessEstimate(double approach_position, double lambda) {
  const double dt = target_.dt;
  // C_xx follows the estimate smoothly (in log k: the range spans three decades).
  const double smoothing = target_.stiffness_smoothing_s > 0.0 ? 1.0 - std::exp(-dt / target_.stiffness_smoothing_s) : 1.0;
  scheduled_stiffness_n_m_ *= std::exp(smoothing * std::log(stiffness_n_m_ / scheduled_stiffness_n_m_));
  if (stiffness_frozen_) {
    return;
  }
  // Secant stiffness from the touch point: large spans of force and (noise-free, commanded)
  // position, so sensor noise and the loop's own noise-driven motion do not bias it.
  if (!touch_recorded_) {
    // Touch = two consecutive samples above the threshold (a lone noise spike is not a touch).
    if (have_previous_ && lambda > target_.stiffness_min_force_n && previous_lambda_n_ > target_.stiffness_min_force_n) {
      touch_recorded_ = true;
      touch_position_m_ = approach_position;
      touch_force_n_ = lambda;
    }
    return;
  }
  const double span = lambda - touch_force_n_;
  const double travel = approach_position - touch_position_m_;
  if (span >= target_.stiffness_min_force_span_n && travel > 1e-9) {
    stiffness_n_m_ = std::clamp(span / travel, target_.stiffness_min_n_m, target_.stiffness_max_n_m);
    stiffness_measured_ = true;
  }
}

// A touch starts from free air: no contact yet, F_D from `force_setpoint`, k̂ learnt afresh.
void InteractionController::startTouch(double force_setpoint) {
  contact_made_ = false;
  loss_timer_s_ = 0.0;
  contact_age_s_ = 0.0;
  force_setpoint_n_ = force_setpoint;
  touch_recorded_ = false;
  stiffness_measured_ = false;
  stiffness_frozen_ = false;
}

void InteractionController::loseContact(double blend_rate) {
  phase_ = InteractionPhase::Approach;
  contact_lost_ = true;
  force_setpoint_n_ = 0.0;
  blend_rate_ = blend_rate;
}

void InteractionController::updatePhase(const InteractionSetpoint &sp, double lambda, double approach_position) {
  const InteractionConfig &c = target_;
  const bool new_contact_request =
      sp.requested == InteractionPhase::Contact && last_requested_ != InteractionPhase::Contact;
  last_requested_ = sp.requested;
  const double blend_rate = c.blend_time_s > 0.0 ? c.dt / c.blend_time_s : 1.0;
  const double loss_blend_rate = c.contact_loss_blend_time_s > 0.0 ? c.dt / c.contact_loss_blend_time_s : 1.0;

  switch (phase_) {
    case InteractionPhase::Approach:
      if (sp.requested == InteractionPhase::Contact && (!contact_lost_ || new_contact_request)) {
        phase_ = InteractionPhase::Contact;
        contact_lost_ = false;
        retouches_ = 0;
        startTouch(std::max(lambda, 0.0));  // continue from the force already there
        blend_rate_ = blend_rate;
      }
      break;
    case InteractionPhase::Contact:
      if (sp.requested != InteractionPhase::Contact) {
        phase_ = InteractionPhase::Retract;
        force_released_ = false;
        blend_rate_ = blend_rate;
        break;
      }
      if (lambda >= c.contact_force_n) {
        contact_made_ = true;
      }
      if (contact_made_) contact_age_s_ += c.dt;
      loss_timer_s_ = (contact_made_ && lambda < c.contact_loss_force_n) ? loss_timer_s_ + c.dt : 0.0;
      if (contact_made_ && loss_timer_s_ >= c.contact_loss_time_s) {
        if (contact_age_s_ <= c.retouch_window_s && retouches_ < c.max_retouches) {
          // Bounced off at the touch: touch again from where it is, as from free air.
          ++retouches_;
          bounce_position_m_ = approach_position;
          startTouch(0.0);
        } else {
          loseContact(loss_blend_rate);
        }
      } else if (retouches_ > 0 && !contact_made_ && approach_position - bounce_position_m_ > c.retouch_travel_m) {
        loseContact(loss_blend_rate);  // re-touching, and no surface where it bounced: it went away
      }
      break;
    case InteractionPhase::Retract:
      if (sp.requested == InteractionPhase::Contact) {
        phase_ = InteractionPhase::Contact;
        blend_rate_ = blend_rate;
        force_released_ = false;
      } else if (force_setpoint_n_ <= 0.0 && blend_ <= 0.0 && force_released_) {
        phase_ = InteractionPhase::Approach;
      }
      break;
  }

  switch (phase_) {
    case InteractionPhase::Contact:
      force_setpoint_n_ = force_setpoint_n_ < sp.desired_force_n ? approach(force_setpoint_n_, sp.desired_force_n, c.force_rise_rate_n_s * c.dt)
                                                         : approach(force_setpoint_n_, sp.desired_force_n, c.force_release_rate_n_s * c.dt);
      blend_ = approach(blend_, 1.0, blend_rate_);
      break;
    case InteractionPhase::Retract:
      force_setpoint_n_ = approach(force_setpoint_n_, 0.0, c.force_release_rate_n_s * c.dt);
      // Force control is released only once F_D has ramped down and the force has followed.
      if (!force_released_ && force_setpoint_n_ <= 0.0 && lambda < c.contact_loss_force_n) {
        force_released_ = true;
        blend_rate_ = c.release_blend_time_s > 0.0 ? c.dt / c.release_blend_time_s : 1.0;
      }
      blend_ = force_released_ ? approach(blend_, 0.0, blend_rate_) : approach(blend_, 1.0, blend_rate_);
      break;
    case InteractionPhase::Approach:
      force_setpoint_n_ = 0.0;
      blend_ = approach(blend_, 0.0, blend_rate_);
      break;
  }
}

namespace {

// S_f, S_v and their pseudo-inverses: constants of the law, built once.
struct Selections {
  ForceSelection sf{forceSelection()};
  ImpedanceSelection sv{impedanceSelection()};
  Eigen::Matrix<double, 1, 6> sf_pinv{selectionPinv<1>(sf)};
  Eigen::Matrix<double, 5, 6> sv_pinv{selectionPinv<5>(sv)};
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

  const InteractionPhase phase_before = phase_;
  updatePhase(withAbort(sp, m.contact_wrench), m.lambda, m.approach_position);
  const Vector6 e_approach = approachAxisError(sp, m, phase_before);
  const TaskCommand command = taskAcceleration(sp, m, e_approach);

  const PseudoInverseResult pinv = weightedPseudoInverse(m.r_task, kin);
  const Vector6 demand = command.acceleration - rotateToTask(m.r_task, kin.jacobian_dot_qdot);
  const JointVector u = pinv.pinv * target_.task_weights.cwiseSqrt().asDiagonal() * demand;
  const JointVector applied = integrateWithinJointLimits(u, m.r_task, pinv.smallest_singular_value);

  writeOutput(in, kin, m, command, applied, pinv.smallest_singular_value);
  return out_;
}

std::string_view InteractionController::inputRefusal(const InteractionSetpoint &sp, const InteractionInput &in) const {
  if (!initialised_) return "not initialised";
  if (!in.ft_valid) return "F/T wrench invalid";
  if (!in.ft_wrench.allFinite()) return "F/T wrench not finite";
  if (!std::isfinite(in.ft_force_deadband_n) || in.ft_force_deadband_n < 0.0) return "F/T deadband not finite or negative";
  if (!in.gravity_base.allFinite()) return "gravity not finite";
  if (!isRotation(sp.desired_tool.linear()) || !sp.desired_tool.translation().allFinite() ||
      !sp.desired_velocity.allFinite() || !sp.desired_acceleration.allFinite())
    return "setpoint pose/velocity/acceleration invalid";
  if (!nonNegative(sp.desired_force_n)) return "desired force invalid";
  return {};
}

// Live gain changes reach the law through a first-order filter (no step in u).
void InteractionController::filterGains() {
  const InteractionConfig &c = target_;
  const double alpha = c.gain_filter_time_s > 0.0 ? 1.0 - std::exp(-c.dt / c.gain_filter_time_s) : 1.0;
  const Gains target = gainsOf(c);
  gains_.mass += alpha * (target.mass - gains_.mass);
  gains_.damping += alpha * (target.damping - gains_.damping);
  gains_.stiffness += alpha * (target.stiffness - gains_.stiffness);
  gains_.force_p += alpha * (target.force_p - gains_.force_p);
  gains_.force_d += alpha * (target.force_d - gains_.force_d);
  gains_.loop_gain += alpha * (target.loop_gain - gains_.loop_gain);
}

InteractionController::TaskMeasurement InteractionController::measureInTaskFrame(const InteractionSetpoint &sp,
                                                                                 const InteractionInput &in,
                                                                                 const Kinematics &kin) const {
  TaskMeasurement m;
  m.r_task = sp.desired_tool.linear();
  m.tip = kin.tool_pose.translation();

  // Errors in the task frame.
  const Eigen::AngleAxisd rotationError(sp.desired_tool.linear() * kin.tool_pose.linear().transpose());
  m.error << m.r_task.transpose() * (sp.desired_tool.translation() - m.tip),
      m.r_task.transpose() * (rotationError.angle() * rotationError.axis());
  m.velocity = rotateToTask(m.r_task, kin.jacobian * qd_);
  m.error_rate = sp.desired_velocity - m.velocity;

  // Measured wrench: environment on tool at the F/T origin -> tool on environment at the tip.
  const Eigen::Matrix3d r_ft = kin.ft_pose.linear();
  m.contact_base.head<3>() = r_ft * in.ft_wrench.head<3>();
  m.contact_base.tail<3>() = r_ft * in.ft_wrench.tail<3>() + (kin.ft_pose.translation() - m.tip).cross(m.contact_base.head<3>());
  m.contact_wrench = -rotateToTask(m.r_task, m.contact_base);

  // The push along the approach axis, restored above the F/T deadband (continuous at its edge).
  double &push = m.contact_wrench[0];
  if (push > 0.0) push += std::min(push, in.ft_force_deadband_n);
  m.lambda = (selections().sf_pinv * m.contact_wrench).value();
  m.approach_position = (m.r_task.transpose() * m.tip).x();
  return m;
}

// The contact stiffness estimate, its freeze, and the filtered rate of the contact force.
void InteractionController::learnContact(const InteractionSetpoint &sp, const TaskMeasurement &m) {
  const InteractionConfig &c = target_;
  updateStiffnessEstimate(m.approach_position, m.lambda);
  // Identify k_e while the contact loads up, then freeze: near the setpoint the arm's motion is
  // driven by the force noise itself, and a closed-loop estimate from it would be biased. Not
  // before one secant exists: a touch that loads past the threshold within its first samples
  // (the mission touches at NDT_F_TOUCH, 0.6 N, and arrives at a few mm/s) froze the initial,
  // stiffest estimate, which ran the force loop 10x slow on a 1e4 N/m wall.
  if (phase_ == InteractionPhase::Contact && stiffness_measured_ &&
      m.lambda >= c.stiffness_freeze_fraction * sp.desired_force_n) {
    stiffness_frozen_ = true;
  }
  if (have_previous_) {
    const double raw_rate = (m.lambda - previous_lambda_n_) / c.dt;
    lambda_rate_n_s_ += (1.0 - std::exp(-2.0 * M_PI * c.force_rate_cutoff_hz * c.dt)) * (raw_rate - lambda_rate_n_s_);
  }
  previous_lambda_n_ = m.lambda;
  previous_approach_position_m_ = m.approach_position;
  have_previous_ = true;
}

// Latched abort on excessive contact wrench: force control backs off as in Retract until
// clearAbort() (or reset()).
InteractionSetpoint InteractionController::withAbort(const InteractionSetpoint &sp, const Vector6 &contact_wrench) {
  if (contact_wrench.head<3>().norm() > target_.abort_force_n || contact_wrench.tail<3>().norm() > target_.abort_torque_nm) {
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
                                                 InteractionPhase phase_before) {
  const InteractionConfig &c = target_;
  const bool force_released = phase_ == InteractionPhase::Approach ||
                             (phase_ == InteractionPhase::Retract && force_released_);
  if (!force_released) {
    hold_approach_position_ = false;
  } else if (!hold_approach_position_ && (blend_ > 0.0 || phase_before != phase_)) {
    hold_approach_position_ = true;
    held_approach_position_m_ = m.approach_position;
    held_approach_rate_m_s_ = 0.0;
  }
  Vector6 e_approach = m.error;
  if (hold_approach_position_) {
    // Critically damped second-order reference (no kink at start or end), speed limited.
    const double setpoint_position = (m.r_task.transpose() * sp.desired_tool.translation()).x();
    if (!(contact_lost_ && sp.requested == InteractionPhase::Contact)) {
      const double omega = c.release_bandwidth_rad_s;
      held_approach_rate_m_s_ += c.dt * (omega * omega * (setpoint_position - held_approach_position_m_) - 2.0 * omega * held_approach_rate_m_s_);
      held_approach_rate_m_s_ = std::clamp(held_approach_rate_m_s_, -c.release_speed_m_s, c.release_speed_m_s);
      held_approach_position_m_ += c.dt * held_approach_rate_m_s_;
    }
    e_approach[0] = held_approach_position_m_ - m.approach_position;
    if (phase_ == InteractionPhase::Approach && std::abs(setpoint_position - held_approach_position_m_) < 1e-5 &&
        std::abs(held_approach_rate_m_s_) < 1e-4) {
      hold_approach_position_ = false;
    }
  }
  return e_approach;
}

// The approach impedance (all six directions) blended into the parallel law by the phase's
// blend weight, with the approach-axis speed limited while force control has any weight.
InteractionController::TaskCommand InteractionController::taskAcceleration(const InteractionSetpoint &sp,
                                                                           const TaskMeasurement &m,
                                                                           const Vector6 &e_approach) const {
  const InteractionConfig &c = target_;
  const Selections &sel = selections();
  // Approach: impedance in all six directions (S_v = I). Backing off, a pull along the probe axis
  // is not yielded to (contact_wrench[0] < 0; > 0 is the environment pressing on the tip, λ > 0).
  Vector6 yielded = m.contact_wrench;
  if (sp.back_off_only) yielded[0] = std::max(yielded[0], 0.0);
  const Vector6 a_approach =
      sp.desired_acceleration + impedanceCorrection<6>(e_approach, m.error_rate, yielded, gains_.mass,
                                                      gains_.damping, gains_.stiffness, c.dt, c.implicit_impedance);
  // Contact: the parallel law.
  const Eigen::Matrix<double, 5, 1> s5 = impedanceCorrection<5>(
      sel.sv_pinv * m.error, sel.sv_pinv * m.error_rate, sel.sv_pinv * m.contact_wrench, sel.sv_pinv * gains_.mass,
      sel.sv_pinv * gains_.damping, sel.sv_pinv * gains_.stiffness, c.dt, c.implicit_impedance);
  const Vector6 a_impedance = sel.sv * (sel.sv_pinv * sp.desired_acceleration + s5);
  Matrix6 compliance = Matrix6::Zero();
  // Only C_xx survives (I − S_v S_v⁺) C S_f; it is scheduled on the estimated contact stiffness.
  compliance(0, 0) = gains_.loop_gain / scheduled_stiffness_n_m_;
  const Vector6 force_error_wrench = sel.sf * force_setpoint_n_ - m.contact_wrench;
  const double force_law = gains_.force_p * (sel.sf_pinv * force_error_wrench).value() - gains_.force_d * lambda_rate_n_s_;
  const Vector6 a_force = (Matrix6::Identity() - sel.sv * sel.sv_pinv) * compliance * sel.sf * force_law;

  // Smoothstep: the blend weight starts and ends with zero slope (no kink in u).
  TaskCommand command;
  command.blend_weight = blend_ * blend_ * (3.0 - 2.0 * blend_);
  command.compliance = compliance(0, 0);
  const double w = command.blend_weight;
  command.acceleration = (1.0 - w) * a_approach + w * (a_impedance + a_force);
  if (phase_ == InteractionPhase::Contact && !touch_recorded_ && c.touch_speed_m_s > 0.0) {
    // Free air before the first touch: toward the surface at the touch speed (the force law would
    // only creep up to it), reached and held at touch_acceleration.
    const double touch_speed = retouches_ > 0 ? 0.5 * c.touch_speed_m_s : c.touch_speed_m_s;  // gentler after a bounce
    // Moving away (the recoil of a bounce) is stopped quickly; toward the surface it is gentle.
    const double toward = m.velocity[0] < 0.0 ? std::max(c.touch_acceleration_m_s2, c.touch_stop_acceleration_m_s2)
                                              : c.touch_acceleration_m_s2;
    const double to_speed = std::clamp((touch_speed - m.velocity[0]) / c.dt, -c.touch_acceleration_m_s2, toward);
    command.acceleration[0] = (1.0 - w) * a_approach[0] + w * to_speed;
  }
  if (w > 0.0) {
    const double next = m.velocity[0] + command.acceleration[0] * c.dt;
    if (std::abs(next) > c.approach_speed_limit_m_s) {
      command.acceleration[0] = (std::copysign(c.approach_speed_limit_m_s, next) - m.velocity[0]) / c.dt;
    }
  }
  return command;
}

// J_W = W^½ J_task: the geometric Jacobian in the task frame, weighted.
Jacobian InteractionController::weightedTaskJacobian(const Eigen::Matrix3d &r_task, const Jacobian &jacobian) const {
  Jacobian j_task;
  j_task << r_task.transpose() * jacobian.topRows<3>(), r_task.transpose() * jacobian.bottomRows<3>();
  return target_.task_weights.cwiseSqrt().asDiagonal() * j_task;
}

// Weighted damped least squares in the task frame: u = J_W⁺ W^½ (a − J̇q̇).
PseudoInverseResult InteractionController::weightedPseudoInverse(const Eigen::Matrix3d &r_task,
                                                                 const Kinematics &kin) const {
  return dampedPseudoInverse(weightedTaskJacobian(r_task, kin.jacobian), target_.singular_threshold, target_.max_damping);
}

// Double integration of u into the joint commands, within the velocity limits and the position
// limits less the margin (a joint already beyond it may stay, never go further), and never deeper
// into a singularity once σ_min is below reach_singular_value (the arm stops there instead).
// Returns the acceleration actually applied.
JointVector InteractionController::integrateWithinJointLimits(const JointVector &u, const Eigen::Matrix3d &r_task,
                                                              double sigma_now) {
  const double dt = target_.dt;
  const JointLimits &limits = model_.limits();
  JointVector qd_next = qd_ + u * dt;
  JointVector q_next;
  for (int i = 0; i < kJoints; ++i) {
    qd_next[i] = std::clamp(qd_next[i], -limits.velocity[i], limits.velocity[i]);
    const double lo = std::min(limits.lower[i] + target_.joint_limit_margin_rad, q_[i]);
    const double hi = std::max(limits.upper[i] - target_.joint_limit_margin_rad, q_[i]);
    q_next[i] = std::clamp(q_[i] + qd_next[i] * dt, lo, hi);
    qd_next[i] = (q_next[i] - q_[i]) / dt;
  }
  reach_limited_ = false;
  if (sigma_now < 2.0 * target_.reach_singular_value) {  // far from it the check costs nothing
    const double sigma_next = taskSingularValue(r_task, q_next);
    if (sigma_next < target_.reach_singular_value && sigma_next < sigma_now) {
      q_next = q_;
      qd_next.setZero();
      reach_limited_ = true;
    }
  }
  const JointVector applied = (qd_next - qd_) / dt;
  q_ = q_next;
  qd_ = qd_next;
  return applied;
}

// σ_min of the weighted task Jacobian at q (the one weightedPseudoInverse inverts).
double InteractionController::taskSingularValue(const Eigen::Matrix3d &r_task, const JointVector &q) const {
  const Jacobian j_weighted = weightedTaskJacobian(r_task, model_.jacobian(q));
  return smallestSingularValueOfGram(j_weighted.transpose() * j_weighted);
}

void InteractionController::writeOutput(const InteractionInput &in, const Kinematics &kin, const TaskMeasurement &m,
                                        const TaskCommand &command, const JointVector &applied,
                                        double smallest_singular_value) {
  const InteractionConfig &c = target_;
  const double w = command.blend_weight;
  out_.position = q_;
  out_.velocity = qd_;
  out_.acceleration = applied;
  out_.hold = false;
  out_.hold_reason = {};
  out_.phase = phase_;
  out_.blend = w;
  out_.force_setpoint_n = force_setpoint_n_;
  out_.contact_force_n = m.lambda;
  out_.force_error_n = force_setpoint_n_ - m.lambda;
  out_.contact = w > 0.0 && m.lambda >= c.contact_force_n && !contact_lost_;
  out_.contact_lost = contact_lost_;
  out_.retouches = retouches_;
  out_.aborted = aborted_;
  out_.stiffness_estimate_n_m = stiffness_n_m_;
  out_.compliance = command.compliance;
  const bool loaded = phase_ != InteractionPhase::Approach && w > 0.0 && touch_recorded_ && !contact_lost_ &&
                      m.lambda > c.stiffness_min_force_n;
  out_.contact_force_rate_n_s =
      loaded ? scheduled_stiffness_n_m_ * (m.r_task.transpose() * (kin.jacobian.topRows<3>() * qd_)).x() : 0.0;
  out_.smallest_singular_value = smallest_singular_value;
  out_.reach_limited = reach_limited_;
  out_.tool_pose = kin.tool_pose;
  out_.task_error = m.error;
  out_.contact_wrench_task = m.contact_wrench;
  // The reaction from this step's kinematics (the pose before the step's motion: 2 ms apart)
  // with the motion just commanded: no second forward pass.
  model_.evaluatePlant(kin, qd_, applied, in.gravity_base, m.contact_base, plant_, false);
  out_.base_reaction = plant_.reaction;
  out_.center_of_mass = plant_.composite.com;
}

}  // namespace omnindt::arm
