#pragma once
// What the SITL scenario tests share: fly a scenario file in the image as it boots, close the
// flight log, and read the figures back from it.

#include <cmath>
#include <functional>
#include <string>

#include "FlightLog.hpp"
#include "SitlHarness.hpp"
#include "TopicDigest.hpp"

namespace omnindt::test {

// Plays `scenario` (ROMFS/scenarios/<name>) for `seconds`; `during(t)` runs every `step_s` of
// simulated time (and a digest samples every 1 ms step if given). Returns the flight's ULog.
inline FlightLog flyScenario(SitlHarness &sitl, const std::string &scenario, double seconds,
                             const std::function<void(double)> &during = {}, double step_s = 0.1,
                             TopicDigest *digest = nullptr) {
  sitl.run("rc_sim play " + scenario);
  const double start = sitl.now();
  if (digest) step_s = 0.001;
  while (sitl.now() < start + seconds - 1e-9) {
    if (during) during(sitl.now() - start);
    sitl.advance(step_s);
    if (digest) digest->sample();
  }
  sitl.run("logger stop");
  FlightLog log = FlightLog::fromWorkdir(sitl.workdir());
  EXPECT_TRUE(log.ok()) << log.error();
  return log;
}

// Euclidean norm of several series sampled together (same topic).
inline Series norm(const std::vector<Series> &axes) {
  Series out;
  if (axes.empty()) return out;
  out.t = axes[0].t;
  out.v.assign(out.t.size(), 0.0);
  for (const Series &a : axes) {
    for (size_t i = 0; i < out.v.size() && i < a.v.size(); ++i) out.v[i] += a.v[i] * a.v[i];
  }
  for (double &x : out.v) x = std::sqrt(x);
  return out;
}

// First time at or after `from` that the series takes the value `value` (NaN if never).
inline double firstTime(const Series &s, double value, double from = 0.0) {
  for (size_t i = 0; i < s.size(); ++i) {
    if (s.t[i] >= from && s.v[i] == value) return s.t[i];
  }
  return NAN;
}

}  // namespace omnindt::test
