#pragma once
// Tilt-servo health from angle feedback: the response the allocator's commands should produce
// (the servo model: first-order lag time_constant_s, then the unit's rate limit, within its
// angle range) against the measured angle at the time the measurement was taken. A unit whose
// |measured - expected| stays above error_max_rad for error_time_s does not follow its command
// (seized, slipping, broken linkage): kStuck. A unit whose feedback was seen and then stays
// missing (no sample, or NaN for that unit) for feedback_timeout_s: kSilent. Both latch until
// clearFailures(): a servo that failed once in flight is not trusted again before a restart.
// Units never heard from are not monitored (an airframe without feedback flies as before).
// Pure: time comes in with every call; no allocation after construction.

#include "allocation/AirframeGeometry.hpp"
#include "util/Expected.hpp"

#include <array>
#include <cstdint>

namespace omnindt::allocation {

struct ServoMonitorConfig {
  double time_constant_s{0.02};    ///< lag of the expected response [s] (0: none)
  double error_max_rad{0.05};      ///< |measured - expected| bound [rad]
  double error_time_s{0.1};        ///< above the bound this long: stuck [s]
  double feedback_timeout_s{0.1};  ///< no measurement this long (once seen): silent [s]
  /// Finite, error_max_rad > 0, error_time_s >= 0, feedback_timeout_s > 0, time_constant_s >= 0.
  [[nodiscard]] Status validate() const;
};

/// Per unit: what the servo can do (from the airframe geometry).
struct ServoUnitModel {
  double rate_limit_rad_s{3.14};
  double angle_min_rad{-2.0};
  double angle_max_rad{2.0};
};

enum class ServoHealth : std::uint8_t { kUnmonitored = 0, kOk, kStuck, kSilent };
const char* toString(ServoHealth health);

class ServoHealthMonitor {
 public:
  ServoHealthMonitor();
  /// Refused (nothing changes) on an invalid config or unit count; latched failures survive a
  /// reconfiguration (a parameter change does not forgive a seized servo).
  Status configure(const ServoMonitorConfig& config, int unit_count,
                   const std::array<ServoUnitModel, kMaxTiltUnits>& units);
  /// The command of this cycle (rad, the allocator's unit angles) at now_us; non-finite entries
  /// keep the previous command.
  void command(std::uint64_t now_us, const std::array<double, kMaxTiltUnits>& angle_rad);
  /// A feedback sample taken at sample_us, received at now_us; NaN: no feedback for that unit.
  void measurement(std::uint64_t now_us, std::uint64_t sample_us, const std::array<double, kMaxTiltUnits>& angle_rad);
  /// Timeouts; call every cycle after command() and measurement().
  void update(std::uint64_t now_us);
  void clearFailures();

  [[nodiscard]] ServoHealth health(int unit) const;
  [[nodiscard]] std::uint16_t failedMask() const { return stuck_mask_ | silent_mask_; }
  [[nodiscard]] std::uint16_t stuckMask() const { return stuck_mask_; }
  [[nodiscard]] std::uint16_t silentMask() const { return silent_mask_; }
  /// measured - expected of the last compared sample (NaN before one).
  [[nodiscard]] double error(int unit) const;
  /// Low-passed measured angle (NaN before a sample): where a stuck unit is held.
  [[nodiscard]] double measuredAngle(int unit) const;
  /// When the unit was declared failed (sample time for kStuck, now for kSilent); 0 if not.
  [[nodiscard]] std::uint64_t failedAtUs(int unit) const;
  [[nodiscard]] const ServoMonitorConfig& config() const { return config_; }

 private:
  static constexpr int kHistory = 128;  // expected angles of the last cycles (>= 0.25 s at 500 Hz)
  struct Entry {
    std::uint64_t time_us{0};
    std::array<double, kMaxTiltUnits> expected{};
  };
  [[nodiscard]] const Entry* expectedAt(std::uint64_t sample_us) const;

  ServoMonitorConfig config_{};
  int unit_count_{0};
  std::array<ServoUnitModel, kMaxTiltUnits> units_{};
  bool have_command_{false};
  std::uint64_t last_command_us_{0};
  std::array<double, kMaxTiltUnits> command_{};
  std::array<double, kMaxTiltUnits> lagged_{};    // after the first-order lag, before the rate limit
  std::array<double, kMaxTiltUnits> expected_{};  // the modelled output angle
  std::array<Entry, kHistory> history_{};
  int history_head_{0};   // next slot to write
  int history_size_{0};
  std::array<std::uint64_t, kMaxTiltUnits> heard_us_{};   // last finite measurement received (0: never)
  std::array<std::uint64_t, kMaxTiltUnits> over_since_us_{};
  std::array<std::uint64_t, kMaxTiltUnits> failed_at_us_{};
  std::array<double, kMaxTiltUnits> error_{};
  std::array<double, kMaxTiltUnits> measured_{};
  std::uint16_t stuck_mask_{0};
  std::uint16_t silent_mask_{0};
};

}  // namespace omnindt::allocation
