// Jerk-limited axis: limits never exceeded, time-optimal durations against closed forms,
// braking stops where predicted, position targets reached without passing them, x/y
// synchronisation, independence from the step length, refusal of bad limits.
#include "commander/JerkLimitedAxis.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace commander;

namespace {

constexpr double kDt = 0.02;

// Checks every step against the limits: |j| <= J (from the change of acceleration), the
// acceleration and velocity bounds, and the position increment that a bounded jerk allows.
class LimitChecker {
 public:
  explicit LimitChecker(const AxisLimits &l) : l_(l) {}
  void check(const MotionState &before, const MotionState &after, double dt) {
    constexpr double kTol = 1e-9;
    ASSERT_LE(std::fabs(after.a - before.a), l_.jerk * dt + kTol);
    ASSERT_LE(after.a, l_.accel_pos + kTol);
    ASSERT_GE(after.a, -l_.accel_neg - kTol);
    ASSERT_LE(after.v, l_.vel_pos + kTol);
    ASSERT_GE(after.v, -l_.vel_neg - kTol);
    ASSERT_LE(std::fabs(after.j), l_.jerk + kTol);
    // |x(t) - (x0 + v0 t + a0 t^2 / 2)| <= J t^3 / 6 and the same for the velocity.
    ASSERT_LE(std::fabs(after.v - before.v - before.a * dt), 0.5 * l_.jerk * dt * dt + kTol);
    ASSERT_LE(std::fabs(after.x - before.x - before.v * dt - 0.5 * before.a * dt * dt),
              l_.jerk * dt * dt * dt / 6.0 + kTol);
  }

 private:
  AxisLimits l_;
};

AxisLimits limits(double jerk, double acc, double vel) { return AxisLimits{jerk, acc, acc, vel, vel}; }

// Steps until at rest (or n steps); returns the number of steps taken.
template <typename Step>
int runUntilRest(JerkLimitedAxis &axis, Step step, int n = 5000) {
  LimitChecker checker(axis.limits());
  for (int i = 0; i < n; ++i) {
    const MotionState before = axis.state();
    step();
    checker.check(before, axis.state(), kDt);
    if (::testing::Test::HasFatalFailure()) return i;
    if (axis.atRest()) return i + 1;
  }
  return n;
}

}  // namespace

TEST(JerkLimitedAxis, ValidateRefusesNonPositiveAndNonFiniteLimits) {
  EXPECT_TRUE(validate(AxisLimits{}).ok());
  EXPECT_EQ(validate(AxisLimits{0.0, 3, 3, 2, 2}).error(), "jerk limit must be finite and > 0");
  EXPECT_FALSE(validate(AxisLimits{NAN, 3, 3, 2, 2}).ok());
  EXPECT_FALSE(validate(AxisLimits{4, -1, 3, 2, 2}).ok());
  EXPECT_FALSE(validate(AxisLimits{4, 3, INFINITY, 2, 2}).ok());
  EXPECT_FALSE(validate(AxisLimits{4, 3, 3, 0, 2}).ok());
  EXPECT_FALSE(validate(AxisLimits{4, 3, 3, 2, NAN}).ok());
}

