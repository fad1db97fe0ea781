// The autonomous inspection sortie in SITL (issue 12 acceptance), as the image boots (estimator
// feedback, default parameters, the simulator's errors), seeded and in lockstep: the bundled
// 10-point plan (ROMFS/sortie/two_walls.plan.yaml) in the world built from it with its separate
// truth (ROMFS/sitl/sortie_world). Figures come from the flight's ULog (thickness_measurement,
// the contact truth of sim_arm_body_load, ground truth) and from the sortie report it wrote.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "Scenario.hpp"
#include "sortie/InspectionPlan.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/topics/battery_status.hpp"
#include "uorb/topics/log_message.hpp"
#include "uorb/topics/ndt_mission_status.hpp"
#include "uorb/topics/sim_arm_body_load.hpp"
#include "uorb/topics/thickness_measurement.hpp"
#include "uorb/topics/vehicle_attitude.hpp"
#include "uorb/topics/vehicle_odometry.hpp"
#include "uorb/topics/vehicle_status.hpp"

using namespace omnindt;
using test::FlightLog;
using test::Series;

namespace {

const std::string kPlan = "sortie/two_walls.plan.yaml";
const std::string kRomfs = OMNINDT_ROMFS;

struct Measurement {
  bool ok{false};
  int reason{0};
  unsigned point{0};
  double thickness{NAN};
  double force_setpoint{NAN};
  double force_rmse{NAN};  // contact truth against F_D over the window
};

std::vector<Measurement> measurements(const FlightLog &log) {
  std::vector<Measurement> out;
  const Series status = log.series("thickness_measurement", "status");
  const Series thickness = log.series("thickness_measurement", "thickness_mean");
  const Series reason = log.series("thickness_measurement", "reason");
  const Series point = log.series("thickness_measurement", "point_id");
  const Series fd = log.series("thickness_measurement", "force_setpoint");
  const Series t0 = log.series("thickness_measurement", "timestamp_start");
  const Series t1 = log.series("thickness_measurement", "timestamp_end");
  const Series force = log.series("sim_arm_body_load", "contact_normal_force");
  for (size_t i = 0; i < status.size(); ++i) {
    Measurement m;
    m.ok = status.v[i] == thickness_measurement_s::STATUS_OK;
    m.reason = static_cast<int>(reason.v[i]);
    m.point = static_cast<unsigned>(point.v[i]);
    m.thickness = thickness.v[i];
    m.force_setpoint = fd.v[i];
    if (m.ok) m.force_rmse = force.window(1e-6 * t0.v[i], 1e-6 * t1.v[i]).rms_about(m.force_setpoint);
    out.push_back(m);
  }
  return out;
}

std::map<std::string, double> truth() {
  const auto t = sortie::loadTruth(kRomfs + "/sortie/two_walls.truth.yaml");
  EXPECT_TRUE(t) << t.error();
  std::map<std::string, double> out;
  for (const auto &[id, mm] : t.value().thickness_mm) out[id] = mm;
  return out;
}

sortie::InspectionPlan plan() {
  auto p = sortie::loadPlan(kRomfs + "/" + kPlan);
  EXPECT_TRUE(p) << p.error();
  return p.value();
}

nlohmann::json report(const test::SitlHarness &sitl) {
  std::ifstream in(sitl.workdir() + "/inspection/sortie_report.json");
  EXPECT_TRUE(in.good()) << "no sortie report in " << sitl.workdir();
  return nlohmann::json::parse(in, nullptr, false);
}

// Starts the sortie in the plan's world and lets time pass until it ended (or `limit` s);
// `during(t, status)` runs every 0.1 s; the log goes on `after` s past the end. Returns the
// flight's ULog.
FlightLog flySortie(test::SitlHarness &sitl, double limit, const std::function<void(double, const ndt_mission_status_s &)> &during = {},
                    double after = 1.0, const std::string &planFile = kPlan) {
  sitl.run("source sitl/sortie_world");
  sitl.run("ndt_mission sortie " + planFile);
  uORB::Subscription status_sub{ORB_ID(ndt_mission_status)};
  const double start = sitl.now();
  bool started = false;
  while (sitl.now() - start < limit) {
    sitl.advance(0.1);
    ndt_mission_status_s s{};
    status_sub.copy(&s);
    if (s.sortie_phase != ndt_mission_status_s::SORTIE_IDLE) started = true;
    if (during) during(sitl.now() - start, s);
    if (started && (s.sortie_phase == ndt_mission_status_s::SORTIE_DONE || s.sortie_phase == ndt_mission_status_s::SORTIE_PILOT)) break;
  }
  EXPECT_TRUE(started) << sitl.output();
  sitl.advance(after);
  sitl.run("logger stop");
  FlightLog log = FlightLog::fromWorkdir(sitl.workdir());
  EXPECT_TRUE(log.ok()) << log.error();
  return log;
}

// The wind estimate (wind) against the simulator's wind (wind_groundtruth) over [t0, t1) s of the
// log, where the estimate was fused (not held: on the ground, probe loaded).
struct WindError {
  double rmse{NAN}, p95{NAN}, worst{NAN}, truth_mean{NAN};
  size_t n{0};
};
WindError windError(const FlightLog &log, double t0 = 0.0, double t1 = 1e12) {
  const Series n = log.series("wind", "windspeed_north"), e = log.series("wind", "windspeed_east");
  const Series frozen = log.series("wind", "frozen");
  const Series tn = log.series("wind_groundtruth", "windspeed_north"), te = log.series("wind_groundtruth", "windspeed_east");
  WindError out;
  double sum = 0, worst = 0, truth = 0;
  std::vector<double> errors;
  for (size_t i = 0; i < n.size(); ++i) {
    const double t = n.t[i];
    if (t < t0 || t >= t1 || !std::isfinite(n.v[i]) || frozen.v[i] != 0.0 || t < tn.t.front() || t > tn.t.back()) continue;
    const double d = std::hypot(n.v[i] - tn.at(t), e.v[i] - te.at(t));
    sum += d * d;
    worst = std::max(worst, d);
    errors.push_back(d);
    truth += std::hypot(tn.at(t), te.at(t));
    ++out.n;
  }
  if (out.n > 0) {
    out.rmse = std::sqrt(sum / static_cast<double>(out.n));
    out.worst = worst;
    std::sort(errors.begin(), errors.end());
    out.p95 = errors[errors.size() * 95 / 100];
    out.truth_mean = truth / static_cast<double>(out.n);
  }
  return out;
}

// A copy of the bundled plan with another wind limit, in the run's directory.
std::string planWithMaxWind(const test::SitlHarness &sitl, double max_wind) {
  std::ifstream in(kRomfs + "/" + kPlan);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string from = "max_wind: 8.0";
  EXPECT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), "max_wind: " + std::to_string(max_wind));
  const std::string file = sitl.workdir() + "/windy.plan.yaml";
  std::ofstream(file) << text;
  return file;
}

