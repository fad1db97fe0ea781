#pragma once
// Statistics of one measurement window (pure functions): thickness over the accepted gauge
// samples, contact force over the mission steps, and the probe's alignment from the direction of
// the measured contact force. Standard deviations are population ones (divide by n), so that
// force RMSE² = std² + (mean − F_D)² holds exactly.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace omnindt::ndt {

struct GaugeReading {
  uint64_t time_us{0};
  double thickness{0.0};  // mm
  uint8_t echo_count{0};
  double velocity{0.0};   // m/s
};

struct ForceSample {
  uint64_t time_us{0};
  double contact_force_n{0.0};                            // λ along the approach axis (N)
  Eigen::Vector3d ft_force_n{Eigen::Vector3d::Zero()};    // compensated F/T force, F/T frame (N)
};

struct ThicknessStats {
  int count{0};
  double mean{0.0}, std{0.0}, min{0.0}, max{0.0};  // mm (NaN when count is 0)
  uint8_t min_echo_count{0};
  double velocity{0.0};  // mean velocity of the samples (m/s)
};
ThicknessStats thicknessStats(const std::vector<GaugeReading> &readings);

struct ForceStats {
  int count{0};
  double mean{0.0}, std{0.0}, rmse{0.0};  // N (NaN when count is 0); rmse against force_setpoint_n
  Eigen::Vector3d mean_ft_force_n{Eigen::Vector3d::Zero()};
};
// Force samples with time_us in [from_us, to_us].
ForceStats forceStats(const std::vector<ForceSample> &samples, uint64_t from_us, uint64_t to_us, double force_setpoint);

// Angle (deg) between the probe axis (tool x) and the surface normal estimated from the measured
// force: the surface pushes the tool along −x when aligned, so the angle is that of −f to +x.
// `force_tool` is the mean F/T force expressed in the tool frame. NaN below min_force (no direction).
double alignmentErrorDeg(const Eigen::Vector3d &force_tool, double min_force = 0.1);

}  // namespace omnindt::ndt
