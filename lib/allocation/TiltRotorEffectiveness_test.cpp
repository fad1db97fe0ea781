#include "allocation/TiltRotorEffectiveness.hpp"

#include "allocation/ForwardModel_test.hpp"

#include <gtest/gtest.h>

#include <Eigen/SVD>

#include <cmath>
#include <random>

namespace omnindt::allocation {
namespace {

Eigen::MatrixXd activeBlock(const Effectiveness& e) { return e.matrix.leftCols(2 * e.unit_count); }

// A u must equal the nonlinear model for F_j = |u_j|, alpha_j = atan2(L_j, V_j), split by share.
void expectMatrixMatchesForwardModel(const AirframeGeometry& g, RotorMask failed) {
  Effectiveness e;
  ASSERT_EQ(computeEffectiveness(g, failed, e), ConfigureError::kOk);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> thrust(0.0, 10.0);
  std::uniform_real_distribution<double> angle(-2.0, 2.0);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::Matrix<double, kMaxColumns, 1> u = Eigen::Matrix<double, kMaxColumns, 1>::Zero();
    std::array<double, kMaxTiltUnits> alpha{};
    std::array<double, kMaxTiltUnits> unit_thrust{};
    for (int j = 0; j < g.unit_count; ++j) {
      unit_thrust[j] = e.units[j].active ? thrust(rng) : 0.0;
      alpha[j] = angle(rng);
      u(2 * j) = unit_thrust[j] * std::cos(alpha[j]);
      u(2 * j + 1) = unit_thrust[j] * std::sin(alpha[j]);
    }
    std::array<double, kMaxRotors> rotor_thrust{};
    for (int i = 0; i < g.rotor_count; ++i) rotor_thrust[i] = e.rotor_share[i] * unit_thrust[g.rotors[i].tilt_unit];
    const Vector6d expected = test::forwardWrench(g, failed, rotor_thrust, alpha);
    const Vector6d actual = e.matrix * u;
    EXPECT_LT((actual - expected).norm(), 1e-12 * (1.0 + expected.norm())) << "trial " << trial;
  }
}

TEST(TiltRotorEffectiveness, ReferenceOctaMatrixMatchesForwardModel) {
  expectMatrixMatchesForwardModel(makeReferenceCoaxialOcta(), 0);
  expectMatrixMatchesForwardModel(makeReferenceCoaxialOcta(0.8), 0);
}

TEST(TiltRotorEffectiveness, FailedRotorMatrixMatchesForwardModel) {
  for (int i = 0; i < 8; ++i) expectMatrixMatchesForwardModel(makeReferenceCoaxialOcta(), RotorMask{1} << i);
  expectMatrixMatchesForwardModel(makeReferenceCoaxialOcta(), 0b11);  // a whole unit lost
}

TEST(TiltRotorEffectiveness, TiltingHexaMatrixMatchesForwardModel) {
  expectMatrixMatchesForwardModel(makeTiltingHexa(), 0);
}

TEST(TiltRotorEffectiveness, ReferenceOctaStructure) {
  Effectiveness e;
  ASSERT_EQ(computeEffectiveness(makeReferenceCoaxialOcta(), 0, e), ConfigureError::kOk);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(activeBlock(e));
  EXPECT_EQ(svd.rank(), 6);  // 6×8: full rank, 2-D null space
  const double arm = 0.35 * std::sqrt(2.0);
  for (int j = 0; j < 4; ++j) {
    EXPECT_NEAR(e.matrix(2, 2 * j), -1.0, 1e-15);         // V pushes up (-Z)
    EXPECT_NEAR(e.matrix(5, 2 * j), 0.0, 1e-15);          // balanced pair: no drag yaw
    EXPECT_NEAR(e.matrix(5, 2 * j + 1), arm, 1e-15);      // L: yaw lever is the arm length
    EXPECT_NEAR(e.units[j].thrust_max_n, 2.0 * 9.84e-6 * 1100.0 * 1100.0, 1e-9);
  }
  // Sum of V pushes up with no torque: hover direction.
  Eigen::Matrix<double, kMaxColumns, 1> hover = Eigen::Matrix<double, kMaxColumns, 1>::Zero();
  for (int j = 0; j < 4; ++j) hover(2 * j) = 1.0;
  const Vector6d w = e.matrix * hover;
  EXPECT_NEAR(w(2), -4.0, 1e-15);
  EXPECT_LT(w.tail<3>().norm(), 1e-15);
}

TEST(TiltRotorEffectiveness, FailureAddsSurvivorDragAndHalvesUnitThrust) {
  Effectiveness e;
  ASSERT_EQ(computeEffectiveness(makeReferenceCoaxialOcta(), RotorMask{1} << 1, e), ConfigureError::kOk);
  // Survivor is the upper rotor of arm 0, spin +1: its drag gives +k_m yaw per N of V.
  EXPECT_NEAR(e.matrix(5, 0), 0.016, 1e-15);
  EXPECT_NEAR(e.units[0].thrust_max_n, 9.84e-6 * 1100.0 * 1100.0, 1e-9);
  EXPECT_DOUBLE_EQ(e.rotor_share[0], 1.0);
  EXPECT_DOUBLE_EQ(e.rotor_share[1], 0.0);
  EXPECT_TRUE(e.rotor_failed[1]);
  ASSERT_EQ(computeEffectiveness(makeReferenceCoaxialOcta(), 0b11, e), ConfigureError::kOk);
  EXPECT_FALSE(e.units[0].active);
  EXPECT_EQ(e.matrix.leftCols<2>().norm(), 0.0);
}

TEST(TiltRotorEffectiveness, CoaxialEfficiencyLimitsTheUnit) {
  Effectiveness e;
  ASSERT_EQ(computeEffectiveness(makeReferenceCoaxialOcta(0.8), 0, e), ConfigureError::kOk);
  // Equal split: the weaker lower rotor saturates first.
  EXPECT_NEAR(e.units[0].thrust_max_n, 2.0 * 0.8 * 9.84e-6 * 1100.0 * 1100.0, 1e-9);
}

TEST(TiltRotorEffectiveness, InvalidGeometryRefusedAndOutputUntouched) {
  Effectiveness e;
  ASSERT_EQ(computeEffectiveness(makeReferenceCoaxialOcta(), 0, e), ConfigureError::kOk);
  const Effectiveness before = e;
  auto expectRefused = [&](AirframeGeometry g, ConfigureError expected) {
    EXPECT_EQ(computeEffectiveness(g, 0, e), expected) << toString(expected);
    EXPECT_EQ(e.matrix, before.matrix);
  };
  AirframeGeometry g = makeReferenceCoaxialOcta();
  g.units[1].tilt_axis.z() = 0.1;
  expectRefused(g, ConfigureError::kBadTiltAxis);
  g = makeReferenceCoaxialOcta();
  g.rotors[3].tilt_unit = 4;
  expectRefused(g, ConfigureError::kBadUnitIndex);
  g = makeReferenceCoaxialOcta();
  g.rotors[0].position_m += 0.01 * Eigen::Vector3d(-1.0, 1.0, 0.0).normalized();  // off the arm plane
  expectRefused(g, ConfigureError::kRotorOffAxisPlane);
  g = makeReferenceCoaxialOcta();
  g.rotors[5].thrust_coefficient = std::numeric_limits<double>::quiet_NaN();
  expectRefused(g, ConfigureError::kNonFinite);
  g = makeReferenceCoaxialOcta();
  g.units[2].angle_min_rad = 1.0;
  g.units[2].angle_max_rad = 0.5;
  expectRefused(g, ConfigureError::kBadLimits);
  g = makeReferenceCoaxialOcta();
  g.rotors[0].spin_direction = 0;
  expectRefused(g, ConfigureError::kBadLimits);
  g = makeReferenceCoaxialOcta();
  g.rotors[0].min_thrust_n = 20.0;  // above the rotor's max thrust
  expectRefused(g, ConfigureError::kBadLimits);
  g = makeReferenceCoaxialOcta();
  g.rotor_count = 0;
  expectRefused(g, ConfigureError::kBadCount);
  g = makeReferenceCoaxialOcta();
  g.rotors[6].tilt_unit = 2;
  g.rotors[7].tilt_unit = 2;
  g.rotors[6].position_m = g.rotors[4].position_m;
  g.rotors[7].position_m = g.rotors[5].position_m;
  expectRefused(g, ConfigureError::kUnitWithoutRotor);
}

}  // namespace
}  // namespace omnindt::allocation
