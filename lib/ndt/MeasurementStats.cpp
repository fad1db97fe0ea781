#include "ndt/MeasurementStats.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace omnindt::ndt {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

ThicknessStats thicknessStats(const std::vector<GaugeReading> &readings) {
  ThicknessStats s;
  s.count = static_cast<int>(readings.size());
  if (readings.empty()) {
    s.mean = s.std = s.min = s.max = s.velocity = kNaN;
    return s;
  }
  double sum = 0.0, velocity = 0.0;
  s.min = s.max = readings.front().thickness;
  s.min_echo_count = readings.front().echo_count;
  for (const GaugeReading &r : readings) {
    sum += r.thickness;
    velocity += r.velocity;
    s.min = std::min(s.min, r.thickness);
    s.max = std::max(s.max, r.thickness);
    s.min_echo_count = std::min(s.min_echo_count, r.echo_count);
  }
  const double n = static_cast<double>(readings.size());
  s.mean = sum / n;
  s.velocity = velocity / n;
  double squares = 0.0;
  for (const GaugeReading &r : readings) squares += (r.thickness - s.mean) * (r.thickness - s.mean);
  s.std = std::sqrt(squares / n);
  return s;
}

ForceStats forceStats(const std::vector<ForceSample> &samples, uint64_t from_us, uint64_t to_us, double force_setpoint) {
  ForceStats s;
  double sum = 0.0;
  for (const ForceSample &f : samples) {
    if (f.time_us < from_us || f.time_us > to_us) continue;
    ++s.count;
    sum += f.contact_force_n;
    s.mean_ft_force_n += f.ft_force_n;
  }
  if (s.count == 0) {
    s.mean = s.std = s.rmse = kNaN;
    s.mean_ft_force_n.setConstant(kNaN);
    return s;
  }
  const double n = static_cast<double>(s.count);
  s.mean = sum / n;
  s.mean_ft_force_n /= n;
  double squares = 0.0, errors = 0.0;
  for (const ForceSample &f : samples) {
    if (f.time_us < from_us || f.time_us > to_us) continue;
    squares += (f.contact_force_n - s.mean) * (f.contact_force_n - s.mean);
    errors += (f.contact_force_n - force_setpoint) * (f.contact_force_n - force_setpoint);
  }
  s.std = std::sqrt(squares / n);
  s.rmse = std::sqrt(errors / n);
  return s;
}

double alignmentErrorDeg(const Eigen::Vector3d &force_tool, double min_force) {
  if (!force_tool.allFinite() || force_tool.norm() < min_force) return kNaN;
  const double lateral = std::hypot(force_tool.y(), force_tool.z());
  return std::atan2(lateral, -force_tool.x()) * 180.0 / M_PI;
}

}  // namespace omnindt::ndt