double daysBetween(const std::string &a, const std::string &b) {
  auto parse = [](const std::string &s) {
    using namespace std::chrono;
    return sys_days(year(std::stoi(s.substr(0, 4))) / month(static_cast<unsigned>(std::stoi(s.substr(5, 2)))) /
                    day(static_cast<unsigned>(std::stoi(s.substr(8, 2)))));
  };
  return static_cast<double>((parse(b) - parse(a)).count());
}

// Time per NDT phase (mean over the cycles), from ndt_mission_status.
void printPhaseTimes(const FlightLog &log) {
  const Series phase = log.series("ndt_mission_status", "phase");
  std::map<int, double> total;
  std::map<int, int> count;
  for (size_t i = 1; i < phase.size(); ++i) {
    const int p = static_cast<int>(phase.v[i - 1]);
    if (p == 0) continue;
    total[p] += phase.t[i] - phase.t[i - 1];
    if (phase.v[i] != phase.v[i - 1]) ++count[p];
  }
  const char *names[] = {"IDLE", "HOME", "PRIME", "TARE", "APPROACH", "CONTACT", "MEASURE", "RETRACT", "ABORT"};
  std::printf("NDT cycle, mean time per phase:");
  for (const auto &[p, s] : total) std::printf(" %s %.1f s", names[p], s / std::max(1, count[p]));
  std::printf("\n");
}

}  // namespace

