// Tilt allocation cost (issue: tilting allocator; issue 9 item 7). The module must sustain
// >= 400 Hz; the baseline is the naive per-call approach: a fresh SVD pseudo-inverse of A every
// cycle. The reference-mission case replays the wrenches the allocator was asked for while the
// whole stack flew ROMFS/scenarios/takeoff_fly_hold_land.scenario in lockstep (recorded once, in
// process, from tilt_allocator_status), with the allocator state carried from call to call.
#include <Eigen/SVD>

#include <algorithm>
#include <chrono>
#include <random>
#include <sstream>
#include <vector>

#include "allocation/TiltRotorAllocator.hpp"
#include "ratio_reporter.hpp"

#ifdef OMNINDT_BENCH_SITL
#include <filesystem>

#include "image/image.hpp"
#include "parameters/param.hpp"
#include "sitl/board.hpp"
#include "uorb/DeviceNode.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/topics/tilt_allocator_status.hpp"
#endif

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
  long iterative = 0, saturated = 0, calls = 0, solves = 0;
  for (auto _ : state) {
    alloc.allocate(ws[i++ & 4095], dt, s, out);
    benchmark::DoNotOptimize(out);
    iterative += out.iterations > 0;
    solves += out.iterations;
    saturated += out.motor_saturated_upper != 0;
    ++calls;
  }
  state.counters["iterative_frac"] = static_cast<double>(iterative) / static_cast<double>(calls);
  state.counters["saturated_frac"] = static_cast<double>(saturated) / static_cast<double>(calls);
  state.counters["qp_solves"] = static_cast<double>(solves) / static_cast<double>(calls);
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

// ---- The reference mission ------------------------------------------------------------------

struct MissionSample {
  Vector6d wrench;
  double dt;
};

// Every allocation the module made while the stack flew the reference mission (30 s, 500 Hz):
// the wrench it was given and the servo time step it used (from the setpoints' sample times,
// bounded as the module bounds it). Empty without the SITL module table.
const std::vector<MissionSample> &referenceMission() {
  static const std::vector<MissionSample> samples = [] {
    std::vector<MissionSample> out;
#ifdef OMNINDT_BENCH_SITL
    uORB::Manager::instance().reset_for_tests();
    omnindt::ParamStore::instance().reset_for_tests();
    const std::string workdir = std::filesystem::temp_directory_path() / "omnindt-allocation-bench";
    std::error_code ec;
    std::filesystem::remove_all(workdir, ec);
    std::ostringstream log;
    omnindt::ImageOptions options;
    options.workdir = workdir;
    {
      // The image as it boots (rcS, airframe, estimator feedback), as sitl_bench flies it.
      omnindt::Image image(omnindt::boards::sitl(), options, log);
      if (image.boot() != 0 || image.shell().execute("rc_sim play takeoff_fly_hold_land.scenario", true) != 0) {
        std::fprintf(stderr, "allocation_bench: the reference mission did not start:\n%s\n", log.str().c_str());
        return out;
      }
      uORB::Subscription status_sub{ORB_ID(tilt_allocator_status)};
      uint64_t last_sample = 0;
      const hrt_abstime start = hrt_absolute_time();
      // 100 us steps: the allocator runs at most once per step, so no status is missed (lost() = 0).
      for (hrt_abstime t = start + 100; t <= start + 30'000'000; t += 100) {
        image.lockstep()->run_until(t);
        tilt_allocator_status_s status;
        if (!status_sub.update(&status) || status.setpoint_rejected) continue;
        MissionSample sample;
        for (int k = 0; k < 6; ++k) sample.wrench(k) = status.wrench_setpoint[k];
        const double dt = last_sample > 0 && status.timestamp_sample > last_sample
                              ? static_cast<double>(status.timestamp_sample - last_sample) * 1e-6
                              : 0.0025;
        sample.dt = std::clamp(dt, 0.0005, 0.02);
        last_sample = status.timestamp_sample;
        out.push_back(sample);
      }
      if (status_sub.lost() != 0) out.clear();  // a gap would not be the mission's sequence
    }
    std::filesystem::remove_all(workdir, ec);
#endif
    return out;
  }();
  return samples;
}

