// Setpoint generator: stick mapping, reference integration without windup, every mode's setpoint.
#include "commander/SetpointGenerator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace commander;

namespace {

class GeneratorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    in_.nav_state = NavState::kPosctl;
    in_.estimate.xy_valid = in_.estimate.z_valid = in_.estimate.v_xy_valid = in_.estimate.v_z_valid = true;
    in_.estimate.z = -2.f;
    in_.sticks.usable = true;
    in_.dt_s = 0.02f;
  }
  Setpoint step() {
    Setpoint sp{};
    EXPECT_TRUE(gen_.step(in_, sp));
    return sp;
  }
  // The vehicle follows the setpoint perfectly (position where set).
  void follow(const Setpoint &sp) {
    if (std::isfinite(sp.position[0])) in_.estimate.x = sp.position[0];
    if (std::isfinite(sp.position[1])) in_.estimate.y = sp.position[1];
    if (std::isfinite(sp.position[2])) in_.estimate.z = sp.position[2];
  }
  SetpointGenerator gen_;
  GeneratorInput in_{};
};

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
    EXPECT_FLOAT_EQ(sp.yaw, 0.5f);
  }
}

TEST_F(GeneratorTest, SticksAreBodyVelocitiesScaledAndIntegrated) {
  in_.estimate.heading = std::numbers::pi_v<float> / 2;  // facing east
  step();
  in_.sticks.pitch = 1.f;  // full forward: east at vel_xy_max
  in_.sticks.throttle = 0.55f;  // half climb after the deadband
  Setpoint sp{};
  for (int i = 0; i < 50; ++i) {
    sp = step();
    follow(sp);
  }
  EXPECT_NEAR(sp.velocity[0], 0.f, 1e-5f);
  EXPECT_NEAR(sp.velocity[1], 2.f, 1e-5f);
  EXPECT_NEAR(sp.velocity[2], -0.5f, 1e-5f);
  EXPECT_NEAR(in_.estimate.y, 2.f * 1.0f, 1e-3f);  // 1 s at 2 m/s
  EXPECT_NEAR(in_.estimate.z, -2.f - 0.5f, 1e-3f);
  // Right roll at heading east is south; diagonal keeps the top speed.
  in_.sticks.pitch = 1.f;
  in_.sticks.roll = 1.f;
  sp = step();
  EXPECT_NEAR(std::hypot(sp.velocity[0], sp.velocity[1]), 2.f, 1e-5f);
  EXPECT_LT(sp.velocity[0], 0.f);
  // Down throttle uses the descent limit.
  in_.sticks = {true, 0.f, 0.f, 0.f, -1.f};
  sp = step();
  EXPECT_NEAR(sp.velocity[2], 0.7f, 1e-5f);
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
  // Releasing the stick stops the reference at once: nothing to unwind.
  in_.sticks = {true, 0.f, 0.f, 0.f, 0.f};
  const Setpoint released = step();
  EXPECT_NEAR(released.position[0], sp.position[0], 1e-6f);
  EXPECT_NEAR(released.position[2], sp.position[2], 1e-6f);
  // And the clamp follows the vehicle when it moves away from the reference.
  in_.estimate.x = -4.f;
  const Setpoint dragged = step();
  EXPECT_NEAR(dragged.position[0], -3.5f, 1e-5f);
}

TEST_F(GeneratorTest, UnusableSticksAreIgnoredWithoutAJump) {
  step();
  in_.sticks.pitch = 0.5f;
  Setpoint before{};
  for (int i = 0; i < 10; ++i) {
    before = step();
    follow(before);
  }
  in_.sticks = {false, NAN, NAN, NAN, NAN};
  const Setpoint after = step();
  EXPECT_FLOAT_EQ(after.position[0], before.position[0]);
  EXPECT_FLOAT_EQ(after.velocity[0], 0.f);
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(std::isfinite(after.position[i]));
    EXPECT_TRUE(std::isfinite(after.velocity[i]));
  }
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
}