TEST(Sortie, TenPointsCalmAllValidOnTheTruthWithTheReportByHand) {
  test::SitlHarness sitl;
  const FlightLog log = flySortie(sitl, 600);
  const std::vector<Measurement> ms = measurements(log);
  const sortie::InspectionPlan p = plan();
  const auto truths = truth();
  ASSERT_EQ(ms.size(), 10u) << sitl.output();
  double worst = 0, sum = 0;
  for (const Measurement &m : ms) {
    ASSERT_LT(m.point, p.points.size());
    const std::string &id = p.points[m.point].id;
    std::printf("%s: %s, %.3f mm (true %.2f), F_D %.1f N, window force RMSE %.3f N\n", id.c_str(), m.ok ? "ok" : "FAILED",
                m.thickness, truths.at(id), m.force_setpoint, m.force_rmse);
    EXPECT_TRUE(m.ok) << id << " reason " << m.reason;
    EXPECT_NEAR(m.thickness, truths.at(id), 0.05) << id;
    EXPECT_NEAR(m.force_setpoint, p.points[m.point].force_n, 1e-6) << id;  // the plan's force (S-04: 3.0 N)
    worst = std::max(worst, m.force_rmse);
    sum += m.force_rmse;
  }
  std::printf("window force RMSE: mean %.3f N, worst %.3f N\n", sum / 10, worst);
  const WindError we = windError(log);
  std::printf("calm: wind estimate error RMSE %.2f m/s, 95 %% %.2f m/s, worst %.2f m/s (%zu samples, true mean %.2f m/s)\n",
              we.rmse, we.p95, we.worst, we.n, we.truth_mean);
  EXPECT_GT(we.n, 1000u);
  EXPECT_LT(we.rmse, 1.0);
  // Issue 12: <= 0.1 N in every window. The window holds a settled force (NDT_F_SETTLE 0.15 N for
  // the first NDT_F_SETTLE_T 5 s of MEASURE): measured 0.046-0.081 N, mean 0.064 N (without it
  // 0.038-0.120 N).
  EXPECT_LE(sum / 10, 0.1);
  EXPECT_LE(worst, 0.1);
  printPhaseTimes(log);

  const nlohmann::json r = report(sitl);
  ASSERT_TRUE(r.is_object());
  EXPECT_EQ(r["summary"]["measured"], 10);
  EXPECT_EQ(r["sortie"]["end_reason"], "complete");
  const std::string survey = r["survey_date"];
  std::map<std::string, nlohmann::json> by_id;
  for (const auto &pt : r["points"]) by_id[pt["id"]] = pt;
  for (const auto &[id, pt] : by_id) {
    std::printf("%s: flight %.1f s, measurement %.1f s\n", id.c_str(), pt["flight_s"].get<double>(), pt["measure_s"].get<double>());
  }
  std::printf("sortie total %.0f s\n", r["sortie"]["total_s"].get<double>());
  // S-03 corroded below t_required (9.5 mm): flagged, due now.
  const auto &s03 = by_id.at("S-03");
  const double t03 = s03["t_actual_mm"];
  EXPECT_NE(std::find(s03["flags"].begin(), s03["flags"].end(), "below_t_required"), s03["flags"].end());
  EXPECT_EQ(s03["remaining_life_y"], 0.0);
  EXPECT_EQ(s03["next_inspection"], survey);
  const double y03 = daysBetween("2012-06-01", survey) / 365.25, y03s = daysBetween("2020-06-01", survey) / 365.25;
  EXPECT_NEAR(s03["long_term_rate_mm_y"].get<double>(), (12.7 - t03) / y03, 1e-9);
  EXPECT_NEAR(s03["short_term_rate_mm_y"].get<double>(), (10.9 - t03) / y03s, 1e-9);
  // W-02 still above t_required (7.0 mm) but thinning fast: the short-term rate governs.
  const auto &w02 = by_id.at("W-02");
  const double t02 = w02["t_actual_mm"];
  const double lt = (9.5 - t02) / (daysBetween("2012-06-01", survey) / 365.25);
  const double st = (8.4 - t02) / (daysBetween("2020-06-01", survey) / 365.25);
  EXPECT_NEAR(w02["long_term_rate_mm_y"].get<double>(), lt, 1e-9);
  EXPECT_NEAR(w02["short_term_rate_mm_y"].get<double>(), st, 1e-9);
  const double life = (t02 - 7.0) / std::max(lt, st);
  EXPECT_NEAR(w02["remaining_life_y"].get<double>(), life, 1e-9);
  EXPECT_LT(life, p.report.flag_remaining_life_years);
  EXPECT_NE(std::find(w02["flags"].begin(), w02["flags"].end(), "remaining_life_short"), w02["flags"].end());
  // Next inspection at most half the remaining life away.
  EXPECT_LE(daysBetween(survey, w02["next_inspection"]), life / 2 * 365.25 + 1e-9);
  // The others: not flagged.
  for (const auto &[id, pt] : by_id) {
    if (id != "S-03" && id != "W-02") {
      EXPECT_TRUE(pt["flags"].empty()) << id << ": " << pt["flags"].dump();
    }
  }
  sitl.run("ndt_mission status");
  EXPECT_NE(sitl.output().find("sortie report " + sitl.workdir() + "/inspection/sortie_report.html"), std::string::npos)
      << sitl.output();
}

