#pragma once
// Tilt-servo health from angle feedback: the response the allocator's commands should produce
// (the servo model: a position loop with time constant time_constant_s whose speed saturates at
// the unit's rate limit, within its angle range) against the measured angle at the time the measurement was taken. A unit whose
// |measured - expected| stays above error_max_rad for error_time_s does not follow its command
// (seized, slipping, broken linkage): kStuck. A unit whose feedback was seen and then stays
// missing (no sample, or NaN for that unit) for feedback_timeout_s: kSilent. Both latch until
// clearFailures(): a servo that failed once in flight is not trusted again before a restart.
// Units never heard from are not monitored (an airframe without feedback flies as before).
//
// Two clocks: commands carry the monitor's (the allocator's) time, feedback its source's (the
// servo bus, or the simulator's plant, which falls behind the wall clock when it cannot keep up
// in real time). The model is advanced in the feedback's time base: from one sample to the
// next by the difference of their sample times (the time the servos really had to move), fed
// the commands the monitor issued over the same interval of its own clock. A sample's moment
// in the monitor's clock is its receipt minus the delay its source reports (timestamp -
// timestamp_sample), so a constant or growing offset between the clocks does not look like a
// servo that is ahead of or behind its commands.
// Pure: time comes in with every call; no allocation after construction.

#include "allocation/AirframeGeometry.hpp"
#include "util/Expected.hpp"

#include <array>
#include <cstdint>

namespace omnindt::allocation {

struct ServoMonitorConfig {
  double time_constant_s{0.02};    ///< time constant of the expected response below the rate limit [s] (0: none)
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
  /// A feedback sample received at now_us (the monitor's clock); timestamp_us and sample_us are
  /// its publication and sample times in the source's own clock. NaN: no feedback for that unit.
  void measurement(std::uint64_t now_us, std::uint64_t timestamp_us, std::uint64_t sample_us,
                   const std::array<double, kMaxTiltUnits>& angle_rad);
  /// Timeouts; call every cycle after command() and measurement(). Silence counts only while
  /// we are called: after a gap of more than half the timeout, a missing sample gets a full one.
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
  /// When the unit was declared failed (its sample time, in the feedback's clock, for kStuck; now
  /// for kSilent); 0 if not.
  [[nodiscard]] std::uint64_t failedAtUs(int unit) const;
  [[nodiscard]] const ServoMonitorConfig& config() const { return config_; }

 private:
  // Commands of the last cycles (>= 0.5 s at 500 Hz): the model looks up those in force over
  // the interval between two samples, which is at most a few cycles old unless the feedback stalls.
  static constexpr int kHistory = 256;
  struct Command {
    std::uint64_t time_us{0};
    std::array<double, kMaxTiltUnits> angle_rad{};
  };
  // The newest command not after time_us (the oldest kept if all are later).
  [[nodiscard]] const Command& commandAt(std::uint64_t time_us) const;
  [[nodiscard]] const Command& newest(int age) const { return history_[(history_head_ - 1 - age + kHistory) % kHistory]; }
  // The model over dt_s of the feedback's time, driven by the commands of (from_us, to_us] of the
  // monitor's clock (their durations scaled to dt_s).
  void advanceModel(std::uint64_t from_us, std::uint64_t to_us, double dt_s);
  void stepModel(const std::array<double, kMaxTiltUnits>& command, double dt_s);

  ServoMonitorConfig config_{};
  int unit_count_{0};
  std::array<ServoUnitModel, kMaxTiltUnits> units_{};
  std::array<double, kMaxTiltUnits> command_{};   // the latest finite command per unit
  std::array<Command, kHistory> history_{};
  int history_head_{0};   // next slot to write
  int history_size_{0};
  bool have_model_{false};
  std::uint64_t model_sample_us_{0};  // the model's time: the last compared sample (feedback clock)
  std::uint64_t model_command_us_{0}; // the same moment in the monitor's clock
  std::int64_t clock_offset_us_{0};   // our clock - the feedback's, at the last sample's receipt
  std::uint64_t resync_until_us_{0};  // after a clock jump (feedback clock)
  std::uint64_t last_update_us_{0};   // our last update() (0: none yet)
  std::array<double, kMaxTiltUnits> expected_{};  // the modelled output angle
  std::array<std::uint64_t, kMaxTiltUnits> heard_us_{};   // last finite measurement received (0: never)
  std::array<std::uint64_t, kMaxTiltUnits> over_since_us_{};
  std::array<std::uint64_t, kMaxTiltUnits> failed_at_us_{};
  std::array<double, kMaxTiltUnits> error_{};
  std::array<double, kMaxTiltUnits> measured_{};
  std::uint16_t stuck_mask_{0};
  std::uint16_t silent_mask_{0};
};

}  // namespace omnindt::allocation
