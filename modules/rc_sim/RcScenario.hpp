#pragma once
// The scripted pilot's scenario: a text file of timestamped stick, switch and ground-station
// events (format in ROMFS/scenarios/README and at the top of every scenario), its strict parser
// (errors as "<file>:<line>: <what>"), and a player that turns time into RC state and commands.
// Pure: no bus, no clock. Limits: events are steps (no stick ramps); one RC, six aux channels.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "util/Expected.hpp"

namespace rc_sim {

enum class Action : uint8_t {
  kArm,       // arm switch to "arm"
  kDisarm,    // arm switch to "disarm"
  kSticks,    // set the named sticks
  kCenter,    // every stick to 0
  kMode,      // mode switch (aux2): -1 position, 0 hold, +1 offboard
  kKill,      // kill switch (aux3) on/off
  kNdt,       // NDT sequence switch (aux1) on/off
  kAux,       // aux<N> <value>
  kTakeoff,   // NAV_TAKEOFF [altitude]
  kLand,      // NAV_LAND
  kRcLoss,    // stop publishing [for duration]
  kRcResume,  // publish again
  kEnd,       // the scenario is over (the RC stays as it is)
};

enum Stick : uint8_t { kRoll = 0, kPitch = 1, kYaw = 2, kThrottle = 3 };

struct Event {
  double t_s{0};
  Action action{Action::kEnd};
  int line{0};
  uint8_t stick_mask{0};               // kSticks: which of roll/pitch/yaw/throttle are set
  std::array<float, 4> sticks{};       // kSticks values
  int index{0};                        // kAux: channel 1..6
  float value{0};                      // kMode/kKill/kNdt/kAux switch value, kTakeoff altitude (NaN: default),
                                       // kRcLoss duration (s, <= 0: until rc_resume)
};

struct Scenario {
  std::string name;
  std::vector<Event> events;  // in time order
};

// Parses scenario text; refused with "<name>:<line>: <message>".
omnindt::Expected<Scenario> parseScenario(std::string_view text, const std::string &name);
omnindt::Expected<Scenario> loadScenario(const std::string &path);

// What the RC sends.
struct RcState {
  std::array<float, 4> sticks{};                 // roll, pitch, yaw, throttle
  std::array<float, 6> aux{-1.f, -1.f, -1.f, 0, 0, 0};  // aux1 NDT off, aux2 position, aux3 kill off
  uint8_t arm_switch{1};                         // 1 disarm, 2 arm
  bool transmitting{true};
};

struct CommandRequest {
  enum Kind : uint8_t { kTakeoff, kLand } kind;
  float altitude{0};  // NaN: the commander's default
};

class ScenarioPlayer {
 public:
  void load(Scenario s, double start_s);
  // Applies every event due at `now_s` to `state`; commands are appended to `commands`.
  void advance(double now_s, RcState &state, std::vector<CommandRequest> &commands);
  bool finished() const { return next_ >= scenario_.events.size(); }
  size_t nextIndex() const { return next_; }
  const Scenario &scenario() const { return scenario_; }
  double startTimeS() const { return start_s_; }

 private:
  Scenario scenario_;
  double start_s_{0};
  size_t next_{0};
  double resume_at_s_{-1};  // rc_loss with a duration: transmit again at this time
};

}  // namespace rc_sim
