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
#include "uorb/topics/trajectory_setpoint.hpp"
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
