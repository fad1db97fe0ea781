#include "commander/LandDetector.hpp"

#include <cmath>

namespace commander {

void LandDetector::reset(uint64_t now_us) {
  landed_ = true;
  landed_since_us_ = now_us;
  still_since_us_ = 0;
}

bool LandDetector::update(const LandDetectorInput &in) {
  if (!in.armed) {
    if (!landed_) landed_since_us_ = in.now_us;
    landed_ = true;
    still_since_us_ = 0;
    return landed_;
  }
  if (!in.estimate_ok || !std::isfinite(in.vz_m_s) || !std::isfinite(in.vxy_m_s) || !std::isfinite(in.altitude_m)) {
    return updateWithoutEstimate(in);
  }
  if (landed_) {
    // Climbing or being moved sideways means we have left the ground.
    if (in.vz_m_s < -config_.vz_max_m_s || in.vxy_m_s > 2.f * config_.vxy_max_m_s ||
        (in.altitude_m > 2.f * config_.alt_max_m && !in.descent_commanded)) {
      landed_ = false;
      still_since_us_ = 0;
    }
    return landed_;
  }
  const bool still = std::fabs(in.vz_m_s) < config_.vz_max_m_s && in.vxy_m_s < config_.vxy_max_m_s;
  const bool low = in.altitude_m < config_.alt_max_m || in.descent_commanded;
  if (still && !low && in.thrust_ok && std::isfinite(in.thrust_z) && in.thrust_z > 0.f) {
    // A still hover in the air: what hovering takes (slow average, seeded by the first sample).
    hover_thrust_ = hover_thrust_ > 0.f ? hover_thrust_ + 0.02f * (in.thrust_z - hover_thrust_) : in.thrust_z;
  }
  if (!(still && low)) {
    still_since_us_ = 0;
    return landed_;
  }
  return confirmWhileStill(in.now_us);
}

bool LandDetector::updateWithoutEstimate(const LandDetectorInput &in) {
  if (landed_) {
    still_since_us_ = 0;
    return landed_;  // taking off is judged with an estimate only
  }
  constexpr float kG = 9.80665f;
  const bool held_up = in.thrust_ok && in.inertial_ok && hover_thrust_ > 0.f && std::isfinite(in.thrust_z) &&
                       std::isfinite(in.specific_force_m_s2) && std::isfinite(in.rate_rad_s) &&
                       in.thrust_z < config_.low_thrust_ratio * hover_thrust_ &&
                       std::fabs(in.specific_force_m_s2 - kG) < config_.accel_tol_m_s2 &&
                       in.rate_rad_s < config_.rate_max_rad_s;
  if (!held_up) {
    still_since_us_ = 0;
    return landed_;
  }
  return confirmWhileStill(in.now_us);
}

bool LandDetector::confirmWhileStill(uint64_t now_us) {
  if (still_since_us_ == 0) still_since_us_ = now_us == 0 ? 1 : now_us;
  if (static_cast<double>(now_us - still_since_us_) >= static_cast<double>(config_.trigger_s) * 1e6) {
    landed_ = true;
    landed_since_us_ = now_us;
  }
  return landed_;
}

}  // namespace commander
