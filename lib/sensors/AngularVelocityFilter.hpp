#pragma once
// The angular velocity the rate controller flies on, as PX4's vehicle_angular_velocity makes it:
// the bias-corrected gyro through an optional notch (rotor frequency) and a low-pass
// (IMU_GYRO_CUTOFF), and its derivative through the notch and the D-term low-pass
// (IMU_DGYRO_CUTOFF). The sample rate is taken from the samples' intervals; the filters are
// rebuilt when it drifts by more than 10 % or the cutoffs change.

#include <Eigen/Core>

#include "filters/Biquad.hpp"

namespace omnindt::sensors {

struct AngularVelocityFilterConfig {
  double gyro_cutoff_hz{40.0};
  double derivative_cutoff_hz{30.0};
  double notch_hz{0.0};
  double notch_bandwidth_hz{40.0};
};

struct FilteredAngularVelocity {
  Eigen::Vector3d rate{Eigen::Vector3d::Zero()};          ///< rad/s, body FRD
  Eigen::Vector3d acceleration{Eigen::Vector3d::Zero()};  ///< rad/s², body FRD
};

class AngularVelocityFilter {
 public:
  void setConfig(const AngularVelocityFilterConfig &config) {
    config_ = config;
    sample_hz_ = 0.0;  // rebuild at the next sample
  }
  const AngularVelocityFilterConfig &config() const { return config_; }

  /// One bias-corrected gyro sample `rate` taken dt_s after the previous one. Non-finite or
  /// non-positive dt: the last output is returned unchanged.
  const FilteredAngularVelocity &update(const Eigen::Vector3d &rate, double dt_s) {
    if (!rate.allFinite() || !(dt_s > 0.0) || !std::isfinite(dt_s)) return out_;
    const double hz = 1.0 / dt_s;
    if (sample_hz_ <= 0.0 || std::abs(hz - sample_hz_) > 0.1 * sample_hz_) configure(hz);
    const Eigen::Vector3d notched = notch_.apply(rate);
    out_.rate = rate_lpf_.apply(notched);
    const Eigen::Vector3d derivative = have_previous_ ? Eigen::Vector3d((notched - previous_) / dt_s) : Eigen::Vector3d::Zero();
    out_.acceleration = derivative_lpf_.apply(derivative);
    previous_ = notched;
    have_previous_ = true;
    return out_;
  }
  const FilteredAngularVelocity &output() const { return out_; }
  double sampleRateHz() const { return sample_hz_; }

 private:
  void configure(double hz) {
    sample_hz_ = hz;
    notch_.setNotch(hz, config_.notch_hz, config_.notch_bandwidth_hz);
    rate_lpf_.setCutoff(hz, config_.gyro_cutoff_hz);
    derivative_lpf_.setCutoff(hz, config_.derivative_cutoff_hz);
  }

  AngularVelocityFilterConfig config_{};
  double sample_hz_{0.0};
  filters::NotchFilter<Eigen::Vector3d> notch_;
  filters::LowPassFilter2p<Eigen::Vector3d> rate_lpf_;
  filters::LowPassFilter2p<Eigen::Vector3d> derivative_lpf_;
  Eigen::Vector3d previous_{Eigen::Vector3d::Zero()};
  bool have_previous_{false};
  FilteredAngularVelocity out_{};
};

}  // namespace omnindt::sensors
