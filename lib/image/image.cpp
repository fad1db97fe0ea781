#include "image/image.hpp"

#include <algorithm>
#include <cstdlib>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "parameters/param.hpp"
#include "parameters/param_command.hpp"
#include "platform/perf_counter.hpp"
#include "platform/romfs.hpp"
#include "platform/work_queue.hpp"
#include "uorb/uorb_commands.hpp"

#ifndef OMNINDT_DEFAULT_ROMFS
#define OMNINDT_DEFAULT_ROMFS "ROMFS"
#endif
#ifndef OMNINDT_VERSION
#define OMNINDT_VERSION "unknown"
#endif

namespace omnindt {
namespace {

constexpr const char *kUsage =
    "usage: omnindt [options]\n"
    "  -a <id>        airframe (SYS_AUTOSTART) to boot, e.g. 4001\n"
    "  -c \"a; b\"      run commands after boot, then shut down (exit code: first failure)\n"
    "  -s <file>      run a script after boot, then shut down\n"
    "  -d <dir>       working directory for parameters and logs (default: ./omnindt-run)\n"
    "  -r <dir>       ROMFS root (default: $OMNINDT_ROMFS if set, else the source tree's ROMFS)\n"
    "  --realtime     real-time clock and one thread per work queue (as on hardware)\n"
    "  --speed <x>    interactive lockstep: simulated seconds per wall second (default 1)\n"
    "  --no-rcS       do not run the startup script\n"
    "  -h             this text\n"
    "Without -c or -s the shell reads commands from stdin.\n";


// SYS_AUTOSTART's range; interactive speed: from a thousandth of real time to as fast as the
// machine goes (virtual time steps stay bounded by the wall clock between polls).
constexpr long long kMaxAirframeId = 9999999;
constexpr double kMinSpeed = 1e-3;
constexpr double kMaxSpeed = 1e4;

bool parseOptions(int argc, char **argv, ImageOptions &o, bool lockstep_default) {
  o.realtime = !lockstep_default;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](std::string &out) {
      if (i + 1 >= argc) return false;
      out = argv[++i];
      return true;
    };
    std::string v;
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      std::exit(0);
    } else if (a == "-a") {
      if (!value(v)) return false;
      const omnindt::Expected<long long> id = platform::parse_int_in(v, 0, kMaxAirframeId);
      if (!id) {
        std::cerr << "omnindt: -a: " << id.error() << '\n';
        return false;
      }
      o.airframe = static_cast<int>(id.value());
    } else if (a == "-c") {
      if (!value(o.commands)) return false;
    } else if (a == "-s") {
      if (!value(o.script)) return false;
    } else if (a == "-d") {
      if (!value(o.workdir)) return false;
    } else if (a == "-r") {
      if (!value(o.romfs)) return false;
    } else if (a == "--realtime") {
      o.realtime = true;
    } else if (a == "--speed") {
      if (!value(v)) return false;
      const omnindt::Expected<double> speed = platform::parse_double_in(v, kMinSpeed, kMaxSpeed);
      if (!speed) {
        std::cerr << "omnindt: --speed: " << speed.error() << '\n';
        return false;
      }
      o.speed = speed.value();
    } else if (a == "--no-rcS") {
      o.run_rcs = false;
    } else {
      std::cerr << "omnindt: unknown option '" << a << "'\n";
      return false;
    }
  }
  return true;
}

// `airframe load [id]` / `airframe list`: airframe files are ROMFS/init.d/airframes/<id>_<name>.
int airframeCommand(platform::Shell &sh, const platform::Args &args, const std::string &romfs, int board_default) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(romfs) / "init.d" / "airframes";
  if (args.size() >= 2 && args[1] == "list") {
    std::error_code ec;
    for (const auto &entry : fs::directory_iterator(dir, ec)) {
      sh.out() << "  " << entry.path().filename().string() << '\n';
    }
    return ec ? 1 : 0;
  }
  if (args.size() < 2 || args.size() > 3 || args[1] != "load") {
    return sh.usage("airframe", "airframe load [id] | airframe list   (no id: SYS_AUTOSTART, 0 = board default)");
  }
  ParamStore &params = ParamStore::instance();
  long long id = params.get_int32(params.find("SYS_AUTOSTART"));
  if (args.size() == 3) {
    const omnindt::Expected<long long> given = platform::parse_int_in(args[2], 0, kMaxAirframeId);
    if (!given) {
      sh.out() << "airframe: " << given.error() << '\n';
      return sh.usage("airframe", "airframe load [id]");
    }
    id = given.value();
  }
  if (id == 0) {
    id = board_default;
  }
  std::error_code ec;
  for (const auto &entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(std::to_string(id) + "_", 0) == 0) {
      sh.out() << "airframe: " << name << '\n';
      // An airframe sets parameters; a `shutdown` in it would end the image before the job.
      const std::string previous = sh.refuse_shutdown("an airframe file cannot end the image");
      const int rc = sh.run_file(entry.path().string(), false);
      sh.refuse_shutdown(previous);
      return rc;
    }
  }
  sh.out() << "airframe: no airframe " << id << " in " << dir.string() << '\n';
  return 1;
}

