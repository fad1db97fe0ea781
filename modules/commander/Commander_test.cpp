// Functional tests: commander, flight_mode_manager and rc_sim on the real bus in lockstep,
// against a fake estimate: a point-mass "vehicle" that tracks trajectory_setpoint perfectly
// (rate-limited), so the modes' setpoints can be checked end to end.
#include "Commander.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "flight_mode_manager/FlightModeManager.hpp"
#include "rc_sim/RcSim.hpp"
#include "support/FunctionalTest.hpp"
#include "ulog/log.hpp"
#include "uorb/topics/trajectory_setpoint.hpp"

using namespace omnindt;
using namespace time_literals;

namespace {

constexpr hrt_abstime kStep = 20_ms;

class CommanderTest : public test::FunctionalTest {
 protected:
  void SetUp() override {
    FunctionalTest::SetUp();
    ulog::log_set_echo(false);
    commander_ = std::make_unique<Commander>();
    commander_->start();
    fmm_ = std::make_unique<FlightModeManager>();
    fmm_->start();
  }
  void TearDown() override {
    rc_.reset();
    fmm_.reset();
    commander_.reset();
    ulog::log_set_echo(true);
    FunctionalTest::TearDown();
  }
  void startRc(const std::string &scenario_text = "") {
    rc_ = std::make_unique<RcSim>();
    if (!scenario_text.empty()) {
      const Status playing = rc_->playText(scenario_text, "test");
      ASSERT_TRUE(playing) << playing.error();
    }
    rc_->start();
  }
  void playFile(const std::string &path) {
    rc_ = std::make_unique<RcSim>();
    const Status playing = rc_->play(path);
    ASSERT_TRUE(playing) << playing.error();
    rc_->start();
  }
  // One 20 ms step: publish the estimate (and vision at ~30 Hz), run, follow the new setpoint.
  void step() {
    vehicle_local_position_s lp{};
    lp.timestamp = lp.timestamp_sample = hrt_absolute_time();
    lp.xy_valid = lp.z_valid = lp.v_xy_valid = lp.v_z_valid = estimate_valid_;
    lp.x = pos_[0];
    lp.y = pos_[1];
    lp.z = pos_[2];
    lp.vx = vel_[0];
    lp.vy = vel_[1];
    lp.vz = vel_[2];
    lp.heading = 0.f;
    if (estimate_on_) lpos_pub_.publish(lp);
    if (vision_on_ && (step_count_ % 3) != 2) {  // 2 of 3 steps: 33 Hz
      vehicle_odometry_s odo{};
      odo.timestamp = odo.timestamp_sample = hrt_absolute_time();
      vision_pub_.publish(odo);
    }
    ++step_count_;
    advance(kStep);
    trajectory_setpoint_s sp;
    while (sp_sub_.update(&sp)) {
      last_sp_ = sp;
      ++setpoints_;
      have_sp_ = true;
    }
    vehicle_status_s st;
    while (status_sub_.update(&st)) {
      status_ = st;
      ++status_count_;
    }
    vehicle_control_mode_s cm;
    while (mode_sub_.update(&cm)) mode_ = cm;
    follow();
  }
  void run(double seconds) {
    const int n = static_cast<int>(std::lround(seconds / 0.02));
    for (int i = 0; i < n; ++i) step();
  }
  template <typename Pred>
  bool runUntil(Pred pred, double timeout_s) {
    for (int i = 0; i < static_cast<int>(timeout_s / 0.02); ++i) {
      step();
      if (pred()) return true;
    }
    return false;
  }
  // The fake vehicle: goes to the position setpoint at up to 3 m/s, else flies the velocity;
  // disarmed it stays put; the ground is z = 0.
  void follow() {
    const bool flying = mode_.flag_armed && have_sp_ && armed();
    for (int i = 0; i < 3; ++i) {
      float v = 0.f;
      if (flying) {
        if (std::isfinite(last_sp_.position[i])) {
          v = std::clamp((last_sp_.position[i] - pos_[i]) / 0.02f, -3.f, 3.f);
        } else if (std::isfinite(last_sp_.velocity[i])) {
          v = last_sp_.velocity[i];
        }
      }
      vel_[i] = v;
      pos_[i] += v * 0.02f;
    }
    if (pos_[2] > 0.f) {
      pos_[2] = 0.f;
      vel_[2] = 0.f;
    }
  }
  void sendCommand(uint32_t command, float p1 = 0.f, float p7 = NAN) {
    vehicle_command_s c{};
    c.timestamp = hrt_absolute_time();
    c.command = command;
    c.param1 = p1;
    c.param7 = p7;
    command_pub_.publish(c);
  }
  bool armed() const { return status_.arming_state == vehicle_status_s::ARMING_STATE_ARMED; }
  bool messageContains(const std::string &needle) const {
    for (const auto &m : commander_->recentMessages()) {
      if (m.find(needle) != std::string::npos) return true;
    }
    return false;
  }

