#pragma once
// The vehicle, described once: the airframe file's VEH_* values turned into the geometry, the
// rotor and servo constants, the motor command map, the mass properties, the normalisation of
// the thrust/torque setpoints, where the arm is bolted on and the battery carriage. Every
// consumer derives what it needs from this one description: tilt_allocator (the allocation
// geometry), omni_control (mass, inertia, normalisation), the simulator and arm_sim (the plant,
// which deviates from it only through explicit SIM_* errors) and the arm modules (mounting).
//
// Conventions: body FRD, SI units; the geometry's signs are those of
// allocation/AirframeGeometry.hpp (tilt angle, spin direction).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <numbers>

#include "allocation/AirframeGeometry.hpp"
#include "allocation/WrenchNormalisation.hpp"
#include "util/Expected.hpp"

namespace omnindt::vehicle {

enum class Frame : std::uint8_t { kCoaxialOcta = 0, kTiltingHexa = 1 };

/// What a motor command in [0, 1] means (one meaning for the allocator and the ESCs).
enum class MotorMapping : std::uint8_t {
  kThrustLinear = 0,  ///< command = F / F_max (the ESC linearises: omega = sqrt(u) omega_max)
  kSpeedLinear = 1,   ///< command = omega / omega_max
};

/// The airframe file's numbers, one field per VEH_* parameter.
struct DescriptionValues {
  int frame{0};
  double arm_length_m{0.35 * std::numbers::sqrt2};  ///< tilt axes through (±0.35, ±0.35)
  double coax_half_gap_m{0.05};
  double lower_rotor_efficiency{1.0};
  double thrust_coefficient{9.84e-6};  ///< k_f [N/(rad/s)^2]
  double moment_ratio_m{0.016};        ///< k_m [m]
  double max_rotor_speed_rad_s{1100.0};
  double min_thrust_n{0.0};
  double motor_tau_up_s{0.0125};
  double motor_tau_down_s{0.025};
  int motor_mapping{0};
  double servo_min_rad{-2.0};
  double servo_max_rad{2.0};
  double servo_rate_rad_s{std::numbers::pi};
  double mass_kg{6.4};
  Eigen::Vector3d inertia_kg_m2{0.29, 0.29, 0.35};  ///< principal, about the CoM
  Eigen::Vector3d max_force_n{60.0, 60.0, 100.0};
  Eigen::Vector3d max_torque_nm{10.0, 10.0, 10.0};
  Eigen::Vector3d arm_mount_m{0.1, 0.0, 0.12};
  Eigen::Vector3d arm_mount_rpy_rad{0.0, 0.0, 0.0};
  double battery_mass_kg{1.75};
  double battery_x0_m{-0.314};
  double battery_z_m{-0.06};
  double battery_x_min_m{-0.45};
  double battery_x_max_m{0.05};
  double battery_rate_m_s{0.25};
};

struct BatteryCarriage {
  double mass_kg{1.75};
  double neutral_x_m{-0.314};  ///< balances the airframe with the arm at home; where it parks
  double z_m{-0.06};
  double x_min_m{-0.45};
  double x_max_m{0.05};
  double rate_m_s{0.25};
};

struct VehicleDescription {
  Frame frame{Frame::kCoaxialOcta};
  allocation::AirframeGeometry geometry{};  ///< rotors, tilt units, their limits
  double motor_tau_up_s{0.0125};
  double motor_tau_down_s{0.025};
  MotorMapping motor_mapping{MotorMapping::kThrustLinear};
  double mass_kg{6.4};  ///< everything that flies, arm and batteries included
  Eigen::Vector3d inertia_kg_m2{0.29, 0.29, 0.35};  ///< principal, about the CoM (arm home)
  allocation::WrenchScale wrench_scale{};           ///< normalised thrust/torque <-> N, N m
  Eigen::Isometry3d arm_mount{Eigen::Isometry3d::Identity()};  ///< arm base frame in body
  BatteryCarriage battery{};
};

/// Builds and checks the description; a refusal names the offending value.
Expected<VehicleDescription> describe(const DescriptionValues &values);

/// Arm base frame in the body: translation and roll-pitch-yaw (ZYX, as PX4 Euler angles).
Eigen::Isometry3d mountPose(const Eigen::Vector3d &position_m, const Eigen::Vector3d &roll_pitch_yaw_rad);

}  // namespace omnindt::vehicle
