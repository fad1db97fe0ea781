#pragma once
// What the cascade (OmniController) flies on in one cycle, made from omni_control's inputs as
// they last arrived: which setpoint is fresh, where to hold without one, which rate to fly on,
// the feed-forward wrench, and the dt. Plain values in and out; the module does the bus.
//
// - Hold: without a fresh trajectory setpoint (or after releaseHold(), e.g. while disarmed)
//   the vehicle holds where it was; the hold point follows the last finite position setpoint.
// - Estimator resets: the estimate jumps at once (reset_counter changes). A setpoint made
//   before the jump would turn it into a position error and a lunge, so setpoints (and the hold
//   point) are shifted by the jump until the setpoint source has caught up (a trajectory
//   setpoint newer than the reset).
// - Bad input is counted and replaced by a safe value, never passed on: a trajectory setpoint
//   with Inf (NaN means "unused") -> hold; an attitude setpoint that is not a unit quaternion ->
//   level at the held yaw; a non-finite feed-forward -> ignored.
// - Every input has an age limit (InputTimeouts) after which it counts as absent.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <limits>
#include <span>

#include "control/OmniControl.hpp"

namespace omnindt::control {

// Age limits of the inputs (microseconds) and why each is what it is.
inline constexpr uint64_t kTrajectoryTimeoutUs = 500'000;  // setpoint sources publish at >= 10 Hz
inline constexpr uint64_t kAttitudeTimeoutUs = 500'000;    // same sources as the trajectory
inline constexpr uint64_t kWrenchFeedforwardTimeoutUs = 200'000;  // arm and balancer at >= 50 Hz
inline constexpr uint64_t kAllocatorFeedbackTimeoutUs = 100'000;  // allocator runs with every setpoint
inline constexpr uint64_t kFilteredRateTimeoutUs = 20'000;        // IMU pipeline at >= 250 Hz
// The cascade's step when the sample times say nothing (first cycle) and its upper bound
// (after a pause, integrators and filters never take a step longer than this).
inline constexpr double kFirstCycleDtS = 0.004;
inline constexpr double kMaxCycleDtS = 0.05;
// Default bounds of the summed feed-forward: the arm's largest honest reaction (contact abort
// force plus link motion, about 7 N and 1.2 N m in the calm sortie) with a wide margin.
inline constexpr double kFeedforwardForceMaxN = 20.0;
inline constexpr double kFeedforwardTorqueMaxNm = 5.0;
// |q| may differ from 1 by this much in an attitude setpoint (float rounding of a unit one).
inline constexpr double kAttitudeNormTolerance = 0.01;

struct InputTimeouts {
  uint64_t trajectory_us{kTrajectoryTimeoutUs};
  uint64_t attitude_us{kAttitudeTimeoutUs};
  uint64_t wrench_feedforward_us{kWrenchFeedforwardTimeoutUs};
  uint64_t allocator_feedback_us{kAllocatorFeedbackTimeoutUs};
  uint64_t filtered_rate_us{kFilteredRateTimeoutUs};
};

// The estimator's output (vehicle_odometry): NED world, FRD body.
struct EstimateInput {
  uint64_t timestamp_sample{0};  // us
  uint8_t reset_counter{0};      // changes when the estimate jumps
  Eigen::Vector3d position{Eigen::Vector3d::Zero()};          // m
  Eigen::Vector3d velocity{Eigen::Vector3d::Zero()};          // m/s
  Eigen::Quaterniond attitude{Eigen::Quaterniond::Identity()};  // body -> NED
  Eigen::Vector3d angular_velocity{Eigen::Vector3d::Zero()};  // rad/s, body, unfiltered
};

// The sensor pipeline's filtered rate (vehicle_angular_velocity); timestamp 0: none yet.
struct FilteredRateInput {
  uint64_t timestamp{0};  // us
  Eigen::Vector3d angular_velocity{Eigen::Vector3d::Zero()};      // rad/s, body
  Eigen::Vector3d angular_acceleration{Eigen::Vector3d::Zero()};  // rad/s^2, body
};

// trajectory_setpoint: NaN components are unused; timestamp 0: none yet.
struct TrajectoryInput {
  static constexpr double kUnused = std::numeric_limits<double>::quiet_NaN();
  uint64_t timestamp{0};  // us
  Eigen::Vector3d position{Eigen::Vector3d::Constant(kUnused)};      // m, NED
  Eigen::Vector3d velocity{Eigen::Vector3d::Constant(kUnused)};      // m/s, NED
  Eigen::Vector3d acceleration{Eigen::Vector3d::Constant(kUnused)};  // m/s^2, NED
  double yaw{kUnused};                                               // rad
};

// vehicle_attitude_setpoint (optional): q as received, checked here.
struct AttitudeInput {
  uint64_t timestamp{0};  // us
  Eigen::Quaterniond q{Eigen::Quaterniond::Identity()};  // desired body -> NED
};

// One external_wrench_feedforward source (the arm's reaction, the balancer's residual).
struct WrenchFeedforwardInput {
  uint64_t timestamp{0};  // us
  bool valid{false};
  Eigen::Vector3d force{Eigen::Vector3d::Zero()};           // N, body
  Eigen::Vector3d torque{Eigen::Vector3d::Zero()};          // N m, body
  Eigen::Vector3d compliant_axis{Eigen::Vector3d::Zero()};  // body unit contact normal, zero: none
};

// arm_contact_offset: the base along the contact normal, measured by the arm.
struct ContactOffsetInput {
  uint64_t timestamp{0};  // us
  bool valid{false};
  Eigen::Vector3d axis{Eigen::Vector3d::Zero()};  // body unit approach axis (towards the surface)
  double offset_m{0.0};                           // base displacement along it since the contact loaded
  double rate_m_s{0.0};
};

// tilt_allocator_status: what the allocator could not produce (body, [F; M]).
struct AllocatorFeedbackInput {
  uint64_t timestamp{0};  // us
  Eigen::Matrix<double, 6, 1> unallocated{Eigen::Matrix<double, 6, 1>::Zero()};
};

// Everything OmniController::update takes.
struct CycleInputs {
  VehicleEstimate estimate;
  Setpoint setpoint;
  Eigen::Vector3d feedforward_force{Eigen::Vector3d::Zero()};   // N, body
  Eigen::Vector3d feedforward_torque{Eigen::Vector3d::Zero()};  // N m, body
  Eigen::Matrix<double, 6, 1> unallocated{Eigen::Matrix<double, 6, 1>::Zero()};
  double dt{kFirstCycleDtS};  // s
};

class SetpointHandler {
 public:
  void setTimeouts(const InputTimeouts &timeouts) { timeouts_ = timeouts; }
  const InputTimeouts &timeouts() const { return timeouts_; }
  // Feedback scale along a contact normal (OC_CONT_SCL), applied while a source asks for it.
  void setContactScale(double scale) { contact_scale_ = scale; }
  // Largest feed-forward the sources may add together (OC_FF_FMAX, OC_FF_MMAX): a source that
  // goes wrong (an arm law near a singularity) must not command the vehicle over.
  void setFeedforwardLimits(double force_max_n, double torque_max_nm) {
    ff_force_max_n_ = force_max_n;
    ff_torque_max_nm_ = torque_max_nm;
  }

