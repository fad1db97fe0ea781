// Functional tests: the estimator module on the real bus, in lockstep. The test plays a hovering
// vehicle: sensor_combined at 1 kHz (bias + noise) and vehicle_visual_odometry at 30 Hz, each
// sample published 40 ms after it was taken.
#include "Estimator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <limits>
#include <random>

#include "support/FunctionalTest.hpp"

using namespace omnindt;
using namespace time_literals;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

class EstimatorModuleTest : public test::FunctionalTest {
 protected:
  void SetUp() override {
    FunctionalTest::SetUp();
    advance(1_s);  // a clock that does not start at 0, like a booted system
    module_ = std::make_unique<Estimator>();
    const Status started = module_->init();
    ASSERT_TRUE(started) << started.error();
  }
  void TearDown() override {
    module_.reset();
    FunctionalTest::TearDown();
  }

  // Runs `seconds` of hover at pos_ with yaw_; vision unless `vision` is false.
  void fly(double seconds, bool vision = true, bool nan_imu_every_100 = false) {
    const Eigen::Quaterniond q(Eigen::AngleAxisd(yaw_, Eigen::Vector3d::UnitZ()));
    const int steps = static_cast<int>(seconds * 1000.0 + 0.5);
    for (int k = 0; k < steps; ++k) {
      const hrt_abstime now = hrt_absolute_time();
      sensor_combined_s imu{};
      imu.timestamp = now;
      const Eigen::Vector3d f = q.conjugate() * Eigen::Vector3d(0, 0, -9.80665);
      for (int i = 0; i < 3; ++i) {
        imu.gyro_rad[i] = static_cast<float>(0.004 * (i + 1) + 0.01 * n_(rng_));
        imu.accelerometer_m_s2[i] = static_cast<float>(f(i) + 0.05 + 0.1 * n_(rng_));
      }
      imu.gyro_integral_dt = imu.accelerometer_integral_dt = 1000;
      if (nan_imu_every_100 && ++imu_count_ % 100 == 50) {
        imu.gyro_rad[1] = kNaN;
        ++bad_imu_;
      }
      imu_pub_.publish(imu);

      if (now >= next_vision_) {
        vehicle_odometry_s ev{};
        ev.timestamp_sample = now;
        ev.pose_frame = vehicle_odometry_s::POSE_FRAME_NED;
        ev.velocity_frame = vehicle_odometry_s::VELOCITY_FRAME_NED;
        for (int i = 0; i < 3; ++i) {
          ev.position[i] = static_cast<float>(pos_(i) + 0.005 * n_(rng_));
          ev.velocity[i] = static_cast<float>(0.02 * n_(rng_));
          ev.position_variance[i] = 2.5e-5f;
          ev.orientation_variance[i] = 2.5e-5f;
          ev.velocity_variance[i] = 4e-4f;
          ev.angular_velocity[i] = kNaN;
        }
        ev.q[0] = static_cast<float>(q.w());
        ev.q[1] = static_cast<float>(q.x());
        ev.q[2] = static_cast<float>(q.y());
        ev.q[3] = static_cast<float>(q.z());
        ev.reset_counter = ev_reset_counter_;
        if (vision) in_flight_.push_back(ev);
        next_vision_ = now + 33333;
      }
      while (!in_flight_.empty() && in_flight_.front().timestamp_sample + 40000 <= now) {
        vehicle_odometry_s ev = in_flight_.front();
        in_flight_.pop_front();
        ev.timestamp = now;
        vision_pub_.publish(ev);
      }
      advance(1000);
      check_finite();
    }
  }
  void check_finite() {
    vehicle_local_position_s lp{};
    if (!lp_sub_.copy(&lp)) return;
    const float v[] = {lp.x, lp.y, lp.z, lp.vx, lp.vy, lp.vz, lp.ax, lp.ay, lp.az, lp.heading, lp.eph, lp.epv, lp.evh, lp.evv};
    for (float x : v) all_finite_ = all_finite_ && std::isfinite(x);
  }
  template <typename T>
  T get(uORB::Subscription &sub) {
    T msg{};
    EXPECT_TRUE(sub.copy(&msg));
    return msg;
  }

