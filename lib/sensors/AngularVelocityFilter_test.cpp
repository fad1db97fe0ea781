#include "sensors/AngularVelocityFilter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace omnindt::sensors;

namespace {
constexpr double kDt = 0.002;  // 500 Hz, the SITL IMU
double sine(double hz, int i) { return std::sin(2.0 * std::numbers::pi * hz * i * kDt); }
}  // namespace

TEST(AngularVelocityFilter, PassesTheMotionAndRemovesRotorVibration) {
  AngularVelocityFilter f;
  f.setConfig({40.0, 30.0, 140.0, 40.0});
  double worst_motion_error = 0.0, worst_vibration = 0.0;
  for (int i = 0; i < 5000; ++i) {
    const double motion = 0.2 * sine(0.5, i);   // a manoeuvre
    const double vibration = 0.05 * sine(140.0, i);  // a rotor tone
    const FilteredAngularVelocity &o = f.update(Eigen::Vector3d(motion + vibration, 0.0, vibration), kDt);
    if (i > 500) {
      worst_motion_error = std::max(worst_motion_error, std::abs(o.rate.x() - motion));
      worst_vibration = std::max(worst_vibration, std::abs(o.rate.z()));
    }
  }
  EXPECT_LT(worst_vibration, 0.05 * 0.01);   // notch plus low-pass: -40 dB and more
  EXPECT_LT(worst_motion_error, 0.2 * 0.02);  // a slow motion passes (little lag at 0.5 Hz)
  EXPECT_NEAR(f.sampleRateHz(), 500.0, 1e-6);
}

TEST(AngularVelocityFilter, DerivativeOfASlowMotionIsItsRateOfChange) {
  AngularVelocityFilter f;
  f.setConfig({40.0, 30.0, 0.0, 40.0});
  double worst = 0.0;
  for (int i = 0; i < 3000; ++i) {
    const double t = i * kDt;
    const FilteredAngularVelocity &o = f.update(Eigen::Vector3d(0.0, 0.3 * std::sin(t), 0.0), kDt);
    if (i > 500) worst = std::max(worst, std::abs(o.acceleration.y() - 0.3 * std::cos(t)));
  }
  EXPECT_LT(worst, 0.01);
}

TEST(AngularVelocityFilter, TheDTermFilterCutsDifferentiatedNoise) {
  // White gyro noise: the unfiltered derivative is huge, the filtered one is not.
  AngularVelocityFilter filtered, raw;
  filtered.setConfig({40.0, 30.0, 0.0, 40.0});
  raw.setConfig({0.0, 0.0, 0.0, 40.0});
  unsigned state = 12345;
  auto noise = [&state] {
    state = state * 1103515245u + 12345u;
    return (static_cast<double>((state >> 8) & 0xffff) / 65535.0 - 0.5) * 0.02;
  };
  double sum_f = 0, sum_r = 0;
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3d w(noise(), noise(), noise());
    sum_f += filtered.update(w, kDt).acceleration.squaredNorm();
    sum_r += raw.update(w, kDt).acceleration.squaredNorm();
  }
  EXPECT_LT(std::sqrt(sum_f), 0.15 * std::sqrt(sum_r));
}

TEST(AngularVelocityFilter, BadSamplesChangeNothing) {
  AngularVelocityFilter f;
  f.setConfig({40.0, 30.0, 0.0, 40.0});
  for (int i = 0; i < 100; ++i) f.update(Eigen::Vector3d(0.1, 0.0, 0.0), kDt);
  const FilteredAngularVelocity before = f.output();
  f.update(Eigen::Vector3d(NAN, 0.0, 0.0), kDt);
  f.update(Eigen::Vector3d(0.1, 0.0, 0.0), 0.0);
  f.update(Eigen::Vector3d(0.1, 0.0, 0.0), NAN);
  EXPECT_EQ(f.output().rate, before.rate);
  EXPECT_EQ(f.output().acceleration, before.acceleration);
}
