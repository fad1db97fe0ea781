#pragma once
// Boots the SITL image inside a test exactly as `omnindt` boots it (boards/sitl: the module
// table, the airframe, ROMFS/init.d/rcS with every module and the logger), in lockstep, in a
// working directory of its own; the test then drives it with shell commands, as a user would,
// and lets simulated time pass with advance(). A failing test keeps its directory (parameters
// and the flight's ULog under build/test-runs/<Suite>.<Test>/) to look at; a passing one removes
// it unless OMNINDT_KEEP_RUNS is set.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>

#include "parameters/param.hpp"
#include "platform/module.hpp"
#include "platform/shell.hpp"
#include "platform/work_queue.hpp"
#include "sitl/board.hpp"
#include "uorb/DeviceNode.hpp"

#ifndef OMNINDT_TEST_RUN_DIR
#define OMNINDT_TEST_RUN_DIR "test-runs"
#endif

namespace omnindt::test {

class SitlHarness {
 public:
  /// `before_boot`: commands run after the saved parameters would load and before rcS, like a
  /// parameter file the user saved (e.g. "param set SIM_SEED 3"). `suffix` tells apart several
  /// images booted by one test.
  explicit SitlHarness(const std::string &before_boot = "", const std::string &suffix = "") {
    uORB::Manager::instance().reset_for_tests();
    ParamStore::instance().reset_for_tests();
    const ::testing::TestInfo *info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "sitl";
    for (char &c : name) if (c == '/') c = '_';
    workdir_ = std::string(OMNINDT_TEST_RUN_DIR) + "/" + name + suffix;
    std::error_code ec;
    std::filesystem::remove_all(workdir_, ec);
    ImageOptions options;
    options.workdir = workdir_;
    options.run_rcs = false;
    image_ = std::make_unique<Image>(boards::sitl(), options, out_);
    EXPECT_EQ(image_->boot(), 0) << out_.str();
    if (!before_boot.empty()) run(before_boot);
    EXPECT_EQ(image_->shell().run_file(image_->options().romfs + "/init.d/rcS", false), 0) << out_.str();
  }
  ~SitlHarness() {
    image_.reset();
    const ::testing::TestInfo *info = ::testing::UnitTest::GetInstance()->current_test_info();
    const bool failed = info && info->result() && info->result()->Failed();
    if (!failed && !std::getenv("OMNINDT_KEEP_RUNS")) {
      std::error_code ec;
      std::filesystem::remove_all(workdir_, ec);
    } else if (failed) {
      std::printf("SITL run kept for inspection: %s (log/ has the ULog)\n", workdir_.c_str());
    }
  }
  // Runs commands; fails the test (with the shell's output) if one fails.
  void run(const std::string &commands) {
    const int rc = image_->shell().execute(commands, true);
    EXPECT_EQ(rc, 0) << "commands: " << commands << "\noutput:\n" << out_.str();
  }
  // Runs commands and returns their exit code (for commands that are expected to be refused).
  int try_run(const std::string &commands) { return image_->shell().execute(commands, true); }
  void advance(double seconds) {
    image_->lockstep()->run_until(hrt_absolute_time() + static_cast<hrt_abstime>(seconds * 1e6));
  }
  double now() const { return static_cast<double>(hrt_absolute_time()) * 1e-6; }
  std::string output() const { return out_.str(); }
  platform::ModuleRegistry &modules() { return image_->modules(); }
  const std::string &workdir() const { return workdir_; }

 private:
  std::ostringstream out_;
  std::string workdir_;
  std::unique_ptr<Image> image_;
};

}  // namespace omnindt::test