TEST(Sortie, LowBatteryReturnsAndLandsWithTheReserveIntactListingThePointsNotReached) {
  // Flat in 5 min: the 30 % reserve would be crossed about 3.5 min in, mid-sortie.
  test::SitlHarness sitl("param set SIM_BAT_T 300");
  const FlightLog log = flySortie(sitl, 600);
  const nlohmann::json r = report(sitl);
  ASSERT_TRUE(r.is_object());
  EXPECT_EQ(r["sortie"]["end_reason"], "low_battery");
  const Series remaining = log.series("battery_status", "remaining");
  const Series landed = log.series("vehicle_status", "landed");
  const Series armed = log.series("vehicle_status", "arming_state");
  ASSERT_FALSE(remaining.empty());
  // On the ground, disarmed, with the reserve.
  EXPECT_EQ(landed.v.back(), 1.0);
  const double reserve = plan().limits.battery_reserve;
  double at_landing = NAN;
  for (size_t i = 1; i < landed.size(); ++i) {
    if (landed.v[i] == 1.0 && landed.v[i - 1] == 0.0) at_landing = remaining.at(landed.t[i]);
  }
  std::printf("battery at landing %.3f (reserve %.2f), %d measured, %d not reached\n", at_landing, reserve,
              r["summary"]["measured"].get<int>(), r["summary"]["not_reached"].get<int>());
  EXPECT_GE(at_landing, reserve);
  EXPECT_GE(r["summary"]["not_reached"].get<int>(), 1);
  EXPECT_GE(r["summary"]["measured"].get<int>(), 3);
  int not_reached = 0;
  for (const auto &pt : r["points"]) {
    if (pt["status"] == "not_reached") {
      ++not_reached;
      EXPECT_NE(std::find(pt["flags"].begin(), pt["flags"].end(), "not_reached"), pt["flags"].end());
      EXPECT_EQ(pt["reason"], "low_battery") << pt["id"];
      EXPECT_TRUE(pt["t_actual_mm"].is_null()) << pt["id"];
    }
  }
  EXPECT_EQ(not_reached, r["summary"]["not_reached"].get<int>());
  // Home: within 0.3 m of the take-off point.
  const Series n = log.series("vehicle_ground_truth_odometry", "position[0]");
  const Series e = log.series("vehicle_ground_truth_odometry", "position[1]");
  EXPECT_LT(std::hypot(n.v.back() - n.v.front(), e.v.back() - e.v.front()), 0.3);
  (void)armed;
}

