// A test companion for the end-to-end DDS tests (test/dds/dds_e2e_test.py): what a companion
// computer does to a vehicle, one scenario per subcommand, over lib/dds like ndt_monitor.
//
//   dds_peer offboard --domain D [--ns NS] --to X,Y,Z [--duration S]
//       time sync, then offboard_control_mode + trajectory_setpoint at 20 Hz; after 1 s
//       DO_SET_MODE offboard and ARM. Prints the vehicle's position (vehicle_local_position over
//       DDS) and exits 0 if it ends within 0.5 m of the target.
//   dds_peer invalid --domain D [--ns NS]
//       sends one invalid sample per refusal reason (and a flood), then prints the counts the
//       bridge reports in dds_bridge_status; exits 0 if they match what was sent.
//   dds_peer stall --domain D [--ns NS]
//       subscribes to every vehicle topic (each with the most its writer offers: reliability,
//       durability, a deep history), prints "ready" once all are matched; the test then freezes
//       it with SIGSTOP, so it acknowledges nothing and its shared-memory ports fill up.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <string>
#include <thread>

#include "dds/TopicTable.hpp"
#include "dds/VehicleLink.hpp"
#include "uorb/topics/dds_bridge_status.hpp"
#include "uorb/topics/offboard_control_mode.hpp"
#include "uorb/topics/offboard_trajectory_setpoint.hpp"
#include "uorb/topics/vehicle_command.hpp"
#include "uorb/topics/vehicle_local_position.hpp"
#include "uorb/topics/vehicle_odometry.hpp"
#include "uorb/topics/vehicle_status.hpp"

using namespace omnindt;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

namespace {

struct Options {
  int domain{0};
  std::string ns;
  float to[3]{0, 0, -1.5f};
  double duration{20};
};

bool wait_sync(dds::VehicleLink &link, double seconds) {
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < end) {
    link.send_timesync_request();
    if (link.synced()) return true;
    std::this_thread::sleep_for(100ms);
  }
  return false;
}

offboard_trajectory_setpoint_s position_setpoint(const float p[3]) {
  offboard_trajectory_setpoint_s s{};
  for (float *v : {s.position, s.velocity, s.acceleration, s.jerk}) {
    for (int i = 0; i < 3; ++i) v[i] = NAN;
  }
  for (int i = 0; i < 3; ++i) s.position[i] = p[i];
  s.yaw = NAN;
  s.yawspeed = NAN;
  return s;
}

vehicle_command_s command(uint32_t id, float p1, float p2 = NAN) {
  vehicle_command_s c{};
  c.command = id;
  c.param1 = p1;
  c.param2 = p2;
  c.param3 = NAN;
  c.param4 = NAN;
  c.param5 = NAN;
  c.param6 = NAN;
  c.param7 = NAN;
  c.target_system = 1;
  c.target_component = 1;
  c.source_system = 254;
  c.source_component = 191;
  return c;
}