// Interactive lockstep: let virtual time follow the wall clock (times speed) while waiting for
// a line on stdin.
int interactiveLockstep(platform::Shell &sh, platform::LockstepExecutor &exec, double speed) {
  std::string line;
  hrt_abstime wall_prev = platform::wall_time_us();
  sh.out() << "omnindt> " << std::flush;
  while (!sh.shutdown_requested()) {
    pollfd pfd{STDIN_FILENO, POLLIN, 0};
    const int ready = ::poll(&pfd, 1, 2);
    const hrt_abstime wall_now = platform::wall_time_us();
    exec.run_until(hrt_absolute_time() + static_cast<hrt_abstime>(static_cast<double>(wall_now - wall_prev) * speed));
    wall_prev = wall_now;
    if (ready > 0) {
      if (!std::getline(std::cin, line)) {
        break;
      }
      sh.execute(line, true);
      if (!sh.shutdown_requested()) sh.out() << "omnindt> " << std::flush;
    }
  }
  return 0;
}

}  // namespace

Image::Image(const BoardDescription &board, ImageOptions options, std::ostream &out)
    : board_(board), options_(std::move(options)) {
  if (options_.romfs.empty()) {
    // OMNINDT_ROMFS lets one build boot another ROMFS (a copy being edited, an installed one).
    const char *from_environment = std::getenv("OMNINDT_ROMFS");
    options_.romfs = from_environment != nullptr && *from_environment != '\0' ? from_environment : OMNINDT_DEFAULT_ROMFS;
  }
  platform::set_romfs_root(options_.romfs);
  if (options_.realtime) {
    platform::clock_use_realtime();
    threaded_ = std::make_unique<platform::ThreadedExecutor>();
    platform::set_executor(threaded_.get());
  } else {
    lockstep_ = std::make_unique<platform::LockstepExecutor>(0);
    platform::set_executor(lockstep_.get());
  }
  shell_ = std::make_unique<platform::Shell>(out);
  if (lockstep_) {
    platform::LockstepExecutor *exec = lockstep_.get();
    shell_->set_waiter([exec](hrt_abstime us) { exec->run_until(hrt_absolute_time() + us); });
  }
  addSystemCommands();
  board_.register_modules(modules_, *shell_);
}

Image::~Image() {
  modules_.stop_all(*shell_);
  platform::set_executor(nullptr);
  if (lockstep_) platform::clock_use_realtime();
  shell_->out() << std::flush;
}

void Image::addSystemCommands() {
  platform::Shell &shell = *shell_;
  register_param_command(shell);
  uORB::register_commands(shell);
  shell.add_command("work_queue", "work_queue status: queues, items, rates", [](platform::Shell &sh, const platform::Args &a) {
    if (a.size() != 2 || a[1] != "status") return sh.usage("work_queue", "work_queue status");
    platform::executor().print_status(sh.out());
    return 0;
  });
  shell.add_command("perf", "print every perf counter", [](platform::Shell &sh, const platform::Args &) {
    platform::PerfCounter::print_all(sh.out());
    return 0;
  });
  const std::string board_name = board_.name;
  const bool realtime = options_.realtime;
  shell.add_command("ver", "version and board", [board_name, realtime](platform::Shell &sh, const platform::Args &) {
    sh.out() << "omnindt " << OMNINDT_VERSION << ", board " << board_name << ", " << (realtime ? "real time" : "lockstep")
             << '\n';
    return 0;
  });
  shell.add_command("ps", "running modules", [this](platform::Shell &sh, const platform::Args &) {
    for (const std::string &name : modules_.running()) sh.out() << "  " << name << '\n';
    return 0;
  });
  const std::string romfs = options_.romfs;
  const int board_default = board_.default_airframe;
  shell.add_command("airframe", "load or list airframe files", [romfs, board_default](platform::Shell &sh, const platform::Args &a) {
    return airframeCommand(sh, a, romfs, board_default);
  });
}

