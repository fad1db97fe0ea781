#pragma once
// Landed / airborne from the local position estimate (no range sensor): landed after the vehicle
// has been slow near the ground (or slow while a descent is commanded, which catches touchdown on
// a raised surface) for a time; airborne as soon as it climbs or slides.
// Without a trusted estimate (lost, or dead reckoning during a failsafe descent) it falls back on
// thrust and the IMU: the ground holds the vehicle when the controller asks for clearly less than
// hover thrust (low_thrust_ratio of the hover thrust learned in flight) while the accelerometer
// still reads one g and the body does not rotate; held for trigger_s, that is a landing. In the
// air, thrust that low would show as downward acceleration (the accelerometer under g).
// Limits: a hover slower than the thresholds within `alt_max_m` of home for `trigger_s` reads
// as landed; a descent so fast that drag carries the missing thrust reads as landed too; set
// the thresholds per airframe.

#include <cstdint>

namespace commander {

struct LandDetectorConfig {
  float vz_max_m_s{0.25f};    // |vz| below this counts as still
  float vxy_max_m_s{0.3f};    // horizontal speed below this counts as still
  float alt_max_m{0.2f};      // height above home below which "near the ground"
  float trigger_s{1.0f};      // still-and-low for this long -> landed
  // Fallback without an estimate.
  float low_thrust_ratio{0.85f};  // body-z thrust under this share of hover thrust: "held up"
  float accel_tol_m_s2{0.7f};     // | |specific force| - g | under this: not accelerating
  float rate_max_rad_s{0.5f};     // body rate under this: not rotating
};

struct LandDetectorInput {
  uint64_t now_us{0};
  bool armed{false};
  bool estimate_ok{false};        // z, vz, vxy usable
  float altitude_m{0.f};          // above home (up positive)
  float vz_m_s{0.f};              // NED (down positive)
  float vxy_m_s{0.f};
  bool descent_commanded{false};  // land / descend: touchdown may be above home
  // Thrust and IMU (the fallback): body-z thrust setpoint magnitude (normalised), low-passed
  // specific force magnitude (m/s^2) and body rate magnitude (rad/s).
  bool thrust_ok{false};
  float thrust_z{0.f};
  bool inertial_ok{false};
  float specific_force_m_s2{0.f};
  float rate_rad_s{0.f};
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
  // Body-z thrust of a still hover, learned while the estimate says so (0: not learned yet).
  float hoverThrust() const { return hover_thrust_; }

 private:
  bool updateWithoutEstimate(const LandDetectorInput &in);
  // Landed once the landing conditions have held for trigger_s without a break.
  bool confirmWhileStill(uint64_t now_us);
  LandDetectorConfig config_{};
  bool landed_{true};
  uint64_t still_since_us_{0};  // 0: not currently still
  uint64_t landed_since_us_{0};
  float hover_thrust_{0.f};
};

}  // namespace commander
