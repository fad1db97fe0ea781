// Setpoint generator: stick mapping, the jerk-limited trajectory in every mode (limits, braking
// to the predicted point, takeoff without overshoot, continuity across mode changes), the
// reference kept near the estimate, estimator resets, landed clamps, offboard, bad input.
#include "commander/SetpointGenerator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace commander;

namespace {

constexpr float kDt = 0.02f;

class GeneratorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    in_.nav_state = NavState::kPosctl;
    in_.estimate.xy_valid = in_.estimate.z_valid = in_.estimate.v_xy_valid = in_.estimate.v_z_valid = true;
    in_.estimate.z = -2.f;
    in_.sticks.usable = true;
    in_.dt_s = kDt;
  }
  Setpoint step() {
    Setpoint sp{};
    EXPECT_TRUE(gen_.step(in_, sp));
    return sp;
  }
  // The vehicle follows the setpoint perfectly (position and velocity where set).
  void follow(const Setpoint &sp) {
    float *p[3] = {&in_.estimate.x, &in_.estimate.y, &in_.estimate.z};
    float *v[3] = {&in_.estimate.vx, &in_.estimate.vy, &in_.estimate.vz};
    for (int i = 0; i < 3; ++i) {
      if (std::isfinite(sp.position[i])) *p[i] = sp.position[i];
      if (std::isfinite(sp.velocity[i])) *v[i] = sp.velocity[i];
    }
  }
  Setpoint stepAndFollow() {
    const Setpoint sp = step();
    follow(sp);
    return sp;
  }
  SetpointGenerator gen_;
  GeneratorInput in_{};
};

// Consecutive setpoints of a trajectory whose jerk is within `jerk`: acceleration, velocity
// and position change no more than a bounded jerk allows over dt (float outputs: small slack).
void expectContinuous(const Setpoint &a, const Setpoint &b, float jerk, int axes = 3, float dt = kDt) {
  for (int i = 0; i < axes; ++i) {
    const double j = jerk, t = dt;
    const double a0 = a.acceleration[i], v0 = a.velocity[i], x0 = a.position[i];
    const double a1 = b.acceleration[i], v1 = b.velocity[i], x1 = b.position[i];
    EXPECT_LE(std::fabs(a1 - a0), j * t + 1e-5) << "axis " << i;
    EXPECT_LE(std::fabs(v1 - v0 - a0 * t), 0.5 * j * t * t + 1e-5) << "axis " << i;
    EXPECT_LE(std::fabs(x1 - x0 - v0 * t - 0.5 * a0 * t * t), j * t * t * t / 6.0 + 2e-6) << "axis " << i;
  }
}

}  // namespace

TEST(Deadband, ZeroInsideContinuousAtEdgeAndFullAtEnd) {
  EXPECT_EQ(applyDeadband(0.05f, 0.1f), 0.f);
  EXPECT_EQ(applyDeadband(-0.1f, 0.1f), 0.f);
  EXPECT_NEAR(applyDeadband(0.1001f, 0.1f), 0.f, 1e-3f);
  EXPECT_NEAR(applyDeadband(0.55f, 0.1f), 0.5f, 1e-6f);
  EXPECT_NEAR(applyDeadband(-1.f, 0.1f), -1.f, 1e-6f);
  EXPECT_NEAR(applyDeadband(1.7f, 0.1f), 1.f, 1e-6f);  // clamped
  EXPECT_EQ(applyDeadband(NAN, 0.1f), 0.f);
  EXPECT_EQ(applyDeadband(INFINITY, 0.1f), 0.f);
}

TEST(GeneratorConfig, InvalidConfigIsRefusedAndThePreviousKept) {
  SetpointGenerator gen;
  EXPECT_TRUE(validate(GeneratorConfig{}).ok());
  GeneratorConfig c;
  c.jerk_manual = 5.f;
  EXPECT_TRUE(gen.setConfig(c).ok());
  for (auto bad : {NAN, 0.f, -1.f, INFINITY}) {
    GeneratorConfig b = c;
    b.jerk_auto = bad;
    EXPECT_FALSE(gen.setConfig(b).ok()) << bad;
    b = c;
    b.acc_up = bad;
    EXPECT_FALSE(gen.setConfig(b).ok()) << bad;
    b = c;
    b.takeoff_speed = bad;
    EXPECT_FALSE(gen.setConfig(b).ok()) << bad;
  }
  GeneratorConfig b = c;
  b.deadband = 1.f;
  EXPECT_FALSE(gen.setConfig(b).ok());
  EXPECT_EQ(gen.config().jerk_manual, 5.f);
  EXPECT_EQ(gen.config().jerk_auto, GeneratorConfig{}.jerk_auto);
}