int Image::boot() {
  std::ostream &out = shell_->out();
  std::error_code ec;
  if (!std::filesystem::is_directory(options_.romfs, ec)) {
    out << "omnindt: ROMFS root '" << options_.romfs << "' is not a directory\n";
    return 1;
  }
  std::filesystem::create_directories(options_.workdir, ec);
  if (ec) {
    out << "omnindt: cannot create " << options_.workdir << ": " << ec.message() << '\n';
    return 1;
  }
  ParamStore &params = ParamStore::instance();
  params.set_default_file(options_.workdir + "/parameters.txt");
  if (std::filesystem::exists(params.default_file())) {
    std::vector<std::string> warnings;
    if (const Status loaded = params.load(params.default_file(), &warnings); !loaded) {
      out << "param: " << loaded.error() << "; booting with defaults\n";
    }
    for (const auto &w : warnings) out << "param: " << w << '\n';
  }
  if (params.get_bool(params.find("SYS_AUTOCONFIG"))) {
    // Everything back to its default except the airframe choice, and the file rewritten so that
    // the flag is cleared: the reset happens once, not at every boot.
    const int autostart_index = params.find("SYS_AUTOSTART");
    const int32_t autostart = params.get_int32(autostart_index);
    params.reset_all();
    (void)params.set(autostart_index, autostart);  // the value was valid a moment ago
    if (const Status saved = params.save(params.default_file()); !saved) {
      out << "param: " << saved.error() << '\n';
      return 1;
    }
    out << "param: SYS_AUTOCONFIG set: parameters reset to defaults (SYS_AUTOSTART kept), flag cleared\n";
  }
  if (options_.airframe >= 0) {
    if (const Status set = params.set(params.find("SYS_AUTOSTART"), options_.airframe); !set) {
      out << "omnindt: " << set.error() << '\n';
      return 2;
    }
  }
  if (options_.run_rcs) {
    const std::string rcs = options_.romfs + "/init.d/rcS";
    const std::string previous = shell_->refuse_shutdown("the startup script cannot end the image");
    const int rc = shell_->run_file(rcs, false);
    shell_->refuse_shutdown(previous);
    if (rc != 0) {
      out << "rcS: finished with errors (see above)\n";
      return 1;
    }
  }
  return 0;
}

int Image::run() {
  if (!options_.commands.empty()) return shell_->execute(options_.commands, true);
  if (!options_.script.empty()) return shell_->run_file(options_.script, true);
  const bool terminal = isatty(STDIN_FILENO) != 0;
  if (terminal) {
    // A line typed while a command refreshes (uorb top) stops it, as a key does in PX4's shell.
    shell_->set_interrupt_check([] {
      pollfd pfd{STDIN_FILENO, POLLIN, 0};
      if (::poll(&pfd, 1, 0) <= 0) return false;
      std::string discarded;
      std::getline(std::cin, discarded);
      return true;
    });
  }
  if (lockstep_ && terminal) {
    // At the prompt virtual time follows the wall clock: so does a command that waits.
    platform::LockstepExecutor *exec = lockstep_.get();
    const double speed = options_.speed;
    shell_->set_waiter([exec, speed](hrt_abstime us) {
      const hrt_abstime target = hrt_absolute_time() + us;
      hrt_abstime wall_prev = platform::wall_time_us();
      while (hrt_absolute_time() < target) {
        ::poll(nullptr, 0, 2);
        const hrt_abstime wall_now = platform::wall_time_us();
        const auto step = static_cast<hrt_abstime>(static_cast<double>(wall_now - wall_prev) * speed);
        exec->run_until(std::min(target, hrt_absolute_time() + step));
        wall_prev = wall_now;
      }
    });
    return interactiveLockstep(*shell_, *lockstep_, options_.speed);
  }
  return shell_->run_interactive(std::cin, terminal);
}

int image_main(int argc, char **argv, const BoardDescription &board) {
  // A file that reaches the size limit (ulimit -f) must fail its write (EFBIG), which the logger
  // reports and survives, rather than kill the flight stack.
  ::signal(SIGXFSZ, SIG_IGN);
  ImageOptions opt;
  if (!parseOptions(argc, argv, opt, board.lockstep_by_default)) {
    std::cerr << kUsage;
    return 2;
  }
  Image image(board, opt, std::cout);
  const int booted = image.boot();
  if (booted != 0) return booted;
  return image.run();
}

}  // namespace omnindt