int offboard(dds::DdsParticipant &p, const Options &o) {
  std::mutex m;  // (before the link: its callbacks use these until it is gone)
  vehicle_local_position_s pos{};
  vehicle_status_s status{};
  bool have_pos = false;
  dds::VehicleLink link(p, o.ns);
  if (!link.start_timesync().ok()) return 2;
  link.subscribe("vehicle_local_position", "vehicle_local_position", "px4_msgs/msg/VehicleLocalPosition",
                 dds::QosSpec{false, false, 1}, [&](const void *s) {
                   std::lock_guard l(m);
                   std::memcpy(&pos, s, sizeof pos);
                   have_pos = true;
                 });
  link.subscribe("vehicle_status", "vehicle_status", "px4_msgs/msg/VehicleStatus", dds::QosSpec{true, true, 1},
                 [&](const void *s) {
                   std::lock_guard l(m);
                   std::memcpy(&status, s, sizeof status);
                 },
                 dds::MappingOptions{{"failure_detector_status"}, {}});
  auto mode_w = link.publisher("offboard_control_mode", "offboard_control_mode", "px4_msgs/msg/OffboardControlMode",
                               dds::QosSpec{true, false, 1});
  auto sp_w = link.publisher("trajectory_setpoint", "offboard_trajectory_setpoint", "px4_msgs/msg/TrajectorySetpoint",
                             dds::QosSpec{true, false, 1});
  if (!mode_w.ok() || !sp_w.ok()) return 2;
  if (!wait_sync(link, 10)) {
    std::printf("offboard: no time sync\n");
    return 1;
  }
  std::printf("offboard: time sync converged, offset %lld us\n", static_cast<long long>(link.offset_us()));
  const auto start = Clock::now();
  bool engaged = false;
  int tick = 0;
  while (Clock::now() - start < std::chrono::duration<double>(o.duration)) {
    offboard_control_mode_s mode{};
    mode.position = true;
    mode.timestamp = dds::companion_clock_us();
    mode_w.value()->write(&mode);
    auto sp = position_setpoint(o.to);
    sp.timestamp = dds::companion_clock_us();
    sp_w.value()->write(&sp);
    if (!engaged && Clock::now() - start > 1s) {
      link.send_command(command(vehicle_command_s::VEHICLE_CMD_DO_SET_MODE, 1.f, 6.f));  // main mode offboard
      std::this_thread::sleep_for(100ms);
      link.send_command(command(vehicle_command_s::VEHICLE_CMD_COMPONENT_ARM_DISARM, 1.f));
      engaged = true;
      std::printf("offboard: sent mode offboard and arm\n");
    }
    if (++tick % 20 == 0) {
      std::lock_guard l(m);
      std::printf("offboard: t %.1f s position %.2f %.2f %.2f nav %u %s\n",
                  std::chrono::duration<double>(Clock::now() - start).count(), static_cast<double>(pos.x),
                  static_cast<double>(pos.y), static_cast<double>(pos.z), status.nav_state,
                  status.arming_state == vehicle_status_s::ARMING_STATE_ARMED ? "armed" : "disarmed");
      std::fflush(stdout);
    }
    if (tick % 5 == 0) link.send_timesync_request();
    std::this_thread::sleep_for(50ms);
  }
  std::lock_guard l(m);
  const double err = std::sqrt(std::pow(pos.x - o.to[0], 2) + std::pow(pos.y - o.to[1], 2) + std::pow(pos.z - o.to[2], 2));
  std::printf("offboard: final position %.2f %.2f %.2f (target %.2f %.2f %.2f, error %.2f m), nav %u, %s\n",
              static_cast<double>(pos.x), static_cast<double>(pos.y), static_cast<double>(pos.z),
              static_cast<double>(o.to[0]), static_cast<double>(o.to[1]), static_cast<double>(o.to[2]), err,
              status.nav_state, status.arming_state == vehicle_status_s::ARMING_STATE_ARMED ? "armed" : "disarmed");
  return have_pos && err < 0.5 && status.nav_state == vehicle_status_s::NAVIGATION_STATE_OFFBOARD ? 0 : 1;
}