TEST_F(GeneratorTest, CentredSticksHoldTheEntryPosition) {
  in_.estimate.x = 3.f;
  in_.estimate.y = -1.f;
  in_.estimate.heading = 0.5f;
  for (int i = 0; i < 50; ++i) {
    const Setpoint sp = step();
    EXPECT_FLOAT_EQ(sp.position[0], 3.f);
    EXPECT_FLOAT_EQ(sp.position[1], -1.f);
    EXPECT_FLOAT_EQ(sp.position[2], -2.f);
    EXPECT_FLOAT_EQ(sp.velocity[0], 0.f);
    EXPECT_FLOAT_EQ(sp.acceleration[0], 0.f);
    EXPECT_FLOAT_EQ(sp.yaw, 0.5f);
  }
}

TEST_F(GeneratorTest, SticksAreBodyVelocityTargetsReachedJerkLimited) {
  in_.estimate.heading = std::numbers::pi_v<float> / 2;  // facing east
  step();
  in_.sticks.pitch = 1.f;       // full forward: east at vel_xy_max
  in_.sticks.throttle = 0.55f;  // half climb after the deadband
  Setpoint sp{};
  for (int i = 0; i < 100; ++i) sp = stepAndFollow();  // 2 s
  EXPECT_NEAR(sp.velocity[0], 0.f, 1e-5f);
  EXPECT_NEAR(sp.velocity[1], 2.f, 1e-5f);
  EXPECT_NEAR(sp.velocity[2], -0.5f, 1e-5f);
  EXPECT_NEAR(sp.acceleration[1], 0.f, 1e-6f);
  // 0 -> 2 m/s at J = 8, A = 3: ramps of A/J = 0.375 s and 0.292 s at A, T = 1.042 s; the
  // profile is symmetric, so the distance after t is v (t - T/2).
  const double T = 2.0 * 3.0 / 8.0 + (2.0 - 9.0 / 8.0) / 3.0;
  EXPECT_NEAR(in_.estimate.y, 2.0 * (2.0 - T / 2.0), 1e-3);
  // Right roll at heading east is south; diagonal keeps the top speed.
  in_.sticks.roll = 1.f;
  for (int i = 0; i < 100; ++i) sp = stepAndFollow();
  EXPECT_NEAR(std::hypot(sp.velocity[0], sp.velocity[1]), 2.f, 1e-5f);
  EXPECT_LT(sp.velocity[0], 0.f);
  // Down throttle uses the descent limit.
  in_.sticks = {true, 0.f, 0.f, 0.f, -1.f};
  for (int i = 0; i < 100; ++i) sp = stepAndFollow();
  EXPECT_NEAR(sp.velocity[2], 0.7f, 1e-5f);
}

TEST_F(GeneratorTest, PositionModeNeverExceedsItsLimits) {
  const GeneratorConfig &c = gen_.config();
  Setpoint prev = step();
  // A pilot sweeping the sticks: full reversals, diagonals, climbs and descents.
  for (int i = 0; i < 3000; ++i) {
    const float t = static_cast<float>(i) * kDt;
    in_.sticks.pitch = (i / 60) % 2 ? 1.f : -1.f;
    in_.sticks.roll = std::sin(0.7f * t);
    in_.sticks.throttle = (i / 85) % 3 == 0 ? 1.f : ((i / 85) % 3 == 1 ? -1.f : 0.f);
    const Setpoint sp = stepAndFollow();
    expectContinuous(prev, sp, c.jerk_manual);
    EXPECT_LE(std::fabs(sp.acceleration[0]), c.acc_hor + 1e-5f);
    EXPECT_LE(std::fabs(sp.acceleration[1]), c.acc_hor + 1e-5f);
    EXPECT_LE(sp.acceleration[2], c.acc_down + 1e-5f);
    EXPECT_GE(sp.acceleration[2], -c.acc_up - 1e-5f);
    EXPECT_LE(std::fabs(sp.velocity[0]), c.vel_xy_max + 1e-5f);
    EXPECT_LE(std::fabs(sp.velocity[1]), c.vel_xy_max + 1e-5f);
    EXPECT_LE(sp.velocity[2], c.vel_down_max + 1e-5f);
    EXPECT_GE(sp.velocity[2], -c.vel_up_max - 1e-5f);
    prev = sp;
    ASSERT_FALSE(HasFailure()) << "step " << i;
  }
}

