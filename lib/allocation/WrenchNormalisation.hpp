#pragma once
// PX4 normalised setpoints <-> SI wrench. vehicle_thrust_setpoint.xyz and
// vehicle_torque_setpoint.xyz are body FRD in [-1, 1]; each axis is scaled by its own maximum
// (an omnidirectional frame has different authority per axis, so no common scale). Hover for a
// multicopter is thrust z = -hover_thrust. Values outside [-1, 1] are clamped; NaN passes
// through so that allocate() rejects it.

#include "allocation/AirframeGeometry.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>

namespace omnindt::allocation {

struct WrenchScale {
  Eigen::Vector3d max_force_n{60.0, 60.0, 90.0};    ///< N at normalised thrust ±1, per body axis
  Eigen::Vector3d max_torque_nm{8.0, 8.0, 4.0};     ///< N·m at normalised torque ±1, per body axis
};

inline double clampUnit(double value) { return std::isnan(value) ? value : std::clamp(value, -1.0, 1.0); }

inline Vector6d wrenchFromNormalised(const Eigen::Vector3d& thrust_normalised,
                                     const Eigen::Vector3d& torque_normalised, const WrenchScale& scale) {
  Vector6d wrench;
  for (int axis = 0; axis < 3; ++axis) {
    wrench(axis) = clampUnit(thrust_normalised(axis)) * scale.max_force_n(axis);
    wrench(3 + axis) = clampUnit(torque_normalised(axis)) * scale.max_torque_nm(axis);
  }
  return wrench;
}

/// Inverse, e.g. to report the unallocated wrench to PX4-style controllers (not clamped).
inline void normalisedFromWrench(const Vector6d& wrench, const WrenchScale& scale,
                                 Eigen::Vector3d& thrust_normalised, Eigen::Vector3d& torque_normalised) {
  thrust_normalised = wrench.head<3>().cwiseQuotient(scale.max_force_n);
  torque_normalised = wrench.tail<3>().cwiseQuotient(scale.max_torque_nm);
}

}  // namespace omnindt::allocation
