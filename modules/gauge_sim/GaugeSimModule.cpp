#include "GaugeSimModule.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "echometer/SitlDevice.hpp"
#include "platform/romfs.hpp"
#include "ulog/log.hpp"

namespace omnindt {

namespace {

constexpr const char *kUsage =
    "  start [-l <link>]   link: where the gauge's pty appears (default <workdir>/gauge_pty)\n"
    "  ok | silent | garbage   the gauge's line: packets, nothing, random bytes\n"
    "  thickness <mm>      sets GSIM_THICK (the plate)\n"
    "  wipe                removes the gel from the probe tip\n"
    "  truth <truth.yaml> | off   per-point true thickness of an inspection plan's structure\n";

const char *modeName(GaugeSimModule::Mode m) {
  switch (m) {
    case GaugeSimModule::Mode::kOk: return "ok";
    case GaugeSimModule::Mode::kSilent: return "silent";
    case GaugeSimModule::Mode::kGarbage: return "garbage";
  }
  return "?";
}

Eigen::Vector3d vec(const float *f) { return Eigen::Vector3f(f[0], f[1], f[2]).cast<double>(); }

}  // namespace

GaugeSimModule::GaugeSimModule(std::unique_ptr<echometer::PseudoTerminal> pty)
    : WorkItem("gauge_sim", platform::wq_configurations::sim), pty_(std::move(pty)) {
  ModuleParams::updateParams();
  sim::GaugeSimConfig c = buildConfig();
  config_error_ = sim::validate(c).error();
  if (!config_error_.empty()) c = sim::GaugeSimConfig{};  // create() refuses to start with it
  model_ = std::make_unique<sim::GaugeSim>(c);
  const auto seed = static_cast<uint64_t>(param_seed_.get());
  noise_rng_.seed(seed * 7919u + 101u);
  garbage_rng_.seed(seed * 104729u + 7u);
  last_pump_ = model_->pump();
}

GaugeSimModule::~GaugeSimModule() { Deinit(); }

std::unique_ptr<GaugeSimModule> GaugeSimModule::create(platform::Shell &, const platform::Args &args, std::string &error) {
  std::string link = echometer::defaultSitlDevice(ParamStore::instance().default_file());
  for (size_t i = 2; i < args.size(); ++i) {
    if (args[i] == "-l" && i + 1 < args.size() && !args[i + 1].empty()) {
      link = args[++i];
    } else {
      error = "gauge_sim: unknown or incomplete option '" + args[i] + "'\nusage:\n" + kUsage;
      return nullptr;
    }
  }
  auto pty = echometer::PseudoTerminal::create(link);
  if (!pty) {
    error = "gauge_sim: " + pty.error();
    return nullptr;
  }
  auto module = std::make_unique<GaugeSimModule>(std::move(pty).value());
  if (!module->config_error_.empty()) {
    error = "gauge_sim: parameters invalid: " + module->config_error_;
    return nullptr;
  }
  const hrt_abstime now = hrt_absolute_time();
  module->next_packet_ = now + static_cast<hrt_abstime>(1e6 / static_cast<double>(module->param_rate_.get()));
  module->ScheduleOnInterval(kStepUs);
  OMNI_INFO("gauge_sim: gauge on %s -> %s", module->pty_->linkPath().c_str(), module->pty_->slavePath().c_str());
  return module;
}

sim::GaugeSimConfig GaugeSimModule::buildConfig() const {
  auto d = [](float v) { return static_cast<double>(v); };
  sim::GaugeSimConfig c;
  c.plate_thickness_mm = d(param_thick_.get());
  c.material_velocity_m_s = d(param_vel_.get());
  c.reference_velocity_m_s = echometer::cygnus::kReferenceVelocity;
  c.noise_std_mm = d(param_noise_.get());
  c.force_min_n = d(param_f_min_.get());
  c.force_max_n = d(param_f_max_.get());
  c.max_misalignment_deg = d(param_align_.get());
  c.pump_rate_ml_s = d(param_pump_rate_.get());
  c.dose_volume_ml = d(param_dose_.get());
  c.reservoir_volume_ml = d(param_gel_.get());
  c.max_run_time_s = d(param_pump_tmax_.get());
  c.gel_uses = param_gel_uses_.get();
  return c;
}

void GaugeSimModule::updateParams() {
  ModuleParams::updateParams();
  sim::GaugeSimConfig c = buildConfig();
  if (std::isfinite(plate_mm_)) c.plate_thickness_mm = plate_mm_;
  const Status status = model_->setConfig(c);
  config_error_ = status.error();  // empty once a set is accepted
  if (!status) {
    OMNI_WARN("gauge_sim: parameters refused (%s); keeping the previous ones", config_error_.c_str());
  }
}

void GaugeSimModule::Run() {
  if (parameter_update_sub_.updated()) {
    parameter_update_s u;
    parameter_update_sub_.update(&u);
    updateParams();
  }
  const hrt_abstime now = hrt_absolute_time();
  readPumpCommand(now);
  readContact(now);
  publishPump(now);
  if (now >= next_packet_) {
    emitPacket(now);
    const auto period = static_cast<hrt_abstime>(1e6 / static_cast<double>(param_rate_.get()));
    next_packet_ += period;
    if (next_packet_ <= now) next_packet_ = now + period;  // rate changed or a long stall: no burst
  }
}

void GaugeSimModule::readPumpCommand(hrt_abstime now) {
  couplant_pump_s cmd;
  if (!pump_sub_.update(&cmd)) return;
  const Status status = model_->command({cmd.command_id, cmd.run, static_cast<double>(cmd.duration)}, now);
  if (!status) {
    OMNI_WARN("gauge_sim: pump command %u refused: %s", static_cast<unsigned>(cmd.command_id), status.error().c_str());
  }
}

void GaugeSimModule::readContact(hrt_abstime now) {
  sim_arm_body_load_s load;
  if (load_sub_.update(&load)) {
    sim::GaugeContactTruth t;
    t.normal_force_n = static_cast<double>(load.contact_normal_force);
    t.in_contact = load.in_contact;
    t.probe_axis_ned = vec(load.probe_axis);
    t.surface_normal_ned = vec(load.surface_normal);
    last_force_ = t.normal_force_n;
    if (have_truth_) applyPlate(plateAt(vec(load.tip_position)));
    model_->update(now, &t);
  } else {
    model_->update(now, nullptr);
  }
}

void GaugeSimModule::emitPacket(hrt_abstime now) {
  if (mode_ == Mode::kSilent) return;
  if (mode_ == Mode::kGarbage) {
    uint8_t bytes[16];
    const size_t n = 4 + static_cast<size_t>(garbage_rng_.uniform() * 12.0);
    for (size_t i = 0; i < n; ++i) bytes[i] = static_cast<uint8_t>(garbage_rng_.uniform() * 256.0);
    garbage_bytes_ += n;
    write({bytes, n});
    return;
  }
  const echometer::cygnus::Settings settings{param_hires_.get(),
                                             param_inch_.get() ? echometer::Units::kInch : echometer::Units::kMillimetre,
                                             true, true};
  last_coupling_ = model_->coupling(now);
  if (last_coupling_ == sim::Coupling::kCoupled) {
    last_raw_ = model_->reading(noise_rng_);
    const auto frame = echometer::cygnus::encodeReading(last_raw_, static_cast<uint8_t>(param_echoes_.get()), settings);
    if (frame) {
      ++readings_;
      write(frame.value().span());
      return;
    }
    if (!warned_encode_) {  // e.g. a plate beyond the gauge's digits: the gauge shows no reading
      OMNI_WARN("gauge_sim: %.3f mm cannot be sent (%s): no-reading instead", last_raw_, frame.error().c_str());
      warned_encode_ = true;
    }
  }
  ++no_readings_;
  write(echometer::cygnus::encodeNoReading(settings).span());
}

void GaugeSimModule::write(std::span<const uint8_t> bytes) {
  if (pty_->pending() > kMaxBacklog) {
    dropped_ += bytes.size();
    return;
  }
  // In lockstep wait until the bytes are readable on the slave (see the header); on real time the
  // driver reads concurrently and the kernel's latency is the line's latency.
  const bool lockstep = platform::executor().is_lockstep();
  const echometer::PseudoTerminal::WriteResult r = pty_->write(bytes, lockstep);
  bytes_ += r.written;
  max_wait_us_ = std::max(max_wait_us_, r.wait_us);
  dropped_ += bytes.size() - r.written;
  if (!r.error.empty() && write_errors_++ == 0) OMNI_WARN("gauge_sim: %s", r.error.c_str());
  if (!r.delivered && late_++ == 0) {
    OMNI_WARN("gauge_sim: the pty took more than 200 ms to deliver; lockstep runs may differ");
  }
}

void GaugeSimModule::publishPump(hrt_abstime now) {
  const sim::PumpState &p = model_->pump();
  const bool changed = p.command_id != last_pump_.command_id || p.running != last_pump_.running ||
            p.doses != last_pump_.doses || p.empty != last_pump_.empty;
  if (!changed && now < next_pump_status_) return;
  couplant_pump_s s{};
  s.timestamp = now;
  s.command_id = p.command_id;
  s.run = p.running;
  s.duration = static_cast<float>(p.run_time_s);
  s.gel_remaining = static_cast<float>(p.reservoir_ml);
  s.doses = p.doses;
  s.empty = p.empty;
  pump_status_pub_.publish(s);
  last_pump_ = p;
  next_pump_status_ = now + (p.running ? 100_ms : 1_s);  // 10 Hz while pumping, else 1 Hz
}

double GaugeSimModule::plateAt(const Eigen::Vector3d &tip) const {
  double best = truth_.point_radius_m;
  double mm = truth_.default_thickness_mm;
  for (const auto &[position, thickness] : truth_points_) {
    const double d = (position - tip).norm();
    if (d <= best) {
      best = d;
      mm = thickness;
    }
  }
  return mm;
}

void GaugeSimModule::applyPlate(double mm) {
  if (mm == plate_mm_) return;
  plate_mm_ = mm;
  updateParams();
}

int GaugeSimModule::truthCommand(platform::Shell &shell, const platform::Args &args) {
  if (args.size() != 3) return shell.usage("gauge_sim", "gauge_sim truth <truth.yaml> | off   (relative names under ROMFS)");
  if (args[2] == "off") {
    have_truth_ = false;
    truth_points_.clear();
    plate_mm_ = NAN;
    updateParams();
    OMNI_INFO("gauge_sim: truth off, plate GSIM_THICK");
    return 0;
  }
  const std::string path = platform::romfs_path(args[2]);
  auto refuse = [&](const std::string &why) {
    OMNI_ERR("gauge_sim: truth refused: %s", why.c_str());
    shell.out() << "gauge_sim: truth refused: " << why << '\n';
    return 1;
  };
  const auto truth = sortie::loadTruth(path);
  if (!truth) return refuse(truth.error());
  const std::string plan_path = truth.value().plan.empty() || truth.value().plan[0] == '/'
                                   ? truth.value().plan
                                   : (std::filesystem::path(path).parent_path() / truth.value().plan).string();
  const auto plan = sortie::loadPlan(plan_path);
  if (!plan) return refuse(plan.error());
  std::vector<std::pair<Eigen::Vector3d, double>> points;
  for (const auto &[id, mm] : truth.value().thickness_mm) {
    bool found = false;
    for (const sortie::PlanPoint &p : plan.value().points) {
      if (p.id == id) {
        points.emplace_back(p.position, mm);
        found = true;
      }
    }
    if (!found) return refuse(path + ": point '" + id + "' is not in " + plan_path);
  }
  truth_ = truth.value();
  truth_points_ = std::move(points);
  truth_file_ = path;
  have_truth_ = true;
  applyPlate(truth_.default_thickness_mm);
  OMNI_INFO("gauge_sim: truth of %s: %zu points, %.2f mm elsewhere", path.c_str(), truth_points_.size(),
            truth_.default_thickness_mm);
  return 0;
}

int GaugeSimModule::custom_command(platform::Shell &shell, const platform::Args &args) {
  const std::string &c = args[1];
  if (c == "truth") return truthCommand(shell, args);
  if (c == "ok" || c == "silent" || c == "garbage") {
    if (args.size() != 2) return shell.usage("gauge_sim", kUsage);
    mode_ = c == "ok" ? Mode::kOk : c == "silent" ? Mode::kSilent : Mode::kGarbage;
    OMNI_INFO("gauge_sim: line %s", modeName(mode_));
    return 0;
  }
  if (c == "thickness") {
    double mm = 0;
    if (args.size() != 3 || !platform::parse_double(args[2], mm) || !param_thick_.commit(static_cast<float>(mm))) {
      return shell.usage("gauge_sim", "gauge_sim thickness <mm>   (GSIM_THICK range 0.5 .. 500)");
    }
    updateParams();
    return 0;
  }
  if (c == "wipe") {
    if (args.size() != 2) return shell.usage("gauge_sim", kUsage);
    model_->wipeGel();
    return 0;
  }
  return -1;
}

void GaugeSimModule::print_status(std::ostream &out) const {
  const sim::PumpState &p = model_->pump();
  const hrt_abstime now = hrt_absolute_time();
  char line[768];
  std::snprintf(line, sizeof(line),
                "gauge on %s -> %s, line %s, %.2f Hz\n"
                "packets: %llu readings, %llu no-readings, %llu garbage bytes; %llu bytes written, %llu dropped "
                "(no reader), %llu late deliveries (longest wait %.0f us)\n"
                "plate %.3f mm at %.1f m/s; last raw %.3f mm at 6400 m/s\n"
                "coupling: %s (force %.3f N, misalignment %.2f deg); gel %s, %d uses left, %.3f ml towards the next "
                "dose, %u contacts\n"
                "pump: %s, command %u, ran %.2f s, reservoir %.2f ml%s, %u doses\n",
                pty_->linkPath().c_str(), pty_->slavePath().c_str(), modeName(mode_),
                static_cast<double>(param_rate_.get()), static_cast<unsigned long long>(readings_),
                static_cast<unsigned long long>(no_readings_), static_cast<unsigned long long>(garbage_bytes_),
                static_cast<unsigned long long>(bytes_), static_cast<unsigned long long>(dropped_),
                static_cast<unsigned long long>(late_), max_wait_us_,
                std::isfinite(plate_mm_) ? plate_mm_ : static_cast<double>(param_thick_.get()),
                static_cast<double>(param_vel_.get()), last_raw_, sim::toString(model_->coupling(now)), last_force_,
                model_->misalignmentDeg(), model_->gelApplied() ? "applied" : "dry", model_->gelUsesLeft(),
                model_->tipGelMl(), static_cast<unsigned>(model_->contacts()), p.running ? "running" : "off",
                static_cast<unsigned>(p.command_id), p.run_time_s, p.reservoir_ml, p.empty ? " (empty)" : "",
                static_cast<unsigned>(p.doses));
  out << line;
  if (!config_error_.empty()) out << "last parameter error: " << config_error_ << '\n';
}

}  // namespace omnindt

void register_module_gauge_sim(platform::ModuleRegistry &registry, platform::Shell &shell) {
  registry.add(shell, platform::make_module_info<omnindt::GaugeSimModule>(
                          "gauge_sim", "SITL thickness gauge (Cygnus bytes on a pty) and couplant pump", omnindt::kUsage));
}
