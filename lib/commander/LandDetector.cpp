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
    still_since_us_ = 0;
    return landed_;  // no evidence either way: keep the state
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
  if (!(still && low)) {
    still_since_us_ = 0;
    return landed_;
  }
  if (still_since_us_ == 0) still_since_us_ = in.now_us == 0 ? 1 : in.now_us;
  if (static_cast<double>(in.now_us - still_since_us_) >= static_cast<double>(config_.trigger_s) * 1e6) {
    landed_ = true;
    landed_since_us_ = in.now_us;
  }
  return landed_;
}

}  // namespace commander
