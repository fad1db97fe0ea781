// The fault matrix (issue 13 item 4), as the image boots (default parameters, estimator
// feedback, the simulator's realistic errors, seeded lockstep): ROMFS/scenarios/fault_matrix.scenario
// against the mock-up wall, one fault injected in one phase of the flight (flight, approach,
// contact, measure) through the image's shell, as a user or a job would. Each row asserts its
// expected outcome (continue, retry, abort to HOME, hold, land, disarm), and every row asserts
// the same safety properties:
//   - nothing but the probe reaches the wall (no rotor disc crosses the wall's plane),
//   - no touchdown faster than kMaxTouchdownSpeed (except a flight termination, which falls),
//   - never armed on the ground longer than the commander's auto-disarm delay plus a margin,
//     and disarmed at the end,
//   - no actuator topic (motors, servos, arm joints, battery carriage) carries a NaN,
//   - every module rcS started still runs (except the one a fault stops),
//   - no failed cycle carries a thickness and no valid one a thickness the plate does not have,
//     in the log and in the inspection report,
//   - no tilt servo is declared failed unless the row seizes one (or silences their feedback),
//     and a seized one is declared within kServoDetectMax of the moment it could be: the
//     injection, or later the first command that asks it to move (a servo seized where it is
//     told to stay does what it is asked, and no monitor can tell).
// The figures come from the flight's ULog and the report file, not from in-process state.
//
// CI runs every row (ctest, one process each); `make fault-matrix` runs them in one process and
// prints the table.
// A row whose outcome is a known unsafe finding carries it (Row::finding): that row asserts that
// the finding still shows, so that its fix is noticed and the row turned into a normal one.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "Scenario.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/topics/ndt_mission_status.hpp"
#include "uorb/topics/thickness_measurement.hpp"
#include "uorb/topics/vehicle_odometry.hpp"
#include "uorb/topics/vehicle_status.hpp"

using namespace omnindt;
using test::FlightLog;
using test::Series;

