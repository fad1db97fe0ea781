// Flight scenarios in lockstep: the real modules, the simulated vehicle, pass/fail metrics.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

#include "Pilot.hpp"
#include "SitlHarness.hpp"
#include "TopicDigest.hpp"
#include "uorb/Publication.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/topics/tilt_allocator_status.hpp"
#include "uorb/topics/trajectory_setpoint.hpp"
#include "uorb/topics/vehicle_attitude_setpoint.hpp"
#include "uorb/topics/vehicle_control_mode.hpp"
#include "uorb/topics/vehicle_odometry.hpp"

using namespace omnindt;

namespace {

using test::Pilot;

struct Track {
  uORB::Subscription truth{ORB_ID(vehicle_ground_truth_odometry)};
  double sum_sq{0};
  int n{0};
  double max_tilt{0};
  Eigen::Vector3d last{Eigen::Vector3d::Zero()};
  void sample(const Eigen::Vector3d &target) {
    vehicle_odometry_s o;
    if (!truth.copy(&o)) return;
    last = Eigen::Vector3d(o.position[0], o.position[1], o.position[2]);
    sum_sq += (last - target).squaredNorm();
    ++n;
    const Eigen::Quaterniond q(o.q[0], o.q[1], o.q[2], o.q[3]);
    const Eigen::Vector3d up = q * Eigen::Vector3d(0, 0, -1);
    max_tilt = std::max(max_tilt, std::acos(std::clamp(-up.z(), -1.0, 1.0)));
  }
  double rmse() const { return n ? std::sqrt(sum_sq / n) : std::numeric_limits<double>::infinity(); }
};

}  // namespace

namespace {
// Takeoff to 1.5 m, then a scripted flight; returns the digest of every topic.
uint64_t fly_and_digest(uint64_t seed, uint64_t *samples) {
  test::SitlHarness sitl;
  sitl.run("param set OC_GT_FEED 1; param set SIM_SEED " + std::to_string(seed) +
           "; param set SIM_WIND_TURB 1.0; simulator start; tilt_allocator start; omni_control start");
  Pilot pilot;
  test::TopicDigest digest;
  pilot.arm();
  for (int i = 0; i < 5000; ++i) {
    if (i % 100 == 0) pilot.goto_position(i < 2500 ? 0.0 : 1.0, 0.0, -1.5);
    sitl.advance(0.001);
    digest.sample();
  }
  *samples = digest.samples();
  return digest.value();
}
}  // namespace

TEST(SitlFlight, SameSeedTwiceGivesIdenticalTopicsAndAnotherSeedDoesNot) {
  uint64_t n1 = 0, n2 = 0, n3 = 0;
  const uint64_t a = fly_and_digest(7, &n1);
  const uint64_t b = fly_and_digest(7, &n2);
  const uint64_t c = fly_and_digest(8, &n3);
  EXPECT_GT(n1, 10000u);
  EXPECT_EQ(n1, n2);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);  // the digest does see the flight
}

TEST(SitlFlight, TakeoffHoverOnGroundTruthControl) {
  test::SitlHarness sitl;
  sitl.run("param set OC_GT_FEED 1; simulator start; tilt_allocator start; omni_control start");
  Pilot pilot;
  Track track;
  sitl.advance(0.5);
  pilot.arm();
  const Eigen::Vector3d target(0.0, 0.0, -1.5);
  for (int i = 0; i < 100; ++i) {  // 10 s at 10 Hz setpoints
    pilot.goto_position(target.x(), target.y(), target.z());
    sitl.advance(0.1);
  }
  for (int i = 0; i < 100; ++i) {
    pilot.goto_position(target.x(), target.y(), target.z());
    sitl.advance(0.1);
    track.sample(target);
  }
  sitl.run("simulator status; omni_control status; tilt_allocator status");
  std::printf("%s\nhold RMSE %.4f m over %d samples, max tilt %.3f deg, last (%.3f %.3f %.3f)\n", sitl.output().c_str(), track.rmse(), track.n, track.max_tilt * 180 / M_PI, track.last.x(), track.last.y(), track.last.z());
  EXPECT_LT(track.rmse(), 0.03) << sitl.output();
  EXPECT_LT(track.max_tilt, 1.0 * M_PI / 180.0);
}

namespace {
// Hover at 1.5 m on the estimator, then run `during` for `seconds`, tracking the hold.
template <typename F>
void hover_and(test::SitlHarness &sitl, double seconds, Track &track, F during) {
  Pilot pilot;
  pilot.arm();
  const Eigen::Vector3d target(0.0, 0.0, -1.5);
  for (int i = 0; i < 80; ++i) {
    pilot.goto_position(target.x(), target.y(), target.z());
    sitl.advance(0.1);
  }
  for (int i = 0; i < static_cast<int>(seconds * 10); ++i) {
    pilot.goto_position(target.x(), target.y(), target.z());
    during(i);
    sitl.advance(0.1);
    if (i >= 30) track.sample(target);  // after 3 s of settling into the new condition
  }
}
}  // namespace

class PitchedHold : public ::testing::TestWithParam<double> {};

TEST_P(PitchedHold, HoldsPositionWhilePitched) {
  test::SitlHarness sitl;
  sitl.run("simulator start; tilt_allocator start; estimator start; omni_control start");
  uORB::Publication<vehicle_attitude_setpoint_s> att_pub{ORB_ID(vehicle_attitude_setpoint)};
  const double pitch = GetParam() * M_PI / 180.0;
  const Eigen::Quaterniond q(Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()));
  uORB::Subscription truth{ORB_ID(vehicle_ground_truth_odometry)};
  Track track;
  hover_and(sitl, 10.0, track, [&](int) {
    vehicle_attitude_setpoint_s a{};
    a.timestamp = hrt_absolute_time();
    a.q_d[0] = static_cast<float>(q.w());
    a.q_d[1] = static_cast<float>(q.x());
    a.q_d[2] = static_cast<float>(q.y());
    a.q_d[3] = static_cast<float>(q.z());
    att_pub.publish(a);
  });
  vehicle_odometry_s o{};
  ASSERT_TRUE(truth.copy(&o));
  const Eigen::Quaterniond actual(o.q[0], o.q[1], o.q[2], o.q[3]);
  std::printf("pitch %+.0f deg: hold RMSE %.4f m, attitude error %.3f deg\n", GetParam(), track.rmse(),
              actual.angularDistance(q) * 180.0 / M_PI);
  EXPECT_LT(track.rmse(), 0.03);
  EXPECT_LT(actual.angularDistance(q), 1.0 * M_PI / 180.0);
}
INSTANTIATE_TEST_SUITE_P(PlusMinusTwenty, PitchedHold, ::testing::Values(20.0, -20.0));

TEST(SitlFlight, TenNewtonLateralForceWithTheBodyLevel) {
  test::SitlHarness sitl;
  sitl.run("simulator start; tilt_allocator start; estimator start; omni_control start");
  Track track;
  hover_and(sitl, 10.0, track, [&](int i) {
    if (i == 0) sitl.run("simulator push 0 10 0 0");
  });
  std::printf("10 N lateral push: hold RMSE %.4f m (3..10 s after the step), max tilt %.3f deg, final offset %.4f m\n",
              track.rmse(), track.max_tilt * 180.0 / M_PI, (track.last - Eigen::Vector3d(0, 0, -1.5)).norm());
  EXPECT_LT(track.max_tilt, 1.0 * M_PI / 180.0);
  EXPECT_LT(track.rmse(), 0.05);
  EXPECT_LT((track.last - Eigen::Vector3d(0, 0, -1.5)).norm(), 0.01);  // the integrator takes the push
}
