#pragma once
// 6-DoF rigid body about a body-fixed reference point O (not necessarily the centre of mass),
// integrated with classical RK4 on (p, v, q, ω) and quaternion renormalisation after each step.
// Limits: mass properties are constant within a step; no flexible modes, no rotor gyroscopics.
//
// Frames (as PX4): world NED, body FRD. q rotates body vectors into world (v_w = q * v_b).
// Position/velocity are of O in world; angular velocity is in body.
//
// Why RK4: 4th order, so at 1 kHz and |ω| of a few rad/s the local error is ~(ω·dt)^5 and
// torque-free rotation keeps |L| and energy to ~1e-9 over minutes (tested); its stability
// region (|λ·dt| < 2.78) covers the stiff ground contact at the chosen stiffness, which a
// symplectic first-order scheme would not integrate as accurately. Cost: 4 wrench evaluations.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace omnindt::sim {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

struct RigidBodyState {
  Eigen::Vector3d position_m{Eigen::Vector3d::Zero()};       ///< O in world NED [m]
  Eigen::Vector3d velocity_m_s{Eigen::Vector3d::Zero()};     ///< of O, world NED [m/s]
  Eigen::Quaterniond attitude{Eigen::Quaterniond::Identity()};  ///< body FRD -> world NED
  Eigen::Vector3d angular_velocity_rad_s{Eigen::Vector3d::Zero()};  ///< body FRD [rad/s]
};

/// Total mass properties about the body origin O (body FRD).
struct MassProperties {
  double mass_kg{1.0};
  Eigen::Vector3d com_m{Eigen::Vector3d::Zero()};  ///< centre of mass in body [m]
  Eigen::Matrix3d inertia_o_kg_m2{Eigen::Matrix3d::Identity()};  ///< about O, body axes
};

/// Wrench about O: force and torque both in body FRD (the evaluator converts world forces).
struct BodyWrench {
  Eigen::Vector3d force_n{Eigen::Vector3d::Zero()};
  Eigen::Vector3d torque_nm{Eigen::Vector3d::Zero()};
};

/// Accelerations of the state: linear of O in world, angular in body.
struct RigidBodyAcceleration {
  Eigen::Vector3d linear_m_s2{Eigen::Vector3d::Zero()};
  Eigen::Vector3d angular_rad_s2{Eigen::Vector3d::Zero()};
};

class RigidBody {
public:
  RigidBody() { setMassProperties(MassProperties{}); }
  explicit RigidBody(const MassProperties& mp) { setMassProperties(mp); }

  /// Recomputes the inverse spatial inertia (one 6×6 inverse; call only when the mass changes).
  void setMassProperties(const MassProperties& mp);
  const MassProperties& massProperties() const { return mass_; }

  /// Newton-Euler about O with an offset CoM c (body):
  ///   m (a + ω̇×c + ω×(ω×c)) = F,   I_O ω̇ + ω×(I_O ω) + m c×a = M_O
  /// solved for (a_body, ω̇) with the precomputed inverse; returns a in world.
  RigidBodyAcceleration acceleration(const RigidBodyState& s, const BodyWrench& w) const;

  /// One RK4 step of length dt. wrench(state) -> BodyWrench about O, called 4 times.
  template <typename WrenchFn>
  void step(RigidBodyState& s, double dt, WrenchFn&& wrench) const {
    const Deriv k1 = derivative(s, wrench);
    const Deriv k2 = derivative(advance(s, k1, 0.5 * dt), wrench);
    const Deriv k3 = derivative(advance(s, k2, 0.5 * dt), wrench);
    const Deriv k4 = derivative(advance(s, k3, dt), wrench);
    const double h = dt / 6.0;
    s.position_m += h * (k1.dp + 2.0 * k2.dp + 2.0 * k3.dp + k4.dp);
    s.velocity_m_s += h * (k1.dv + 2.0 * k2.dv + 2.0 * k3.dv + k4.dv);
    s.attitude.coeffs() += h * (k1.dq + 2.0 * k2.dq + 2.0 * k3.dq + k4.dq);
    s.attitude.normalize();
    s.angular_velocity_rad_s += h * (k1.dw + 2.0 * k2.dw + 2.0 * k3.dw + k4.dw);
  }

  /// Angular momentum about the CoM in world and kinetic energy (for conservation tests).
  Eigen::Vector3d angularMomentumWorld(const RigidBodyState& s) const;
  double kineticEnergy(const RigidBodyState& s) const;

private:
  struct Deriv {
    Eigen::Vector3d dp, dv;
    Eigen::Vector4d dq;  // Eigen coeff order (x, y, z, w)
    Eigen::Vector3d dw;
  };

  static Eigen::Vector4d quaternionRate(const Eigen::Quaterniond& q, const Eigen::Vector3d& w_body) {
    // q̇ = ½ q ⊗ (0, ω_body)
    const Eigen::Quaterniond omega(0.0, w_body.x(), w_body.y(), w_body.z());
    return 0.5 * (q * omega).coeffs();
  }

  template <typename WrenchFn>
  Deriv derivative(const RigidBodyState& s, WrenchFn& wrench) const {
    const RigidBodyAcceleration acc = acceleration(s, wrench(s));
    return Deriv{s.velocity_m_s, acc.linear_m_s2, quaternionRate(s.attitude, s.angular_velocity_rad_s),
                 acc.angular_rad_s2};
  }

  static RigidBodyState advance(const RigidBodyState& s, const Deriv& d, double h) {
    RigidBodyState out;
    out.position_m = s.position_m + h * d.dp;
    out.velocity_m_s = s.velocity_m_s + h * d.dv;
    out.attitude.coeffs() = s.attitude.coeffs() + h * d.dq;
    out.attitude.normalize();  // stage attitudes feed rotations: keep them unit
    out.angular_velocity_rad_s = s.angular_velocity_rad_s + h * d.dw;
    return out;
  }

  MassProperties mass_;
  Matrix6d inverse_spatial_inertia_{Matrix6d::Identity()};
};

}  // namespace omnindt::sim
