#include "platform/module.hpp"

#include <algorithm>
#include <ostream>

namespace platform {

void ModuleBase::print_status(std::ostream &out) const { out << "running\n"; }

int ModuleBase::custom_command(Shell &, const Args &) { return -1; }

void ModuleRegistry::add(Shell &shell, ModuleInfo info) {
  infos_.push_back(std::move(info));
  const std::string name = infos_.back().name;
  shell.add_command(name, infos_.back().description, [this, name](Shell &sh, const Args &args) {
    auto it = std::find_if(infos_.begin(), infos_.end(), [&](const ModuleInfo &m) { return m.name == name; });
    return command(sh, *it, args);
  });
}

bool ModuleRegistry::is_running(const std::string &name) const { return get(name) != nullptr; }

ModuleBase *ModuleRegistry::get(const std::string &name) const {
  for (const Running &r : running_) {
    if (r.name == name) {
      return r.module.get();
    }
  }
  return nullptr;
}

std::vector<std::string> ModuleRegistry::running() const {
  std::vector<std::string> names;
  for (const Running &r : running_) {
    names.push_back(r.name);
  }
  return names;
}

int ModuleRegistry::start(Shell &shell, const std::string &name, const Args &args) {
  auto it = std::find_if(infos_.begin(), infos_.end(), [&](const ModuleInfo &m) { return m.name == name; });
  if (it == infos_.end()) {
    shell.out() << name << ": no such module\n";
    return 1;
  }
  if (is_running(name)) {
    shell.out() << name << ": already running\n";
    return 1;
  }
  std::string error;
  std::unique_ptr<ModuleBase> module = it->start(shell, args, error);
  if (!module) {
    shell.out() << name << ": start failed: " << (error.empty() ? "unknown error" : error) << '\n';
    return 1;
  }
  running_.push_back({name, std::move(module)});
  return 0;
}

int ModuleRegistry::stop(Shell &shell, const std::string &name) {
  auto it = std::find_if(running_.begin(), running_.end(), [&](const Running &r) { return r.name == name; });
  if (it == running_.end()) {
    shell.out() << name << ": not running\n";
    return 1;
  }
  if (WorkItem *item = it->module->work_item()) {
    item->Deinit();
  }
  running_.erase(it);
  return 0;
}

void ModuleRegistry::stop_all(Shell &shell) {
  while (!running_.empty()) {
    stop(shell, running_.back().name);
  }
}

int ModuleRegistry::command(Shell &shell, const ModuleInfo &info, const Args &args) {
  const std::string usage_text = info.name + " <command>\n  start    start the module\n  stop     stop it\n" +
                                 "  status   print state and perf counters\n" + info.usage;
  if (args.size() < 2 || args[1] == "help") {
    shell.out() << info.description << "\nusage: " << usage_text << '\n';
    return args.size() < 2 ? 1 : 0;
  }
  const std::string &verb = args[1];
  ModuleBase *module = get(info.name);
  if (verb == "start") {
    // A running module may give `start` a meaning of its own (ndt_mission start: a cycle).
    if (module != nullptr) {
      const int rc = module->custom_command(shell, args);
      if (rc != -1) return rc;
    }
    return start(shell, info.name, args);
  }
  if (verb == "stop") {
    return stop(shell, info.name);
  }
  if (verb == "status") {
    if (module == nullptr) {
      shell.out() << info.name << ": not running\n";
      return 1;
    }
    shell.out() << info.name << ": ";
    module->print_status(shell.out());
    if (WorkItem *item = module->work_item()) {
      item->run_perf().print(shell.out());
      item->interval_perf().print(shell.out());
    }
    return 0;
  }
  if (module == nullptr) {
    shell.out() << info.name << ": not running\n";
    return 1;
  }
  const int rc = module->custom_command(shell, args);
  if (rc == -1) {
    shell.out() << info.name << ": unknown command '" << verb << "'\nusage: " << usage_text << '\n';
    return 1;
  }
  return rc;
}

}  // namespace platform
