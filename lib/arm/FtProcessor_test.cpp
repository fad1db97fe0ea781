#include "arm/FtProcessor.hpp"

#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "arm/AllocationCounter_test.hpp"

namespace omnindt::arm {
namespace {

const ArmModel &model() {
  static const ArmModel m = ArmModel::fromFile(OMNINDT_ARM_URDF).value();
  return m;
}

const Eigen::Vector3d kGravityBase(0.0, 0.0, 9.81);  // level FRD mount

Eigen::Vector3d gravityInSensor(const JointVector &q) { return model().ftPose(q).linear().transpose() * kGravityBase; }

// The sensor: a constant offset plus what acts on its tool side (payload weight, contact).
struct FakeSensor {
  Vector6 offset{(Vector6() << 1.2, -0.7, 2.5, 0.03, -0.02, 0.01).finished()};
  Vector6 read(const JointVector &q, const Vector6 &contact_at_sensor = Vector6::Zero()) const {
    const double m = model().ftPayload().mass;
    const Eigen::Vector3d c = model().ftPayload().com;
    const Eigen::Vector3d weight = m * gravityInSensor(q);
    Vector6 w;
    w << weight, c.cross(weight);
    return offset + w + contact_at_sensor;
  }
};

JointVector poseA() { return (JointVector() << 0.0, 0.6, -1.2, 0.6, 0.0).finished(); }
JointVector poseB() { return (JointVector() << 0.4, 0.2, -0.9, 1.3, 1.1).finished(); }

struct Feeder {
  FtProcessor &ft;
  uint64_t t{1'000'000};
  uint64_t period_us{1000};
  const FtOutput &feed(const Vector6 &raw, const JointVector &q, double joint_speed = 0.0) {
    t += period_us;
    FtSample s;
    s.timestamp_us = t;
    s.raw = raw;
    s.gravity = gravityInSensor(q);
    s.joint_speed_rad_s = joint_speed;
    return ft.update(s);
  }
};

FtConfig noDeadband() {
  FtConfig c;
  c.force_deadband_n = 0.0;
  c.torque_deadband_nm = 0.0;
  return c;
}

void tare(Feeder &f, const FakeSensor &sensor, const JointVector &q) {
  f.ft.startTare();
  for (int i = 0; i < 100; ++i) f.feed(sensor.read(q), q);
  ASSERT_EQ(f.ft.tareState(), TareState::Done);
}

TEST(FtProcessor, TareAtPoseAThenRotateToPoseBCompensatesThePayloadWeight) {
  FtProcessor ft(model().ftPayload(), noDeadband());
  Feeder f{ft};
  FakeSensor sensor;
  tare(f, sensor, poseA());
  EXPECT_LT(f.feed(sensor.read(poseA()), poseA()).wrench.norm(), 1e-12);
  // Re-orienting the probe changes the payload's weight in the sensor frame by several N...
  const Vector6 naive = sensor.read(poseB()) - ft.bias();
  ASSERT_GT(naive.head<3>().norm(), 1.0);
  // ...which the stored tare-pose gravity wrench removes.
  for (int i = 0; i < 200; ++i) f.feed(sensor.read(poseB()), poseB());
  const FtOutput &out = f.feed(sensor.read(poseB()), poseB());
  EXPECT_TRUE(out.valid);
  EXPECT_LT(out.wrench.norm(), 1e-9);
}

TEST(FtProcessor, SignConventionIsEnvironmentOnTool) {
  FtProcessor ft(model().ftPayload(), FtConfig{});
  Feeder f{ft};
  FakeSensor sensor;
  tare(f, sensor, poseA());
  // Pressing the probe on a surface: the surface pushes the tip back along -x of the probe, and
  // a 1 N sideways push at the tip (0.07 m ahead) is a +z moment at the sensor.
  const double tip_offset = (model().ftPose(poseA()).inverse() * model().toolPose(poseA()).translation()).x();
  Vector6 contact;
  contact << -3.0, 1.0, 0.0, 0.0, 0.0, tip_offset * 1.0;
  FtOutput out;
  for (int i = 0; i < 500; ++i) out = f.feed(sensor.read(poseA(), contact), poseA());
  EXPECT_NEAR(out.wrench[0], -3.0 + FtConfig{}.force_deadband_n, 1e-6);  // compensated = raw - bias
  EXPECT_NEAR(out.wrench[1], 1.0 - FtConfig{}.force_deadband_n, 1e-6);
  EXPECT_NEAR(out.wrench[5], 0.07 - FtConfig{}.torque_deadband_nm, 1e-6);
}

TEST(FtProcessor, RefusesToTareWhileMovingOrNoisy) {
  FtProcessor ft(model().ftPayload(), FtConfig{});
  Feeder f{ft};
  FakeSensor sensor;
  ft.startTare();
  for (int i = 0; i < 100; ++i) f.feed(sensor.read(poseA()), poseA(), i == 50 ? 0.5 : 0.0);
  EXPECT_EQ(ft.tareState(), TareState::RefusedMoving);
  EXPECT_FALSE(ft.tared());
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.5);
  ft.startTare();
  for (int i = 0; i < 100; ++i) {
    Vector6 raw = sensor.read(poseA());
    raw[0] += noise(rng);
    f.feed(raw, poseA());
  }
  EXPECT_EQ(ft.tareState(), TareState::RefusedNoisy);
  EXPECT_FALSE(ft.tared());
  EXPECT_FALSE(f.feed(sensor.read(poseA()), poseA()).valid);  // never tared: not usable
  EXPECT_TRUE(f.ft.output().flags & kFtNotTared);
}

TEST(FtProcessor, ReTareBlendsInWithoutAJump) {
  FtConfig config = noDeadband();
  FtProcessor ft(model().ftPayload(), config);
  Feeder f{ft};
  FakeSensor sensor;
  tare(f, sensor, poseA());
  for (int i = 0; i < 100; ++i) f.feed(sensor.read(poseA()), poseA());
  sensor.offset[2] += 2.0;  // bias drift of 2 N: the old tare now reads 2 N
  for (int i = 0; i < 500; ++i) f.feed(sensor.read(poseA()), poseA());
  ASSERT_NEAR(ft.output().wrench[2], 2.0, 1e-6);
  ft.startTare();
  double previous = ft.output().wrench[2], worst_step = 0;
  for (int i = 0; i < 1500; ++i) {
    const double z = f.feed(sensor.read(poseA()), poseA()).wrench[2];
    worst_step = std::max(worst_step, std::abs(z - previous));
    previous = z;
  }
  EXPECT_NEAR(previous, 0.0, 1e-6);
  EXPECT_LT(worst_step, 2.0 * 1e-3 / config.tare_blend_time_s * 1.01);  // spread over the blend time
}

double lowPassAt(double seconds, uint64_t period_us) {
  FtProcessor ft(model().ftPayload(), noDeadband());
  Feeder f{ft, 1'000'000, period_us};
  FakeSensor sensor;
  tare(f, sensor, poseA());
  Vector6 step = Vector6::Zero();
  step[0] = 1.0;
  const long n = std::lround(seconds * 1e6 / static_cast<double>(period_us));
  double value = 0;
  for (long i = 0; i < n; ++i) value = f.feed(sensor.read(poseA(), step), poseA()).wrench[0];
  return value;
}

TEST(FtProcessor, LowPassIsRateIndependent) {
  const double tau = 1.0 / (2.0 * M_PI * FtConfig{}.low_pass_cutoff_hz);
  // A step seen for one time constant reaches 1 - 1/e at 100 Hz, 1 kHz and 2 kHz alike.
  const double expected = 1.0 - std::exp(-1.0);
  for (uint64_t period : {10000u, 1000u, 500u}) {
    const double steps = tau * 1e6 / static_cast<double>(period);
    const double value = lowPassAt(std::round(steps) * static_cast<double>(period) * 1e-6, period);
    const double exact = 1.0 - std::exp(-std::round(steps) * static_cast<double>(period) * 1e-6 / tau);
    EXPECT_NEAR(value, exact, 1e-9) << period;
    EXPECT_NEAR(value, expected, 0.06) << period;
  }
}

TEST(FtProcessor, DeadbandIsContinuous) {
  EXPECT_EQ(deadband(0.02, 0.03), 0.0);
  EXPECT_EQ(deadband(-0.03, 0.03), 0.0);
  EXPECT_NEAR(deadband(0.05, 0.03), 0.02, 1e-15);
  EXPECT_NEAR(deadband(-0.05, 0.03), -0.02, 1e-15);
  double previous = deadband(-1.0, 0.03);
  for (double x = -1.0; x <= 1.0; x += 1e-4) {
    const double y = deadband(x, 0.03);
    EXPECT_LE(std::abs(y - previous), 1e-4 + 1e-12);  // Lipschitz 1: no step anywhere
    previous = y;
  }
}

TEST(FtProcessor, NonFiniteSaturatedAndStaleAreFlaggedInvalid) {
  FtProcessor ft(model().ftPayload(), FtConfig{});
  Feeder f{ft};
  FakeSensor sensor;
  tare(f, sensor, poseA());
  EXPECT_TRUE(f.feed(sensor.read(poseA()), poseA()).valid);
  Vector6 raw = sensor.read(poseA());
  raw[4] = std::numeric_limits<double>::quiet_NaN();
  const FtOutput &nan = f.feed(raw, poseA());
  EXPECT_FALSE(nan.valid);
  EXPECT_TRUE(nan.flags & kFtNotFinite);
  EXPECT_TRUE(nan.wrench.allFinite());
  raw = sensor.read(poseA());
  raw[0] = 75.0;
  const FtOutput &saturated = f.feed(raw, poseA());
  EXPECT_FALSE(saturated.valid);
  EXPECT_TRUE(saturated.flags & kFtSaturated);
  EXPECT_TRUE(f.feed(sensor.read(poseA()), poseA()).valid);  // recovers on good data
  EXPECT_TRUE(ft.check(f.t + 40'000).valid);
  const FtOutput &stale = ft.check(f.t + 60'000);
  EXPECT_FALSE(stale.valid);
  EXPECT_TRUE(stale.flags & kFtStale);
  EXPECT_TRUE(f.feed(sensor.read(poseA()), poseA()).valid);
}

TEST(FtProcessor, InvalidConfigIsRefused) {
  FtProcessor ft(model().ftPayload(), FtConfig{});
  FtConfig bad;
  bad.low_pass_cutoff_hz = -1.0;
  EXPECT_FALSE(ft.setConfig(bad).ok());
  bad = FtConfig{};
  bad.tare_samples = 1;
  EXPECT_FALSE(ft.setConfig(bad).ok());
  EXPECT_TRUE(ft.setConfig(FtConfig{}).ok());
}

TEST(FtProcessor, UpdateDoesNotAllocate) {
  FtProcessor ft(model().ftPayload(), FtConfig{});
  Feeder f{ft};
  FakeSensor sensor;
  const std::size_t before = test::allocations();
  ft.startTare();
  for (int i = 0; i < 300; ++i) f.feed(sensor.read(poseA()), poseA());
  ft.check(f.t);
  EXPECT_EQ(test::allocations(), before);
}

}  // namespace
}  // namespace omnindt::arm
