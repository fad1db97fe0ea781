#pragma once
// Airframe description for tilt-rotor allocation: where the rotors are, how they spin, which
// tilt unit carries them and the limits of motors and servos. Plain data, filled from
// parameters by the module; checked by computeEffectiveness().
//
// Frames and signs (body FRD, as PX4):
// - A tilt unit at angle alpha = 0 thrusts along body -Z (up).
// - Positive alpha is a right-hand rotation about the unit's tilt axis a, so the thrust
//   direction is t(alpha) = cos(alpha) * (-Z) + sin(alpha) * (a x -Z). For the reference octa
//   a points outward along the arm, and positive alpha pushes tangentially in +yaw direction.
// - spin_direction = +1: the rotor turns right-handed about its own thrust direction
//   (counter-clockwise seen from above at alpha = 0); its drag torque on the body is
//   -spin_direction * k_m * thrust along the thrust direction (+yaw for +1 at alpha = 0).

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <numbers>

namespace omnindt::allocation {

inline constexpr int kMaxRotors = 12;
inline constexpr int kMaxTiltUnits = 8;
inline constexpr int kMaxColumns = 2 * kMaxTiltUnits;

/// Bit i set: rotor i has failed (stopped, produces nothing).
using RotorMask = std::uint32_t;
/// Body wrench [Fx, Fy, Fz, Mx, My, Mz] in N and N·m, body FRD.
using Vector6d = Eigen::Matrix<double, 6, 1>;

struct RotorGeometry {
  /// Rotor hub at alpha = 0, body FRD [m]. Rotates with its unit about the tilt axis.
  Eigen::Vector3d position_m{0.0, 0.0, 0.0};
  int spin_direction{1};  ///< +1 or -1, see the file comment.
  /// k_f [N/(rad/s)^2]: thrust = thrust_efficiency * k_f * omega^2.
  double thrust_coefficient{9.84e-6};
  /// k_m [m]: drag torque magnitude / thrust.
  double moment_ratio_m{0.016};
  /// Coaxial efficiency: below 1 for a rotor working in its partner's wake (the lower one).
  double thrust_efficiency{1.0};
  double max_speed_rad_s{1100.0};
  double min_thrust_n{0.0};  ///< Idle thrust while armed [N].
  /// Relative share of its unit's thrust (equal shares split a coaxial pair equally).
  double thrust_share{1.0};
  int tilt_unit{0};  ///< Index of the tilt unit carrying this rotor.
};

struct TiltUnitGeometry {
  /// Any point of the tilt axis, body FRD [m].
  Eigen::Vector3d pivot_m{0.0, 0.0, 0.0};
  /// Tilt axis direction (normalised on use); must be perpendicular to body Z.
  Eigen::Vector3d tilt_axis{1.0, 0.0, 0.0};
  double angle_min_rad{-2.0};
  double angle_max_rad{2.0};
  double rate_limit_rad_s{std::numbers::pi};
  /// Servo command -1 at servo_min_rad, +1 at servo_max_rad (linear in angle).
  double servo_min_rad{-2.0};
  double servo_max_rad{2.0};
};

struct AirframeGeometry {
  int rotor_count{0};
  int unit_count{0};
  std::array<RotorGeometry, kMaxRotors> rotors{};
  std::array<TiltUnitGeometry, kMaxTiltUnits> units{};
};

/// The reference coaxial octa: arms at 45°, 135°, -135°, -45° (front-right, rear-right,
/// rear-left, front-left), one tilt servo per arm about the outward arm axis, rotors
/// 2j (upper, z = -0.05 m) and 2j+1 (lower, z = +0.05 m) of arm j counter-rotating.
AirframeGeometry makeReferenceCoaxialOcta(double lower_rotor_efficiency = 1.0);

/// A tilting hexa: 6 arms at 30° + k·60° of length arm_length_m, one rotor per tilt unit,
/// alternating spin. Exercises the 6×12 case with the same code.
AirframeGeometry makeTiltingHexa(double arm_length_m = 0.4);

}  // namespace omnindt::allocation
