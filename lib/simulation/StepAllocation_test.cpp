// step() and the sensor updates must not touch the heap: count global allocations around them.
#include "simulation/Imu.hpp"
#include "simulation/VehicleModel.hpp"
#include "simulation/VisualOdometry.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// Replacement global allocation functions for this test binary (counted, otherwise malloc).
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"  // our new is malloc, so free is right
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace omnindt::sim {
namespace {

TEST(SimulationAllocation, StepAndSensorsDoNotAllocate) {
  WindParams w;
  w.turbulence_sigma_m_s = {1.0, 1.0, 0.3};
  w.gusts.push_back(Gust{0.1, 0.5, 0.1, {0.0, 5.0, 0.0}});
  VehicleModel sim(makeReferenceOcta(), w);
  sim.reset(sim.restingState());
  ImuModel imu;
  VisualOdometryParams op;
  op.dropouts.push_back(DropoutWindow{0.3, 0.4});
  VisualOdometryModel odo(op);
  ImuSample is;
  OdometrySample os;
  ActuatorCommand cmd;
  cmd.motors.fill(0.9);
  cmd.servos = {0.2, 0.2, -0.2, -0.2};
  const long before = g_allocations.load();
  for (int k = 0; k < 1000; ++k) {
    sim.setAttachedBody(0, AttachedBody{1.5, {0.2 + 1e-4 * k, 0.0, 0.1}, Eigen::Matrix3d::Zero()});
    sim.setExternalWrench(0, ExternalWrench{});
    sim.step(cmd);
    imu.update(sim.truth(), is);
    odo.update(sim.truth(), os);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  // The counter works (a vector allocates), so the zero above is meaningful.
  const long probe = g_allocations.load();
  std::vector<int>* v = new std::vector<int>(10);
  delete v;
  EXPECT_GE(g_allocations.load() - probe, 2);
}

}  // namespace
}  // namespace omnindt::sim
