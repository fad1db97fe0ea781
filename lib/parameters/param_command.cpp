#include "parameters/param_command.hpp"

#include <fnmatch.h>

#include <cstdio>
#include <ostream>

#include "parameters/param.hpp"

namespace omnindt {
namespace {

constexpr const char *kUsage =
    "param <command>\n"
    "  show [-c] [pattern]     list parameters (glob pattern, e.g. TA_*; -c: changed only)\n"
    "  set NAME VALUE          set a value (checked against type and range)\n"
    "  set-default NAME VALUE  set the airframe default (the value follows unless changed)\n"
    "  reset NAME|pattern      back to default\n"
    "  reset_all               every parameter back to its declared default\n"
    "  save [file]             write changed parameters atomically (default: the image's file)\n"
    "  load [file]             read a saved file (a corrupt file changes nothing)\n"
    "  describe NAME           print the declaration\n"
    "  status                  counts and the default file";

void show(platform::Shell &sh, int i) {
  const ParamStore &s = ParamStore::instance();
  const ParamInfo &p = s.info(i);
  char line[200];
  std::snprintf(line, sizeof(line), "%c %-16s [%s] %s %s\n", s.is_changed(i) ? '*' : ' ', p.name,
                p.type == ParamType::Float ? "float" : p.type == ParamType::Int32 ? "int32" : "bool",
                s.format(i, s.get(i)).c_str(), p.unit);
  sh.out() << line;
}

int param(platform::Shell &sh, const platform::Args &args) {
  ParamStore &s = ParamStore::instance();
  if (args.size() < 2) {
    return sh.usage("param", kUsage);
  }
  const std::string &verb = args[1];
  if (verb == "show") {
    bool changed_only = false;
    std::string pattern = "*";
    for (size_t i = 2; i < args.size(); ++i) {
      if (args[i] == "-c") {
        changed_only = true;
      } else {
        pattern = args[i];
      }
    }
    int shown = 0;
    for (size_t i = 0; i < kParamCount; ++i) {
      const int idx = static_cast<int>(i);
      if (fnmatch(pattern.c_str(), param_info(i).name, 0) == 0 && (!changed_only || s.is_changed(idx))) {
        show(sh, idx);
        ++shown;
      }
    }
    sh.out() << shown << "/" << kParamCount << " parameters shown (* = changed)\n";
    return 0;
  }
  if (verb == "set" || verb == "set-default") {
    if (args.size() != 4) {
      return sh.usage("param", kUsage);
    }
    const int idx = s.find(args[2]);
    if (idx < 0) {
      sh.out() << "param: unknown parameter '" << args[2] << "'\n";
      return 1;
    }
    Status done = Status::success();
    if (verb == "set") {
      done = s.set_from_string(idx, args[3]);
    } else {
      // Parse with the same rules as set, then move the default.
      double v = 0;
      if (!platform::parse_double(args[3] == "true" ? "1" : args[3] == "false" ? "0" : args[3], v)) {
        done = Status::failure(args[2] + ": '" + args[3] + "' is not a number");
      } else {
        done = s.set_default(idx, v);
      }
    }
    if (!done) {
      sh.out() << "param: " << done.error() << '\n';
      return 1;
    }
    return 0;
  }
  if (verb == "reset") {
    if (args.size() != 3) {
      return sh.usage("param", kUsage);
    }
    int count = 0;
    for (size_t i = 0; i < kParamCount; ++i) {
      if (fnmatch(args[2].c_str(), param_info(i).name, 0) == 0) {
        s.reset(static_cast<int>(i));
        ++count;
      }
    }
    if (count == 0) {
      sh.out() << "param: no parameter matches '" << args[2] << "'\n";
      return 1;
    }
    return 0;
  }
  if (verb == "reset_all") {
    s.reset_all();
    return 0;
  }
  if (verb == "save" || verb == "load") {
    if (args.size() > 3) {
      return sh.usage("param", kUsage);
    }
    const std::string path = args.size() == 3 ? args[2] : s.default_file();
    if (verb == "save") {
      if (const Status saved = s.save(path); !saved) {
        sh.out() << "param save: " << saved.error() << '\n';
        return 1;
      }
      return 0;
    }
    std::vector<std::string> warnings;
    if (const Status loaded = s.load(path, &warnings); !loaded) {
      sh.out() << "param load: " << loaded.error() << " (parameters unchanged)\n";
      return 1;
    }
    for (const std::string &w : warnings) {
      sh.out() << "param load: " << w << '\n';
    }
    return 0;
  }
  if (verb == "describe") {
    if (args.size() != 3 || s.find(args[2]) < 0) {
      return sh.usage("param", kUsage);
    }
    const ParamInfo &p = s.info(s.find(args[2]));
    sh.out() << p.name << " (" << p.module << ", " << p.group << "): " << p.short_description << "\n  "
             << p.long_description << "\n  default " << p.default_value << ", range [" << p.min << ", " << p.max
             << "] " << p.unit << (p.reboot_required ? ", reboot required" : "") << '\n';
    return 0;
  }
  if (verb == "status") {
    int changed = 0;
    for (size_t i = 0; i < kParamCount; ++i) changed += s.is_changed(static_cast<int>(i)) ? 1 : 0;
    sh.out() << kParamCount << " parameters, " << changed << " changed, " << s.update_count()
             << " updates, file " << s.default_file() << '\n';
    return 0;
  }
  sh.out() << "param: unknown command '" << verb << "'\n";
  return sh.usage("param", kUsage);
}

}  // namespace

void register_param_command(platform::Shell &shell) {
  shell.add_command("param", "show, set, save and load parameters", param);
}

}  // namespace omnindt
