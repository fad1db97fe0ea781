// Commander state machine: every transition and refusal, failsafe timing, land detector.
#include "commander/StateMachine.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace commander;

namespace {

constexpr uint64_t kMs = 1000, kS = 1000000;

class StateMachineTest : public ::testing::Test {
 protected:
  // A healthy vehicle on the ground at z = 0 with RC at 50 Hz, vision at 30 Hz.
  void SetUp() override {
    in_.xy_valid = in_.z_valid = in_.v_xy_valid = in_.v_z_valid = true;
    rc_.valid = true;
    rc_.aux2 = -1.f;  // position
    rc_.arm_switch = 1;
    // Past the vision-recovery latch of boot.
    run(2 * kS);
  }
  // Advances time in 20 ms steps, feeding fresh RC / estimate / vision unless disabled.
  void run(uint64_t duration) {
    const uint64_t end = now_ + duration;
    while (now_ < end) {
      now_ += 20 * kMs;
      in_.now_us = now_;
      in_.rc_new = rc_on_;
      if (rc_on_) {
        rc_.timestamp_us = now_;
        in_.rc = rc_;
      }
      if (estimate_on_) in_.estimate_timestamp_us = now_;
      if (vision_on_) in_.vision_timestamp_us = now_;
      if (offboard_on_) in_.offboard_timestamp_us = now_;
      if (controller_on_) in_.controller_timestamp_us = now_;
      if (allocator_on_) in_.actuator_timestamp_us = now_;
      if (arm_on_) in_.arm_status_timestamp_us = now_;
      if (ft_on_) in_.ft_timestamp_us = now_;
      if (ndt_on_) in_.ndt_timestamp_us = now_;
      if (battery_on_) in_.battery_timestamp_us = now_;
      sm_.update(in_);
    }
  }
  bool contains(const std::string &needle) {
    for (const auto &m : sm_.takeMessages()) {
      if (m.find(needle) != std::string::npos) return true;
    }
    return false;
  }
  void armBySwitch() {
    rc_.arm_switch = 2;
    run(40 * kMs);
    ASSERT_TRUE(sm_.status().armed) << describeChecks(sm_.status().checks_failed);
  }
  // Flies up to 1 m (estimate only) so that the land detector sees a climb.
  void takeOffAndClimb() {
    ASSERT_TRUE(sm_.requestTakeoff(1.f, "test").accepted);
    in_.vz = -0.7f;
    for (int i = 0; i < 80 && in_.z > -1.f; ++i) {
      in_.z -= 0.014f;
      run(20 * kMs);
    }
    in_.z = -1.f;
    in_.vz = 0.f;
    run(100 * kMs);
    ASSERT_FALSE(sm_.status().landed);
    ASSERT_EQ(sm_.status().user_intention, NavState::kHold);  // takeoff done
    ASSERT_TRUE(sm_.requestMode(NavState::kPosctl, "test").accepted);
  }
  const Status &st() { return sm_.status(); }

  StateMachine sm_;
  Inputs in_{};
  ManualInput rc_{};
  uint64_t now_{0};
  bool rc_on_{true}, estimate_on_{true}, vision_on_{true}, offboard_on_{false};
  bool controller_on_{false}, allocator_on_{false};  // the chain's outputs (not watched until seen)
  bool arm_on_{false}, ft_on_{false}, ndt_on_{false}, battery_on_{false};  // not watched until seen

  // Flying with the whole chain, then the given links fall silent.
  void silenceInFlight(bool estimate, bool controller, bool allocator, const char *named) {
    controller_on_ = allocator_on_ = true;
    armBySwitch();
    takeOffAndClimb();
    sm_.takeMessages();
    estimate_on_ = !estimate;
    controller_on_ = !controller;
    allocator_on_ = !allocator;
    run(280 * kMs);
    EXPECT_TRUE(st().armed) << named << ": not before the timeout";
    run(60 * kMs);
    EXPECT_FALSE(st().armed) << named;
    EXPECT_TRUE(st().failure_bits & kFailureActuator) << named;
    EXPECT_TRUE(contains(std::string("flight termination: ") + named)) << named;
    EXPECT_NE(st().checks_failed & kCheckChain, 0u) << "arming refused while the link is silent";
  }
};

}  // namespace

TEST_F(StateMachineTest, HealthyVehiclePassesAllChecks) {
  EXPECT_EQ(st().checks_failed, 0u) << describeChecks(st().checks_failed);
  EXPECT_FALSE(st().armed);
  EXPECT_TRUE(st().landed);
  EXPECT_EQ(st().nav_state, NavState::kPosctl);
  EXPECT_FALSE(st().failsafe);  // disarmed: never in failsafe
}