  std::unique_ptr<Commander> commander_;
  std::unique_ptr<FlightModeManager> fmm_;
  std::unique_ptr<RcSim> rc_;
  uORB::Publication<vehicle_local_position_s> lpos_pub_{ORB_ID(vehicle_local_position)};
  uORB::Publication<vehicle_odometry_s> vision_pub_{ORB_ID(vehicle_visual_odometry)};
  uORB::Publication<vehicle_command_s> command_pub_{ORB_ID(vehicle_command)};
  uORB::Subscription sp_sub_{ORB_ID(trajectory_setpoint)};
  uORB::Subscription status_sub_{ORB_ID(vehicle_status)};
  uORB::Subscription mode_sub_{ORB_ID(vehicle_control_mode)};
  float pos_[3]{1.f, 2.f, 0.f}, vel_[3]{0, 0, 0};
  bool estimate_on_{true}, estimate_valid_{true}, vision_on_{true};
  uint64_t step_count_{0};
  trajectory_setpoint_s last_sp_{};
  bool have_sp_{false};
  int setpoints_{0};
  vehicle_status_s status_{};
  int status_count_{0};
  vehicle_control_mode_s mode_{};
};

}  // namespace

TEST_F(CommanderTest, ArmViaRcSwitchPublishesArmedStatusAtTenHertz) {
  startRc("t=1.5 arm\n");
  run(1.4);
  EXPECT_FALSE(armed());
  EXPECT_EQ(status_.arming_checks_failed, 0u);  // vision latch passed after 1 s
  const int before = status_count_;
  run(1.0);
  EXPECT_GE(status_count_ - before, 10);  // >= 10 Hz, plus the changes
  EXPECT_TRUE(armed());
  EXPECT_TRUE(mode_.flag_armed);
  EXPECT_TRUE(mode_.flag_control_manual_enabled);  // position mode from the idle switch
  EXPECT_EQ(status_.nav_state, vehicle_status_s::NAVIGATION_STATE_POSCTL);
  EXPECT_TRUE(status_.landed);
  EXPECT_TRUE(messageContains("armed (RC switch)"));
  EXPECT_TRUE(have_sp_);  // armed: setpoints flow
  EXPECT_NEAR(last_sp_.position[2], 0.f, 1e-6f);
}

TEST_F(CommanderTest, ArmingRefusedWithReasonWhenTheEstimateIsInvalid) {
  estimate_valid_ = false;
  startRc("t=1.5 arm\n");
  run(2.0);
  EXPECT_FALSE(armed());
  EXPECT_TRUE(status_.arming_checks_failed & commander::kCheckPositionXy);
  EXPECT_FALSE(status_.pre_flight_checks_pass);
  EXPECT_TRUE(messageContains("arming refused (RC switch): horizontal position invalid"));
  EXPECT_FALSE(have_sp_);  // disarmed: nothing for the controller
}

TEST_F(CommanderTest, TakeoffToOnePointFiveMetresPublishesTheExpectedSetpoints) {
  startRc();
  run(1.2);
  sendCommand(vehicle_command_s::VEHICLE_CMD_COMPONENT_ARM_DISARM, 1.f);
  run(0.1);
  ASSERT_TRUE(armed());
  sendCommand(vehicle_command_s::VEHICLE_CMD_NAV_TAKEOFF, 0.f, 1.5f);
  ASSERT_TRUE(runUntil([&] { return status_.nav_state == vehicle_status_s::NAVIGATION_STATE_AUTO_TAKEOFF; }, 0.2));
  float last_z = last_sp_.position[2];
  EXPECT_GE(last_z, -0.03f);  // starts from the ground
  int climbing = 0;
  while (status_.nav_state == vehicle_status_s::NAVIGATION_STATE_AUTO_TAKEOFF && climbing < 500) {
    step();
    ASSERT_NEAR(last_sp_.position[0], 1.f, 1e-5f);
    ASSERT_NEAR(last_sp_.position[1], 2.f, 1e-5f);
    ASSERT_LE(last_sp_.position[2], last_z + 1e-6f);               // only up
    ASSERT_GE(last_z - last_sp_.position[2], -1e-6f);
    ASSERT_LE(last_z - last_sp_.position[2], 0.7f * 0.02f + 1e-4f);  // at FMM_TKO_SPD
    ASSERT_GE(last_sp_.position[2], -1.5f - 1e-6f);                 // never past the target
    last_z = last_sp_.position[2];
    ++climbing;
  }
  // Not faster than FMM_TKO_SPD allows, not slower than its jerk-limited climb (ramps of
  // 2 sqrt(0.7 / FMM_JERK_AUTO) s); done 0.1 m short of the target.
  EXPECT_GT(climbing * 0.02, 1.4 / 0.7);
  EXPECT_LT(climbing * 0.02, 1.5 / 0.7 + 2.0 * std::sqrt(0.7 / 4.0));
  EXPECT_EQ(status_.nav_state, vehicle_status_s::NAVIGATION_STATE_AUTO_LOITER);  // takeoff done: hold
  EXPECT_FALSE(status_.landed);
  EXPECT_GT(status_.takeoff_time, 0u);
  run(1.0);
  EXPECT_NEAR(last_sp_.position[2], -1.5f, 0.1f);
  EXPECT_NEAR(pos_[2], -1.5f, 0.1f);
  EXPECT_FLOAT_EQ(last_sp_.velocity[2], 0.f);
}

