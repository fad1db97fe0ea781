#include "simulation/VehicleParams.hpp"

#include <algorithm>
#include <cmath>

#include "simulation/Random.hpp"

namespace omnindt::sim {

PlantErrors PlantErrors::realistic() {
  PlantErrors e;
  e.thrust_coefficient = -0.03;         // props a little weaker than their datasheet
  e.thrust_coefficient_spread = 0.015;  // and not all alike
  e.mass = 0.03;                        // cables, couplant, screws nobody weighed
  e.com_offset_m = Eigen::Vector3d(0.006, -0.004, 0.010);
  e.inertia = 0.08;
  e.servo_time_constant_s = 0.02;  // the tilt servos lag their command ...
  e.servo_backlash_rad = 0.004;    // ... and have some play (0.23 deg)
  return e;
}

Expected<VehicleParams> plantFromDescription(const vehicle::VehicleDescription &d, const PlantErrors &e) {
  using R = Expected<VehicleParams>;
  const allocation::AirframeGeometry &g = d.geometry;
  if (d.frame != vehicle::Frame::kCoaxialOcta || g.rotor_count != kRotorCount || g.unit_count != kTiltUnitCount) {
    return R::failure("the simulator flies the coaxial octa (VEH_FRAME 0) only");
  }
  const bool finite_errors = std::isfinite(e.thrust_coefficient) && std::isfinite(e.thrust_coefficient_spread) &&
                             std::isfinite(e.mass) && e.com_offset_m.allFinite() && std::isfinite(e.inertia) &&
                             std::isfinite(e.servo_time_constant_s) && std::isfinite(e.servo_backlash_rad);
  if (!finite_errors || e.thrust_coefficient <= -0.5 || e.thrust_coefficient_spread < 0.0 ||
      e.thrust_coefficient_spread > 0.2 || e.mass <= -0.5 || e.inertia <= -0.5 || e.servo_time_constant_s < 0.0 ||
      e.servo_backlash_rad < 0.0) {
    return R::failure("plant errors out of range (relative errors > -50 %, spread <= 20 %, lag and backlash >= 0)");
  }
  VehicleParams p;
  Rng rng(e.seed * 7 + 5);
  for (int j = 0; j < kTiltUnitCount; ++j) {
    const allocation::TiltUnitGeometry &u = g.units[static_cast<size_t>(j)];
    TiltUnitParams &t = p.units[static_cast<size_t>(j)];
    t.pivot_m = u.pivot_m;
    t.tilt_axis = u.tilt_axis.normalized();
    t.angle_min_rad = u.angle_min_rad;
    t.angle_max_rad = u.angle_max_rad;
    t.rate_limit_rad_s = u.rate_limit_rad_s;
    t.servo_min_rad = u.servo_min_rad;
    t.servo_max_rad = u.servo_max_rad;
    t.time_constant_s = std::max(e.servo_time_constant_s, 1e-4);  // 0: as fast as one step allows
    t.backlash_rad = e.servo_backlash_rad;
  }
  for (int i = 0; i < kRotorCount; ++i) {
    const allocation::RotorGeometry &r = g.rotors[static_cast<size_t>(i)];
    RotorParams &q = p.rotors[static_cast<size_t>(i)];
    q.position_m = r.position_m;
    q.spin_direction = r.spin_direction;
    q.tilt_unit = r.tilt_unit;
    const double spread = std::clamp(e.thrust_coefficient_spread * rng.normal(), -0.3, 0.3);
    q.thrust_coefficient = r.thrust_coefficient * (1.0 + e.thrust_coefficient) * (1.0 + spread);
    q.moment_ratio_m = r.moment_ratio_m;
    q.thrust_efficiency = r.thrust_efficiency;
    q.max_speed_rad_s = r.max_speed_rad_s;
    q.time_constant_up_s = d.motor_tau_up_s;
    q.time_constant_down_s = d.motor_tau_down_s;
  }
  p.motor_mapping = d.motor_mapping == vehicle::MotorMapping::kSpeedLinear ? MotorCommandMapping::kSpeedLinear
                                                                           : MotorCommandMapping::kThrustLinear;
  p.mass_kg = d.mass_kg * (1.0 + e.mass);
  p.com_m = e.com_offset_m;
  p.inertia_kg_m2 = (d.inertia_kg_m2 * (1.0 + e.inertia)).asDiagonal();
  p.ground.gear_count = 4;
  p.ground.gear_points_m[0] = {0.25, 0.25, 0.25};
  p.ground.gear_points_m[1] = {-0.25, 0.25, 0.25};
  p.ground.gear_points_m[2] = {-0.25, -0.25, 0.25};
  p.ground.gear_points_m[3] = {0.25, -0.25, 0.25};
  if (const Status valid = validate(p); !valid) return R::failure(valid.error());
  return p;
}

VehicleParams makeReferenceOcta() {
  vehicle::DescriptionValues v;
  v.motor_mapping = static_cast<int>(vehicle::MotorMapping::kSpeedLinear);  // u = omega / omega_max
  PlantErrors ideal;
  ideal.servo_time_constant_s = 0.02;  // a servo that is not infinitely fast
  return plantFromDescription(vehicle::describe(v).value(), ideal).value();
}

namespace {
template <typename Derived>
bool finite(const Eigen::MatrixBase<Derived>& m) {
  return m.allFinite();
}
bool positive(double v) { return std::isfinite(v) && v > 0.0; }
}  // namespace

Status validate(const VehicleParams& p) {
  if (!positive(p.mass_kg)) return Status::failure("mass_kg must be finite and > 0");
  if (!finite(p.com_m) || !finite(p.inertia_kg_m2)) return Status::failure("com/inertia must be finite");
  if (p.inertia_kg_m2.diagonal().minCoeff() <= 0.0) return Status::failure("inertia diagonal must be > 0");
  if (!std::isfinite(p.gravity_m_s2)) return Status::failure("gravity must be finite");
  if (p.step_us == 0) return Status::failure("step_us must be > 0");
  for (const RotorParams& r : p.rotors) {
    if (!finite(r.position_m)) return Status::failure("rotor position must be finite");
    if (r.tilt_unit < 0 || r.tilt_unit >= kTiltUnitCount) return Status::failure("rotor tilt_unit out of range");
    if (r.spin_direction != 1 && r.spin_direction != -1) return Status::failure("spin_direction must be +1 or -1");
    if (!(r.thrust_coefficient >= 0.0) || !std::isfinite(r.thrust_coefficient) || !std::isfinite(r.moment_ratio_m) ||
        !(r.thrust_efficiency >= 0.0) || !std::isfinite(r.thrust_efficiency) ||
        !positive(r.max_speed_rad_s)) {
      return Status::failure("rotor coefficients must be finite, k_f >= 0, max_speed > 0");
    }
    if (!positive(r.time_constant_up_s) || !positive(r.time_constant_down_s)) {
      return Status::failure("rotor time constants must be > 0");
    }
  }
  for (const TiltUnitParams& u : p.units) {
    if (!finite(u.pivot_m) || !finite(u.tilt_axis) || u.tilt_axis.norm() < 1e-9) {
      return Status::failure("tilt axis must be finite, non-zero");
    }
    if (!(u.angle_min_rad <= u.angle_max_rad) || !std::isfinite(u.angle_min_rad) || !std::isfinite(u.angle_max_rad)) {
      return Status::failure("tilt range must be finite with min <= max");
    }
    if (!positive(u.rate_limit_rad_s) || !positive(u.time_constant_s)) {
      return Status::failure("servo rate/time constant must be > 0");
    }
    if (!(u.backlash_rad >= 0.0) || !std::isfinite(u.backlash_rad)) {
      return Status::failure("servo backlash must be >= 0");
    }
    if (!std::isfinite(u.servo_min_rad) || !std::isfinite(u.servo_max_rad)) {
      return Status::failure("servo mapping must be finite");
    }
  }
  if (!finite(p.drag.linear_n_s_m) || !finite(p.drag.quadratic_n_s2_m2) || !finite(p.drag.angular_nm_s_rad)) {
    return Status::failure("drag coefficients must be finite");
  }
  const GroundParams& g = p.ground;
  if (g.gear_count < 0 || g.gear_count > kMaxGearPoints) return Status::failure("gear_count out of range");
  for (int i = 0; i < g.gear_count; ++i) {
    if (!finite(g.gear_points_m[i])) return Status::failure("gear points must be finite");
  }
  if (!std::isfinite(g.ground_z_m) || !(g.stiffness_n_m >= 0.0) || !(g.damping_n_s_m >= 0.0) ||
      !(g.rebound_damping_n_s_m >= 0.0) || !std::isfinite(g.rebound_damping_n_s_m) || !(g.damping_depth_m >= 0.0) ||
      !std::isfinite(g.damping_depth_m) ||
      !(g.friction_coefficient >= 0.0) || !(g.friction_damping_n_s_m >= 0.0) || !std::isfinite(g.stiffness_n_m) ||
      !std::isfinite(g.damping_n_s_m) || !std::isfinite(g.friction_coefficient) ||
      !std::isfinite(g.friction_damping_n_s_m)) {
    return Status::failure("ground coefficients must be finite and >= 0");
  }
  return Status::success();
}

}  // namespace omnindt::sim
