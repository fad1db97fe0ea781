#pragma once
// Reads a SITL run's ULog back, as any ULog reader would, so that the scenarios' acceptance
// figures are computed from the flight log and not from in-process state: a figure a test
// asserts is a figure anyone can recompute from the file.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "ulog/ulog_reader.hpp"

namespace omnindt::test {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Series {
  std::vector<double> t;  // s (the sample's `timestamp` field)
  std::vector<double> v;
  size_t size() const { return t.size(); }
  bool empty() const { return t.empty(); }
  // The samples with t in [t0, t1).
  Series window(double t0, double t1) const {
    Series w;
    for (size_t i = 0; i < t.size(); ++i) {
      if (t[i] >= t0 && t[i] < t1) {
        w.t.push_back(t[i]);
        w.v.push_back(v[i]);
      }
    }
    return w;
  }
  double max() const { return v.empty() ? kNaN : *std::max_element(v.begin(), v.end()); }
  double min() const { return v.empty() ? kNaN : *std::min_element(v.begin(), v.end()); }
  double mean() const {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? kNaN : s / static_cast<double>(v.size());
  }
  double stddev() const {
    const double m = mean();
    double s = 0;
    for (double x : v) s += (x - m) * (x - m);
    return v.size() < 2 ? kNaN : std::sqrt(s / static_cast<double>(v.size()));
  }
  double rms_about(double reference) const {
    double s = 0;
    for (double x : v) s += (x - reference) * (x - reference);
    return v.empty() ? kNaN : std::sqrt(s / static_cast<double>(v.size()));
  }
  // Value at time `at` (the last sample at or before it), NaN before the first.
  double at(double when) const {
    const auto it = std::upper_bound(t.begin(), t.end(), when);
    return it == t.begin() ? kNaN : v[static_cast<size_t>(it - t.begin()) - 1];
  }
};

class FlightLog {
 public:
  // The newest .ulg under <workdir>/log; an empty log (error() says why) if none can be read.
  static FlightLog fromWorkdir(const std::string &workdir) {
    namespace fs = std::filesystem;
    FlightLog log;
    std::error_code ec;
    fs::path newest;
    fs::file_time_type newest_time{};
    for (const auto &e : fs::recursive_directory_iterator(fs::path(workdir) / "log", ec)) {
      if (e.path().extension() == ".ulg" && (newest.empty() || e.last_write_time() > newest_time)) {
        newest = e.path();
        newest_time = e.last_write_time();
      }
    }
    if (newest.empty()) {
      log.error_ = "no .ulg under " + workdir + "/log";
      return log;
    }
    log.path_ = newest.string();
    if (const omnindt::Status loaded = log.reader_.load_file(log.path_); !loaded) {
      log.error_ = loaded.error();
      log.path_.clear();
    }
    return log;
  }

  bool ok() const { return !path_.empty(); }
  const std::string &error() const { return error_; }
  const std::string &path() const { return path_; }
  const ulog::Reader &reader() const { return reader_; }

  // One field (flattened ulog2csv-style name, e.g. "xyz[2]", "position[0]") of a topic instance.
  Series series(const std::string &topic, const std::string &field, int multi_id = 0) const {
    Series s;
    const ulog::LoggedSubscription *sub = reader_.subscription(topic, static_cast<uint8_t>(multi_id));
    if (sub == nullptr) return s;
    const Column *value = column(topic, field);
    const Column *stamp = column(topic, "timestamp");
    if (value == nullptr || stamp == nullptr) return s;
    for (const auto &payload : sub->samples) {
      s.t.push_back(1e-6 * ulog::Reader::value_as_double(stamp->type, payload.data() + stamp->offset));
      s.v.push_back(ulog::Reader::value_as_double(value->type, payload.data() + value->offset));
    }
    return s;
  }
  size_t samples(const std::string &topic, int multi_id = 0) const {
    const ulog::LoggedSubscription *sub = reader_.subscription(topic, static_cast<uint8_t>(multi_id));
    return sub ? sub->samples.size() : 0;
  }
  double parameter(const std::string &name) const {
    const ulog::KeyValue *kv = reader_.parameter(name);
    return kv ? kv->as_double() : kNaN;
  }

 private:
  using Column = ulog::Column;
  const Column *column(const std::string &topic, const std::string &field) const {
    auto &cols = columns_[topic];
    if (cols.empty()) {
      if (omnindt::Expected<std::vector<Column>> flattened = reader_.flatten(topic)) cols = std::move(flattened).value();
    }
    for (const Column &c : cols) {
      if (c.name == field) return &c;
    }
    return nullptr;
  }

  ulog::Reader reader_;
  std::string path_;
  std::string error_;
  mutable std::map<std::string, std::vector<Column>> columns_;
};

}  // namespace omnindt::test
