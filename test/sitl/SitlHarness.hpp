#pragma once
// Runs the SITL image inside a test: the board's modules on the real bus, in lockstep, driven by
// shell commands exactly as rcS and a user would. advance(s) lets simulated time pass.

#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "parameters/param.hpp"
#include "parameters/param_command.hpp"
#include "platform/module.hpp"
#include "platform/shell.hpp"
#include "platform/work_queue.hpp"
#include "uorb/DeviceNode.hpp"
#include "uorb/uorb_commands.hpp"

void register_sitl_modules(platform::ModuleRegistry &registry, platform::Shell &shell);

namespace omnindt::test {

class SitlHarness {
 public:
  SitlHarness() {
    uORB::Manager::instance().reset_for_tests();
    ParamStore::instance().reset_for_tests();
    platform::set_executor(&executor_);
    shell_.set_waiter([this](hrt_abstime us) { executor_.run_until(hrt_absolute_time() + us); });
    register_param_command(shell_);
    uORB::register_commands(shell_);
    register_sitl_modules(modules_, shell_);
  }
  ~SitlHarness() {
    modules_.stop_all(shell_);
    platform::set_executor(nullptr);
    platform::clock_use_realtime();
  }
  // Runs commands; fails the test (with the shell's output) if one fails.
  void run(const std::string &commands) {
    const int rc = shell_.execute(commands, true);
    EXPECT_EQ(rc, 0) << "commands: " << commands << "\noutput:\n" << out_.str();
  }
  void advance(double seconds) { executor_.run_until(hrt_absolute_time() + static_cast<hrt_abstime>(seconds * 1e6)); }
  double now() const { return static_cast<double>(hrt_absolute_time()) * 1e-6; }
  std::string output() const { return out_.str(); }
  platform::ModuleRegistry &modules() { return modules_; }

 private:
  platform::LockstepExecutor executor_{0};
  std::ostringstream out_;
  platform::Shell shell_{out_};
  platform::ModuleRegistry modules_;
};

}  // namespace omnindt::test
