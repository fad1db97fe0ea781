#pragma once
// What the bridge checks on every sample a companion sends before it reaches the bus, and the
// time conversion of its timestamps. Plain functions on the uORB structs the codec decoded, so
// the rules are unit-tested (InboundChecks_test.cpp) and fuzzed (issue 13) without DDS.
//
// Time: inbound timestamps are in the companion's clock (the one its time-sync requests carry).
// They are converted to vehicle time with the converged offset; without one, a stamped sample is
// refused (NO_TIMESYNC) because its time cannot be interpreted. Timestamp 0 means "unstamped":
// commands, setpoints and control modes are then stamped on arrival; visual odometry is refused
// (UNSTAMPED) because the estimator fuses it at its sample time. After conversion a sample older
// than `stale_us` or more than `future_us` ahead is refused.
//
// Per topic (all: Inf is never accepted; NaN only where it means "not set"):
// - visual odometry: pose frame NED or FRD (UNKNOWN only with no pose), velocity frame NED, FRD or
//   body FRD (UNKNOWN only with no velocity); vectors all finite or all NaN; |position| and
//   |velocity| components within limits; q all NaN or of unit norm (within 0.05); variances >= 0
//   or NaN; at least a pose, an attitude or a velocity.
// - trajectory setpoint: needs a control mode (offboard_control_mode) younger than
//   `control_mode_timeout_us` that asks for position, velocity or acceleration; the components
//   that mode does not ask for are cleared to NaN; what remains must set something; components
//   within the position / velocity / acceleration / yaw-rate limits.
// - offboard control mode: position, velocity or acceleration; attitude, body rate, thrust and
//   torque and direct actuator modes are refused (omnindt's offboard mode does not do them).
// - vehicle command: target system 0 (broadcast) or ours; only arm/disarm, set mode, takeoff,
//   land and the NDT trigger; their parameters finite where they are used (arm: 0 or 1; NDT:
//   action 1..3, point id finite or NaN, or the sortie's start / abort (msg/SortiePlanStatus.msg
//   NDT_ACTION_SORTIE_*: upload id in param2, an integer 1..2^24 or NaN); takeoff altitude NaN or
//   0..50 m); from_external set.
// - sortie plan chunk (one piece of an uploaded plan, msg/SortiePlanChunk.msg): upload id not 0,
//   total size 1..MAX_TOTAL_SIZE (RANGE), and a piece that is what its header says: the count
//   that the size needs, the index below it, `length` the piece's share (DATA_SIZE, the rest in
//   the last) (MALFORMED). The bytes beyond `length` are zeroed. Whether the pieces agree with
//   each other and the CRC is lib/sortie/PlanAssembler's to judge.

#include <cstdint>
#include <optional>
#include <string_view>

#include "uorb/topics/offboard_control_mode.hpp"
#include "uorb/topics/offboard_trajectory_setpoint.hpp"
#include "uorb/topics/sortie_plan_chunk.hpp"
#include "uorb/topics/timesync.hpp"
#include "uorb/topics/vehicle_command.hpp"
#include "uorb/topics/vehicle_odometry.hpp"

namespace omnindt::dds {

// Reasons, in the order of msg/DdsBridgeStatus.msg REJECT_* (the bridge static_asserts it).
enum class Reject : uint8_t {
  Malformed,
  NotFinite,
  Range,
  Frame,
  Stale,
  Future,
  NoTimesync,
  Unstamped,
  Rate,
  Unsupported,
  WrongTarget,
  NoControlMode,
  QueueFull,
  TypeMismatch,
  Count
};
const char *to_string(Reject r);

// Which rules a subscription applies; names as in ROMFS/dds/dds_topics.yaml (`check:`).
enum class InboundCheck : uint8_t {
  VisualOdometry,
  TrajectorySetpoint,
  OffboardControlMode,
  VehicleCommand,
  TimesyncRequest,
  SortiePlanChunk
};
std::optional<InboundCheck> parse_inbound_check(std::string_view name);
const char *to_string(InboundCheck c);
// The uORB message (orb_metadata::o_message) a check works on.
const char *uorb_message_of(InboundCheck c);

struct InboundLimits {
  float max_position_m{100.f};       // each NED component
  float max_velocity_m_s{10.f};      // each component
  float max_acceleration_m_s2{10.f};
  float max_yawspeed_rad_s{3.f};
  uint64_t stale_us{500000};
  uint64_t future_us{100000};
  uint8_t system_id{1};
  uint64_t control_mode_timeout_us{1000000};
};

struct InboundClock {
  uint64_t arrival_us{0};  // vehicle clock when the sample arrived
  bool synced{false};      // a companion time sync has converged
  int64_t offset_us{0};    // companion minus vehicle
};

// Converts a companion timestamp in place (0: arrival time, unless `required`).
std::optional<Reject> to_vehicle_time(uint64_t &t, const InboundClock &clock, const InboundLimits &limits,
                                      bool required);

class InboundChecker {
 public:
  explicit InboundChecker(const InboundLimits &limits = {}) : limits_(limits) {}
  void set_limits(const InboundLimits &limits) { limits_ = limits; }
  const InboundLimits &limits() const { return limits_; }

  std::optional<Reject> visual_odometry(vehicle_odometry_s &m, const InboundClock &clock) const;
  std::optional<Reject> trajectory_setpoint(offboard_trajectory_setpoint_s &m, const InboundClock &clock) const;
  // Also remembers an accepted mode for the trajectory setpoints that follow.
  std::optional<Reject> offboard_control_mode(offboard_control_mode_s &m, const InboundClock &clock);
  std::optional<Reject> vehicle_command(vehicle_command_s &m, const InboundClock &clock) const;
  std::optional<Reject> timesync_request(const timesync_s &m) const;
  std::optional<Reject> sortie_plan_chunk(sortie_plan_chunk_s &m, const InboundClock &clock) const;

  // Dispatch on the check kind; `sample` is the uORB struct of uorb_message_of(kind).
  std::optional<Reject> check(InboundCheck kind, void *sample, const InboundClock &clock);

 private:
  InboundLimits limits_;
  offboard_control_mode_s mode_{};
  bool have_mode_{false};
};

// Token bucket: `rate_hz` on average, bursts of `burst` samples. rate 0: unlimited.
class RateLimiter {
 public:
  RateLimiter() = default;
  RateLimiter(double rate_hz, double burst) : rate_(rate_hz), burst_(burst), tokens_(burst) {}
  static double default_burst(double rate_hz) { return rate_hz / 5.0 > 3.0 ? rate_hz / 5.0 : 3.0; }
  bool allow(uint64_t now_us);

 private:
  double rate_{0};
  double burst_{1};
  double tokens_{1};
  uint64_t last_{0};
  bool started_{false};
};

}  // namespace omnindt::dds
