#pragma once
// The simulated coaxial tilting octa as plain data (SI units, body FRD). It is derived from the
// vehicle description (lib/vehicle, the airframe's VEH_* values) by plantFromDescription(), and
// differs from it only through the explicit PlantErrors (SIM_* parameters): a real vehicle never
// is its description, so no controller should ever fly a perfect plant.
//
// Conventions (identical to lib/allocation/AirframeGeometry.hpp so the allocator's model and
// the simulated plant agree by construction):
// - Tilt unit j rotates its rotors about tilt_axis (unit vector from the body centre to the arm,
//   in the body XY plane) through pivot_m. alpha = 0: thrust along body -Z (up). Positive alpha
//   is a right-hand rotation about tilt_axis: t(alpha) = cos(alpha)(-Z) + sin(alpha)(a x -Z),
//   i.e. for the outward arm axes of the octa, +alpha pushes tangentially in the +yaw direction.
// - Rotor i thrust = thrust_efficiency * k_f * omega^2 along t(alpha) at the tilted hub; drag
//   torque on the body = -spin_direction * k_m * thrust along t(alpha). spin_direction = +1 is
//   right-handed about the thrust direction (CCW seen from above at alpha = 0) -> +yaw torque.
// - Motor command u in [0, 1] -> omega_cmd = u * max_speed (speed-linear, the default, as PX4
//   SITL's Gazebo motor model) or sqrt(u) * max_speed (thrust-linear, an ESC with thrust
//   linearisation); NaN -> stop (omega_cmd = 0, PX4's "disarmed/stopped" value).
// - Servo command s in [-1, 1] -> angle target servo_min + (s + 1)/2 (servo_max - servo_min),
//   then clamped to the mechanical range [angle_min, angle_max] (as the allocator's mapping).

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <numbers>

#include "util/Expected.hpp"
#include "vehicle/VehicleDescription.hpp"

