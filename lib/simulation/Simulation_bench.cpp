// Cost of one 1 kHz simulation step, next to its baseline (a bare RK4 rigid-body step).
#include "simulation/Imu.hpp"
#include "simulation/VehicleModel.hpp"
#include "simulation/VisualOdometry.hpp"

#include <benchmark/benchmark.h>

#include <cmath>

namespace omnindt::sim {
namespace {

void BM_RigidBodyRk4Baseline(benchmark::State& state) {
  MassProperties mp;
  mp.mass_kg = 6.4;
  mp.inertia_o_kg_m2 = Eigen::Vector3d(0.29, 0.29, 0.35).asDiagonal();
  const RigidBody body(mp);
  RigidBodyState s;
  s.angular_velocity_rad_s = {0.1, 0.2, 0.3};
  auto zero = [](const RigidBodyState&) { return BodyWrench{}; };
  for (auto _ : state) {
    body.step(s, 1e-3, zero);
    benchmark::DoNotOptimize(s);
  }
}
BENCHMARK(BM_RigidBodyRk4Baseline);

WindParams fullWind() {
  WindParams w;
  w.mean_m_s = {3.0, 1.0, 0.0};
  w.turbulence_sigma_m_s = {1.0, 1.0, 0.3};
  w.gusts.push_back(Gust{0.5, 2.0, 0.3, {0.0, 5.0, 0.0}});
  w.gusts.push_back(Gust{3.0, 2.0, 0.3, {5.0, 0.0, 0.0}});
  return w;
}

// Everything on: turbulence + gusts, resting on 4 feet (contact forces every evaluation), two
// external wrenches, two attached bodies whose CoM moves every step (mass update each step).
void BM_VehicleStepFull(benchmark::State& state) {
  VehicleModel sim(makeReferenceOcta(), fullWind());
  sim.reset(sim.restingState());
  ExternalWrench w;
  w.force_n = {1.0, 0.0, 0.0};
  w.point_body_m = {0.5, 0.0, 0.2};
  sim.setExternalWrench(0, w);
  w.frame = WrenchFrame::kBody;
  sim.setExternalWrench(1, w);
  ActuatorCommand cmd;
  cmd.motors.fill(0.5);
  cmd.servos = {0.1, -0.1, 0.2, -0.2};
  double x = 0.0;
  for (auto _ : state) {
    x = x > 0.3 ? 0.0 : x + 1e-4;
    sim.setAttachedBody(0, AttachedBody{1.5, {0.2 + x, 0.0, 0.1}, Eigen::Matrix3d::Zero()});
    sim.setAttachedBody(1, AttachedBody{1.75, {-x, 0.0, -0.05}, Eigen::Matrix3d::Zero()});
    sim.step(cmd);
    benchmark::DoNotOptimize(sim.truth());
  }
}
BENCHMARK(BM_VehicleStepFull);

// Flying (no contact), constant mass properties, wind on.
void BM_VehicleStepAirborne(benchmark::State& state) {
  VehicleModel sim(makeReferenceOcta(), fullWind());
  RigidBodyState s0;
  s0.position_m.z() = -1e6;  // never reaches the ground during the run
  sim.reset(s0);
  ActuatorCommand cmd;
  cmd.motors.fill(0.8);
  for (auto _ : state) {
    sim.step(cmd);
    benchmark::DoNotOptimize(sim.truth());
  }
}
BENCHMARK(BM_VehicleStepAirborne);

// Full step plus a 1 kHz IMU and 30 Hz odometry, as modules/simulation will run it.
void BM_VehicleStepFullWithSensors(benchmark::State& state) {
  VehicleModel sim(makeReferenceOcta(), fullWind());
  sim.reset(sim.restingState());
  ImuParams ip;
  ip.rate_hz = 1000.0;
  ImuModel imu(ip);
  VisualOdometryModel odo;
  ImuSample is;
  OdometrySample os;
  ActuatorCommand cmd;
  cmd.motors.fill(0.5);
  double x = 0.0;
  for (auto _ : state) {
    x = x > 0.3 ? 0.0 : x + 1e-4;
    sim.setAttachedBody(0, AttachedBody{1.5, {0.2 + x, 0.0, 0.1}, Eigen::Matrix3d::Zero()});
    sim.step(cmd);
    benchmark::DoNotOptimize(imu.update(sim.truth(), is));
    benchmark::DoNotOptimize(odo.update(sim.truth(), os));
  }
}
BENCHMARK(BM_VehicleStepFullWithSensors);

}  // namespace
}  // namespace omnindt::sim

BENCHMARK_MAIN();