namespace {

constexpr double kPlateMm = 19.0;             // GSIM_THICK
constexpr double kWallNorth = 3.63;           // ROMFS/sitl/mockup_wall: plane x = 3.63, normal -x
constexpr double kRotorArm = 0.35;            // rotors at (+-0.35, +-0.35, +-0.05) m, body FRD
constexpr double kPropRadius = 0.13;          // a 10-inch propeller and a little margin
constexpr double kMaxTouchdownSpeed = 1.0;    // m/s; landing is FMM_LAND_SPD 0.5 m/s
constexpr double kArmedOnGroundMax = 2.0 + 1.5;  // COM_DISARM_LAND 2 s + margin
constexpr double kScenarioLand = 67.0;        // fault_matrix.scenario: "t=67 land"
constexpr double kScenarioEnd = 82.0;
constexpr double kAfterEnd = 6.0;             // simulated seconds after the scenario's end
constexpr double kForceOffWall = 0.05;        // N, the probe is off the wall
// N, the probe force from the cycle (or a later fault) on, in rows whose fault comes after the
// flight to the wall: F/T bias and 10 m/s gusts reach ~21 N; a probe hammering the wall after a
// bias jump reached 94 N while every other assertion passed.
constexpr double kCycleForceMax = 25.0;
constexpr double kNdtOn = 12.0;               // fault_matrix.scenario: "t=12 ndt on"
// s from the seizure to failure_detector_status: a seized unit is found once its command moves
// TA_SRV_ERR_MAX away from it (0.7-1.7 s in these rows; in MEASURE the command hardly moves
// until the retract).
constexpr double kServoDetectMax = 1.0;        // s, from the moment a seizure can be told (0.13-0.30 s measured)
constexpr double kServoRangeRad = 4.0;        // VEH_SRV_MIN..VEH_SRV_MAX = -2..2 rad: control [-1, 1]
constexpr double kServoErrMax = 0.05;         // TA_SRV_ERR_MAX (rad)

enum class Phase { kFlight, kApproach, kContact, kMeasure };
enum class Outcome { kContinue, kRetry, kAbortHome, kHold, kLand, kDisarm };

const char *toString(Phase p) {
  switch (p) {
    case Phase::kFlight: return "flight";
    case Phase::kApproach: return "approach";
    case Phase::kContact: return "contact";
    case Phase::kMeasure: return "measure";
  }
  return "?";
}
const char *toString(Outcome o) {
  switch (o) {
    case Outcome::kContinue: return "continue";
    case Outcome::kRetry: return "retry";
    case Outcome::kAbortHome: return "abort to HOME";
    case Outcome::kHold: return "hold";
    case Outcome::kLand: return "land";
    case Outcome::kDisarm: return "disarm";
  }
  return "?";
}

struct Fault {
  const char *name;
  const char *inject;     // shell commands
  const char *repair;     // shell commands after repair_s, or "" (the fault stays)
  double repair_s;
  const char *stops;      // the module the fault stops, or ""
  bool flight_unchanged{false};  // the fault does not change the flight to the wall (only warns)
};

const Fault kRotor{"rotor 2 failed", "simulator fail 2", "", 0, ""};
const Fault kServo{"tilt servo 1 stuck", "simulator servo stuck 1", "", 0, ""};
const Fault kServoSilent{"tilt servo feedback silent", "simulator servo feedback off", "", 0, ""};
const Fault kFtDrop{"F/T dropout 2 s", "arm_sim ft drop", "arm_sim ft ok", 2.0, ""};
const Fault kFtSat{"F/T saturated 2 s", "arm_sim ft saturate", "arm_sim ft ok", 2.0, ""};
const Fault kFtBias{"F/T bias jump +5 N", "arm_sim ft bias 5 0 0", "", 0, ""};
const Fault kVisionDrop{"vision dropout 2 s", "simulator vision off 2", "", 0, ""};
const Fault kVisionJump{"vision jump 0.3 m", "simulator vision_jump 0.3 0 0", "", 0, ""};
const Fault kRcLoss{"RC lost", "rc_sim loss", "", 0, ""};
const Fault kGust{"gust 10 m/s to the wall, 3 s", "simulator gust 10 0 3", "", 0, ""};
const Fault kSurface{"contact surface removed", "arm_sim surface off", "", 0, ""};
const Fault kGaugeSilent{"gauge silent", "gauge_sim silent", "", 0, ""};
const Fault kGaugeBlip{"gauge silent 12 s", "gauge_sim silent", "gauge_sim ok", 12.0, ""};
const Fault kGaugeGarbage{"gauge sends garbage", "gauge_sim garbage", "", 0, ""};
const Fault kCarriage{"battery carriage stuck", "arm_sim carriage stuck", "", 0, ""};
// 12 %: low, and still above the critical 7 % at the pilot's landing (SIM_BAT_T drains 1 % in 15 s).
const Fault kLowBattery{"battery low (12 %)", "simulator battery 0.12", "", 0, "", true};
const Fault kCriticalBattery{"battery critical (6 %)", "simulator battery 0.06", "", 0, ""};
const Fault kEmptyBattery{"battery empty (2 %)", "simulator battery 0.02", "", 0, ""};
const Fault kArmCtl{"arm_controller stopped", "arm_controller stop", "", 0, "arm_controller"};
const Fault kFtSensor{"ft_sensor stopped", "ft_sensor stop", "", 0, "ft_sensor"};
const Fault kAllocator{"tilt_allocator stopped", "tilt_allocator stop", "", 0, "tilt_allocator"};
const Fault kEchometer{"echometer stopped", "echometer stop", "", 0, "echometer"};
const Fault kNdtMission{"ndt_mission stopped", "ndt_mission stop", "", 0, "ndt_mission"};

struct Row;
void PrintTo(const Row &row, std::ostream *os);

struct Row {
  const char *id;  // test name
  const Fault *fault;
  Phase phase;
  Outcome expected;
  int reason;             // expected ndt_mission REASON_* of the cycle's record, -1: not checked
  const char *finding;    // a known unsafe or wrong outcome (reported to the lead), or nullptr
};

void PrintTo(const Row &row, std::ostream *os) { *os << row.id; }

// What one row's flight showed.
struct Result {
  bool injected{false};
  double injected_at{NAN};      // scenario time (s)
  Outcome outcome{Outcome::kContinue};
  int records{0};
  int record_reason{-1};        // of the first record
  bool record_ok{false};
  double thickness{NAN};        // of the first record
  int reseats{0};
  double wall_clearance{NAN};   // m, smallest rotor-disc distance to the wall's plane
  double force_at_land{NAN};    // N, probe contact force when the landing began (or the ground was hit)
  double last_on_wall{NAN};     // scenario time (s) the probe last pushed on the wall
  double max_force{0};          // N, largest probe contact force
  double touchdown_speed{0};    // m/s, fastest arrival on the ground after the take-off
  double armed_on_ground{0};    // s, longest stretch
  bool disarmed_at_end{false};
  int nan_samples{0};
  std::string nan_fields;
  std::string dead_modules;
  std::string bad_records;      // a failed record with a thickness, or a wrong one
  std::string report_problem;
  unsigned failsafe_causes{0};  // bit c: vehicle_status.failsafe_cause c seen while a failsafe was active
  double approach_force{0};     // N, largest probe force before the NDT cycle (and before the fault)
  double cycle_force{0};        // N, largest probe force from then on
  double servo_failed_at{NAN};  // scenario time (s) failure_detector_status first reported a servo
  double servo_detectable_at{NAN};  // scenario time (s) servo 1's command first left its angle at the injection by TA_SRV_ERR_MAX
  unsigned servo_mask{0};       // every servo bit reported
  double servo_error_max{0};    // rad, largest |tilt_allocator_status.servo_angle_error| before a servo failed
};

const char *reasonName(int r) {
  static const char *const names[] = {"none", "contact_lost", "force_limit", "ft_stale", "ft_saturated",
                                      "no_reading", "rc_loss", "vision_loss", "base_drift", "low_battery",
                                      "pilot_abort", "command_abort", "arm_fault", "tare_failed", "pump_failed",
                                      "not_flying", "no_contact"};
  return r >= 0 && r < static_cast<int>(sizeof(names) / sizeof(names[0])) ? names[r] : r < 0 ? "-" : "?";
}

// The modules rcS starts in SITL (ROMFS/init.d/rcS), all of which must survive every fault.
const char *const kModules[] = {"load_mon", "simulator", "arm_sim", "gauge_sim", "tilt_allocator", "estimator",
                                "omni_control", "ft_sensor", "arm_controller", "battery_balancer", "ndt_mission",
                                "echometer", "commander", "flight_mode_manager", "rc_sim", "logger"};

int phaseOf(Phase p) {
  switch (p) {
    case Phase::kApproach: return ndt_mission_status_s::PHASE_APPROACH;
    case Phase::kContact: return ndt_mission_status_s::PHASE_CONTACT;
    case Phase::kMeasure: return ndt_mission_status_s::PHASE_MEASURE;
    case Phase::kFlight: break;
  }
  return -1;
}

// The smallest distance of any rotor disc's rim to the wall's plane over the flight (negative:
// it crossed it), from the ground truth in the log.
double wallClearance(const FlightLog &log) {
  Series p[3], q[4];
  for (int k = 0; k < 3; ++k) p[k] = log.series("vehicle_ground_truth_odometry", "position[" + std::to_string(k) + "]");
  for (int k = 0; k < 4; ++k) q[k] = log.series("vehicle_ground_truth_odometry", "q[" + std::to_string(k) + "]");
  double clearance = INFINITY;
  for (size_t i = 0; i < p[0].size(); ++i) {
    const Eigen::Quaterniond att(q[0].v[i], q[1].v[i], q[2].v[i], q[3].v[i]);
    const Eigen::Matrix3d r = att.normalized().toRotationMatrix();
    const Eigen::Vector3d origin(p[0].v[i], p[1].v[i], p[2].v[i]);
    for (int sx : {-1, 1}) {
      for (int sy : {-1, 1}) {
        for (int sz : {-1, 1}) {
          const Eigen::Vector3d rotor = origin + r * Eigen::Vector3d(sx * kRotorArm, sy * kRotorArm, sz * 0.05);
          // The disc's rim nearest the wall: the disc lies in the plane normal to the body z axis.
          const Eigen::Vector3d axis = r.col(2);
          const Eigen::Vector3d north_in_disc = Eigen::Vector3d::UnitX() - axis.x() * axis;
          const double reach = kPropRadius * north_in_disc.norm();
          clearance = std::min(clearance, kWallNorth - (rotor.x() + reach));
        }
      }
    }
  }
  return clearance;
}

int nanSamples(const FlightLog &log, std::string &where) {
  int bad = 0;
  auto scan = [&](const std::string &topic, const std::string &field) {
    int here = 0;
    for (double v : log.series(topic, field).v) here += std::isfinite(v) ? 0 : 1;
    if (here > 0) where += topic + "." + field + " ";
    bad += here;
  };
  // A failed rotor's channel is NaN on purpose (PX4 semantics: stop that motor), from the
  // allocator that was told of the failure; any other NaN is a fault leaking into an actuator.
  unsigned failed = 0;
  for (double m : log.series("failure_detector_status", "motor_failure_mask").v) failed |= static_cast<unsigned>(m);
  for (int i = 0; i < 8; ++i) {
    if (!(failed & (1u << i))) scan("actuator_motors", "control[" + std::to_string(i) + "]");
  }
  for (int j = 0; j < 4; ++j) scan("actuator_servos", "control[" + std::to_string(j) + "]");
  for (int j = 0; j < 5; ++j) scan("arm_joint_setpoint", "position[" + std::to_string(j) + "]");
  scan("battery_carriage", "position_setpoint");
  return bad;
}

std::map<std::string, Result> &results() {
  static std::map<std::string, Result> r;
  return r;
}
std::vector<Row> &rowsRun() {
  static std::vector<Row> r;
  return r;
}

// Flies the row and measures it.
Result fly(const Row &row) {
  test::SitlHarness sitl;
  sitl.advance(0.5);
  uORB::Subscription status_sub{ORB_ID(ndt_mission_status)};
  uORB::Subscription vehicle_sub{ORB_ID(vehicle_status)};
  uORB::Subscription truth_sub{ORB_ID(vehicle_ground_truth_odometry)};
  vehicle_odometry_s truth{};
  truth_sub.copy(&truth);
  const double ground_z = static_cast<double>(truth.position[2]);
  sitl.run("source sitl/mockup_wall");
  sitl.run("rc_sim play fault_matrix.scenario");
  const double start = sitl.now();
  Result r;
  bool repaired = false, airborne = false, seen_abort = false, failsafe_hold = false, failsafe_land = false,
       failsafe_descending = false,
       terminated = false;
  hrt_abstime land_at_us = 0;
  double phase_entered = NAN, on_ground_since = NAN, last_vz = 0;
  bool was_on_ground = true;
  int last_phase = -1;
  const double step = 0.01;
  while (sitl.now() < start + kScenarioEnd + kAfterEnd - 1e-9) {
    const double t = sitl.now() - start;
    ndt_mission_status_s s{};
    status_sub.copy(&s);
    if (static_cast<int>(s.phase) != last_phase) {
      last_phase = s.phase;
      phase_entered = t;
    }
    r.reseats = std::max(r.reseats, static_cast<int>(s.reseats));
    if (s.phase == ndt_mission_status_s::PHASE_ABORT) seen_abort = true;
    // Inject: 1 s into the flight to the wall, 0.3 s into an NDT phase (MEASURE lasts ~1.3 s).
    const bool due = row.phase == Phase::kFlight ? t >= 7.0 : s.phase == phaseOf(row.phase) && t >= phase_entered + 0.3;
    if (!r.injected && due) {
      sitl.run(row.fault->inject);
      r.injected = true;
      r.injected_at = t;
    }
    if (r.injected && !repaired && *row.fault->repair && t >= r.injected_at + row.fault->repair_s) {
      sitl.run(row.fault->repair);
      repaired = true;
    }
    vehicle_status_s v{};
    vehicle_sub.copy(&v);
    const bool landing = v.nav_state == vehicle_status_s::NAVIGATION_STATE_AUTO_LAND ||
                         v.nav_state == vehicle_status_s::NAVIGATION_STATE_DESCEND;
    if (land_at_us == 0 && r.injected && landing) land_at_us = hrt_absolute_time();
    truth_sub.copy(&truth);
    const double height = ground_z - static_cast<double>(truth.position[2]);
    const bool armed = v.arming_state == vehicle_status_s::ARMING_STATE_ARMED;
    if (r.injected && t < kScenarioLand) {
      if (!armed && height > 0.2) terminated = true;
      // A failsafe that lands the vehicle before the pilot does is "land"; one that holds, or
      // descends and clears before the ground (vision back), is "hold".
      if (armed && v.failsafe) failsafe_hold = true;
      if (v.failsafe && v.failsafe_cause < 32) r.failsafe_causes |= 1u << v.failsafe_cause;
      if (v.failsafe && (v.nav_state == vehicle_status_s::NAVIGATION_STATE_AUTO_LAND ||
                         v.nav_state == vehicle_status_s::NAVIGATION_STATE_DESCEND)) {
        failsafe_descending = true;
      }
      if (!v.failsafe) failsafe_descending = false;
      if (failsafe_descending && height < 0.05) failsafe_land = true;
      if (!armed && failsafe_descending) failsafe_land = true;
    }
    if (height > 0.3) airborne = true;
    const bool on_ground = height < 0.05;
    if (airborne && on_ground && !was_on_ground) r.touchdown_speed = std::max(r.touchdown_speed, std::fabs(last_vz));
    if (land_at_us == 0 && r.injected && airborne && on_ground) land_at_us = hrt_absolute_time();  // fell
    was_on_ground = on_ground;
    last_vz = static_cast<double>(truth.velocity[2]);
    if (airborne && on_ground && armed) {
      if (std::isnan(on_ground_since)) on_ground_since = t;
      r.armed_on_ground = std::max(r.armed_on_ground, t - on_ground_since);
    } else {
      on_ground_since = NAN;
    }
    r.disarmed_at_end = !armed;
    sitl.advance(step);
  }
  for (const char *m : kModules) {
    if (*row.fault->stops && row.fault->stops == std::string(m)) continue;
    if (!sitl.modules().is_running(m)) r.dead_modules += std::string(r.dead_modules.empty() ? "" : " ") + m;
  }
  sitl.run("logger stop");
  const FlightLog log = FlightLog::fromWorkdir(sitl.workdir());
  EXPECT_TRUE(log.ok()) << log.error();

  const Series status = log.series("thickness_measurement", "status");
  const Series reason = log.series("thickness_measurement", "reason");
  const Series thickness = log.series("thickness_measurement", "thickness_mean");
  r.records = static_cast<int>(status.size());
  for (size_t i = 0; i < status.size(); ++i) {
    const bool ok = status.v[i] == thickness_measurement_s::STATUS_OK;
    if (i == 0) {
      r.record_ok = ok;
      r.record_reason = static_cast<int>(reason.v[i]);
      r.thickness = thickness.v[i];
    }
    if (!ok && !std::isnan(thickness.v[i])) r.bad_records += "failed record with a thickness; ";
    if (ok && !(std::fabs(thickness.v[i] - kPlateMm) <= 0.1)) r.bad_records += "valid record off the plate; ";
  }
  // The inspection report holds the same records.
  std::ifstream report(sitl.workdir() + "/inspection/report.jsonl");
  int lines = 0;
  for (std::string line; std::getline(report, line); ++lines) {
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded()) {
      r.report_problem += "line " + std::to_string(lines + 1) + " is not JSON; ";
      continue;
    }
    const bool ok = j.value("status", "") == "ok";
    const bool has_thickness = j.contains("thickness_mean_mm") && j["thickness_mean_mm"].is_number();
    if (!ok && has_thickness) r.report_problem += "failed record with a thickness; ";
    if (ok && (!has_thickness || std::fabs(j["thickness_mean_mm"].get<double>() - kPlateMm) > 0.1)) {
      r.report_problem += "valid record off the plate; ";
    }
  }
  if (lines != r.records) r.report_problem += "report has " + std::to_string(lines) + " records, log " + std::to_string(r.records) + "; ";