TEST_F(StateMachineTest, ArmingRefusedNamesEveryFailingCheck) {
  rc_on_ = false;
  estimate_on_ = false;
  run(1 * kS);
  const Result r = sm_.requestArm(true, false, "test");
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("no recent position estimate"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("RC missing"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("failsafe active"), std::string::npos) << r.reason;
  EXPECT_EQ(st().checks_failed & (kCheckEstimateStale | kCheckRc | kCheckFailsafe),
            kCheckEstimateStale | kCheckRc | kCheckFailsafe);
  EXPECT_FALSE(st().armed);
}

TEST_F(StateMachineTest, InvalidPositionAndVisionLossBlockArming) {
  in_.xy_valid = false;
  run(100 * kMs);
  Result r = sm_.requestArm(true, false, "test");
  EXPECT_FALSE(r.accepted);
  EXPECT_TRUE(st().checks_failed & kCheckPositionXy);
  EXPECT_NE(r.reason.find("horizontal position invalid"), std::string::npos);
  in_.xy_valid = true;
  in_.z_valid = false;
  run(100 * kMs);
  EXPECT_TRUE(st().checks_failed & kCheckPositionZ);
  in_.z_valid = true;
  vision_on_ = false;
  run(500 * kMs);
  r = sm_.requestArm(true, false, "test");
  EXPECT_FALSE(r.accepted);
  EXPECT_TRUE(st().checks_failed & kCheckVision);
  // Vision back: arming waits out the recovery time (the failsafe latch), then passes.
  vision_on_ = true;
  run(200 * kMs);
  EXPECT_TRUE(st().checks_failed & kCheckFailsafe);
  EXPECT_TRUE(st().checks_failed & kCheckRecovering);
  EXPECT_FALSE(st().checks_failed & kCheckVision);
  r = sm_.requestArm(true, false, "test");
  EXPECT_NE(r.reason.find("vision/estimate recovering"), std::string::npos) << r.reason;
  run(1 * kS);
  EXPECT_EQ(st().checks_failed, 0u) << describeChecks(st().checks_failed);
  EXPECT_TRUE(sm_.requestArm(true, false, "test").accepted);
}

TEST_F(StateMachineTest, ArmSwitchActsOnChangesOnly) {
  // A switch already at "arm" when the RC first appears does not arm.
  StateMachine fresh;
  Inputs in = in_;
  in.now_us = now_;
  in.rc_new = true;
  in.rc = rc_;
  in.rc.arm_switch = 2;
  in.rc.timestamp_us = now_;
  fresh.update(in);
  EXPECT_FALSE(fresh.status().armed);

  armBySwitch();
  EXPECT_TRUE(contains("armed (RC switch)"));
  EXPECT_EQ(st().armed_time_us, now_ - 20 * kMs);
  rc_.arm_switch = 1;
  run(40 * kMs);
  EXPECT_FALSE(st().armed);  // landed: switch disarm accepted
}

TEST_F(StateMachineTest, CommandArmAndDisarmWithRefusals) {
  Command arm{kCmdArmDisarm, 1.f};
  EXPECT_TRUE(sm_.command(arm).accepted);
  EXPECT_TRUE(st().armed);
  takeOffAndClimb();
  Command disarm{kCmdArmDisarm, 0.f};
  const Result r = sm_.command(disarm);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("not landed"), std::string::npos);
  EXPECT_TRUE(st().armed);
  rc_.arm_switch = 2;
  run(40 * kMs);
  rc_.arm_switch = 1;  // switch disarm in the air is refused too
  run(40 * kMs);
  EXPECT_TRUE(st().armed);
  disarm.param2 = kForceDisarmMagic;
  EXPECT_TRUE(sm_.command(disarm).accepted);
  EXPECT_FALSE(st().armed);
}

TEST_F(StateMachineTest, KillSwitchStopsMotorsAndBlocksArming) {
  armBySwitch();
  takeOffAndClimb();
  rc_.aux3 = 1.f;
  run(20 * kMs);
  EXPECT_FALSE(st().armed);
  EXPECT_TRUE(st().killed);
  EXPECT_TRUE(contains("kill switch engaged"));
  const Result r = sm_.requestArm(true, false, "test");
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("kill switch engaged"), std::string::npos);
  rc_.aux3 = -1.f;
  run(20 * kMs);
  EXPECT_FALSE(st().killed);
  EXPECT_FALSE(st().checks_failed & kCheckKillSwitch);
}

TEST_F(StateMachineTest, ModeSwitchSelectsPositionHoldOffboard) {
  armBySwitch();
  rc_.aux2 = 0.f;
  run(40 * kMs);
  EXPECT_EQ(st().nav_state, NavState::kHold);
  EXPECT_EQ(st().user_intention, NavState::kHold);
  // Offboard without setpoints: refused, the mode stays.
  rc_.aux2 = 1.f;
  run(40 * kMs);
  EXPECT_EQ(st().nav_state, NavState::kHold);
  EXPECT_TRUE(contains("offboard refused (RC switch): no recent offboard setpoint"));
  // With a stream: accepted (the switch must move again).
  offboard_on_ = true;
  rc_.aux2 = 0.f;
  run(40 * kMs);
  rc_.aux2 = 1.f;
  run(40 * kMs);
  EXPECT_EQ(st().nav_state, NavState::kOffboard);
  rc_.aux2 = -1.f;
  run(40 * kMs);
  EXPECT_EQ(st().nav_state, NavState::kPosctl);
}

TEST_F(StateMachineTest, OffboardLossHoldsAndResumes) {
  offboard_on_ = true;
  armBySwitch();
  Command mode{kCmdDoSetMode, 1.f, static_cast<float>(kMainModeOffboard)};
  ASSERT_TRUE(sm_.command(mode).accepted);
  takeOffAndClimb();
  ASSERT_TRUE(sm_.command(mode).accepted);
  EXPECT_EQ(st().nav_state, NavState::kOffboard);
  offboard_on_ = false;
  run(400 * kMs);
  EXPECT_EQ(st().nav_state, NavState::kOffboard);  // within the timeout
  run(200 * kMs);
  EXPECT_EQ(st().nav_state, NavState::kHold);
  EXPECT_TRUE(st().failsafe);
  offboard_on_ = true;
  run(40 * kMs);
  EXPECT_EQ(st().nav_state, NavState::kOffboard);
  EXPECT_FALSE(st().failsafe);
}

