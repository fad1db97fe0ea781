// Every typed accessor refuses a struct whose size is not its topic's, reports it once per
// accessor, and copies nothing either way.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "platform/work_queue.hpp"
#include "uorb/Publication.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/SubscriptionCallback.hpp"
#include "uorb/TypeCheck.hpp"
#include "uorb/topics/cpuload.hpp"
#include "uorb/topics/vehicle_command.hpp"

using namespace uORB;

namespace {

std::vector<std::string> g_reports;
void record(const char *text) { g_reports.emplace_back(text); }

struct TypeCheck : ::testing::Test {
  void SetUp() override {
    Manager::instance().reset_for_tests();
    g_reports.clear();
    set_misuse_reporter(&record);
  }
  void TearDown() override {
    set_misuse_reporter(nullptr);
    Manager::instance().reset_for_tests();
  }
  // A cpuload sample on the bus.
  void publish_load(float value) {
    cpuload_s m{};
    m.timestamp = 1;
    m.load = value;
    ASSERT_TRUE(pub_.publish(m));
  }
  Publication<cpuload_s> pub_{ORB_ID(cpuload)};
};

static_assert(sizeof(vehicle_command_s) != sizeof(cpuload_s), "the tests need a struct of another size");

}  // namespace

TEST_F(TypeCheck, SubscriptionRefusesAStructOfAnotherTopicAndReportsOnce) {
  Subscription sub{ORB_ID(cpuload)};
  publish_load(0.5f);
  vehicle_command_s wrong{};
  wrong.command = 1234;
  EXPECT_FALSE(sub.update(&wrong));
  EXPECT_FALSE(sub.copy(&wrong));
  EXPECT_FALSE(sub.update(&wrong));
  EXPECT_EQ(wrong.command, 1234u) << "nothing was copied into the wrong struct";
  ASSERT_EQ(g_reports.size(), 1u) << "one report per accessor object, not per call";
  EXPECT_NE(g_reports[0].find("cpuload"), std::string::npos) << g_reports[0];
  EXPECT_NE(g_reports[0].find("refused"), std::string::npos) << g_reports[0];
  // The refused calls consumed nothing: the right struct still gets the unread sample.
  cpuload_s right{};
  EXPECT_TRUE(sub.update(&right));
  EXPECT_FLOAT_EQ(right.load, 0.5f);
}

TEST_F(TypeCheck, SubscriptionIntervalChecksUpdateAndCopy) {
  SubscriptionInterval sub{ORB_ID(cpuload), 1000};
  publish_load(0.25f);
  vehicle_command_s wrong{};
  EXPECT_FALSE(sub.update(&wrong));
  EXPECT_FALSE(sub.copy(&wrong));
  EXPECT_EQ(g_reports.size(), 2u);  // the interval's own check, then its inner subscription's
  cpuload_s right{};
  EXPECT_TRUE(sub.updated()) << "a refused update neither consumes the sample nor starts the interval";
  EXPECT_TRUE(sub.update(&right));
  EXPECT_FLOAT_EQ(right.load, 0.25f);
}

TEST_F(TypeCheck, CallbackSubscriptionChecksItsTypedAccessors) {
  platform::LockstepExecutor exec{0};
  platform::set_executor(&exec);
  struct Item : platform::WorkItem {
    Item() : WorkItem("type_check_item", platform::wq_configurations::test1) {}
    void Run() override {}
  };
  {
    Item item;
    SubscriptionCallbackWorkItem sub{&item, ORB_ID(cpuload)};
    ASSERT_TRUE(sub.registerCallback());
    publish_load(0.75f);
    vehicle_command_s wrong{};
    EXPECT_FALSE(sub.update(&wrong));
    EXPECT_FALSE(sub.copy(&wrong));
    EXPECT_EQ(g_reports.size(), 1u);
    cpuload_s right{};
    EXPECT_TRUE(sub.update(&right));
    EXPECT_FLOAT_EQ(right.load, 0.75f);
  }
  platform::set_executor(nullptr);
  platform::clock_use_realtime();
}

TEST_F(TypeCheck, PublicationOfAnotherTopicsStructPublishesNothing) {
  Publication<vehicle_command_s> wrong_pub{ORB_ID(cpuload)};
  PublicationMulti<vehicle_command_s> wrong_multi{ORB_ID(cpuload)};
  EXPECT_FALSE(wrong_pub.advertise());
  EXPECT_FALSE(wrong_pub.publish(vehicle_command_s{}));
  EXPECT_FALSE(wrong_pub.publish(vehicle_command_s{}));
  EXPECT_FALSE(wrong_multi.publish(vehicle_command_s{}));
  EXPECT_FALSE(wrong_pub.advertised());
  EXPECT_FALSE(wrong_multi.advertised());
  EXPECT_EQ(g_reports.size(), 2u);  // once per publication
  Subscription sub{ORB_ID(cpuload)};
  EXPECT_FALSE(sub.advertised()) << "the refused publications did not create the topic";
}

TEST_F(TypeCheck, MatchingStructsPassWithoutAReport) {
  Subscription sub{ORB_ID(cpuload)};
  SubscriptionInterval interval{ORB_ID(cpuload)};
  publish_load(0.125f);
  cpuload_s a{}, b{};
  EXPECT_TRUE(sub.update(&a));
  EXPECT_TRUE(interval.update(&b));
  EXPECT_TRUE(sub.copy(&a));
  EXPECT_TRUE(interval.copy(&b));
  EXPECT_FLOAT_EQ(a.load, 0.125f);
  EXPECT_FLOAT_EQ(b.load, 0.125f);
  EXPECT_TRUE(g_reports.empty());
}
