#include "platform/perf_counter.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <ostream>
#include <vector>

namespace platform {
namespace {
std::mutex &registry_mutex() {
  static std::mutex m;
  return m;
}
std::vector<PerfCounter *> &registry() {
  static std::vector<PerfCounter *> r;
  return r;
}
}  // namespace

PerfCounter::PerfCounter(Type type, std::string name) : type_(type), name_(std::move(name)) {
  std::lock_guard lock(registry_mutex());
  registry().push_back(this);
}

PerfCounter::~PerfCounter() {
  std::lock_guard lock(registry_mutex());
  auto &r = registry();
  r.erase(std::remove(r.begin(), r.end(), this), r.end());
}

void PerfCounter::add_sample(double value_us) {
  // Welford: numerically stable running mean and variance.
  ++samples_;
  const double delta = value_us - mean_;
  mean_ += delta / static_cast<double>(samples_);
  m2_ += delta * (value_us - mean_);
  if (samples_ == 1) {
    min_ = max_ = value_us;
  } else {
    min_ = std::min(min_, value_us);
    max_ = std::max(max_, value_us);
  }
}

void PerfCounter::end() {
  ++events_;
  add_sample(static_cast<double>(wall_time_us() - begin_us_));
}

void PerfCounter::tick() {
  const hrt_abstime now = hrt_absolute_time();
  if (events_ > 0) {
    add_sample(static_cast<double>(now - last_tick_));
  }
  last_tick_ = now;
  ++events_;
}

void PerfCounter::reset() {
  events_ = samples_ = 0;
  mean_ = m2_ = min_ = max_ = 0.0;
}

double PerfCounter::stddev_us() const {
  return samples_ > 1 ? std::sqrt(m2_ / static_cast<double>(samples_ - 1)) : 0.0;
}

void PerfCounter::print(std::ostream &out) const {
  char line[200];
  switch (type_) {
    case Type::Count:
      std::snprintf(line, sizeof(line), "%s: %llu events", name_.c_str(), static_cast<unsigned long long>(events_));
      break;
    case Type::Elapsed:
      std::snprintf(line, sizeof(line), "%s: %llu events, %.2fus avg, %.2fus min, %.2fus max, %.3fus rms",
                    name_.c_str(), static_cast<unsigned long long>(events_), mean_, min_us(), max_, stddev_us());
      break;
    case Type::Interval:
      std::snprintf(line, sizeof(line), "%s: %llu events, %.2fus avg, %.2fus min, %.2fus max, %.3fus rms",
                    name_.c_str(), static_cast<unsigned long long>(events_), mean_, min_us(), max_, stddev_us());
      break;
  }
  out << line << '\n';
}

void PerfCounter::print_all(std::ostream &out) {
  std::lock_guard lock(registry_mutex());
  for (const PerfCounter *c : registry()) {
    c->print(out);
  }
}

}  // namespace platform
