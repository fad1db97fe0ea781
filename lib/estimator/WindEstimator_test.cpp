// The wind estimator against a simulated flight with known wind: a fully actuated point mass
// held at a point by a PD law (its rotors push sideways, no tilt needed), a slight tilt and a
// non-trivial yaw, drag written in the simulator's form (N on the body axes: linear + quadratic),
// a noisy biased accelerometer, the arm's reaction (link motion, fed forward), gusts and a wall
// contact. The estimator sees only what the vehicle would: accelerometer, attitude, velocity,
// the rotors' force and the arm's feed-forward.
#include "estimator/WindEstimator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>

using namespace omnindt::estimator;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

constexpr double kMass = 6.4;
constexpr double kLinear = 0.25;     // N/(m/s), the body drag the "airframe" really has
constexpr double kQuadratic = 0.15;  // N/(m/s)²

// The same drag in PX4's coefficients (what the airframe file sets).
WindEstimatorConfig airframeConfig() {
  WindEstimatorConfig c;
  c.mass_kg = kMass;
  c.drag.mcoef_1_s = kLinear / kMass;
  c.drag.bcoef_x_kg_m2 = c.drag.bcoef_y_kg_m2 = c.drag.air_density_kg_m3 * kMass / (2.0 * kQuadratic);
  return c;
}

struct Flight {
  std::function<Vector3d(double)> wind = [](double) { return Vector3d::Zero(); };
  std::function<Vector3d(double)> arm_force = [](double) { return Vector3d::Zero(); };  // on the body, body FRD
  std::function<Vector3d(double)> wall_force = [](double) { return Vector3d::Zero(); };  // unknown to the estimator, NED
  std::function<bool(double)> probe_loaded = [](double) { return false; };
  bool feed_arm_forward{true};
  double yaw{0.7}, roll{0.03}, pitch{-0.02};
  double accel_noise{0.3};   // m/s² per 1 kHz sample (vibration)
  Vector3d accel_bias{0.02, -0.015, 0.05};  // what is left after the EKF's bias estimate
  double rotor_error{0.02};  // the rotors produce 2 % more than the allocator believes
  double duration{60.0};
  // Called at every estimator update with the time, the truth and the estimate.
  std::function<void(double, const Vector3d &, const WindEstimate &)> check;
};

WindEstimate fly(const Flight &f, WindEstimator &est) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Quaterniond q = Eigen::AngleAxisd(f.yaw, Vector3d::UnitZ()) * Eigen::AngleAxisd(f.pitch, Vector3d::UnitY()) *
                               Eigen::AngleAxisd(f.roll, Vector3d::UnitX());
  const Eigen::Matrix3d r = q.toRotationMatrix();
  Vector3d p = Vector3d::Zero(), v = Vector3d::Zero(), integral = Vector3d::Zero();
  const double dt = 0.001;
  Vector3d accel_sum = Vector3d::Zero(), rotor_sum = Vector3d::Zero();
  int samples = 0;
  const Vector3d g(0, 0, 9.80665);
  for (int k = 0; k < static_cast<int>(f.duration / dt); ++k) {
    const double t = k * dt;
    // The position loop commands the rotors (NED), what the allocator reports (body).
    integral += -p * dt;
    const Vector3d command_ned = kMass * (-4.0 * p - 4.0 * v + 2.0 * integral - g);
    const Vector3d rotor_body_cmd = r.transpose() * command_ned;
    const Vector3d rotor_body_true = (1.0 + f.rotor_error) * rotor_body_cmd;
    const Vector3d v_air = r.transpose() * (v - f.wind(t));
    const Vector3d drag_body = -(kLinear * v_air + kQuadratic * v_air.cwiseAbs().cwiseProduct(v_air));
    const Vector3d arm_body = f.arm_force(t);
    const Vector3d non_gravity_ned = r * (rotor_body_true + drag_body + arm_body) + f.wall_force(t);
    const Vector3d acc = non_gravity_ned / kMass + g;
    v += acc * dt;
    p += v * dt;
    const Vector3d specific = r.transpose() * non_gravity_ned / kMass;
    accel_sum += specific + f.accel_bias + f.accel_noise * Vector3d(n(rng), n(rng), n(rng));
    rotor_sum += rotor_body_cmd;
    if (++samples == 20) {  // 50 Hz updates, inputs averaged over the interval (as the module does)
      WindInput in;
      in.time_us = static_cast<std::uint64_t>((t + dt) * 1e6 + 0.5) + 1'000'000;
      in.specific_force_body = accel_sum / samples;
      in.attitude = q;
      in.velocity_ned = v;
      in.rotor_force_body = rotor_sum / samples;
      in.arm_force_body = f.feed_arm_forward ? arm_body : Vector3d::Zero();
      in.probe_loaded = f.probe_loaded(t);
      in.airborne = true;
      const WindEstimate &e = est.update(in);
      if (f.check) f.check(t, f.wind(t), e);
      accel_sum.setZero();
      rotor_sum.setZero();
      samples = 0;
    }
  }
  return est.estimate();
}

