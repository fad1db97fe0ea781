#include "RcSim.hpp"

#include "platform/romfs.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

namespace omnindt {

using namespace time_literals;

namespace {
constexpr hrt_abstime kInterval = 20_ms;  // 50 Hz, a typical RC frame rate
double nowS() { return static_cast<double>(hrt_absolute_time()) * 1e-6; }
}  // namespace

RcSim::RcSim() : WorkItem("rc_sim", platform::wq_configurations::hp_default) {}

RcSim::~RcSim() { Deinit(); }

std::unique_ptr<RcSim> RcSim::create(platform::Shell &, const platform::Args &args, std::string &error) {
  auto module = std::make_unique<RcSim>();
  if (args.size() > 3) {
    error = "usage: rc_sim start [scenario]";
    return nullptr;
  }
  if (args.size() == 3) {
    if (const Status playing = module->play(args[2]); !playing) {
      error = playing.error();
      return nullptr;
    }
  }
  module->start();
  return module;
}

void RcSim::start() { ScheduleOnInterval(kInterval); }

Status RcSim::play(const std::string &file) {
  namespace fs = std::filesystem;
  std::string path = file;
  // A bare name is a scenario of the image's ROMFS (-r), wherever the image was started from.
  const std::string in_romfs = platform::romfs_path("scenarios/" + file);
  if (!fs::exists(path) && fs::path(file).is_relative() && fs::exists(in_romfs)) path = in_romfs;
  Expected<rc_sim::Scenario> s = rc_sim::loadScenario(path);
  if (!s) return Status::failure(s.error());
  player_.load(std::move(s).value(), nowS());
  playing_ = true;
  return Status::success();
}

Status RcSim::playText(const std::string &text, const std::string &name) {
  Expected<rc_sim::Scenario> s = rc_sim::parseScenario(text, name);
  if (!s) return Status::failure(s.error());
  player_.load(std::move(s).value(), nowS());
  playing_ = true;
  return Status::success();
}

void RcSim::Run() {
  const hrt_abstime now = hrt_absolute_time();
  if (playing_) {
    commands_.clear();
    player_.advance(nowS(), state_, commands_);
    for (const rc_sim::CommandRequest &c : commands_) {
      vehicle_command_s cmd{};
      cmd.timestamp = now;
      cmd.command = c.kind == rc_sim::CommandRequest::kTakeoff ? vehicle_command_s::VEHICLE_CMD_NAV_TAKEOFF
                                                                : vehicle_command_s::VEHICLE_CMD_NAV_LAND;
      cmd.param7 = c.altitude;
      cmd.source_component = 2;  // the scripted pilot's ground station
      command_pub_.publish(cmd);
    }
  }
  if (!state_.transmitting) return;  // a lost link sends nothing, not "invalid" frames
  manual_control_setpoint_s m{};
  m.timestamp = m.timestamp_sample = now;
  m.valid = true;
  m.data_source = manual_control_setpoint_s::SOURCE_RC;
  m.roll = state_.sticks[rc_sim::kRoll];
  m.pitch = state_.sticks[rc_sim::kPitch];
  m.yaw = state_.sticks[rc_sim::kYaw];
  m.throttle = state_.sticks[rc_sim::kThrottle];
  m.flaps = 0.f;
  m.aux1 = state_.aux[0];
  m.aux2 = state_.aux[1];
  m.aux3 = state_.aux[2];
  m.aux4 = state_.aux[3];
  m.aux5 = state_.aux[4];
  m.aux6 = state_.aux[5];
  m.sticks_moving = std::fabs(m.roll) > 0.05f || std::fabs(m.pitch) > 0.05f || std::fabs(m.yaw) > 0.05f ||
                    std::fabs(m.throttle) > 0.05f;
  m.arm_switch = state_.arm_switch;
  manual_pub_.publish(m);
  ++published_;
}

void RcSim::print_status(std::ostream &out) const {
  char line[256];
  if (playing_) {
    const auto &events = player_.scenario().events;
    std::snprintf(line, sizeof(line), "playing %s: t=%.2f s, %zu/%zu events done%s\n", player_.scenario().name.c_str(),
                  nowS() - player_.startTimeS(), player_.nextIndex(), events.size(), player_.finished() ? " (finished)" : "");
  } else {
    std::snprintf(line, sizeof(line), "idle RC (no scenario)\n");
  }
  out << line;
  std::snprintf(line, sizeof(line), "  %s, sticks r %.2f p %.2f y %.2f t %.2f, aux1..3 %.1f %.1f %.1f, arm switch %u, %u frames\n",
                state_.transmitting ? "transmitting" : "RC LOST (not transmitting)",
                static_cast<double>(state_.sticks[0]), static_cast<double>(state_.sticks[1]),
                static_cast<double>(state_.sticks[2]), static_cast<double>(state_.sticks[3]),
                static_cast<double>(state_.aux[0]), static_cast<double>(state_.aux[1]), static_cast<double>(state_.aux[2]),
                static_cast<unsigned>(state_.arm_switch), published_);
  out << line;
}

int RcSim::custom_command(platform::Shell &shell, const platform::Args &args) {
  if (args[1] == "loss" || args[1] == "resume") {
    // Fault injection on top of whatever is playing: the link drops (or comes back) now.
    if (args.size() != 2) return shell.usage("rc_sim", "loss | resume");
    state_.transmitting = args[1] == "resume";
    return 0;
  }
  if (args[1] != "play") return -1;
  if (args.size() != 3) return shell.usage("rc_sim", "play <scenario>");
  if (const Status playing = play(args[2]); !playing) {
    shell.out() << "rc_sim: " << playing.error() << '\n';
    return 1;
  }
  shell.out() << "rc_sim: playing " << player_.scenario().name << " (" << player_.scenario().events.size() << " events)\n";
  return 0;
}

}  // namespace omnindt

void register_module_rc_sim(platform::ModuleRegistry &registry, platform::Shell &shell) {
  registry.add(shell, platform::make_module_info<omnindt::RcSim>(
                          "rc_sim", "scripted pilot: plays a scenario as manual_control_setpoint at 50 Hz",
                          "  start [scenario]   start idle, or playing a scenario file (path or ROMFS/scenarios/<name>)\n"
                          "  loss | resume      the RC link drops now / comes back (the scenario keeps playing)\n"
                          "  play <scenario>    play a scenario from now\n"));
}