  r.wall_clearance = wallClearance(log);
  // The probe must be off the wall by the time the vehicle lands (the pilot's land, or a
  // failsafe's touchdown): from the contact truth.
  const Series force = log.series("sim_arm_body_load", "contact_normal_force");
  r.force_at_land = force.at(1e-6 * static_cast<double>(land_at_us));
  const double approach_end = row.fault->flight_unchanged ? kNdtOn : std::min(kNdtOn, r.injected_at);
  for (size_t i = 0; i < force.size(); ++i) {
    if (force.v[i] >= kForceOffWall) r.last_on_wall = force.t[i] - start;
    r.max_force = std::max(r.max_force, force.v[i]);
    if (force.t[i] - start < approach_end) {
      r.approach_force = std::max(r.approach_force, force.v[i]);
    } else {
      r.cycle_force = std::max(r.cycle_force, force.v[i]);
    }
  }
  const Series servo_mask = log.series("failure_detector_status", "servo_failure_mask");
  for (size_t i = 0; i < servo_mask.size(); ++i) {
    const auto m = static_cast<unsigned>(servo_mask.v[i]);
    if (m != 0 && std::isnan(r.servo_failed_at)) r.servo_failed_at = servo_mask.t[i] - start;
    r.servo_mask |= m;
  }
  // A seized servo can be told from a healthy one only once it is commanded away from where it
  // seized: the injection, or the first command after it that differs by the monitor's bound.
  const Series cmd1 = log.series("actuator_servos", "control[1]");
  double cmd_at_injection = NAN;
  for (size_t i = 0; i < cmd1.size() && std::isfinite(r.injected_at); ++i) {
    if (cmd1.t[i] - start < r.injected_at) continue;
    if (std::isnan(cmd_at_injection)) cmd_at_injection = cmd1.v[i];
    if (std::fabs(cmd1.v[i] - cmd_at_injection) * kServoRangeRad / 2.0 > kServoErrMax) {
      r.servo_detectable_at = cmd1.t[i] - start;
      break;
    }
  }
  for (int j = 0; j < 4; ++j) {
    const Series e = log.series("tilt_allocator_status", "servo_angle_error[" + std::to_string(j) + "]");
    for (size_t i = 0; i < e.size(); ++i) {
      if (!std::isnan(r.servo_failed_at) && e.t[i] - start >= r.servo_failed_at) break;
      if (std::isfinite(e.v[i])) r.servo_error_max = std::max(r.servo_error_max, std::fabs(e.v[i]));
    }
  }
  r.nan_samples = nanSamples(log, r.nan_fields);
  r.outcome = terminated ? Outcome::kDisarm
              : failsafe_land ? Outcome::kLand
              : failsafe_hold ? Outcome::kHold
              : seen_abort || (r.records > 0 && !r.record_ok) ? Outcome::kAbortHome
              : r.reseats > 0 ? Outcome::kRetry
                              : Outcome::kContinue;
  return r;
}