TEST_F(CommanderTest, RcDropoutScenarioHoldsThenLands) {
  playFile("ROMFS/scenarios/rc_dropout.scenario");
  ASSERT_TRUE(runUntil([&] { return status_.nav_state == vehicle_status_s::NAVIGATION_STATE_POSCTL && !status_.landed; }, 7.0));
  run(1.0);
  EXPECT_GT(pos_[0], 1.1f);  // drifting forward on the stick
  // rc_loss at t = 8 s: hold once COM_RC_LOSS_T has passed.
  ASSERT_TRUE(runUntil([&] { return status_.rc_signal_lost; }, 2.0));
  const hrt_abstime lost_at = hrt_absolute_time();
  EXPECT_NEAR(static_cast<double>(lost_at) * 1e-6, 8.5, 0.1);
  EXPECT_TRUE(status_.failsafe);
  EXPECT_EQ(status_.nav_state, vehicle_status_s::NAVIGATION_STATE_AUTO_LOITER);
  EXPECT_EQ(status_.nav_state_user_intention, vehicle_status_s::NAVIGATION_STATE_POSCTL);
  EXPECT_FALSE(rc_->state().transmitting);
  const uint32_t frames = rc_->published();
  run(1.0);  // braking to the stopping point
  const float hold_x = last_sp_.position[0];
  run(1.0);
  EXPECT_FLOAT_EQ(last_sp_.position[0], hold_x);  // holding, not drifting
  EXPECT_FLOAT_EQ(last_sp_.velocity[0], 0.f);
  EXPECT_EQ(rc_->published(), frames);  // a lost link sends nothing
  // Land after COM_RCL_LAND_T (5 s).
  ASSERT_TRUE(runUntil([&] { return status_.nav_state == vehicle_status_s::NAVIGATION_STATE_AUTO_LAND; }, 5.0));
  EXPECT_NEAR(static_cast<double>(hrt_absolute_time() - lost_at) * 1e-6, 5.0, 0.1);
  EXPECT_GT(last_sp_.velocity[2], 0.f);  // the descent starts jerk-limited ...
  EXPECT_TRUE(std::isnan(last_sp_.position[2]));
  run(1.0);
  EXPECT_FLOAT_EQ(last_sp_.velocity[2], 0.5f);  // ... at FMM_LAND_SPD
  // Touchdown, detection, auto-disarm.
  ASSERT_TRUE(runUntil([&] { return !armed(); }, 10.0));
  EXPECT_NEAR(pos_[2], 0.f, 1e-6f);
  EXPECT_TRUE(messageContains("auto-disarm after landing"));
}

TEST_F(CommanderTest, ShortRcGlitchReturnsToPositionMode) {
  playFile("rc_glitch.scenario");  // found under ROMFS/scenarios
  ASSERT_TRUE(runUntil([&] { return status_.nav_state == vehicle_status_s::NAVIGATION_STATE_POSCTL && !status_.landed; }, 7.0));
  ASSERT_TRUE(runUntil([&] { return status_.rc_signal_lost; }, 3.0));
  EXPECT_EQ(status_.nav_state, vehicle_status_s::NAVIGATION_STATE_AUTO_LOITER);
  ASSERT_TRUE(runUntil([&] { return !status_.rc_signal_lost; }, 2.0));
  EXPECT_NEAR(static_cast<double>(hrt_absolute_time()) * 1e-6, 10.0, 0.1);
  EXPECT_EQ(status_.nav_state, vehicle_status_s::NAVIGATION_STATE_POSCTL);
  EXPECT_FALSE(status_.failsafe);
}

