// allocate() must not touch the heap. Every malloc/calloc/realloc of the objects linked into
// this test binary (the allocation library included, so Eigen's own allocations too) is wrapped
// by the linker (--wrap, see CMakeLists.txt), and global operator new is replaced; both count.

#include "allocation/TiltRotorAllocator.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <vector>

// The replaced operator new/delete below are a malloc/free pair; GCC cannot see that through
// the inlined std::allocator and would warn about a mismatch.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {
std::atomic<long> g_heap_calls{0};
}  // namespace

extern "C" {
void* __real_malloc(std::size_t size);
void* __real_calloc(std::size_t count, std::size_t size);
void* __real_realloc(void* pointer, std::size_t size);
void* __wrap_malloc(std::size_t size) {
  g_heap_calls.fetch_add(1, std::memory_order_relaxed);
  return __real_malloc(size);
}
void* __wrap_calloc(std::size_t count, std::size_t size) {
  g_heap_calls.fetch_add(1, std::memory_order_relaxed);
  return __real_calloc(count, size);
}
void* __wrap_realloc(void* pointer, std::size_t size) {
  g_heap_calls.fetch_add(1, std::memory_order_relaxed);
  return __real_realloc(pointer, size);
}
}

void* operator new(std::size_t size) {
  g_heap_calls.fetch_add(1, std::memory_order_relaxed);
  if (void* pointer = __real_malloc(size == 0 ? 1 : size)) return pointer;
  throw std::bad_alloc();
}
void operator delete(void* pointer) noexcept { std::free(pointer); }
void operator delete(void* pointer, std::size_t) noexcept { std::free(pointer); }

namespace omnindt::allocation {
namespace {

constexpr double kDt = 1.0 / 400.0;

Vector6d hover() {
  Vector6d w = Vector6d::Zero();
  w(2) = -6.4 * 9.81;
  return w;
}

TEST(NoAllocation, CounterSeesEigenAndStandardAllocations) {
  // The counter itself must be able to fail the test below.
  const long before = g_heap_calls.load();
  Eigen::MatrixXd dynamic(6, 6);
  dynamic.setIdentity();
  std::vector<int> values(10, 1);
  EXPECT_GE(g_heap_calls.load() - before, 2);
  EXPECT_EQ(dynamic(0, 0) + values[0], 2.0);
}

TEST(NoAllocation, AllocateNeverUsesTheHeap) {
  AirframeGeometry weak = makeReferenceCoaxialOcta();
  for (auto& rotor : weak.rotors) rotor.max_speed_rad_s = 900.0;
  struct Case {
    AirframeGeometry geometry;
    RotorMask failed;
    Vector6d wrench;
  };
  Vector6d lateral = hover();
  lateral(1) = 15.0;
  Vector6d infeasible;
  infeasible << 30.0, -20.0, -120.0, 1.5, -1.0, 0.6;
  const std::array<Case, 6> cases{{{makeReferenceCoaxialOcta(), 0, hover()},
                                   {makeReferenceCoaxialOcta(), 0, lateral},  // rate-limited transient
                                   {makeReferenceCoaxialOcta(), 0, infeasible},
                                   {makeReferenceCoaxialOcta(), RotorMask{1} << 3, hover()},
                                   {weak, RotorMask{1}, hover()},  // torque-first fallback
                                   {makeTiltingHexa(), 0, lateral}}};
  for (const Case& c : cases) {
    TiltRotorAllocator allocator;
    ASSERT_EQ(allocator.configure(c.geometry, {}, c.failed), ConfigureError::kOk);
    AllocatorState state;
    AllocatorOutput out;
    Vector6d tiny = Vector6d::Constant(1e-4);  // angle hold path
    const long before = g_heap_calls.load();
    bool all_ok = true;
    for (int k = 0; k < 200; ++k) {
      all_ok = all_ok && allocator.allocate(k < 5 ? tiny : c.wrench, kDt, state, out) == AllocationError::kOk;
    }
    const long calls = g_heap_calls.load() - before;
    EXPECT_TRUE(all_ok);
    EXPECT_EQ(calls, 0);
  }
}

// Not a timing goal (those live in test/bench): prints the cost of one step for the report.
TEST(NoAllocation, PrintAllocateTime) {
  TiltRotorAllocator allocator;
  ASSERT_EQ(allocator.configure(makeReferenceCoaxialOcta()), ConfigureError::kOk);
  Vector6d lateral = hover();
  lateral(1) = 15.0;
  Vector6d infeasible;
  infeasible << 30.0, -20.0, -120.0, 1.5, -1.0, 0.6;
  auto time = [&](const char* name, const Vector6d& base, bool alternate) {
    AllocatorState state;
    AllocatorOutput out;
    constexpr int kCalls = 20000;
    const auto start = std::chrono::steady_clock::now();
    double sink = 0.0;
    for (int k = 0; k < kCalls; ++k) {
      Vector6d w = base;
      if (alternate) w(1) = (k / 200) % 2 == 0 ? 0.0 : base(1);  // repeated lateral steps
      else w(5) += 1e-6 * (k % 7);                             // defeat any caching
      (void)allocator.allocate(w, kDt, state, out);
      sink += out.motor_command[0];
    }
    const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
    std::printf("allocate() %-34s %.2f us/call (sink %.1f)\n", name, us / kCalls, sink);
  };
  time("hover, exact path:", hover(), false);
  time("lateral steps every 0.5 s (rate):", lateral, true);
  time("infeasible, torque-first:", infeasible, false);
}

}  // namespace
}  // namespace omnindt::allocation
