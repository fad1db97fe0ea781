#pragma once
// IMU model at the body origin, as real IMUs and PX4's sensor pipeline deliver it: each sample
// is the integral over its sample interval (delta angle, delta velocity) divided by the interval,
// i.e. the mean angular rate and specific force, so nothing faster than the sample rate aliases
// into it (an instantaneous sample of a signal that alternates every simulation step reads a
// bias). The integral is exact for the simulated rigid body: the attitude change and velocity
// change of each simulation step, plus rotor-speed vibration integrated analytically.
// Errors: white noise, turn-on and constant bias, bias random walk, clipping to the range.
// Vibration: each rotor's imbalance shakes the body at its rotation frequency in its rotor
// plane, with an amplitude proportional to speed squared.
// Limits: no scale factor, misalignment, temperature or sample-time jitter; coning and sculling
// within one simulation step are ignored (|ω|·dt is a few mrad).

#include "simulation/Random.hpp"
#include "simulation/VehicleModel.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <numbers>

namespace omnindt::sim {

struct ImuAxisNoise {
  double noise_density{0.0};       ///< white noise [unit/√Hz] (σ per sample = density·√rate)
  double bias_random_walk{0.0};    ///< [unit/s/√Hz] (σ of the bias step = rw·√dt)
  double turn_on_bias_sigma{0.0};  ///< random constant bias drawn at construction [unit]
  Eigen::Vector3d constant_bias{Eigen::Vector3d::Zero()};  ///< fixed bias [unit]
  double range{0.0};               ///< clip |reading| per axis; 0 = unlimited
};

/// Rotor imbalance: amplitudes per rotor at max speed, in the rotor plane.
struct ImuVibration {
  double accel_m_s2{0.0};   ///< acceleration amplitude per rotor at max speed
  double gyro_rad_s{0.0};   ///< angular-rate amplitude per rotor at max speed
  double max_speed_rad_s{1100.0};
  /// Rotor plane of rotor i at tilt 0 is spanned by its unit's tilt axis and body Z; it turns
  /// with the unit about the tilt axis.
  std::array<Eigen::Vector3d, kRotorCount> tilt_axis{};
  std::array<int, kRotorCount> unit{};
};

/// Defaults: the PX4 SITL (Gazebo) IMU noise figures and the ranges of an ICM-42688.
struct ImuParams {
  double rate_hz{400.0};
  ImuAxisNoise gyro{3.394e-4, 3.8785e-5, 0.0, Eigen::Vector3d::Zero(), 2000.0 * std::numbers::pi / 180.0};  // rad/s
  ImuAxisNoise accel{4.0e-3, 6.0e-3, 0.0, Eigen::Vector3d::Zero(), 16.0 * 9.80665};                    // m/s²
  ImuVibration vibration{};
  double gravity_m_s2{9.80665};  ///< as the simulated world's (VehicleParams::gravity_m_s2)
  std::uint64_t seed{2};
};

struct ImuSample {
  std::uint64_t timestamp_us{0};  ///< end of the integration interval
  Eigen::Vector3d gyro_rad_s{Eigen::Vector3d::Zero()};      ///< mean over the interval, body FRD
  Eigen::Vector3d accel_m_s2{Eigen::Vector3d::Zero()};      ///< mean specific force, body FRD
  double dt_s{0.0};  ///< the integration interval (PX4 *_integral_dt)
};

class ImuModel {
public:
  explicit ImuModel(const ImuParams& params = {});

  /// Call after every simulation step: integrates the step, and returns true with `out` filled
  /// when a sample interval is complete. The first call (no previous state) reads the
  /// instantaneous rate and specific force. The IMU rate must not exceed the simulation rate.
  bool update(const VehicleTruth& truth, ImuSample& out);

  const Eigen::Vector3d& gyroBias() const { return gyro_bias_; }
  const Eigen::Vector3d& accelBias() const { return accel_bias_; }
  std::uint32_t periodUs() const { return period_us_; }

private:
  Eigen::Vector3d measure(const Eigen::Vector3d& truth, const ImuAxisNoise& n, Eigen::Vector3d& bias, double dt);
  void integrateVibration(const VehicleTruth& truth, double dt, Eigen::Vector3d& dv, Eigen::Vector3d& dtheta);

  ImuParams params_;
  Rng rng_;
  std::uint32_t period_us_{2500};
  bool started_{false};
  std::uint64_t last_us_{0};      // time of the previous truth
  std::uint64_t next_us_{0};      // end of the current sample interval
  std::uint64_t interval_us_{0};  // integrated so far in this sample interval
  Eigen::Quaterniond last_q_{Eigen::Quaterniond::Identity()};
  Eigen::Vector3d last_v_{Eigen::Vector3d::Zero()};
  Eigen::Vector3d delta_angle_{Eigen::Vector3d::Zero()};
  Eigen::Vector3d delta_velocity_{Eigen::Vector3d::Zero()};
  std::array<double, kRotorCount> phase_{};
  std::array<double, kRotorCount> phase_sin_{};
  std::array<double, kRotorCount> phase_cos_{};
  std::array<double, kRotorCount> last_speed_{};
  Eigen::Vector3d gyro_bias_{Eigen::Vector3d::Zero()};
  Eigen::Vector3d accel_bias_{Eigen::Vector3d::Zero()};
};

}  // namespace omnindt::sim
