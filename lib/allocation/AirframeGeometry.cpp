#include "allocation/AirframeGeometry.hpp"

#include <cmath>

namespace omnindt::allocation {

AirframeGeometry makeReferenceCoaxialOcta(double lower_rotor_efficiency) {
  AirframeGeometry g;
  g.unit_count = 4;
  g.rotor_count = 8;
  constexpr double kPi = std::numbers::pi;
  const std::array<double, 4> arm_angles{kPi / 4.0, 3.0 * kPi / 4.0, -3.0 * kPi / 4.0, -kPi / 4.0};
  const double arm_length = 0.35 * std::numbers::sqrt2;  // rotors at (±0.35, ±0.35)
  for (int j = 0; j < 4; ++j) {
    const Eigen::Vector3d radial{std::cos(arm_angles[j]), std::sin(arm_angles[j]), 0.0};
    TiltUnitGeometry& unit = g.units[j];
    unit.pivot_m = arm_length * radial;
    unit.tilt_axis = radial;
    // Alternate the upper rotors' spin from arm to arm so that failures are symmetric.
    const int upper_spin = (j % 2 == 0) ? 1 : -1;
    for (int k = 0; k < 2; ++k) {
      RotorGeometry& rotor = g.rotors[2 * j + k];
      const bool lower = (k == 1);
      rotor.position_m = unit.pivot_m + Eigen::Vector3d{0.0, 0.0, lower ? 0.05 : -0.05};
      rotor.spin_direction = lower ? -upper_spin : upper_spin;
      rotor.thrust_efficiency = lower ? lower_rotor_efficiency : 1.0;
      rotor.tilt_unit = j;
    }
  }
  return g;
}

AirframeGeometry makeTiltingHexa(double arm_length_m) {
  AirframeGeometry g;
  g.unit_count = 6;
  g.rotor_count = 6;
  for (int j = 0; j < 6; ++j) {
    const double angle = std::numbers::pi / 6.0 + j * std::numbers::pi / 3.0;
    const Eigen::Vector3d radial{std::cos(angle), std::sin(angle), 0.0};
    g.units[j].pivot_m = arm_length_m * radial;
    g.units[j].tilt_axis = radial;
    RotorGeometry& rotor = g.rotors[j];
    rotor.position_m = arm_length_m * radial;
    rotor.spin_direction = (j % 2 == 0) ? 1 : -1;
    rotor.tilt_unit = j;
  }
  return g;
}

}  // namespace omnindt::allocation