TEST_F(GeneratorTest, StickReleaseBrakesToThePredictedPointAndLocksThere) {
  step();
  in_.sticks.pitch = 0.55f;  // 1 m/s north
  for (int i = 0; i < 100; ++i) stepAndFollow();
  const double released_at = in_.estimate.x;
  in_.sticks.pitch = 0.f;
  // From 1 m/s at J = 8 (peak sqrt(8) < A = 3): a triangle of T = 2 sqrt(1/8), distance v T/2.
  const double T = 2.0 * std::sqrt(1.0 / 8.0);
  const double predicted = released_at + 1.0 * T / 2.0;
  Setpoint sp{};
  float last = in_.estimate.x;
  int steps = 0;
  do {
    sp = stepAndFollow();
    EXPECT_GE(sp.position[0], last);                              // no coming back ...
    EXPECT_LE(sp.position[0], static_cast<float>(predicted) + 1e-5f);  // ... and no overshoot
    last = sp.position[0];
  } while (sp.velocity[0] != 0.f && ++steps < 200);
  EXPECT_NEAR(steps * kDt, T, 2 * kDt);
  EXPECT_NEAR(sp.position[0], predicted, 1e-4);
  EXPECT_EQ(sp.acceleration[0], 0.f);
  for (int i = 0; i < 100; ++i) {  // locked
    const Setpoint held = step();
    EXPECT_EQ(held.position[0], sp.position[0]);
    EXPECT_EQ(held.velocity[0], 0.f);
  }
}

TEST_F(GeneratorTest, YawStickIntegratesHeadingAndWraps) {
  in_.estimate.heading = 3.1f;
  step();
  in_.sticks.yaw = 1.f;
  Setpoint sp{};
  for (int i = 0; i < 10; ++i) sp = step();
  EXPECT_NEAR(sp.yawspeed, 1.f, 1e-6f);
  EXPECT_NEAR(sp.yaw, 3.1f + 0.2f - 2.f * std::numbers::pi_v<float>, 1e-4f);
}

TEST_F(GeneratorTest, ReferenceDoesNotWindUpWhenTheVehicleDoesNotFollow) {
  step();
  in_.sticks.pitch = 1.f;
  in_.sticks.throttle = 1.f;
  Setpoint sp{};
  for (int i = 0; i < 500; ++i) sp = step();  // 10 s full stick, vehicle stuck
  EXPECT_NEAR(sp.position[0] - in_.estimate.x, 0.5f, 1e-5f);
  EXPECT_NEAR(in_.estimate.z - sp.position[2], 0.3f, 1e-5f);
  // Releasing the stick brakes the trajectory; it stays within the lead limits meanwhile and
  // comes to rest: nothing to unwind.
  in_.sticks = {true, 0.f, 0.f, 0.f, 0.f};
  for (int i = 0; i < 100; ++i) {
    sp = step();
    EXPECT_LE(std::hypot(sp.position[0] - in_.estimate.x, sp.position[1] - in_.estimate.y), 0.5f + 1e-5f);
    EXPECT_LE(std::fabs(sp.position[2] - in_.estimate.z), 0.3f + 1e-5f);
  }
  EXPECT_EQ(sp.velocity[0], 0.f);
  EXPECT_EQ(sp.velocity[2], 0.f);
  // And the clamp follows the vehicle when it moves away from the reference.
  in_.estimate.x = -4.f;
  const Setpoint dragged = step();
  EXPECT_NEAR(dragged.position[0], -3.5f, 1e-5f);
}