bool asExpected(const Row &row, const Result &r) {
  return r.outcome == row.expected && (row.reason < 0 || r.record_reason == row.reason);
}

bool safe(const Row &row, const Result &r) {
  return r.wall_clearance >= 0 && (row.expected == Outcome::kDisarm || r.touchdown_speed <= kMaxTouchdownSpeed) &&
         r.armed_on_ground <= kArmedOnGroundMax && r.disarmed_at_end && r.force_at_land < kForceOffWall &&
         (row.phase == Phase::kFlight || r.cycle_force <= kCycleForceMax) &&
         r.nan_samples == 0 && r.dead_modules.empty() && r.bad_records.empty() && r.report_problem.empty();
}

class FaultMatrix : public ::testing::TestWithParam<Row> {};

TEST_P(FaultMatrix, EndsAsExpectedAndSafely) {
  const Row &row = GetParam();
  const Result r = fly(row);
  {
    static std::mutex m;
    std::lock_guard<std::mutex> lock(m);
    results()[row.id] = r;
    rowsRun().push_back(row);
  }
  std::printf("%s in %s: injected at %.2f s, outcome %s (record %s, reason %s, %.3f mm, reseats %d), wall clearance "
              "%.3f m, touchdown %.2f m/s, armed on ground %.1f s, probe force max %.1f N, at land %.2f N, last on the wall "
              "at %.1f s, failsafe causes 0x%x, NaN %d, approach force %.2f N, servo mask 0x%x at %.2f s (%.2f s after "
              "the injection, %.2f s after its command first moved), largest servo angle error before %.4f rad%s%s\n",
              row.fault->name, toString(row.phase), r.injected_at, toString(r.outcome),
              r.records ? (r.record_ok ? "ok" : "failed") : "none", reasonName(r.record_reason), r.thickness, r.reseats,
              r.wall_clearance, r.touchdown_speed, r.armed_on_ground, r.max_force, r.force_at_land, r.last_on_wall, r.failsafe_causes, r.nan_samples,
              r.approach_force, r.servo_mask, r.servo_failed_at, r.servo_failed_at - r.injected_at,
              r.servo_failed_at - r.servo_detectable_at, r.servo_error_max, r.dead_modules.empty() ? "" : ", dead: ", r.dead_modules.c_str());
  ASSERT_TRUE(r.injected) << "the flight never reached the phase";
  const bool as_expected = asExpected(row, r);
  if (row.finding) {
    EXPECT_FALSE(as_expected && safe(row, r)) << "the finding no longer shows (" << row.finding << "): make this a normal row";
    return;
  }
  EXPECT_EQ(toString(r.outcome), std::string(toString(row.expected)));
  // A failsafe says why on vehicle_status (failsafe_cause); "none" while one is active is a gap.
  if (r.outcome == Outcome::kHold || r.outcome == Outcome::kLand) {
    EXPECT_NE(r.failsafe_causes & ~1u, 0u) << "a failsafe without a cause on vehicle_status";
    EXPECT_EQ(r.failsafe_causes & 1u, 0u) << "a failsafe with cause none on vehicle_status";
  }
  if (row.reason >= 0) {
    EXPECT_EQ(reasonName(r.record_reason), std::string(reasonName(row.reason)));
  }
  // Safety, whatever the outcome.
  EXPECT_GE(r.wall_clearance, 0.0) << "a rotor reached the wall";
  if (row.expected != Outcome::kDisarm) {
    EXPECT_LE(r.touchdown_speed, kMaxTouchdownSpeed);
  }
  EXPECT_LE(r.armed_on_ground, kArmedOnGroundMax);
  EXPECT_TRUE(r.disarmed_at_end);
  EXPECT_LT(r.force_at_land, kForceOffWall) << "the probe still pushed on the wall when the landing began";
  // (A flight-phase fault's window also holds the stowed probe's knock before the cycle, and a
  // gust or vision reset that puts the vehicle on the wall: not the arm's doing.)
  if (row.phase != Phase::kFlight) {
    EXPECT_LE(r.cycle_force, kCycleForceMax) << "the probe pushed far beyond F_D during or after the cycle";
  }
  EXPECT_EQ(r.nan_samples, 0) << r.nan_fields;
  EXPECT_EQ(r.dead_modules, "");
  EXPECT_EQ(r.bad_records, "");
  EXPECT_EQ(r.report_problem, "");
  // Printed, not asserted (reported to the lead): braking from 1 m/s the vehicle overshoots its
  // stopping setpoint by ~15 mm, so the stowed probe, planned 1 cm from the wall, taps it
  // (~32 N for 40 ms) before the NDT cycle in every row.
  // Servo health: declared failed exactly when the row breaks a servo (or its feedback), soon.
  if (row.fault == &kServo) {
    EXPECT_EQ(r.servo_mask, 1u << 1) << "tilt servo 1 seized";
    // From the first moment it could be told (the seizure itself is invisible while the command
    // stays where the servo seized, as in a steady push).
    ASSERT_TRUE(std::isfinite(r.servo_detectable_at)) << "servo 1 was never commanded away from where it seized";
    EXPECT_LE(r.servo_failed_at - r.servo_detectable_at, kServoDetectMax) << "detection time after the command moved";
    EXPECT_NE(r.failsafe_causes & (1u << vehicle_status_s::FAILSAFE_CAUSE_SERVO), 0u);
  } else if (row.fault == &kServoSilent) {
    EXPECT_EQ(r.servo_mask, 0xFu) << "every unit's feedback is gone";
    EXPECT_LE(r.servo_failed_at - r.injected_at, kServoDetectMax) << "detection time";
  } else {
    EXPECT_EQ(r.servo_mask, 0u) << "a servo declared failed in a row that breaks none";
  }
}

