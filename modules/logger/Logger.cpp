// logger: writes the bus to ULog files (modules/logger/LoggerCore does the work). One file per
// flight in <workdir>/log/sessNNN/logNNN.ulg, from boot (LOG_MODE 0) or from arming to
// disarming (LOG_MODE 1); a file that reaches LOG_MAX_MB goes on in the next one. Runs on the
// low-priority queue; the disk is touched only by the writer thread, so a slow disk costs
// dropouts, never a control-loop deadline. A failing disk is reported on the console (and in
// the log, once it writes again); under LOG_MIN_FREE_MB of free space the file is closed.

#include <cstring>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>

#include "LoggerCore.hpp"
#include "parameters/param.hpp"
#include "platform/module.hpp"
#include "platform/romfs.hpp"
#include "platform/time.hpp"
#include "ulog/log.hpp"
#include "uorb/message_format.hpp"
#include "uorb/topics/uorb_topics.hpp"

#ifndef OMNINDT_VERSION
#define OMNINDT_VERSION "unknown"
#endif

namespace {

namespace fs = std::filesystem;
using namespace time_literals;

constexpr const char *kUsage =
    "logger start [-d <log dir>] [-p <profile file>] [-r <romfs>]\n"
    "  default log dir: <workdir>/log (workdir: omnindt -d); profile: one 'topic [interval_ms]' a line,\n"
    "  '* [interval_ms]' for every topic not named (a relative path not found is under the ROMFS);\n"
    "  default: every topic at full rate, topics of 512 bytes or more every 100 ms\n"
    "logger status | stop | on (close the current file, start a new one) | off (close the file)\n"
    "  LOG_MAX_MB: size at which a file goes on in the next one; LOG_MIN_FREE_MB: free-space floor";

// Next free session number in dir: deterministic for a given directory state.
int next_session(const fs::path &dir) {
  int best = 0;
  std::error_code ec;
  for (const auto &e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.size() == 7 && n.rfind("sess", 0) == 0) best = std::max(best, std::atoi(n.c_str() + 4));
  }
  return best + 1;
}

std::string numbered(const char *prefix, int n, const char *suffix) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%s%03d%s", prefix, n, suffix);
  return buf;
}

class Logger final : public platform::ModuleBase, public platform::ScheduledWorkItem, public omnindt::ModuleParams {
 public:
  Logger(fs::path dir, logger::Profile profile, std::string romfs)
      : WorkItem("logger", platform::wq_configurations::lp_default),
        dir_(std::move(dir)),
        romfs_(std::move(romfs)),
        core_(std::move(profile), writer_options()) {}
  ~Logger() override {
    Deinit();
    core_.stop();
  }

  static std::unique_ptr<Logger> create(platform::Shell &, const platform::Args &args, std::string &error) {
    // Workdir: the image sets the parameter file to <workdir>/parameters.txt.
    fs::path dir = fs::path(omnindt::ParamStore::instance().default_file()).parent_path() / "log";
    std::string profile_file, romfs = platform::romfs_root();
    for (size_t i = 2; i < args.size(); ++i) {
      const bool has_value = i + 1 < args.size();
      if (args[i] == "-d" && has_value) {
        dir = args[++i];
      } else if (args[i] == "-p" && has_value) {
        profile_file = args[++i];
      } else if (args[i] == "-r" && has_value) {
        romfs = args[++i];
      } else {
        error = "bad argument '" + args[i] + "'\n" + kUsage;
        return nullptr;
      }
    }
    logger::Profile profile = logger::Profile::default_profile();
    if (!profile_file.empty()) {
      // A relative profile that is not there is one of the image's (ROMFS/<path>).
      if (!fs::exists(profile_file) && fs::path(profile_file).is_relative()) profile_file = platform::romfs_path(profile_file);
      std::ifstream in(profile_file);
      if (!in) {
        error = "cannot read profile " + profile_file;
        return nullptr;
      }
      std::stringstream text;
      text << in.rdbuf();
      omnindt::Expected<logger::Profile> parsed = logger::Profile::parse(text.str());
      if (!parsed) {
        error = profile_file + ": " + parsed.error();
        return nullptr;
      }
      profile = std::move(parsed).value();
    }
    auto m = std::make_unique<Logger>(dir, std::move(profile), romfs);
    m->start();
    return m;
  }

  platform::WorkItem *work_item() override { return this; }