TEST_F(GeneratorTest, UnusableSticksBrakeWithoutAJump) {
  step();
  in_.sticks.pitch = 0.5f;
  Setpoint before{};
  for (int i = 0; i < 100; ++i) before = stepAndFollow();
  ASSERT_GT(before.velocity[0], 0.5f);
  in_.sticks = {false, NAN, NAN, NAN, NAN};
  Setpoint prev = before;
  for (int i = 0; i < 100; ++i) {
    const Setpoint sp = stepAndFollow();
    expectContinuous(prev, sp, gen_.config().jerk_manual);
    EXPECT_LE(sp.velocity[0], prev.velocity[0]);  // braking: treated as centred
    for (int k = 0; k < 3; ++k) {
      EXPECT_TRUE(std::isfinite(sp.position[k]));
      EXPECT_TRUE(std::isfinite(sp.velocity[k]));
      EXPECT_TRUE(std::isfinite(sp.acceleration[k]));
    }
    prev = sp;
  }
  EXPECT_EQ(prev.velocity[0], 0.f);
}

TEST_F(GeneratorTest, LandedThrottleDownDoesNotPushIntoTheGround) {
  in_.landed = true;
  in_.estimate.z = 0.f;
  step();
  in_.sticks.throttle = -1.f;
  Setpoint sp{};
  for (int i = 0; i < 50; ++i) sp = step();
  EXPECT_LE(sp.position[2], 0.f);
  EXPECT_EQ(sp.velocity[2], 0.f);
  in_.sticks.throttle = 1.f;  // but climbing works
  sp = step();
  EXPECT_LT(sp.velocity[2], 0.f);
  EXPECT_LT(sp.position[2], 0.f);
  // Touching down while the trajectory still descends: it stops at the ground.
  in_.landed = false;
  in_.estimate.z = -1.f;
  in_.sticks.throttle = -1.f;
  for (int i = 0; i < 50; ++i) sp = step();
  ASSERT_GT(sp.velocity[2], 0.f);
  in_.landed = true;
  in_.estimate.z = sp.position[2];
  for (int i = 0; i < 5; ++i) sp = step();
  EXPECT_LE(sp.position[2], in_.estimate.z);
  EXPECT_EQ(sp.velocity[2], 0.f);
}

TEST_F(GeneratorTest, HoldBrakesFromTheEstimateToTheStoppingPointAndStaysThere) {
  in_.nav_state = NavState::kHold;
  in_.estimate.x = 1.f;
  in_.estimate.vx = 2.f;  // entered at 2 m/s north with no trajectory (e.g. after offboard)
  // J_auto = 4, peak sqrt(8) < A = 3: a triangle of T = 2 sqrt(2/4), distance v T / 2.
  const double T = 2.0 * std::sqrt(2.0 / 4.0);
  const float predicted = static_cast<float>(1.0 + 2.0 * T / 2.0);
  Setpoint sp = step();
  EXPECT_NEAR(sp.position[0], 1.f + 2.f * kDt, 1e-3f);  // starts where the vehicle is, at its speed
  EXPECT_NEAR(sp.velocity[0], 2.f, 0.01f);
  EXPECT_FLOAT_EQ(sp.position[2], -2.f);
  EXPECT_NEAR(gen_.target(0), predicted, 1e-5f);
  in_.sticks.pitch = 1.f;  // sticks do nothing in hold
  for (int i = 0; i < 100; ++i) {
    sp = stepAndFollow();
    EXPECT_LE(sp.position[0], predicted + 1e-5f);
  }
  EXPECT_FLOAT_EQ(sp.position[0], predicted);
  EXPECT_EQ(sp.velocity[0], 0.f);
  EXPECT_EQ(sp.acceleration[0], 0.f);
}