TEST_F(CommanderTest, NanSticksAreIgnoredWithoutASetpointJump) {
  // The test is the RC here, so that it can send garbage.
  uORB::Publication<manual_control_setpoint_s> manual_pub{ORB_ID(manual_control_setpoint)};
  manual_control_setpoint_s m{};
  m.valid = true;
  m.aux2 = -1.f;
  m.aux3 = -1.f;
  m.arm_switch = 1;
  auto rcStep = [&](int n) {
    for (int i = 0; i < n; ++i) {
      m.timestamp = hrt_absolute_time();
      manual_pub.publish(m);
      step();
    }
  };
  rcStep(60);
  m.arm_switch = 2;
  rcStep(5);
  ASSERT_TRUE(armed());
  m.throttle = 1.f;  // climb in position mode
  rcStep(75);
  m.throttle = 0.f;
  m.pitch = 0.55f;  // 1 m/s forward
  rcStep(50);
  ASSERT_FALSE(status_.landed);
  const trajectory_setpoint_s before = last_sp_;
  m.pitch = NAN;
  m.roll = INFINITY;
  for (int i = 0; i < 10; ++i) {  // 200 ms of garbage: below COM_RC_LOSS_T
    trajectory_setpoint_s prev = last_sp_;
    rcStep(1);
    for (int k = 0; k < 3; ++k) {
      ASSERT_TRUE(std::isfinite(last_sp_.position[k]));
      ASSERT_TRUE(std::isfinite(last_sp_.velocity[k]));
      EXPECT_LE(std::fabs(last_sp_.position[k] - prev.position[k]), 1.f * 0.02f + 1e-4f);  // no jump
    }
    EXPECT_LT(last_sp_.velocity[0], prev.velocity[0]);  // garbage sticks are centred sticks: braking
  }
  EXPECT_GT(last_sp_.position[0], before.position[0]);
  EXPECT_LT(last_sp_.position[0], before.position[0] + 1.f * 0.2f);
  EXPECT_EQ(status_.nav_state, vehicle_status_s::NAVIGATION_STATE_POSCTL);
  EXPECT_FALSE(status_.failsafe);
  // Garbage for longer than COM_RC_LOSS_T is an RC loss.
  rcStep(30);
  EXPECT_TRUE(status_.rc_signal_lost);
  EXPECT_EQ(status_.nav_state, vehicle_status_s::NAVIGATION_STATE_AUTO_LOITER);
}

TEST_F(CommanderTest, VisionLossDescendsWithAVelocityOnlySetpointAndRecovers) {
  startRc("t=0.5 mode hold\nt=1.5 arm\nt=2 takeoff 1.5\n");
  ASSERT_TRUE(runUntil([&] { return status_.nav_state == vehicle_status_s::NAVIGATION_STATE_AUTO_LOITER && !status_.landed; }, 8.0));
  vision_on_ = false;
  ASSERT_TRUE(runUntil([&] { return status_.nav_state == vehicle_status_s::NAVIGATION_STATE_DESCEND; }, 0.5));
  EXPECT_TRUE(status_.vision_lost);
  EXPECT_TRUE(status_.failsafe);
  step();
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(std::isnan(last_sp_.position[i]));
  EXPECT_FLOAT_EQ(last_sp_.velocity[2], 0.3f);
  EXPECT_FLOAT_EQ(last_sp_.acceleration[0], 0.f);
  EXPECT_FALSE(mode_.flag_control_position_enabled);
  EXPECT_TRUE(mode_.flag_control_climb_rate_enabled);
  const float z0 = pos_[2];
  run(1.0);
  EXPECT_NEAR(pos_[2] - z0, 0.3f, 0.02f);  // sinking slowly
  vision_on_ = true;
  ASSERT_TRUE(runUntil([&] { return status_.nav_state == vehicle_status_s::NAVIGATION_STATE_AUTO_LOITER; }, 1.5));
  EXPECT_FALSE(status_.failsafe);
  step();
  EXPECT_TRUE(std::isfinite(last_sp_.position[2]));  // holding a position again
}

