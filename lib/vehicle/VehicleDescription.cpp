#include "vehicle/VehicleDescription.hpp"

#include <cmath>
#include <string>

namespace omnindt::vehicle {
namespace {

bool positive(double v) { return std::isfinite(v) && v > 0.0; }

std::string fail(const char *what) { return std::string("vehicle description: ") + what; }

}  // namespace

Eigen::Isometry3d mountPose(const Eigen::Vector3d &p, const Eigen::Vector3d &rpy) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                   Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                      .toRotationMatrix();
  pose.translation() = p;
  return pose;
}

Expected<VehicleDescription> describe(const DescriptionValues &v) {
  using R = Expected<VehicleDescription>;
  if (v.frame != 0 && v.frame != 1) return R::failure(fail("frame must be 0 (coaxial octa) or 1 (tilting hexa)"));
  if (!positive(v.arm_length_m)) return R::failure(fail("arm length must be > 0"));
  if (!std::isfinite(v.coax_half_gap_m) || v.coax_half_gap_m < 0.0) return R::failure(fail("coaxial gap must be >= 0"));
  if (!positive(v.lower_rotor_efficiency) || v.lower_rotor_efficiency > 1.0) {
    return R::failure(fail("lower rotor efficiency must be in (0, 1]"));
  }
  if (!positive(v.thrust_coefficient) || !std::isfinite(v.moment_ratio_m) || v.moment_ratio_m < 0.0 ||
      !positive(v.max_rotor_speed_rad_s) || !std::isfinite(v.min_thrust_n) || v.min_thrust_n < 0.0) {
    return R::failure(fail("rotor constants must be finite, k_f > 0, k_m >= 0, omega_max > 0, min thrust >= 0"));
  }
  if (!positive(v.motor_tau_up_s) || !positive(v.motor_tau_down_s)) return R::failure(fail("motor time constants must be > 0"));
  if (v.motor_mapping != 0 && v.motor_mapping != 1) return R::failure(fail("motor map must be 0 or 1"));
  if (!std::isfinite(v.servo_min_rad) || !std::isfinite(v.servo_max_rad) || !(v.servo_min_rad < v.servo_max_rad) ||
      !positive(v.servo_rate_rad_s)) {
    return R::failure(fail("servo range must be finite with min < max, rate > 0"));
  }
  if (!positive(v.mass_kg)) return R::failure(fail("mass must be > 0"));
  if (!v.inertia_kg_m2.allFinite() || v.inertia_kg_m2.minCoeff() <= 0.0) return R::failure(fail("inertia must be > 0"));
  const Eigen::Vector3d &J = v.inertia_kg_m2;
  if (J.x() + J.y() < J.z() || J.y() + J.z() < J.x() || J.z() + J.x() < J.y()) {
    return R::failure(fail("inertia violates the triangle inequality (no rigid body has it)"));
  }
  if (!v.max_force_n.allFinite() || v.max_force_n.minCoeff() <= 0.0 || !v.max_torque_nm.allFinite() ||
      v.max_torque_nm.minCoeff() <= 0.0) {
    return R::failure(fail("normalisation scales must be > 0"));
  }
  if (!v.arm_mount_m.allFinite() || !v.arm_mount_rpy_rad.allFinite()) return R::failure(fail("arm mount must be finite"));
  if (!std::isfinite(v.battery_mass_kg) || v.battery_mass_kg < 0.0 || v.battery_mass_kg >= v.mass_kg) {
    return R::failure(fail("battery mass must be >= 0 and below the vehicle mass"));
  }
  if (!std::isfinite(v.battery_z_m) || !std::isfinite(v.battery_x_min_m) || !std::isfinite(v.battery_x_max_m) ||
      !(v.battery_x_min_m < v.battery_x_max_m) || !(v.battery_x0_m >= v.battery_x_min_m) ||
      !(v.battery_x0_m <= v.battery_x_max_m) || !positive(v.battery_rate_m_s)) {
    return R::failure(fail("carriage stroke must hold its neutral position, speed > 0"));
  }

  VehicleDescription d;
  d.frame = static_cast<Frame>(v.frame);
  const bool octa = d.frame == Frame::kCoaxialOcta;
  allocation::AirframeGeometry g =
      octa ? allocation::makeReferenceCoaxialOcta(v.lower_rotor_efficiency) : allocation::makeTiltingHexa(v.arm_length_m);
  for (int j = 0; j < g.unit_count; ++j) {
    allocation::TiltUnitGeometry &u = g.units[static_cast<size_t>(j)];
    u.pivot_m = v.arm_length_m * u.tilt_axis.normalized();
    u.angle_min_rad = u.servo_min_rad = v.servo_min_rad;
    u.angle_max_rad = u.servo_max_rad = v.servo_max_rad;
    u.rate_limit_rad_s = v.servo_rate_rad_s;
  }
  for (int i = 0; i < g.rotor_count; ++i) {
    allocation::RotorGeometry &r = g.rotors[static_cast<size_t>(i)];
    const allocation::TiltUnitGeometry &u = g.units[static_cast<size_t>(r.tilt_unit)];
    const double dz = octa ? (r.position_m.z() < 0.0 ? -v.coax_half_gap_m : v.coax_half_gap_m) : 0.0;
    r.position_m = u.pivot_m + Eigen::Vector3d(0.0, 0.0, dz);
    r.thrust_coefficient = v.thrust_coefficient;
    r.moment_ratio_m = v.moment_ratio_m;
    r.max_speed_rad_s = v.max_rotor_speed_rad_s;
    r.min_thrust_n = v.min_thrust_n;
  }
  d.geometry = g;
  d.motor_tau_up_s = v.motor_tau_up_s;
  d.motor_tau_down_s = v.motor_tau_down_s;
  d.motor_mapping = static_cast<MotorMapping>(v.motor_mapping);
  d.mass_kg = v.mass_kg;
  d.inertia_kg_m2 = v.inertia_kg_m2;
  d.wrench_scale.max_force_n = v.max_force_n;
  d.wrench_scale.max_torque_nm = v.max_torque_nm;
  d.arm_mount = mountPose(v.arm_mount_m, v.arm_mount_rpy_rad);
  d.battery = BatteryCarriage{v.battery_mass_kg, v.battery_x0_m, v.battery_z_m,
                              v.battery_x_min_m, v.battery_x_max_m, v.battery_rate_m_s};
  return d;
}

}  // namespace omnindt::vehicle
