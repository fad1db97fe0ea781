#pragma once
// The flight control cascade of a fully actuated vehicle: position P -> velocity PID ->
// (force, any attitude) and attitude P on the quaternion error -> rate PID -> torque.
// Force and attitude are independent: the position loop asks the allocator for a force in the
// body frame of whatever attitude the attitude loop holds, so the vehicle can push sideways or
// hold a pitched attitude without moving. Plain Eigen in and out; the module does the bus.
//
// Anti-windup: the allocator reports the wrench it could not produce. An integrator stops
// growing on an axis whose unallocated component points the way the integrator pushes.
// Filters: the rate loop flies on the filtered angular velocity and takes its D term from the
// filtered angular acceleration (the sensor pipeline's, PX4's IMU_GYRO/DGYRO_CUTOFF); the
// velocity loop's D term is the velocity derivative through a low-pass (PX4's MPC_VELD_LP).
// Limits: horizontal and vertical speed, acceleration, body rates, integrator magnitude.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "filters/Biquad.hpp"

namespace omnindt::control {

struct PositionGains {
  Eigen::Vector3d pos_p{1.2, 1.2, 1.5};    // (1/s)
  Eigen::Vector3d vel_p{3.0, 3.0, 4.0};    // (1/s)
  Eigen::Vector3d vel_i{2.0, 2.0, 2.0};    // (1/s^2)
  Eigen::Vector3d vel_d{0.1, 0.1, 0.0};    // (-), on the measured acceleration
  double max_speed_xy{2.0};                // (m/s)
  double max_speed_up{1.5};                // (m/s)
  double max_speed_down{1.0};              // (m/s)
  double max_accel_xy{5.0};                // (m/s^2)
  double max_accel_z{6.0};                 // (m/s^2)
  double integrator_limit{3.0};            // (m/s^2) per axis
  double velocity_derivative_cutoff_hz{5.0};  // low-pass of the velocity derivative for vel_d
};

struct AttitudeGains {
  Eigen::Vector3d att_p{6.0, 6.0, 3.0};    // (1/s)
  // Rate PID gains are per unit inertia (angular acceleration demanded); torque = J times it.
  Eigen::Vector3d rate_p{15.0, 15.0, 12.0};  // (rad/s^2 per rad/s)
  Eigen::Vector3d rate_i{20.0, 20.0, 10.0};  // (rad/s^2 per rad)
  Eigen::Vector3d rate_d{0.0, 0.0, 0.0};     // (-), on the filtered angular acceleration: virtual inertia, off
  Eigen::Vector3d max_rate{3.0, 3.0, 1.5};   // (rad/s)
  double integrator_limit{20.0};             // (rad/s^2) per axis
};

struct VehicleProperties {
  double mass_kg{6.4};
  Eigen::Vector3d inertia_kg_m2{0.29, 0.29, 0.35};
  double gravity{9.81};
};

// The estimate the cascade runs on (NED world, FRD body).
struct VehicleEstimate {
  Eigen::Vector3d position{Eigen::Vector3d::Zero()};
  Eigen::Vector3d velocity{Eigen::Vector3d::Zero()};
  Eigen::Quaterniond attitude{Eigen::Quaterniond::Identity()};  // body -> NED
  Eigen::Vector3d angular_velocity{Eigen::Vector3d::Zero()};   // body, filtered for control
  Eigen::Vector3d angular_acceleration{Eigen::Vector3d::Zero()};  // body, filtered: the rate loop's D term
};

// What to track. NaN components are unused (PX4 trajectory_setpoint semantics): position where
// finite, else velocity, plus acceleration feed-forward where finite.
struct Setpoint {
  Eigen::Vector3d position{Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN())};
  Eigen::Vector3d velocity{Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN())};
  Eigen::Vector3d acceleration{Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN())};
  Eigen::Quaterniond attitude{Eigen::Quaterniond::Identity()};  // desired body -> NED
  // In contact: a world-frame unit axis (the contact normal) along which the position loop's
  // and the velocity loop's feedback are each scaled by compliant_scale (position stiffness by
  // its square, damping by it). The wall, not the estimate, holds the base
  // there, and the arm's force loop owns the force: base motion driven by estimate noise along
  // it would become force error. Zero axis: none.
  Eigen::Vector3d compliant_axis{Eigen::Vector3d::Zero()};
  double compliant_scale{1.0};
  // In contact, measured by the arm against the surface (arm_contact_offset): the base's
  // displacement along compliant_axis since the contact loaded (+ along the axis) and its rate.
  // When contact_measured, the cascade flies on these along the axis instead of the estimate's
  // position and velocity there (0.06 mm and 0.3 mm/s from the truth in SITL against 1.2 mm and
  // 3.5 mm/s): the held point along the axis is where the base was when the contact loaded.
  bool contact_measured{false};
  double contact_offset_m{0.0};
  double contact_rate_m_s{0.0};
};

struct Output {
  Eigen::Vector3d force_body{Eigen::Vector3d::Zero()};   // N, body FRD
  Eigen::Vector3d torque_body{Eigen::Vector3d::Zero()};  // N m, body FRD
  Eigen::Vector3d velocity_setpoint{Eigen::Vector3d::Zero()};
  Eigen::Vector3d acceleration_setpoint{Eigen::Vector3d::Zero()};
  Eigen::Vector3d rate_setpoint{Eigen::Vector3d::Zero()};
  Eigen::Vector3d velocity_integral{Eigen::Vector3d::Zero()};
  Eigen::Vector3d rate_integral{Eigen::Vector3d::Zero()};
};

class OmniController {
 public:
  void setGains(const PositionGains &p, const AttitudeGains &a) {
    pos_ = p;
    att_ = a;
  }
  void setVehicle(const VehicleProperties &v) { vehicle_ = v; }
  const PositionGains &positionGains() const { return pos_; }
  const AttitudeGains &attitudeGains() const { return att_; }

  // One cycle. external_force/torque_body: known wrench acting on the body (the arm's reaction),
  // cancelled by feed-forward. unallocated: last allocator report (body, [F; M]) for anti-windup.
  // Returns false (and leaves `out` and the integrators alone) on non-finite input or dt <= 0.
  bool update(const VehicleEstimate &est, const Setpoint &sp, const Eigen::Vector3d &external_force_body,
              const Eigen::Vector3d &external_torque_body, const Eigen::Matrix<double, 6, 1> &unallocated, double dt,
              Output &out);

  void resetIntegrators() {
    vel_int_.setZero();
    rate_int_.setZero();
  }
  // The velocity derivative (vel_d term) restarts from the next estimate.
  void resetDerivative() { have_prev_velocity_ = false; }
  const Eigen::Vector3d &velocityIntegral() const { return vel_int_; }

 private:
  PositionGains pos_{};
  AttitudeGains att_{};
  VehicleProperties vehicle_{};
  Eigen::Vector3d vel_int_{Eigen::Vector3d::Zero()};
  Eigen::Vector3d rate_int_{Eigen::Vector3d::Zero()};
  Eigen::Vector3d prev_velocity_{Eigen::Vector3d::Zero()};
  bool have_prev_velocity_{false};
  double derivative_sample_hz_{0.0};
  filters::LowPassFilter2p<Eigen::Vector3d> velocity_derivative_;
};

// Rate setpoint from the attitude error, body frame: 2 K sign(w) vec(q^-1 q_sp), per axis.
Eigen::Vector3d attitudeRateSetpoint(const Eigen::Quaterniond &q, const Eigen::Quaterniond &q_sp,
                                       const Eigen::Vector3d &gain, const Eigen::Vector3d &max_rate);

}  // namespace omnindt::control
