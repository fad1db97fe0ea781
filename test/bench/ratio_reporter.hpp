#pragma once
// Console output plus ratio lines: every benchmark figure is printed next to its baseline from
// the same run, so a slower or faster machine does not change the verdict.
//   RATIO <name> / <baseline> = 1.8 (target <= 3)

#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace bench {

struct RatioSpec {
  std::string name;
  std::string baseline;
  double target;        // upper bound on name/baseline; <= 0: report only
  std::string counter = {};  // compare this user counter (e.g. "p50_us") instead of real time
};

class RatioReporter : public benchmark::ConsoleReporter {
 public:
  explicit RatioReporter(std::vector<RatioSpec> specs) : specs_(std::move(specs)) {}
  void ReportRuns(const std::vector<Run> &runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run &r : runs) {
      times_[r.benchmark_name()] = r.GetAdjustedRealTime();
      for (const auto &[key, c] : r.counters) {
        times_[r.benchmark_name() + "#" + key] = c.value;
      }
    }
  }
  // Prints the ratio lines; returns the number of targets missed.
  int finish() const {
    int missed = 0;
    std::printf("\n");
    for (const RatioSpec &s : specs_) {
      const std::string suffix = s.counter.empty() ? "" : "#" + s.counter;
      auto a = times_.find(s.name + suffix), b = times_.find(s.baseline + suffix);
      if (a == times_.end() || b == times_.end() || b->second <= 0) {
        std::printf("RATIO %s / %s: not measured\n", s.name.c_str(), s.baseline.c_str());
        continue;
      }
      const double ratio = a->second / b->second;
      const bool ok = s.target <= 0 || ratio <= s.target;
      if (!ok) ++missed;
      if (s.target > 0) {
        std::printf("RATIO %s / %s%s = %.2f (target <= %.2f) %s\n", s.name.c_str(), s.baseline.c_str(),
                    suffix.c_str(), ratio, s.target, ok ? "ok" : "MISSED");
      } else {
        std::printf("RATIO %s / %s%s = %.2f\n", s.name.c_str(), s.baseline.c_str(), suffix.c_str(), ratio);
      }
    }
    return missed;
  }

 private:
  std::vector<RatioSpec> specs_;
  std::map<std::string, double> times_;
};

// main() body: run all benchmarks with the ratio reporter. Benchmarks report targets as
// information: a missed target is printed, the exit code stays 0 (timing is not a test).
inline int run_with_ratios(int argc, char **argv, std::vector<RatioSpec> specs) {
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter(std::move(specs));
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.finish();
  benchmark::Shutdown();
  return 0;
}

}  // namespace bench