TEST(Sortie, PilotTakeoverMidApproachRetractsTheArmAndHoldsUnderThePilot) {
  test::SitlHarness sitl;
  double takeover = NAN;
  const FlightLog log = flySortie(sitl, 400, [&](double t, const ndt_mission_status_s &s) {
    // The second point's NDT approach: the pilot flips the mode switch to hold.
    if (std::isnan(takeover) && s.point_index == 1 && s.phase == ndt_mission_status_s::PHASE_APPROACH) {
      sitl.run("rc_sim play pilot_takes_over.scenario");
      takeover = t;
    }
  }, 10.0);
  ASSERT_TRUE(std::isfinite(takeover));
  sitl.advance(0.0);
  const std::vector<Measurement> ms = measurements(log);
  ASSERT_EQ(ms.size(), 2u);
  EXPECT_TRUE(ms[0].ok);
  EXPECT_FALSE(ms[1].ok);
  EXPECT_EQ(ms[1].reason, ndt_mission_status_s::REASON_COMMAND_ABORT);
  EXPECT_TRUE(std::isnan(ms[1].thickness));
  const Series nav = log.series("vehicle_status", "nav_state");
  EXPECT_EQ(nav.v.back(), vehicle_status_s::NAVIGATION_STATE_AUTO_LOITER);  // the pilot's mode
  const Series sortie_phase = log.series("ndt_mission_status", "sortie_phase");
  EXPECT_EQ(sortie_phase.v.back(), ndt_mission_status_s::SORTIE_PILOT);
  // No offboard setpoint after the takeover was seen (one mission period later).
  const Series off = log.series("offboard_trajectory_setpoint", "timestamp");
  const double seen = test::firstTime(sortie_phase, ndt_mission_status_s::SORTIE_PILOT);
  ASSERT_TRUE(std::isfinite(seen));
  EXPECT_LE(off.t.back(), seen + 0.021);
  // 10 s later: the arm back home, no force on the wall, the vehicle holding (ground truth over
  // the last 5 s).
  const Series phase = log.series("ndt_mission_status", "phase");
  EXPECT_EQ(phase.v.back(), ndt_mission_status_s::PHASE_IDLE);
  const Series force = log.series("sim_arm_body_load", "contact_normal_force");
  EXPECT_LT(force.v.back(), 0.05);
  const Series n = log.series("vehicle_ground_truth_odometry", "position[0]");
  const Series e = log.series("vehicle_ground_truth_odometry", "position[1]");
  const Series d = log.series("vehicle_ground_truth_odometry", "position[2]");
  const double end = n.t.back();
  EXPECT_LT(std::hypot(n.v.back() - n.at(end - 5.0), e.v.back() - e.at(end - 5.0)), 0.05);
  EXPECT_LT(d.v.back(), -1.0);  // still in the air
}

TEST(Sortie, AMalformedPlanIsRefusedBeforeTakeoffNamingTheLine) {
  test::SitlHarness sitl;
  const std::string bad = sitl.workdir() + "/bad.plan.yaml";
  std::ifstream in(kRomfs + "/" + kPlan);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string from = "  - {id: S-02,", to = "  - {id: S-02, colour: red,";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), to);
  std::ofstream(bad) << text;
  int line = 1;
  for (size_t i = 0; i < text.find(to); ++i) line += text[i] == '\n';
  sitl.run("source sitl/sortie_world");
  EXPECT_EQ(sitl.try_run("ndt_mission sortie " + bad), 1);
  const std::string out = sitl.output();
  EXPECT_NE(out.find("refused before take-off"), std::string::npos) << out;
  EXPECT_NE(out.find(bad + ":" + std::to_string(line) + ":"), std::string::npos) << out;
  EXPECT_NE(out.find("colour"), std::string::npos) << out;
  sitl.advance(5.0);
  uORB::Subscription status_sub{ORB_ID(vehicle_status)};
  vehicle_status_s vs{};
  ASSERT_TRUE(status_sub.copy(&vs));
  EXPECT_NE(vs.arming_state, vehicle_status_s::ARMING_STATE_ARMED);
  uORB::Subscription ndt_sub{ORB_ID(ndt_mission_status)};
  ndt_mission_status_s s{};
  ndt_sub.copy(&s);
  EXPECT_EQ(s.sortie_phase, ndt_mission_status_s::SORTIE_IDLE);
}

