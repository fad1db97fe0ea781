#include "arm/ContactBaseOffset.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

using omnindt::arm::ContactBaseOffset;

namespace {

constexpr double kDt = 0.002;  // the arm loop at 500 Hz

// A surface of stiffness k at 0.6 m ahead of the base origin; the base moves along the axis by
// base(t), the force follows force(t), and the tip stays on the compressed surface, so the
// extension the arm commands is surface + λ/k − base.
struct Contact {
  double k{1e4};
  double surface{0.6};
  double extension(double base, double force) const { return surface + force / k - base; }
};

double baseMotion(double t) { return 0.002 * std::sin(2.0 * std::numbers::pi * 0.5 * t); }  // 2 mm at 0.5 Hz
double baseVelocity(double t) { return 0.002 * 2.0 * std::numbers::pi * 0.5 * std::cos(2.0 * std::numbers::pi * 0.5 * t); }

}  // namespace

TEST(ContactBaseOffset, InvalidUntilTheContactHasLoadedThenFollowsTheBase) {
  const Contact c{1e2};  // soft: 35 mm of compression at 3.5 N, all of it while the force rises
  ContactBaseOffset o({.ready_dwell_s = 0.2});
  double t = 0.0;
  // Loading: the force ramps 0 -> 3.5 N over 1 s with the base still; not ready yet.
  for (int i = 0; i < 500; ++i, t += kDt) {
    const double force = 3.5 * t / 1.0;
    o.update(true, force >= 0.9 * 3.5, c.extension(0.0, force), force, 185.0, kDt);
    if (force < 0.9 * 3.5) {
      EXPECT_FALSE(o.valid());
    }
  }
  EXPECT_FALSE(o.valid()) << "loaded for 0.1 s only: the probe still sinks in at 35 mm/s";
  for (int i = 0; i < 50; ++i) o.update(true, true, c.extension(0.0, 3.5), 3.5, 185.0, kDt);  // it stops
  ASSERT_TRUE(o.valid());
  t = 1.0;
  const double ref_base = baseMotion(0.0);
  double worst_offset = 0.0, worst_rate = 0.0;
  for (int i = 0; i < 4000; ++i, t += kDt) {
    const double tau = t - 1.0;
    const double force = 3.5 + 0.02 * std::sin(2.0 * std::numbers::pi * 0.5 * tau);  // the loop's small wander
    o.update(true, true, c.extension(baseMotion(tau), force), force, 185.0, kDt);  // k̂ 85 % off, as in SITL
    if (tau > 0.5) {
      worst_offset = std::max(worst_offset, std::abs(o.offsetM() - (baseMotion(tau) - ref_base)));
      worst_rate = std::max(worst_rate, std::abs(o.rateMS() - baseVelocity(tau)));
    }
  }
  // The compression while the force rose (35 mm) is not base motion; what is left is the
  // wander's compression times k̂'s error (0.02 N · (1/100 − 1/185) ≈ 0.1 mm).
  EXPECT_LT(worst_offset, 2e-4);
  EXPECT_LT(worst_rate, 1.5e-3);  // of 6.3 mm/s peak; the 10 Hz low-pass lags 0.5 Hz by 2.9 deg
}

TEST(ContactBaseOffset, StiffSurfaceOffsetIsTheBaseMotionItself) {
  const Contact c{1e5};
  ContactBaseOffset o({.ready_dwell_s = 0.2});
  for (int i = 0; i < 100; ++i) o.update(true, true, c.extension(0.0, 3.5), 3.5, 1e5, kDt);  // the 0.2 s dwell
  ASSERT_TRUE(o.valid());
  EXPECT_EQ(o.offsetM(), 0.0);
  for (int i = 1; i <= 1000; ++i) o.update(true, true, c.extension(-0.004 * i / 1000.0, 3.5), 3.5, 3e4, kDt);
  EXPECT_NEAR(o.offsetM(), -0.004, 1e-9);  // the base backed off 4 mm
  EXPECT_NEAR(o.rateMS(), -0.004 / 2.0, 1e-5);  // at 2 mm/s
}

TEST(ContactBaseOffset, StopsWhenThePushEndsAndTakesANewReferenceNextTime) {
  ContactBaseOffset o({.ready_dwell_s = 0.0});
  o.update(true, true, 0.60, 3.5, 1e4, kDt);
  o.update(true, true, 0.59, 3.5, 1e4, kDt);
  EXPECT_NEAR(o.offsetM(), 0.01, 1e-12);
  o.update(false, true, 0.59, 3.5, 1e4, kDt);
  EXPECT_FALSE(o.valid());
  EXPECT_EQ(o.offsetM(), 0.0);
  EXPECT_EQ(o.rateMS(), 0.0);
  o.update(true, true, 0.58, 3.5, 1e4, kDt);  // a new reference
  EXPECT_TRUE(o.valid());
  EXPECT_EQ(o.offsetM(), 0.0);
}

TEST(ContactBaseOffset, NonFiniteOrNonPositiveInputInvalidates) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (int which = 0; which < 6; ++which) {
    ContactBaseOffset o({.ready_dwell_s = 0.0});
    o.update(true, true, 0.6, 3.5, 1e4, kDt);
    ASSERT_TRUE(o.valid());
    double e = 0.6, f = 3.5, k = 1e4, dt = kDt;
    if (which == 0) e = nan;
    if (which == 1) f = inf;
    if (which == 2) k = 0.0;
    if (which == 3) k = nan;
    if (which == 4) dt = 0.0;
    if (which == 5) dt = nan;
    o.update(true, true, e, f, k, dt);
    EXPECT_FALSE(o.valid()) << which;
    EXPECT_TRUE(std::isfinite(o.offsetM()) && std::isfinite(o.rateMS())) << which;
  }
}

TEST(ContactBaseOffset, TheReferenceWaitsForTheLoadToHoldTheDwell) {
  ContactBaseOffset o({.ready_dwell_s = 0.2});
  for (int i = 0; i < 99; ++i) o.update(true, true, 0.6, 3.5, 1e4, kDt);
  o.update(true, false, 0.6, 2.0, 1e4, kDt);  // the force dips below ready: the dwell restarts
  for (int i = 0; i < 99; ++i) {
    o.update(true, true, 0.6, 3.5, 1e4, kDt);
    EXPECT_FALSE(o.valid()) << i;
  }
  o.update(true, true, 0.6, 3.5, 1e4, kDt);
  EXPECT_TRUE(o.valid());
}
