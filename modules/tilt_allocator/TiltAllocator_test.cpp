// Functional tests: the tilt_allocator module on the real bus, in lockstep.
#include "TiltAllocator.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "support/FunctionalTest.hpp"

using namespace omnindt;
using namespace time_literals;

namespace {

class TiltAllocatorTest : public test::FunctionalTest {
 protected:
  void SetUp() override {
    FunctionalTest::SetUp();
    module_ = std::make_unique<TiltAllocator>();
    const Status started = module_->init();
    ASSERT_TRUE(started) << started.error();
  }
  void TearDown() override {
    module_.reset();
    FunctionalTest::TearDown();
  }
  // Publishes a setpoint in SI units through the PX4 normalisation (defaults: 60/100 N, 10 N m).
  void command(double fx, double fy, double fz, double mx, double my, double mz) {
    sample_ += 2500;
    vehicle_thrust_setpoint_s t{};
    t.timestamp = t.timestamp_sample = sample_;
    t.xyz[0] = static_cast<float>(fx / 60.0);
    t.xyz[1] = static_cast<float>(fy / 60.0);
    t.xyz[2] = static_cast<float>(fz / 100.0);
    vehicle_torque_setpoint_s m{};
    m.timestamp = m.timestamp_sample = sample_;
    m.xyz[0] = static_cast<float>(mx / 10.0);
    m.xyz[1] = static_cast<float>(my / 10.0);
    m.xyz[2] = static_cast<float>(mz / 10.0);
    thrust_pub_.publish(t);
    torque_pub_.publish(m);
    advance(2500);
  }
  // One setpoint pair published half by half, the allocator running between the halves.
  void command_in_halves(bool torque_first, double fx, double fz, double my) {
    sample_ += 2500;
    vehicle_thrust_setpoint_s t{};
    t.timestamp = t.timestamp_sample = sample_;
    t.xyz[0] = static_cast<float>(fx / 60.0);
    t.xyz[2] = static_cast<float>(fz / 100.0);
    vehicle_torque_setpoint_s m{};
    m.timestamp = m.timestamp_sample = sample_;
    m.xyz[1] = static_cast<float>(my / 10.0);
    actuator_motors_s drained{};
    while (motors_sub_.update(&drained)) {
    }
    if (torque_first) {
      torque_pub_.publish(m);
    } else {
      thrust_pub_.publish(t);
    }
    advance(1000);
    first_half_allocated_ |= motors_sub_.updated();
    if (torque_first) {
      thrust_pub_.publish(t);
    } else {
      torque_pub_.publish(m);
    }
    advance(1500);
  }
  bool first_half_allocated_{false};
  void expectHalvesAllocatedAsPairs(bool torque_first);
  tilt_allocator_status_s status() {
    tilt_allocator_status_s s{};
    EXPECT_TRUE(status_sub_.copy(&s));
    return s;
  }

  std::unique_ptr<TiltAllocator> module_;
  hrt_abstime sample_{0};
  uORB::Publication<vehicle_thrust_setpoint_s> thrust_pub_{ORB_ID(vehicle_thrust_setpoint)};
  uORB::Publication<vehicle_torque_setpoint_s> torque_pub_{ORB_ID(vehicle_torque_setpoint)};
  uORB::Subscription status_sub_{ORB_ID(tilt_allocator_status)};
  uORB::Subscription motors_sub_{ORB_ID(actuator_motors)};
  uORB::Subscription servos_sub_{ORB_ID(actuator_servos)};
};

constexpr double kHover = 6.4 * 9.81;

}  // namespace

TEST_F(TiltAllocatorTest, HoverIsAllocatedExactlyAndPublishedInPx4Ranges) {
  for (int i = 0; i < 10; ++i) command(0, 0, -kHover, 0, 0, 0);
  const auto s = status();
  EXPECT_TRUE(s.force_achieved);
  EXPECT_TRUE(s.torque_achieved);
  EXPECT_NEAR(s.wrench_achieved[2], -kHover, 1e-3);
  EXPECT_EQ(s.unit_count, 4);
  actuator_motors_s motors{};
  ASSERT_TRUE(motors_sub_.copy(&motors));
  for (int i = 0; i < 8; ++i) {
    EXPECT_GT(motors.control[i], 0.5f);  // 62.8 N over 8 rotors of 11.9 N max
    EXPECT_LT(motors.control[i], 0.8f);
  }
  for (int i = 8; i < 12; ++i) EXPECT_TRUE(std::isnan(motors.control[i]));
  actuator_servos_s servos{};
  ASSERT_TRUE(servos_sub_.copy(&servos));
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(servos.control[j], 0.f, 1e-4f);
}

TEST_F(TiltAllocatorTest, NonFiniteSetpointIsRejectedAndTheLastOutputStays) {
  for (int i = 0; i < 5; ++i) command(5, 0, -kHover, 0, 0, 0);
  actuator_motors_s before{}, after{};
  ASSERT_TRUE(motors_sub_.copy(&before));
  command(NAN, 0, -kHover, 0, 0, 0);
  command(0, 0, -kHover, INFINITY, 0, 0);
  ASSERT_TRUE(motors_sub_.copy(&after));
  for (int i = 0; i < 8; ++i) EXPECT_EQ(before.control[i], after.control[i]);
  const auto s = status();
  EXPECT_TRUE(s.setpoint_rejected);
  EXPECT_EQ(s.rejected_count, 2u);
  command(5, 0, -kHover, 0, 0, 0);
  EXPECT_FALSE(status().setpoint_rejected);
}