TEST_F(StateMachineTest, SetModeCommandMapsPx4ModesAndRefusesUnknown) {
  armBySwitch();
  EXPECT_TRUE(sm_.command({kCmdDoSetMode, 1.f, 4.f, static_cast<float>(kSubModeLoiter)}).accepted);
  EXPECT_EQ(st().nav_state, NavState::kHold);
  EXPECT_TRUE(sm_.command({kCmdDoSetMode, 1.f, 3.f}).accepted);
  EXPECT_EQ(st().nav_state, NavState::kPosctl);
  EXPECT_TRUE(sm_.command({kCmdDoSetMode, 1.f, 4.f, static_cast<float>(kSubModeTakeoff)}).accepted);
  EXPECT_EQ(st().nav_state, NavState::kTakeoff);
  EXPECT_NEAR(st().takeoff_z, -1.5f, 1e-6f);  // default altitude
  EXPECT_TRUE(sm_.command({kCmdDoSetMode, 1.f, 4.f, static_cast<float>(kSubModeLand)}).accepted);
  EXPECT_EQ(st().nav_state, NavState::kLand);
  Result r = sm_.command({kCmdDoSetMode, 1.f, 9.f});
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("unsupported mode 9"), std::string::npos);
  r = sm_.command({kCmdDoSetMode, 1.f, NAN});
  EXPECT_FALSE(r.accepted);
  r = sm_.command({241});
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("command 241 unsupported"), std::string::npos);
  EXPECT_FALSE(sm_.requestMode(NavState::kDescend, "test").accepted);
}

TEST_F(StateMachineTest, TakeoffRefusalsAndCompletionToHold) {
  Result r = sm_.command({kCmdNavTakeoff, 0, 0, 0, 0, 2.f});
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("disarmed"), std::string::npos);
  EXPECT_FALSE(sm_.command({kCmdNavLand}).accepted);  // land needs armed too
  armBySwitch();
  EXPECT_FALSE(sm_.requestTakeoff(INFINITY, "test").accepted);
  EXPECT_FALSE(sm_.requestTakeoff(-1.f, "test").accepted);
  EXPECT_FALSE(sm_.requestTakeoff(80.f, "test").accepted);
  EXPECT_EQ(st().nav_state, NavState::kPosctl);
  const uint32_t seq = st().mode_sequence;
  ASSERT_TRUE(sm_.command({kCmdNavTakeoff, 0, 0, 0, 0, 1.f}).accepted);
  EXPECT_EQ(st().nav_state, NavState::kTakeoff);
  EXPECT_NEAR(st().takeoff_z, -1.f, 1e-6f);
  EXPECT_NE(st().mode_sequence, seq);
  in_.vz = -0.7f;
  in_.z = -0.5f;
  run(100 * kMs);
  EXPECT_FALSE(st().landed);
  EXPECT_GT(st().takeoff_time_us, 0u);
  EXPECT_EQ(st().nav_state, NavState::kTakeoff);
  EXPECT_FALSE(sm_.requestTakeoff(1.f, "test").accepted);  // already flying
  in_.z = -0.95f;  // within the acceptance
  run(40 * kMs);
  EXPECT_EQ(st().nav_state, NavState::kHold);
  EXPECT_TRUE(contains("takeoff complete"));
}

TEST_F(StateMachineTest, LandDetectionThenAutoDisarm) {
  armBySwitch();
  takeOffAndClimb();
  ASSERT_TRUE(sm_.command({kCmdNavLand}).accepted);
  EXPECT_EQ(st().nav_state, NavState::kLand);
  in_.vz = 0.5f;
  while (in_.z < 0.f) {
    in_.z += 0.01f;
    run(20 * kMs);
  }
  in_.z = 0.f;
  in_.vz = 0.f;
  run(900 * kMs);
  EXPECT_FALSE(st().landed);  // still for less than the trigger time
  run(200 * kMs);
  EXPECT_TRUE(st().landed);
  EXPECT_TRUE(st().armed);
  run(1800 * kMs);
  EXPECT_TRUE(st().armed);
  run(300 * kMs);
  EXPECT_FALSE(st().armed);
  EXPECT_TRUE(contains("auto-disarm after landing"));
  EXPECT_EQ(st().user_intention, NavState::kPosctl);  // back to the RC switch's mode
}

TEST_F(StateMachineTest, AutoDisarmWhenArmedButNeverTakingOff) {
  armBySwitch();
  run(9 * kS);
  EXPECT_TRUE(st().armed);
  run(1200 * kMs);
  EXPECT_FALSE(st().armed);
  EXPECT_TRUE(contains("no takeoff"));
}

TEST_F(StateMachineTest, RcLossHoldsImmediatelyThenLandsAfterTimeout) {
  armBySwitch();
  takeOffAndClimb();
  ASSERT_TRUE(sm_.requestMode(NavState::kPosctl, "test").accepted);
  rc_on_ = false;
  run(400 * kMs);
  EXPECT_EQ(st().nav_state, NavState::kPosctl);  // within COM_RC_LOSS_T
  run(200 * kMs);
  EXPECT_TRUE(st().rc_lost);
  EXPECT_TRUE(st().failsafe);
  EXPECT_EQ(st().nav_state, NavState::kHold);
  EXPECT_EQ(st().user_intention, NavState::kPosctl);
  EXPECT_TRUE(st().failure_bits & kFailureRcLost);
  const uint64_t lost_at = st().rc_lost_since_us;
  while (st().nav_state == NavState::kHold) run(20 * kMs);
  EXPECT_EQ(st().nav_state, NavState::kLand);
  EXPECT_NEAR(static_cast<double>(now_ - lost_at) * 1e-6, 5.0, 0.021);
  // Position mode needs RC: refused while lost.
  EXPECT_FALSE(sm_.requestMode(NavState::kPosctl, "test").accepted);
  rc_on_ = true;
  run(40 * kMs);
  EXPECT_FALSE(st().failsafe);
  EXPECT_EQ(st().nav_state, NavState::kPosctl);
}