TEST(JerkLimitedAxis, VelocityChangeTakesTheTimeOptimalDuration) {
  // Triangular acceleration (peak sqrt(J dv) = 2.83 below A = 3): T = 2 sqrt(dv / J).
  VelocityProfile p = planVelocity(MotionState{}, 2.0, limits(4.0, 3.0, 5.0));
  EXPECT_NEAR(p.duration(), 2.0 * std::sqrt(2.0 / 4.0), 1e-12);
  EXPECT_NEAR(p.t2, 0.0, 1e-12);
  // Trapezoidal (peak clipped at A = 3 with J = 8): ramps A/J each, the rest at A.
  p = planVelocity(MotionState{}, 2.0, limits(8.0, 3.0, 5.0));
  EXPECT_NEAR(p.t1, 3.0 / 8.0, 1e-12);
  EXPECT_NEAR(p.t3, 3.0 / 8.0, 1e-12);
  EXPECT_NEAR(p.t2, (2.0 - 3.0 * 3.0 / 8.0) / 3.0, 1e-12);
  const MotionState end = evaluate(p, p.duration());
  EXPECT_NEAR(end.v, 2.0, 1e-12);
  EXPECT_NEAR(end.a, 0.0, 1e-12);
  // Distance covered while accelerating from rest: by symmetry of the profile, v * T / 2.
  EXPECT_NEAR(end.x, 2.0 * p.duration() / 2.0, 1e-12);
  // Asymmetric limits: a negative change uses the negative acceleration limit.
  p = planVelocity(MotionState{}, -2.0, AxisLimits{8.0, 3.0, 1.0, 5.0, 5.0});
  EXPECT_NEAR(evaluate(p, p.t1).a, -1.0, 1e-12);
  // Targets beyond the velocity limits are clamped.
  p = planVelocity(MotionState{}, 9.0, AxisLimits{8.0, 3.0, 3.0, 2.5, 1.0});
  EXPECT_DOUBLE_EQ(p.target, 2.5);
}

TEST(JerkLimitedAxis, StepsNeverExceedTheLimitsWhateverTheTargets) {
  JerkLimitedAxis axis;
  axis.setLimits(AxisLimits{6.0, 3.0, 2.0, 2.0, 1.5});
  LimitChecker checker(axis.limits());
  // A pilot who keeps changing their mind, including reversals at full acceleration.
  uint32_t seed = 12345;
  double target = 0.0;
  for (int i = 0; i < 20000; ++i) {
    if (i % 7 == 0) {
      seed = seed * 1664525u + 1013904223u;
      target = (static_cast<double>(seed >> 8) / 16777216.0) * 8.0 - 4.0;  // beyond the limits too
    }
    const MotionState before = axis.state();
    if (i % 3 == 0) {
      axis.stepPosition(target, kDt);
    } else {
      axis.stepVelocity(target, kDt);
    }
    checker.check(before, axis.state(), kDt);
    ASSERT_FALSE(HasFatalFailure()) << "step " << i;
  }
}

TEST(JerkLimitedAxis, VelocityTargetIsReachedWithoutOvershoot) {
  JerkLimitedAxis axis;
  axis.setLimits(limits(8.0, 3.0, 5.0));
  double last_v = 0.0;
  for (int i = 0; i < 100; ++i) {
    axis.stepVelocity(2.0, kDt);
    EXPECT_GE(axis.state().v, last_v - 1e-12);  // monotonic
    EXPECT_LE(axis.state().v, 2.0 + 1e-12);
    last_v = axis.state().v;
  }
  EXPECT_DOUBLE_EQ(axis.state().v, 2.0);
  EXPECT_DOUBLE_EQ(axis.state().a, 0.0);
}

TEST(JerkLimitedAxis, BrakingFromSpeedStopsAtThePredictedPoint) {
  // Closed form: from 2 m/s with J = 4 and no acceleration limit the deceleration is a
  // triangle of T = 2 sqrt(v / J) and the distance is v T / 2.
  JerkLimitedAxis axis;
  axis.setLimits(limits(4.0, 5.0, 3.0));
  axis.reset(1.0, 2.0);
  const double predicted = axis.stoppingPosition();
  EXPECT_NEAR(predicted, 1.0 + 2.0 * std::sqrt(2.0 / 4.0), 1e-12);
  double last_x = axis.state().x;
  const int steps = runUntilRest(axis, [&] { axis.stepVelocity(0.0, kDt); });
  ASSERT_FALSE(HasFatalFailure());
  EXPECT_LE(steps * kDt, 2.0 * std::sqrt(2.0 / 4.0) + kDt);
  EXPECT_NEAR(axis.state().x, predicted, 1e-9);
  EXPECT_GE(axis.state().x, last_x);
  // The same from a state that is still accelerating (a = +2): the prediction holds too.
  axis.setLimits(limits(4.0, 3.0, 3.0));
  axis.reset(0.0, 1.0, 2.0);
  const double predicted2 = axis.stoppingPosition();
  runUntilRest(axis, [&] { axis.stepVelocity(0.0, kDt); });
  EXPECT_NEAR(axis.state().x, predicted2, 1e-9);
  last_x = axis.state().x;
  for (int i = 0; i < 50; ++i) axis.stepVelocity(0.0, kDt);  // locked: nothing moves
  EXPECT_EQ(axis.state().x, last_x);
}