  std::unique_ptr<Estimator> module_;
  Eigen::Vector3d pos_{1.0, -2.0, -1.5};
  double yaw_{0.8};
  std::uint8_t ev_reset_counter_{0};
  hrt_abstime next_vision_{0};
  std::deque<vehicle_odometry_s> in_flight_;
  std::mt19937 rng_{11};
  std::normal_distribution<double> n_{0.0, 1.0};
  int imu_count_{0}, bad_imu_{0};
  bool all_finite_{true};
  uORB::Publication<sensor_combined_s> imu_pub_{ORB_ID(sensor_combined)};
  uORB::Publication<vehicle_odometry_s> vision_pub_{ORB_ID(vehicle_visual_odometry)};
  uORB::Subscription lp_sub_{ORB_ID(vehicle_local_position)};
  uORB::Subscription att_sub_{ORB_ID(vehicle_attitude)};
  uORB::Subscription odom_sub_{ORB_ID(vehicle_odometry)};
  uORB::Subscription rate_sub_{ORB_ID(vehicle_angular_velocity)};
  uORB::Subscription status_sub_{ORB_ID(estimator_status)};
};

}  // namespace

TEST_F(EstimatorModuleTest, ConvergesAndFillsEveryOutputTopic) {
  fly(0.05);
  EXPECT_FALSE(get<vehicle_local_position_s>(lp_sub_).xy_valid);  // nothing fused yet
  fly(10.0);
  const auto lp = get<vehicle_local_position_s>(lp_sub_);
  const auto att = get<vehicle_attitude_s>(att_sub_);
  const auto odom = get<vehicle_odometry_s>(odom_sub_);
  const auto rate = get<vehicle_angular_velocity_s>(rate_sub_);
  const auto st = get<estimator_status_s>(status_sub_);
  EXPECT_TRUE(all_finite_);
  EXPECT_TRUE(lp.xy_valid && lp.z_valid && lp.v_xy_valid && lp.v_z_valid);
  EXPECT_FALSE(lp.dead_reckoning);
  EXPECT_NEAR(lp.x, 1.0f, 0.01f);
  EXPECT_NEAR(lp.y, -2.0f, 0.01f);
  EXPECT_NEAR(lp.z, -1.5f, 0.01f);
  EXPECT_NEAR(lp.vx, 0.f, 0.02f);
  EXPECT_NEAR(lp.heading, 0.8f, 0.01f);
  EXPECT_NEAR(lp.az, 0.f, 0.5f);  // kinematic acceleration, gravity removed
  EXPECT_GT(lp.eph, 0.f);
  EXPECT_LT(lp.eph, 0.01f);
  EXPECT_GT(lp.timestamp_sample, 0u);
  EXPECT_NEAR(std::abs(att.q[0]), std::cos(0.4), 0.005);
  EXPECT_NEAR(std::abs(att.q[3]), std::sin(0.4), 0.005);
  EXPECT_EQ(odom.pose_frame, vehicle_odometry_s::POSE_FRAME_NED);
  EXPECT_EQ(odom.velocity_frame, vehicle_odometry_s::VELOCITY_FRAME_NED);
  EXPECT_NEAR(odom.position[0], 1.0f, 0.01f);
  EXPECT_GT(odom.position_variance[0], 0.f);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(rate.xyz[i], 0.f, 0.04f) << i;  // gyro bias 4/8/12 mrad/s removed
    EXPECT_NEAR(st.gyro_bias[i], 0.004f * static_cast<float>(i + 1), 1.5e-3f) << i;
  }
  EXPECT_TRUE(st.aligned);
  EXPECT_FALSE(st.vision_lost);
  EXPECT_GT(st.ev_fused_count, 280u);
  EXPECT_EQ(st.ev_pos_rejected_count, 0u);
  EXPECT_EQ(st.pos_reset_counter, 1u);  // the alignment
  EXPECT_NEAR(static_cast<double>(st.ev_delay_us), 40000.0, 1000.0);
  EXPECT_LT(st.time_since_ev_fused_us, 100000u);
  EXPECT_NEAR(static_cast<double>(lp.timestamp_sample - st.fusion_horizon_us), 60000.0, 1000.0);  // EKF_DELAY_MAX
}

