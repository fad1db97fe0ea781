#pragma once
// Independent forward model for the allocation tests: the full nonlinear rotor model, written
// from the geometry without the Voliro variables. Each working rotor turns with its unit by
// alpha about the unit's tilt axis (through the pivot): thrust along the rotated -Z, applied at
// the rotated hub position, plus drag torque -spin * k_m * thrust along the thrust direction.

#include "allocation/AirframeGeometry.hpp"
#include "allocation/TiltRotorAllocator.hpp"

#include <Eigen/Geometry>

#include <array>

namespace omnindt::allocation::test {

inline Vector6d forwardWrench(const AirframeGeometry& geometry, RotorMask failed,
                              const std::array<double, kMaxRotors>& rotor_thrust_n,
                              const std::array<double, kMaxTiltUnits>& unit_angle_rad) {
  Vector6d wrench = Vector6d::Zero();
  for (int i = 0; i < geometry.rotor_count; ++i) {
    if (((failed >> i) & 1U) != 0U) continue;
    const RotorGeometry& rotor = geometry.rotors[i];
    const TiltUnitGeometry& unit = geometry.units[rotor.tilt_unit];
    const Eigen::AngleAxisd tilt(unit_angle_rad[rotor.tilt_unit], unit.tilt_axis.normalized());
    const Eigen::Vector3d thrust_direction = tilt * Eigen::Vector3d(0.0, 0.0, -1.0);
    const Eigen::Vector3d hub = unit.pivot_m + tilt * (rotor.position_m - unit.pivot_m);
    const Eigen::Vector3d force = rotor_thrust_n[i] * thrust_direction;
    wrench.head<3>() += force;
    wrench.tail<3>() += hub.cross(force) -
                        rotor.spin_direction * rotor.moment_ratio_m * rotor_thrust_n[i] * thrust_direction;
  }
  return wrench;
}

/// The wrench the actuators produce when they execute the normalised commands of `out`
/// (thrust-linear motors; speed-linear if `speed_linear`).
inline Vector6d wrenchFromCommands(const AirframeGeometry& geometry, RotorMask failed,
                                   const AllocatorOutput& out, bool speed_linear = false) {
  std::array<double, kMaxRotors> thrust{};
  std::array<double, kMaxTiltUnits> angle{};
  for (int i = 0; i < geometry.rotor_count; ++i) {
    const RotorGeometry& r = geometry.rotors[i];
    const double omega_max = r.max_speed_rad_s;
    const double k = r.thrust_efficiency * r.thrust_coefficient;
    const double c = out.motor_command[i];
    thrust[i] = speed_linear ? k * (c * omega_max) * (c * omega_max) : c * k * omega_max * omega_max;
  }
  for (int j = 0; j < geometry.unit_count; ++j) {
    const TiltUnitGeometry& u = geometry.units[j];
    angle[j] = u.servo_min_rad + 0.5 * (out.servo_command[j] + 1.0) * (u.servo_max_rad - u.servo_min_rad);
  }
  return forwardWrench(geometry, failed, thrust, angle);
}

}  // namespace omnindt::allocation::test
