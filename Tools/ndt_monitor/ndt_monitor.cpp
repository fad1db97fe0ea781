// ndt_monitor: a companion-side program (no ROS) that watches the NDT inspection of one or more
// vehicles over DDS, records it as CSV, and sends the NDT trigger commands.
//
//   ndt_monitor [--domain N] [--vehicle NS]... [--csv FILE] [--duration S]
//               [--trigger ACTION[:POINT][@SECONDS]]... [--quiet] [--xml FILE --profile NAME]
//
// --vehicle     a vehicle's DDS namespace (repeat for a fleet; "" or omitted: no namespace)
// --trigger     start|next|abort, optionally a point id and a time after start (default 0):
//               sends vehicle_command VEHICLE_CMD_DO_NDT to every vehicle, stamped with the
//               companion clock once its time sync has converged (it waits up to 5 s for it)
// --csv         one line per mission status and per measurement, with the vehicle's namespace
// --duration    seconds to run (default: until interrupted)
// --xml/--profile  a Fast DDS profile for real networks (default: loopback only)
//
// Prints mission phase changes, measurements and vehicle state as they come, and a per-vehicle,
// per-topic summary (samples and rate from the vehicle's own timestamps) at the end.
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "dds/TopicTable.hpp"
#include "dds/VehicleLink.hpp"
#include "uorb/topics/dds_bridge_status.hpp"
#include "uorb/topics/ndt_mission_status.hpp"
#include "uorb/topics/thickness_measurement.hpp"
#include "uorb/topics/vehicle_command.hpp"
#include "uorb/topics/vehicle_command_ack.hpp"
#include "uorb/topics/vehicle_status.hpp"

using namespace omnindt;
using namespace std::chrono_literals;

namespace {

std::atomic<bool> g_stop{false};

const char *phase_name(uint8_t p) {
  static const char *names[] = {"IDLE", "HOME", "PRIME", "TARE", "APPROACH", "CONTACT", "MEASURE", "RETRACT", "ABORT"};
  return p < sizeof(names) / sizeof(names[0]) ? names[p] : "?";
}

const char *nav_name(uint8_t n) {
  switch (n) {
    case vehicle_status_s::NAVIGATION_STATE_POSCTL: return "position";
    case vehicle_status_s::NAVIGATION_STATE_AUTO_LOITER: return "hold";
    case vehicle_status_s::NAVIGATION_STATE_DESCEND: return "descend";
    case vehicle_status_s::NAVIGATION_STATE_OFFBOARD: return "offboard";
    case vehicle_status_s::NAVIGATION_STATE_AUTO_TAKEOFF: return "takeoff";
    case vehicle_status_s::NAVIGATION_STATE_AUTO_LAND: return "land";
    default: return "other";
  }
}

struct Trigger {
  uint8_t action;
  float point;
  double at_s;
};

struct TopicStats {
  uint64_t count{0};
  uint64_t first{0};
  uint64_t last{0};
  void add(uint64_t vehicle_us) {
    if (count == 0) first = vehicle_us;
    last = vehicle_us;
    ++count;
  }
  double rate() const { return count > 1 && last > first ? static_cast<double>(count - 1) * 1e6 / static_cast<double>(last - first) : 0; }
};

class Monitor {
 public:
  Monitor(bool quiet, std::ofstream *csv) : quiet_(quiet), csv_(csv) {
    if (csv_ != nullptr) {
      *csv_ << "vehicle,topic,companion_time_us,vehicle_time_us,phase,point_id,cycle,active,source,status,reason,"
               "thickness_mean_mm,thickness_std_mm,thickness_min_mm,thickness_max_mm,sample_count,force_mean_n,"
               "nav_state,arming_state\n";
    }
  }

  // The readers go first: their callbacks (Fast DDS threads) use everything below.
  ~Monitor() { links_.clear(); }