TEST_F(EstimatorModuleTest, VisionLossIsFlaggedThenPositionInvalidAndRecovers) {
  fly(5.0);
  ASSERT_FALSE(get<estimator_status_s>(status_sub_).vision_lost);
  const hrt_abstime last_sample = hrt_absolute_time() - 40000;  // last sample in flight lands
  fly(0.2, false);
  auto st = get<estimator_status_s>(status_sub_);
  EXPECT_TRUE(st.vision_lost);
  EXPECT_TRUE(st.dead_reckoning);
  EXPECT_LE(st.time_since_ev_fused_us, 200000u + (hrt_absolute_time() - last_sample));
  EXPECT_TRUE(get<vehicle_local_position_s>(lp_sub_).xy_valid);  // still within EKF_NOAID_T
  fly(1.0, false);
  auto lp = get<vehicle_local_position_s>(lp_sub_);
  EXPECT_FALSE(lp.xy_valid);
  EXPECT_FALSE(lp.v_xy_valid);
  EXPECT_TRUE(lp.dead_reckoning);
  fly(1.0);
  lp = get<vehicle_local_position_s>(lp_sub_);
  EXPECT_TRUE(lp.xy_valid);
  EXPECT_NEAR(lp.x, 1.0f, 0.05f);
  EXPECT_TRUE(all_finite_);
}

TEST_F(EstimatorModuleTest, NonFiniteImuIsSkippedAndCounted) {
  fly(3.0, true, true);
  const auto st = get<estimator_status_s>(status_sub_);
  EXPECT_EQ(st.imu_rejected_count, static_cast<std::uint32_t>(bad_imu_));
  EXPECT_GE(bad_imu_, 29);
  EXPECT_TRUE(all_finite_);
  EXPECT_NEAR(get<vehicle_local_position_s>(lp_sub_).x, 1.0f, 0.02f);
}

TEST_F(EstimatorModuleTest, FeedResetCounterResetsPositionAndOutputsCounters) {
  fly(3.0);
  const auto before = get<vehicle_local_position_s>(lp_sub_);
  pos_ += Eigen::Vector3d(4.0, 0.0, 0.0);
  ++ev_reset_counter_;
  fly(0.5);
  const auto lp = get<vehicle_local_position_s>(lp_sub_);
  const auto att = get<vehicle_attitude_s>(att_sub_);
  const auto st = get<estimator_status_s>(status_sub_);
  EXPECT_EQ(lp.xy_reset_counter, static_cast<std::uint8_t>(before.xy_reset_counter + 1));
  EXPECT_EQ(att.quat_reset_counter, 2u);
  EXPECT_EQ(st.ev_reset_counter, 1u);
  EXPECT_NEAR(st.pos_reset_delta[0], 4.0f, 0.05f);
  EXPECT_NEAR(lp.x, 5.0f, 0.02f);
  EXPECT_EQ(st.ev_pos_rejected_count, 0u);
}

TEST_F(EstimatorModuleTest, ValidityTimeoutParameterAppliesAtRunTime) {
  set_param("EKF_NOAID_T", 0.3);
  fly(3.0);
  fly(0.45, false);  // 40 ms in flight + horizon: last sample fused > 0.3 s ago
  EXPECT_FALSE(get<vehicle_local_position_s>(lp_sub_).xy_valid);
}
