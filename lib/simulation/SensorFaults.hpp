#pragma once
// Faults of the simulated F/T sensor, as the sensor itself would produce them (the flight code
// must detect them from the samples alone): no samples (a dropped bus), non-finite values (a
// broken ADC), every channel pinned at full scale (saturation), a step in the bias (a knock, a
// temperature jump). Pure: applied by arm_sim to each sample it would publish.

#include <Eigen/Core>

#include <cstdint>

namespace omnindt::sim {

using Wrench6 = Eigen::Matrix<double, 6, 1>;

struct FtSensorFault {
  enum class Kind : std::uint8_t { kNone, kDropout, kNotFinite, kSaturated };
  Kind kind{Kind::kNone};
  Wrench6 bias_jump{Wrench6::Zero()};  ///< added to every sample: [N, N, N, N m, N m, N m]

  /// What the sensor reports for the wrench it feels; false: no sample at all (dropout).
  /// Saturated: each channel at its full scale with the sign of what it feels (+ when 0).
  bool apply(const Wrench6 &felt, double full_scale_force_n, double full_scale_torque_nm, Wrench6 &reported) const;
  bool active() const { return kind != Kind::kNone || !bias_jump.isZero(); }
};

const char *toString(FtSensorFault::Kind kind);

}  // namespace omnindt::sim