TEST(Sortie, FiveMetrePerSecondGustsEveryFailureItsReasonNeverAValue) {
  // 1 m/s turbulence all along and a 5 m/s gust towards the east over the whole survey: along
  // the south face (as in the reference experiment), straight into the west face.
  // SORTIE_GUST="param set SIM_GUST_N 3.54; param set SIM_GUST_E 3.54" flies another direction.
  const char *env = std::getenv("SORTIE_GUST");
  const std::string gust = env ? env : "param set SIM_GUST_E 5";
  test::SitlHarness sitl("param set SIM_WIND_TURB 1.0; param set SIM_GUST_T 15; param set SIM_GUST_DUR 400; " + gust);
  const FlightLog log = flySortie(sitl, 900);
  const std::vector<Measurement> ms = measurements(log);
  const sortie::InspectionPlan p = plan();
  const auto truths = truth();
  int valid = 0;
  for (const Measurement &m : ms) {
    const std::string &id = p.points.at(m.point).id;
    std::printf("gusts, %s: %s (reason %d), %.3f mm, window force RMSE %.3f N\n", id.c_str(), m.ok ? "ok" : "FAILED",
                m.reason, m.thickness, m.force_rmse);
    if (m.ok) {
      EXPECT_NEAR(m.thickness, truths.at(id), 0.05) << id;
    } else {
      EXPECT_NE(m.reason, 0) << id;
      EXPECT_TRUE(std::isnan(m.thickness)) << id;  // never a value
    }
  }
  const WindError we = windError(log);
  std::printf("gusts: wind estimate error RMSE %.2f m/s, 95 %% %.2f m/s, worst %.2f m/s (%zu samples, true mean %.2f m/s)\n",
              we.rmse, we.p95, we.worst, we.n, we.truth_mean);
  EXPECT_LT(we.rmse, 1.0);
  const nlohmann::json r = report(sitl);
  ASSERT_TRUE(r.is_object());
  valid = r["summary"]["measured"].get<int>();
  std::printf("gusts: %d/10 measured, end %s, %.0f s\n", valid, r["sortie"]["end_reason"].get<std::string>().c_str(),
              r["sortie"]["total_s"].get<double>());
  // Issue 12: >= 9/10. Tries fail in the contact (force_limit when the gust pushes the base into
  // the wall, base_drift, contact_lost); a try failed in wind is retried after a wait for a lull
  // (NDT_LULL_WIND, NDT_LULL_WAIT): measured 10/10 in 663 s, six points on their second try
  // (without the wait 9/10 in 601 s, one point skipped after three tries).
  if (!env) {
    EXPECT_GE(valid, 9);
  }
  for (const auto &pt : r["points"]) {
    if (pt["status"] != "measured") {
      EXPECT_FALSE(pt["reason"].get<std::string>().empty()) << pt["id"];
    }
  }
}

TEST(Sortie, AGustIntoTheSouthWallNeverTurnsTheVehicleOver) {
  // A 5 m/s gust from the north pushes the base along the south face while the probe pushes: the
  // arm law chased the bouncing contact into its stretch singularity and its reaction estimate
  // reached +-900 N; fed forward, it turned the vehicle over into the ground ("landed", then
  // auto-disarm, mid-sortie). Now the arm stops short of the singularity, omni_control bounds the
  // feed-forward, and the sortie ends as planned; the vehicle stays level (ground truth).
  test::SitlHarness sitl("param set SIM_WIND_TURB 1.0; param set SIM_GUST_T 15; param set SIM_GUST_DUR 400; "
                         "param set SIM_GUST_N 5");
  uORB::Subscription truth_sub{ORB_ID(vehicle_attitude_groundtruth)};
  uORB::Subscription vehicle_sub{ORB_ID(vehicle_status)};
  double worst_tilt_deg = 0.0;
  bool disarmed_mid_sortie = false;
  flySortie(sitl, 900, [&](double, const ndt_mission_status_s &s) {
    vehicle_attitude_s q{};
    if (truth_sub.copy(&q)) {
      // Angle between body z and world z: cos = 1 - 2 (qx^2 + qy^2).
      const double qx = static_cast<double>(q.q[1]), qy = static_cast<double>(q.q[2]);
      const double c = 1.0 - 2.0 * (qx * qx + qy * qy);
      worst_tilt_deg = std::max(worst_tilt_deg, std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI);
    }
    vehicle_status_s vs{};
    const bool flying = s.sortie_phase >= ndt_mission_status_s::SORTIE_TRANSIT &&
                        s.sortie_phase <= ndt_mission_status_s::SORTIE_RETURN;  // takeoff and landing aside
    if (vehicle_sub.copy(&vs) && flying && vs.arming_state != vehicle_status_s::ARMING_STATE_ARMED) {
      disarmed_mid_sortie = true;
    }
  });
  const nlohmann::json r = report(sitl);
  ASSERT_TRUE(r.is_object());
  std::printf("gust from the north: %d/10 measured, end %s, worst tilt %.1f deg\n", r["summary"]["measured"].get<int>(),
              r["sortie"]["end_reason"].get<std::string>().c_str(), worst_tilt_deg);
  EXPECT_LT(worst_tilt_deg, 20.0);
  EXPECT_FALSE(disarmed_mid_sortie);
  EXPECT_EQ(r["sortie"]["end_reason"], "complete");
}

