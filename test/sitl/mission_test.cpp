// The reference flight (issue 9 acceptance), flown by the image as it boots (rcS, airframe,
// estimator feedback, the simulator's plant and sensor errors) with the scripted pilot playing
// ROMFS/scenarios/takeoff_fly_hold_land.scenario. Every figure is computed from the flight's ULog.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "Scenario.hpp"
#include "uorb/Publication.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/topics/vehicle_attitude_setpoint.hpp"
#include "uorb/topics/vehicle_odometry.hpp"
#include "uorb/topics/vehicle_status.hpp"

using namespace omnindt;
using test::FlightLog;
using test::Series;

namespace {

using test::kNaN;
constexpr uint8_t kTakeoff = vehicle_status_s::NAVIGATION_STATE_AUTO_TAKEOFF;
constexpr uint8_t kPosition = vehicle_status_s::NAVIGATION_STATE_POSCTL;
constexpr uint8_t kHold = vehicle_status_s::NAVIGATION_STATE_AUTO_LOITER;
constexpr uint8_t kLand = vehicle_status_s::NAVIGATION_STATE_AUTO_LAND;

// The reference flight's phases (s since boot), from vehicle_status and the sticks.
struct Phases {
  double takeoff{kNaN}, position{kNaN}, release{kNaN}, hold{kNaN}, land{kNaN};
  double takeoff_z{kNaN};  // NED target of the takeoff
};

struct Figures {
  double takeoff_overshoot{kNaN};  // above the target, takeoff .. position mode
  double release_overshoot{kNaN};  // past the point the position-mode setpoint came to rest, release .. land
  double hold_rmse{kNaN};          // 3-D, truth against the setpoint in effect, the whole hold (hold .. land)
  double torque_std{kNaN};         // N m, worst axis of vehicle_torque_setpoint over the hold
  double motor_std{kNaN};          // worst motor of actuator_motors (full scale 1) over the hold
  double max_altitude{kNaN}, final_north{kNaN};
  bool landed_disarmed{false};
  Phases phases;
};

Phases phasesOf(const FlightLog &log) {
  Phases p;
  const Series nav = log.series("vehicle_status", "nav_state");
  p.takeoff = test::firstTime(nav, kTakeoff);
  p.position = test::firstTime(nav, kPosition, p.takeoff);
  p.hold = test::firstTime(nav, kHold, p.position);
  p.land = test::firstTime(nav, kLand, p.hold);
  p.takeoff_z = log.series("commander_status", "takeoff_z").at(p.position);
  // The pitch stick back inside the deadband (FMM_HOLD_DZ) after being out, in position mode.
  const Series pitch = log.series("manual_control_setpoint", "pitch");
  bool out = false;
  for (size_t i = 0; i < pitch.size(); ++i) {
    if (pitch.t[i] < p.position) continue;
    const bool now_out = std::fabs(pitch.v[i]) > 0.1;
    if (out && !now_out) {
      p.release = pitch.t[i];
      break;
    }
    out = now_out;
  }
  return p;
}

Figures figuresOf(const FlightLog &log) {
  Figures f;
  Phases &p = f.phases = phasesOf(log);
  const Series n = log.series("vehicle_ground_truth_odometry", "position[0]");
  const Series e = log.series("vehicle_ground_truth_odometry", "position[1]");
  const Series d = log.series("vehicle_ground_truth_odometry", "position[2]");
  const Series sn = log.series("trajectory_setpoint", "position[0]");
  const Series se = log.series("trajectory_setpoint", "position[1]");
  const Series sd = log.series("trajectory_setpoint", "position[2]");
  const Series svn = log.series("trajectory_setpoint", "velocity[0]");
  const Series sve = log.series("trajectory_setpoint", "velocity[1]");
  if (n.empty() || sn.empty()) return f;
  f.takeoff_overshoot = -d.window(p.takeoff, p.position).min() + p.takeoff_z;
  // Direction flown: the setpoint velocity before the release; rest point: the last
  // position-mode setpoint before the hold.
  Eigen::Vector2d direction = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < svn.size() && svn.t[i] < p.release; ++i) {
    const Eigen::Vector2d v(svn.v[i], sve.v[i]);
    if (v.norm() > 0.1) direction = v.normalized();
  }
  const Eigen::Vector2d rest(sn.at(p.hold - 1e-6), se.at(p.hold - 1e-6));
  double furthest = -std::numeric_limits<double>::infinity(), sum_sq = 0;
  int count = 0;
  for (size_t i = 0; i < n.size(); ++i) {
    const double t = n.t[i];
    const Eigen::Vector3d truth(n.v[i], e.v[i], d.v[i]);
    if (t >= p.release && t < p.land) furthest = std::max(furthest, (truth.head<2>() - rest).dot(direction));
    if (t >= p.hold && t < p.land) {
      const Eigen::Vector3d sp(sn.at(t), se.at(t), sd.at(t));
      if (!sp.allFinite()) continue;
      sum_sq += (truth - sp).squaredNorm();
      ++count;
    }
  }
  if (direction.norm() > 0.0) f.release_overshoot = furthest;
  if (count > 0) f.hold_rmse = std::sqrt(sum_sq / count);
  f.max_altitude = -d.min();
  f.final_north = n.v.back();
  // Calm-hover quality over the whole hold: torque command (N m) and motor command spread.
  const double mmax[3] = {log.parameter("VEH_MMAX_XY"), log.parameter("VEH_MMAX_XY"), log.parameter("VEH_MMAX_Z")};
  f.torque_std = 0.0;
  for (int k = 0; k < 3; ++k) {
    const Series m = log.series("vehicle_torque_setpoint", "xyz[" + std::to_string(k) + "]").window(p.hold, p.land);
    f.torque_std = std::max(f.torque_std, m.stddev() * mmax[k]);
  }
  f.motor_std = 0.0;
  for (int i = 0; i < 8; ++i) {
    const Series m = log.series("actuator_motors", "control[" + std::to_string(i) + "]").window(p.hold, p.land);
    f.motor_std = std::max(f.motor_std, m.stddev());
  }
  const Series nav = log.series("vehicle_status", "nav_state");
  const Series armed = log.series("vehicle_status", "arming_state");
  const Series landed = log.series("vehicle_status", "landed");
  f.landed_disarmed = !armed.empty() && armed.v.back() == vehicle_status_s::ARMING_STATE_DISARMED && landed.v.back() == 1.0;
  return f;
}

