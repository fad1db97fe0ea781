// The NDT mission in SITL (issue 10 acceptance), as the image boots and as the pilot flies it:
// ROMFS/scenarios/ndt_reference.scenario against the mock-up wall (ROMFS/sitl/mockup_wall), two
// measurement cycles on the same spot from the RC switch; and each abort path with its reason.
// The figures come from the flight's ULog (Tools/ndt_report/flight_summary.py computes the same).
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>

#include "Scenario.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/topics/ndt_mission_status.hpp"
#include "uorb/topics/sim_arm_body_load.hpp"
#include "uorb/topics/thickness_measurement.hpp"
#include "uorb/topics/vehicle_odometry.hpp"

using namespace omnindt;
using test::FlightLog;
using test::Series;

namespace {

constexpr double kFd = 3.5;
constexpr double kPlate = 19.0;  // GSIM_THICK

struct Measurement {
  bool ok{false};
  int reason{0};
  double thickness{NAN};
  double force_rmse{NAN};  // contact truth against F_D over the measurement window
  double base_drift{NAN};  // ground truth, from the contact request to the end of the window
};

// One row per thickness_measurement record, with its figures from the log.
std::vector<Measurement> measurements(const FlightLog &log) {
  std::vector<Measurement> out;
  const Series status = log.series("thickness_measurement", "status");
  const Series thickness = log.series("thickness_measurement", "thickness_mean");
  const Series reason = log.series("thickness_measurement", "reason");
  const Series t0 = log.series("thickness_measurement", "timestamp_start");
  const Series t1 = log.series("thickness_measurement", "timestamp_end");
  const Series force = log.series("sim_arm_body_load", "contact_normal_force");
  const Series phase = log.series("ndt_mission_status", "phase");
  Series p[3];
  for (int k = 0; k < 3; ++k) p[k] = log.series("vehicle_ground_truth_odometry", "position[" + std::to_string(k) + "]");
  for (size_t i = 0; i < status.size(); ++i) {
    Measurement m;
    m.ok = status.v[i] == thickness_measurement_s::STATUS_OK;
    m.reason = static_cast<int>(reason.v[i]);
    m.thickness = thickness.v[i];
    const double start = 1e-6 * t0.v[i], end = 1e-6 * t1.v[i];
    m.force_rmse = force.window(start, end).rms_about(kFd);
    // The contact request: the start of the CONTACT phase before the window.
    double request = start;
    for (size_t j = 0; j < phase.size() && phase.t[j] <= start; ++j) {
      if (phase.v[j] == ndt_mission_status_s::PHASE_CONTACT && (j == 0 || phase.v[j - 1] != phase.v[j])) request = phase.t[j];
    }
    m.base_drift = 0;
    const Eigen::Vector3d first(p[0].at(request), p[1].at(request), p[2].at(request));
    for (size_t j = 0; j < p[0].size(); ++j) {
      if (p[0].t[j] < request || p[0].t[j] >= end) continue;
      m.base_drift = std::max(m.base_drift, (Eigen::Vector3d(p[0].v[j], p[1].v[j], p[2].v[j]) - first).norm());
    }
    out.push_back(m);
  }
  return out;
}

void print(const char *what, const std::vector<Measurement> &ms) {
  for (size_t i = 0; i < ms.size(); ++i) {
    std::printf("%s, measurement %zu: %s (reason %d), thickness %.3f mm, force RMSE %.4f N, base drift %.1f mm\n", what,
                i + 1, ms[i].ok ? "ok" : "FAILED", ms[i].reason, ms[i].thickness, ms[i].force_rmse, 1e3 * ms[i].base_drift);
  }
}

// The reference experiment; `during(t, phase)` runs every 10 ms.
FlightLog flyReference(test::SitlHarness &sitl, const std::function<void(double, int)> &during = {}) {
  sitl.run("source sitl/mockup_wall");
  uORB::Subscription status{ORB_ID(ndt_mission_status)};
  return test::flyScenario(
      sitl, "ndt_reference.scenario", 97.0,
      [&](double t) {
        ndt_mission_status_s s{};
        status.copy(&s);
        if (during) during(t, s.phase);
      },
      0.01);
}

}  // namespace

TEST(NdtMission, ReferenceExperimentTwoValidReadingsOnTheSameSpot) {
  test::SitlHarness sitl;
  const std::vector<Measurement> ms = measurements(flyReference(sitl));
  print("reference experiment", ms);
  ASSERT_EQ(ms.size(), 2u);
  for (const Measurement &m : ms) {
    EXPECT_TRUE(m.ok) << "reason " << m.reason;
    EXPECT_NEAR(m.thickness, kPlate, 0.05);
    EXPECT_LE(m.force_rmse, 0.1);
    EXPECT_LE(m.base_drift, 0.02);
  }
}