double worstErrorAfter(Flight f, double after, WindEstimator &est) {
  double worst = 0.0;
  f.check = [&](double t, const Vector3d &truth, const WindEstimate &e) {
    if (t > after) worst = std::max(worst, (e.wind_ne - truth.head<2>()).norm());
  };
  fly(f, est);
  return worst;
}

}  // namespace

TEST(DragModel, InversionIsExactAndTheSlopeIsTheDerivative) {
  const WindEstimatorConfig c = airframeConfig();
  for (int axis = 0; axis < 2; ++axis) {
    for (double v : {-12.0, -3.0, -0.2, 0.0, 1e-4, 0.5, 4.0, 9.0}) {
      const double s = c.drag.specificForce(axis, v);
      EXPECT_NEAR(c.drag.airVelocity(axis, s), v, 1e-9) << v;
      const double h = 1e-5;
      EXPECT_NEAR(c.drag.slope(axis, v), -(c.drag.specificForce(axis, v + h) - c.drag.specificForce(axis, v - h)) / (2 * h), 1e-6);
    }
    // The simulator's form: at 5 m/s, 0.25*5 + 0.15*25 = 5 N on 6.4 kg.
    EXPECT_NEAR(c.drag.specificForce(axis, 5.0), -5.0 / kMass, 1e-9);
  }
  DragModel linear_only = c.drag;
  linear_only.bcoef_x_kg_m2 = 0.0;
  EXPECT_NEAR(linear_only.airVelocity(0, -0.39), 0.39 / linear_only.mcoef_1_s, 1e-12);
}

TEST(WindEstimator, RefusesAnInvalidConfigAndKeepsTheOldOne) {
  WindEstimator est(airframeConfig());
  auto bad = [&](auto edit) {
    WindEstimatorConfig c = airframeConfig();
    edit(c);
    const omnindt::Status s = est.setConfig(c);
    EXPECT_FALSE(s);
    EXPECT_FALSE(s.error().empty());
  };
  bad([](WindEstimatorConfig &c) { c.mass_kg = 0; });
  bad([](WindEstimatorConfig &c) { c.drag.mcoef_1_s = 0; });
  bad([](WindEstimatorConfig &c) { c.drag.bcoef_x_kg_m2 = -1; });
  bad([](WindEstimatorConfig &c) { c.drag.bcoef_y_kg_m2 = std::numeric_limits<double>::quiet_NaN(); });
  bad([](WindEstimatorConfig &c) { c.drag_noise_m_s2 = 0; });
  bad([](WindEstimatorConfig &c) { c.max_tilt_rad = 2.0; });
  bad([](WindEstimatorConfig &c) { c.loaded_holdoff_s = -1; });
  EXPECT_DOUBLE_EQ(est.config().mass_kg, kMass);
  EXPECT_TRUE(validate(airframeConfig()));
}

