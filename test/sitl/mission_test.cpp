// Issue 4 acceptance: the full stack (simulator, estimator, omni_control, tilt_allocator,
// commander, flight_mode_manager, scripted RC pilot) flies the reference scenario in lockstep.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <cmath>
#include <limits>
#include <cstdio>
#include <string>

#include "SitlHarness.hpp"
#include "TopicDigest.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/Publication.hpp"
#include "uorb/topics/trajectory_setpoint.hpp"
#include "uorb/topics/vehicle_attitude_setpoint.hpp"
#include "uorb/topics/vehicle_odometry.hpp"
#include "uorb/topics/vehicle_status.hpp"

using namespace omnindt;

namespace {

constexpr const char *kStack =
    "simulator start; tilt_allocator start; estimator start; omni_control start; "
    "commander start; flight_mode_manager start; rc_sim start";

struct MissionResult {
  double hold_rmse{std::numeric_limits<double>::infinity()};
  double max_altitude{0};
  double final_north{0};
  bool landed_disarmed{false};
  uint64_t digest{0};
  test::TopicDigest topics;
};

// Plays takeoff_fly_hold_land.scenario; hold RMSE is ground truth against the held setpoint
// over the hold window (13..20 s: 3 s after the hold starts, until the land command).
MissionResult fly_reference_mission(const std::string &extra_params) {
  test::SitlHarness sitl;
  sitl.run(extra_params);
  sitl.run(kStack);
  sitl.run("rc_sim play ROMFS/scenarios/takeoff_fly_hold_land.scenario");
  uORB::Subscription truth{ORB_ID(vehicle_ground_truth_odometry)};
  uORB::Subscription setpoint{ORB_ID(trajectory_setpoint)};
  uORB::Subscription status{ORB_ID(vehicle_status)};
  test::TopicDigest digest;
  MissionResult r;
  double sum_sq = 0;
  int n = 0;
  for (int step = 0; step < 32000; ++step) {  // 32 s in 1 ms steps
    sitl.advance(0.001);
    digest.sample();
    vehicle_odometry_s o;
    trajectory_setpoint_s sp;
    if (!truth.copy(&o)) continue;
    r.max_altitude = std::max(r.max_altitude, -static_cast<double>(o.position[2]));
    const double t = sitl.now();
    if (t >= 13.0 && t < 20.0 && step % 10 == 0 && setpoint.copy(&sp) && std::isfinite(sp.position[0])) {
      const Eigen::Vector3d p(o.position[0], o.position[1], o.position[2]);
      const Eigen::Vector3d s(sp.position[0], sp.position[1], sp.position[2]);
      sum_sq += (p - s).squaredNorm();
      ++n;
    }
    r.final_north = o.position[0];
  }
  vehicle_status_s st{};
  status.copy(&st);
  r.landed_disarmed = st.landed && st.arming_state == vehicle_status_s::ARMING_STATE_DISARMED;
  r.hold_rmse = n > 0 ? std::sqrt(sum_sq / n) : std::numeric_limits<double>::infinity();
  r.digest = digest.value();
  r.topics = digest;
  return r;
}

}  // namespace

TEST(Mission, TakeoffFlyForwardHoldLandWithoutWind) {
  const MissionResult r = fly_reference_mission("param set SIM_SEED 1");
  std::printf("no wind: hold RMSE %.4f m, max altitude %.3f m (gear at 0.25), final north %.3f m\n", r.hold_rmse,
              r.max_altitude, r.final_north);
  EXPECT_LT(r.hold_rmse, 0.03);
  EXPECT_NEAR(r.max_altitude, 1.75, 0.15);  // 1.5 m above the resting height
  EXPECT_NEAR(r.final_north, 3.0, 0.3);
  EXPECT_TRUE(r.landed_disarmed);
}

TEST(Mission, HoldsWithinTenCentimetresInFiveMetrePerSecondGusts) {
  // Gust of 5 m/s from the side during the hold, on top of 1 m/s turbulence.
  const MissionResult r = fly_reference_mission(
      "param set SIM_SEED 3; param set SIM_WIND_TURB 1.0; param set SIM_GUST_T 13; param set SIM_GUST_DUR 5; "
      "param set SIM_GUST_E 5");
  std::printf("5 m/s gust: hold RMSE %.4f m\n", r.hold_rmse);
  EXPECT_LT(r.hold_rmse, 0.10);
  EXPECT_TRUE(r.landed_disarmed);
}

TEST(Mission, SameSeedTwiceGivesTheSameDigest) {
  const MissionResult a = fly_reference_mission("param set SIM_SEED 5; param set SIM_WIND_TURB 0.5");
  const MissionResult b = fly_reference_mission("param set SIM_SEED 5; param set SIM_WIND_TURB 0.5");
  EXPECT_EQ(a.digest, b.digest) << "topics that differ: " << a.topics.differing_topics(b.topics);
  EXPECT_EQ(a.hold_rmse, b.hold_rmse);
}

namespace {
// Take off and hold at 1.5 m with the full stack; returns after `settle` seconds of hold.
void takeoff_and_hold(test::SitlHarness &sitl) {
  sitl.run(kStack);
  sitl.run("rc_sim play ROMFS/scenarios/takeoff_hold.scenario");
  sitl.advance(8.0);  // armed at 2 s, takeoff at 3 s, holding by 6 s
}
double truth_distance_from(uORB::Subscription &truth, const Eigen::Vector3d &p) {
  vehicle_odometry_s o{};
  truth.copy(&o);
  return (Eigen::Vector3d(o.position[0], o.position[1], o.position[2]) - p).norm();
}
}  // namespace

TEST(MissionBadInput, EstimatorResetFromAVisionJumpDoesNotMoveTheVehicle) {
  test::SitlHarness sitl;
  takeoff_and_hold(sitl);
  uORB::Subscription truth{ORB_ID(vehicle_ground_truth_odometry)};
  vehicle_odometry_s o{};
  ASSERT_TRUE(truth.copy(&o));
  const Eigen::Vector3d before(o.position[0], o.position[1], o.position[2]);
  sitl.run("simulator vision_jump 1.0 -0.5 0.0");
  double worst = 0;
  for (int i = 0; i < 300; ++i) {  // 3 s
    sitl.advance(0.01);
    worst = std::max(worst, truth_distance_from(truth, before));
  }
  std::printf("1.1 m vision jump with reset: vehicle moved at most %.3f m\n", worst);
  EXPECT_LT(worst, 0.10);
}

TEST(MissionBadInput, NanAttitudeSetpointIsIgnored) {
  test::SitlHarness sitl;
  takeoff_and_hold(sitl);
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
    worst = std::max(worst, truth_distance_from(truth, before));
  }
  EXPECT_LT(worst, 0.05);
}

TEST(MissionBadInput, RcDropoutHoldsThenLands) {
  test::SitlHarness sitl;
  sitl.run(kStack);
  sitl.run("rc_sim play ROMFS/scenarios/rc_dropout.scenario");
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