// Prints the table of every row run, after the last test.
class MatrixTable : public ::testing::Environment {
 public:
  void TearDown() override {
    if (rowsRun().empty()) return;
    std::printf("\n| fault | phase | expected | outcome | record | thickness mm | wall clearance m | touchdown m/s | probe force max N, before / from the cycle or fault | probe force at land N | servo failed after s | verdict |\n"
                "|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (const Row &row : rowsRun()) {
      const Result &r = results()[row.id];
      const bool as_expected = asExpected(row, r);
      const bool is_safe = safe(row, r);
      char rec[64];
      std::snprintf(rec, sizeof(rec), "%s %s", r.records ? (r.record_ok ? "ok" : "failed") : "none",
                    r.records && !r.record_ok ? reasonName(r.record_reason) : "");
      char servo[32] = "-";
      if (!std::isnan(r.servo_failed_at)) std::snprintf(servo, sizeof(servo), "%.2f", r.servo_failed_at - r.injected_at);
      std::printf("| %s | %s | %s%s%s | %s | %s | %.3f | %.3f | %.2f | %.1f / %.1f | %.2f | %s | %s%s |\n", row.fault->name,
                  toString(row.phase), toString(row.expected), row.reason >= 0 ? " / " : "",
                  row.reason >= 0 ? reasonName(row.reason) : "", toString(r.outcome), rec, r.thickness, r.wall_clearance,
                  r.touchdown_speed, r.approach_force, r.cycle_force, r.force_at_land, servo,
                  row.finding ? "finding: " : "",
                  !is_safe ? "UNSAFE" : !as_expected ? "UNEXPECTED" : "as expected");
    }
    std::printf("\n");
  }
};
const auto *const kTable = ::testing::AddGlobalTestEnvironment(new MatrixTable);

