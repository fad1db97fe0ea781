// Tilt allocation cost (issue: tilting allocator). The module must sustain >= 400 Hz; the
// baseline is the naive per-call approach: a fresh SVD pseudo-inverse of A every cycle.
#include <Eigen/SVD>

#include <random>

#include "allocation/TiltRotorAllocator.hpp"
#include "ratio_reporter.hpp"

using namespace omnindt::allocation;

namespace {

std::vector<Vector6d> wrenches() {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> f(-8.0, 8.0), m(-0.8, 0.8);
  std::vector<Vector6d> out;
  for (int i = 0; i < 256; ++i) {
    Vector6d w;
    w << f(rng), f(rng), -62.8 + f(rng), m(rng), m(rng), m(rng);
    out.push_back(w);
  }
  return out;
}

void BM_Baseline_PerCallSvdPinv(benchmark::State &state) {
  TiltRotorAllocator alloc;
  alloc.configure(makeReferenceCoaxialOcta());
  const Eigen::Matrix<double, 6, 8> a = alloc.effectiveness().matrix.leftCols<8>();
  const auto ws = wrenches();
  size_t i = 0;
  for (auto _ : state) {
    Eigen::JacobiSVD<Eigen::Matrix<double, 6, 8>> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix<double, 8, 1> u = svd.solve(ws[i++ & 255]);
    benchmark::DoNotOptimize(u);
  }
}
BENCHMARK(BM_Baseline_PerCallSvdPinv);

void BM_Allocate(benchmark::State &state, bool least_tilt) {
  TiltRotorAllocator alloc;
  AllocatorParameters p;
  p.least_tilt_motion = least_tilt;
  alloc.configure(makeReferenceCoaxialOcta(), p);
  AllocatorState s{};
  AllocatorOutput out;
  const auto ws = wrenches();
  size_t i = 0;
  for (auto _ : state) {
    alloc.allocate(ws[i++ & 255], 0.0025, s, out);
    benchmark::DoNotOptimize(out);
  }
}
void BM_Allocate_Full(benchmark::State &s) { BM_Allocate(s, true); }
void BM_Allocate_NoNullSpace(benchmark::State &s) { BM_Allocate(s, false); }
BENCHMARK(BM_Allocate_Full);
BENCHMARK(BM_Allocate_NoNullSpace);

// The module's common cases, each a closed loop over the allocator state (as in flight).
Vector6d hover() {
  Vector6d w = Vector6d::Zero();
  w(2) = -62.8;
  return w;
}

template <typename Wrench>
void runLoop(benchmark::State &state, Wrench wrench, double dt) {
  TiltRotorAllocator alloc;
  alloc.configure(makeReferenceCoaxialOcta());
  std::vector<Vector6d> ws(4096);
  for (size_t k = 0; k < ws.size(); ++k) ws[k] = wrench(k);
  AllocatorState s{};
  AllocatorOutput out;
  size_t i = 0;
  long iterative = 0, saturated = 0, calls = 0;
  for (auto _ : state) {
    alloc.allocate(ws[i++ & 4095], dt, s, out);
    benchmark::DoNotOptimize(out);
    iterative += out.iterations > 0;
    saturated += out.motor_saturated_upper != 0;
    ++calls;
  }
  state.counters["iterative_frac"] = static_cast<double>(iterative) / static_cast<double>(calls);
  state.counters["saturated_frac"] = static_cast<double>(saturated) / static_cast<double>(calls);
}

void BM_Allocate_ExactHover(benchmark::State &state) {
  runLoop(state, [](size_t k) { Vector6d w = hover(); w(5) += 1e-6 * static_cast<double>(k % 7); return w; }, 0.002);
}
// SITL-like hover: w = (n, n, -62.8 + n, 0.01 n, 0.01 n, 0.01 n), n ~ N(0, 0.05), 500 Hz. Each
// rotor needs 7.85 N of 11.9 N: saturated_frac must be 0; a few cycles are rate limited.
void BM_Allocate_SitlLikeHoverNoise(benchmark::State &state) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, 0.05);
  runLoop(state, [&](size_t) {
    Vector6d w = hover();
    for (int r = 0; r < 6; ++r) w(r) += (r < 3 ? 1.0 : 0.01) * n(rng);
    return w;
  }, 0.002);
}
// Fy steps 0 <-> 15 N every 0.5 s at 400 Hz: the servos travel at their rate limit.
void BM_Allocate_RateLimitedSteps(benchmark::State &state) {
  runLoop(state, [](size_t k) { Vector6d w = hover(); w(1) = (k / 200) % 2 == 0 ? 0.0 : 15.0; return w; }, 0.0025);
}
void BM_Allocate_Infeasible(benchmark::State &state) {
  runLoop(state, [](size_t k) {
    Vector6d w;
    w << 30.0, -20.0, -120.0, 1.5, -1.0, 0.6 + 1e-6 * static_cast<double>(k % 7);
    return w;
  }, 0.0025);
}
BENCHMARK(BM_Allocate_ExactHover);
BENCHMARK(BM_Allocate_SitlLikeHoverNoise);
BENCHMARK(BM_Allocate_RateLimitedSteps);
BENCHMARK(BM_Allocate_Infeasible);

}  // namespace

int main(int argc, char **argv) {
  // 400 Hz leaves 2500 us per cycle; the allocator should use a tiny fraction of it. The ratio
  // to a per-call SVD shows what precomputing A+ buys (and what limits and null space cost).
  return bench::run_with_ratios(argc, argv,
                                {{"BM_Allocate_NoNullSpace", "BM_Baseline_PerCallSvdPinv", 0},
                                 {"BM_Allocate_Full", "BM_Baseline_PerCallSvdPinv", 0},
                                 {"BM_Allocate_SitlLikeHoverNoise", "BM_Baseline_PerCallSvdPinv", 0}});
}
