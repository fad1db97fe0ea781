#pragma once
// Effectiveness of a tilt-rotor airframe in the Voliro variables (Kamel et al., RAM 2018):
// per tilt unit j, V_j = F_j cos(alpha_j) and L_j = F_j sin(alpha_j), so the body wrench is
// w = A u with a constant 6×2n matrix A (columns 2j: V_j, 2j+1: L_j).
// Limits: tilt axes perpendicular to body Z, and each rotor's offset from its tilt axis lies in
// the plane (axis, thrust direction), which keeps A exact; anything else is refused.

#include "allocation/AirframeGeometry.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>

namespace omnindt::allocation {

enum class ConfigureError : std::uint8_t {
  kOk = 0,
  kBadCount,          ///< rotor or unit count out of [1, kMax...]
  kBadUnitIndex,      ///< a rotor refers to a unit that does not exist
  kNonFinite,         ///< NaN or Inf anywhere in the geometry
  kBadTiltAxis,       ///< zero length or not perpendicular to body Z
  kRotorOffAxisPlane, ///< rotor offset from the tilt axis has a component along a x -Z
  kBadLimits,         ///< min >= max, negative rate, non-positive coefficient, |spin| != 1 ...
  kUnitWithoutRotor,  ///< a unit carries no rotor in the geometry
};

const char* toString(ConfigureError error);

struct TiltUnitModel {
  bool active{false};              ///< At least one working rotor.
  double thrust_min_n{0.0};        ///< Unit thrust range given the split over its rotors.
  double thrust_max_n{0.0};
  Eigen::Vector3d lateral_axis{};  ///< a x (-Z): thrust direction at alpha = +90°.
};

struct Effectiveness {
  int rotor_count{0};
  int unit_count{0};
  /// Columns beyond 2 * unit_count and those of inactive units are zero.
  Eigen::Matrix<double, 6, kMaxColumns> matrix{Eigen::Matrix<double, 6, kMaxColumns>::Zero()};
  std::array<TiltUnitModel, kMaxTiltUnits> units{};
  std::array<double, kMaxRotors> rotor_share{};        ///< Fraction of its unit's thrust; 0 if failed.
  std::array<double, kMaxRotors> rotor_thrust_max_n{}; ///< efficiency * k_f * omega_max^2.
  std::array<bool, kMaxRotors> rotor_failed{};
};

/// Builds A and the unit limits. The failed rotors' partners carry their whole unit, which adds
/// the survivors' unbalanced drag torque to the unit's columns. On error `out` is untouched.
ConfigureError computeEffectiveness(const AirframeGeometry& geometry, RotorMask failed_rotors,
                                    Effectiveness& out);

}  // namespace omnindt::allocation