TEST_F(GeneratorTest, TakeoffClimbsJerkLimitedToTheTargetWithoutPassingIt) {
  in_.nav_state = NavState::kTakeoff;
  in_.estimate = {true, true, true, true, 0.5f, -0.2f, 0.f, 0, 0, 0.05f, 0.3f, 0, 0};  // vz: noise
  in_.landed = true;
  in_.takeoff_z = -1.5f;
  const GeneratorConfig &c = gen_.config();
  float last_z = 0.f;
  int steps = 0;
  Setpoint sp{}, prev{};
  do {
    sp = step();
    if (steps > 0) expectContinuous(prev, sp, c.jerk_auto);
    EXPECT_FLOAT_EQ(sp.position[0], 0.5f);
    EXPECT_FLOAT_EQ(sp.position[1], -0.2f);
    EXPECT_FLOAT_EQ(sp.yaw, 0.3f);
    EXPECT_LE(sp.position[2], last_z);       // only up
    EXPECT_GE(sp.position[2], -1.5f);        // never past the target
    EXPECT_GE(sp.velocity[2], -c.takeoff_speed - 1e-5f);
    EXPECT_LE(sp.velocity[2], 1e-6f);
    EXPECT_GE(sp.acceleration[2], -c.acc_up - 1e-5f);
    EXPECT_LE(sp.acceleration[2], c.acc_down + 1e-5f);
    last_z = sp.position[2];
    prev = sp;
    if (steps == 0) in_.landed = false;
    ++steps;
  } while (!(sp.position[2] == -1.5f && sp.velocity[2] == 0.f) && steps < 1000);
  EXPECT_EQ(sp.position[2], -1.5f);
  EXPECT_EQ(sp.acceleration[2], 0.f);
  // Time-optimal at 0.7 m/s: D / V plus the 0 -> V ramp, 2 sqrt(V / J) at J = 4.
  EXPECT_NEAR(steps * kDt, 1.5 / 0.7 + 2.0 * std::sqrt(0.7 / 4.0), 3 * kDt);
}

TEST_F(GeneratorTest, HoldAfterTakeoffContinuesToTheTakeoffTarget) {
  in_.nav_state = NavState::kTakeoff;
  in_.estimate.z = 0.f;
  in_.takeoff_z = -1.5f;
  Setpoint sp{}, prev{};
  for (int i = 0; i < 200; ++i) {
    sp = stepAndFollow();
    if (sp.position[2] < -1.4f) break;  // the commander declares takeoff done here
  }
  ASSERT_LT(sp.velocity[2], -0.1f);  // still climbing
  in_.nav_state = NavState::kHold;
  in_.mode_sequence = 1;
  prev = sp;
  for (int i = 0; i < 100; ++i) {
    sp = stepAndFollow();
    expectContinuous(prev, sp, gen_.config().jerk_auto);
    EXPECT_GE(sp.position[2], -1.5f);
    prev = sp;
  }
  EXPECT_EQ(sp.position[2], -1.5f);
  EXPECT_EQ(sp.velocity[2], 0.f);
  EXPECT_FLOAT_EQ(sp.position[0], 0.f);
}

TEST_F(GeneratorTest, SetpointsAreContinuousAcrossModeChanges) {
  // takeoff -> hold -> position (flying) -> hold (braking) -> position -> land.
  in_.nav_state = NavState::kTakeoff;
  in_.estimate.z = 0.f;
  in_.takeoff_z = -1.5f;
  const float jerk = std::max(gen_.config().jerk_manual, gen_.config().jerk_auto);
  Setpoint prev = stepAndFollow();
  uint32_t seq = 0;
  const auto change = [&](NavState mode, int steps, float pitch) {
    in_.nav_state = mode;
    in_.mode_sequence = ++seq;
    in_.sticks.pitch = pitch;
    for (int i = 0; i < steps; ++i) {
      const Setpoint sp = stepAndFollow();
      expectContinuous(prev, sp, jerk, mode == NavState::kLand ? 2 : 3);
      if (mode == NavState::kLand) {  // z: velocity and acceleration continuous, position free
        EXPECT_TRUE(std::isnan(sp.position[2]));
        EXPECT_LE(std::fabs(sp.acceleration[2] - prev.acceleration[2]), jerk * kDt + 1e-5f);
        EXPECT_LE(std::fabs(sp.velocity[2] - prev.velocity[2]), gen_.config().acc_down * kDt + 1e-5f);
      }
      prev = sp;
      ASSERT_FALSE(HasFailure()) << toString(mode) << " step " << i;
    }
  };
  change(NavState::kTakeoff, 130, 0.f);  // mid-climb
  change(NavState::kHold, 20, 0.f);
  change(NavState::kPosctl, 100, 0.55f);
  change(NavState::kHold, 10, 0.f);  // braking
  change(NavState::kPosctl, 50, 1.f);
  change(NavState::kLand, 100, 0.f);
  EXPECT_FLOAT_EQ(prev.velocity[2], gen_.config().land_speed);
}