// Per-call wall time with steady_clock, over whole replays of the mission.
struct CallTimes {
  std::vector<double> us;
  void report(benchmark::State &state) {
    if (us.empty()) {
      state.SkipWithError("no reference mission (built without the SITL module table)");
      return;
    }
    std::sort(us.begin(), us.end());
    state.counters["p50_us"] = us[us.size() / 2];
    state.counters["p99_us"] = us[us.size() * 99 / 100];
    state.counters["calls"] = static_cast<double>(us.size());
  }
};

// The module's configuration: reference octa, TA_TRQ_PRIO = 1000.
TiltRotorAllocator moduleAllocator() {
  AllocatorParameters p;
  p.torque_priority_weight = 1000.0;
  TiltRotorAllocator alloc;
  alloc.configure(makeReferenceCoaxialOcta(), p);
  return alloc;
}

void BM_ReferenceMission(benchmark::State &state) {
  const auto &mission = referenceMission();
  const TiltRotorAllocator alloc = moduleAllocator();
  CallTimes times;
  long torque_first = 0, rate_limited = 0, calls = 0;
  for (auto _ : state) {
    AllocatorState s{};
    AllocatorOutput out;
    for (const MissionSample &m : mission) {
      const auto begin = std::chrono::steady_clock::now();
      alloc.allocate(m.wrench, m.dt, s, out);
      const auto end = std::chrono::steady_clock::now();
      benchmark::DoNotOptimize(out);
      times.us.push_back(std::chrono::duration<double, std::micro>(end - begin).count());
      torque_first += out.torque_priority;
      rate_limited += out.servo_saturated_rate != 0;
      ++calls;
    }
  }
  times.report(state);
  state.counters["torque_first_frac"] = calls ? static_cast<double>(torque_first) / static_cast<double>(calls) : 0.0;
  state.counters["rate_limited_frac"] = calls ? static_cast<double>(rate_limited) / static_cast<double>(calls) : 0.0;
}
BENCHMARK(BM_ReferenceMission)->Unit(benchmark::kMillisecond)->Iterations(10);

// The baseline over the same wrenches, timed the same way.
void BM_Baseline_PerCallSvdPinv_Mission(benchmark::State &state) {
  const auto &mission = referenceMission();
  const TiltRotorAllocator alloc = moduleAllocator();
  const Eigen::Matrix<double, 6, 8> a = alloc.effectiveness().matrix.leftCols<8>();
  CallTimes times;
  for (auto _ : state) {
    for (const MissionSample &m : mission) {
      const auto begin = std::chrono::steady_clock::now();
      Eigen::JacobiSVD<Eigen::Matrix<double, 6, 8>> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
      Eigen::Matrix<double, 8, 1> u = svd.solve(m.wrench);
      const auto end = std::chrono::steady_clock::now();
      benchmark::DoNotOptimize(u);
      times.us.push_back(std::chrono::duration<double, std::micro>(end - begin).count());
    }
  }
  times.report(state);
}
BENCHMARK(BM_Baseline_PerCallSvdPinv_Mission)->Unit(benchmark::kMillisecond)->Iterations(10);

}  // namespace

int main(int argc, char **argv) {
  // 400 Hz leaves 2500 us per cycle; the allocator should use a tiny fraction of it. The ratio
  // to a per-call SVD shows what precomputing A+ buys (and what limits and null space cost).
  // Issue 9's goals (median <= 1 us, p99 <= 5 us over the reference mission, infeasible <= 3 us)
  // as ratios to the per-call SVD, which takes ~1.3 us on the reference machine: 0.75, 3.8, 2.3.
  return bench::run_with_ratios(
      argc, argv,
      {{"BM_Allocate_NoNullSpace", "BM_Baseline_PerCallSvdPinv", 0},
       {"BM_Allocate_Full", "BM_Baseline_PerCallSvdPinv", 0},
       {"BM_Allocate_SitlLikeHoverNoise", "BM_Baseline_PerCallSvdPinv", 0},
       {"BM_Allocate_Infeasible", "BM_Baseline_PerCallSvdPinv", 2.3},
       {"BM_ReferenceMission/iterations:10", "BM_Baseline_PerCallSvdPinv_Mission/iterations:10", 0.75, "p50_us"},
       {"BM_ReferenceMission/iterations:10", "BM_Baseline_PerCallSvdPinv_Mission/iterations:10", 3.8, "p99_us"}});
}