Figures flyReference(const std::string &params, test::TopicDigest *digest = nullptr) {
  test::SitlHarness sitl(params);
  const FlightLog log = test::flyScenario(sitl, "takeoff_fly_hold_land.scenario", 32.0, {}, 0.1, digest);
  return figuresOf(log);
}

void print(const char *name, const Figures &f) {
  const Phases &p = f.phases;
  std::printf("%s: takeoff overshoot %.1f mm, stick-release overshoot %.1f mm, hold RMSE %.1f mm over the whole "
              "hold (%.2f s), hover torque std %.4f N m, motor std %.4f; phases takeoff %.2f position %.2f release "
              "%.2f hold %.2f land %.2f s\n",
              name, 1e3 * f.takeoff_overshoot, 1e3 * f.release_overshoot, 1e3 * f.hold_rmse, p.land - p.hold,
              f.torque_std, f.motor_std, p.takeoff, p.position, p.release, p.hold, p.land);
}

}  // namespace

TEST(Mission, ReferenceFlightAsTheImageBoots) {
  const Figures f = flyReference("param set SIM_SEED 1");
  print("reference flight", f);
  EXPECT_NEAR(f.phases.land - f.phases.hold, 10.0, 0.1);  // the whole hold is measured
  EXPECT_LE(f.takeoff_overshoot, 0.03);
  EXPECT_LE(f.release_overshoot, 0.05);
  EXPECT_LE(f.hold_rmse, 0.02);
  EXPECT_LE(f.torque_std, 0.05);  // calm hover: the rate loop's D term is filtered
  EXPECT_LE(f.motor_std, 0.01);
  EXPECT_NEAR(f.max_altitude, 1.75, 0.05);  // 1.5 m above the resting height
  EXPECT_NEAR(f.final_north, 3.0, 0.15);
  EXPECT_TRUE(f.landed_disarmed);
}

class MissionGusts : public ::testing::TestWithParam<int> {};

TEST_P(MissionGusts, HoldWithinEightCentimetresInFiveMetrePerSecondGusts) {
  // A 5 m/s side gust during the hold, on top of 1 m/s turbulence; RMSE over the whole hold.
  const Figures f = flyReference("param set SIM_SEED " + std::to_string(GetParam()) +
                                 "; param set SIM_WIND_TURB 1.0; param set SIM_GUST_T 12; param set SIM_GUST_DUR 6; "
                                 "param set SIM_GUST_E 5");
  print(("gusts, seed " + std::to_string(GetParam())).c_str(), f);
  EXPECT_NEAR(f.phases.land - f.phases.hold, 10.0, 0.1);
  EXPECT_LE(f.hold_rmse, 0.08);
  EXPECT_TRUE(f.landed_disarmed);
}
INSTANTIATE_TEST_SUITE_P(Seeds, MissionGusts, ::testing::Values(1, 2, 3, 4, 5));

TEST(Mission, SameSeedTwiceGivesTheSameDigest) {
  test::TopicDigest a, b;
  const Figures fa = flyReference("param set SIM_SEED 5; param set SIM_WIND_TURB 0.5", &a);
  const Figures fb = flyReference("param set SIM_SEED 5; param set SIM_WIND_TURB 0.5", &b);
  EXPECT_GT(a.samples(), 100000u);
  EXPECT_EQ(a.value(), b.value()) << "topics that differ: " << a.differing_topics(b);
  EXPECT_EQ(fa.hold_rmse, fb.hold_rmse);
}