TEST(WindEstimator, SteadyWindOfThreeSixNineMetresPerSecondWithinTheBiasAndRotorErrorBudget) {
  for (double speed : {0.0, 3.0, 6.0, 9.0}) {
    WindEstimator est(airframeConfig());
    Flight f;
    const Vector3d wind = speed * Vector3d(std::cos(2.0), std::sin(2.0), 0.0);
    f.wind = [wind](double) { return wind; };
    const double worst = worstErrorAfter(f, 15.0, est);
    std::printf("steady %.0f m/s: worst error after 15 s %.3f m/s, std %.3f/%.3f m/s\n", speed, worst,
                std::sqrt(est.estimate().covariance(0, 0)), std::sqrt(est.estimate().covariance(1, 1)));
    // What cannot be told from wind: the residual accelerometer bias through the drag curve's
    // slope (at calm air 0.025 m/s² is 0.6 m/s), the 2 % rotor error on the drag force; plus the
    // filtered noise.
    const WindEstimatorConfig c = airframeConfig();
    const double bias = Flight{}.accel_bias.head<2>().norm() / c.drag.slope(0, speed);
    EXPECT_LT(worst, 0.5 + bias + 0.03 * speed) << speed;
    EXPECT_GT(est.estimate().fused, 2000u);
    // The variance is honest: the error is within 3 std at the end.
    const Vector2d err = est.estimate().wind_ne - wind.head<2>();
    EXPECT_LT(err.norm(), 3.0 * std::sqrt(est.estimate().covariance.trace()) + bias + 0.03 * speed) << speed;
  }
}

TEST(WindEstimator, FollowsAFiveMetrePerSecondGustWithinTwoSeconds) {
  WindEstimator est(airframeConfig());
  Flight f;
  // 2 m/s mean, a 5 m/s gust east from 20 to 30 s with 0.25 s cosine ramps.
  f.wind = [](double t) {
    double shape = 0.0;
    if (t > 20.0 && t < 30.0) {
      const double edge = std::min(t - 20.0, 30.0 - t);
      shape = edge < 0.25 ? 0.5 * (1.0 - std::cos(M_PI * edge / 0.25)) : 1.0;
    }
    return Vector3d(2.0, 5.0 * shape, 0.0);
  };
  double at22 = NAN, at32 = NAN, peakBefore = 0.0;
  f.check = [&](double t, const Vector3d &truth, const WindEstimate &e) {
    if (std::isnan(at22) && t >= 22.0) at22 = (e.wind_ne - truth.head<2>()).norm();
    if (std::isnan(at32) && t >= 32.0) at32 = (e.wind_ne - truth.head<2>()).norm();
    if (t > 10.0 && t < 20.0) peakBefore = std::max(peakBefore, (e.wind_ne - truth.head<2>()).norm());
  };
  fly(f, est);
  std::printf("gust: error before %.3f, 2 s into it %.3f, 2 s after it %.3f m/s\n", peakBefore, at22, at32);
  // At 2 m/s the residual bias alone is worth 0.25 m/s (see the steady test).
  EXPECT_LT(peakBefore, 0.8);
  EXPECT_LT(at22, 0.5);
  EXPECT_LT(at32, 0.8);
}

TEST(WindEstimator, TheArmsReactionIsFedForwardNotTakenForWind) {
  // The arm swings: +-4 N along body x at 0.5 Hz (link motion), in calm air.
  Flight f;
  f.arm_force = [](double t) { return Vector3d(4.0 * std::sin(M_PI * t), 1.0, 0.0); };
  WindEstimator with(airframeConfig());
  const double fed = worstErrorAfter(f, 10.0, with);
  f.feed_arm_forward = false;
  WindEstimator without(airframeConfig());
  const double ignored = worstErrorAfter(f, 10.0, without);
  std::printf("arm swinging: worst error %.3f m/s fed forward, %.3f m/s ignored\n", fed, ignored);
  EXPECT_LT(fed, 1.5);  // calm air: the bias budget of the steady test
  EXPECT_GT(ignored, 3.0 * fed);  // the feed-forward is what keeps it out
}