TEST_F(StateMachineTest, UnusableRcSamplesCountAsLoss) {
  armBySwitch();
  takeOffAndClimb();
  rc_.pitch = NAN;
  run(600 * kMs);
  EXPECT_TRUE(st().rc_lost);
  EXPECT_EQ(st().nav_state, NavState::kHold);
  rc_.pitch = 0.f;
  rc_.roll = 1.5f;  // out of range
  run(100 * kMs);
  EXPECT_TRUE(st().rc_lost);
  rc_.roll = 0.f;
  rc_.valid = false;
  run(100 * kMs);
  EXPECT_TRUE(st().rc_lost);
  rc_.valid = true;
  run(40 * kMs);
  EXPECT_FALSE(st().rc_lost);
}

TEST_F(StateMachineTest, RcLossInLandContinuesLanding) {
  armBySwitch();
  takeOffAndClimb();
  ASSERT_TRUE(sm_.command({kCmdNavLand}).accepted);
  rc_on_ = false;
  run(1 * kS);
  EXPECT_EQ(st().nav_state, NavState::kLand);
  EXPECT_FALSE(st().failsafe);
}

TEST_F(StateMachineTest, RcLossInOffboardOnlyWhenNotExempt) {
  Config c;
  c.rc_loss_offboard_exempt = true;
  sm_.setConfig(c);
  offboard_on_ = true;
  armBySwitch();
  takeOffAndClimb();
  ASSERT_TRUE(sm_.requestMode(NavState::kOffboard, "test").accepted);
  rc_on_ = false;
  run(1 * kS);
  EXPECT_EQ(st().nav_state, NavState::kOffboard);
  c.rc_loss_offboard_exempt = false;
  sm_.setConfig(c);
  run(20 * kMs);
  EXPECT_EQ(st().nav_state, NavState::kHold);
}

TEST_F(StateMachineTest, VisionLossDescendsAndRecoversAfterRecoveryTime) {
  armBySwitch();
  takeOffAndClimb();
  vision_on_ = false;
  run(300 * kMs);
  EXPECT_EQ(st().nav_state, NavState::kPosctl);
  run(40 * kMs);
  EXPECT_TRUE(st().vision_lost);
  EXPECT_EQ(st().nav_state, NavState::kDescend);
  EXPECT_TRUE(st().failsafe);
  EXPECT_TRUE(st().failure_bits & kFailureVisionLost);
  // A flicker does not end the failsafe.
  vision_on_ = true;
  run(500 * kMs);
  vision_on_ = false;
  run(400 * kMs);
  vision_on_ = true;
  run(900 * kMs);
  EXPECT_EQ(st().nav_state, NavState::kDescend);
  EXPECT_FALSE(st().vision_lost);
  run(200 * kMs);
  EXPECT_EQ(st().nav_state, NavState::kPosctl);
  EXPECT_FALSE(st().failsafe);
}

TEST_F(StateMachineTest, VisionLossOverridesRcLossHold) {
  armBySwitch();
  takeOffAndClimb();
  rc_on_ = false;
  run(1 * kS);
  EXPECT_EQ(st().nav_state, NavState::kHold);
  vision_on_ = false;
  run(1 * kS);
  EXPECT_EQ(st().nav_state, NavState::kDescend);
}

TEST_F(StateMachineTest, EstimateInvalidOrDeadReckoningDescends) {
  armBySwitch();
  takeOffAndClimb();
  in_.dead_reckoning = true;
  run(20 * kMs);
  EXPECT_EQ(st().nav_state, NavState::kDescend);
  in_.dead_reckoning = false;
  run(1100 * kMs);
  EXPECT_EQ(st().nav_state, NavState::kPosctl);
  estimate_on_ = false;
  run(600 * kMs);
  EXPECT_TRUE(st().estimate_lost);
  EXPECT_EQ(st().nav_state, NavState::kDescend);
  EXPECT_TRUE(st().failure_bits & kFailureEstimate);
  EXPECT_FALSE(sm_.requestMode(NavState::kHold, "test").accepted);
}

TEST_F(StateMachineTest, ModeSequenceChangesWithEveryNavStateChange) {
  armBySwitch();
  const uint32_t s0 = st().mode_sequence;
  ASSERT_TRUE(sm_.requestMode(NavState::kHold, "test").accepted);
  EXPECT_EQ(st().mode_sequence, s0 + 1);
  ASSERT_TRUE(sm_.requestMode(NavState::kHold, "test").accepted);
  EXPECT_EQ(st().mode_sequence, s0 + 1);  // no change, same sequence
}

TEST(LandDetector, LandedAfterStillNearGroundAndAirborneOnClimb) {
  LandDetector ld;
  LandDetectorInput in;
  in.armed = true;
  in.estimate_ok = true;
  ld.reset(0);
  EXPECT_TRUE(ld.landed());
  in.now_us = 10 * kMs;
  in.vz_m_s = -0.5f;  // climbing
  EXPECT_FALSE(ld.update(in));
  in.vz_m_s = 0.f;
  in.altitude_m = 1.f;  // hovering high: never landed
  for (uint64_t t = 0; t < 3 * kS; t += 20 * kMs) {
    in.now_us = 20 * kMs + t;
    EXPECT_FALSE(ld.update(in));
  }
  // Touchdown on a raised surface during a commanded descent counts.
  in.descent_commanded = true;
  const uint64_t t0 = in.now_us;
  for (uint64_t t = 20 * kMs; t <= 1100 * kMs; t += 20 * kMs) {
    in.now_us = t0 + t;
    ld.update(in);
  }
  EXPECT_TRUE(ld.landed());
  // Missing estimate: the state is kept.
  in.estimate_ok = false;
  in.vz_m_s = -2.f;
  EXPECT_TRUE(ld.update(in));
  in.estimate_ok = true;
  in.vz_m_s = NAN;
  EXPECT_TRUE(ld.update(in));
  in.armed = false;
  EXPECT_TRUE(ld.update(in));
}