TEST_F(GeneratorTest, HoldUsesTheStoppingPointAndStaysThere) {
  in_.nav_state = NavState::kHold;
  in_.estimate.x = 1.f;
  in_.estimate.vx = 2.f;  // 2 m/s north, 2 m/s^2 braking: stops 1 m further
  Setpoint sp = step();
  EXPECT_NEAR(sp.position[0], 2.f, 1e-6f);
  EXPECT_FLOAT_EQ(sp.position[2], -2.f);
  in_.estimate.x = 1.8f;
  in_.sticks.pitch = 1.f;  // sticks do nothing in hold
  sp = step();
  EXPECT_NEAR(sp.position[0], 2.f, 1e-6f);
  EXPECT_EQ(sp.velocity[0], 0.f);
}

TEST_F(GeneratorTest, TakeoffClimbsAtTheRateToTheTargetExactly) {
  in_.nav_state = NavState::kTakeoff;
  in_.estimate = {true, true, true, true, 0.5f, -0.2f, 0.f, 0, 0, 0, 0.3f, 0, 0};
  in_.landed = true;
  in_.takeoff_z = -1.5f;
  float last_z = 0.f;
  int steps = 0;
  Setpoint sp{};
  do {
    sp = step();
    EXPECT_FLOAT_EQ(sp.position[0], 0.5f);
    EXPECT_FLOAT_EQ(sp.position[1], -0.2f);
    EXPECT_FLOAT_EQ(sp.yaw, 0.3f);
    EXPECT_LE(sp.position[2], last_z);
    EXPECT_GE(sp.position[2], -1.5f);
    EXPECT_NEAR(last_z - sp.position[2], 0.7f * 0.02f, 1e-4f + (sp.position[2] == -1.5f ? 0.014f : 0.f));
    last_z = sp.position[2];
    ++steps;
  } while (sp.position[2] > -1.5f && steps < 1000);
  EXPECT_FLOAT_EQ(sp.position[2], -1.5f);
  EXPECT_NEAR(steps * 0.02, 1.5 / 0.7, 0.03);
  EXPECT_EQ(sp.velocity[2], 0.f);
}

TEST_F(GeneratorTest, HoldAfterTakeoffKeepsTheTargetNotTheStoppingPoint) {
  in_.nav_state = NavState::kTakeoff;
  in_.estimate.z = 0.f;
  in_.takeoff_z = -1.5f;
  Setpoint sp{};
  for (int i = 0; i < 100; ++i) {
    sp = step();
    in_.estimate.z = sp.position[2];
    in_.estimate.vz = sp.velocity[2];
    if (sp.position[2] < -1.4f) break;  // the commander declares takeoff done here
  }
  ASSERT_LT(in_.estimate.vz, 0.f);  // still climbing
  in_.nav_state = NavState::kHold;
  in_.mode_sequence = 1;
  float last = sp.position[2];
  for (int i = 0; i < 20; ++i) {
    sp = step();
    EXPECT_LE(last - sp.position[2], 0.7f * 0.02f + 1e-5f);  // the ramp goes on, no step
    EXPECT_GE(sp.position[2], -1.5f);
    last = sp.position[2];
  }
  EXPECT_FLOAT_EQ(sp.position[2], -1.5f);
  EXPECT_FLOAT_EQ(sp.velocity[2], 0.f);
  EXPECT_FLOAT_EQ(sp.position[0], 0.f);
}

TEST_F(GeneratorTest, LandHoldsXyAndDescendsAtTheRate) {
  in_.nav_state = NavState::kLand;
  in_.estimate.x = 4.f;
  const Setpoint sp = step();
  EXPECT_FLOAT_EQ(sp.position[0], 4.f);
  EXPECT_TRUE(std::isnan(sp.position[2]));
  EXPECT_FLOAT_EQ(sp.velocity[2], 0.5f);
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
  EXPECT_EQ(gen_.rejected_offboard(), 2u);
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
}

TEST_F(GeneratorTest, ModeSequenceReentersAndResetForgets) {
  in_.nav_state = NavState::kHold;
  step();
  in_.estimate.x = 2.f;
  EXPECT_FLOAT_EQ(step().position[0], 0.f);
  in_.mode_sequence = 7;
  EXPECT_FLOAT_EQ(step().position[0], 2.f);
  in_.estimate.x = 3.f;
  gen_.reset();
  EXPECT_FLOAT_EQ(step().position[0], 3.f);
  // No estimate to enter from: no setpoint.
  gen_.reset();
  in_.estimate.xy_valid = false;
  Setpoint sp{};
  EXPECT_FALSE(gen_.step(in_, sp));
}
