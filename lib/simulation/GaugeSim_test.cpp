// The SITL gauge and pump model: coupling needs gel, force in the band and alignment; the pump
// runs exactly its duration, draws on the reservoir and refuses bad commands; a dose lasts a set
// number of contacts; readings are the plate at the reference velocity with seeded noise.
#include "simulation/GaugeSim.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace omnindt::sim;
using omnindt::Status;

namespace {

constexpr uint64_t kMs = 1000;

GaugeContactTruth pressing(double force, double misalignment_deg = 0.0) {
  GaugeContactTruth t;
  t.in_contact = true;
  t.normal_force_n = force;
  const double a = misalignment_deg * M_PI / 180.0;
  t.probe_axis_ned = Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);  // wall ahead (north), normal towards -x
  t.surface_normal_ned = -Eigen::Vector3d::UnitX();
  return t;
}
GaugeContactTruth freeAir() {
  GaugeContactTruth t;
  t.in_contact = false;
  return t;
}

// Pumps one full dose (1 s at 0.5 ml/s), stepping 10 ms.
uint64_t prime(GaugeSim &g, uint64_t t, uint32_t id) {
  const Status accepted = g.command({id, true, 1.0}, t);
  EXPECT_TRUE(accepted) << accepted.error();
  const GaugeContactTruth air = freeAir();
  for (int i = 0; i < 110; ++i) g.update(t += 10 * kMs, &air);
  return t;
}

TEST(GaugeSim, CouplesOnlyWithGelForceInBandAndAlignment) {
  GaugeSim g{GaugeSimConfig{}};
  uint64_t t = 0;
  const GaugeContactTruth press = pressing(3.5);
  g.update(t += 10 * kMs, &press);
  EXPECT_EQ(g.coupling(t), Coupling::kNoGel);
  const GaugeContactTruth air = freeAir();
  g.update(t += 10 * kMs, &air);
  EXPECT_EQ(g.coupling(t), Coupling::kNoContact);
  g.wipeGel();
  t = prime(g, t + 200 * kMs, 1);
  ASSERT_TRUE(g.gelApplied());
  struct Case {
    double force, misalignment;
    Coupling want;
  } cases[] = {
      {3.5, 0.0, Coupling::kCoupled},     {2.5, 0.0, Coupling::kCoupled},   {5.0, 0.0, Coupling::kCoupled},
      {2.49, 0.0, Coupling::kForceLow},   {5.01, 0.0, Coupling::kForceHigh}, {3.5, 2.9, Coupling::kCoupled},
      {3.5, 3.1, Coupling::kMisaligned},  {3.5, 180.0, Coupling::kMisaligned}, {NAN, 0.0, Coupling::kNoTruth},
  };
  for (const Case &c : cases) {
    const GaugeContactTruth p = pressing(c.force, c.misalignment);
    g.update(t += kMs, &p);  // in contact throughout: no contact ends, the gel stays
    EXPECT_EQ(g.coupling(t), c.want) << c.force << " N, " << c.misalignment << " deg: " << toString(g.coupling(t));
  }
  GaugeContactTruth bad_axis = pressing(3.5);
  bad_axis.probe_axis_ned = Eigen::Vector3d(NAN, 0, 0);
  g.update(t += kMs, &bad_axis);
  EXPECT_EQ(g.coupling(t), Coupling::kMisaligned);
  EXPECT_TRUE(std::isnan(g.misalignmentDeg()));
}

TEST(GaugeSim, StaleTruthIsNotCoupled) {
  GaugeSim g{GaugeSimConfig{}};
  EXPECT_EQ(g.coupling(0), Coupling::kNoTruth);
  uint64_t t = prime(g, 0, 1);
  const GaugeContactTruth press = pressing(3.5);
  g.update(t, &press);
  EXPECT_EQ(g.coupling(t + 50 * kMs), Coupling::kCoupled);
  g.update(t + 60 * kMs, nullptr);
  EXPECT_EQ(g.coupling(t + 60 * kMs), Coupling::kNoTruth);
}

TEST(GaugeSim, PumpRunsExactlyItsDurationWhateverTheStep) {
  for (const uint64_t step : {1 * kMs, 7 * kMs, 10 * kMs, 333 * kMs}) {
    GaugeSim g{GaugeSimConfig{}};
    ASSERT_TRUE(g.command({1, true, 1.5}, 0));
    EXPECT_TRUE(g.pump().running);
    for (uint64_t t = step; t < 3000 * kMs; t += step) g.update(t, nullptr);
    EXPECT_FALSE(g.pump().running);
    EXPECT_NEAR(g.pump().run_time_s, 1.5, 1e-9) << step;
    EXPECT_NEAR(g.pump().reservoir_ml, 20.0 - 0.75, 1e-9);
    EXPECT_EQ(g.pump().doses, 1);
    EXPECT_NEAR(g.tipGelMl(), 0.25, 1e-9);
    EXPECT_TRUE(g.gelApplied());
  }
}