int invalid(dds::DdsParticipant &p, const Options &o) {
  std::mutex m;  // (before the link: its callbacks use these until it is gone)
  dds_bridge_status_s bridge{};
  bool have_bridge = false;
  dds::VehicleLink link(p, o.ns);
  if (!link.start_timesync().ok()) return 2;
  link.subscribe("dds_bridge_status", "dds_bridge_status", nullptr, dds::QosSpec{true, true, 1}, [&](const void *s) {
    std::lock_guard l(m);
    std::memcpy(&bridge, s, sizeof bridge);
    have_bridge = true;
  });
  auto mode_w = link.publisher("offboard_control_mode", "offboard_control_mode", "px4_msgs/msg/OffboardControlMode",
                               dds::QosSpec{true, false, 8});
  auto sp_w = link.publisher("trajectory_setpoint", "offboard_trajectory_setpoint", "px4_msgs/msg/TrajectorySetpoint",
                             dds::QosSpec{true, false, 8});
  auto odom_w = link.publisher("vehicle_visual_odometry", "vehicle_odometry", "px4_msgs/msg/VehicleOdometry",
                               dds::QosSpec{true, false, 8});
  auto cmd_w = link.publisher("vehicle_command", "vehicle_command", "px4_msgs/msg/VehicleCommand", dds::QosSpec{true, false, 64});
  if (!mode_w.ok() || !sp_w.ok() || !odom_w.ok() || !cmd_w.ok()) return 2;
  // Everything matched before the first sample (reliable, volatile: nothing sent earlier arrives).
  const auto until = Clock::now() + 10s;
  while ((mode_w.value()->matched_readers() < 1 || sp_w.value()->matched_readers() < 1 ||
          odom_w.value()->matched_readers() < 1 || cmd_w.value()->matched_readers() < 1) &&
         Clock::now() < until) {
    std::this_thread::sleep_for(50ms);
  }
  std::map<std::string, uint32_t> sent;
  auto pace = [] { std::this_thread::sleep_for(120ms); };  // under every rate limit
  // Before any time sync: a stamped command cannot be interpreted.
  auto stamped = command(vehicle_command_s::VEHICLE_CMD_NAV_LAND, 0.f);
  stamped.timestamp = dds::companion_clock_us();
  cmd_w.value()->write(&stamped);
  ++sent["no_timesync"];
  pace();
  if (!wait_sync(link, 10)) return 1;
  // A setpoint before any control mode.
  const float far[3] = {0, 0, -1};
  auto sp = position_setpoint(far);
  sp_w.value()->write(&sp);
  ++sent["no_control_mode"];
  pace();
  offboard_control_mode_s att{};
  att.attitude = true;
  mode_w.value()->write(&att);
  ++sent["unsupported"];
  pace();
  offboard_control_mode_s pos_mode{};
  pos_mode.position = true;
  mode_w.value()->write(&pos_mode);  // valid: the heartbeat for what follows
  pace();
  sp = position_setpoint(far);
  sp.position[0] = INFINITY;
  sp_w.value()->write(&sp);
  ++sent["not_finite"];
  pace();
  const float beyond[3] = {500, 0, -1};
  sp = position_setpoint(beyond);
  sp_w.value()->write(&sp);
  ++sent["range"];
  pace();
  auto other = command(vehicle_command_s::VEHICLE_CMD_COMPONENT_ARM_DISARM, 1.f);
  other.target_system = 42;
  cmd_w.value()->write(&other);
  ++sent["wrong_target"];
  pace();
  auto reboot = command(246, 1.f);
  cmd_w.value()->write(&reboot);
  ++sent["unsupported"];
  pace();
  auto old = command(vehicle_command_s::VEHICLE_CMD_NAV_LAND, 0.f);
  old.timestamp = dds::companion_clock_us() - 10'000'000;
  cmd_w.value()->write(&old);
  ++sent["stale"];
  pace();
  vehicle_odometry_s odom{};
  odom.timestamp_sample = dds::companion_clock_us();
  odom.pose_frame = 9;
  odom.q[0] = 1;
  for (float *v : {odom.velocity, odom.angular_velocity, odom.position_variance, odom.orientation_variance, odom.velocity_variance}) {
    for (int i = 0; i < 3; ++i) v[i] = NAN;
  }
  odom_w.value()->write(&odom);
  ++sent["frame"];
  pace();
  odom.pose_frame = 1;
  odom.timestamp_sample = 0;
  odom_w.value()->write(&odom);
  ++sent["unstamped"];
  pace();
  // A flood of harmless commands: 30 at once, 20 Hz with bursts of 4 get through.
  auto land = command(vehicle_command_s::VEHICLE_CMD_NAV_LAND, 0.f);
  for (int i = 0; i < 30; ++i) cmd_w.value()->write(&land);
  sent["rate"] += 26;
  std::this_thread::sleep_for(2500ms);  // two status periods
  std::lock_guard l(m);
  if (!have_bridge) {
    std::printf("invalid: no dds_bridge_status\n");
    return 1;
  }
  static const char *names[] = {"malformed", "not_finite", "range", "frame", "stale", "future", "no_timesync",
                                "unstamped", "rate", "unsupported", "wrong_target", "no_control_mode", "queue_full",
                                "type_mismatch"};
  int mismatches = 0;
  uint32_t total = 0;
  for (size_t r = 0; r < sizeof(names) / sizeof(names[0]); ++r) {
    const uint32_t want = sent.count(names[r]) ? sent[names[r]] : 0;
    total += want;
    const bool ok = bridge.rejects[r] == want;
    mismatches += ok ? 0 : 1;
    std::printf("invalid: %-16s sent %3u refused %3u%s\n", names[r], want, bridge.rejects[r], ok ? "" : "  MISMATCH");
  }
  std::printf("invalid: refused in total %llu (sent %u invalid), accepted %llu\n",
              static_cast<unsigned long long>(bridge.samples_rejected), total,
              static_cast<unsigned long long>(bridge.samples_accepted));
  return mismatches == 0 ? 0 : 1;
}