  void print_status(std::ostream &out) const override {
    const ulog::WriterStats s = core_.stats();
    out << "mode " << param_mode_.get() << ", poll " << param_rate_hz_.get() << " Hz, dir " << dir_.string() << '\n';
    if (!core_.logging()) {
      out << "not logging" << (param_mode_.get() == 1 ? " (waiting for arming)" : "") << '\n';
      return;
    }
    const double secs = static_cast<double>(hrt_absolute_time() - core_.started_at()) * 1e-6;
    out << "file " << core_.path() << " (" << ulog::to_string(s.state) << ")\n"
        << "  " << core_.announced_count() << " topic instances, " << core_.samples_logged() << " samples in "
        << secs << " s\n"
        << "  written " << s.bytes_written << " B (" << (secs > 0 ? static_cast<double>(s.bytes_written) / secs : 0.0)
        << " B/s of flight time), queued " << s.bytes_queued << " B\n"
        << "  dropouts " << s.dropouts << " (" << s.dropout_ms_total << " ms), dropped " << s.messages_dropped
        << " messages / " << s.bytes_dropped << " B, write errors " << s.write_errors
        << (s.write_errors > 0 ? std::string(" (last: ") + std::strerror(s.last_errno) + ")" : std::string()) << '\n'
        << "  free " << (s.free_bytes >= 0 ? std::to_string(s.free_bytes / kMiB) + " MiB" : std::string("unknown"))
        << " (floor " << param_min_free_mb_.get() << " MiB), file limit "
        << (param_max_mb_.get() > 0 ? std::to_string(param_max_mb_.get()) + " MiB" : std::string("none")) << '\n'
        << "  buffer " << s.buffer_used << " / " << s.buffer_capacity << " B (max " << s.buffer_max_used << ")\n";
  }

  int custom_command(platform::Shell &sh, const platform::Args &args) override {
    if (args.size() == 2 && args[1] == "on") {
      close_file();
      manual_off_ = false;
      blocked_ = false;
      return open_file(sh.out()) ? 0 : 1;
    }
    if (args.size() == 2 && args[1] == "off") {
      close_file();
      manual_off_ = true;
      return 0;
    }
    return -1;
  }

 private:
  ulog::LogWriter::Options writer_options() const {
    ulog::LogWriter::Options o;
    o.buffer_bytes = static_cast<size_t>(param_buf_kb_.get()) * 1024;
    // Lockstep runs faster than real time and must give the same log every run: wait for the
    // disk rather than drop (virtual time does not advance meanwhile).
    if (platform::executor().is_lockstep()) o.wait_for_space_us = 5_s;
    o.min_free_bytes = static_cast<uint64_t>(param_min_free_mb_.get()) * kMiB;
    return o;
  }

  void start() {
    if (param_mode_.get() == 1) {
      arming_meta_ = uORB::topic_by_name("vehicle_status");
      if (arming_meta_ != nullptr) {
        const omnindt::Expected<std::vector<uORB::FieldDescription>> fields =
            uORB::parse_fields(arming_meta_->o_fields, [](std::string_view n) {
              const orb_metadata *m = uORB::message_by_name(std::string(n).c_str());
              return m ? static_cast<size_t>(m->o_size) : size_t{0};
            });
        if (fields) {
          for (const auto &f : fields.value()) {
            if (f.name == "arming_state") arming_offset_ = static_cast<int>(f.offset);
          }
        }
      }
      if (arming_offset_ < 0) {
        arming_meta_ = nullptr;
        OMNI_WARN("logger: no vehicle_status.arming_state in this image: logging from boot");
      } else {
        arming_sub_ = std::make_unique<uORB::Subscription>(arming_meta_);
        status_buf_.assign(arming_meta_->o_size, 0);
      }
    }
    ScheduleOnInterval(1_s / static_cast<uint64_t>(std::max<int32_t>(param_rate_hz_.get(), 1)));
  }

  bool armed() {
    if (arming_sub_ && arming_sub_->copy(static_cast<void *>(status_buf_.data()))) {
      armed_ = status_buf_[static_cast<size_t>(arming_offset_)] == kArmingStateArmed;
    }
    return armed_;
  }

  void Run() override {
    supervise_writer();
    if (param_mode_.get() >= 0 && !manual_off_) {
      const bool want = arming_sub_ == nullptr || armed();
      if (want && !core_.logging() && !blocked_ && !(arming_sub_ == nullptr && files_ > 0)) {
        std::ostringstream msg;
        open_file(msg);
      } else if (!want) {
        blocked_ = false;  // the next flight tries again
        if (core_.logging()) close_file();  // disarmed: the flight's file is complete
      }
    }
    core_.update();
  }

