#include "dds/InboundChecks.hpp"

#include <algorithm>
#include <cmath>

#include "uorb/topics/sortie_plan_status.hpp"

namespace omnindt::dds {

const char *to_string(Reject r) {
  switch (r) {
    case Reject::Malformed: return "malformed";
    case Reject::NotFinite: return "not_finite";
    case Reject::Range: return "range";
    case Reject::Frame: return "frame";
    case Reject::Stale: return "stale";
    case Reject::Future: return "future";
    case Reject::NoTimesync: return "no_timesync";
    case Reject::Unstamped: return "unstamped";
    case Reject::Rate: return "rate";
    case Reject::Unsupported: return "unsupported";
    case Reject::WrongTarget: return "wrong_target";
    case Reject::NoControlMode: return "no_control_mode";
    case Reject::QueueFull: return "queue_full";
    case Reject::TypeMismatch: return "type_mismatch";
    case Reject::Count: break;
  }
  return "?";
}

namespace {
struct CheckName {
  InboundCheck check;
  const char *name;
  const char *uorb;
};
constexpr CheckName kChecks[] = {
    {InboundCheck::VisualOdometry, "visual_odometry", "vehicle_odometry"},
    {InboundCheck::TrajectorySetpoint, "trajectory_setpoint", "offboard_trajectory_setpoint"},
    {InboundCheck::OffboardControlMode, "offboard_control_mode", "offboard_control_mode"},
    {InboundCheck::VehicleCommand, "vehicle_command", "vehicle_command"},
    {InboundCheck::TimesyncRequest, "timesync", "timesync"},
    {InboundCheck::SortiePlanChunk, "sortie_plan_chunk", "sortie_plan_chunk"},
};

// All finite, or all NaN (not given). Anything else (Inf, a partial vector) is refused.
enum class Vec { Given, Unset, Bad };
Vec classify(const float *v, int n) {
  int nan = 0;
  for (int i = 0; i < n; ++i) {
    if (std::isnan(v[i])) {
      ++nan;
    } else if (!std::isfinite(v[i])) {
      return Vec::Bad;
    }
  }
  return nan == 0 ? Vec::Given : (nan == n ? Vec::Unset : Vec::Bad);
}

bool within(const float *v, int n, float limit) {
  for (int i = 0; i < n; ++i) {
    if (std::fabs(v[i]) > limit) return false;
  }
  return true;
}

// Finite components within limit; NaN allowed per component (trajectory setpoints control axes
// one by one). Inf refused.
std::optional<Reject> per_axis(const float *v, int n, float limit) {
  for (int i = 0; i < n; ++i) {
    if (std::isnan(v[i])) continue;
    if (!std::isfinite(v[i])) return Reject::NotFinite;
    if (std::fabs(v[i]) > limit) return Reject::Range;
  }
  return std::nullopt;
}

bool any_set(const float *v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isnan(v[i])) return true;
  }
  return false;
}

void clear(float *v, int n) {
  for (int i = 0; i < n; ++i) v[i] = NAN;
}

bool finite_or_nan(float v) { return std::isnan(v) || std::isfinite(v); }
bool finite_or_nan(double v) { return std::isnan(v) || std::isfinite(v); }

}  // namespace

std::optional<InboundCheck> parse_inbound_check(std::string_view name) {
  for (const CheckName &c : kChecks) {
    if (name == c.name) return c.check;
  }
  return std::nullopt;
}

const char *to_string(InboundCheck check) {
  for (const CheckName &c : kChecks) {
    if (c.check == check) return c.name;
  }
  return "?";
}

const char *uorb_message_of(InboundCheck check) {
  for (const CheckName &c : kChecks) {
    if (c.check == check) return c.uorb;
  }
  return "?";
}

std::optional<Reject> to_vehicle_time(uint64_t &t, const InboundClock &clock, const InboundLimits &limits,
                                      bool required) {
  if (t == 0) {
    if (required) return Reject::Unstamped;
    t = clock.arrival_us;
    return std::nullopt;
  }
  if (!clock.synced) return Reject::NoTimesync;
  // Unsigned, with the borrow and the carry checked: a stamp from the wire is any 64-bit value,
  // and the signed difference of such a stamp and the offset can overflow (found by fuzzing).
  uint64_t v = 0;
  if (clock.offset_us >= 0) {
    if (t < static_cast<uint64_t>(clock.offset_us)) return Reject::Stale;  // before the vehicle's clock began
    v = t - static_cast<uint64_t>(clock.offset_us);
  } else if (__builtin_add_overflow(t, 0 - static_cast<uint64_t>(clock.offset_us), &v)) {
    return Reject::Future;  // beyond any 64-bit time
  }
  const uint64_t now = clock.arrival_us;
  if (v > now && v - now > limits.future_us) return Reject::Future;
  if (v < now && now - v > limits.stale_us) return Reject::Stale;
  t = v;
  return std::nullopt;
}

