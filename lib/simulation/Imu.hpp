#pragma once
// IMU model at the body origin: gyro and accelerometer = truth + constant bias + bias random
// walk + white noise, clipped to the sensor range, sampled on its own rate grid (250-1000 Hz).
// Limits: no scale factor, misalignment, vibration, temperature or sample-time jitter.

#include "simulation/Random.hpp"
#include "simulation/VehicleModel.hpp"

#include <Eigen/Core>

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

/// Defaults: the PX4 SITL (Gazebo) IMU noise figures and the ranges of an ICM-42688.
struct ImuParams {
  double rate_hz{400.0};
  ImuAxisNoise gyro{3.394e-4, 3.8785e-5, 0.0, Eigen::Vector3d::Zero(), 2000.0 * std::numbers::pi / 180.0};  // rad/s
  ImuAxisNoise accel{4.0e-3, 6.0e-3, 0.0, Eigen::Vector3d::Zero(), 16.0 * 9.80665};                    // m/s²
  std::uint64_t seed{2};
};

struct ImuSample {
  std::uint64_t timestamp_us{0};  ///< sample time (truth time it was taken)
  Eigen::Vector3d gyro_rad_s{Eigen::Vector3d::Zero()};      ///< body FRD
  Eigen::Vector3d accel_m_s2{Eigen::Vector3d::Zero()};      ///< specific force, body FRD
  double dt_s{0.0};  ///< since the previous sample (PX4 *_integral_dt)
};

class ImuModel {
public:
  explicit ImuModel(const ImuParams& params = {});

  /// Call after every simulation step; true and out filled when a sample is due. At most one
  /// sample per call: the IMU rate must not exceed the simulation rate.
  bool update(const VehicleTruth& truth, ImuSample& out);

  const Eigen::Vector3d& gyroBias() const { return gyro_bias_; }
  const Eigen::Vector3d& accelBias() const { return accel_bias_; }
  std::uint32_t periodUs() const { return period_us_; }

private:
  Eigen::Vector3d measure(const Eigen::Vector3d& truth, const ImuAxisNoise& n, Eigen::Vector3d& bias, double dt);

  ImuParams params_;
  Rng rng_;
  std::uint32_t period_us_{2500};
  std::uint64_t next_us_{0};
  std::uint64_t last_us_{0};
  bool started_{false};
  Eigen::Vector3d gyro_bias_{Eigen::Vector3d::Zero()};
  Eigen::Vector3d accel_bias_{Eigen::Vector3d::Zero()};
};

}  // namespace omnindt::sim