TEST(GaugeSim, PumpRefusesBadCommandsAndStopsOnRequest) {
  GaugeSim g{GaugeSimConfig{}};
  uint32_t id = 0;
  for (const double d : {double(NAN), double(INFINITY), 0.0, -1.0, 10.5}) {
    const Status refused = g.command({++id, true, d}, 0);
    EXPECT_FALSE(refused) << d;
    EXPECT_FALSE(refused.error().empty());
    EXPECT_EQ(g.pump().command_id, id);  // acknowledged as refused
    EXPECT_FALSE(g.pump().running);
  }
  ASSERT_TRUE(g.command({++id, true, 4.0}, 0));
  g.update(400 * kMs, nullptr);
  EXPECT_TRUE(g.command({id, false, 0.0}, 400 * kMs));  // same id: ignored, still running
  EXPECT_TRUE(g.pump().running);
  EXPECT_TRUE(g.command({++id, false, 0.0}, 600 * kMs));  // stop
  EXPECT_FALSE(g.pump().running);
  g.update(2000 * kMs, nullptr);
  EXPECT_NEAR(g.pump().run_time_s, 0.6, 1e-9);
  EXPECT_NEAR(g.tipGelMl(), 0.3, 1e-9);
  EXPECT_FALSE(g.gelApplied());  // short of a full dose
  EXPECT_EQ(g.pump().doses, 0);
}

TEST(GaugeSim, AnEmptyReservoirDispensesNothing) {
  GaugeSimConfig c;
  c.reservoir_volume_ml = 0.75;
  GaugeSim g{c};
  ASSERT_TRUE(g.command({1, true, 2.0}, 0));
  g.update(3000 * kMs, nullptr);
  EXPECT_TRUE(g.pump().empty);
  EXPECT_NEAR(g.pump().reservoir_ml, 0.0, 1e-12);
  EXPECT_EQ(g.pump().doses, 1);
  EXPECT_NEAR(g.tipGelMl(), 0.25, 1e-9);
  g.wipeGel();
  ASSERT_TRUE(g.command({2, true, 2.0}, 3000 * kMs));  // the motor runs dry
  g.update(6000 * kMs, nullptr);
  EXPECT_FALSE(g.gelApplied());
  EXPECT_EQ(g.pump().doses, 1);
}

TEST(GaugeSim, ADoseLastsTheConfiguredContactsAndBouncesCountOnce) {
  GaugeSimConfig c;
  c.gel_uses = 2;
  GaugeSim g{c};
  uint64_t t = prime(g, 0, 1);
  const GaugeContactTruth press = pressing(3.5), air = freeAir();
  auto contact = [&](int bounces) {
    for (int b = 0; b <= bounces; ++b) {  // touch-downs 20 ms apart merge into one contact
      for (int i = 0; i < 5; ++i) g.update(t += 10 * kMs, &press);
      g.update(t += 20 * kMs, &air);
    }
    EXPECT_EQ(g.coupling(t), Coupling::kNoContact);
    for (int i = 0; i < 20; ++i) g.update(t += 10 * kMs, &air);
  };
  EXPECT_EQ(g.gelUsesLeft(), 2);
  contact(3);
  EXPECT_EQ(g.contacts(), 1u);
  EXPECT_EQ(g.gelUsesLeft(), 1);
  g.update(t += 10 * kMs, &press);
  EXPECT_EQ(g.coupling(t), Coupling::kCoupled);
  for (int i = 0; i < 30; ++i) g.update(t += 10 * kMs, &air);
  EXPECT_EQ(g.contacts(), 2u);
  EXPECT_FALSE(g.gelApplied());
  g.update(t += 10 * kMs, &press);
  EXPECT_EQ(g.coupling(t), Coupling::kNoGel);
  for (int i = 0; i < 30; ++i) g.update(t += 10 * kMs, &air);
  t = prime(g, t, 2);
  EXPECT_EQ(g.gelUsesLeft(), 2);
}

TEST(GaugeSim, ReadingIsThePlateAtTheReferenceVelocityWithSeededNoise) {
  GaugeSimConfig c;
  c.noise_std_mm = 0.05;
  const GaugeSim g{c};
  Rng a(3), b(3);
  double sum = 0, sq = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double r = g.reading(a);
    EXPECT_EQ(r, g.reading(b));
    sum += r;
    sq += r * r;
  }
  const double mean = sum / n, sd = std::sqrt(sq / n - mean * mean);
  EXPECT_NEAR(mean, 19.0 * 6400.0 / 5920.0, 0.002);
  EXPECT_NEAR(sd, 0.05 * 6400.0 / 5920.0, 0.002);
  c.noise_std_mm = 0.0;
  Rng r(1);
  EXPECT_DOUBLE_EQ(GaugeSim{c}.reading(r), 19.0 * 6400.0 / 5920.0);
}

TEST(GaugeSim, InvalidConfigurationsAreRefused) {
  GaugeSim g{GaugeSimConfig{}};
  auto bad = [&](auto edit) {
    GaugeSimConfig c;
    edit(c);
    const Status status = g.setConfig(c);
    return !status && !status.error().empty();
  };
  EXPECT_TRUE(bad([](GaugeSimConfig &c) { c.plate_thickness_mm = 0; }));
  EXPECT_TRUE(bad([](GaugeSimConfig &c) { c.material_velocity_m_s = NAN; }));
  EXPECT_TRUE(bad([](GaugeSimConfig &c) { c.force_max_n = c.force_min_n; }));
  EXPECT_TRUE(bad([](GaugeSimConfig &c) { c.max_misalignment_deg = 90; }));
  EXPECT_TRUE(bad([](GaugeSimConfig &c) { c.gel_uses = 0; }));
  EXPECT_TRUE(bad([](GaugeSimConfig &c) { c.noise_std_mm = -1; }));
  const Status accepted = g.setConfig(GaugeSimConfig{});
  EXPECT_TRUE(accepted) << accepted.error();
}

}  // namespace