// A controller or allocator output that was flowing and stops, while armed: flight termination
// (disarm) within chain_timeout_s, the link named, FAILURE_ACTUATOR set, arming refused until the
// link is back. A link never seen is not watched (the other tests run without the chain).
TEST_F(StateMachineTest, SilentAllocatorTerminatesTheFlight) { silenceInFlight(false, false, true, "allocator"); }
TEST_F(StateMachineTest, SilentControllerTerminatesTheFlight) { silenceInFlight(false, true, true, "controller"); }
TEST_F(StateMachineTest, SilentEstimatorTerminatesTheFlight) { silenceInFlight(true, true, true, "estimator"); }

TEST_F(StateMachineTest, RotorFailuresAreReportedAndAllFailedTerminates) {
  armBySwitch();
  takeOffAndClimb();
  sm_.takeMessages();
  in_.failed_rotor_mask = 0x01;
  run(40 * kMs);
  EXPECT_TRUE(st().armed) << "one rotor: the allocator flies on";
  EXPECT_TRUE(st().failure_bits & kFailureActuator);
  EXPECT_TRUE(contains("rotor failure: mask 0x01"));
  in_.failed_rotor_mask = 0xff;
  run(40 * kMs);
  EXPECT_FALSE(st().armed);
  EXPECT_TRUE(contains("flight termination: all 8 rotors failed"));
}

// Without an estimate: thrust well under the learned hover thrust while the accelerometer reads
// one g and the body is still means the ground holds the vehicle; thrust under hover with the
// accelerometer under g (falling, or descending faster) is still airborne.
TEST(LandDetector, WithoutAnEstimateThrustAndImuDetectTheGround) {
  LandDetector ld;
  LandDetectorInput in;
  in.armed = true;
  in.estimate_ok = true;
  in.thrust_ok = in.inertial_ok = true;
  in.specific_force_m_s2 = 9.81f;
  ld.reset(0);
  in.now_us = 10 * kMs;
  in.vz_m_s = -0.5f;
  ASSERT_FALSE(ld.update(in));
  in.vz_m_s = 0.f;
  in.altitude_m = 1.5f;
  in.thrust_z = 0.67f;
  for (int i = 0; i < 200; ++i) {
    in.now_us += 20 * kMs;
    ld.update(in);
  }
  EXPECT_NEAR(ld.hoverThrust(), 0.67f, 1e-3f) << "learned in a still hover";
  in.estimate_ok = false;  // vision lost: the estimate drifts
  in.vxy_m_s = 0.9f;
  in.thrust_z = 0.50f;
  in.specific_force_m_s2 = 8.2f;  // under g: descending faster, not on the ground
  for (int i = 0; i < 100; ++i) {
    in.now_us += 20 * kMs;
    EXPECT_FALSE(ld.update(in));
  }
  in.specific_force_m_s2 = 9.85f;  // the ground carries what the rotors do not
  in.rate_rad_s = 1.f;             // but tumbling: not landed
  for (int i = 0; i < 100; ++i) {
    in.now_us += 20 * kMs;
    EXPECT_FALSE(ld.update(in));
  }
  in.rate_rad_s = 0.05f;
  for (int i = 0; i < 45; ++i) {
    in.now_us += 20 * kMs;
    EXPECT_FALSE(ld.update(in)) << "not before trigger_s";
  }
  for (int i = 0; i < 10; ++i) {
    in.now_us += 20 * kMs;
    ld.update(in);
  }
  EXPECT_TRUE(ld.landed());
  in.thrust_z = 0.9f;  // without an estimate, a take-off is never inferred
  in.now_us += 20 * kMs;
  EXPECT_TRUE(ld.update(in));
}

// ---- The arm on the wall (issue 13: the fault matrix's unsafe findings).

namespace {

class WallFailsafeTest : public StateMachineTest {
 protected:
  // Hovering in hold with the probe pushing on a wall to the north (approach axis +x).
  void SetUp() override {
    StateMachineTest::SetUp();
    arm_on_ = ft_on_ = ndt_on_ = true;
    in_.approach_axis_valid = true;
    in_.approach_axis[0] = 1.f;
    in_.approach_axis[1] = in_.approach_axis[2] = 0.f;
    armBySwitch();
    takeOffAndClimb();
    ASSERT_TRUE(sm_.requestMode(NavState::kHold, "test").accepted);
    pushing(true);
    run(100 * kMs);
    sm_.takeMessages();
    ASSERT_FALSE(st().failsafe);
    ASSERT_TRUE(st().probe_on_wall);
  }
  void pushing(bool on) {
    in_.arm_contact = on;
    in_.arm_contact_force_n = on ? 3.5f : 0.f;
  }
  // The force below probe_free_force_n this long and the probe counts as off the wall, plus a step.
  static uint64_t releaseTime() { return static_cast<uint64_t>(Config{}.probe_free_time_s * 1e6f) + 40 * kMs; }
  // Distance and speed of a back-off (defaults): its duration plus the gate's margin.
  static uint64_t backoffTime() {
    const Config c;
    return static_cast<uint64_t>((c.backoff_m / c.backoff_speed_m_s + 0.5f) * 1e6f);
  }
};

}  // namespace

