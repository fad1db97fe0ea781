#include "arm/BatteryBalancer.hpp"

#include <limits>

#include <gtest/gtest.h>

#include "arm/ArmModel.hpp"

namespace omnindt::arm {
namespace {

const ArmModel &model() {
  static const ArmModel m = ArmModel::fromFile(OMNINDT_ARM_URDF).value();
  return m;
}

// Arm base 5 cm ahead of and 10 cm below the body origin, aligned with FRD.
Eigen::Vector3d armComInBody(const JointVector &q) { return Eigen::Vector3d(0.05, 0.0, 0.10) + model().centerOfMass(q); }

const Eigen::Vector3d kGravity(0.0, 0.0, 9.81);

BalancerConfig configFromModel() {
  BalancerConfig c;
  c.arm_mass_kg = model().mass();
  c.gain = BatteryBalancer::balancingGain(c.arm_mass_kg, c.battery_mass_kg);
  return c;
}

TEST(BatteryBalancer, FullyExtendedArmOffsetCutByAtLeast80Percent) {
  const BalancerConfig config = configFromModel();
  EXPECT_NEAR(config.gain, -1.5 / 1.75, 1e-9);
  BatteryBalancer balancer(config);
  const Eigen::Vector3d com = armComInBody(JointVector::Zero());  // stretched forward
  BalancerOutput out;
  for (int i = 0; i < 500; ++i) out = balancer.update(com, kGravity, 0.01);
  const double unbalanced = config.arm_mass_kg * com.x();
  const double reduction = 1.0 - std::abs(out.residual_moment_kg_m) / std::abs(unbalanced);
  std::printf("extended: x_g %.3f m, carriage %.3f m (target %.3f), CoM offset cut by %.1f %%\n", com.x(),
              out.position, out.target, 100.0 * reduction);
  EXPECT_GE(reduction, 0.80);
  EXPECT_GE(out.position, config.stroke_min_m);
  EXPECT_LE(out.position, config.stroke_max_m);
  // Residual torque: what is left pitches the nose down (FRD: negative y torque for mass ahead).
  EXPECT_NEAR(out.residual_torque_nm.y(), -out.residual_moment_kg_m * 9.81, 1e-12);
  EXPECT_LE(out.residual_torque_nm.y(), 0.0);
}

TEST(BatteryBalancer, InsideTheStrokeTheFirstMomentCancelsExactly) {
  BatteryBalancer balancer(configFromModel());
  JointVector folded;
  folded << 0.0, 1.2, -2.3, 1.1, 0.0;
  const Eigen::Vector3d com = armComInBody(folded);
  BalancerOutput out;
  for (int i = 0; i < 500; ++i) out = balancer.update(com, kGravity, 0.01);
  ASSERT_FALSE(out.stroke_limited);
  EXPECT_NEAR(out.residual_moment_kg_m, 0.0, 1e-12);
  EXPECT_NEAR(out.residual_torque_nm.y(), 0.0, 1e-10);
}

TEST(BatteryBalancer, StrokeAndSpeedLimits) {
  const BalancerConfig config = configFromModel();
  BatteryBalancer balancer(config);
  double previous = balancer.update(Eigen::Vector3d::Zero(), kGravity, 0.01).position;
  for (int i = 0; i < 300; ++i) {
    const BalancerOutput &out = balancer.update(Eigen::Vector3d(2.0, 0, 0), kGravity, 0.01);
    EXPECT_LE(std::abs(out.position - previous), config.max_speed_m_s * 0.01 + 1e-12);
    previous = out.position;
  }
  EXPECT_EQ(previous, config.stroke_min_m);
  EXPECT_TRUE(balancer.update(Eigen::Vector3d(2.0, 0, 0), kGravity, 0.01).stroke_limited);
}

TEST(BatteryBalancer, BadInputHoldsTheCarriage) {
  BatteryBalancer balancer(configFromModel());
  const double before = balancer.update(Eigen::Vector3d(0.3, 0, 0.1), kGravity, 0.01).position;
  const BalancerOutput &out =
      balancer.update(Eigen::Vector3d(std::numeric_limits<double>::quiet_NaN(), 0, 0), kGravity, 0.01);
  EXPECT_TRUE(out.hold);
  EXPECT_EQ(out.position, before);
  BalancerConfig bad = configFromModel();
  bad.stroke_min_m = 0.5;
  EXPECT_FALSE(balancer.setConfig(bad).ok());
  bad = configFromModel();
  bad.battery_mass_kg = 0.0;
  EXPECT_FALSE(validate(bad).ok());
  EXPECT_TRUE(validate(configFromModel()).ok());
}

}  // namespace
}  // namespace omnindt::arm
