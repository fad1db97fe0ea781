// Flight scenarios in lockstep with the image as it boots: holding pitched and pushing sideways,
// the things only a fully actuated vehicle can do. Metrics on ground truth from the flight log.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>

#include "Scenario.hpp"
#include "uorb/Publication.hpp"
#include "uorb/topics/vehicle_attitude_setpoint.hpp"

using namespace omnindt;
using test::FlightLog;
using test::Series;

namespace {

struct HoldFigures {
  double rmse{NAN};      // position against where it held when the condition started (m)
  double max_tilt{NAN};  // largest angle between body z and the vertical (rad)
  double final_offset{NAN};
  Eigen::Quaterniond final_attitude{Eigen::Quaterniond::Identity()};
};

// Truth from the log over [t0, t1): position against the hold point at t0.
HoldFigures holdFigures(const FlightLog &log, double t0, double t1) {
  HoldFigures f;
  const char *gt = "vehicle_ground_truth_odometry";
  Series p[3], q[4];
  for (int k = 0; k < 3; ++k) p[k] = log.series(gt, "position[" + std::to_string(k) + "]");
  for (int k = 0; k < 4; ++k) q[k] = log.series(gt, "q[" + std::to_string(k) + "]");
  const Eigen::Vector3d hold(log.series("trajectory_setpoint", "position[0]").at(t0),
                             log.series("trajectory_setpoint", "position[1]").at(t0),
                             log.series("trajectory_setpoint", "position[2]").at(t0));
  double sum_sq = 0;
  int n = 0;
  f.max_tilt = 0;
  for (size_t i = 0; i < p[0].size(); ++i) {
    if (p[0].t[i] < t0 || p[0].t[i] >= t1) continue;
    const Eigen::Vector3d pos(p[0].v[i], p[1].v[i], p[2].v[i]);
    sum_sq += (pos - hold).squaredNorm();
    ++n;
    const Eigen::Quaterniond att(q[0].v[i], q[1].v[i], q[2].v[i], q[3].v[i]);
    const Eigen::Vector3d up = att * Eigen::Vector3d(0, 0, -1);
    f.max_tilt = std::max(f.max_tilt, std::acos(std::clamp(-up.z(), -1.0, 1.0)));
    f.final_offset = (pos - hold).norm();
    f.final_attitude = att;
  }
  f.rmse = n > 0 ? std::sqrt(sum_sq / n) : test::kNaN;
  return f;
}

}  // namespace

class PitchedHold : public ::testing::TestWithParam<double> {};

TEST_P(PitchedHold, HoldsPositionWhilePitched) {
  test::SitlHarness sitl;
  uORB::Publication<vehicle_attitude_setpoint_s> att_pub{ORB_ID(vehicle_attitude_setpoint)};
  const double pitch = GetParam() * M_PI / 180.0;
  const Eigen::Quaterniond q(Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()));
  const FlightLog log = test::flyScenario(sitl, "takeoff_hold.scenario", 20.0, [&](double t) {
    if (t < 8.0) return;
    vehicle_attitude_setpoint_s a{};
    a.timestamp = hrt_absolute_time();
    a.q_d[0] = static_cast<float>(q.w());
    a.q_d[1] = static_cast<float>(q.x());
    a.q_d[2] = static_cast<float>(q.y());
    a.q_d[3] = static_cast<float>(q.z());
    att_pub.publish(a);
  });
  const HoldFigures f = holdFigures(log, 11.0, 20.0);  // 3 s after the pitch command
  std::printf("pitch %+.0f deg: hold RMSE %.4f m, attitude error %.3f deg\n", GetParam(), f.rmse,
              f.final_attitude.angularDistance(q) * 180.0 / M_PI);
  EXPECT_LT(f.rmse, 0.03);
  EXPECT_LT(f.final_attitude.angularDistance(q), 1.0 * M_PI / 180.0);
}
INSTANTIATE_TEST_SUITE_P(PlusMinusTwenty, PitchedHold, ::testing::Values(20.0, -20.0));

TEST(SitlFlight, TenNewtonLateralForceWithTheBodyLevel) {
  test::SitlHarness sitl;
  const FlightLog log = test::flyScenario(sitl, "takeoff_hold.scenario", 20.0, [&](double t) {
    if (std::fabs(t - 8.0) < 1e-6) sitl.run("simulator push 0 10 0 0");
  });
  const HoldFigures f = holdFigures(log, 11.0, 20.0);  // 3 s after the push started
  std::printf("10 N lateral push: hold RMSE %.4f m (3..12 s after the step), max tilt %.3f deg, final offset %.4f m\n",
              f.rmse, f.max_tilt * 180.0 / M_PI, f.final_offset);
  EXPECT_LT(f.max_tilt, 1.0 * M_PI / 180.0);
  EXPECT_LT(f.rmse, 0.05);
  EXPECT_LT(f.final_offset, 0.01);  // the integrator takes the push
}