TEST_F(WallFailsafeTest, VisionLossWaitsForTheRetractThenBacksOffThenDescends) {
  vision_on_ = false;
  run(400 * kMs);
  // Without the gate this is a descend that drags the probe down the wall.
  EXPECT_TRUE(st().failsafe);
  EXPECT_EQ(st().failsafe_cause, FailsafeCause::kVision);
  EXPECT_EQ(st().nav_state, NavState::kHold) << toString(st().nav_state);
  EXPECT_TRUE(contains("holding up to"));
  EXPECT_EQ(st().backoff_sequence, 0u);
  pushing(false);  // ndt_mission aborted (vision_loss) and the arm retracted
  run(releaseTime());
  EXPECT_EQ(st().backoff_sequence, 1u);
  EXPECT_NEAR(st().backoff_offset[0], -Config{}.backoff_m, 1e-6);  // against the approach axis
  EXPECT_NEAR(st().backoff_offset[1], 0.f, 1e-6);
  EXPECT_EQ(st().nav_state, NavState::kHold);
  run(backoffTime() - 100 * kMs);
  EXPECT_EQ(st().nav_state, NavState::kHold) << "descending before the back-off is done";
  run(200 * kMs);
  EXPECT_EQ(st().nav_state, NavState::kDescend);
  EXPECT_EQ(st().failsafe_cause, FailsafeCause::kVision);
}

// A force ramping down to zero is still a probe on the wall for its last tenths of a newton: the
// descent waits until it has stayed below probe_free_force_n for probe_free_time_s (a descent at
// 0.12 N dragged the probe down the wall in the fault matrix).
TEST_F(WallFailsafeTest, TheProbeIsOffTheWallOnlyOnceItsForceStayedLowForTheReleaseTime) {
  in_.xy_valid = false;  // no back-off: the gate opens straight to the descent
  vision_on_ = false;
  run(400 * kMs);
  ASSERT_EQ(st().nav_state, NavState::kAltitude) << toString(st().nav_state);
  in_.arm_contact = false;
  in_.arm_contact_force_n = 0.15f;  // below the threshold, still ramping down
  run(static_cast<uint64_t>(Config{}.probe_free_time_s * 1e6f) - 60 * kMs);
  EXPECT_TRUE(st().probe_on_wall);
  EXPECT_EQ(st().nav_state, NavState::kAltitude) << "descending while the force is still ramping down";
  in_.arm_contact_force_n = 0.25f;  // a bounce above the threshold restarts the wait
  run(20 * kMs);
  in_.arm_contact_force_n = 0.f;
  run(static_cast<uint64_t>(Config{}.probe_free_time_s * 1e6f) - 60 * kMs);
  EXPECT_EQ(st().nav_state, NavState::kAltitude);
  run(100 * kMs);
  EXPECT_FALSE(st().probe_on_wall);
  EXPECT_EQ(st().nav_state, NavState::kDescend) << toString(st().nav_state);
}

TEST_F(WallFailsafeTest, VisionLossDescendsAnywayWhenTheRetractNeverCompletes) {
  vision_on_ = false;
  const Config c;
  run(static_cast<uint64_t>(c.vision_loss_timeout_s * 1e6f) + 20 * kMs);  // lost: the wait starts
  EXPECT_TRUE(st().failsafe);
  run(static_cast<uint64_t>(c.arm_retract_wait_s * 1e6f) - 100 * kMs);
  EXPECT_EQ(st().nav_state, NavState::kHold);
  run(200 * kMs);
  EXPECT_EQ(st().nav_state, NavState::kDescend) << "the wait is bounded (COM_ARM_RETR_T)";
  EXPECT_TRUE(contains("descending anyway"));
  EXPECT_EQ(st().backoff_sequence, 0u);
}

TEST_F(WallFailsafeTest, WithoutAPositionEstimateTheWaitIsLevelAtConstantHeight) {
  vision_on_ = false;
  in_.xy_valid = false;  // the estimator stopped dead reckoning
  run(200 * kMs);
  EXPECT_EQ(st().nav_state, NavState::kAltitude) << toString(st().nav_state);
  pushing(false);
  run(releaseTime());
  EXPECT_EQ(st().nav_state, NavState::kDescend) << "no back-off without a position";
  EXPECT_EQ(st().backoff_sequence, 0u);
}

TEST_F(WallFailsafeTest, VisionLossOffTheWallDescendsAtOnce) {
  pushing(false);
  run(100 * kMs);
  vision_on_ = false;
  run(400 * kMs);
  EXPECT_EQ(st().nav_state, NavState::kDescend);
  EXPECT_EQ(st().backoff_sequence, 0u);
}

TEST_F(WallFailsafeTest, SilentArmControllerInContactBacksOffAndHoldsUntilThePilotLands) {
  arm_on_ = false;
  run(250 * kMs);
  EXPECT_FALSE(st().failsafe) << "not before COM_ARM_STALE_T";
  run(100 * kMs);
  EXPECT_TRUE(st().failsafe);
  EXPECT_EQ(st().failsafe_cause, FailsafeCause::kArmChain);
  EXPECT_TRUE(st().arm_chain_lost);
  EXPECT_NE(st().failure_bits & kFailureArmChain, 0u);
  EXPECT_EQ(st().nav_state, NavState::kHold);
  EXPECT_EQ(st().backoff_sequence, 1u);
  EXPECT_NEAR(st().backoff_offset[0], -Config{}.backoff_m, 1e-6);
  EXPECT_TRUE(contains("arm_status (arm_controller) silent"));
  ASSERT_TRUE(sm_.requestMode(NavState::kPosctl, "test").accepted);
  run(40 * kMs);
  EXPECT_EQ(st().nav_state, NavState::kHold) << "the pilot cannot fly back into the wall";
  ASSERT_TRUE(sm_.requestMode(NavState::kLand, "test").accepted);
  run(40 * kMs);
  EXPECT_EQ(st().nav_state, NavState::kLand) << "the pilot's landing wins";
}