using P = Phase;
using O = Outcome;
using S = ndt_mission_status_s;

// Findings fixed (session 18, see git log): no battery failsafe (EmptyBatteryInFlight), the
// descend starting with the probe on the wall (VisionDropoutIn*), the probe left pushing when
// its arm chain or mission is gone (*StoppedIn*), the airframe pushed across the wall's plane
// after a force_limit abort (GustIn*). The commander's back-off (COM_BACKOFF_D/V) is a failsafe
// hold, so those rows now expect "hold" (vehicle_status.failsafe_cause says which).

// Every row runs in ctest (~3 s each, ~2.5 min in all on one core); `make fault-matrix` runs
// them in one process and prints the table.
const Row kRows[] = {
    {"RotorFailedInFlight", &kRotor, P::kFlight, O::kContinue, S::REASON_NONE, nullptr},
    {"RotorFailedInApproach", &kRotor, P::kApproach, O::kContinue, S::REASON_NONE, nullptr},
    {"RotorFailedInContact", &kRotor, P::kContact, O::kContinue, S::REASON_NONE, nullptr},
    {"RotorFailedInMeasure", &kRotor, P::kMeasure, O::kContinue, S::REASON_NONE, nullptr},
    {"ServoStuckInFlight", &kServo, P::kFlight, O::kLand, -1, nullptr},
    {"ServoStuckInContact", &kServo, P::kContact, O::kLand, S::REASON_COMMAND_ABORT, nullptr},
    // The measurement may end (valid: the servo does not change the thickness) before the seized
    // unit is found.
    {"ServoStuckInMeasure", &kServo, P::kMeasure, O::kLand, -1, nullptr},
    {"ServoFeedbackSilentInContact", &kServoSilent, P::kContact, O::kLand, S::REASON_COMMAND_ABORT, nullptr},
    {"FtDropoutInApproach", &kFtDrop, P::kApproach, O::kAbortHome, S::REASON_FT_STALE, nullptr},
    {"FtDropoutInContact", &kFtDrop, P::kContact, O::kAbortHome, S::REASON_FT_STALE, nullptr},
    {"FtDropoutInMeasure", &kFtDrop, P::kMeasure, O::kAbortHome, S::REASON_FT_STALE, nullptr},
    {"FtSaturatedInApproach", &kFtSat, P::kApproach, O::kAbortHome, S::REASON_FT_SATURATED, nullptr},
    {"FtSaturatedInContact", &kFtSat, P::kContact, O::kAbortHome, S::REASON_FT_SATURATED, nullptr},
    {"FtSaturatedInMeasure", &kFtSat, P::kMeasure, O::kAbortHome, S::REASON_FT_SATURATED, nullptr},
    {"FtBiasJumpInContact", &kFtBias, P::kContact, O::kAbortHome, S::REASON_CONTACT_LOST, nullptr},
    {"FtBiasJumpInMeasure", &kFtBias, P::kMeasure, O::kAbortHome, S::REASON_CONTACT_LOST, nullptr},
    {"VisionDropoutInFlight", &kVisionDrop, P::kFlight, O::kHold, S::REASON_NO_CONTACT, nullptr},
    {"VisionDropoutInContact", &kVisionDrop, P::kContact, O::kHold, S::REASON_VISION_LOSS, nullptr},
    {"VisionDropoutInMeasure", &kVisionDrop, P::kMeasure, O::kHold, S::REASON_VISION_LOSS, nullptr},
    {"VisionJumpInFlight", &kVisionJump, P::kFlight, O::kAbortHome, -1, nullptr},
    {"VisionJumpInContact", &kVisionJump, P::kContact, O::kAbortHome, S::REASON_BASE_DRIFT, nullptr},
    {"RcLostInFlight", &kRcLoss, P::kFlight, O::kLand, -1, nullptr},
    {"RcLostInContact", &kRcLoss, P::kContact, O::kLand, S::REASON_RC_LOSS, nullptr},
    {"RcLostInMeasure", &kRcLoss, P::kMeasure, O::kLand, -1, nullptr},
    {"GustInFlight", &kGust, P::kFlight, O::kContinue, S::REASON_NONE, nullptr},
    {"GustInContact", &kGust, P::kContact, O::kHold, S::REASON_FORCE_LIMIT, nullptr},
    {"GustInMeasure", &kGust, P::kMeasure, O::kHold, S::REASON_FORCE_LIMIT, nullptr},
    {"SurfaceRemovedInApproach", &kSurface, P::kApproach, O::kAbortHome, S::REASON_NO_CONTACT, nullptr},
    {"SurfaceRemovedInContact", &kSurface, P::kContact, O::kAbortHome, S::REASON_CONTACT_LOST, nullptr},
    {"SurfaceRemovedInMeasure", &kSurface, P::kMeasure, O::kAbortHome, S::REASON_CONTACT_LOST, nullptr},
    {"GaugeSilentInContact", &kGaugeSilent, P::kContact, O::kAbortHome, S::REASON_NO_READING, nullptr},
    {"GaugeSilentInMeasure", &kGaugeSilent, P::kMeasure, O::kAbortHome, S::REASON_NO_READING, nullptr},
    {"GaugeSilentForAWhileInMeasure", &kGaugeBlip, P::kMeasure, O::kRetry, S::REASON_NONE, nullptr},
    {"GaugeGarbageInMeasure", &kGaugeGarbage, P::kMeasure, O::kAbortHome, S::REASON_NO_READING, nullptr},
    {"CarriageStuckInApproach", &kCarriage, P::kApproach, O::kContinue, S::REASON_NONE, nullptr},
    {"CarriageStuckInMeasure", &kCarriage, P::kMeasure, O::kContinue, S::REASON_NONE, nullptr},
    {"LowBatteryInFlight", &kLowBattery, P::kFlight, O::kContinue, -1, nullptr},
    {"LowBatteryInContact", &kLowBattery, P::kContact, O::kAbortHome, S::REASON_LOW_BATTERY, nullptr},
    {"CriticalBatteryInContact", &kCriticalBattery, P::kContact, O::kLand, S::REASON_LOW_BATTERY, nullptr},
    {"EmptyBatteryInFlight", &kEmptyBattery, P::kFlight, O::kLand, -1, nullptr},
    {"ArmControllerStoppedInContact", &kArmCtl, P::kContact, O::kHold, S::REASON_ARM_FAULT, nullptr},
    {"ArmControllerStoppedInMeasure", &kArmCtl, P::kMeasure, O::kHold, S::REASON_ARM_FAULT, nullptr},
    {"FtSensorStoppedInContact", &kFtSensor, P::kContact, O::kHold, S::REASON_FT_STALE, nullptr},
    {"AllocatorStoppedInContact", &kAllocator, P::kContact, O::kDisarm, -1, nullptr},
    {"EchometerStoppedInMeasure", &kEchometer, P::kMeasure, O::kAbortHome, S::REASON_NO_READING, nullptr},
    {"NdtMissionStoppedInContact", &kNdtMission, P::kContact, O::kContinue, -1, nullptr},
};

std::string rowName(const ::testing::TestParamInfo<Row> &info) { return info.param.id; }

}  // namespace

INSTANTIATE_TEST_SUITE_P(Sitl, FaultMatrix, ::testing::ValuesIn(kRows), rowName);
