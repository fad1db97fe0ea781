#include "rc_sim/RcScenario.hpp"

#include "platform/shell.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace rc_sim {

using omnindt::Expected;

namespace {

std::vector<std::string> splitWords(std::string_view line) {
  std::vector<std::string> words;
  std::string word;
  for (char c : line) {
    if (c == ' ' || c == '\t' || c == '\r') {
      if (!word.empty()) words.push_back(std::move(word));
      word.clear();
    } else {
      word += c;
    }
  }
  if (!word.empty()) words.push_back(std::move(word));
  return words;
}

// Whole string a finite number (no "nan", "inf", trailing junk).
bool parseNumber(const std::string &text, double &value) {
  if (text.empty()) return false;
  errno = 0;
  char *end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return errno == 0 && end == text.c_str() + text.size() && std::isfinite(value);
}

bool parseOnOff(const std::string &text, float &value) {
  if (text == "on") value = 1.f;
  else if (text == "off") value = -1.f;
  else return false;
  return true;
}

int stickIndex(const std::string &name) {
  if (name == "roll") return kRoll;
  if (name == "pitch") return kPitch;
  if (name == "yaw") return kYaw;
  if (name == "throttle") return kThrottle;
  return -1;
}

}  // namespace

Expected<Scenario> parseScenario(std::string_view text, const std::string &name) {
  using Result = Expected<Scenario>;
  Scenario out;
  out.name = name;
  int line_no = 0;
  double last_t = 0;
  bool ended = false;
  size_t pos = 0;
  while (pos <= text.size()) {
    const size_t eol = text.find('\n', pos);
    std::string_view line = text.substr(pos, eol == std::string_view::npos ? std::string_view::npos : eol - pos);
    pos = eol == std::string_view::npos ? text.size() + 1 : eol + 1;
    ++line_no;
    if (const size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    std::vector<std::string> w = splitWords(line);
    if (w.empty()) continue;
    auto fail = [&](const std::string &what) { return Result::failure(name + ":" + std::to_string(line_no) + ": " + what); };

    if (w[0].rfind("t=", 0) != 0) return fail("expected 't=<seconds>' or 't=+<seconds>' first, got '" + w[0] + "'");
    std::string tt = w[0].substr(2);
    const bool relative = !tt.empty() && tt[0] == '+';
    if (relative) tt.erase(0, 1);
    double t = 0;
    if (!parseNumber(tt, t)) return fail("bad time '" + w[0].substr(2) + "' (seconds, e.g. t=2.5 or t=+1)");
    if (t < 0) return fail("time must not be negative");
    if (relative) t += last_t;
    if (t < last_t) return fail("time " + tt + " s is before the previous event (" + std::to_string(last_t) + " s)");
    if (ended) return fail("event after 'end'");
    if (w.size() < 2) return fail("missing action after the time");

    Event e;
    e.t_s = t;
    e.line = line_no;
    const std::string &a = w[1];
    if (a == "arm") {
      if (w.size() != 2) return fail("'arm' takes no arguments");
      e.action = Action::kArm;
    } else if (a == "disarm") {
      if (w.size() != 2) return fail("'disarm' takes no arguments");
      e.action = Action::kDisarm;
    } else if (a == "center") {
      if (w.size() != 2) return fail("'center' takes no arguments");
      e.action = Action::kCenter;
    } else if (a == "land") {
      if (w.size() != 2) return fail("'land' takes no arguments");
      e.action = Action::kLand;
    } else if (a == "rc_resume") {
      if (w.size() != 2) return fail("'rc_resume' takes no arguments");
      e.action = Action::kRcResume;
    } else if (a == "end") {
      if (w.size() != 2) return fail("'end' takes no arguments");
      e.action = Action::kEnd;
      ended = true;
    } else if (a == "sticks") {
      e.action = Action::kSticks;
      if (w.size() < 3) return fail("'sticks' needs at least one of roll=, pitch=, yaw=, throttle=");
      for (size_t i = 2; i < w.size(); ++i) {
        const size_t eq = w[i].find('=');
        if (eq == std::string::npos) return fail("expected name=value, got '" + w[i] + "'");
        const std::string key = w[i].substr(0, eq), val = w[i].substr(eq + 1);
        const int idx = stickIndex(key);
        if (idx < 0) return fail("unknown stick '" + key + "' (roll, pitch, yaw, throttle)");
        double v = 0;
        if (!parseNumber(val, v)) return fail("bad value '" + val + "' for " + key);
        if (v < -1.0 || v > 1.0) return fail(key + "=" + val + " outside [-1, 1]");
        if (e.stick_mask & (1u << idx)) return fail(key + " given twice");
        e.stick_mask = static_cast<uint8_t>(e.stick_mask | (1u << idx));
        e.sticks[static_cast<size_t>(idx)] = static_cast<float>(v);
      }
    } else if (a == "mode") {
      e.action = Action::kMode;
      if (w.size() != 3) return fail("'mode' needs one of position, hold, offboard");
      if (w[2] == "position") e.value = -1.f;
      else if (w[2] == "hold") e.value = 0.f;
      else if (w[2] == "offboard") e.value = 1.f;
      else return fail("unknown mode '" + w[2] + "' (position, hold, offboard)");
    } else if (a == "kill" || a == "ndt") {
      e.action = a == "kill" ? Action::kKill : Action::kNdt;
      if (w.size() != 3 || !parseOnOff(w[2], e.value)) return fail("'" + a + "' needs on or off");
    } else if (a.rfind("aux", 0) == 0 && a.size() == 4) {
      e.action = Action::kAux;
      e.index = a[3] - '0';
      if (e.index < 1 || e.index > 6) return fail("unknown channel '" + a + "' (aux1..aux6)");
      double v = 0;
      if (w.size() != 3 || !parseNumber(w[2], v)) return fail("'" + a + "' needs a value in [-1, 1]");
      if (v < -1.0 || v > 1.0) return fail(a + " " + w[2] + " outside [-1, 1]");
      e.value = static_cast<float>(v);
    } else if (a == "takeoff") {
      e.action = Action::kTakeoff;
      e.value = NAN;
      if (w.size() > 3) return fail("'takeoff' takes at most an altitude");
      if (w.size() == 3) {
        double alt = 0;
        if (!parseNumber(w[2], alt) || alt <= 0.0 || alt > 50.0) return fail("bad takeoff altitude '" + w[2] + "' (0 < m <= 50)");
        e.value = static_cast<float>(alt);
      }
    } else if (a == "rc_loss") {
      e.action = Action::kRcLoss;
      e.value = 0.f;
      if (w.size() > 3) return fail("'rc_loss' takes at most a duration");
      if (w.size() == 3) {
        double d = 0;
        if (!parseNumber(w[2], d) || d <= 0.0) return fail("bad rc_loss duration '" + w[2] + "' (seconds > 0)");
        e.value = static_cast<float>(d);
      }
    } else {
      return fail("unknown action '" + a +
                  "' (arm, disarm, sticks, center, mode, kill, ndt, aux1..aux6, takeoff, land, rc_loss, rc_resume, end)");
    }
    out.events.push_back(e);
    last_t = t;
  }
  return out;
}

Expected<Scenario> loadScenario(const std::string &path) {
  // A scenario is a short text: a directory, an endless device or a huge file is refused.
  const Expected<std::string> text = platform::read_text_file(path, 1024 * 1024);
  if (!text) return Expected<Scenario>::failure(text.error());
  return parseScenario(text.value(), path);
}

void ScenarioPlayer::load(Scenario s, double start_s) {
  scenario_ = std::move(s);
  start_s_ = start_s;
  next_ = 0;
  resume_at_s_ = -1;
}

void ScenarioPlayer::advance(double now_s, RcState &state, std::vector<CommandRequest> &commands) {
  const double t = now_s - start_s_;
  if (resume_at_s_ >= 0 && t >= resume_at_s_) {
    state.transmitting = true;
    resume_at_s_ = -1;
  }
  while (next_ < scenario_.events.size() && scenario_.events[next_].t_s <= t + 1e-9) {
    const Event &e = scenario_.events[next_++];
    switch (e.action) {
      case Action::kArm: state.arm_switch = 2; break;
      case Action::kDisarm: state.arm_switch = 1; break;
      case Action::kSticks:
        for (size_t i = 0; i < 4; ++i) {
          if (e.stick_mask & (1u << i)) state.sticks[i] = e.sticks[i];
        }
        break;
      case Action::kCenter: state.sticks = {}; break;
      case Action::kMode: state.aux[1] = e.value; break;
      case Action::kKill: state.aux[2] = e.value; break;
      case Action::kNdt: state.aux[0] = e.value; break;
      case Action::kAux: state.aux[static_cast<size_t>(e.index - 1)] = e.value; break;
      case Action::kTakeoff: commands.push_back({CommandRequest::kTakeoff, e.value}); break;
      case Action::kLand: commands.push_back({CommandRequest::kLand, NAN}); break;
      case Action::kRcLoss:
        state.transmitting = false;
        resume_at_s_ = e.value > 0.f ? e.t_s + static_cast<double>(e.value) : -1;
        break;
      case Action::kRcResume:
        state.transmitting = true;
        resume_at_s_ = -1;
        break;
      case Action::kEnd: break;
    }
  }
  // An rc_loss shorter than one step still ends on time.
  if (resume_at_s_ >= 0 && t >= resume_at_s_) {
    state.transmitting = true;
    resume_at_s_ = -1;
  }
}

}  // namespace rc_sim
