#pragma once
// External odometry like a companion's visual SLAM: pose, velocity and body rates in NED,
// sampled at ≈ 30 Hz from truth, corrupted with white noise (+ optional position drift), and
// delivered latency later carrying the time it was taken (timestamp_sample). Dropouts: scheduled
// windows and random bursts; a sample taken inside one is never delivered.
// Limits: constant latency (no jitter, so delivery order = sample order), no frame offsets.

#include "simulation/Random.hpp"
#include "simulation/VehicleModel.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <vector>

namespace omnindt::sim {

/// Samples taken with start_s <= t < end_s (simulation time) are lost.
struct DropoutWindow {
  double start_s{0.0};
  double end_s{0.0};
};

struct VisualOdometryParams {
  double rate_hz{30.0};
  double latency_s{0.040};
  double position_sigma_m{0.005};
  double attitude_sigma_rad{0.005};  ///< per axis, small rotation applied in body
  double velocity_sigma_m_s{0.02};
  double angular_velocity_sigma_rad_s{0.01};
  double position_random_walk_m_sqrt_s{0.0};  ///< drift [m/√s], 0 = none
  std::vector<DropoutWindow> dropouts;
  double random_dropout_rate_hz{0.0};     ///< mean onsets per second of random losses
  double random_dropout_duration_s{0.3};  ///< length of each random loss
  std::uint64_t seed{3};
};

/// Matches PX4 VehicleOdometry semantics (POSE_FRAME_NED, VELOCITY_FRAME_NED).
struct OdometrySample {
  std::uint64_t timestamp_us{0};         ///< delivery time
  std::uint64_t timestamp_sample_us{0};  ///< when it was taken = timestamp_us - latency
  Eigen::Vector3d position_ned_m{Eigen::Vector3d::Zero()};
  Eigen::Quaterniond attitude{Eigen::Quaterniond::Identity()};  ///< body FRD -> NED
  Eigen::Vector3d velocity_ned_m_s{Eigen::Vector3d::Zero()};
  Eigen::Vector3d angular_velocity_body_rad_s{Eigen::Vector3d::Zero()};
  Eigen::Vector3d position_variance{Eigen::Vector3d::Zero()};
  Eigen::Vector3d orientation_variance{Eigen::Vector3d::Zero()};
  Eigen::Vector3d velocity_variance{Eigen::Vector3d::Zero()};
};

class VisualOdometryModel {
public:
  explicit VisualOdometryModel(const VisualOdometryParams& params = {});

  /// Call after every simulation step. Takes a sample when one is due and returns true with
  /// the oldest sample whose latency has elapsed (at most one per call). Allocation-free.
  bool update(const VehicleTruth& truth, OdometrySample& out);

  /// Schedules one more dropout (fault injection at run time; simulation time, s); false unless
  /// start_s is finite and end_s >= start_s (end_s may be +Inf: lost for good).
  bool addDropout(const DropoutWindow& window);
  /// Ends at t_s every dropout that covers t_s (the link is back).
  void endDropoutsAt(double t_s);

  std::uint32_t samplesTaken() const { return taken_; }
  std::uint32_t samplesDropped() const { return dropped_; }
  std::uint32_t samplesOverflowed() const { return overflowed_; }
  std::uint32_t latencyUs() const { return latency_us_; }
  /// True while the last sample time fell inside a dropout (for tests and ground-truth topics).
  bool inDropout() const { return in_dropout_; }

private:
  static constexpr int kCapacity = 32;
  bool dropped(std::uint64_t t_us);
  void take(const VehicleTruth& truth);

  VisualOdometryParams params_;
  Rng rng_;
  std::uint32_t period_us_{33333};
  std::uint32_t latency_us_{40000};
  std::uint64_t next_us_{0};
  bool started_{false};
  std::uint64_t last_take_us_{0};
  std::uint64_t random_dropout_until_us_{0};
  bool in_dropout_{false};
  Eigen::Vector3d drift_{Eigen::Vector3d::Zero()};
  std::array<OdometrySample, kCapacity> queue_{};
  int head_{0};
  int size_{0};
  std::uint32_t taken_{0};
  std::uint32_t dropped_{0};
  std::uint32_t overflowed_{0};
};

}  // namespace omnindt::sim
