#include "Echometer.hpp"

#include <cmath>
#include <cstdio>

#include "echometer/SitlDevice.hpp"
#include "ulog/log.hpp"

namespace omnindt {

namespace {

constexpr const char *kUsage =
    "  start [-d <device>] [-b <baud>] [-p <protocol>]\n"
    "        device: the gauge's serial port (default: the SITL gauge, <workdir>/gauge_pty)\n"
    "        baud: overrides ECHO_BAUD; protocol: cygnus (default)\n";
constexpr int kMaxReadsPerCycle = 8;  // 4 KB per poll: far above any gauge's line rate

Expected<Echometer::Options> parseOptions(const platform::Args &args) {
  using Result = Expected<Echometer::Options>;
  Echometer::Options o;
  o.device = echometer::defaultSitlDevice(ParamStore::instance().default_file());
  for (size_t i = 2; i < args.size(); ++i) {
    const bool has_value = i + 1 < args.size();
    if (args[i] == "-d" && has_value) {
      o.device = args[++i];
    } else if (args[i] == "-b" && has_value) {
      long long baud = 0;
      if (!platform::parse_int(args[++i], baud) || !echometer::SerialPort::baudSupported(static_cast<int>(baud))) {
        return Result::failure("echometer: baud '" + args[i] +
                               "' not supported (1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200)");
      }
      o.baud_override = static_cast<int>(baud);
    } else if (args[i] == "-p" && has_value) {
      o.protocol = args[++i];
    } else {
      return Result::failure("echometer: unknown or incomplete option '" + args[i] + "'\nusage:\n" + kUsage);
    }
  }
  if (o.device.empty()) return Result::failure("echometer: empty device path");
  return o;
}

echometer::ParserOptions parserOptions(int gap_ms) {
  echometer::ParserOptions o;
  o.frame_timeout_us = static_cast<uint64_t>(gap_ms) * 1000u;
  return o;
}

}  // namespace

Echometer::Echometer(Options options, std::unique_ptr<echometer::GaugeParser> parser)
    : WorkItem("echometer", platform::wq_configurations::hp_default),
      options_(std::move(options)),
      parser_(std::move(parser)) {
  packets_.reserve(buffer_.size() / 3 + 1);
  updateParams();
}

Echometer::~Echometer() { Deinit(); }

std::unique_ptr<Echometer> Echometer::create(platform::Shell &, const platform::Args &args, std::string &error) {
  Expected<Options> parsed = parseOptions(args);
  if (!parsed) {
    error = parsed.error();
    return nullptr;
  }
  Options o = std::move(parsed).value();
  auto parser = echometer::makeParser(o.protocol);
  if (!parser) {
    error = "echometer: " + parser.error();
    return nullptr;
  }
  auto module = std::make_unique<Echometer>(std::move(o), std::move(parser).value());
  if (!echometer::SerialPort::baudSupported(module->baud())) {
    error = "echometer: ECHO_BAUD " + std::to_string(module->baud()) +
            " not supported (1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200)";
    return nullptr;
  }
  // A missing device is not a start failure: the gauge may be plugged in (or simulated) later.
  module->tryOpen(hrt_absolute_time());
  return module;
}

void Echometer::updateParams() {
  ModuleParams::updateParams();
  parser_->configure(parserOptions(param_gap_.get()));
  if (param_poll_.get() != poll_ms_) {
    poll_ms_ = param_poll_.get();
    ScheduleOnInterval(static_cast<hrt_abstime>(poll_ms_) * 1000u);
  }
  if (port_ && port_->baud() != baud()) {
    if (const Status changed = port_->setBaud(baud()); !changed) {
      OMNI_WARN("echometer: baud %d refused (%s); keeping %d", baud(), changed.error().c_str(), port_->baud());
    }
  }
}

void Echometer::tryOpen(hrt_abstime now) {
  auto port = echometer::SerialPort::open(options_.device, baud());
  if (!port) {
    ++device_errors_;
    next_open_ = now + static_cast<hrt_abstime>(param_retry_.get()) * 1000u;
    if (port.error() != last_problem_) {  // once per distinct problem, not every retry
      OMNI_WARN("echometer: %s; retrying every %d ms", port.error().c_str(), static_cast<int>(param_retry_.get()));
      last_problem_ = port.error();
    }
    return;
  }
  port_.emplace(std::move(port).value());
  parser_->reset();
  ++opens_;
  last_problem_.clear();
  OMNI_INFO("echometer: %s open at %d baud (%s)", options_.device.c_str(), port_->baud(), parser_->name());
}

void Echometer::lost(const std::string &why, hrt_abstime now) {
  ++device_errors_;
  OMNI_WARN("echometer: device lost (%s); reopening every %d ms", why.c_str(), static_cast<int>(param_retry_.get()));
  last_problem_ = why;
  port_.reset();
  parser_->reset();
  next_open_ = now + static_cast<hrt_abstime>(param_retry_.get()) * 1000u;
}

void Echometer::Run() {
  if (parameter_update_sub_.updated()) {
    parameter_update_s u;
    parameter_update_sub_.update(&u);
    updateParams();
  }
  const hrt_abstime now = hrt_absolute_time();
  if (!port_) {
    if (now < next_open_) return;
    tryOpen(now);
    if (!port_) return;
  }
  for (int i = 0; i < kMaxReadsPerCycle; ++i) {
    const echometer::SerialPort::ReadResult r = port_->read(buffer_);
    if (r.status == echometer::SerialPort::ReadStatus::kNoData) break;
    if (r.status != echometer::SerialPort::ReadStatus::kData) {
      lost(r.error, now);
      break;
    }
    packets_.clear();
    parser_->feed({buffer_.data(), r.bytes}, now, packets_);
    for (const echometer::GaugePacket &p : packets_) publish(p);
    if (r.bytes < buffer_.size()) break;  // drained
  }
}

void Echometer::publish(const echometer::GaugePacket &p) {
  const echometer::ParserCounters &c = parser_->counters();
  const double velocity = static_cast<double>(param_vel_.get());
  // A protocol that already reports at the material velocity gives no reference: no scaling.
  const double scale = std::isfinite(p.reference_velocity) && p.reference_velocity > 0.0 ? velocity / p.reference_velocity : 1.0;
  thickness_sample_s s{};
  s.timestamp = hrt_absolute_time();
  s.timestamp_sample = p.time_us;
  s.valid = p.reading && p.units == echometer::Units::kMillimetre;
  s.thickness_raw = p.reading ? static_cast<float>(p.thickness_mm) : NAN;
  s.thickness = s.valid ? static_cast<float>(p.thickness_mm * scale) : NAN;
  s.velocity = static_cast<float>(velocity);
  s.resolution = static_cast<float>(p.resolution_mm);
  s.echo_count = p.echo_count;
  s.raw_status = p.raw_status;
  s.packet_count = static_cast<uint32_t>(c.packets);
  s.no_reading_count = static_cast<uint32_t>(c.no_readings);
  s.error_count = static_cast<uint32_t>(c.errors());
  sample_pub_.publish(s);
  last_ = s;
  have_last_ = true;
  if (s.valid) last_valid_ = s.timestamp_sample;
}

void Echometer::print_status(std::ostream &out) const {
  const echometer::ParserCounters &c = parser_->counters();
  char line[512];
  std::snprintf(line, sizeof(line),
                "device %s (%s, %d baud%s): %s%s\n"
                "packets %llu: %llu readings, %llu no-readings; errors %llu (%llu bytes skipped, %llu bad frames%s%s)\n"
                "device errors %llu, opened %llu times; velocity %.1f m/s\n",
                options_.device.c_str(), parser_->name(), port_ ? port_->baud() : baud(),
                options_.baud_override > 0 ? " from -b" : "", port_ ? "open" : "closed: ",
                port_ ? "" : (last_problem_.empty() ? "not opened yet" : last_problem_.c_str()),
                static_cast<unsigned long long>(c.packets), static_cast<unsigned long long>(c.readings),
                static_cast<unsigned long long>(c.no_readings), static_cast<unsigned long long>(c.errors()),
                static_cast<unsigned long long>(c.skipped_bytes), static_cast<unsigned long long>(c.bad_frames),
                *parser_->lastError() ? ", last: " : "", parser_->lastError(),
                static_cast<unsigned long long>(device_errors_), static_cast<unsigned long long>(opens_),
                static_cast<double>(param_vel_.get()));
  out << line;
  if (!have_last_) {
    out << "last packet: none yet\n";
    return;
  }
  const double age = static_cast<double>(hrt_absolute_time() - last_.timestamp_sample) * 1e-6;
  if (last_.valid) {
    std::snprintf(line, sizeof(line), "last packet %.2f s ago: %.3f mm (raw %.3f mm at the reference), %u echoes, status 0x%02X\n",
                  age, static_cast<double>(last_.thickness), static_cast<double>(last_.thickness_raw), last_.echo_count,
                  last_.raw_status);
  } else {
    std::snprintf(line, sizeof(line), "last packet %.2f s ago: %s, status 0x%02X\n", age,
                  std::isnan(last_.thickness_raw) ? "no reading" : "reading in inches (not valid)", last_.raw_status);
  }
  out << line;
}

}  // namespace omnindt

void register_module_echometer(platform::ModuleRegistry &registry, platform::Shell &shell) {
  registry.add(shell, platform::make_module_info<omnindt::Echometer>(
                          "echometer", "ultrasonic thickness gauge driver (serial, Cygnus protocol)", omnindt::kUsage));
}
