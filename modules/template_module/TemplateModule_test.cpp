// Functional tests: template_module on the real bus, in lockstep. A copied module starts from
// these: publish what the module reads, advance time, check what it did.
#include "TemplateModule.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "platform/shell.hpp"
#include "support/FunctionalTest.hpp"
#include "uorb/Publication.hpp"

using namespace omnindt;

namespace {

class TemplateModuleTest : public test::FunctionalTest {
 protected:
  void SetUp() override {
    FunctionalTest::SetUp();
    std::string error;
    module_ = TemplateModule::create(shell_, {"template_module", "start"}, error);
    ASSERT_NE(module_, nullptr) << error;
  }
  void TearDown() override {
    module_.reset();
    FunctionalTest::TearDown();
  }
  void publish_speed(float vx, float vy, bool valid = true) {
    vehicle_local_position_s p{};
    p.timestamp = hrt_absolute_time();
    p.vx = vx;
    p.vy = vy;
    p.v_xy_valid = valid;
    position_pub_.publish(p);
    advance(10000);
  }

  std::ostringstream out_;
  platform::Shell shell_{out_};
  std::unique_ptr<TemplateModule> module_;
  uORB::Publication<vehicle_local_position_s> position_pub_{ORB_ID(vehicle_local_position)};
};

TEST_F(TemplateModuleTest, KeepsTheHighestSpeedAndWarnsOncePerCrossing) {
  publish_speed(3.f, 4.f);  // 5 m/s: not above the 5 m/s default
  EXPECT_FLOAT_EQ(module_->maxSpeed(), 5.f);
  EXPECT_EQ(module_->warnings(), 0);
  publish_speed(6.f, 0.f);
  publish_speed(7.f, 0.f);  // still above: no second warning
  publish_speed(1.f, 0.f);
  publish_speed(0.f, -8.f);  // a second crossing
  EXPECT_FLOAT_EQ(module_->maxSpeed(), 8.f);
  EXPECT_EQ(module_->warnings(), 2);
}

TEST_F(TemplateModuleTest, ReadsItsParameterWhenItChanges) {
  set_param("TPL_SPEED_WARN", 1.0);
  advance(1'000'000);  // parameter_update is read at most once a second
  publish_speed(2.f, 0.f);
  EXPECT_EQ(module_->warnings(), 1);
}

TEST_F(TemplateModuleTest, IgnoresInvalidAndNonFiniteEstimates) {
  publish_speed(20.f, 0.f, false);
  publish_speed(NAN, 0.f);
  EXPECT_EQ(module_->maxSpeed(), 0.f);
  EXPECT_EQ(module_->warnings(), 0);
}

TEST_F(TemplateModuleTest, RefusesOptionsItDoesNotKnow) {
  std::string error;
  EXPECT_EQ(TemplateModule::create(shell_, {"template_module", "start", "-x"}, error), nullptr);
  EXPECT_NE(error.find("takes no options"), std::string::npos);
}

}  // namespace