TEST(JerkLimitedAxis, TheResultDoesNotDependOnTheStepLength) {
  // Re-planning from a state on the profile gives the rest of the same profile, so the
  // trajectory is the exact polynomial whatever the steps.
  JerkLimitedAxis coarse, fine;
  for (JerkLimitedAxis *a : {&coarse, &fine}) {
    a->setLimits(limits(5.0, 2.0, 3.0));
    a->reset(0.3, -0.5, 0.4);
  }
  for (int i = 0; i < 100; ++i) {
    coarse.stepVelocity(1.7, 0.02);
    for (int k = 0; k < 4; ++k) fine.stepVelocity(1.7, 0.005);
    ASSERT_NEAR(coarse.state().x, fine.state().x, 1e-9);
    ASSERT_NEAR(coarse.state().v, fine.state().v, 1e-9);
    ASSERT_NEAR(coarse.state().a, fine.state().a, 1e-9);
  }
}

TEST(JerkLimitedAxis, PositionTargetIsReachedWithoutPassingIt) {
  // Takeoff-like: 1.5 m up (negative in NED) at 0.7 m/s, J = 4, A_up = 4, A_down = 3.
  JerkLimitedAxis axis;
  const AxisLimits l{4.0, 3.0, 4.0, 1.0, 0.7};
  axis.setLimits(l);
  axis.reset(0.0);
  const double target = -1.5;
  double last_x = 0.0, min_v = 0.0;
  const int steps = runUntilRest(axis, [&] {
    axis.stepPosition(target, kDt);
    EXPECT_LE(axis.state().x, last_x + 1e-12);  // only up
    EXPECT_GE(axis.state().x, target);          // never past the target
    last_x = axis.state().x;
    min_v = std::min(min_v, axis.state().v);
  });
  ASSERT_FALSE(HasFatalFailure());
  EXPECT_EQ(axis.state().x, target);  // exactly, at rest
  EXPECT_NEAR(min_v, -0.7, 1e-9);     // cruised at the speed limit
  // Time-optimal: with the cruise reached, T = D / V + the duration of 0 -> V (accelerating and
  // braking take the same time when A is not reached: 2 sqrt(V / J) with both limits).
  const double optimum = 1.5 / 0.7 + 2.0 * std::sqrt(0.7 / 4.0);
  EXPECT_NEAR(steps * kDt, optimum, 3 * kDt);
  // Stays there.
  for (int i = 0; i < 50; ++i) axis.stepPosition(target, kDt);
  EXPECT_EQ(axis.state().x, target);
  EXPECT_TRUE(axis.atRest());
}

TEST(JerkLimitedAxis, PositionTargetBehindAMovingAxisReversesAndArrivesWithoutPassing) {
  JerkLimitedAxis axis;
  axis.setLimits(limits(6.0, 3.0, 2.0));
  axis.reset(0.0, 1.5, 1.0);  // moving away from the target at 0
  bool reversed = false;
  runUntilRest(axis, [&] {
    axis.stepPosition(0.0, kDt);
    if (axis.state().v < 0.0) reversed = true;
    if (reversed) {
      EXPECT_LE(axis.state().v, 1e-12);  // once coming back, no second reversal
      EXPECT_GE(axis.state().x, 0.0);    // and no passing
    }
  });
  ASSERT_FALSE(HasFatalFailure());
  EXPECT_TRUE(reversed);
  EXPECT_EQ(axis.state().x, 0.0);
}

