#include "simulation/VehicleModel.hpp"
#include "simulation/Wind.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace omnindt::sim {
namespace {

WindParams turbulent(std::uint64_t seed) {
  WindParams w;
  w.mean_m_s = {2.0, -1.0, 0.0};
  w.turbulence_sigma_m_s = {1.5, 1.5, 0.5};
  w.turbulence_correlation_s = 1.0;
  w.gusts.push_back(Gust{0.8, 1.0, 0.2, {0.0, 5.0, 0.0}});
  w.seed = seed;
  return w;
}

std::vector<Eigen::Vector3d> hoverTrajectory(const WindParams& wind, int steps) {
  VehicleParams p = makeReferenceOcta();
  p.ground.enabled = false;
  VehicleModel sim(p, wind);
  RigidBodyState s0;
  s0.position_m.z() = -10.0;
  sim.reset(s0);
  const double w = std::sqrt(p.mass_kg * p.gravity_m_s2 / (8 * p.rotors[0].thrust_coefficient));
  std::array<double, kRotorCount> speeds;
  speeds.fill(w);
  sim.setRotorSpeeds(speeds);
  ActuatorCommand cmd;
  cmd.motors.fill(w / p.rotors[0].max_speed_rad_s);
  std::vector<Eigen::Vector3d> out;
  for (int k = 0; k < steps; ++k) {
    sim.step(cmd);
    out.push_back(sim.truth().body.position_m);
  }
  return out;
}

TEST(Wind, SameSeedGivesIdenticalTrajectoriesDifferentSeedsDiffer) {
  const auto a = hoverTrajectory(turbulent(7), 2000);
  const auto b = hoverTrajectory(turbulent(7), 2000);
  const auto c = hoverTrajectory(turbulent(8), 2000);
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k], b[k]) << "step " << k;  // bitwise
  }
  EXPECT_GT((a.back() - c.back()).norm(), 1e-3);
}

TEST(Wind, TurbulenceHasConfiguredSigmaAndCorrelationTime) {
  WindParams p;
  p.turbulence_sigma_m_s = {1.5, 0.8, 0.3};
  p.turbulence_correlation_s = 0.5;
  p.seed = 11;
  WindModel wind(p);
  const double dt = 1e-3;
  const int n = 1'000'000;  // 1000 s = 2000 correlation times
  const int lag = 500;      // one correlation time
  std::vector<double> x(n);
  Eigen::Vector3d sum_sq = Eigen::Vector3d::Zero();
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d& v = wind.update(k * dt, dt);
    sum_sq += v.cwiseProduct(v);
    x[k] = v.x();
  }
  const Eigen::Vector3d sigma = (sum_sq / n).cwiseSqrt();
  EXPECT_NEAR(sigma.x(), 1.5, 0.1);
  EXPECT_NEAR(sigma.y(), 0.8, 0.06);
  EXPECT_NEAR(sigma.z(), 0.3, 0.025);
  double cov = 0.0;
  for (int k = 0; k + lag < n; ++k) cov += x[k] * x[k + lag];
  cov /= (n - lag);
  EXPECT_NEAR(cov / (sigma.x() * sigma.x()), std::exp(-1.0), 0.06);
}

TEST(Wind, GustProfileIsZeroOutsideItsWindowAndSmoothInside) {
  WindParams p;
  p.gusts.push_back(Gust{2.0, 1.0, 0.25, {4.0, 0.0, 0.0}});
  const WindModel wind(p);
  EXPECT_EQ(wind.gustAt(1.999).norm(), 0.0);
  EXPECT_EQ(wind.gustAt(2.0).norm(), 0.0);
  EXPECT_NEAR(wind.gustAt(2.125).x(), 2.0, 1e-12);  // half-way up the ramp
  EXPECT_NEAR(wind.gustAt(2.5).x(), 4.0, 1e-12);
  EXPECT_NEAR(wind.gustAt(2.875).x(), 2.0, 1e-12);
  EXPECT_EQ(wind.gustAt(3.0).norm(), 0.0);
}

TEST(Wind, GustChangesAccelerationOnlyAfterItsStart) {
  VehicleParams p = makeReferenceOcta();
  p.ground.enabled = false;
  WindParams calm;
  calm.mean_m_s = {3.0, 0.0, 0.0};
  WindParams gusty = calm;
  const double t0 = 0.5;
  gusty.gusts.push_back(Gust{t0, 1.0, 0.0, {0.0, 5.0, 0.0}});  // no ramp: a step in wind
  VehicleModel a(p, calm);
  VehicleModel b(p, gusty);
  const ActuatorCommand off;
  for (int k = 0; k < 1000; ++k) {
    a.step(off);
    b.step(off);
    const double t = 1e-6 * static_cast<double>(a.timeUs());
    // The step that starts at t0 still uses the wind at t0 (zero gust): identical through t0+dt.
    if (t <= t0 + 1e-3 + 1e-9) {
      ASSERT_EQ(a.truth().acceleration_ned_m_s2, b.truth().acceleration_ned_m_s2) << "t = " << t;
    } else if (t < t0 + 1.0) {
      // The vehicle falls through still air relative to a north wind; the gust adds an east drag.
      ASSERT_GT(b.truth().acceleration_ned_m_s2.y() - a.truth().acceleration_ned_m_s2.y(), 0.1) << "t = " << t;
    }
  }
}

TEST(Wind, MeanWindDragMatchesHandComputation) {
  VehicleParams p = makeReferenceOcta();
  p.ground.enabled = false;
  p.gravity_m_s2 = 0.0;
  WindParams w;
  w.mean_m_s = {5.0, 0.0, 0.0};
  VehicleModel sim(p, w);
  sim.step(ActuatorCommand{});
  // Air moves north at 5 m/s relative to the still body: F = 0.25·5 + 0.15·5² = 5 N north.
  EXPECT_NEAR(sim.truth().wind_ned_m_s.x(), 5.0, 1e-12);
  EXPECT_NEAR(sim.truth().acceleration_ned_m_s2.x(), 5.0 / 6.4, 1e-3);
}

}  // namespace
}  // namespace omnindt::sim