  bool add_vehicle(dds::DdsParticipant &p, const std::string &ns) {
    auto link = std::make_unique<dds::VehicleLink>(p, ns);
    dds::VehicleLink *l = link.get();
    const std::string label = ns.empty() ? "vehicle" : ns;
    bool ok = true;
    auto report = [&](Expected<bool> r) {
      if (!r.ok()) {
        std::fprintf(stderr, "ndt_monitor: %s: %s\n", label.c_str(), r.error().c_str());
        ok = false;
      }
    };
    report(l->subscribe("ndt_mission_status", "ndt_mission_status", nullptr, dds::QosSpec{true, true, 1},
                        [this, label, l](const void *s) { on_status(label, *l, *static_cast<const ndt_mission_status_s *>(s)); }));
    report(l->subscribe("thickness_measurement", "thickness_measurement", nullptr, dds::QosSpec{true, true, 16},
                        [this, label, l](const void *s) {
                          on_measurement(label, *l, *static_cast<const thickness_measurement_s *>(s));
                        }));
    report(l->subscribe("vehicle_status", "vehicle_status", "px4_msgs/msg/VehicleStatus", dds::QosSpec{true, true, 1},
                        [this, label, l](const void *s) { on_vehicle(label, *l, *static_cast<const vehicle_status_s *>(s)); },
                        dds::MappingOptions{{"failure_detector_status"}, {}}));
    report(l->subscribe("vehicle_command_ack", "vehicle_command_ack", "px4_msgs/msg/VehicleCommandAck",
                        dds::QosSpec{true, false, 8},
                        [this, label](const void *s) { on_ack(label, *static_cast<const vehicle_command_ack_s *>(s)); }));
    report(l->subscribe("dds_bridge_status", "dds_bridge_status", nullptr, dds::QosSpec{true, true, 1},
                        [this, label](const void *s) { on_bridge(label, *static_cast<const dds_bridge_status_s *>(s)); }));
    report(l->start_timesync());
    links_.push_back(std::move(link));
    return ok;
  }

  void tick() {
    for (auto &l : links_) l->send_timesync_request();
  }

  bool all_synced() const {
    for (const auto &l : links_) {
      if (!l->synced()) return false;
    }
    return true;
  }

  void trigger(const Trigger &t) {
    for (auto &l : links_) {
      vehicle_command_s cmd{};
      cmd.command = vehicle_command_s::VEHICLE_CMD_DO_NDT;
      cmd.param1 = t.action;
      cmd.param2 = t.point;
      cmd.param3 = NAN;
      cmd.param4 = NAN;
      cmd.param5 = NAN;
      cmd.param6 = NAN;
      cmd.param7 = NAN;
      cmd.target_system = 0;
      cmd.source_system = 254;
      cmd.source_component = 191;  // MAV_COMP_ID_ONBOARD_COMPUTER
      const bool ok = l->send_command(cmd);
      std::lock_guard lock(print_);
      std::printf("[%s] sent NDT %s%s (point %s)\n", l->ns().empty() ? "vehicle" : l->ns().c_str(),
                  t.action == 1 ? "start" : t.action == 2 ? "next" : "abort", ok ? "" : " FAILED",
                  std::isnan(t.point) ? "kept" : std::to_string(static_cast<long>(t.point)).c_str());
      std::fflush(stdout);
    }
  }

  void summary() {
    std::lock_guard lock(print_);
    for (const auto &l : links_) {
      const std::string label = l->ns().empty() ? "vehicle" : l->ns();
      std::printf("summary [%s]: time sync %s (offset %lld us)\n", label.c_str(), l->synced() ? "converged" : "none",
                  static_cast<long long>(l->offset_us()));
      for (const auto &[topic, st] : stats_[label]) {
        std::printf("summary [%s] %s: %llu samples, %.2f Hz\n", label.c_str(), topic.c_str(),
                    static_cast<unsigned long long>(st.count), st.rate());
      }
    }
    std::fflush(stdout);
  }

 private:
  void row(const std::string &label, const char *topic, uint64_t vehicle_us, const std::string &rest) {
    if (csv_ == nullptr) return;
    *csv_ << label << ',' << topic << ',' << dds::companion_clock_us() << ',' << vehicle_us << ',' << rest << '\n';
    csv_->flush();
  }

  void on_status(const std::string &label, dds::VehicleLink &, const ndt_mission_status_s &s) {
    std::lock_guard lock(print_);
    stats_[label]["ndt_mission_status"].add(s.timestamp);
    char rest[256];
    std::snprintf(rest, sizeof rest, "%s,%u,%u,%d,%u,,%u,,,,,,,,", phase_name(s.phase), s.point_id, s.cycle,
                  s.active ? 1 : 0, s.source, s.last_reason);
    row(label, "ndt_mission_status", s.timestamp, rest);
    auto &last = phase_[label];
    if (last.first && last.second == s.phase) return;
    last = {true, s.phase};
    if (!quiet_) {
      std::printf("[%s] mission %s, point %u cycle %u (ok %u, failed %u)%s\n", label.c_str(), phase_name(s.phase),
                  s.point_id, s.cycle, s.cycles_ok, s.cycles_failed, s.active ? "" : ", idle");
      std::fflush(stdout);
    }
  }

