#pragma once
// Tilt-servo angle feedback as a smart servo or an encoder on the tilt shaft reports it: the
// output-side angle of each unit (after the lag, rate limit, backlash, or a seizure), sampled at
// rate_hz, with white noise, quantised to the encoder's resolution, and delivered latency_s
// later carrying the time it was taken. `silent` stops the feedback (a dead bus or encoder):
// samples taken while silent are never delivered.
// Limits: constant latency (delivery order = sample order); all units sampled together.

#include "simulation/Random.hpp"
#include "simulation/VehicleParams.hpp"

#include <array>
#include <cstdint>

namespace omnindt::sim {

struct ServoFeedbackParams {
  double rate_hz{100.0};
  double latency_s{0.005};
  double noise_sigma_rad{0.001};
  double quantisation_rad{0.0015339807878856412};  ///< 2 pi / 4096 (a 12-bit encoder); 0 = none
  std::uint64_t seed{5};
};

struct ServoFeedbackSample {
  std::uint64_t timestamp_us{0};         ///< delivery time
  std::uint64_t timestamp_sample_us{0};  ///< when the angles were taken
  std::array<double, kTiltUnitCount> angle_rad{};
};

class ServoFeedbackModel {
 public:
  /// Non-finite or non-positive rates and negative latencies, noise or resolutions fall back to the defaults.
  explicit ServoFeedbackModel(const ServoFeedbackParams& params = {});

  /// Call after every simulation step with the plant's time and true tilt angles. Takes a sample
  /// when one is due; returns true with the oldest one whose latency elapsed (at most one per call).
  /// Allocation-free.
  bool update(std::uint64_t time_us, const std::array<double, kTiltUnitCount>& true_angle_rad,
              ServoFeedbackSample& out);

  void setSilent(bool silent) { silent_ = silent; }
  bool silent() const { return silent_; }
  const ServoFeedbackParams& params() const { return params_; }

 private:
  static constexpr int kCapacity = 16;
  ServoFeedbackParams params_;
  Rng rng_;
  std::uint32_t period_us_{10000};
  std::uint32_t latency_us_{5000};
  std::uint64_t next_us_{0};
  bool started_{false};
  bool silent_{false};
  std::array<ServoFeedbackSample, kCapacity> queue_{};
  int head_{0};
  int size_{0};
};

}  // namespace omnindt::sim