  // What the writer thread found: a failing disk is reported once when it starts failing and
  // once when it writes again; a writer that stopped (floor reached, definitions lost) has its
  // file closed here; a file at LOG_MAX_MB goes on in the next one.
  void supervise_writer() {
    if (!core_.logging()) return;
    const ulog::WriterStats s = core_.stats();
    const char *path = core_.path().c_str();
    if (s.state == ulog::WriterState::Failing && !reported_failing_) {
      OMNI_ERR("logger: cannot write %s: %s; data is dropped until writes succeed", path, std::strerror(s.last_errno));
      reported_failing_ = true;
    } else if (s.state == ulog::WriterState::Writing && reported_failing_) {
      OMNI_WARN("logger: writing %s again; the gap is marked as a dropout", path);
      reported_failing_ = false;
    }
    if (s.state == ulog::WriterState::StoppedNoSpace) {
      OMNI_ERR("logger: %s closed: %lld MiB free, under LOG_MIN_FREE_MB (%d MiB)", path,
               static_cast<long long>(s.free_bytes / kMiB), static_cast<int>(param_min_free_mb_.get()));
    } else if (s.state == ulog::WriterState::StoppedFailed) {
      OMNI_ERR("logger: %s closed: writing its definitions failed (%s)", path, std::strerror(s.last_errno));
    }
    if (s.state == ulog::WriterState::StoppedNoSpace || s.state == ulog::WriterState::StoppedFailed) {
      close_file();
      blocked_ = true;  // until the next arming or `logger on`
      return;
    }
    if (param_max_mb_.get() > 0 && s.bytes_queued >= static_cast<uint64_t>(param_max_mb_.get()) * kMiB) {
      OMNI_INFO("logger: %s reached LOG_MAX_MB (%d MiB): going on in the next file", path, static_cast<int>(param_max_mb_.get()));
      close_file();
      std::ostringstream msg;
      open_file(msg);
    }
  }

  bool open_file(std::ostream &out) {
    param_max_mb_.update();
    param_min_free_mb_.update();
    core_.set_writer_options(writer_options());
    reported_failing_ = false;
    std::error_code ec;
    if (session_ == 0) {
      fs::create_directories(dir_, ec);
      session_ = next_session(dir_);
    }
    const fs::path sess = dir_ / numbered("sess", session_, "");
    fs::create_directories(sess, ec);
    const fs::path file = sess / numbered("log", ++files_, ".ulg");
    logger::SessionInfo info;
    info.ver_sw = OMNINDT_VERSION;
    info.ver_hw = platform::executor().is_lockstep() ? "SITL" : "LINUX";
    info.autostart = omnindt::ParamStore::instance().get_int32(omnindt::ParamStore::instance().find("SYS_AUTOSTART"));
    find_airframe(info);
    if (const omnindt::Status started = core_.start_file(file.string(), info); !started) {
      --files_;  // the number is free again
      out << "logger: " << started.error() << '\n';
      OMNI_ERR("logger: %s: %s", file.string().c_str(), started.error().c_str());
      blocked_ = true;
      return false;
    }
    OMNI_INFO("logger: writing %s", file.string().c_str());
    return true;
  }

  void close_file() {
    if (!core_.logging()) return;
    core_.stop();
    const ulog::WriterStats s = core_.stats();  // after the last drain
    OMNI_INFO("logger: closed %s (%llu bytes, %llu dropouts)", core_.path().c_str(),
              static_cast<unsigned long long>(s.bytes_written), static_cast<unsigned long long>(s.dropouts));
  }

  void find_airframe(logger::SessionInfo &info) const {
    int id = info.autostart;
    if (id == 0) id = 4100;  // the SITL board default (not exposed by the image; see README)
    std::error_code ec;
    for (const auto &e : fs::directory_iterator(fs::path(romfs_) / "init.d" / "airframes", ec)) {
      const std::string n = e.path().filename().string();
      const std::string prefix = std::to_string(id) + "_";
      if (n.rfind(prefix, 0) == 0) {
        info.airframe = n;
        info.vehicle_name = n.substr(prefix.size());
      }
    }
  }

  static constexpr uint8_t kArmingStateArmed = 2;  // PX4 vehicle_status ARMING_STATE_ARMED
  static constexpr uint64_t kMiB = 1024 * 1024;

  omnindt::ParamInt<omnindt::params::LOG_MODE> param_mode_{this};
  omnindt::ParamInt<omnindt::params::LOG_RATE_HZ> param_rate_hz_{this};
  omnindt::ParamInt<omnindt::params::LOG_BUF_KB> param_buf_kb_{this};
  omnindt::ParamInt<omnindt::params::LOG_MAX_MB> param_max_mb_{this};
  omnindt::ParamInt<omnindt::params::LOG_MIN_FREE_MB> param_min_free_mb_{this};
  fs::path dir_;
  std::string romfs_;
  logger::LoggerCore core_;
  const orb_metadata *arming_meta_{nullptr};
  int arming_offset_{-1};
  std::unique_ptr<uORB::Subscription> arming_sub_;
  std::vector<uint8_t> status_buf_;
  bool armed_{false};
  bool manual_off_{false};
  bool blocked_{false};           // a file failed: no new one until disarming or `logger on`
  bool reported_failing_{false};  // the console has been told that writes fail
  int session_{0};
  int files_{0};
};

}  // namespace

void register_module_logger(platform::ModuleRegistry &registry, platform::Shell &shell) {
  registry.add(shell, platform::make_module_info<Logger>("logger", "writes the bus to ULog flight logs", kUsage));
}
