#pragma once
// Fixture for functional tests: one module on the real bus, in lockstep, with fresh topics and
// default parameters. advance(us) runs the executor; set_param() goes through the store so the
// module sees a real parameter_update.

#include <gtest/gtest.h>

#include <string>

#include "parameters/param.hpp"
#include "platform/work_queue.hpp"
#include "uorb/DeviceNode.hpp"

namespace omnindt::test {

class FunctionalTest : public ::testing::Test {
 protected:
  // The bus and the parameters are reset here, before a derived fixture's members are built:
  // a Subscription member made before the reset would keep the previous test's generation
  // count and see the new test's messages as already read (or unread) depending on what ran
  // before it.
  FunctionalTest() {
    uORB::Manager::instance().reset_for_tests();
    ParamStore::instance().reset_for_tests();
  }
  void SetUp() override { platform::set_executor(&executor_); }
  void TearDown() override {
    platform::set_executor(nullptr);
    platform::clock_use_realtime();
  }
  void advance(hrt_abstime us) { executor_.run_until(hrt_absolute_time() + us); }
  void run_ready() { executor_.run_ready(); }
  void set_param(const char *name, double value) {
    const int idx = ParamStore::instance().find(name);
    ASSERT_GE(idx, 0) << name;
    const Status set = ParamStore::instance().set(idx, value);
    ASSERT_TRUE(set.ok()) << set.error();
  }

  platform::LockstepExecutor executor_{0};
};

}  // namespace omnindt::test
