#pragma once
// Wrench -> rotor thrusts and tilt angles for tilt-rotor airframes, with servo angle/rate and
// rotor thrust limits. A+ and the null-space basis are computed in configure(), never per
// cycle; allocate() uses fixed-size storage only (no heap) and is meant for >= 400 Hz.
//
// Method. u = A+ w (min sum F_j^2), then up to least_tilt_iterations Gauss-Newton steps in the
// null space of A that minimise sum_j s_j^2 |e(alpha_j) - e(alpha_j,prev)|^2 (e = unit
// direction, s_j = F_j / (F_j + 0.05 F_max,j)), i.e. least tilt motion with the wrench exact,
// plus a thrust-deviation prior 1e-1 |z|² / F_max,mean² on the null-space coordinates z
// (without it the octa's alternating-V "squeeze" mode, whose effect on the angles is ~sin(alpha),
// got a near-singular step at hover and drove rotors to max thrust). That candidate is the
// answer when every unit is within its thrust range and angle window (range ∩ prev ± rate·dt).
// Otherwise the limits are a convex QP in u (each unit's window is a wedge of two half-planes,
// its thrust circle a tangent line moved over a few rounds), solved by a dual active-set method
// (DualActiveSetQp.hpp):
// 1. exact: u = candidate + N z, min of the null-space goal linearised at the previous angles
//    (tangential motion² / (F_j + c_j)² + the prior); the QP proves when there is none;
// 2. torque-first: min |W (A u - w)|² with torque rows torque_priority_weight times the force
//    rows (attitude torque first, then the closest force, not a scaled one), plus small penalties
//    on the tilt and thrust deviation from the min-norm answer A+ w (one answer per request, so
//    steady saturation gives steady servos).
// Both are strictly convex, so the answer is unique and moves continuously with the wrench and
// the previous angles (no switching between solutions under noise).
//
// Outputs. Motor commands in [0, 1]: thrust-linear F_i / F_max,i (default) or speed-linear
// omega_i / omega_max,i, with F_max,i = efficiency_i k_f,i omega_max,i^2; NaN stops a failed
// rotor (PX4 ActuatorMotors convention). Servo commands in [-1, 1], linear in angle over
// [servo_min_rad, servo_max_rad]. Angle conventions: see AirframeGeometry.hpp.
//
// A failed servo (AllocatorState::fixed_units) leaves its unit a thrust source of known fixed
// direction: the unit is constrained like a low-thrust hold (thrust along that direction only),
// the others make up the wrench (exactly while the 2-D null space allows, else torque first).

#include "allocation/AirframeGeometry.hpp"
#include "allocation/DualActiveSetQp.hpp"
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
  kInvalidState,       ///< non-finite angle or curvature (or a negative one) in the state: nothing changes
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

/// What allocate() needs from the previous cycle, and the failed servos. Zero-initialised =
/// all units level, every servo working.
struct AllocatorState {
  std::array<double, kMaxTiltUnits> angle_rad{};   ///< last commanded tilt angles
  std::array<bool, kMaxTiltUnits> angle_held{};   ///< unit in the low-thrust angle hold
  /// Bit j: unit j's servo failed; the unit stays a thrust source at fixed_angle_rad[j] (its
  /// measured angle, clamped to the range), whatever the wrench asks. Set by the caller.
  std::uint16_t fixed_units{0};
  std::array<double, kMaxTiltUnits> fixed_angle_rad{};
  /// Last torque-first solve: each unit's thrust-circle curvature (multiplier / F_max), so that
  /// steady saturation needs one round; 0 = none (the first round then starts without it).
  std::array<double, kMaxTiltUnits> torque_first_curvature{};
  /// ... and its active constraints (bit i: the QP's constraint i), tried first in the next one
  /// (fewer QP steps; the allocation agrees with a cold start to ~1e-8 rad).
  std::uint32_t torque_first_active{0};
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
  int iterations{0};            ///< QP solves done (0 = the candidate was within the limits)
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
  struct CycleLimits;
  struct UnitConstraint;
  struct QpSpace;

  void reduceTiltMotion(Columns& u, const AllocatorState& state) const;
  [[nodiscard]] CycleLimits cycleLimits(const Columns& candidate, double dt_s, const AllocatorState& state) const;
  [[nodiscard]] bool withinLimits(const Columns& u, const CycleLimits& limits) const;
  /// The exact answer within the limits closest to the candidate; false if there is none.
  bool solveExact(const Vector6d& wrench, const Columns& candidate, const CycleLimits& limits, Columns& u,
                  int& solves) const;
  void solveTorqueFirst(const Vector6d& wrench, const CycleLimits& limits, Columns& u,
                        std::array<double, kMaxTiltUnits>& curvature, std::uint32_t& active_set, int& solves) const;
  /// `curvature` and `active_set` (the QP's active constraints) come from the last solve and
  /// leave as this one's.
  QpStatus solveInRounds(const QpSpace& space, const CycleLimits& limits, Columns& u,
                         std::array<double, kMaxTiltUnits>& curvature, std::uint32_t& active_set, int& solves) const;
  template <int N>  // the QP's dimension, Eigen::Dynamic for any
  QpStatus solveInRoundsOf(const QpSpace& space, const CycleLimits& limits, Columns& u,
                           std::array<double, kMaxTiltUnits>& curvature, std::uint32_t& active_set,
                           int& solves) const;
  // Steps of both solves: where each unit's thrust circle is linearised, its constraints there,
  // and moving the linearisation to where the last solve put the unit.
  [[nodiscard]] std::array<double, kMaxTiltUnits> initialLinearisation(const CycleLimits& limits) const;
  int unitConstraints(const CycleLimits& limits, int unit, double linearisation,
                      std::array<UnitConstraint, 4>& out) const;
  bool moveLinearisation(const Columns& u, const CycleLimits& limits,
                         std::array<double, kMaxTiltUnits>& linearisation) const;
  void nullSpaceGoal(const Vector6d& wrench, const Columns& candidate, const CycleLimits& limits, QpMatrix& hessian,
                     QpVector& gradient) const;
  [[nodiscard]] double qpTolerance() const;
  void readBack(const Columns& u, const CycleLimits& limits, AllocatorOutput& out) const;
  void motorCommands(AllocatorOutput& result) const;

  bool configured_{false};
  AirframeGeometry geometry_{};
  AllocatorParameters parameters_{};
  Effectiveness effectiveness_{};
  Eigen::Matrix<double, kMaxColumns, 6> pinv_{Eigen::Matrix<double, kMaxColumns, 6>::Zero()};
  Eigen::Matrix<double, kMaxColumns, kMaxColumns> null_basis_{
      Eigen::Matrix<double, kMaxColumns, kMaxColumns>::Zero()};
  int null_dimension_{0};
  double null_prior_weight_{0.0};  ///< weight of |z|² (thrust deviation) in the null-space goal
  double column_scale_{1.0};       ///< mean squared norm of the working units' columns of A
};

}  // namespace omnindt::allocation