TEST_F(TiltAllocatorTest, ServoRateParameterRebuildsTheAllocatorAtRunTime) {
  // Lateral step: with a slow servo the angles move at most rate * dt per cycle.
  set_param("VEH_SRV_RATE", 0.2);
  advance(200_ms);  // the module reads parameter_update on its next cycle
  command(0, 0, -kHover, 0, 0, 0);
  command(20, 0, -kHover, 0, 0, 0);
  const auto s1 = status();
  double max_angle = 0;
  for (int j = 0; j < 4; ++j) max_angle = std::max(max_angle, std::abs(static_cast<double>(s1.unit_angle[j])));
  EXPECT_LE(max_angle, 0.2 * 0.0025 + 1e-6);
  EXPECT_GT(max_angle, 0.0);
  EXPECT_FALSE(s1.force_achieved);  // rate-limited: the lateral force comes later
  set_param("VEH_SRV_RATE", 3.1416);
  advance(200_ms);
  for (int i = 0; i < 200; ++i) command(20, 0, -kHover, 0, 0, 0);
  EXPECT_TRUE(status().force_achieved);
  EXPECT_NEAR(status().wrench_achieved[0], 20.0, 1e-3);
}

TEST_F(TiltAllocatorTest, RotorFailureIsExcludedAndHoverStillHeld) {
  uORB::Publication<failure_detector_status_s> failure_pub{ORB_ID(failure_detector_status)};
  failure_detector_status_s f{};
  f.fd_motor = true;
  f.motor_failure_mask = 1u << 3;
  failure_pub.publish(f);
  for (int i = 0; i < 400; ++i) command(0, 0, -kHover, 0, 0, 0);
  const auto s = status();
  EXPECT_EQ(s.failed_rotor_mask, 1u << 3);
  EXPECT_NEAR(s.rotor_thrust[3], 0.f, 1e-6f);
  EXPECT_TRUE(s.torque_achieved);
  EXPECT_TRUE(s.force_achieved);
  actuator_motors_s motors{};
  ASSERT_TRUE(motors_sub_.copy(&motors));
  EXPECT_TRUE(std::isnan(motors.control[3]));
}

TEST_F(TiltAllocatorTest, FastEnoughForFourHundredHertz) {
  for (int i = 0; i < 50; ++i) command(3, -2, -kHover, 0.1, -0.2, 0.05);
  EXPECT_LT(status().compute_time_us, 2500.f);  // one 400 Hz period; benchmarks track the real figure
}

// The allocation must not depend on which half of a setpoint pair is published first: each
// pair is allocated once, from both halves of the same sample, never as a mixed pair (new
// half + old half). Reference: the library fed the same pairs directly. The sequence is a step
// in lateral force and pitch torque, so a mixed pair gives other servo angles and motor
// commands, and moves the rate-limited servos differently from then on.
void TiltAllocatorTest::expectHalvesAllocatedAsPairs(bool torque_first) {
  allocation::TiltRotorAllocator reference = module_->allocator();
  allocation::AllocatorState state{};
  allocation::AllocatorOutput out{};
  allocation::WrenchScale scale;
  scale.max_force_n = Eigen::Vector3d(60, 60, 100);
  scale.max_torque_nm = Eigen::Vector3d(10, 10, 10);
  auto step = [&](double fx, double fz, double my) {
    command_in_halves(torque_first, fx, fz, my);
    const Eigen::Vector3d thrust(static_cast<float>(fx / 60.0), 0.0, static_cast<float>(fz / 100.0));
    const Eigen::Vector3d torque(0.0, static_cast<float>(my / 10.0), 0.0);
    ASSERT_EQ(reference.allocate(allocation::wrenchFromNormalised(thrust, torque, scale), 0.0025, state, out),
              allocation::AllocationError::kOk);
  };
  for (int i = 0; i < 5; ++i) step(0, -kHover, 0);
  for (int i = 0; i < 20; ++i) step(15, -kHover, 1.5);
  EXPECT_FALSE(first_half_allocated_) << (torque_first ? "torque" : "thrust")
                                      << " alone was allocated with the other half of the previous sample";
  actuator_motors_s motors{};
  actuator_servos_s servos{};
  ASSERT_TRUE(motors_sub_.copy(&motors));
  ASSERT_TRUE(servos_sub_.copy(&servos));
  EXPECT_EQ(motors.timestamp_sample, sample_);
  for (size_t i = 0; i < 8; ++i) EXPECT_FLOAT_EQ(motors.control[i], static_cast<float>(out.motor_command[i])) << "motor " << i;
  for (size_t j = 0; j < 4; ++j) EXPECT_FLOAT_EQ(servos.control[j], static_cast<float>(out.servo_command[j])) << "servo " << j;
  EXPECT_GT(std::abs(out.servo_command[0]) + std::abs(out.servo_command[1]), 0.01) << "the step tilted the units";
}