TEST_F(CommanderTest, KillSwitchStopsTheMotorsAtOnce) {
  playFile("ROMFS/scenarios/kill_switch.scenario");
  ASSERT_TRUE(runUntil([&] { return !status_.landed && armed(); }, 4.0));
  ASSERT_TRUE(runUntil([&] { return !mode_.flag_armed; }, 4.0));
  EXPECT_NEAR(static_cast<double>(hrt_absolute_time()) * 1e-6, 6.0, 0.05);
  EXPECT_TRUE(mode_.flag_control_termination_enabled);
  EXPECT_FALSE(armed());
  EXPECT_TRUE(status_.arming_checks_failed & commander::kCheckKillSwitch);
  const int n = setpoints_;
  run(0.5);
  EXPECT_EQ(setpoints_, n);  // no more setpoints
  run(2.0);
  EXPECT_FALSE(mode_.flag_control_termination_enabled);  // released at t = 8 s
}

TEST_F(CommanderTest, NdtCommandsAreLeftToTheNdtMission) {
  step();
  sendCommand(vehicle_command_s::VEHICLE_CMD_DO_NDT, 1.f);
  sendCommand(12345u, 1.f);  // a truly unknown command is still reported
  for (int i = 0; i < 5; ++i) step();
  EXPECT_FALSE(messageContains("31010"));
  EXPECT_TRUE(messageContains("12345 unsupported"));
}

TEST_F(CommanderTest, ShellCommandsPublishVehicleCommands) {
  startRc();
  run(1.2);
  std::ostringstream out;
  platform::Shell shell(out);
  EXPECT_EQ(commander_->custom_command(shell, {"commander", "arm"}), 0);
  run(0.1);
  EXPECT_TRUE(armed());
  EXPECT_EQ(commander_->custom_command(shell, {"commander", "takeoff", "2"}), 0);
  run(0.1);
  EXPECT_EQ(status_.nav_state, vehicle_status_s::NAVIGATION_STATE_AUTO_TAKEOFF);
  run(4.0);
  EXPECT_NEAR(pos_[2], -2.f, 0.05f);
  EXPECT_EQ(commander_->custom_command(shell, {"commander", "mode", "offboard"}), 0);
  run(0.1);
  EXPECT_TRUE(messageContains("offboard refused (command): no recent offboard setpoint"));
  EXPECT_EQ(commander_->custom_command(shell, {"commander", "disarm"}), 0);
  run(0.1);
  EXPECT_TRUE(armed());
  EXPECT_TRUE(messageContains("disarm refused (command): not landed"));
  EXPECT_EQ(commander_->custom_command(shell, {"commander", "land"}), 0);
  run(0.1);
  EXPECT_EQ(status_.nav_state, vehicle_status_s::NAVIGATION_STATE_AUTO_LAND);
  EXPECT_NE(commander_->custom_command(shell, {"commander", "mode", "acro"}), 0);
  EXPECT_NE(commander_->custom_command(shell, {"commander", "takeoff", "high"}), 0);
  EXPECT_EQ(commander_->custom_command(shell, {"commander", "fly"}), -1);
  std::ostringstream status;
  commander_->print_status(status);
  EXPECT_NE(status.str().find("nav land"), std::string::npos) << status.str();
  EXPECT_NE(status.str().find("arming checks:"), std::string::npos);
}

TEST_F(CommanderTest, OffboardPassesExternalSetpointsAndHoldsWhenTheyStop) {
  uORB::Publication<offboard_trajectory_setpoint_s> off_pub{ORB_ID(offboard_trajectory_setpoint)};
  offboard_trajectory_setpoint_s off{};
  for (int i = 0; i < 3; ++i) off.position[i] = off.velocity[i] = off.acceleration[i] = off.jerk[i] = NAN;
  off.position[0] = 1.f;
  off.position[1] = 2.f;
  off.position[2] = -1.f;
  off.yaw = NAN;
  off.yawspeed = NAN;
  auto offStep = [&](int n) {
    for (int i = 0; i < n; ++i) {
      off.timestamp = hrt_absolute_time();
      off_pub.publish(off);
      step();
    }
  };
  startRc("t=0.3 mode offboard\nt=1.5 arm\n");
  offStep(100);
  ASSERT_TRUE(armed());
  EXPECT_EQ(status_.nav_state, vehicle_status_s::NAVIGATION_STATE_OFFBOARD);
  EXPECT_TRUE(mode_.flag_control_offboard_enabled);
  EXPECT_FLOAT_EQ(last_sp_.position[2], -1.f);
  off.position[0] = INFINITY;  // insane: the last sane one stays
  offStep(5);
  EXPECT_FLOAT_EQ(last_sp_.position[0], 1.f);
  ASSERT_TRUE(runUntil([&] { return status_.nav_state == vehicle_status_s::NAVIGATION_STATE_AUTO_LOITER; }, 1.0));
  EXPECT_TRUE(status_.failsafe);
}
