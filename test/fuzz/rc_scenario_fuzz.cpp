// SITL scenario files (modules/rc_sim, `rc_sim play <file>`: ROMFS/scenarios/*.scenario): the
// strict parser, then the player over the whole scenario as rc_sim runs it (every 20 ms).
// Checked: a parsed scenario is in time order with finite times, the RC state the player
// produces stays finite and within [-1, 1] (throttle [0, 1] or [-1, 1]), and the player ends.

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "FuzzSupport.hpp"
#include "rc_sim/RcScenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const std::string_view text(reinterpret_cast<const char *>(data), size);
  auto parsed = rc_sim::parseScenario(text, "fuzz.scenario");
  if (!parsed) {
    if (parsed.error().empty()) __builtin_trap();
    return 0;
  }
  const rc_sim::Scenario &s = parsed.value();
  double last_t = 0;
  for (const rc_sim::Event &e : s.events) {
    if (!std::isfinite(e.t_s) || e.t_s < last_t) __builtin_trap();
    last_t = e.t_s;
  }
  rc_sim::ScenarioPlayer player;
  player.load(s, 0.0);
  rc_sim::RcState state;
  std::vector<rc_sim::CommandRequest> commands;
  // Step to the last event plus a margin, at most 20000 steps (the time of the last event
  // decides the step, so a scenario of an hour is stepped as coarsely as needed).
  const double end = last_t + 1.0;
  const double step = std::max(0.02, end / 20000.0);
  for (double t = 0; t <= end; t += step) {
    player.advance(t, state, commands);
    for (float v : state.sticks) {
      if (!std::isfinite(v) || v < -1.f || v > 1.f) __builtin_trap();
    }
    for (float v : state.aux) {
      if (!std::isfinite(v) || v < -1.f || v > 1.f) __builtin_trap();
    }
  }
  player.advance(end + 1.0, state, commands);
  if (!player.finished()) __builtin_trap();
  return 0;
}
