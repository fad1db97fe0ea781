#pragma once
// The simulated vehicle: rigid body (RigidBody, RK4) + 8 lagged rotors + 4 rate-limited tilt
// servos + gravity, body drag, wind, ground contact, external wrenches and attached point masses.
// Limits: no rotor gyroscopics/inflow/ground effect, only gear points touch the ground, attached
// bodies are quasi-static (their relative motion adds no momentum: pass reactions as wrenches).
//
// Frames: world NED, body FRD; the state is that of the body origin O (the airframe's geometric
// centre, where the IMU sits). Command mappings and the tilt sign: see VehicleParams.hpp.
// step() is allocation-free and deterministic (wind seeded); time is integer microseconds.

#include "simulation/RigidBody.hpp"
#include "simulation/VehicleParams.hpp"
#include "simulation/Wind.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <limits>

namespace omnindt::sim {

inline constexpr int kMaxExternalWrenches = 4;
/// A moving part is re-attached only once it moved by more than this (CoM, inertia entries).
inline constexpr double kPartTolerance_m = 1e-4;
inline constexpr double kPartInertiaTolerance = 1e-5;
inline constexpr int kMaxAttachedBodies = 4;

/// Inputs of one step, in the normalised units of ActuatorMotors / ActuatorServos.
struct ActuatorCommand {
  /// [0, 1] -> omega_cmd = u * max_speed; NaN = stop. Values outside [0, 1] are clamped.
  std::array<double, kRotorCount> motors;
  /// [-1, 1] over [servo_min, servo_max]; non-finite = hold the previous target (counted).
  std::array<double, kTiltUnitCount> servos;

  ActuatorCommand() {
    motors.fill(std::numeric_limits<double>::quiet_NaN());
    servos.fill(0.0);
  }
};

enum class WrenchFrame { kWorld, kBody };

/// A force (and pure torque) applied at a body-fixed point, expressed in world NED or body FRD.
struct ExternalWrench {
  Eigen::Vector3d force_n{Eigen::Vector3d::Zero()};
  Eigen::Vector3d torque_nm{Eigen::Vector3d::Zero()};  ///< pure couple, same frame as the force
  Eigen::Vector3d point_body_m{Eigen::Vector3d::Zero()};  ///< application point, body FRD
  WrenchFrame frame{WrenchFrame::kWorld};
};

/// A body rigidly attached at a (changeable) CoM offset: adds mass, moves the total CoM,
/// adds inertia (its own about its CoM + parallel axis) and its weight acts at its CoM.
struct AttachedBody {
  double mass_kg{0.0};
  Eigen::Vector3d com_body_m{Eigen::Vector3d::Zero()};
  Eigen::Matrix3d inertia_com_kg_m2{Eigen::Matrix3d::Zero()};  ///< about its own CoM, body axes
};

/// Ground truth after the last step (all at the current time).
struct VehicleTruth {
  std::uint64_t time_us{0};
  RigidBodyState body{};  ///< p, v of O (NED), q body->NED, ω body
  Eigen::Vector3d acceleration_ned_m_s2{Eigen::Vector3d::Zero()};   ///< of O, inertial
  Eigen::Vector3d angular_acceleration_rad_s2{Eigen::Vector3d::Zero()};  ///< body
  /// What an ideal accelerometer at O reads: R^T (a - g), body FRD; (0, 0, -g) at rest.
  Eigen::Vector3d specific_force_body_m_s2{Eigen::Vector3d::Zero()};
  Eigen::Vector3d wind_ned_m_s{Eigen::Vector3d::Zero()};  ///< wind held over the last step
  Eigen::Vector3d ground_force_ned_n{Eigen::Vector3d::Zero()};  ///< sum over gear points
  int gear_contacts{0};                                         ///< feet with penetration > 0
  std::array<double, kRotorCount> rotor_speed_rad_s{};
  std::array<double, kRotorCount> rotor_thrust_n{};
  std::array<double, kTiltUnitCount> tilt_angle_rad{};
  BodyWrench rotor_wrench_body{};  ///< total rotor wrench about O, body FRD
  MassProperties mass{};           ///< totals incl. attached bodies, about O
};

struct RejectionCounters {
  std::uint32_t external_wrench{0};  ///< non-finite wrenches ignored
  std::uint32_t attached_body{0};    ///< non-finite / negative-mass bodies ignored
  std::uint32_t servo_command{0};    ///< non-finite servo commands (target held)
  std::uint32_t motor_command{0};    ///< ±Inf motor commands (treated as stop; NaN is legal)
};

class VehicleModel {
public:
  /// Throws std::invalid_argument if validate(params) fails.
  explicit VehicleModel(const VehicleParams& params, const WindParams& wind = {});

