#include "simulation/VehicleParams.hpp"

#include <cmath>

namespace omnindt::sim {

VehicleParams makeReferenceOcta() {
  VehicleParams p;
  constexpr double kPi = std::numbers::pi;
  const std::array<double, 4> arm_angles{kPi / 4.0, 3.0 * kPi / 4.0, -3.0 * kPi / 4.0, -kPi / 4.0};
  const double arm_length = 0.35 * std::numbers::sqrt2;
  for (int j = 0; j < kTiltUnitCount; ++j) {
    const Eigen::Vector3d radial{std::cos(arm_angles[j]), std::sin(arm_angles[j]), 0.0};
    TiltUnitParams& unit = p.units[j];
    unit.pivot_m = arm_length * radial;
    unit.tilt_axis = radial;
    const int upper_spin = (j % 2 == 0) ? 1 : -1;
    for (int k = 0; k < 2; ++k) {
      RotorParams& r = p.rotors[2 * j + k];
      const bool lower = (k == 1);
      r.position_m = unit.pivot_m + Eigen::Vector3d{0.0, 0.0, lower ? 0.05 : -0.05};
      r.spin_direction = lower ? -upper_spin : upper_spin;
      r.tilt_unit = j;
    }
  }
  p.ground.gear_count = 4;
  p.ground.gear_points_m[0] = {0.25, 0.25, 0.25};
  p.ground.gear_points_m[1] = {-0.25, 0.25, 0.25};
  p.ground.gear_points_m[2] = {-0.25, -0.25, 0.25};
  p.ground.gear_points_m[3] = {0.25, -0.25, 0.25};
  return p;
}

namespace {
template <typename Derived>
bool finite(const Eigen::MatrixBase<Derived>& m) {
  return m.allFinite();
}
bool positive(double v) { return std::isfinite(v) && v > 0.0; }
}  // namespace

const char* validate(const VehicleParams& p) {
  if (!positive(p.mass_kg)) return "mass_kg must be finite and > 0";
  if (!finite(p.com_m) || !finite(p.inertia_kg_m2)) return "com/inertia must be finite";
  if (p.inertia_kg_m2.diagonal().minCoeff() <= 0.0) return "inertia diagonal must be > 0";
  if (!std::isfinite(p.gravity_m_s2)) return "gravity must be finite";
  if (p.step_us == 0) return "step_us must be > 0";
  for (const RotorParams& r : p.rotors) {
    if (!finite(r.position_m)) return "rotor position must be finite";
    if (r.tilt_unit < 0 || r.tilt_unit >= kTiltUnitCount) return "rotor tilt_unit out of range";
    if (r.spin_direction != 1 && r.spin_direction != -1) return "spin_direction must be +1 or -1";
    if (!(r.thrust_coefficient >= 0.0) || !std::isfinite(r.thrust_coefficient) || !std::isfinite(r.moment_ratio_m) ||
        !(r.thrust_efficiency >= 0.0) || !std::isfinite(r.thrust_efficiency) ||
        !positive(r.max_speed_rad_s)) {
      return "rotor coefficients must be finite, k_f >= 0, max_speed > 0";
    }
    if (!positive(r.time_constant_up_s) || !positive(r.time_constant_down_s)) return "rotor time constants must be > 0";
  }
  for (const TiltUnitParams& u : p.units) {
    if (!finite(u.pivot_m) || !finite(u.tilt_axis) || u.tilt_axis.norm() < 1e-9) return "tilt axis must be finite, non-zero";
    if (!(u.angle_min_rad <= u.angle_max_rad) || !std::isfinite(u.angle_min_rad) || !std::isfinite(u.angle_max_rad)) {
      return "tilt range must be finite with min <= max";
    }
    if (!positive(u.rate_limit_rad_s) || !positive(u.time_constant_s)) return "servo rate/time constant must be > 0";
    if (!std::isfinite(u.servo_min_rad) || !std::isfinite(u.servo_max_rad)) return "servo mapping must be finite";
  }
  if (!finite(p.drag.linear_n_s_m) || !finite(p.drag.quadratic_n_s2_m2) || !finite(p.drag.angular_nm_s_rad)) {
    return "drag coefficients must be finite";
  }
  const GroundParams& g = p.ground;
  if (g.gear_count < 0 || g.gear_count > kMaxGearPoints) return "gear_count out of range";
  for (int i = 0; i < g.gear_count; ++i) {
    if (!finite(g.gear_points_m[i])) return "gear points must be finite";
  }
  if (!std::isfinite(g.ground_z_m) || !(g.stiffness_n_m >= 0.0) || !(g.damping_n_s_m >= 0.0) ||
      !(g.rebound_damping_n_s_m >= 0.0) || !std::isfinite(g.rebound_damping_n_s_m) || !(g.damping_depth_m >= 0.0) ||
      !std::isfinite(g.damping_depth_m) ||
      !(g.friction_coefficient >= 0.0) || !(g.friction_damping_n_s_m >= 0.0) || !std::isfinite(g.stiffness_n_m) ||
      !std::isfinite(g.damping_n_s_m) || !std::isfinite(g.friction_coefficient) ||
      !std::isfinite(g.friction_damping_n_s_m)) {
    return "ground coefficients must be finite and >= 0";
  }
  return nullptr;
}

}  // namespace omnindt::sim
