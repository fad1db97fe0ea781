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

}  // namespace

int main(int argc, char **argv) {
  // 400 Hz leaves 2500 us per cycle; the allocator should use a tiny fraction of it. The ratio
  // to a per-call SVD shows what precomputing A+ buys (and what limits and null space cost).
  return bench::run_with_ratios(argc, argv,
                                {{"BM_Allocate_NoNullSpace", "BM_Baseline_PerCallSvdPinv", 0},
                                 {"BM_Allocate_Full", "BM_Baseline_PerCallSvdPinv", 0}});
}
