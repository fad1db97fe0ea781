#pragma once
// Perf counters shown by `<module> status` and `perf`: PX4's three kinds.
//  - Count: events (e.g. rejected setpoints).
//  - Elapsed: wall time between begin() and end() (cycle cost, always real time).
//  - Interval: platform time between successive tick()s (loop rate and jitter).
// Updates are single-writer (the owning work item); printing from the shell may see a sample
// mid-update, which is harmless for statistics.

#include <cstdint>
#include <iosfwd>
#include <string>

#include "platform/time.hpp"

namespace platform {

class PerfCounter {
 public:
  enum class Type { Count, Elapsed, Interval };

  PerfCounter(Type type, std::string name);
  ~PerfCounter();
  PerfCounter(const PerfCounter &) = delete;
  PerfCounter &operator=(const PerfCounter &) = delete;

  void count() { ++events_; }
  void begin() { begin_us_ = wall_time_us(); }
  void end();
  void tick();  // Interval: one event at the current platform time
  void reset();

  Type type() const { return type_; }
  const std::string &name() const { return name_; }
  uint64_t events() const { return events_; }
  double mean_us() const { return mean_; }
  double max_us() const { return max_; }
  double min_us() const { return events_ ? min_ : 0.0; }
  double stddev_us() const;

  void print(std::ostream &out) const;
  // Prints every live counter (the `perf` command).
  static void print_all(std::ostream &out);

 private:
  void add_sample(double value_us);

  Type type_;
  std::string name_;
  uint64_t events_{0};
  uint64_t samples_{0};
  hrt_abstime begin_us_{0};
  hrt_abstime last_tick_{0};
  double mean_{0}, m2_{0}, min_{0}, max_{0};
};

}  // namespace platform