namespace omnindt::sim {

inline constexpr int kRotorCount = 8;
inline constexpr int kTiltUnitCount = 4;
inline constexpr int kMaxGearPoints = 8;

struct RotorParams {
  Eigen::Vector3d position_m{Eigen::Vector3d::Zero()};  ///< hub at alpha = 0, body FRD [m]
  int spin_direction{1};                                 ///< +1 / -1, see file comment
  int tilt_unit{0};
  double thrust_coefficient{9.84e-6};  ///< k_f [N/(rad/s)^2]
  double moment_ratio_m{0.016};        ///< k_m [m]: drag torque / thrust
  double thrust_efficiency{1.0};       ///< < 1 for a rotor in its partner's wake
  double max_speed_rad_s{1100.0};
  double time_constant_up_s{0.0125};    ///< first-order lag while speeding up
  double time_constant_down_s{0.025};   ///< and while slowing down (no active braking)
};

struct TiltUnitParams {
  Eigen::Vector3d pivot_m{Eigen::Vector3d::Zero()};     ///< a point of the tilt axis, body [m]
  Eigen::Vector3d tilt_axis{Eigen::Vector3d::UnitX()};  ///< normalised on use, ⟂ body Z
  double angle_min_rad{-2.0};  ///< mechanical range
  double angle_max_rad{2.0};
  double rate_limit_rad_s{std::numbers::pi};
  double time_constant_s{0.02};  ///< first-order response before the rate limit (assumed value)
  double backlash_rad{0.0};      ///< dead band of the gear train: the output lags a reversal by this
  double servo_min_rad{-2.0};    ///< angle at command -1
  double servo_max_rad{2.0};     ///< angle at command +1
};

/// Body aerodynamics at O on the air-relative velocity in body axes, per axis:
/// F = -linear ∘ v - quadratic ∘ |v| ∘ v;  M = -angular ∘ ω.
struct DragParams {
  Eigen::Vector3d linear_n_s_m{Eigen::Vector3d::Constant(0.25)};
  Eigen::Vector3d quadratic_n_s2_m2{Eigen::Vector3d::Constant(0.15)};
  Eigen::Vector3d angular_nm_s_rad{Eigen::Vector3d::Constant(0.01)};
};

/// Ground plane at world z = ground_z_m (NED: z >= ground_z_m is under ground). Each gear point
/// is a unilateral spring-damper (normal force >= 0, never pulls) with Coulomb friction
/// regularised by a viscous slope (so it creeps at F/friction_damping under a sideways force).
/// Like an oleo strut it damps extension harder than compression: a linear spring-damper that
/// cannot pull lets go while still moving up and hops; heavy rebound damping makes the return
/// quasi-static (no hop after a 1 m drop). Damping ramps in over damping_depth_m so the force
/// is continuous at touchdown (no acceleration spike at first contact).
struct GroundParams {
  bool enabled{true};
  double ground_z_m{0.0};
  int gear_count{4};
  std::array<Eigen::Vector3d, kMaxGearPoints> gear_points_m{};  ///< feet, body FRD [m]
  double stiffness_n_m{2.0e4};      ///< per point
  double damping_n_s_m{400.0};          ///< per point, compressing; ≈ critical for 4 feet
  double rebound_damping_n_s_m{1200.0};  ///< per point, extending
  double damping_depth_m{0.0005};        ///< full damping beyond this depth (< static deflection)
  double friction_coefficient{0.8};
  double friction_damping_n_s_m{600.0};  ///< per point; slope of the regularised friction
};

enum class MotorCommandMapping {
  kSpeedLinear,   ///< omega_cmd = u * max_speed
  kThrustLinear,  ///< omega_cmd = sqrt(u) * max_speed, so steady thrust is u * k_f * max_speed^2
};

struct VehicleParams {
  /// The whole vehicle at its reference configuration, including the moving parts that are
  /// attached with VehicleModel::setMovingPart (arm, batteries): they are taken out of the base
  /// at their first attachment. Bodies attached with setAttachedBody add to it.
  double mass_kg{6.4};
  Eigen::Vector3d com_m{Eigen::Vector3d::Zero()};  ///< CoM in body [m]
  Eigen::Matrix3d inertia_kg_m2{Eigen::Vector3d(0.29, 0.29, 0.35).asDiagonal()};  ///< about the CoM
  double gravity_m_s2{9.80665};
  std::uint32_t step_us{1000};  ///< fixed integration step [µs]
  MotorCommandMapping motor_mapping{MotorCommandMapping::kSpeedLinear};
  std::array<RotorParams, kRotorCount> rotors{};
  std::array<TiltUnitParams, kTiltUnitCount> units{};
  DragParams drag{};
  GroundParams ground{};
};

/// How the simulated vehicle differs from its description (SIM_* parameters). Relative errors
/// are fractions (0.03 = 3 % more than described).
struct PlantErrors {
  double thrust_coefficient{0.0};         ///< k_f error common to all rotors
  double thrust_coefficient_spread{0.0};  ///< σ of an extra per-rotor k_f error (seeded)
  double mass{0.0};
  Eigen::Vector3d com_offset_m{Eigen::Vector3d::Zero()};
  double inertia{0.0};                   ///< on each principal moment
  double servo_time_constant_s{0.0};     ///< tilt servo lag (the description assumes none)
  double servo_backlash_rad{0.0};
  std::uint64_t seed{1};

  /// Realistic non-zero defaults (the SIM_* parameter defaults): a vehicle built to the
  /// description, weighed and balanced with ordinary care.
  static PlantErrors realistic();
};

/// The plant for a description: the same geometry, rotor/servo constants, motor map and mass
/// properties, plus the errors; four feet at (±0.25, ±0.25, +0.25). Fails for a frame the
/// simulator does not model (it flies the coaxial octa) or when the errors make it unphysical.
Expected<VehicleParams> plantFromDescription(const vehicle::VehicleDescription &description,
                                             const PlantErrors &errors);

/// The default description's octa (DESIGN.md §1) without errors, speed-linear motor commands and
/// a 20 ms servo lag (the library tests' plant): arms at 45°, 135°, -135°, -45°
/// (front-right, rear-right, rear-left, front-left), rotor 2j upper (z = -0.05), 2j+1 lower
/// (z = +0.05) of arm j, counter-rotating (allocation::makeReferenceCoaxialOcta's numbering).
VehicleParams makeReferenceOcta();

/// Refused with what is wrong (non-finite, non-positive mass/step/time constant…) unless usable.
Status validate(const VehicleParams& params);

}  // namespace omnindt::sim
