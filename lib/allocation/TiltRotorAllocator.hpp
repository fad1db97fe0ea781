#pragma once
// Wrench -> rotor thrusts and tilt angles for tilt-rotor airframes, with servo angle/rate and
// rotor thrust limits. A+ and the null-space basis are computed in configure(), never per
// cycle; allocate() uses fixed-size storage only (no heap) and is safe to call at >= 400 Hz.
//
// Method. u = A+ w, then (optionally) a few Gauss-Newton steps in the null space of A that
// minimise sum_j (F_j * (alpha_j - alpha_j,prev))^2, i.e. least tilt motion with the wrench
// kept exact (weighting by F_j makes nearly idle units, whose angle is held, not count).
// Limits: if a unit leaves its thrust range or its angle window (range ∩ prev ± rate·dt), the
// worst violator is constrained (angle pinned at the window edge with thrust free, or thrust
// pinned at its bound with the angle re-linearised each iteration), and the others are solved
// again; if the wrench is still not met, the same is repeated with torque rows weighted
// torque_priority_weight times the force rows: attitude torque first, then force (least
// squares, so the force keeps its achievable components rather than being scaled as a whole).
// This active set never releases a constraint: under saturation the result is feasible,
// finite and torque-first, but not necessarily the constrained optimum.
//
// Outputs. Motor commands in [0, 1]: thrust-linear F_i / F_max,i (default) or speed-linear
// omega_i / omega_max,i; NaN stops a failed rotor (PX4 ActuatorMotors convention). Servo
// commands in [-1, 1], linear in angle over [servo_min_rad, servo_max_rad].

#include "allocation/AirframeGeometry.hpp"
#include "allocation/TiltRotorEffectiveness.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>

namespace omnindt::allocation {

enum class AllocationError : std::uint8_t {
  kOk = 0,
  kNotConfigured,
  kNonFiniteSetpoint,  ///< NaN or Inf in the wrench: nothing changes
  kInvalidTimeStep,    ///< dt not finite or <= 0: nothing changes
};

const char* toString(AllocationError error);

enum class MotorNormalisation : std::uint8_t {
  kThrustLinear,  ///< command = F_i / F_max,i
  kSpeedLinear,   ///< command = omega_i / omega_max,i
};

struct AllocatorParameters {
  bool least_tilt_motion{true};  ///< Null-space goal; false: plain min-norm A+ w.
  int least_tilt_iterations{2};
  /// Angle hold hysteresis as fractions of the unit's max thrust: a unit whose demanded thrust
  /// falls below hold_enter_ratio keeps its previous angle until it rises above hold_exit_ratio.
  double hold_enter_ratio{0.02};
  double hold_exit_ratio{0.05};
  /// Row weight of torque versus force when the wrench is infeasible (cost weight is squared).
  double torque_priority_weight{1e4};
  MotorNormalisation motor_normalisation{MotorNormalisation::kThrustLinear};
};

/// What allocate() needs from the previous cycle. Zero-initialised = all units level.
struct AllocatorState {
  std::array<double, kMaxTiltUnits> angle_rad{};   ///< last commanded tilt angles
  std::array<bool, kMaxTiltUnits> angle_held{};   ///< unit in the low-thrust angle hold
};

struct AllocatorOutput {
  std::array<double, kMaxRotors> motor_command{};      ///< [0, 1]; NaN = stop (failed rotor)
  std::array<double, kMaxRotors> rotor_thrust_n{};
  std::array<double, kMaxRotors> rotor_speed_rad_s{};
  std::array<double, kMaxTiltUnits> servo_command{};   ///< [-1, 1]
  std::array<double, kMaxTiltUnits> unit_thrust_n{};   ///< F_j, sum over the unit's rotors
  std::array<double, kMaxTiltUnits> unit_angle_rad{};  ///< alpha_j
  Vector6d achieved_wrench{Vector6d::Zero()};          ///< A u of the commanded outputs
  Vector6d unallocated_wrench{Vector6d::Zero()};       ///< setpoint - achieved
  RotorMask motor_saturated_upper{0};                  ///< bit i: rotor i at max thrust
  RotorMask motor_saturated_lower{0};                  ///< bit i: rotor i at min thrust
  std::uint16_t servo_saturated_angle{0};              ///< bit j: unit j at its angle range
  std::uint16_t servo_saturated_rate{0};               ///< bit j: unit j at its rate limit
  std::uint16_t angle_held{0};                         ///< bit j: unit j holds its angle
  bool exact{false};            ///< |unallocated| <= 1e-9 (1 + |setpoint|)
  bool torque_priority{false};  ///< the torque-first fallback was used
  int iterations{0};            ///< reduced solves done (0 = unconstrained path)
};

class TiltRotorAllocator {
 public:
  /// Rebuilds A, A+ and the null-space basis (allocates; call on parameter or failure change).
  /// On error the previous configuration stays in use.
  ConfigureError configure(const AirframeGeometry& geometry, const AllocatorParameters& parameters = {},
                           RotorMask failed_rotors = 0);

  /// One allocation step. On success `state` becomes this cycle's angles; on error neither
  /// `state` nor `out` is touched.
  AllocationError allocate(const Vector6d& wrench_setpoint, double dt_s, AllocatorState& state,
                           AllocatorOutput& out) const;

  [[nodiscard]] bool configured() const { return configured_; }
  [[nodiscard]] const Effectiveness& effectiveness() const { return effectiveness_; }
  [[nodiscard]] const Eigen::Matrix<double, kMaxColumns, 6>& pseudoInverse() const { return pinv_; }
  [[nodiscard]] int nullSpaceDimension() const { return null_dimension_; }
  [[nodiscard]] const AirframeGeometry& geometry() const { return geometry_; }
  [[nodiscard]] const AllocatorParameters& parameters() const { return parameters_; }

 private:
  using Columns = Eigen::Matrix<double, kMaxColumns, 1>;
  struct Plan;

  void reduceTiltMotion(Columns& u, const AllocatorState& state) const;
  void solveWithLimits(const Vector6d& wrench, const Columns& candidate, double row_weight_torque,
                       Plan& plan) const;

  bool configured_{false};
  AirframeGeometry geometry_{};
  AllocatorParameters parameters_{};
  Effectiveness effectiveness_{};
  Eigen::Matrix<double, kMaxColumns, 6> pinv_{Eigen::Matrix<double, kMaxColumns, 6>::Zero()};
  Eigen::Matrix<double, kMaxColumns, kMaxColumns> null_basis_{
      Eigen::Matrix<double, kMaxColumns, kMaxColumns>::Zero()};
  int null_dimension_{0};
};

}  // namespace omnindt::allocation
