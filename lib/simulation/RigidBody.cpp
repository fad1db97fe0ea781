#include "simulation/RigidBody.hpp"

#include <Eigen/LU>

namespace omnindt::sim {

namespace {
Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}
}  // namespace

void RigidBody::setMassProperties(const MassProperties& mp) {
  mass_ = mp;
  const Eigen::Matrix3d mc = mp.mass_kg * skew(mp.com_m);
  Matrix6d spatial;
  spatial.topLeftCorner<3, 3>() = mp.mass_kg * Eigen::Matrix3d::Identity();
  spatial.topRightCorner<3, 3>() = -mc;
  spatial.bottomLeftCorner<3, 3>() = mc;
  spatial.bottomRightCorner<3, 3>() = mp.inertia_o_kg_m2;
  inverse_spatial_inertia_ = spatial.inverse();
}

RigidBodyAcceleration RigidBody::acceleration(const RigidBodyState& s, const BodyWrench& w) const {
  const Eigen::Vector3d& omega = s.angular_velocity_rad_s;
  const Eigen::Vector3d& c = mass_.com_m;
  Vector6d rhs;
  rhs.head<3>() = w.force_n - mass_.mass_kg * omega.cross(omega.cross(c));
  rhs.tail<3>() = w.torque_nm - omega.cross(mass_.inertia_o_kg_m2 * omega);
  const Vector6d acc = inverse_spatial_inertia_ * rhs;
  return RigidBodyAcceleration{s.attitude * acc.head<3>(), acc.tail<3>()};
}

Eigen::Vector3d RigidBody::angularMomentumWorld(const RigidBodyState& s) const {
  // About the CoM: I_c = I_O - m(|c|²1 - c cᵀ) (parallel axis theorem).
  const Eigen::Vector3d& c = mass_.com_m;
  const Eigen::Matrix3d i_c =
      mass_.inertia_o_kg_m2 - mass_.mass_kg * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  return s.attitude * (i_c * s.angular_velocity_rad_s);
}

double RigidBody::kineticEnergy(const RigidBodyState& s) const {
  const Eigen::Vector3d& w = s.angular_velocity_rad_s;
  const Eigen::Vector3d v_com_body = s.attitude.conjugate() * s.velocity_m_s + w.cross(mass_.com_m);
  const Eigen::Vector3d& c = mass_.com_m;
  const Eigen::Matrix3d i_c =
      mass_.inertia_o_kg_m2 - mass_.mass_kg * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  return 0.5 * mass_.mass_kg * v_com_body.squaredNorm() + 0.5 * w.dot(i_c * w);
}

}  // namespace omnindt::sim