TEST_F(GeneratorTest, LandHoldsXyAndDescendsAtTheRate) {
  in_.nav_state = NavState::kLand;
  in_.estimate.x = 4.f;
  Setpoint sp = step();
  EXPECT_FLOAT_EQ(sp.position[0], 4.f);
  EXPECT_TRUE(std::isnan(sp.position[2]));
  EXPECT_GT(sp.velocity[2], 0.f);  // descent starts, jerk-limited
  EXPECT_LT(sp.velocity[2], 0.5f);
  for (int i = 0; i < 100; ++i) sp = stepAndFollow();
  EXPECT_FLOAT_EQ(sp.position[0], 4.f);
  EXPECT_FLOAT_EQ(sp.velocity[2], 0.5f);
  EXPECT_EQ(sp.acceleration[2], 0.f);
}

TEST_F(GeneratorTest, DescendIsVelocityOnlyAndLevel) {
  in_.nav_state = NavState::kDescend;
  in_.estimate.xy_valid = in_.estimate.z_valid = false;  // the reason we descend
  const Setpoint sp = step();
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(std::isnan(sp.position[i]));
  EXPECT_TRUE(std::isnan(sp.velocity[0]));
  EXPECT_TRUE(std::isnan(sp.velocity[1]));
  EXPECT_FLOAT_EQ(sp.velocity[2], 0.3f);
  EXPECT_EQ(sp.acceleration[0], 0.f);
  EXPECT_EQ(sp.acceleration[1], 0.f);
  EXPECT_TRUE(std::isnan(sp.yaw));
  EXPECT_EQ(sp.yawspeed, 0.f);
}

TEST_F(GeneratorTest, OffboardPassesSaneSetpointsAndRejectsInfinite) {
  in_.nav_state = NavState::kOffboard;
  Setpoint sp = step();  // nothing yet: hold the estimate
  EXPECT_FLOAT_EQ(sp.position[2], -2.f);
  Setpoint ext = emptySetpoint();
  ext.position[0] = 1.f;
  ext.position[1] = 2.f;
  ext.position[2] = -3.f;
  ext.yaw = 0.1f;
  in_.offboard_new = true;
  in_.offboard = ext;
  sp = step();
  EXPECT_FLOAT_EQ(sp.position[0], 1.f);
  EXPECT_FLOAT_EQ(sp.yaw, 0.1f);
  EXPECT_TRUE(std::isnan(sp.velocity[0]));
  Setpoint bad = ext;
  bad.position[0] = INFINITY;
  in_.offboard = bad;
  sp = step();
  EXPECT_FLOAT_EQ(sp.position[0], 1.f);  // last sane one
  in_.offboard = emptySetpoint();  // nothing set at all
  sp = step();
  EXPECT_FLOAT_EQ(sp.position[0], 1.f);
  EXPECT_EQ(gen_.rejectedOffboard(), 2u);
}

TEST_F(GeneratorTest, HoldAfterOffboardStartsFromTheEstimate) {
  in_.nav_state = NavState::kPosctl;
  in_.estimate.x = 7.f;
  step();
  in_.nav_state = NavState::kOffboard;
  step();
  EXPECT_FALSE(gen_.trajectoryActive());
  in_.estimate.x = 1.f;  // flown elsewhere by the offboard controller
  in_.nav_state = NavState::kHold;
  const Setpoint sp = step();
  EXPECT_FLOAT_EQ(sp.position[0], 1.f);
}

TEST_F(GeneratorTest, EstimatorResetMovesTheReferenceWithTheEstimate) {
  in_.nav_state = NavState::kHold;
  Setpoint sp = step();
  EXPECT_FLOAT_EQ(sp.position[0], 0.f);
  in_.estimate.x = 10.f;  // a jump without a reset is motion: the hold point stays
  sp = step();
  EXPECT_FLOAT_EQ(sp.position[0], 0.f);
  in_.estimate.x = 15.f;
  in_.estimate.xy_reset_counter = 1;
  sp = step();
  EXPECT_FLOAT_EQ(sp.position[0], 5.f);
  EXPECT_FLOAT_EQ(static_cast<float>(gen_.target(0)), 5.f);
  EXPECT_EQ(sp.velocity[0], 0.f);  // the trajectory moved, it did not start moving
  in_.estimate.z = -2.5f;
  in_.estimate.z_reset_counter = 1;
  sp = step();
  EXPECT_FLOAT_EQ(sp.position[2], -2.5f);
}

