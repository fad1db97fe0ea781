#pragma once

// Battery balancer law: the 1.75 kg battery rides a carriage along body X and follows
// x_batt = x0 + K·(x_g − x_g,ref), with x_g the arm centre of mass along body X, within the
// carriage stroke and speed. K = −m_arm / m_battery cancels the arm's first moment about the
// body origin exactly while inside the stroke. Also gives the residual gravity torque about the
// body origin (for the attitude controller's feed-forward):
//   τ = [m_arm (c_arm − c_ref) + m_batt (x_batt − x0) e_x] × g_body.
// Limits: quasi-static (no carriage or arm inertial forces); the carriage's own y, z offset is
// part of the airframe balance, not of this law.

#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "util/Expected.hpp"

namespace omnindt::arm {

struct BalancerConfig {
  double arm_mass_kg{1.5};                                       // [kg] (from the arm model)
  double battery_mass_kg{1.75};                                  // [kg]
  double gain{-1.5 / 1.75};                                      // K [-]; balancingGain() gives the exact value
  double neutral_position_m{0.0};                                // x0: carriage position balancing the airframe [m]
  Eigen::Vector3d arm_reference_com_m{Eigen::Vector3d::Zero()};  // arm CoM (body) at which x0 balances [m]
  double stroke_min_m{-0.30};                                    // carriage travel, body X [m]
  double stroke_max_m{0.20};                                     // [m]
  double max_speed_m_s{0.25};                                    // [m/s]
};

// Refused with the first problem found.
Status validate(const BalancerConfig &config);

struct BalancerOutput {
  double position{0.0};         // carriage setpoint [m]
  double target{0.0};           // unlimited x0 + K x_g [m]
  bool stroke_limited{false};
  bool speed_limited{false};
  bool hold{false};                                             // input rejected
  Eigen::Vector3d residual_torque_nm{Eigen::Vector3d::Zero()};  // about the body origin, body frame [N m]
  double residual_moment_kg_m{0.0};                             // first moment along X left over [kg m]
};

class BatteryBalancer {
public:
  explicit BatteryBalancer(const BalancerConfig &config);
  static double balancingGain(double arm_mass_kg, double battery_mass_kg) { return -arm_mass_kg / battery_mass_kg; }
  Status setConfig(const BalancerConfig &config);
  void reset(double carriage_position_m);
  // arm_com_body_m: arm centre of mass in the body frame; gravity_body_m_s2: gravity acceleration
  // in the body frame; dt [s].
  const BalancerOutput &update(const Eigen::Vector3d &arm_com_body_m, const Eigen::Vector3d &gravity_body_m_s2,
                               double dt);

private:
  BalancerConfig config_;
  double position_{0.0};
  BalancerOutput out_;
};

}  // namespace omnindt::arm