  void on_measurement(const std::string &label, dds::VehicleLink &, const thickness_measurement_s &m) {
    std::lock_guard lock(print_);
    stats_[label]["thickness_measurement"].add(m.timestamp);
    char rest[256];
    std::snprintf(rest, sizeof rest, ",%u,%u,,,%s,%u,%.4f,%.4f,%.4f,%.4f,%u,%.3f,,", m.point_id, m.cycle,
                  m.status == thickness_measurement_s::STATUS_OK ? "OK" : "FAILED", m.reason,
                  static_cast<double>(m.thickness_mean), static_cast<double>(m.thickness_std),
                  static_cast<double>(m.thickness_min), static_cast<double>(m.thickness_max), m.sample_count,
                  static_cast<double>(m.force_mean));
    row(label, "thickness_measurement", m.timestamp, rest);
    if (m.status == thickness_measurement_s::STATUS_OK) {
      std::printf("[%s] measurement point %u cycle %u: %.3f mm (sd %.3f, n %u), force %.1f N\n", label.c_str(),
                  m.point_id, m.cycle, static_cast<double>(m.thickness_mean), static_cast<double>(m.thickness_std),
                  m.sample_count, static_cast<double>(m.force_mean));
    } else {
      std::printf("[%s] measurement point %u cycle %u: FAILED (reason %u)\n", label.c_str(), m.point_id, m.cycle, m.reason);
    }
    std::fflush(stdout);
  }

  void on_vehicle(const std::string &label, dds::VehicleLink &, const vehicle_status_s &v) {
    std::lock_guard lock(print_);
    stats_[label]["vehicle_status"].add(v.timestamp);
    char rest[64];
    std::snprintf(rest, sizeof rest, ",,,,,,,,,,,,,%u,%u", v.nav_state, v.arming_state);
    row(label, "vehicle_status", v.timestamp, rest);
    auto &last = nav_[label];
    const int key = v.nav_state * 10 + v.arming_state;
    if (last == key) return;
    last = key;
    if (!quiet_) {
      std::printf("[%s] vehicle %s, nav %s\n", label.c_str(),
                  v.arming_state == vehicle_status_s::ARMING_STATE_ARMED ? "armed" : "disarmed", nav_name(v.nav_state));
      std::fflush(stdout);
    }
  }

  void on_ack(const std::string &label, const vehicle_command_ack_s &a) {
    if (a.command != vehicle_command_s::VEHICLE_CMD_DO_NDT) return;
    static const char *results[] = {"accepted", "temporarily rejected", "denied", "unsupported", "failed",
                                    "in progress", "cancelled"};
    std::lock_guard lock(print_);
    std::printf("[%s] NDT command %s (reason %d)\n", label.c_str(), a.result < 7 ? results[a.result] : "?",
                static_cast<int>(a.result_param2));
    std::fflush(stdout);
  }

  void on_bridge(const std::string &label, const dds_bridge_status_s &s) {
    std::lock_guard lock(print_);
    stats_[label]["dds_bridge_status"].add(s.timestamp);
    bridge_rejected_[label] = s.samples_rejected;
  }

