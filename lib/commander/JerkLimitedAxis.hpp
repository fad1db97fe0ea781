#pragma once
// Time-optimal jerk-limited motion along one axis (the behaviour of PX4's VelocitySmoothing;
// our own derivation). From a state (x, v, a) to a velocity target, the fastest motion with
// |jerk| <= J and the acceleration within its limits has at most three phases: jerk +-J up to a
// peak acceleration, constant acceleration, jerk -+J back to zero acceleration at the target
// velocity. Their durations are closed-form (planVelocity), and each step evaluates the exact
// polynomial, so position, velocity and acceleration are continuous whatever the step length.
//
// A position target (stepPosition) is reached by choosing, every step, the fastest velocity
// target whose stopping point after the step does not pass the target: the motion cruises,
// then rides its braking curve and arrives with zero velocity and acceleration, never beyond.
//
// Limits: an initial acceleration beyond its limit only decreases (at the jerk limit, not
// faster); axes are independent except through stepVelocitySynchronised (equal durations).

#include "util/Expected.hpp"

namespace commander {

struct AxisLimits {
  double jerk{4.0};       // largest |jerk| (m/s^3)
  double accel_pos{3.0};  // largest acceleration along +axis (m/s^2)
  double accel_neg{3.0};  // largest acceleration along -axis, as a magnitude (m/s^2)
  double vel_pos{2.0};    // largest velocity along +axis (m/s)
  double vel_neg{2.0};    // largest velocity along -axis, as a magnitude (m/s)
};
// Refused with what is wrong unless every limit is finite and > 0.
omnindt::Status validate(const AxisLimits &limits);

struct MotionState {
  double x{0}, v{0}, a{0};
  double j{0};  // jerk of the phase the state is in (m/s^3)
};

// Jerk j1 for t1, zero jerk for t2, j3 for t3 (back to zero acceleration), then constant
// velocity. The time-optimal profile has j3 = -j1; a stretched one may ramp down twice.
struct VelocityProfile {
  MotionState start;
  double j1{0}, j3{0};  // both 0: already at the target velocity with no acceleration
  double t1{0}, t2{0}, t3{0};
  double target{0};  // velocity reached at the end (m/s)
  double duration() const { return t1 + t2 + t3; }
  bool moves() const { return j1 != 0.0 || j3 != 0.0; }
};

// The time-optimal profile from `s` to velocity `v_target` (clamped to the velocity limits).
VelocityProfile planVelocity(const MotionState &s, double v_target, const AxisLimits &limits);
// The same velocity change lasting `total` seconds (>= the time-optimal duration), with a lower
// peak acceleration; the time-optimal profile if no such stretch exists.
VelocityProfile planVelocityInTime(const MotionState &s, double v_target, const AxisLimits &limits, double total);
// State `t` seconds into the profile (t beyond the end: constant velocity).
MotionState evaluate(const VelocityProfile &p, double t);
// Where the axis comes to rest when it brakes at once as fast as the limits allow.
double stoppingPosition(const MotionState &s, const AxisLimits &limits);

class JerkLimitedAxis {
 public:
  void reset(double x, double v = 0.0, double a = 0.0) { state_ = MotionState{x, v, a, 0.0}; }
  void setLimits(const AxisLimits &limits) { limits_ = limits; }
  const AxisLimits &limits() const { return limits_; }
  const MotionState &state() const { return state_; }

  // One step of dt towards a velocity target.
  void stepVelocity(double v_target, double dt);
  // One step of dt towards a position target, never passing it (see the header comment).
  void stepPosition(double x_target, double dt);
  // One step of dt along a given profile (planned from this axis's state).
  void follow(const VelocityProfile &p, double dt);

  double stoppingPosition() const { return commander::stoppingPosition(state_, limits_); }
  bool atRest() const { return state_.v == 0.0 && state_.a == 0.0; }
  // Moves the position only (estimator reset, no-windup clamp); velocity and acceleration stay.
  void shift(double dx) { state_.x += dx; }
  // Velocity and acceleration to zero at once (on the ground: nothing to brake against).
  void halt() { state_.v = state_.a = state_.j = 0.0; }

 private:
  AxisLimits limits_{};
  MotionState state_{};
};

// Steps two axes to their velocity targets so that both finish together (a straight line in
// the velocity plane, as PX4 synchronises x and y).
void stepVelocitySynchronised(JerkLimitedAxis &a, JerkLimitedAxis &b, double va, double vb, double dt);

}  // namespace commander
