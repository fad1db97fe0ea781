#pragma once
// Landed / airborne from the local position estimate only (no thrust, no range sensor): landed
// after the vehicle has been slow near the ground (or slow while a descent is commanded, which
// catches touchdown on a raised surface) for a time; airborne as soon as it climbs or slides.
// Limits: a hover slower than the thresholds within `alt_max_m` of home for `trigger_s` reads
// as landed; set the thresholds per airframe.

#include <cstdint>

namespace commander {

struct LandDetectorConfig {
  float vz_max_m_s{0.25f};    // |vz| below this counts as still
  float vxy_max_m_s{0.3f};    // horizontal speed below this counts as still
  float alt_max_m{0.2f};      // height above home below which "near the ground"
  float trigger_s{1.0f};      // still-and-low for this long -> landed
};

struct LandDetectorInput {
  uint64_t now_us{0};
  bool armed{false};
  bool estimate_ok{false};        // z, vz, vxy usable
  float altitude_m{0.f};          // above home (up positive)
  float vz_m_s{0.f};              // NED (down positive)
  float vxy_m_s{0.f};
  bool descent_commanded{false};  // land / descend: touchdown may be above home
};

class LandDetector {
 public:
  void setConfig(const LandDetectorConfig &c) { config_ = c; }
  const LandDetectorConfig &config() const { return config_; }
  // Returns the landed state after this sample. Disarmed is always landed.
  bool update(const LandDetectorInput &in);
  bool landed() const { return landed_; }
  // Time since the vehicle was last detected landed (0 while airborne).
  uint64_t landedSinceUs() const { return landed_ ? landed_since_us_ : 0; }
  void reset(uint64_t now_us);

 private:
  LandDetectorConfig config_{};
  bool landed_{true};
  uint64_t still_since_us_{0};  // 0: not currently still
  uint64_t landed_since_us_{0};
};

}  // namespace commander