TEST_F(TiltAllocatorTest, ThrustPublishedFirstIsAllocatedOncePerPair) { expectHalvesAllocatedAsPairs(false); }
TEST_F(TiltAllocatorTest, TorquePublishedFirstIsAllocatedOncePerPair) { expectHalvesAllocatedAsPairs(true); }

TEST_F(TiltAllocatorTest, HalvesOfDifferentSamplesAreNeverAllocatedTogether) {
  for (int i = 0; i < 5; ++i) command(0, 0, -kHover, 0, 0, 0);
  actuator_motors_s before{};
  ASSERT_TRUE(motors_sub_.update(&before));
  // A thrust setpoint of a newer sample alone: no allocation until its torque arrives.
  vehicle_thrust_setpoint_s t{};
  t.timestamp = t.timestamp_sample = sample_ + 2500;
  t.xyz[0] = 10.f / 60.f;
  t.xyz[2] = static_cast<float>(-kHover / 100.0);
  thrust_pub_.publish(t);
  advance(2500);
  EXPECT_FALSE(motors_sub_.updated());
  EXPECT_GE(module_->unpairedCount(), 1u);
  // A torque of yet another sample does not complete it either.
  vehicle_torque_setpoint_s m{};
  m.timestamp = m.timestamp_sample = sample_ + 5000;
  torque_pub_.publish(m);
  advance(2500);
  EXPECT_FALSE(motors_sub_.updated());
  // The matching torque does.
  m.timestamp = m.timestamp_sample = t.timestamp_sample;
  torque_pub_.publish(m);
  advance(2500);
  actuator_motors_s after{};
  ASSERT_TRUE(motors_sub_.update(&after));
  EXPECT_EQ(after.timestamp_sample, t.timestamp_sample);
}

// Servo feedback on the bus: a unit that stays at 0 while it is commanded to tilt (a lateral
// force) is declared failed, reported in failure_detector_status (the rotor bits kept) and
// tilt_allocator_status, and held at its measured angle from then on.
TEST_F(TiltAllocatorTest, SeizedServoIsReportedAndHeldAtItsMeasuredAngle) {
  uORB::Publication<failure_detector_status_s> failure_pub{ORB_ID(failure_detector_status)};
  uORB::Publication<actuator_servos_status_s> feedback_pub{ORB_ID(actuator_servos_status)};
  uORB::Subscription failure_sub{ORB_ID(failure_detector_status)};
  failure_detector_status_s rotor{};
  rotor.fd_motor = true;
  rotor.motor_failure_mask = 1u << 5;
  failure_pub.publish(rotor);
  // Every unit follows its command exactly (an ideal servo: the monitor assumes no lag here),
  // except unit 2, seized at 0; measured when the command was published.
  set_param("TA_SRV_TAU", 0.0);
  advance(200_ms);
  auto feedback = [&]() {
    const auto s = status();
    actuator_servos_status_s fb{};
    fb.timestamp = hrt_absolute_time();
    fb.timestamp_sample = s.timestamp;
    for (int j = 0; j < 8; ++j) fb.angle[j] = j < 4 ? (j == 2 ? 0.f : s.unit_angle[j]) : NAN;
    feedback_pub.publish(fb);
  };
  for (int i = 0; i < 40; ++i) {
    command(0, 0, -kHover, 0, 0, 0);
    feedback();
  }
  EXPECT_EQ(status().servo_failed_mask, 0u) << "hovering level: unit 2 does what it is asked";
  for (int i = 0; i < 200; ++i) {  // 0.5 s of a side force: unit 2 should tilt
    command(0, 25, -kHover, 0, 0, 0);
    feedback();
  }
  const auto s = status();
  EXPECT_EQ(s.servo_failed_mask, 1u << 2);
  EXPECT_EQ(s.servo_silent_mask, 0u);
  EXPECT_NEAR(s.unit_angle[2], 0.f, 1e-6f) << "held where it is";
  EXPECT_LT(std::fabs(s.wrench_unallocated[3]) + std::fabs(s.wrench_unallocated[4]) + std::fabs(s.wrench_unallocated[5]), 0.05f)
      << "attitude torque kept with the unit fixed";
  EXPECT_TRUE(std::isnan(s.servo_angle_error[5]));
  failure_detector_status_s f{};
  ASSERT_TRUE(failure_sub.copy(&f));
  EXPECT_EQ(f.servo_failure_mask, 1u << 2);
  EXPECT_EQ(f.motor_failure_mask, 1u << 5) << "the rotor detector's bits stay";
  EXPECT_EQ(module_->servoMonitor().health(2), allocation::ServoHealth::kStuck);
  // The feedback stops: every unit is reported silent too.
  for (int i = 0; i < 80; ++i) command(0, 25, -kHover, 0, 0, 0);
  EXPECT_EQ(status().servo_failed_mask, 0xFu);
  EXPECT_EQ(status().servo_silent_mask, 0xFu);
}