TEST_F(WallFailsafeTest, SilentFtSensorInContactBacksOff) {
  ft_on_ = false;
  run(400 * kMs);
  EXPECT_EQ(st().failsafe_cause, FailsafeCause::kArmChain);
  EXPECT_EQ(st().backoff_sequence, 1u);
  EXPECT_TRUE(contains("F/T wrench (ft_sensor) silent"));
  ft_on_ = true;  // back, and the probe off the wall
  pushing(false);
  run(100 * kMs);
  EXPECT_FALSE(st().arm_chain_lost);
  EXPECT_FALSE(st().failsafe);
  EXPECT_EQ(st().nav_state, NavState::kHold);
}

TEST_F(WallFailsafeTest, SilentArmOffTheWallIsNoFailsafe) {
  pushing(false);
  run(100 * kMs);
  arm_on_ = false;
  run(1 * kS);
  EXPECT_FALSE(st().failsafe);
  EXPECT_FALSE(st().arm_chain_lost);
}

TEST_F(StateMachineTest, UnknownApproachAxisHoldsWithoutMoving) {
  armBySwitch();
  takeOffAndClimb();
  arm_on_ = ft_on_ = true;
  in_.arm_contact = true;
  in_.arm_contact_force_n = 3.5f;
  in_.approach_axis_valid = true;
  in_.approach_axis[2] = 1.f;  // straight down: no horizontal direction away from a wall
  run(100 * kMs);
  sm_.takeMessages();
  arm_on_ = false;
  run(400 * kMs);
  EXPECT_EQ(st().failsafe_cause, FailsafeCause::kArmChain);
  EXPECT_EQ(st().nav_state, NavState::kHold);
  EXPECT_EQ(st().backoff_sequence, 0u);
  EXPECT_TRUE(contains("approach axis unknown"));
}

TEST_F(WallFailsafeTest, OverForceAbortBacksOffThenClears) {
  in_.ndt_phase = kNdtPhaseAbort;
  in_.ndt_last_reason = kNdtReasonForceLimit;
  run(40 * kMs);
  EXPECT_TRUE(st().failsafe);
  EXPECT_EQ(st().failsafe_cause, FailsafeCause::kWallForce);
  EXPECT_EQ(st().backoff_sequence, 1u);
  pushing(false);
  run(backoffTime() + 600 * kMs);
  EXPECT_FALSE(st().failsafe) << "the back-off is over and the probe off the wall";
  EXPECT_EQ(st().nav_state, NavState::kHold);
  EXPECT_EQ(st().backoff_sequence, 1u) << "one back-off per abort";
}

TEST_F(WallFailsafeTest, OtherAbortsDoNotBackOff) {
  in_.ndt_phase = kNdtPhaseAbort;
  in_.ndt_last_reason = 1;  // contact_lost
  run(100 * kMs);
  EXPECT_FALSE(st().failsafe);
  EXPECT_EQ(st().backoff_sequence, 0u);
}

// ---- Battery (COM_LOW_BAT_ACT, COM_BAT_*_THR).

TEST(BatteryLevel, ThresholdsAndDriverWarning) {
  EXPECT_EQ(batteryLevel(0.5f, 0, 0.15f, 0.07f, 0.03f), BatteryLevel::kNone);
  EXPECT_EQ(batteryLevel(0.10f, 0, 0.15f, 0.07f, 0.03f), BatteryLevel::kLow);
  EXPECT_EQ(batteryLevel(0.05f, 0, 0.15f, 0.07f, 0.03f), BatteryLevel::kCritical);
  EXPECT_EQ(batteryLevel(0.02f, 0, 0.15f, 0.07f, 0.03f), BatteryLevel::kEmergency);
  EXPECT_EQ(batteryLevel(NAN, 2, 0.15f, 0.07f, 0.03f), BatteryLevel::kCritical) << "the driver's word counts";
  EXPECT_EQ(batteryLevel(0.5f, 7, 0.15f, 0.07f, 0.03f), BatteryLevel::kEmergency) << "clamped";
}

TEST_F(StateMachineTest, BatteryLowWarnsCriticalLandsEmergencyLandsAtOnce) {
  battery_on_ = true;
  in_.battery_remaining = 0.8f;
  armBySwitch();
  takeOffAndClimb();
  sm_.takeMessages();
  in_.battery_remaining = 0.10f;
  run(100 * kMs);
  EXPECT_FALSE(st().failsafe) << "low: ndt_mission refuses cycles, the flight goes on";
  EXPECT_EQ(st().battery, BatteryLevel::kLow);
  EXPECT_TRUE(contains("battery low"));
  in_.battery_remaining = 0.05f;
  run(100 * kMs);
  EXPECT_TRUE(st().failsafe);
  EXPECT_EQ(st().failsafe_cause, FailsafeCause::kBatteryCritical);
  EXPECT_EQ(st().nav_state, NavState::kLand);
  EXPECT_NE(st().failure_bits & kFailureBattery, 0u);
  in_.battery_remaining = 0.5f;  // the voltage recovers under less load: still critical
  run(100 * kMs);
  EXPECT_EQ(st().battery, BatteryLevel::kCritical);
  in_.battery_remaining = 0.01f;
  run(100 * kMs);
  EXPECT_EQ(st().failsafe_cause, FailsafeCause::kBatteryEmergency);
  EXPECT_EQ(st().nav_state, NavState::kLand);
}

