#include "platform/work_queue.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

using namespace platform;
using namespace time_literals;

namespace {

// Records (time, name) of every run into a shared trace.
class TraceItem : public WorkItem {
 public:
  TraceItem(const char *name, const wq_config_t &config, std::vector<std::string> &trace)
      : WorkItem(name, config), trace_(trace) {}
  std::function<void()> on_run;

 protected:
  void Run() override {
    trace_.push_back(std::to_string(hrt_absolute_time()) + " " + ItemName());
    if (on_run) on_run();
  }

 private:
  std::vector<std::string> &trace_;
};

struct LockstepFixture : ::testing::Test {
  LockstepExecutor exec{0};
  void SetUp() override { set_executor(&exec); }
  void TearDown() override {
    set_executor(nullptr);
    clock_use_realtime();
  }
};

}  // namespace

TEST_F(LockstepFixture, IntervalItemsRunAtTheirDeadlinesAndTimeStopsAtTheEnd) {
  std::vector<std::string> trace;
  TraceItem fast("fast", wq_configurations::rate_ctrl, trace);
  TraceItem slow("slow", wq_configurations::lp_default, trace);
  fast.ScheduleOnInterval(2_ms);
  slow.ScheduleOnInterval(5_ms);
  exec.run_until(10_ms);
  EXPECT_EQ(hrt_absolute_time(), 10_ms);
  const std::vector<std::string> expected{"2000 fast", "4000 fast", "5000 slow", "6000 fast",
                                          "8000 fast", "10000 fast", "10000 slow"};
  EXPECT_EQ(trace, expected);
}

TEST_F(LockstepFixture, HigherPriorityRunsFirstThenFirstScheduled) {
  std::vector<std::string> trace;
  TraceItem low("low", wq_configurations::lp_default, trace);
  TraceItem high("high", wq_configurations::rate_ctrl, trace);
  TraceItem mid1("mid1", wq_configurations::hp_default, trace);
  TraceItem mid2("mid2", wq_configurations::hp_default, trace);
  low.ScheduleNow();
  mid2.ScheduleNow();
  mid1.ScheduleNow();
  high.ScheduleNow();
  high.ScheduleNow();  // already queued: no second run
  exec.run_ready();
  const std::vector<std::string> expected{"0 high", "0 mid2", "0 mid1", "0 low"};
  EXPECT_EQ(trace, expected);
}

TEST_F(LockstepFixture, DelayedRunsOnceAndClearCancels) {
  std::vector<std::string> trace;
  TraceItem once("once", wq_configurations::hp_default, trace);
  TraceItem cancelled("cancelled", wq_configurations::hp_default, trace);
  once.ScheduleDelayed(3_ms);
  cancelled.ScheduleOnInterval(1_ms);
  cancelled.ScheduleClear();
  exec.run_until(20_ms);
  ASSERT_EQ(trace.size(), 1u);
  EXPECT_EQ(trace[0], "3000 once");
}

TEST_F(LockstepFixture, ItemScheduledFromRunRunsInTheSameInstant) {
  std::vector<std::string> trace;
  TraceItem consumer("consumer", wq_configurations::hp_default, trace);
  TraceItem producer("producer", wq_configurations::rate_ctrl, trace);
  producer.on_run = [&] { consumer.ScheduleNow(); };
  producer.ScheduleOnInterval(1_ms);
  exec.run_until(2_ms);
  const std::vector<std::string> expected{"1000 producer", "1000 consumer", "2000 producer", "2000 consumer"};
  EXPECT_EQ(trace, expected);
}

TEST_F(LockstepFixture, DeinitIgnoresLaterSchedules) {
  std::vector<std::string> trace;
  TraceItem item("item", wq_configurations::hp_default, trace);
  item.ScheduleOnInterval(1_ms);
  item.Deinit();
  item.ScheduleNow();
  exec.run_until(5_ms);
  EXPECT_TRUE(trace.empty());
}

TEST(Lockstep, TwoRunsGiveIdenticalTraces) {
  auto run_once = [] {
    LockstepExecutor exec{0};
    set_executor(&exec);
    std::vector<std::string> trace;
    std::vector<std::unique_ptr<TraceItem>> items;
    const wq_config_t *configs[] = {&wq_configurations::rate_ctrl, &wq_configurations::hp_default,
                                    &wq_configurations::lp_default, &wq_configurations::sim};
    static const char *names[] = {"a", "b", "c", "d", "e", "f", "g", "h"};
    for (int i = 0; i < 8; ++i) {
      items.push_back(std::make_unique<TraceItem>(names[i], *configs[i % 4], trace));
    }
    for (int i = 0; i < 8; ++i) {
      TraceItem *next = items[(i + 3) % 8].get();
      items[i]->on_run = [next, &trace] {
        if (trace.size() % 3 == 0) next->ScheduleNow();
      };
      items[i]->ScheduleOnInterval(static_cast<hrt_abstime>(700 + 130 * i));
    }
    exec.run_until(200_ms);
    items.clear();
    set_executor(nullptr);
    clock_use_realtime();
    return trace;
  };
  const auto first = run_once();
  const auto second = run_once();
  EXPECT_GT(first.size(), 1000u);
  EXPECT_EQ(first, second);
}

TEST(Lockstep, ClockNeverGoesBackwards) {
  clock_use_lockstep(5_ms);
  EXPECT_FALSE(clock_set_lockstep_time(4_ms));
  EXPECT_EQ(hrt_absolute_time(), 5_ms);
  EXPECT_TRUE(clock_set_lockstep_time(6_ms));
  EXPECT_EQ(hrt_absolute_time(), 6_ms);
  clock_use_realtime();
}

namespace {
class CountingItem : public WorkItem {
 public:
  explicit CountingItem(const wq_config_t &config) : WorkItem("counting", config) {}
  std::atomic<int> runs{0};
  std::atomic<std::thread::id> thread_id{};

 protected:
  void Run() override {
    thread_id.store(std::this_thread::get_id());
    runs.fetch_add(1);
  }
};

bool wait_for(const std::function<bool()> &cond) {
  for (int i = 0; i < 2000 && !cond(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return cond();
}
}  // namespace

TEST(ThreadedExecutor, ScheduleNowRunsOnTheQueueThread) {
  ThreadedExecutor exec;
  set_executor(&exec);
  {
    CountingItem item(wq_configurations::test1);
    item.ScheduleNow();
    ASSERT_TRUE(wait_for([&] { return item.runs.load() == 1; }));
    EXPECT_NE(item.thread_id.load(), std::this_thread::get_id());
    item.Deinit();
  }
  set_executor(nullptr);
}

TEST(ThreadedExecutor, IntervalRunsRepeatedlyAndStopsAfterDeinit) {
  ThreadedExecutor exec;
  set_executor(&exec);
  {
    CountingItem item(wq_configurations::test2);
    item.ScheduleOnInterval(1000);
    ASSERT_TRUE(wait_for([&] { return item.runs.load() >= 20; }));
    item.Deinit();
    const int after = item.runs.load();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    EXPECT_EQ(item.runs.load(), after);
  }
  set_executor(nullptr);
}