TEST(NdtMission, ReferenceExperimentInFiveMetrePerSecondGusts) {
  // 1 m/s turbulence all along and a 5 m/s side gust over both cycles.
  test::SitlHarness sitl("param set SIM_WIND_TURB 1.0; param set SIM_GUST_T 12; param set SIM_GUST_DUR 70; param set SIM_GUST_E 5");
  const std::vector<Measurement> ms = measurements(flyReference(sitl));
  print("5 m/s gusts", ms);
  ASSERT_EQ(ms.size(), 2u);
  for (const Measurement &m : ms) {
    EXPECT_TRUE(m.ok) << "reason " << m.reason;
    if (m.ok) {
      EXPECT_NEAR(m.thickness, kPlate, 0.05);
    }
    EXPECT_LE(m.force_rmse, 0.3);
  }
}

struct AbortCase {
  const char *name;
  const char *before;  // commands before the flight (e.g. a broken gauge)
  int phase;           // when the fault is injected (ndt_mission_status phase), -1: never
  const char *fault;
  const char *repair;  // after the abort was seen (a dropout that ends), or ""
  int reason;
};

class NdtAbort : public ::testing::TestWithParam<AbortCase> {};

TEST_P(NdtAbort, EndsHomeWithTheReasonTheVehicleHoveringAndNoThickness) {
  const AbortCase &c = GetParam();
  test::SitlHarness sitl;
  if (*c.before) sitl.run(c.before);
  uORB::Subscription status_sub{ORB_ID(ndt_mission_status)};
  uORB::Subscription load_sub{ORB_ID(sim_arm_body_load)};
  uORB::Subscription truth_sub{ORB_ID(vehicle_ground_truth_odometry)};
  bool injected = false, repaired = false, seen_abort = false, home = false;
  double idle_altitude = NAN, idle_force = NAN;
  const FlightLog log = flyReference(sitl, [&](double, int phase) {
    ndt_mission_status_s s{};
    status_sub.copy(&s);
    if (!injected && phase == c.phase) {
      sitl.run(c.fault);
      injected = true;
    }
    if (s.phase == ndt_mission_status_s::PHASE_ABORT) seen_abort = true;
    if (seen_abort && !repaired && *c.repair) {
      sitl.run(c.repair);
      repaired = true;
    }
    if (seen_abort && !home && s.phase == ndt_mission_status_s::PHASE_IDLE) {
      home = true;
      vehicle_odometry_s o{};
      truth_sub.copy(&o);
      sim_arm_body_load_s l{};
      load_sub.copy(&l);
      idle_altitude = -static_cast<double>(o.position[2]);
      idle_force = static_cast<double>(l.contact_normal_force);
    }
  });
  const std::vector<Measurement> ms = measurements(log);
  print(c.name, ms);
  ASSERT_GE(ms.size(), 1u);
  EXPECT_FALSE(ms[0].ok);
  EXPECT_EQ(ms[0].reason, c.reason);
  EXPECT_TRUE(std::isnan(ms[0].thickness));  // a failed record never carries a thickness
  EXPECT_TRUE(seen_abort);
  EXPECT_TRUE(home) << "the abort did not end in HOME/IDLE";
  EXPECT_GT(idle_altitude, 1.0) << "the vehicle was not hovering when the arm was home";
  EXPECT_LT(idle_force, 0.05) << "contact force left on the wall";
}

INSTANTIATE_TEST_SUITE_P(
    Faults, NdtAbort,
    ::testing::Values(
        AbortCase{"surface removed in MEASURE", "", ndt_mission_status_s::PHASE_MEASURE, "arm_sim surface off", "",
                  ndt_mission_status_s::REASON_CONTACT_LOST},
        AbortCase{"F/T dropout in CONTACT", "", ndt_mission_status_s::PHASE_CONTACT, "arm_sim ft stale", "arm_sim ft ok",
                  ndt_mission_status_s::REASON_FT_STALE},
        // NDT_MEAS_TMO 4 s: the timeout and both re-seats fit before the pilot's switch goes off.
        AbortCase{"silent gauge", "param set NDT_MEAS_TMO 4; gauge_sim silent", -1, "", "", ndt_mission_status_s::REASON_NO_READING},
        AbortCase{"gauge sending garbage", "param set NDT_MEAS_TMO 4; gauge_sim garbage", -1, "", "",
                  ndt_mission_status_s::REASON_NO_READING},
        AbortCase{"RC loss in CONTACT", "", ndt_mission_status_s::PHASE_CONTACT, "rc_sim loss", "",
                  ndt_mission_status_s::REASON_RC_LOSS}),
    [](const ::testing::TestParamInfo<AbortCase> &param) {
      std::string n = param.param.name;
      for (char &ch : n) ch = std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
      return n;
    });