std::optional<Reject> InboundChecker::visual_odometry(vehicle_odometry_s &m, const InboundClock &clock) const {
  const Vec pos = classify(m.position, 3), q = classify(m.q, 4), vel = classify(m.velocity, 3);
  if (pos == Vec::Bad || q == Vec::Bad || vel == Vec::Bad) return Reject::NotFinite;
  if (classify(m.angular_velocity, 3) == Vec::Bad) return Reject::NotFinite;
  if (pos == Vec::Unset && q == Vec::Unset && vel == Vec::Unset) return Reject::NotFinite;  // nothing to fuse
  const bool pose_given = pos == Vec::Given || q == Vec::Given;
  const bool pose_frame_ok =
      m.pose_frame == vehicle_odometry_s::POSE_FRAME_NED || m.pose_frame == vehicle_odometry_s::POSE_FRAME_FRD;
  if (pose_given && !pose_frame_ok) return Reject::Frame;
  if (!pose_given && m.pose_frame != vehicle_odometry_s::POSE_FRAME_UNKNOWN && !pose_frame_ok) return Reject::Frame;
  const bool vel_frame_ok = m.velocity_frame == vehicle_odometry_s::VELOCITY_FRAME_NED ||
                            m.velocity_frame == vehicle_odometry_s::VELOCITY_FRAME_FRD ||
                            m.velocity_frame == vehicle_odometry_s::VELOCITY_FRAME_BODY_FRD;
  if (vel == Vec::Given && !vel_frame_ok) return Reject::Frame;
  if (vel != Vec::Given && m.velocity_frame != vehicle_odometry_s::VELOCITY_FRAME_UNKNOWN && !vel_frame_ok) {
    return Reject::Frame;
  }
  if (pos == Vec::Given && !within(m.position, 3, limits_.max_position_m)) return Reject::Range;
  if (vel == Vec::Given && !within(m.velocity, 3, limits_.max_velocity_m_s)) return Reject::Range;
  if (q == Vec::Given) {
    double n2 = 0;
    for (float c : m.q) n2 += static_cast<double>(c) * static_cast<double>(c);
    const double n = std::sqrt(n2);
    if (std::fabs(n - 1.0) > 0.05) return Reject::Range;
  }
  for (const float *var : {m.position_variance, m.orientation_variance, m.velocity_variance}) {
    for (int i = 0; i < 3; ++i) {
      if (std::isnan(var[i])) continue;
      if (!std::isfinite(var[i])) return Reject::NotFinite;
      if (var[i] < 0.f) return Reject::Range;
    }
  }
  if (m.quality < -1 || m.quality > 100) return Reject::Range;
  if (auto r = to_vehicle_time(m.timestamp_sample, clock, limits_, true)) return r;
  m.timestamp = clock.arrival_us;
  return std::nullopt;
}

std::optional<Reject> InboundChecker::trajectory_setpoint(offboard_trajectory_setpoint_s &m,
                                                          const InboundClock &clock) const {
  if (!have_mode_ || clock.arrival_us - mode_.timestamp > limits_.control_mode_timeout_us) {
    return Reject::NoControlMode;
  }
  for (const float *v : {m.position, m.velocity, m.acceleration, m.jerk}) {
    for (int i = 0; i < 3; ++i) {
      if (!finite_or_nan(v[i])) return Reject::NotFinite;
    }
  }
  if (!finite_or_nan(m.yaw) || !finite_or_nan(m.yawspeed)) return Reject::NotFinite;
  // What the mode does not ask for is not controlled, whatever the setpoint says.
  if (!mode_.position) clear(m.position, 3);
  if (!mode_.velocity) clear(m.velocity, 3);
  if (!mode_.acceleration) clear(m.acceleration, 3);
  if (!any_set(m.position, 3) && !any_set(m.velocity, 3) && !any_set(m.acceleration, 3)) {
    return Reject::NoControlMode;  // nothing left that the announced mode allows
  }
  if (auto r = per_axis(m.position, 3, limits_.max_position_m)) return r;
  if (auto r = per_axis(m.velocity, 3, limits_.max_velocity_m_s)) return r;
  if (auto r = per_axis(m.acceleration, 3, limits_.max_acceleration_m_s2)) return r;
  if (!std::isnan(m.yawspeed) && std::fabs(m.yawspeed) > limits_.max_yawspeed_rad_s) return Reject::Range;
  return to_vehicle_time(m.timestamp, clock, limits_, false);
}

std::optional<Reject> InboundChecker::offboard_control_mode(offboard_control_mode_s &m, const InboundClock &clock) {
  if (m.attitude || m.body_rate || m.thrust_and_torque || m.direct_actuator) return Reject::Unsupported;
  if (!m.position && !m.velocity && !m.acceleration) return Reject::Unsupported;
  if (auto r = to_vehicle_time(m.timestamp, clock, limits_, false)) return r;
  mode_ = m;
  mode_.timestamp = clock.arrival_us;  // the heartbeat's age is judged by arrival
  have_mode_ = true;
  return std::nullopt;
}