TEST_F(WallFailsafeTest, BatteryCriticalRetractsTheArmBeforeLandingEmergencyDoesNot) {
  battery_on_ = true;
  in_.battery_remaining = 0.05f;
  run(100 * kMs);
  EXPECT_EQ(st().failsafe_cause, FailsafeCause::kBatteryCritical);
  EXPECT_EQ(st().nav_state, NavState::kHold) << "the probe is still on the wall";
  pushing(false);
  run(releaseTime());
  EXPECT_EQ(st().backoff_sequence, 1u);
  run(backoffTime() + 100 * kMs);
  EXPECT_EQ(st().nav_state, NavState::kLand);
  pushing(true);  // (a second contact, as if) and then the emergency level: no waiting
  in_.battery_remaining = 0.01f;
  run(40 * kMs);
  EXPECT_EQ(st().failsafe_cause, FailsafeCause::kBatteryEmergency);
  EXPECT_EQ(st().nav_state, NavState::kLand);
}

TEST_F(StateMachineTest, BatteryActionZeroOnlyWarnsAndCriticalBlocksArming) {
  Config c;
  c.low_bat_action = 0;
  sm_.setConfig(c);
  battery_on_ = true;
  in_.battery_remaining = 0.8f;
  armBySwitch();
  takeOffAndClimb();
  in_.battery_remaining = 0.01f;
  run(100 * kMs);
  EXPECT_FALSE(st().failsafe);
  EXPECT_EQ(st().battery, BatteryLevel::kEmergency);
  StateMachine ground(c);
  sm_ = ground;
  run(100 * kMs);
  const Result r = sm_.requestArm(true, false, "test");
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("battery critical"), std::string::npos) << r.reason;
}

TEST_F(WallFailsafeTest, CriticalBatteryLandingStaysALandingOnTheGround) {
  battery_on_ = true;
  in_.battery_remaining = 0.05f;
  pushing(false);
  run(releaseTime() + 60 * kMs);
  run(backoffTime() + 100 * kMs);
  ASSERT_EQ(st().nav_state, NavState::kLand);
  in_.vz = 0.5f;
  int landed_armed = 0;
  for (int i = 0; i < 400 && st().armed; ++i) {
    in_.z = std::min(in_.z + 0.01f, 0.f);
    if (in_.z >= 0.f) in_.vz = 0.f;
    run(20 * kMs);
    if (st().armed && st().landed) {
      ++landed_armed;
      EXPECT_EQ(st().nav_state, NavState::kLand) << "not a hold on the ground";
    }
  }
  EXPECT_GT(landed_armed, 0);
  EXPECT_FALSE(st().armed) << "auto-disarm after the failsafe landing";
}

TEST_F(WallFailsafeTest, OverForceAbortInOffboardIsTheCompanionsToHandle) {
  offboard_on_ = true;
  run(40 * kMs);
  ASSERT_TRUE(sm_.requestMode(NavState::kOffboard, "test").accepted);
  in_.ndt_phase = kNdtPhaseAbort;
  in_.ndt_last_reason = kNdtReasonForceLimit;
  run(100 * kMs);
  EXPECT_FALSE(st().failsafe);
  EXPECT_EQ(st().nav_state, NavState::kOffboard);
  EXPECT_EQ(st().backoff_sequence, 0u);
}

// A tilt servo fails with the probe on the wall: the NDT cycle is asked to abort once, the
// vehicle holds until the probe is off, backs off, then lands; the cause is on vehicle_status,
// the failure latches in flight and blocks arming on the ground.
TEST_F(WallFailsafeTest, ServoFailureAbortsTheCycleBacksOffThenLands) {
  const uint32_t aborts = st().ndt_abort_sequence;
  in_.failed_servo_mask = 1u << 1;
  run(40 * kMs);
  EXPECT_TRUE(st().failsafe);
  EXPECT_EQ(st().failsafe_cause, FailsafeCause::kServo);
  EXPECT_EQ(st().ndt_abort_sequence, aborts + 1) << "the NDT cycle is asked to abort";
  EXPECT_NE(st().failure_bits & kFailureActuator, 0);
  EXPECT_EQ(st().nav_state, NavState::kHold) << "the probe is still on the wall";
  EXPECT_TRUE(contains("tilt servo failure"));
  in_.failed_servo_mask = 0;  // a publisher that forgot the bit: still failed in flight
  run(200 * kMs);
  EXPECT_EQ(st().failed_servos, 1u << 1);
  EXPECT_EQ(st().ndt_abort_sequence, aborts + 1) << "once per failure";
  pushing(false);  // the cycle aborted and the arm retracted
  run(releaseTime());
  EXPECT_EQ(st().backoff_sequence, 1u);
  EXPECT_EQ(st().nav_state, NavState::kHold);
  run(backoffTime() + 100 * kMs);
  EXPECT_EQ(st().nav_state, NavState::kLand);
  EXPECT_EQ(st().failsafe_cause, FailsafeCause::kServo);
  // On the ground, disarmed, the allocator still reports it: no arming.
  ASSERT_TRUE(sm_.requestArm(false, true, "test").accepted);
  in_.failed_servo_mask = 1u << 1;
  run(100 * kMs);
  EXPECT_FALSE(sm_.requestArm(true, false, "test").accepted);
  EXPECT_NE(st().checks_failed & kCheckChain, 0u);
}

TEST_F(StateMachineTest, ServoFailureInFlightOffTheWallLandsAtOnce) {
  armBySwitch();
  takeOffAndClimb();
  in_.failed_servo_mask = 1u << 3;
  run(100 * kMs);
  EXPECT_EQ(st().failsafe_cause, FailsafeCause::kServo);
  EXPECT_EQ(st().nav_state, NavState::kLand);
  EXPECT_EQ(st().backoff_sequence, 0u) << "nothing on the wall, nothing to back off from";
}
