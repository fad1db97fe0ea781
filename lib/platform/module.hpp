#pragma once
// Module base and registry (PX4's ModuleBase, as a runtime registry).
//
// A module is a class derived from ModuleBase (and usually from WorkItem); the board lists which
// modules an image contains, and each registers a ModuleInfo. Every module answers the shell as
//   <name> start [args] | stop | status | <custom command> | help
// `status` prints the module's own state and its perf counters.

#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "platform/shell.hpp"
#include "platform/work_queue.hpp"

namespace platform {

class ModuleBase {
 public:
  virtual ~ModuleBase() = default;
  // Module-specific state for `status` (perf counters of its work item are printed after it).
  virtual void print_status(std::ostream &out) const;
  // A command other than stop/status (and `start` while running); return -1 if `args[1]` is
  // not one of yours.
  virtual int custom_command(Shell &shell, const Args &args);
  // The work item to detach on stop (so no Run() races the destructor); nullptr if none.
  virtual WorkItem *work_item() { return nullptr; }
};

struct ModuleInfo {
  std::string name;
  std::string description;   // one line for `help`
  std::string usage;         // full usage text (start options, custom commands)
  // Creates and starts the module; on failure returns nullptr with a message in `error`.
  std::function<std::unique_ptr<ModuleBase>(Shell &, const Args &, std::string &error)> start;
};

class ModuleRegistry {
 public:
  // Registers the module and its shell command.
  void add(Shell &shell, ModuleInfo info);
  bool is_running(const std::string &name) const;
  ModuleBase *get(const std::string &name) const;
  int start(Shell &shell, const std::string &name, const Args &args);
  int stop(Shell &shell, const std::string &name);
  // Stops every running module, most recently started first.
  void stop_all(Shell &shell);
  std::vector<std::string> running() const;
  const std::vector<ModuleInfo> &modules() const { return infos_; }

 private:
  int command(Shell &shell, const ModuleInfo &info, const Args &args);
  struct Running {
    std::string name;
    std::unique_ptr<ModuleBase> module;
  };
  std::vector<ModuleInfo> infos_;
  std::vector<Running> running_;
};

// Convenience for a module class `T` with `static std::unique_ptr<T> create(Shell&, const Args&,
// std::string& error)`.
template <typename T>
ModuleInfo make_module_info(std::string name, std::string description, std::string usage) {
  return ModuleInfo{std::move(name), std::move(description), std::move(usage),
                    [](Shell &shell, const Args &args, std::string &error) -> std::unique_ptr<ModuleBase> {
                      return T::create(shell, args, error);
                    }};
}

}  // namespace platform