TEST(WindEstimator, WhileTheProbeIsLoadedTheWallIsNotWindTheEstimateHoldsAndItsVarianceGrows) {
  // 4 m/s wind; from 30 to 45 s the probe pushes 3.5 N on a wall ahead (body x): the wall's force
  // on the vehicle is unknown to the estimator.
  Flight f;
  f.duration = 47.0;
  f.wind = [](double) { return Vector3d(-4.0, 0.0, 0.0); };
  const Vector3d ahead = Eigen::AngleAxisd(0.7, Vector3d::UnitZ()) * Vector3d::UnitX();
  f.wall_force = [ahead](double t) { return t > 30.0 && t < 45.0 ? Vector3d(-3.5 * ahead) : Vector3d::Zero(); };
  f.probe_loaded = [](double t) { return t > 30.0 && t < 45.0; };
  double before = NAN, varBefore = NAN, worstHeld = 0.0, varEnd = NAN;
  bool frozenThroughout = true;
  f.check = [&](double t, const Vector3d &truth, const WindEstimate &e) {
    if (t < 30.0) {
      before = e.wind_ne.x();
      varBefore = e.covariance(0, 0);
    } else if (t < 45.9) {  // loaded, then the hold-off
      frozenThroughout = frozenThroughout && e.frozen;
      worstHeld = std::max(worstHeld, (e.wind_ne - truth.head<2>()).norm());
      varEnd = e.covariance(0, 0);
    }
  };
  WindEstimator est(airframeConfig());
  fly(f, est);
  std::printf("in contact: held error %.3f m/s, variance %.4f -> %.4f\n", worstHeld, varBefore, varEnd);
  EXPECT_TRUE(frozenThroughout);
  EXPECT_LT(worstHeld, 0.6);
  EXPECT_GT(varEnd, 5.0 * varBefore);
  // Not held, the wall's 3.5 N would read as several m/s of wind.
  f.probe_loaded = [](double) { return false; };
  f.check = {};
  WindEstimator naive(airframeConfig());
  const WindEstimate e = [&] {
    f.duration = 44.0;
    return fly(f, naive);
  }();
  EXPECT_GT((e.wind_ne - Vector2d(-4.0, 0.0)).norm(), 2.0);
  (void)before;
}

TEST(WindEstimator, OnTheGroundAndBadInputNothingIsFused) {
  WindEstimator est(airframeConfig());
  WindInput in;
  in.time_us = 1'000'000;
  in.specific_force_body = Vector3d(-1.0, 0.0, -9.8);  // the ground's friction, not wind
  in.rotor_force_body = Vector3d(0, 0, -20);
  in.airborne = false;
  for (int k = 0; k < 100; ++k) {
    in.time_us += 20'000;
    est.update(in);
  }
  EXPECT_FALSE(est.estimate().fitted);
  EXPECT_EQ(est.estimate().fused, 0u);
  EXPECT_EQ(est.estimate().wind_ne, Vector2d::Zero());
  // Airborne: held for the hold-off, then fused.
  in.airborne = true;
  in.specific_force_body = Vector3d(0, 0, -9.80665);
  in.rotor_force_body = Vector3d(0, 0, -9.80665 * kMass);
  in.time_us += 20'000;
  est.update(in);
  EXPECT_TRUE(est.estimate().frozen);
  for (int k = 0; k < 150; ++k) {
    in.time_us += 20'000;
    est.update(in);
  }
  EXPECT_FALSE(est.estimate().frozen);
  const std::uint32_t fused = est.estimate().fused;
  EXPECT_GT(fused, 0u);
  // Non-finite, time-reversed, not a rotation, turned over: skipped, the estimate unchanged.
  const Vector2d w = est.estimate().wind_ne;
  WindInput bad = in;
  bad.time_us += 20'000;
  bad.specific_force_body.x() = std::numeric_limits<double>::quiet_NaN();
  est.update(bad);
  bad = in;
  est.update(bad);  // same time
  bad.time_us += 40'000;
  bad.attitude.coeffs().setZero();
  est.update(bad);
  bad.time_us += 20'000;
  bad.attitude = Eigen::AngleAxisd(1.0, Vector3d::UnitX());
  est.update(bad);
  EXPECT_EQ(est.estimate().fused, fused);
  EXPECT_EQ(est.estimate().skipped, 4u);
  EXPECT_EQ(est.estimate().wind_ne, w);
  EXPECT_TRUE(est.estimate().wind_ne.allFinite());
}
