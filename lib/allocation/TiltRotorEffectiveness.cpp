#include "allocation/TiltRotorEffectiveness.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

namespace omnindt::allocation {
namespace {

constexpr double kAxisTolerance = 1e-9;    // |a_z| for a unit axis
constexpr double kPlaneTolerance = 1e-6;   // m, rotor offset out of the (a, -Z) plane

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

ConfigureError checkRotor(const RotorGeometry& rotor, int unit_count) {
  if (!finite(rotor.position_m) || !std::isfinite(rotor.thrust_coefficient) ||
      !std::isfinite(rotor.moment_ratio_m) || !std::isfinite(rotor.thrust_efficiency) ||
      !std::isfinite(rotor.max_speed_rad_s) || !std::isfinite(rotor.min_thrust_n) ||
      !std::isfinite(rotor.thrust_share)) {
    return ConfigureError::kNonFinite;
  }
  if (rotor.tilt_unit < 0 || rotor.tilt_unit >= unit_count) return ConfigureError::kBadUnitIndex;
  if ((rotor.spin_direction != 1 && rotor.spin_direction != -1) || rotor.thrust_coefficient <= 0.0 ||
      rotor.thrust_efficiency <= 0.0 || rotor.max_speed_rad_s <= 0.0 || rotor.min_thrust_n < 0.0 ||
      rotor.thrust_share <= 0.0 || rotor.moment_ratio_m < 0.0) {
    return ConfigureError::kBadLimits;
  }
  const double thrust_max = rotor.thrust_efficiency * rotor.thrust_coefficient *
                            rotor.max_speed_rad_s * rotor.max_speed_rad_s;
  if (rotor.min_thrust_n >= thrust_max) return ConfigureError::kBadLimits;
  return ConfigureError::kOk;
}

ConfigureError checkUnit(const TiltUnitGeometry& unit) {
  if (!finite(unit.pivot_m) || !finite(unit.tilt_axis) || !std::isfinite(unit.angle_min_rad) ||
      !std::isfinite(unit.angle_max_rad) || !std::isfinite(unit.rate_limit_rad_s) ||
      !std::isfinite(unit.servo_min_rad) || !std::isfinite(unit.servo_max_rad)) {
    return ConfigureError::kNonFinite;
  }
  const double norm = unit.tilt_axis.norm();
  if (norm < 1e-9 || std::abs(unit.tilt_axis.z()) > kAxisTolerance * norm) {
    return ConfigureError::kBadTiltAxis;
  }
  // Angles stay within one atan2 branch so that the wrap to the previous angle is unambiguous.
  if (unit.angle_min_rad >= unit.angle_max_rad || unit.angle_min_rad < -std::numbers::pi ||
      unit.angle_max_rad > std::numbers::pi || unit.rate_limit_rad_s <= 0.0 ||
      unit.servo_min_rad >= unit.servo_max_rad) {
    return ConfigureError::kBadLimits;
  }
  return ConfigureError::kOk;
}

}  // namespace

const char* toString(ConfigureError error) {
  switch (error) {
    case ConfigureError::kOk: return "ok";
    case ConfigureError::kBadCount: return "rotor or unit count out of range";
    case ConfigureError::kBadUnitIndex: return "rotor refers to a missing tilt unit";
    case ConfigureError::kNonFinite: return "non-finite geometry value";
    case ConfigureError::kBadTiltAxis: return "tilt axis zero or not perpendicular to body Z";
    case ConfigureError::kRotorOffAxisPlane: return "rotor offset out of the tilt-axis/thrust plane";
    case ConfigureError::kBadLimits: return "inconsistent limits or coefficients";
    case ConfigureError::kUnitWithoutRotor: return "tilt unit without rotor";
  }
  return "unknown";
}

ConfigureError computeEffectiveness(const AirframeGeometry& geometry, RotorMask failed_rotors,
                                    Effectiveness& out) {
  if (geometry.rotor_count < 1 || geometry.rotor_count > kMaxRotors || geometry.unit_count < 1 ||
      geometry.unit_count > kMaxTiltUnits) {
    return ConfigureError::kBadCount;
  }
  for (int j = 0; j < geometry.unit_count; ++j) {
    if (const ConfigureError e = checkUnit(geometry.units[j]); e != ConfigureError::kOk) return e;
  }
  std::array<int, kMaxTiltUnits> rotors_per_unit{};
  for (int i = 0; i < geometry.rotor_count; ++i) {
    const RotorGeometry& rotor = geometry.rotors[i];
    if (const ConfigureError e = checkRotor(rotor, geometry.unit_count); e != ConfigureError::kOk) {
      return e;
    }
    const TiltUnitGeometry& unit = geometry.units[rotor.tilt_unit];
    const Eigen::Vector3d axis = unit.tilt_axis.normalized();
    const Eigen::Vector3d lateral = axis.cross(-Eigen::Vector3d::UnitZ());
    if (std::abs((rotor.position_m - unit.pivot_m).dot(lateral)) > kPlaneTolerance) {
      return ConfigureError::kRotorOffAxisPlane;
    }
    ++rotors_per_unit[rotor.tilt_unit];
  }
  for (int j = 0; j < geometry.unit_count; ++j) {
    if (rotors_per_unit[j] == 0) return ConfigureError::kUnitWithoutRotor;
  }

  Effectiveness e;
  e.rotor_count = geometry.rotor_count;
  e.unit_count = geometry.unit_count;
  std::array<double, kMaxTiltUnits> share_sum{};
  for (int i = 0; i < geometry.rotor_count; ++i) {
    const RotorGeometry& rotor = geometry.rotors[i];
    e.rotor_failed[i] = ((failed_rotors >> i) & 1U) != 0U;
    e.rotor_thrust_max_n[i] = rotor.thrust_efficiency * rotor.thrust_coefficient *
                              rotor.max_speed_rad_s * rotor.max_speed_rad_s;
    if (!e.rotor_failed[i]) share_sum[rotor.tilt_unit] += rotor.thrust_share;
  }

  const Eigen::Vector3d up = -Eigen::Vector3d::UnitZ();
  std::array<Eigen::Vector3d, kMaxTiltUnits> lever{};  // share-weighted lever point
  std::array<double, kMaxTiltUnits> drag{};             // share-weighted spin * k_m
  for (int j = 0; j < geometry.unit_count; ++j) {
    lever[j].setZero();
    e.units[j].active = share_sum[j] > 0.0;
    e.units[j].thrust_min_n = 0.0;
    e.units[j].thrust_max_n = e.units[j].active ? std::numeric_limits<double>::infinity() : 0.0;
    e.units[j].lateral_axis = geometry.units[j].tilt_axis.normalized().cross(up);
  }
  for (int i = 0; i < geometry.rotor_count; ++i) {
    if (e.rotor_failed[i]) continue;
    const RotorGeometry& rotor = geometry.rotors[i];
    const int j = rotor.tilt_unit;
    const TiltUnitGeometry& unit = geometry.units[j];
    const double share = rotor.thrust_share / share_sum[j];
    e.rotor_share[i] = share;
    TiltUnitModel& model = e.units[j];
    model.thrust_max_n = std::min(model.thrust_max_n, e.rotor_thrust_max_n[i] / share);
    model.thrust_min_n = std::max(model.thrust_min_n, rotor.min_thrust_n / share);
    // Only the offset along the tilt axis acts as a lever: the offset along the thrust
    // direction rotates with the unit and stays parallel to the force.
    const Eigen::Vector3d axis = unit.tilt_axis.normalized();
    const Eigen::Vector3d lever_point =
        unit.pivot_m + (rotor.position_m - unit.pivot_m).dot(axis) * axis;
    lever[j] += share * lever_point;
    drag[j] += share * rotor.spin_direction * rotor.moment_ratio_m;
  }
  for (int j = 0; j < geometry.unit_count; ++j) {
    if (!e.units[j].active) continue;
    if (e.units[j].thrust_min_n >= e.units[j].thrust_max_n) return ConfigureError::kBadLimits;
    const Eigen::Vector3d& lateral = e.units[j].lateral_axis;
    e.matrix.block<3, 1>(0, 2 * j) = up;
    e.matrix.block<3, 1>(3, 2 * j) = lever[j].cross(up) - drag[j] * up;
    e.matrix.block<3, 1>(0, 2 * j + 1) = lateral;
    e.matrix.block<3, 1>(3, 2 * j + 1) = lever[j].cross(lateral) - drag[j] * lateral;
  }
  out = e;
  return ConfigureError::kOk;
}

}  // namespace omnindt::allocation