  // Fly on the arm's measurement of the base along the contact normal (OC_CONT_ARM).
  void setContactMeasurement(bool enabled) { contact_measurement_ = enabled; }
  // After prepare(): a fresh, valid, finite measurement replaces the estimate along its axis
  // (the axis also becomes the compliant axis, rotated to NED with the estimate's attitude).
  // Stale (the feed-forward's age limit), invalid or malformed: the cycle is left as it was.
  void addContactOffset(uint64_t now, const ContactOffsetInput &offset, CycleInputs &inputs) const;

  // Forget the hold point: the next estimate becomes it (before arming).
  void releaseHold() { hold_valid_ = false; }

  // One cycle at time `now` (us) on a new estimate.
  CycleInputs prepare(uint64_t now, const EstimateInput &estimate, const FilteredRateInput &rate,
                      const TrajectoryInput &trajectory, const AttitudeInput &attitude,
                      std::span<const WrenchFeedforwardInput> feedforward, const AllocatorFeedbackInput &allocator);
  // The cascade accepted the cycle of this estimate sample: the next dt is measured from it.
  void accepted(uint64_t timestamp_sample) { last_sample_ = timestamp_sample; }

  // Inputs replaced by a safe value so far (bad trajectory or attitude setpoints).
  uint32_t rejected() const { return rejected_; }
  // Cycles whose summed feed-forward was cut to the limits so far.
  uint32_t feedforwardLimited() const { return feedforward_limited_; }
  uint32_t resetsSeen() const { return resets_seen_; }
  const Eigen::Vector3d &resetShift() const { return reset_shift_; }
  const Eigen::Vector3d &holdPosition() const { return hold_position_; }
  double holdYaw() const { return hold_yaw_; }

 private:
  static bool fresh(uint64_t timestamp, uint64_t now, uint64_t timeout_us) {
    return timestamp != 0 && now - timestamp < timeout_us;
  }
  VehicleEstimate estimateToFlyOn(uint64_t now, const EstimateInput &estimate, const FilteredRateInput &rate) const;
  void followEstimatorReset(const EstimateInput &estimate, const TrajectoryInput &trajectory);
  void anchorHold(const VehicleEstimate &estimate);
  Setpoint trackTrajectory(uint64_t now, const TrajectoryInput &trajectory);
  Eigen::Quaterniond attitudeToHold(uint64_t now, const AttitudeInput &attitude);
  void addFeedforward(uint64_t now, std::span<const WrenchFeedforwardInput> feedforward,
                      const Eigen::Quaterniond &attitude, CycleInputs &inputs);
  double cycleDt(uint64_t timestamp_sample) const;

  InputTimeouts timeouts_{};
  double contact_scale_{1.0};
  bool contact_measurement_{false};
  double ff_force_max_n_{kFeedforwardForceMaxN};
  double ff_torque_max_nm_{kFeedforwardTorqueMaxNm};
  uint32_t feedforward_limited_{0};
  bool hold_valid_{false};
  Eigen::Vector3d hold_position_{Eigen::Vector3d::Zero()};
  double hold_yaw_{0.0};
  uint32_t rejected_{0};
  uint64_t last_rejected_attitude_{0};
  uint64_t last_sample_{0};
  // Estimator resets.
  bool have_prev_estimate_{false};
  uint8_t prev_reset_counter_{0};
  Eigen::Vector3d prev_position_{Eigen::Vector3d::Zero()};
  Eigen::Vector3d prev_velocity_{Eigen::Vector3d::Zero()};
  uint64_t prev_sample_{0};
  Eigen::Vector3d reset_shift_{Eigen::Vector3d::Zero()};
  uint64_t reset_trajectory_stamp_{0};
  uint32_t resets_seen_{0};
};

}  // namespace omnindt::control
