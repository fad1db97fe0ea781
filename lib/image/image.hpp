#pragma once
// Boots an omnindt image: picks the executor (lockstep for SITL, threads for real time), loads
// saved parameters, runs ROMFS/init.d/rcS, then runs the shell (interactive, -c or a script),
// and stops every module on shutdown.

#include <string>

#include "platform/module.hpp"
#include "platform/shell.hpp"

namespace omnindt {

struct BoardDescription {
  const char *name;                 // e.g. "sitl"
  int default_airframe;             // used when SYS_AUTOSTART is 0
  bool lockstep_by_default;         // SITL: the simulator owns time
  void (*register_modules)(platform::ModuleRegistry &, platform::Shell &);
};

int image_main(int argc, char **argv, const BoardDescription &board);

}  // namespace omnindt