TEST(JerkLimitedAxis, ShortMovesAndTargetsAtTheStoppingPointArriveExactly) {
  for (const double d : {1e-4, 0.01, 0.2, -0.05}) {
    JerkLimitedAxis axis;
    axis.setLimits(limits(4.0, 3.0, 2.0));
    axis.reset(0.0);
    runUntilRest(axis, [&] {
      axis.stepPosition(d, kDt);
      EXPECT_LE(std::fabs(axis.state().x), std::fabs(d) + 1e-12);
    });
    ASSERT_FALSE(HasFatalFailure());
    EXPECT_EQ(axis.state().x, d) << d;
  }
  // A hold entered at speed: the target is the stopping point, and the motion is the same as
  // braking with a zero velocity target.
  JerkLimitedAxis hold, brake;
  for (JerkLimitedAxis *a : {&hold, &brake}) {
    a->setLimits(limits(4.0, 3.0, 2.0));
    a->reset(2.0, 1.2, -0.3);
  }
  const double target = hold.stoppingPosition();
  for (int i = 0; i < 100; ++i) {
    hold.stepPosition(target, kDt);
    brake.stepVelocity(0.0, kDt);
    ASSERT_NEAR(hold.state().x, brake.state().x, 1e-6);
    ASSERT_NEAR(hold.state().v, brake.state().v, 1e-5);
  }
  EXPECT_EQ(hold.state().x, target);
}

TEST(JerkLimitedAxis, SynchronisedAxesFinishTogether) {
  JerkLimitedAxis x, y, y_alone;
  for (JerkLimitedAxis *a : {&x, &y, &y_alone}) a->setLimits(limits(8.0, 3.0, 2.0));
  LimitChecker checker(x.limits());
  int x_done = -1, y_done = -1, y_alone_done = -1;
  double y_peak = 0.0, y_alone_peak = 0.0;
  for (int i = 0; i < 200; ++i) {
    const MotionState bx = x.state(), by = y.state();
    stepVelocitySynchronised(x, y, 1.6, -0.4, kDt);
    y_alone.stepVelocity(-0.4, kDt);
    checker.check(bx, x.state(), kDt);
    checker.check(by, y.state(), kDt);
    ASSERT_FALSE(HasFatalFailure());
    y_peak = std::max(y_peak, std::fabs(y.state().a));
    y_alone_peak = std::max(y_alone_peak, std::fabs(y_alone.state().a));
    if (x_done < 0 && x.state().v == 1.6) x_done = i;
    if (y_done < 0 && y.state().v == -0.4) y_done = i;
    if (y_alone_done < 0 && y_alone.state().v == -0.4) y_alone_done = i;
  }
  ASSERT_GE(x_done, 0);
  EXPECT_EQ(x_done, y_done);
  EXPECT_LT(y_alone_done, y_done);    // alone it would have been done sooner ...
  EXPECT_LT(y_peak, 0.7 * y_alone_peak);  // ... accelerating harder
  // A stretched profile is exact too: same end velocity, at the requested time.
  const VelocityProfile p = planVelocityInTime(MotionState{0, 0.2, 0.5, 0}, 1.0, limits(8.0, 3.0, 2.0), 2.0);
  EXPECT_NEAR(p.duration(), 2.0, 1e-9);
  const MotionState end = evaluate(p, 2.0);
  EXPECT_NEAR(end.v, 1.0, 1e-9);
  EXPECT_NEAR(end.a, 0.0, 1e-9);
  EXPECT_NEAR(evaluate(p, 2.0 - 1e-6).v, 1.0, 1e-5);  // continuous into the end
}