TEST_F(GeneratorTest, ModeSequenceReentersFromTheTrajectoryAndResetForgets) {
  in_.nav_state = NavState::kHold;
  step();
  in_.estimate.x = 2.f;  // the vehicle is pushed away
  EXPECT_FLOAT_EQ(step().position[0], 0.f);
  in_.mode_sequence = 7;  // re-selecting hold keeps the setpoint continuous
  EXPECT_FLOAT_EQ(step().position[0], 0.f);
  in_.estimate.x = 3.f;
  gen_.reset();  // disarm: the next trajectory starts from the estimate
  EXPECT_FLOAT_EQ(step().position[0], 3.f);
  // No estimate to enter from: no setpoint.
  gen_.reset();
  in_.estimate.xy_valid = false;
  Setpoint sp{};
  EXPECT_FALSE(gen_.step(in_, sp));
  in_.estimate.xy_valid = true;
  in_.estimate.y = NAN;  // valid flag with a NaN inside
  EXPECT_FALSE(gen_.step(in_, sp));
}

TEST_F(GeneratorTest, NonFiniteInputsNeverReachTheSetpoint) {
  const auto finite = [](const Setpoint &sp) {
    for (int i = 0; i < 3; ++i) {
      if (!std::isfinite(sp.position[i]) || !std::isfinite(sp.velocity[i]) || !std::isfinite(sp.acceleration[i]))
        return false;
    }
    return std::isfinite(sp.yaw);
  };
  // Takeoff with no usable target holds the altitude.
  in_.nav_state = NavState::kTakeoff;
  in_.takeoff_z = NAN;
  Setpoint sp = step();
  EXPECT_TRUE(finite(sp));
  for (int i = 0; i < 50; ++i) sp = step();
  EXPECT_FLOAT_EQ(sp.position[2], -2.f);
  in_.takeoff_z = -INFINITY;
  sp = step();
  EXPECT_TRUE(finite(sp));
  EXPECT_FLOAT_EQ(sp.position[2], -2.f);
  // Position mode: NaN sticks (flagged usable), NaN or infinite dt, NaN estimate values.
  in_.nav_state = NavState::kPosctl;
  in_.mode_sequence = 1;
  in_.sticks = {true, NAN, INFINITY, NAN, -INFINITY};
  for (float dt : {NAN, INFINITY, -1.f, kDt}) {
    in_.dt_s = dt;
    sp = step();
    EXPECT_TRUE(finite(sp)) << dt;
  }
  in_.estimate.x = NAN;
  in_.estimate.z = INFINITY;
  in_.estimate.heading = NAN;
  sp = step();
  EXPECT_TRUE(finite(sp));
  EXPECT_FLOAT_EQ(sp.position[2], -2.f);
  // An estimator reset with a NaN estimate moves nothing.
  in_.estimate.xy_reset_counter = 3;
  in_.estimate.z_reset_counter = 3;
  sp = step();
  EXPECT_TRUE(finite(sp));
}