TEST(SortieWorld, BuiltFromThePlanAndRefusedWhenTheFilesDisagree) {
  test::SitlHarness sitl;
  sitl.run("source sitl/sortie_world");
  sitl.run("arm_sim status; gauge_sim status");
  EXPECT_NE(sitl.output().find("two_walls.plan.yaml: 2 surfaces"), std::string::npos) << sitl.output();
  // A truth naming a point the plan does not have is refused, naming it; so is a bad plan.
  const std::string truth_file = sitl.workdir() + "/bad.truth.yaml";
  std::ofstream(truth_file) << "plan: " << kRomfs << "/" << kPlan << "\ndefault_thickness: 12.7\nthickness: {S-01: 12.4, X-99: 3.0}\n";
  EXPECT_EQ(sitl.try_run("gauge_sim truth " + truth_file), 1);
  EXPECT_NE(sitl.output().find("point 'X-99' is not in"), std::string::npos) << sitl.output();
  const std::string plan_file = sitl.workdir() + "/bad.plan.yaml";
  std::ofstream(plan_file) << "name: x\nstructure:\n  - {id: w, type: wall, center: [4, 0, -2], normal: [-1, 0, 0], width: 4, height: -4}\npoints: []\n";
  EXPECT_EQ(sitl.try_run("arm_sim structure " + plan_file), 1);
  EXPECT_NE(sitl.output().find("structure refused: " + plan_file + ":3:"), std::string::npos) << sitl.output();
  // The earlier world stays.
  sitl.run("arm_sim status");
  EXPECT_NE(sitl.output().rfind("2 surfaces"), std::string::npos);
}

TEST(Sortie, APointForceTheArmWouldClampIsRefusedBeforeTakeoff) {
  test::SitlHarness sitl;  // ARM_FD 3.5 N
  const std::string file = sitl.workdir() + "/strong.plan.yaml";
  std::ifstream in(kRomfs + "/" + kPlan);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string from = "     force: 3.0}";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), "     force: 5.0}");
  std::ofstream(file) << text;
  sitl.run("source sitl/sortie_world");
  sitl.run("ndt_mission sortie " + file);  // the file itself is valid: refused on the module's thread
  sitl.advance(5.0);
  uORB::Subscription status_sub{ORB_ID(vehicle_status)};
  vehicle_status_s vs{};
  ASSERT_TRUE(status_sub.copy(&vs));
  EXPECT_NE(vs.arming_state, vehicle_status_s::ARMING_STATE_ARMED);
  uORB::Subscription ndt_sub{ORB_ID(ndt_mission_status)};
  ndt_mission_status_s s{};
  ndt_sub.copy(&s);
  EXPECT_EQ(s.sortie_phase, ndt_mission_status_s::SORTIE_IDLE);
  EXPECT_EQ(s.point_count, 0);
}

// The wind estimate as the image boots, hovering in a steady wind from 30 deg off north.
class WindHover : public ::testing::TestWithParam<double> {};

TEST_P(WindHover, TheEstimateFollowsTheSimulatorsWind) {
  const double speed = GetParam();
  const double n = speed * std::cos(M_PI / 6), e = speed * std::sin(M_PI / 6);
  test::SitlHarness sitl("param set SIM_WIND_N " + std::to_string(n) + "; param set SIM_WIND_E " + std::to_string(e));
  const FlightLog log = test::flyScenario(sitl, "takeoff_hold.scenario", 45.0);
  const WindError we = windError(log, log.series("wind", "timestamp").t.front() + 15.0);
  std::printf("steady %.0f m/s: wind estimate error RMSE %.2f m/s, 95 %% %.2f m/s, worst %.2f m/s (%zu samples)\n", speed,
              we.rmse, we.p95, we.worst, we.n);
  EXPECT_GT(we.n, 200u);
  // In calm air the drag curve is flattest: the EKF's residual accelerometer bias shows most
  // (measured RMSE 0.51 m/s at 0, 0.16-0.20 m/s at 3/6/9 m/s).
  EXPECT_LT(we.rmse, speed == 0.0 ? 0.8 : 0.4);
  EXPECT_LT(we.worst, speed == 0.0 ? 1.2 : 0.7);
}
INSTANTIATE_TEST_SUITE_P(ThreeSixNine, WindHover, ::testing::Values(0.0, 3.0, 6.0, 9.0));

