#pragma once
// Boots an omnindt image: picks the executor (lockstep for SITL, threads for real time), loads
// saved parameters, runs ROMFS/init.d/rcS, then runs the shell (interactive, -c or a script),
// and stops every module on shutdown. `Image` is the same boot as a class, so that scenario tests
// and benchmarks run exactly what the executable runs.

#include <memory>
#include <string>

#include "platform/module.hpp"
#include "platform/shell.hpp"
#include "platform/work_queue.hpp"

namespace omnindt {

struct BoardDescription {
  const char *name;                 // e.g. "sitl"
  int default_airframe;             // used when SYS_AUTOSTART is 0
  bool lockstep_by_default;         // SITL: the simulator owns time
  void (*register_modules)(platform::ModuleRegistry &, platform::Shell &);
};

struct ImageOptions {
  int airframe{-1};
  std::string commands;
  std::string script;
  std::string workdir{"omnindt-run"};
  std::string romfs;  // empty: the build's default (the source tree's ROMFS)
  bool realtime{false};
  bool run_rcs{true};
  double speed{1.0};
};

class Image {
 public:
  /// Sets up the executor, the shell with the system commands and the board's modules. `out`
  /// receives the shell's output (std::cout for the executable).
  Image(const BoardDescription &board, ImageOptions options, std::ostream &out);
  ~Image();  // stops every module, detaches the executor
  Image(const Image &) = delete;
  Image &operator=(const Image &) = delete;

  /// Working directory, saved parameters, airframe choice, rcS. 0 on success; otherwise what
  /// went wrong has been printed.
  int boot();
  /// The -c commands, the -s script or the interactive shell; returns the exit code.
  int run();

  platform::Shell &shell() { return *shell_; }
  platform::ModuleRegistry &modules() { return modules_; }
  platform::LockstepExecutor *lockstep() { return lockstep_.get(); }
  const ImageOptions &options() const { return options_; }

 private:
  void addSystemCommands();

  BoardDescription board_;
  ImageOptions options_;
  std::unique_ptr<platform::LockstepExecutor> lockstep_;
  std::unique_ptr<platform::ThreadedExecutor> threaded_;
  std::unique_ptr<platform::Shell> shell_;
  platform::ModuleRegistry modules_;
};

int image_main(int argc, char **argv, const BoardDescription &board);

}  // namespace omnindt
