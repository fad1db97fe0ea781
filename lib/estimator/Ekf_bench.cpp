// Cost of one 1 kHz estimator step (IMU predict + vision at 30 Hz, delayed 40 ms) on the circle
// trajectory, next to its baseline: one dense 15x15 F·P·Fᵀ, what a filter that propagates its
// covariance on every IMU sample would pay for that alone.
#include "estimator/Ekf.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "TrajectorySim_test.hpp"
#include "bench/ratio_reporter.hpp"

namespace omnindt::estimator {
namespace {

struct Recorded {
  std::vector<ImuSample> imu;
  std::vector<std::pair<std::size_t, VisionSample>> vision;  // delivered after imu[first]
  NominalState start;
};

// Records 20 s of inputs once, so that generating them is not measured.
const Recorded &recorded() {
  static const Recorded rec = [] {
    Recorded r;
    test::SimConfig cfg;
    cfg.duration_s = 20.0;
    cfg.imu_hook = [&r](double, ImuSample &imu) { r.imu.push_back(imu); };
    cfg.vision_hook = [&r, &cfg](double, VisionSample &ev) {
      // Delivered latency later, after the IMU sample of that time (1 kHz from t0 + 1 ms).
      const auto arrive = ev.time_us + static_cast<std::uint64_t>(cfg.ev_latency_s * 1e6);
      r.vision.emplace_back(static_cast<std::size_t>((arrive - 1000000) / 1000) - 1, ev);
      return true;
    };
    Ekf ekf;
    test::runSim(ekf, cfg);
    const test::Truth x = cfg.traj.at(0);
    r.start.pos = x.pos;
    r.start.vel = x.vel;
    r.start.q = x.q;
    return r;
  }();
  return rec;
}

template <bool kTimed>
void runSteps(benchmark::State &state) {
  const Recorded &rec = recorded();
  Ekf ekf;
  std::uint64_t offset = 0;
  std::size_t k = 0, v = 0;
  ekf.initialize(rec.start, rec.imu.front().time_us - 1000);
  std::vector<double> times;
  if (kTimed) times.reserve(1 << 20);
  for (auto _ : state) {
    if (k == rec.imu.size()) {
      state.PauseTiming();
      offset += rec.imu.back().time_us + 1000000;
      NominalState s = rec.start;
      ekf.initialize(s, offset + rec.imu.front().time_us - 1000);
      k = v = 0;
      state.ResumeTiming();
    }
    ImuSample imu = rec.imu[k];
    imu.time_us += offset;
    const auto t0 = kTimed ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point{};
    ekf.predict(imu);
    while (v < rec.vision.size() && rec.vision[v].first == k) {
      VisionSample ev = rec.vision[v].second;
      ev.time_us += offset;
      ekf.addVision(ev, imu.time_us);
      ++v;
    }
    if (kTimed && times.size() < times.capacity()) {
      times.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    }
    benchmark::DoNotOptimize(ekf.output());
    ++k;
  }
  if (kTimed && !times.empty()) {
    std::sort(times.begin(), times.end());
    state.counters["p50_us"] = times[times.size() / 2];
    state.counters["p99_us"] = times[times.size() * 99 / 100];
    state.counters["max_us"] = times.back();
  }
}

void BM_EkfImuStep(benchmark::State &state) { runSteps<false>(state); }
BENCHMARK(BM_EkfImuStep);

void BM_EkfImuStepTimed(benchmark::State &state) { runSteps<true>(state); }
BENCHMARK(BM_EkfImuStepTimed)->Iterations(200000);

void BM_DenseCovariancePropagationBaseline(benchmark::State &state) {
  Covariance P = Covariance::Identity() * 0.1;
  Covariance F = Covariance::Identity();
  F.block<3, 3>(0, 3).setConstant(0.001);
  F.block<3, 3>(3, 6).setConstant(0.002);
  for (auto _ : state) {
    P = F * P * F.transpose();
    P *= 0.999;
    benchmark::DoNotOptimize(P);
  }
}
BENCHMARK(BM_DenseCovariancePropagationBaseline);

}  // namespace
}  // namespace omnindt::estimator

int main(int argc, char **argv) {
  return bench::run_with_ratios(argc, argv,
                                {{"BM_EkfImuStep", "BM_DenseCovariancePropagationBaseline", 1.0}});
}