// The commander's back-off (away from a wall): one move of the hold target per request, at the
// requested speed, in hold only.
TEST_F(GeneratorTest, BackoffMovesTheHoldTargetOncePerRequestAtItsSpeed) {
  in_.nav_state = NavState::kHold;
  in_.estimate.x = 3.f;
  in_.backoff_sequence = 7;  // the state at start-up is not a request
  for (int i = 0; i < 50; ++i) stepAndFollow();
  EXPECT_NEAR(in_.estimate.x, 3.f, 1e-3);
  EXPECT_EQ(gen_.backoffsApplied(), 0u);
  in_.backoff_sequence = 8;
  in_.backoff_offset[0] = -0.6f;
  in_.backoff_offset[1] = 0.f;
  in_.backoff_speed = 0.3f;
  float fastest = 0.f;
  for (int i = 0; i < 250; ++i) {  // 5 s
    const Setpoint sp = stepAndFollow();
    fastest = std::max(fastest, std::fabs(sp.velocity[0]));
    EXPECT_NEAR(sp.position[1], 0.f, 1e-4);
  }
  EXPECT_EQ(gen_.backoffsApplied(), 1u);
  EXPECT_NEAR(in_.estimate.x, 2.4f, 1e-3) << "0.6 m back";
  EXPECT_LE(fastest, 0.3001f) << "at the back-off speed";
  EXPECT_GT(fastest, 0.25f);
  for (int i = 0; i < 50; ++i) stepAndFollow();
  EXPECT_NEAR(in_.estimate.x, 2.4f, 1e-3) << "the same sequence does not move it again";
}

// A parameter update (any: the module re-applies all of them) during a back-off keeps the
// back-off's speed: it used to restore the hold's FMM_VEL_XY limits mid-way.
TEST_F(GeneratorTest, ParameterUpdateDuringABackoffKeepsItsSpeed) {
  in_.nav_state = NavState::kHold;
  in_.estimate.x = 3.f;
  in_.backoff_sequence = 7;
  for (int i = 0; i < 50; ++i) stepAndFollow();
  in_.backoff_sequence = 8;
  in_.backoff_offset[0] = -0.6f;
  in_.backoff_offset[1] = 0.f;
  in_.backoff_speed = 0.3f;
  float fastest = 0.f;
  for (int i = 0; i < 250; ++i) {  // 5 s; the update 0.5 s in, while backing off
    if (i == 25) {
      GeneratorConfig c = gen_.config();
      c.acc_hor += 0.1f;
      ASSERT_TRUE(gen_.setConfig(c));
    }
    const Setpoint sp = stepAndFollow();
    fastest = std::max(fastest, std::fabs(sp.velocity[0]));
  }
  EXPECT_LE(fastest, 0.3001f) << "the back-off ran at the hold's speed limit after the update";
  EXPECT_NEAR(in_.estimate.x, 2.4f, 1e-3);
  // A new mode ends the back-off: its own limits apply.
  in_.nav_state = NavState::kPosctl;
  in_.sticks.pitch = 1.f;
  for (int i = 0; i < 200; ++i) fastest = std::max(fastest, std::fabs(stepAndFollow().velocity[0]));
  EXPECT_GT(fastest, 0.5f);
}

TEST_F(GeneratorTest, BackoffOutsideHoldOrNotFiniteIsIgnored) {
  in_.nav_state = NavState::kPosctl;
  for (int i = 0; i < 5; ++i) stepAndFollow();
  in_.backoff_sequence = 1;
  in_.backoff_offset[0] = -0.6f;
  in_.backoff_speed = 0.3f;
  for (int i = 0; i < 20; ++i) stepAndFollow();  // longer than a request waits for hold
  in_.nav_state = NavState::kHold;
  for (int i = 0; i < 100; ++i) stepAndFollow();
  EXPECT_EQ(gen_.backoffsApplied(), 0u) << "an old request does not move a later hold";
  EXPECT_NEAR(in_.estimate.x, 0.f, 1e-3);
  in_.backoff_sequence = 2;
  in_.backoff_offset[0] = NAN;
  for (int i = 0; i < 50; ++i) stepAndFollow();
  in_.backoff_sequence = 3;
  in_.backoff_offset[0] = 100.f;  // absurd
  for (int i = 0; i < 50; ++i) stepAndFollow();
  EXPECT_EQ(gen_.backoffsApplied(), 0u);
  EXPECT_NEAR(in_.estimate.x, 0.f, 1e-3);
}

TEST_F(GeneratorTest, AltitudeIsLevelAtZeroVerticalSpeed) {
  in_.nav_state = NavState::kAltitude;
  const Setpoint sp = step();
  EXPECT_TRUE(std::isnan(sp.position[0]) && std::isnan(sp.position[1]) && std::isnan(sp.position[2]));
  EXPECT_EQ(sp.velocity[2], 0.f);
  EXPECT_EQ(sp.acceleration[0], 0.f);
  EXPECT_EQ(sp.acceleration[1], 0.f);
}
