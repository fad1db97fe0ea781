#include "filters/Biquad.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <cmath>
#include <numbers>

using namespace omnindt::filters;

namespace {
// Steady-state amplitude of a sine through the filter (after the transient).
template <class F>
double gainAt(F &f, double sample_hz, double tone_hz) {
  double peak = 0.0;
  const int n = static_cast<int>(sample_hz * 4);
  for (int i = 0; i < n; ++i) {
    const double y = f.apply(std::sin(2.0 * std::numbers::pi * tone_hz * i / sample_hz));
    if (i > n / 2) peak = std::max(peak, std::abs(y));
  }
  return peak;
}
}  // namespace

TEST(LowPassFilter2p, ButterworthGainsAtDcCutoffAndADecadeAbove) {
  for (double cutoff : {10.0, 30.0, 80.0}) {
    LowPassFilter2p<double> dc, at, above;
    dc.setCutoff(500.0, cutoff);
    at.setCutoff(500.0, cutoff);
    above.setCutoff(500.0, cutoff);
    double y = 0.0;
    for (int i = 0; i < 2000; ++i) y = dc.apply(2.5);
    EXPECT_NEAR(y, 2.5, 1e-9);
    EXPECT_NEAR(gainAt(at, 500.0, cutoff), std::sqrt(0.5), 0.01) << cutoff;  // -3 dB
    if (10.0 * cutoff < 250.0) {
      EXPECT_LT(gainAt(above, 500.0, 10.0 * cutoff), 0.015) << cutoff;  // ~-40 dB
    }
  }
}

TEST(LowPassFilter2p, DisabledOrInvalidCutoffPassesThrough) {
  for (double cutoff : {0.0, -5.0, 250.0, 400.0, static_cast<double>(NAN)}) {
    LowPassFilter2p<double> f;
    f.setCutoff(500.0, cutoff);
    EXPECT_FALSE(f.active());
    EXPECT_EQ(f.apply(1.25), 1.25);
    EXPECT_EQ(f.apply(-3.0), -3.0);
  }
}

TEST(LowPassFilter2p, StartsWithoutATransientAndRecoversFromNonFinite) {
  LowPassFilter2p<Eigen::Vector3d> f;
  f.setCutoff(500.0, 30.0);
  const Eigen::Vector3d v(0.1, -0.2, 9.8);
  EXPECT_LT((f.apply(v) - v).norm(), 1e-12);  // the first sample initialises the state
  const Eigen::Vector3d bad(NAN, 0, 0);
  EXPECT_FALSE(f.apply(bad).allFinite());     // a bad sample is passed on ...
  EXPECT_LT((f.apply(v) - v).norm(), 1e-12);  // ... without poisoning the state
}

TEST(NotchFilter, RemovesTheToneAndPassesTheRest) {
  NotchFilter<double> at, low, high;
  for (auto *f : {&at, &low, &high}) f->setNotch(500.0, 140.0, 40.0);
  EXPECT_LT(gainAt(at, 500.0, 140.0), 0.01);
  EXPECT_GT(gainAt(low, 500.0, 10.0), 0.99);
  EXPECT_GT(gainAt(high, 500.0, 240.0), 0.9);
  NotchFilter<double> off;
  off.setNotch(500.0, 0.0, 40.0);
  EXPECT_EQ(off.apply(0.7), 0.7);
}