  bool quiet_;
  std::ofstream *csv_;
  std::vector<std::unique_ptr<dds::VehicleLink>> links_;
  std::mutex print_;
  std::map<std::string, std::map<std::string, TopicStats>> stats_;
  std::map<std::string, std::pair<bool, uint8_t>> phase_;
  std::map<std::string, int> nav_;
  std::map<std::string, uint64_t> bridge_rejected_;
};

bool parse_trigger(const std::string &text, Trigger &t) {
  std::string s = text;
  t.at_s = 0;
  t.point = NAN;
  if (const size_t at = s.find('@'); at != std::string::npos) {
    try {
      t.at_s = std::stod(s.substr(at + 1));
    } catch (...) {
      return false;
    }
    s = s.substr(0, at);
  }
  if (const size_t colon = s.find(':'); colon != std::string::npos) {
    try {
      t.point = static_cast<float>(std::stoul(s.substr(colon + 1)));
    } catch (...) {
      return false;
    }
    s = s.substr(0, colon);
  }
  if (s == "start") {
    t.action = vehicle_command_s::NDT_ACTION_START;
  } else if (s == "next") {
    t.action = vehicle_command_s::NDT_ACTION_NEXT;
  } else if (s == "abort") {
    t.action = vehicle_command_s::NDT_ACTION_ABORT;
  } else {
    return false;
  }
  return std::isfinite(t.at_s) && t.at_s >= 0;
}

constexpr const char *kUsage =
    "usage: ndt_monitor [--domain N] [--vehicle NS]... [--csv FILE] [--duration S]\n"
    "                   [--trigger start|next|abort[:POINT][@SECONDS]]... [--quiet] [--xml FILE --profile NAME]\n";

}  // namespace

int main(int argc, char **argv) {
  dds::ParticipantConfig cfg;
  cfg.name = "ndt_monitor";
  std::vector<std::string> vehicles;
  std::vector<Trigger> triggers;
  std::string csv_path;
  double duration = -1;
  bool quiet = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char * { return i + 1 < argc ? argv[++i] : nullptr; };
    const char *v = nullptr;
    if (a == "--domain" && (v = next())) {
      cfg.domain_id = std::atoi(v);
    } else if (a == "--vehicle" && (v = next())) {
      vehicles.emplace_back(v);
    } else if (a == "--csv" && (v = next())) {
      csv_path = v;
    } else if (a == "--duration" && (v = next())) {
      duration = std::atof(v);
    } else if (a == "--trigger" && (v = next())) {
      Trigger t{};
      if (!parse_trigger(v, t)) {
        std::fprintf(stderr, "ndt_monitor: bad trigger '%s'\n%s", v, kUsage);
        return 2;
      }
      triggers.push_back(t);
    } else if (a == "--quiet") {
      quiet = true;
    } else if (a == "--xml" && (v = next())) {
      cfg.xml_file = v;
    } else if (a == "--profile" && (v = next())) {
      cfg.xml_profile = v;
    } else {
      std::fprintf(stderr, "%s", kUsage);
      return a == "-h" || a == "--help" ? 0 : 2;
    }
  }
  if (vehicles.empty()) vehicles.emplace_back("");
  auto participant = dds::DdsParticipant::create(cfg);
  if (!participant.ok()) {
    std::fprintf(stderr, "ndt_monitor: %s\n", participant.error().c_str());
    return 1;
  }
  std::ofstream csv;
  if (!csv_path.empty()) {
    csv.open(csv_path);
    if (!csv) {
      std::fprintf(stderr, "ndt_monitor: cannot write %s\n", csv_path.c_str());
      return 1;
    }
  }
  std::signal(SIGINT, [](int) { g_stop = true; });
  std::signal(SIGTERM, [](int) { g_stop = true; });
  Monitor monitor(quiet, csv_path.empty() ? nullptr : &csv);
  for (const std::string &ns : vehicles) {
    auto normalized = dds::normalize_namespace(ns);
    if (!normalized.ok() || !monitor.add_vehicle(*participant.value(), normalized.value())) {
      std::fprintf(stderr, "ndt_monitor: %s\n", normalized.ok() ? "cannot subscribe" : normalized.error().c_str());
      return 1;
    }
  }
  std::printf("ndt_monitor: domain %d, %zu vehicle(s)\n", cfg.domain_id, vehicles.size());
  std::fflush(stdout);
  const auto start = std::chrono::steady_clock::now();
  size_t next_trigger = 0;
  auto last_sync = start - 1s;
  while (!g_stop) {
    const auto now = std::chrono::steady_clock::now();
    const double t = std::chrono::duration<double>(now - start).count();
    if (duration >= 0 && t >= duration) break;
    if (now - last_sync >= 200ms) {
      monitor.tick();
      last_sync = now;
    }
    // Triggers wait for the time sync (their stamps must mean something to the vehicle), 5 s at most.
    if (next_trigger < triggers.size() && t >= triggers[next_trigger].at_s && (monitor.all_synced() || t > 5.0)) {
      monitor.trigger(triggers[next_trigger++]);
    }
    std::this_thread::sleep_for(10ms);
  }
  monitor.summary();
  return 0;
}
