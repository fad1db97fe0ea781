// Flight scenarios in lockstep: the real modules, the simulated vehicle, pass/fail metrics.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

#include "SitlHarness.hpp"
#include "uorb/Publication.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/topics/tilt_allocator_status.hpp"
#include "uorb/topics/trajectory_setpoint.hpp"
#include "uorb/topics/vehicle_control_mode.hpp"
#include "uorb/topics/vehicle_odometry.hpp"

using namespace omnindt;

namespace {

// Stands in for the commander and the flight mode manager: arms and streams a setpoint.
class Pilot {
 public:
  void arm() {
    vehicle_control_mode_s m{};
    m.timestamp = hrt_absolute_time();
    m.flag_armed = true;
    m.flag_control_position_enabled = m.flag_control_velocity_enabled = m.flag_control_attitude_enabled = true;
    m.flag_control_rates_enabled = m.flag_control_allocation_enabled = true;
    mode_pub_.publish(m);
  }
  void goto_position(double n, double e, double d, double yaw = 0.0) {
    trajectory_setpoint_s t{};
    t.timestamp = hrt_absolute_time();
    t.position[0] = static_cast<float>(n);
    t.position[1] = static_cast<float>(e);
    t.position[2] = static_cast<float>(d);
    for (int k = 0; k < 3; ++k) t.velocity[k] = t.acceleration[k] = t.jerk[k] = NAN;
    t.yaw = static_cast<float>(yaw);
    t.yawspeed = NAN;
    traj_pub_.publish(t);
  }

 private:
  uORB::Publication<vehicle_control_mode_s> mode_pub_{ORB_ID(vehicle_control_mode)};
  uORB::Publication<trajectory_setpoint_s> traj_pub_{ORB_ID(trajectory_setpoint)};
};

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
