#pragma once
// The image without modules, for the shell and boot-script targets: the same Image class the
// executable runs (system commands: param, uorb, listener, airframe, ...), in lockstep, booted
// from a scratch ROMFS, a fresh one per input (a `shutdown` ends a shell for good).
// Fuzzed text may name files. Words with a '/' are refused before anything runs (except a few
// special files the shell must survive), so that `param save`, `source` and `airframe` only
// reach the scratch directory, which is also the working directory.

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "FuzzSupport.hpp"
#include "image/image.hpp"
#include "parameters/param.hpp"

namespace omnindt::fuzz {

inline void register_no_modules(platform::ModuleRegistry &, platform::Shell &) {}

inline const BoardDescription &fuzz_board() {
  static const BoardDescription board{"fuzz", 4100, true, &register_no_modules};
  return board;
}

// The scratch ROMFS (with init.d/airframes) and working directory; the process moves into it.
inline const std::string &fuzz_romfs() {
  static const std::string romfs = [] {
    const std::string root = scratch_dir() + "/ROMFS";
    std::filesystem::create_directories(root + "/init.d/airframes");
    if (::chdir(scratch_dir().c_str()) != 0) std::abort();
    return root;
  }();
  return romfs;
}

// False if any word of the text could reach outside the scratch directory.
inline bool stays_in_scratch(std::string_view text) {
  const omnindt::Expected<std::vector<platform::Args>> statements = platform::Shell::tokenize(text);
  if (!statements) return true;  // the shell refuses it
  for (const platform::Args &args : statements.value()) {
    for (const std::string &word : args) {
      if (word.find('/') == std::string::npos) continue;
      if (word == "/dev/null" || word == "/dev/zero" || word == "/nonexistent") continue;
      return false;
    }
  }
  return true;
}

inline ImageOptions fuzz_image_options() {
  ImageOptions o;
  o.romfs = fuzz_romfs();
  o.workdir = scratch_dir() + "/work";
  return o;
}

}  // namespace omnindt::fuzz
