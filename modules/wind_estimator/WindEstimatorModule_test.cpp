// Functional tests: wind_estimator on the real bus, in lockstep. The test plays the EKF (odometry
// + local position at 1 kHz), the allocator (the rotors' force at 500 Hz), the arm and the
// commander for a vehicle hovering in a steady wind with yaw: the rotors push against the drag.
#include "WindEstimatorModule.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "support/FunctionalTest.hpp"

using namespace omnindt;
using namespace time_literals;

namespace {

constexpr double kMass = 6.4;

class WindEstimatorModuleTest : public test::FunctionalTest {
 protected:
  void SetUp() override {
    FunctionalTest::SetUp();
    advance(1_s);
    // The airframe's drag (ROMFS 4100): 0.25 N/(m/s) linear, 0.15 N/(m/s)^2 quadratic.
    set_param("EKF2_MCOEF", 0.25 / kMass);
    set_param("EKF2_BCOEF_X", 1.225 * kMass / 0.3);
    set_param("EKF2_BCOEF_Y", 1.225 * kMass / 0.3);
    set_param("VEH_MASS", kMass);
    module_ = std::make_unique<WindEstimatorModule>();
    const Status started = module_->init();
    ASSERT_TRUE(started) << started.error();
  }
  void TearDown() override {
    module_.reset();
    FunctionalTest::TearDown();
  }

  // Hovers still for `seconds` in wind_ (NED); the rotors hold the drag, the wall pushes
  // wall_force_ (NED, unknown to the estimator) and arm_status says loaded_.
  void hover(double seconds) {
    const Eigen::Quaterniond q(Eigen::AngleAxisd(yaw_, Eigen::Vector3d::UnitZ()));
    const Eigen::Vector3d v_air = q.conjugate() * (-wind_);
    const Eigen::Vector3d drag = -(0.25 * v_air + 0.15 * v_air.cwiseAbs().cwiseProduct(v_air));
    const Eigen::Vector3d weight_body = q.conjugate() * Eigen::Vector3d(0, 0, kMass * 9.80665);
    const Eigen::Vector3d wall_body = q.conjugate() * wall_force_;
    const Eigen::Vector3d rotors = -(drag + weight_body + wall_body);  // still: forces balance
    const int steps = static_cast<int>(seconds * 1000.0 + 0.5);
    for (int k = 0; k < steps; ++k) {
      const hrt_abstime now = hrt_absolute_time();
      if (k % 100 == 0) {
        vehicle_status_s vs{};
        vs.timestamp = now;
        vs.arming_state = vehicle_status_s::ARMING_STATE_ARMED;
        vs.landed = landed_;
        status_pub_.publish(vs);
      }
      if (k % 2 == 0) {
        tilt_allocator_status_s a{};
        a.timestamp = now;
        for (int i = 0; i < 3; ++i) a.wrench_achieved[i] = static_cast<float>(rotors(i));
        alloc_pub_.publish(a);
        arm_status_s arm{};
        arm.timestamp = now;
        arm.contact = loaded_;
        arm.contact_force = loaded_ ? 3.5f : 0.f;
        arm_pub_.publish(arm);
      }
      vehicle_local_position_s lp{};
      lp.timestamp = lp.timestamp_sample = now;
      // Still: the kinematic acceleration is zero.
      lp.ax = nan_acc_ ? std::numeric_limits<float>::quiet_NaN() : 0.f;
      lp_pub_.publish(lp);
      vehicle_odometry_s o{};
      o.timestamp = o.timestamp_sample = now;
      o.pose_frame = vehicle_odometry_s::POSE_FRAME_NED;
      o.velocity_frame = vehicle_odometry_s::VELOCITY_FRAME_NED;
      o.q[0] = static_cast<float>(q.w());
      o.q[3] = static_cast<float>(q.z());
      odom_pub_.publish(o);
      advance(1000);
      wind_s w{};
      if (wind_sub_.update(&w)) {
        ++published_;
        last_ = w;
        if (w.source == wind_s::SOURCE_DRAG) {
          all_finite_ = all_finite_ && std::isfinite(w.windspeed_north) && std::isfinite(w.windspeed_east) &&
                        std::isfinite(w.variance_north) && std::isfinite(w.variance_east);
        }
      }
    }
  }

  std::unique_ptr<WindEstimatorModule> module_;
  Eigen::Vector3d wind_{Eigen::Vector3d::Zero()}, wall_force_{Eigen::Vector3d::Zero()};
  double yaw_{0.9};
  bool landed_{false}, loaded_{false}, nan_acc_{false}, all_finite_{true};
  int published_{0};
  wind_s last_{};
  uORB::Publication<vehicle_status_s> status_pub_{ORB_ID(vehicle_status)};
  uORB::Publication<tilt_allocator_status_s> alloc_pub_{ORB_ID(tilt_allocator_status)};
  uORB::Publication<arm_status_s> arm_pub_{ORB_ID(arm_status)};
  uORB::Publication<vehicle_local_position_s> lp_pub_{ORB_ID(vehicle_local_position)};
  uORB::Publication<vehicle_odometry_s> odom_pub_{ORB_ID(vehicle_odometry)};
  uORB::Subscription wind_sub_{ORB_ID(wind)};
};

}  // namespace