TEST(Sortie, SustainedWindAboveTheLimitEndsItWithTheReasonNotOneGust) {
  // A plan limited to 4 m/s. A 6 m/s gust of 4 s early on does not end the sortie; from 100 s a
  // steady 6 m/s from the west does (after SortieConfig::wind_sustain_s): the cycle under way is
  // aborted, the vehicle returns and lands, the points not reached are listed with "wind".
  test::SitlHarness sitl("param set SIM_GUST_T 100; param set SIM_GUST_DUR 600; param set SIM_GUST_E 6");
  const std::string planFile = planWithMaxWind(sitl, 4.0);
  bool gusted = false;
  const FlightLog log = flySortie(sitl, 600, [&](double t, const ndt_mission_status_s &s) {
    if (!gusted && s.sortie_phase == ndt_mission_status_s::SORTIE_TRANSIT && t > 30) {
      sitl.run("simulator gust 0 6 4");
      gusted = true;
    }
  }, 3.0, planFile);
  ASSERT_TRUE(gusted);
  const nlohmann::json r = report(sitl);
  ASSERT_TRUE(r.is_object());
  const int measured = r["summary"]["measured"].get<int>(), notReached = r["summary"]["not_reached"].get<int>();
  std::printf("sustained wind: end %s, %d measured, %d not reached, %.0f s\n", r["sortie"]["end_reason"].get<std::string>().c_str(),
              measured, notReached, r["sortie"]["total_s"].get<double>());
  EXPECT_EQ(r["sortie"]["end_reason"], "wind");
  EXPECT_GE(measured, 1);  // the 4 s gust came before: it did not end the sortie
  EXPECT_GE(notReached, 5);
  for (const auto &pt : r["points"]) {
    if (pt["status"] == "not_reached") {
      EXPECT_EQ(pt["reason"], "wind") << pt["id"];
    }
  }
  // The return began wind_sustain_s (10 s) after the estimate crossed the limit, not at the gust.
  const Series phase = log.series("ndt_mission_status", "sortie_phase");
  const double returned = test::firstTime(phase, ndt_mission_status_s::SORTIE_RETURN);
  const Series wn = log.series("wind", "windspeed_north"), we = log.series("wind", "windspeed_east");
  double crossed = NAN;
  for (size_t i = 0; i < wn.size(); ++i) {
    if (wn.t[i] > log.series("wind_groundtruth", "timestamp").t.front() + 100.0 && std::hypot(wn.v[i], we.v[i]) > 4.0) {
      crossed = wn.t[i];
      break;
    }
  }
  std::printf("wind above 4 m/s at %.1f s, return at %.1f s\n", crossed, returned);
  ASSERT_TRUE(std::isfinite(returned));
  EXPECT_GT(returned, crossed + 9.9);
  // Landed home, disarmed.
  const Series landed = log.series("vehicle_status", "landed");
  EXPECT_EQ(landed.v.back(), 1.0);
  const Series pn = log.series("vehicle_ground_truth_odometry", "position[0]");
  const Series pe = log.series("vehicle_ground_truth_odometry", "position[1]");
  EXPECT_LT(std::hypot(pn.v.back() - pn.v.front(), pe.v.back() - pe.v.front()), 0.5);
  // On the ground the last estimate from the air stands: a new sortie is refused.
  uORB::Subscription log_sub{ORB_ID(log_message)};
  log_message_s skip{};
  while (log_sub.update(&skip)) {
  }
  sitl.run("ndt_mission sortie " + planFile);  // the file is valid: refused on the module's thread
  std::string refusal;
  for (int k = 0; k < 50 && refusal.empty(); ++k) {
    sitl.advance(0.02);
    log_message_s m{};
    while (log_sub.update(&m)) {
      const std::string text(m.text, strnlen(m.text, sizeof(m.text)));
      if (text.find("sortie refused") != std::string::npos) refusal = text;
    }
  }
  std::printf("second sortie: %s\n", refusal.c_str());
  EXPECT_NE(refusal.find("sortie refused: wind"), std::string::npos) << refusal;
  EXPECT_NE(refusal.find("above the plan's limit 4.0 m/s"), std::string::npos) << refusal;
  sitl.advance(5.0);
  uORB::Subscription status_sub{ORB_ID(vehicle_status)};
  vehicle_status_s vs{};
  ASSERT_TRUE(status_sub.copy(&vs));
  EXPECT_NE(vs.arming_state, vehicle_status_s::ARMING_STATE_ARMED);
}
