#include "simulation/RigidBody.hpp"

#include <gtest/gtest.h>

namespace omnindt::sim {
namespace {

MassProperties asymmetricBody() {
  MassProperties mp;
  mp.mass_kg = 6.4;
  mp.inertia_o_kg_m2 = Eigen::Vector3d(0.29, 0.31, 0.35).asDiagonal();
  return mp;
}

TEST(RigidBody, TorqueFreeSpinConservesAngularMomentumAndEnergy) {
  const RigidBody body(asymmetricBody());
  RigidBodyState s;
  // Near the intermediate axis: the motion tumbles, so a poor integrator shows drift quickly.
  s.angular_velocity_rad_s = {0.3, 4.0, 0.2};
  const Eigen::Vector3d l0 = body.angularMomentumWorld(s);
  const double e0 = body.kineticEnergy(s);
  const Eigen::Quaterniond q0 = s.attitude;
  auto zero = [](const RigidBodyState&) { return BodyWrench{}; };
  double max_l_err = 0.0;
  double max_e_err = 0.0;
  for (int k = 0; k < 20000; ++k) {  // 20 s at 1 kHz
    body.step(s, 1e-3, zero);
    max_l_err = std::max(max_l_err, (body.angularMomentumWorld(s) - l0).norm() / l0.norm());
    max_e_err = std::max(max_e_err, std::abs(body.kineticEnergy(s) - e0) / e0);
  }
  EXPECT_LT(max_l_err, 1e-8);
  EXPECT_LT(max_e_err, 1e-8);
  EXPECT_NEAR(s.attitude.norm(), 1.0, 1e-12);
  EXPECT_GT(s.attitude.angularDistance(q0), 0.1);  // it did rotate
  // The intermediate axis is unstable: the body velocity must have left its initial direction.
  EXPECT_GT((s.angular_velocity_rad_s - Eigen::Vector3d(0.3, 4.0, 0.2)).norm(), 0.5);
}

TEST(RigidBody, OffsetCentreOfMassMovesUniformlyWhenFree) {
  MassProperties mp = asymmetricBody();
  mp.com_m = {0.1, -0.05, 0.08};
  mp.inertia_o_kg_m2 += mp.mass_kg * (mp.com_m.squaredNorm() * Eigen::Matrix3d::Identity() -
                                      mp.com_m * mp.com_m.transpose());
  const RigidBody body(mp);
  RigidBodyState s;
  s.velocity_m_s = {1.0, 0.0, -0.5};
  s.angular_velocity_rad_s = {1.0, -2.0, 3.0};
  auto com_velocity = [&](const RigidBodyState& x) {
    return Eigen::Vector3d(x.velocity_m_s + x.attitude * x.angular_velocity_rad_s.cross(mp.com_m));
  };
  auto com_position = [&](const RigidBodyState& x) { return Eigen::Vector3d(x.position_m + x.attitude * mp.com_m); };
  const Eigen::Vector3d v0 = com_velocity(s);
  const Eigen::Vector3d p0 = com_position(s);
  const Eigen::Vector3d l0 = body.angularMomentumWorld(s);
  auto zero = [](const RigidBodyState&) { return BodyWrench{}; };
  for (int k = 0; k < 5000; ++k) {
    body.step(s, 1e-3, zero);
  }
  EXPECT_LT((com_velocity(s) - v0).norm(), 1e-8);
  EXPECT_LT((com_position(s) - (p0 + 5.0 * v0)).norm(), 1e-8);
  EXPECT_LT((body.angularMomentumWorld(s) - l0).norm(), 1e-8 * l0.norm());
  // O itself does not move uniformly (it orbits the CoM): the offset matters.
  EXPECT_GT((s.position_m - (Eigen::Vector3d::Zero() + 5.0 * Eigen::Vector3d(1.0, 0.0, -0.5))).norm(), 1e-3);
}

TEST(RigidBody, ConstantBodyTorqueAboutPrincipalAxisGivesExactSpinUp) {
  const RigidBody body(asymmetricBody());
  RigidBodyState s;
  auto torque = [](const RigidBodyState&) {
    BodyWrench w;
    w.torque_nm = {0.0, 0.0, 0.35};  // 1 rad/s² about z
    return w;
  };
  for (int k = 0; k < 1000; ++k) {
    body.step(s, 1e-3, torque);
  }
  EXPECT_NEAR(s.angular_velocity_rad_s.z(), 1.0, 1e-12);
  const double yaw = 2.0 * std::atan2(s.attitude.z(), s.attitude.w());
  EXPECT_NEAR(yaw, 0.5, 1e-9);  // θ = ½ ω̇ t²
}

}  // namespace
}  // namespace omnindt::sim