TEST_F(WindEstimatorModuleTest, SteadyWindIsPublishedAtTenHertzWithTheAirframesDrag) {
  wind_ = Eigen::Vector3d(-3.0, 4.0, 0.0);  // 5 m/s
  hover(20.0);
  EXPECT_NEAR(published_, 200, 3);
  EXPECT_EQ(last_.source, wind_s::SOURCE_DRAG);
  EXPECT_FALSE(last_.frozen);
  EXPECT_NEAR(last_.windspeed_north, -3.0, 0.1);
  EXPECT_NEAR(last_.windspeed_east, 4.0, 0.1);
  EXPECT_GT(last_.variance_north, 0.f);
  EXPECT_LT(last_.variance_north, 0.1f);
  EXPECT_TRUE(all_finite_);
}

TEST_F(WindEstimatorModuleTest, OnTheGroundNothingIsEstimatedAndTheTopicSaysSo) {
  landed_ = true;
  wind_ = Eigen::Vector3d(5.0, 0.0, 0.0);
  hover(3.0);
  EXPECT_GT(published_, 20);
  EXPECT_EQ(last_.source, wind_s::SOURCE_NONE);
  EXPECT_TRUE(std::isnan(last_.windspeed_north));
  EXPECT_TRUE(last_.frozen);
}

TEST_F(WindEstimatorModuleTest, WhileTheProbeIsLoadedTheWallForceIsNotWind) {
  wind_ = Eigen::Vector3d(2.0, 0.0, 0.0);
  hover(15.0);
  const float before = last_.windspeed_north, var_before = last_.variance_north;
  // The probe pushes 3.5 N on a wall ahead of the vehicle: the rotors hold it too.
  loaded_ = true;
  wall_force_ = -3.5 * (Eigen::AngleAxisd(yaw_, Eigen::Vector3d::UnitZ()) * Eigen::Vector3d::UnitX());
  hover(10.0);
  EXPECT_TRUE(last_.frozen);
  EXPECT_FLOAT_EQ(last_.windspeed_north, before);
  EXPECT_GT(last_.variance_north, 5.f * var_before);
  // Unloaded: fused again after the hold-off, back on the wind.
  loaded_ = false;
  wall_force_.setZero();
  hover(10.0);
  EXPECT_FALSE(last_.frozen);
  EXPECT_NEAR(last_.windspeed_north, 2.0, 0.15);
}

TEST_F(WindEstimatorModuleTest, NonFiniteInputIsSkippedAndNeverReachesTheTopic) {
  wind_ = Eigen::Vector3d(0.0, 3.0, 0.0);
  hover(10.0);
  const float east = last_.windspeed_east;
  nan_acc_ = true;  // the EKF's acceleration goes NaN: every update skipped
  hover(5.0);
  EXPECT_TRUE(all_finite_);
  EXPECT_TRUE(last_.frozen);
  EXPECT_FLOAT_EQ(last_.windspeed_east, east);
  EXPECT_GT(module_->estimator().estimate().skipped, 100u);
  nan_acc_ = false;
}

TEST_F(WindEstimatorModuleTest, EachDragParameterIsReadFromItsOwnKey) {
  yaw_ = 0.0;
  wind_ = Eigen::Vector3d(3.0, 3.0, 0.0);  // body x = north, body y = east
  hover(10.0);
  ASSERT_NEAR(last_.windspeed_north, 3.0, 0.1);
  ASSERT_NEAR(last_.windspeed_east, 3.0, 0.1);
  // A stiffer quadratic term along body x only: the same force is less wind along north only.
  set_param("EKF2_BCOEF_X", 1.225 * kMass / 0.6);
  hover(10.0);
  EXPECT_LT(last_.windspeed_north, 2.7);
  EXPECT_NEAR(last_.windspeed_east, 3.0, 0.1);
  set_param("EKF2_BCOEF_Y", 1.225 * kMass / 0.6);
  hover(10.0);
  EXPECT_LT(last_.windspeed_east, 2.7);
  // More linear drag: the same force is less wind.
  const float north = last_.windspeed_north;
  set_param("EKF2_MCOEF", 2.0 * 0.25 / kMass);
  hover(10.0);
  EXPECT_LT(last_.windspeed_north, north - 0.1f);
  set_param("EKF2_DRAG_CTRL", 0);
  hover(0.5);
  const int count = published_;
  hover(1.0);
  EXPECT_EQ(published_, count);  // off: no wind topic
}
