#include "arm/ContactBaseOffset.hpp"

#include <cmath>
#include <numbers>

namespace omnindt::arm {
namespace {
double lowPassAlpha(double cutoff_hz, double dt) {
  return cutoff_hz > 0.0 ? 1.0 - std::exp(-2.0 * std::numbers::pi * cutoff_hz * dt) : 1.0;
}
}  // namespace

void ContactBaseOffset::reset() {
  valid_ = false;
  ready_for_s_ = 0.0;
  offset_m_ = 0.0;
  rate_m_s_ = 0.0;
}

void ContactBaseOffset::update(bool pushing, bool ready, double extension_m, double force_n, double stiffness_n_m,
                               double dt) {
  const bool usable = std::isfinite(extension_m) && std::isfinite(force_n) && std::isfinite(stiffness_n_m) &&
                      stiffness_n_m > 0.0 && std::isfinite(dt) && dt > 0.0;
  if (!pushing || !usable) {
    reset();
    return;
  }
  const double alpha = lowPassAlpha(config_.rate_cutoff_hz, dt);
  if (!valid_) {
    ready_for_s_ = ready ? ready_for_s_ + dt : 0.0;
    if (ready_for_s_ < config_.ready_dwell_s) return;
    valid_ = true;
    extension_ref_m_ = extension_m;
    force_ref_n_ = force_n;
    force_filtered_n_ = force_n;
    offset_m_ = 0.0;
    rate_m_s_ = 0.0;
    return;
  }
  force_filtered_n_ += lowPassAlpha(config_.force_cutoff_hz, dt) * (force_n - force_filtered_n_);
  const double offset = (extension_ref_m_ - extension_m) + (force_filtered_n_ - force_ref_n_) / stiffness_n_m;
  rate_m_s_ += alpha * ((offset - offset_m_) / dt - rate_m_s_);
  offset_m_ = offset;
}

}  // namespace omnindt::arm