int stall(dds::DdsParticipant &p, const Options &o) {
  dds::VehicleLink link(p, o.ns);
  auto table = dds::load_topic_table(OMNINDT_DDS_TOPICS);
  if (!table.ok()) {
    std::printf("stall: %s\n", table.error().c_str());
    return 2;
  }
  for (const dds::TopicEntry &e : table.value().publications) {
    // The most a reader can ask of each writer: its reliability, its durability, a deep history.
    auto r = link.subscribe(e.wire_name, e.meta->o_message, e.wire->ros_type,
                            dds::QosSpec{e.qos.reliable, e.qos.transient_local, 1000},
                            [](const void *) {}, e.mapping);
    if (!r.ok()) {
      std::printf("stall: %s: %s\n", e.wire_name.c_str(), r.error().c_str());
      return 2;
    }
  }
  const int wanted = static_cast<int>(table.value().publications.size());
  const auto until = Clock::now() + 20s;
  while (link.matched_subscriptions() < wanted && Clock::now() < until) std::this_thread::sleep_for(50ms);
  std::this_thread::sleep_for(500ms);  // the first samples (and transient-local history) arrive
  std::printf("ready %d of %d\n", link.matched_subscriptions(), wanted);
  std::fflush(stdout);
  for (;;) std::this_thread::sleep_for(1s);
}

}  // namespace

int main(int argc, char **argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: dds_peer offboard|invalid|stall --domain D [--ns NS] [--to X,Y,Z] [--duration S]\n");
    return 2;
  }
  const std::string mode = argv[1];
  Options o;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--domain") {
      o.domain = std::stoi(v);
    } else if (a == "--ns") {
      o.ns = v;
    } else if (a == "--duration") {
      o.duration = std::stod(v);
    } else if (a == "--to") {
      if (std::sscanf(v.c_str(), "%f,%f,%f", &o.to[0], &o.to[1], &o.to[2]) != 3) return 2;
    } else {
      return 2;
    }
  }
  dds::ParticipantConfig cfg;
  cfg.domain_id = o.domain;
  cfg.name = "dds_peer";
  auto p = dds::DdsParticipant::create(cfg);
  if (!p.ok()) {
    std::fprintf(stderr, "dds_peer: %s\n", p.error().c_str());
    return 2;
  }
  if (mode == "offboard") return offboard(*p.value(), o);
  if (mode == "invalid") return invalid(*p.value(), o);
  if (mode == "stall") return stall(*p.value(), o);
  return 2;
}