TEST(Mission, ASteadySidePushIsAllocatedWithoutServoRateSaturation) {
  // 15 N from the side for 10 s while holding: the allocator must deliver it steadily.
  test::SitlHarness sitl("param set SIM_SEED 2");
  const FlightLog log = test::flyScenario(sitl, "takeoff_hold.scenario", 20.0, [&](double t) {
    if (std::fabs(t - 8.0) < 1e-6) sitl.run("simulator push 0 15 0 10");
  });
  const Series rate = log.series("tilt_allocator_status", "servo_saturated_rate").window(8.0, 18.0);
  const Series unallocated = test::norm({log.series("tilt_allocator_status", "wrench_unallocated[0]"),
                                          log.series("tilt_allocator_status", "wrench_unallocated[1]"),
                                          log.series("tilt_allocator_status", "wrench_unallocated[2]")})
                                 .window(8.0, 18.0);
  int saturated = 0;
  for (double v : rate.v) saturated += v != 0.0 ? 1 : 0;
  const double fraction = rate.empty() ? 1.0 : static_cast<double>(saturated) / static_cast<double>(rate.size());
  std::printf("15 N side push: servo-rate saturation in %.2f %% of %zu cycles, unallocated force %.3f N mean, "
              "%.3f N max\n", 100.0 * fraction, rate.size(), unallocated.mean(), unallocated.max());
  EXPECT_GT(rate.size(), 4000u);  // every 500 Hz cycle is in the log
  EXPECT_LE(fraction, 0.01);
  EXPECT_LE(unallocated.mean(), 0.5);
}

namespace {
// Take off and hold at 1.5 m with the image; returns after 8 s (holding since ~6 s).
void takeoffAndHold(test::SitlHarness &sitl) {
  sitl.run("rc_sim play takeoff_hold.scenario");
  sitl.advance(8.0);
}
double truthDistanceFrom(uORB::Subscription &truth, const Eigen::Vector3d &p) {
  vehicle_odometry_s o{};
  truth.copy(&o);
  return (Eigen::Vector3d(o.position[0], o.position[1], o.position[2]) - p).norm();
}
}  // namespace

TEST(MissionBadInput, EstimatorResetFromAVisionJumpDoesNotMoveTheVehicle) {
  test::SitlHarness sitl;
  takeoffAndHold(sitl);
  uORB::Subscription truth{ORB_ID(vehicle_ground_truth_odometry)};
  vehicle_odometry_s o{};
  ASSERT_TRUE(truth.copy(&o));
  const Eigen::Vector3d before(o.position[0], o.position[1], o.position[2]);
  sitl.run("simulator vision_jump 1.0 -0.5 0.0");
  double worst = 0;
  for (int i = 0; i < 300; ++i) {  // 3 s
    sitl.advance(0.01);
    worst = std::max(worst, truthDistanceFrom(truth, before));
  }
  std::printf("1.1 m vision jump with reset: vehicle moved at most %.3f m\n", worst);
  EXPECT_LT(worst, 0.10);
}

TEST(MissionBadInput, NanAttitudeSetpointIsIgnored) {
  test::SitlHarness sitl;
  takeoffAndHold(sitl);
  uORB::Subscription truth{ORB_ID(vehicle_ground_truth_odometry)};
  vehicle_odometry_s o{};
  ASSERT_TRUE(truth.copy(&o));
  const Eigen::Vector3d before(o.position[0], o.position[1], o.position[2]);
  uORB::Publication<vehicle_attitude_setpoint_s> pub{ORB_ID(vehicle_attitude_setpoint)};
  double worst = 0;
  for (int i = 0; i < 200; ++i) {
    vehicle_attitude_setpoint_s a{};
    a.timestamp = hrt_absolute_time();
    a.q_d[0] = NAN;
    pub.publish(a);
    sitl.advance(0.01);
    worst = std::max(worst, truthDistanceFrom(truth, before));
  }
  EXPECT_LT(worst, 0.05);
}

TEST(MissionBadInput, RcDropoutHoldsThenLands) {
  test::SitlHarness sitl;
  sitl.run("rc_sim play rc_dropout.scenario");
  uORB::Subscription status{ORB_ID(vehicle_status)};
  bool saw_hold_failsafe = false, saw_land = false;
  for (int i = 0; i < 4000; ++i) {
    sitl.advance(0.01);
    vehicle_status_s s{};
    if (status.copy(&s)) {
      saw_hold_failsafe |= s.failsafe && s.rc_signal_lost && s.nav_state == vehicle_status_s::NAVIGATION_STATE_AUTO_LOITER;
      saw_land |= s.rc_signal_lost && s.nav_state == vehicle_status_s::NAVIGATION_STATE_AUTO_LAND;
    }
  }
  vehicle_status_s s{};
  ASSERT_TRUE(status.copy(&s));
  EXPECT_TRUE(saw_hold_failsafe);
  EXPECT_TRUE(saw_land);
  EXPECT_TRUE(s.landed);
  EXPECT_EQ(s.arming_state, vehicle_status_s::ARMING_STATE_DISARMED);
}