std::optional<Reject> InboundChecker::vehicle_command(vehicle_command_s &m, const InboundClock &clock) const {
  if (m.target_system != 0 && m.target_system != limits_.system_id) return Reject::WrongTarget;
  for (float p : {m.param1, m.param2, m.param3, m.param4, m.param7}) {
    if (!finite_or_nan(p)) return Reject::NotFinite;
  }
  if (!finite_or_nan(m.param5) || !finite_or_nan(m.param6)) return Reject::NotFinite;
  switch (m.command) {
    case vehicle_command_s::VEHICLE_CMD_COMPONENT_ARM_DISARM:
      if (m.param1 != 0.f && m.param1 != 1.f) return Reject::Range;
      break;
    case vehicle_command_s::VEHICLE_CMD_DO_SET_MODE:
      if (!std::isfinite(m.param1) || !std::isfinite(m.param2)) return Reject::NotFinite;
      break;
    case vehicle_command_s::VEHICLE_CMD_NAV_TAKEOFF:
      if (!std::isnan(m.param7) && (m.param7 < 0.f || m.param7 > 50.f)) return Reject::Range;
      break;
    case vehicle_command_s::VEHICLE_CMD_NAV_LAND:
      break;
    case vehicle_command_s::VEHICLE_CMD_DO_NDT:
      if (m.param1 == sortie_plan_status_s::NDT_ACTION_SORTIE_START ||
          m.param1 == sortie_plan_status_s::NDT_ACTION_SORTIE_ABORT) {
        // param2: an upload id (exact in a float up to 2^24) or NaN.
        if (!std::isnan(m.param2) && (m.param2 != std::floor(m.param2) || m.param2 < 1.f || m.param2 > 16777216.f)) {
          return Reject::Range;
        }
        break;
      }
      if (m.param1 != vehicle_command_s::NDT_ACTION_START && m.param1 != vehicle_command_s::NDT_ACTION_NEXT &&
          m.param1 != vehicle_command_s::NDT_ACTION_ABORT) {
        return std::isfinite(m.param1) ? Reject::Range : Reject::NotFinite;
      }
      if (!std::isnan(m.param2) && (m.param2 != std::floor(m.param2) || m.param2 > 4.0e9f)) return Reject::Range;
      break;
    default:
      return Reject::Unsupported;
  }
  if (auto r = to_vehicle_time(m.timestamp, clock, limits_, false)) return r;
  m.from_external = true;
  return std::nullopt;
}

std::optional<Reject> InboundChecker::timesync_request(const timesync_s &m) const {
  if (m.client_send == 0) return Reject::Unstamped;
  return std::nullopt;
}

std::optional<Reject> InboundChecker::sortie_plan_chunk(sortie_plan_chunk_s &m, const InboundClock &clock) const {
  constexpr size_t kData = sortie_plan_chunk_s::DATA_SIZE;
  static_assert(sizeof(m.data) == kData, "DATA_SIZE is the size of data");
  if (m.upload_id == 0) return Reject::Range;
  if (m.total_size == 0 || m.total_size > sortie_plan_chunk_s::MAX_TOTAL_SIZE) return Reject::Range;
  const size_t count = (static_cast<size_t>(m.total_size) + kData - 1) / kData;
  if (m.chunk_count != count || m.chunk_index >= m.chunk_count) return Reject::Malformed;
  const size_t share = std::min(kData, static_cast<size_t>(m.total_size) - static_cast<size_t>(m.chunk_index) * kData);
  if (m.length != share) return Reject::Malformed;
  std::fill(m.data + m.length, m.data + kData, uint8_t{0});
  return to_vehicle_time(m.timestamp, clock, limits_, false);
}

std::optional<Reject> InboundChecker::check(InboundCheck kind, void *sample, const InboundClock &clock) {
  switch (kind) {
    case InboundCheck::VisualOdometry: return visual_odometry(*static_cast<vehicle_odometry_s *>(sample), clock);
    case InboundCheck::TrajectorySetpoint:
      return trajectory_setpoint(*static_cast<offboard_trajectory_setpoint_s *>(sample), clock);
    case InboundCheck::OffboardControlMode:
      return offboard_control_mode(*static_cast<offboard_control_mode_s *>(sample), clock);
    case InboundCheck::VehicleCommand: return vehicle_command(*static_cast<vehicle_command_s *>(sample), clock);
    case InboundCheck::TimesyncRequest: return timesync_request(*static_cast<const timesync_s *>(sample));
    case InboundCheck::SortiePlanChunk: return sortie_plan_chunk(*static_cast<sortie_plan_chunk_s *>(sample), clock);
  }
  return Reject::Unsupported;
}

bool RateLimiter::allow(uint64_t now_us) {
  if (rate_ <= 0) return true;
  if (!started_) {
    started_ = true;
    last_ = now_us;
  }
  // Time never runs backwards for the bucket (callers may mix sample and arrival times).
  if (now_us > last_) {
    tokens_ += static_cast<double>(now_us - last_) * 1e-6 * rate_;
    last_ = now_us;
  }
  if (tokens_ > burst_) tokens_ = burst_;
  if (tokens_ < 1.0) return false;
  tokens_ -= 1.0;
  return true;
}

}  // namespace omnindt::dds