  /// Back to time 0 with the given state, rotors stopped, tilts at 0, wind re-seeded.
  /// Wrenches and attached bodies are kept.
  void reset(const RigidBodyState& initial);

  /// State resting on the feet at (north, east), heading yaw: static deflection included.
  RigidBodyState restingState(double north_m = 0.0, double east_m = 0.0, double yaw_rad = 0.0) const;

  /// Advances by params().step_us: actuators first (exact first-order updates, then held over
  /// the step), then RK4 on the body. No heap allocation.
  void step(const ActuatorCommand& cmd);

  /// false (and counted) if any component is non-finite or the slot is out of range: the
  /// slot then keeps its previous value. Persistent until replaced or cleared.
  bool setExternalWrench(int slot, const ExternalWrench& wrench);
  void clearExternalWrench(int slot);
  bool setAttachedBody(int slot, const AttachedBody& body);
  void clearAttachedBody(int slot);
  /// A moving part of the described vehicle (the arm, the battery carriage): the params' mass
  /// properties include it, so its mass properties at the first call are taken out of the
  /// base; later calls move it (once it has moved by more than kPartTolerance_m). false
  /// (counted, previous kept) if non-finite or if taking it out would leave the base without
  /// positive mass or inertia. Shares the attached-body slots.
  bool setMovingPart(int slot, const AttachedBody& part);

  /// Fault injection: a stuck tilt servo holds its angle whatever it is commanded (false if the
  /// unit is out of range). A gust added now (start in this model's time, s).
  bool setServoStuck(int unit, bool stuck);
  bool servoStuck(int unit) const { return unit >= 0 && unit < kTiltUnitCount && servo_stuck_[unit]; }
  bool addGust(const Gust& gust) { return wind_.addGust(gust); }

  /// Test/initialisation helpers: set actuator states directly (clamped to their limits).
  void setRotorSpeeds(const std::array<double, kRotorCount>& omega_rad_s);
  void setTiltAngles(const std::array<double, kTiltUnitCount>& alpha_rad);

  const VehicleTruth& truth() const { return truth_; }
  std::uint64_t timeUs() const { return truth_.time_us; }
  const VehicleParams& params() const { return params_; }
  const RejectionCounters& rejections() const { return rejections_; }
  const WindModel& wind() const { return wind_; }
  const RigidBody& rigidBody() const { return body_; }

  /// Rotor wrench about O in body for given speeds and tilts (the plant's effectiveness).
  BodyWrench rotorWrench(const std::array<double, kRotorCount>& omega_rad_s,
                         const std::array<double, kTiltUnitCount>& alpha_rad) const;

private:
  struct Evaluation {
    BodyWrench wrench;
    Eigen::Vector3d ground_force_ned{Eigen::Vector3d::Zero()};
    int contacts{0};
  };
  Evaluation evaluate(const RigidBodyState& s) const;
  void updateMassProperties();
  bool rebuildBase(int slot, const AttachedBody* reference);
  void updateTruth();

  VehicleParams params_;
  WindModel wind_;
  RigidBody body_;
  RigidBodyState state_{};
  VehicleTruth truth_{};
  RejectionCounters rejections_{};

  std::array<double, kRotorCount> omega_{};
  std::array<double, kTiltUnitCount> alpha_{};        // tilt (output side of the gear train)
  std::array<double, kTiltUnitCount> alpha_drive_{};  // servo motor side, before the backlash
  std::array<double, kTiltUnitCount> alpha_target_{};
  std::array<double, kRotorCount> lag_up_{};    // 1 - exp(-dt / tau_up)
  std::array<double, kRotorCount> lag_down_{};
  std::array<double, kTiltUnitCount> servo_lag_{};
  std::array<bool, kTiltUnitCount> servo_stuck_{};
  std::array<Eigen::Vector3d, kTiltUnitCount> axis_{};  // normalised tilt axes

  std::array<ExternalWrench, kMaxExternalWrenches> wrenches_{};
  std::array<bool, kMaxExternalWrenches> wrench_active_{};
  std::array<AttachedBody, kMaxAttachedBodies> attached_{};
  std::array<bool, kMaxAttachedBodies> attached_active_{};
  std::array<AttachedBody, kMaxAttachedBodies> part_reference_{};  // moving part at first attachment
  std::array<bool, kMaxAttachedBodies> is_part_{};
  MassProperties base_{};  // params minus the moving parts' references, about O
  bool mass_dirty_{true};

  BodyWrench rotor_wrench_{};  // held over the step
  Eigen::Vector3d wind_now_{Eigen::Vector3d::Zero()};
  double dt_s_{0.001};
};

}  // namespace omnindt::sim
