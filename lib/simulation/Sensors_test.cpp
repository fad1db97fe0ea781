#include "simulation/Imu.hpp"
#include "simulation/VehicleModel.hpp"
#include "simulation/VisualOdometry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <vector>

namespace omnindt::sim {
namespace {

ImuParams quietImu() {
  ImuParams p;
  p.gyro = ImuAxisNoise{};
  p.accel = ImuAxisNoise{};
  return p;
}

TEST(Imu, AtRestReadsGravityReactionPlusBias) {
  VehicleModel sim(makeReferenceOcta());
  sim.reset(sim.restingState(0.0, 0.0, 1.0));
  ImuParams p;
  p.rate_hz = 400.0;
  p.gyro.bias_random_walk = 0.0;
  p.accel.bias_random_walk = 0.0;
  p.gyro.constant_bias = {0.01, -0.02, 0.005};
  p.accel.constant_bias = {0.1, 0.0, -0.2};
  ImuModel imu(p);
  Eigen::Vector3d sum_g = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_a = Eigen::Vector3d::Zero();
  int n = 0;
  ImuSample s;
  for (int k = 0; k < 10000; ++k) {
    sim.step(ActuatorCommand{});
    if (imu.update(sim.truth(), s)) {
      sum_g += s.gyro_rad_s;
      sum_a += s.accel_m_s2;
      ++n;
    }
  }
  EXPECT_EQ(n, 4000);
  // σ per sample: 3.4e-4·√400 = 6.8e-3 rad/s, 4e-3·√400 = 0.08 m/s²; mean of 4000: /63.
  const Eigen::Vector3d mean_g = sum_g / n;
  const Eigen::Vector3d mean_a = sum_a / n;
  EXPECT_LT((mean_g - p.gyro.constant_bias).cwiseAbs().maxCoeff(), 4.0 * 6.8e-3 / std::sqrt(n));
  EXPECT_LT((mean_a - (Eigen::Vector3d(0, 0, -9.80665) + p.accel.constant_bias)).cwiseAbs().maxCoeff(),
            4.0 * 0.08 / std::sqrt(n));
}

TEST(Imu, WhiteNoiseAndBiasRandomWalkHaveConfiguredMagnitudes) {
  VehicleTruth truth;  // at rest in free space: zero readings apart from errors
  ImuParams p = quietImu();
  p.rate_hz = 1000.0;
  p.gyro.noise_density = 1e-3;
  p.accel.bias_random_walk = 0.02;
  ImuModel imu(p);
  ImuSample s;
  double sum_sq_g = 0.0;
  double sum_sq_da = 0.0;
  double prev_a = 0.0;
  const int n = 50000;
  for (int k = 0; k < n; ++k) {
    truth.time_us = 1000u * static_cast<std::uint64_t>(k);
    ASSERT_TRUE(imu.update(truth, s));
    sum_sq_g += s.gyro_rad_s.x() * s.gyro_rad_s.x();
    if (k > 0) sum_sq_da += (s.accel_m_s2.y() - prev_a) * (s.accel_m_s2.y() - prev_a);
    prev_a = s.accel_m_s2.y();
  }
  EXPECT_NEAR(std::sqrt(sum_sq_g / n), 1e-3 * std::sqrt(1000.0), 0.03 * 1e-3 * std::sqrt(1000.0));
  EXPECT_NEAR(std::sqrt(sum_sq_da / (n - 1)), 0.02 * std::sqrt(1e-3), 0.03 * 0.02 * std::sqrt(1e-3));
  EXPECT_NEAR(imu.accelBias().y(), s.accel_m_s2.y(), 1e-15);  // reading = bias without white noise
}

TEST(Imu, SamplesOnItsRateGridAndIsDeterministic) {
  VehicleModel sim(makeReferenceOcta());
  sim.reset(sim.restingState());
  ImuParams p;
  p.rate_hz = 250.0;
  ImuModel a(p);
  ImuModel b(p);
  p.seed = 99;
  ImuModel c(p);
  ImuSample sa, sb, sc;
  std::vector<std::uint64_t> stamps;
  bool differs = false;
  for (int k = 0; k < 1000; ++k) {
    sim.step(ActuatorCommand{});
    const bool ra = a.update(sim.truth(), sa);
    ASSERT_EQ(ra, b.update(sim.truth(), sb));
    c.update(sim.truth(), sc);
    if (ra) {
      stamps.push_back(sa.timestamp_us);
      ASSERT_EQ(sa.gyro_rad_s, sb.gyro_rad_s);
      ASSERT_EQ(sa.accel_m_s2, sb.accel_m_s2);
      differs = differs || sa.accel_m_s2 != sc.accel_m_s2;
    }
  }
  EXPECT_TRUE(differs);
  ASSERT_EQ(stamps.size(), 250u);
  for (std::size_t i = 1; i < stamps.size(); ++i) EXPECT_EQ(stamps[i] - stamps[i - 1], 4000u);
}

TEST(Imu, ClipsToSensorRange) {
  VehicleTruth truth;
  truth.body.angular_velocity_rad_s = {100.0, -100.0, 1.0};
  truth.specific_force_body_m_s2 = {0.0, 0.0, -500.0};
  ImuParams p = quietImu();
  p.gyro.range = 34.9;
  p.accel.range = 156.9;
  ImuModel imu(p);
  ImuSample s;
  ASSERT_TRUE(imu.update(truth, s));
  EXPECT_EQ(s.gyro_rad_s, Eigen::Vector3d(34.9, -34.9, 1.0));
  EXPECT_EQ(s.accel_m_s2.z(), -156.9);
}

// A vehicle moving along a curve (lateral and yaw) so that latency errors show up in content.
struct MovingVehicle {
  VehicleModel sim;
  std::map<std::uint64_t, RigidBodyState> history;
  MovingVehicle() : sim(airborne()) {
    RigidBodyState s0;
    s0.position_m = {0.0, 0.0, -20.0};
    s0.velocity_m_s = {2.0, -1.0, 0.0};
    s0.angular_velocity_rad_s = {0.0, 0.0, 0.8};
    sim.reset(s0);
    ExternalWrench w;
    w.force_n = {0.0, 6.4, 0.0};  // 1 m/s² east
    sim.setExternalWrench(0, w);
    history[0] = sim.truth().body;
  }
  static VehicleParams airborne() {
    VehicleParams p = makeReferenceOcta();
    p.ground.enabled = false;
    p.gravity_m_s2 = 0.0;
    return p;
  }
  void step() {
    sim.step(ActuatorCommand{});
    history[sim.timeUs()] = sim.truth().body;
  }
};

TEST(VisualOdometry, DeliversLatencyLaterWithTheTruthOfItsSampleTime) {
  MovingVehicle v;
  VisualOdometryParams p;
  p.position_sigma_m = p.attitude_sigma_rad = p.velocity_sigma_m_s = p.angular_velocity_sigma_rad_s = 0.0;
  p.latency_s = 0.040;
  VisualOdometryModel odo(p);
  OdometrySample s;
  int delivered = 0;
  for (int k = 0; k < 3000; ++k) {
    v.step();
    if (!odo.update(v.sim.truth(), s)) continue;
    ++delivered;
    ASSERT_EQ(s.timestamp_us, v.sim.timeUs());
    ASSERT_EQ(s.timestamp_us - s.timestamp_sample_us, 40000u);
    const RigidBodyState& then = v.history.at(s.timestamp_sample_us);
    ASSERT_EQ(s.position_ned_m, then.position_m);
    ASSERT_EQ(s.velocity_ned_m_s, then.velocity_m_s);
    ASSERT_LT(s.attitude.angularDistance(then.attitude), 1e-12);
    // And it is not the current truth (the vehicle moved in 40 ms).
    ASSERT_GT((s.position_ned_m - v.sim.truth().body.position_m).norm(), 0.05);
  }
  EXPECT_NEAR(delivered, 90, 1);  // 30 Hz for 3 s, minus the last in flight
}

TEST(VisualOdometry, NoiseHasConfiguredSigmaAndSameSeedRepeats) {
  MovingVehicle v;
  VisualOdometryParams p;
  p.position_sigma_m = 0.01;
  p.attitude_sigma_rad = 0.02;
  p.velocity_sigma_m_s = 0.05;
  VisualOdometryModel odo(p);
  VisualOdometryModel twin(p);
  OdometrySample s, t;
  double sp = 0.0, sq = 0.0, sv = 0.0;
  int n = 0;
  for (int k = 0; k < 200000; ++k) {
    v.step();
    const bool got = odo.update(v.sim.truth(), s);
    ASSERT_EQ(got, twin.update(v.sim.truth(), t));
    if (!got) continue;
    ASSERT_EQ(s.position_ned_m, t.position_ned_m);
    const RigidBodyState& then = v.history.at(s.timestamp_sample_us);
    sp += (s.position_ned_m - then.position_m).squaredNorm();
    sv += (s.velocity_ned_m_s - then.velocity_m_s).squaredNorm();
    const double a = s.attitude.angularDistance(then.attitude);
    sq += a * a;
    ++n;
  }
  ASSERT_GT(n, 5000);
  EXPECT_NEAR(std::sqrt(sp / (3 * n)), 0.01, 0.0005);
  EXPECT_NEAR(std::sqrt(sv / (3 * n)), 0.05, 0.0025);
  EXPECT_NEAR(std::sqrt(sq / (3 * n)), 0.02, 0.001);  // |δθ|² sums three axes
  EXPECT_EQ(s.position_variance.x(), 1e-4);
}

TEST(VisualOdometry, ScheduledDropoutDeliversNothingTakenInTheWindow) {
  MovingVehicle v;
  VisualOdometryParams p;
  p.dropouts.push_back(DropoutWindow{1.0, 1.5});
  VisualOdometryModel odo(p);
  OdometrySample s;
  std::vector<OdometrySample> got;
  for (int k = 0; k < 3000; ++k) {
    v.step();
    if (odo.update(v.sim.truth(), s)) got.push_back(s);
  }
  std::uint64_t max_gap = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    const double t = 1e-6 * static_cast<double>(got[i].timestamp_sample_us);
    EXPECT_FALSE(t >= 1.0 && t < 1.5) << t;
    if (i > 0) max_gap = std::max(max_gap, got[i].timestamp_sample_us - got[i - 1].timestamp_sample_us);
  }
  EXPECT_GT(max_gap, 500000u);
  EXPECT_LT(max_gap, 500000u + 2 * 34000u);
  EXPECT_EQ(odo.samplesDropped(), 15u);  // 0.5 s at 30 Hz
  EXPECT_GT(got.back().timestamp_sample_us, 2'800'000u);  // it came back
}

TEST(VisualOdometry, RandomDropoutsAreSeededAndRoughlyAsFrequentAsConfigured) {
  auto run = [](std::uint64_t seed) {
    VehicleTruth truth;
    VisualOdometryParams p;
    p.random_dropout_rate_hz = 0.5;
    p.random_dropout_duration_s = 0.3;
    p.seed = seed;
    VisualOdometryModel odo(p);
    OdometrySample s;
    std::vector<std::uint64_t> stamps;
    for (int k = 0; k < 200000; ++k) {
      truth.time_us = 1000u * static_cast<std::uint64_t>(k);
      if (odo.update(truth, s)) stamps.push_back(s.timestamp_sample_us);
    }
    return std::make_pair(stamps, odo.samplesDropped() / static_cast<double>(odo.samplesTaken()));
  };
  const auto a = run(5);
  const auto b = run(5);
  const auto c = run(6);
  EXPECT_EQ(a.first, b.first);
  EXPECT_NE(a.first, c.first);
  // Lost fraction ≈ r·d / (1 + r·d) = 0.13 for Poisson onsets while tracking.
  EXPECT_GT(a.second, 0.08);
  EXPECT_LT(a.second, 0.18);
}

}  // namespace
}  // namespace omnindt::sim
