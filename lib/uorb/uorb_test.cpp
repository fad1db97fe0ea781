#include <algorithm>
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <sstream>
#include <thread>
#include <vector>

#include "platform/shell.hpp"
#include "platform/work_queue.hpp"
#include "uorb/Publication.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/SubscriptionCallback.hpp"
#include "uorb/SubscriptionMultiArray.hpp"
#include "uorb/message_format.hpp"
#include "uorb/topics/cpuload.hpp"
#include "uorb/topics/echometer_ascan.hpp"
#include "uorb/topics/uorb_topics.hpp"
#include "uorb/uorb_commands.hpp"
#include "uorb/topics/vehicle_command.hpp"

using namespace uORB;
using namespace time_literals;

// Counts heap allocations made by this test binary, to prove the publish path makes none.
namespace {
std::atomic<uint64_t> g_allocations{0};
}
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"  // our new is malloc, so free is right
void *operator new(size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void *p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void *p) noexcept { std::free(p); }
void operator delete(void *p, size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace {
struct Bus : ::testing::Test {
  void SetUp() override { Manager::instance().reset_for_tests(); }
  void TearDown() override { Manager::instance().reset_for_tests(); }
};
cpuload_s load(float value) {
  cpuload_s m{};
  m.timestamp = 1;
  m.load = value;
  return m;
}
}  // namespace

TEST_F(Bus, GeneratedMetadataMatchesTheStructs) {
  EXPECT_EQ(ORB_ID(cpuload)->o_size, sizeof(cpuload_s));
  EXPECT_EQ(ORB_ID(vehicle_command)->o_queue, 8);
  EXPECT_EQ(ORB_ID(cpuload)->o_queue, 1);
  EXPECT_EQ(topics()[static_cast<size_t>(ORB_ID::cpuload)], ORB_ID(cpuload));
  EXPECT_EQ(topic_by_name("vehicle_command"), ORB_ID(vehicle_command));
  EXPECT_EQ(topic_by_name("nope"), nullptr);
  EXPECT_GE(sizeof(echometer_ascan_s), 1000u);
}

TEST_F(Bus, SubscribeBeforeAdvertiseThenReceive) {
  Subscription sub{ORB_ID(cpuload)};
  EXPECT_FALSE(sub.advertised());
  EXPECT_FALSE(sub.updated());
  cpuload_s out{};
  EXPECT_FALSE(sub.copy(&out));
  Publication<cpuload_s> pub{ORB_ID(cpuload)};
  EXPECT_TRUE(pub.publish(load(0.25f)));
  EXPECT_TRUE(sub.advertised());
  EXPECT_TRUE(sub.updated());
  EXPECT_TRUE(sub.update(&out));
  EXPECT_FLOAT_EQ(out.load, 0.25f);
  EXPECT_FALSE(sub.updated());
  EXPECT_FALSE(sub.update(&out));
  EXPECT_TRUE(sub.copy(&out));  // copy() gives the latest even when read
}

TEST_F(Bus, LateSubscriberSeesTheLatestSampleAsNew) {
  Publication<cpuload_s> pub{ORB_ID(cpuload)};
  pub.publish(load(1));
  pub.publish(load(2));
  Subscription sub{ORB_ID(cpuload)};
  cpuload_s out{};
  ASSERT_TRUE(sub.update(&out));
  EXPECT_FLOAT_EQ(out.load, 2.f);
  EXPECT_FALSE(sub.update(&out));
}

TEST_F(Bus, SingleSlotTopicGivesLatestAndCountsSkipped) {
  Publication<cpuload_s> pub{ORB_ID(cpuload)};
  Subscription sub{ORB_ID(cpuload)};
  pub.publish(load(1));
  cpuload_s out{};
  ASSERT_TRUE(sub.update(&out));
  for (int i = 2; i <= 5; ++i) pub.publish(load(static_cast<float>(i)));
  ASSERT_TRUE(sub.update(&out));
  EXPECT_FLOAT_EQ(out.load, 5.f);
  EXPECT_EQ(sub.lost(), 3u);
}

TEST_F(Bus, QueuedTopicDeliversInOrderAndWrapsWithLostCount) {
  Publication<vehicle_command_s> pub{ORB_ID(vehicle_command)};
  Subscription sub{ORB_ID(vehicle_command)};
  vehicle_command_s cmd{};
  // Within the queue: everything arrives, oldest first.
  for (uint32_t i = 1; i <= 5; ++i) {
    cmd.command = i;
    pub.publish(cmd);
  }
  vehicle_command_s out{};
  for (uint32_t i = 1; i <= 5; ++i) {
    ASSERT_TRUE(sub.update(&out));
    EXPECT_EQ(out.command, i);
  }
  EXPECT_FALSE(sub.update(&out));
  EXPECT_EQ(sub.lost(), 0u);
  // 20 more with a queue of 8: the oldest retained is #18 (6..25 published, 18..25 kept).
  for (uint32_t i = 6; i <= 25; ++i) {
    cmd.command = i;
    pub.publish(cmd);
  }
  ASSERT_TRUE(sub.update(&out));
  EXPECT_EQ(out.command, 18u);
  EXPECT_EQ(sub.lost(), 12u);
  for (uint32_t i = 19; i <= 25; ++i) {
    ASSERT_TRUE(sub.update(&out));
    EXPECT_EQ(out.command, i);
  }
  EXPECT_FALSE(sub.update(&out));
}

TEST_F(Bus, MultiInstancePublicationsGetDistinctInstances) {
  PublicationMulti<cpuload_s> a{ORB_ID(cpuload)};
  PublicationMulti<cpuload_s> b{ORB_ID(cpuload)};
  a.publish(load(10));
  b.publish(load(20));
  EXPECT_EQ(a.get_instance(), 0);
  EXPECT_EQ(b.get_instance(), 1);
  EXPECT_EQ(Manager::instance().instance_count(ORB_ID(cpuload)), 2);
  Subscription s0{ORB_ID(cpuload), 0}, s1{ORB_ID(cpuload), 1}, s2{ORB_ID(cpuload), 2};
  cpuload_s out{};
  ASSERT_TRUE(s0.update(&out));
  EXPECT_FLOAT_EQ(out.load, 10.f);
  ASSERT_TRUE(s1.update(&out));
  EXPECT_FLOAT_EQ(out.load, 20.f);
  EXPECT_FALSE(s2.advertised());
  ASSERT_TRUE(s2.ChangeInstance(1));
  ASSERT_TRUE(s2.update(&out));
  EXPECT_FLOAT_EQ(out.load, 20.f);
  // All four instances taken: a fifth cannot advertise.
  PublicationMulti<cpuload_s> c{ORB_ID(cpuload)}, d{ORB_ID(cpuload)}, e{ORB_ID(cpuload)};
  EXPECT_TRUE(c.publish(load(1)));
  EXPECT_TRUE(d.publish(load(1)));
  EXPECT_FALSE(e.publish(load(1)));
}

TEST_F(Bus, SubscriptionIntervalLimitsTheRate) {
  platform::LockstepExecutor exec{0};
  platform::set_executor(&exec);
  Publication<cpuload_s> pub{ORB_ID(cpuload)};
  SubscriptionInterval sub{ORB_ID(cpuload), 100_ms};
  int seen = 0;
  cpuload_s out{};
  for (int ms = 1; ms <= 1000; ++ms) {
    exec.run_until(static_cast<hrt_abstime>(ms) * 1000);
    pub.publish(load(static_cast<float>(ms)));
    if (sub.update(&out)) ++seen;
  }
  EXPECT_EQ(seen, 10);
  platform::set_executor(nullptr);
  platform::clock_use_realtime();
}

namespace {
class Consumer : public platform::WorkItem {
 public:
  Consumer() : WorkItem("consumer", platform::wq_configurations::hp_default) {}
  SubscriptionCallbackWorkItem sub{this, ORB_ID(vehicle_command)};
  std::vector<uint32_t> seen;

 protected:
  void Run() override {
    vehicle_command_s cmd;
    while (sub.update(&cmd)) seen.push_back(cmd.command);
  }
};
}  // namespace

TEST_F(Bus, CallbackSchedulesTheWorkItemEvenWhenRegisteredBeforeAdvertise) {
  platform::LockstepExecutor exec{0};
  platform::set_executor(&exec);
  {
    Consumer consumer;
    ASSERT_TRUE(consumer.sub.registerCallback());
    Publication<vehicle_command_s> pub{ORB_ID(vehicle_command)};
    vehicle_command_s cmd{};
    cmd.command = 7;
    pub.publish(cmd);
    cmd.command = 8;
    pub.publish(cmd);
    exec.run_ready();
    EXPECT_EQ(consumer.seen, (std::vector<uint32_t>{7, 8}));
    consumer.sub.unregisterCallback();
    cmd.command = 9;
    pub.publish(cmd);
    exec.run_ready();
    EXPECT_EQ(consumer.seen.size(), 2u);
  }
  platform::set_executor(nullptr);
  platform::clock_use_realtime();
}

TEST_F(Bus, PublishDoesNotAllocateAfterAdvertise) {
  // The ring is allocated at advertise; from then on publish and read touch only its words.
  Publication<echometer_ascan_s> pub{ORB_ID(echometer_ascan)};
  ASSERT_TRUE(pub.advertise());
  Subscription sub{ORB_ID(echometer_ascan)};
  echometer_ascan_s msg{}, out{};
  const DeviceNode *node = Manager::instance().node(ORB_ID(echometer_ascan), 0);
  ASSERT_NE(node, nullptr);
  const uint64_t before = g_allocations.load();
  for (int i = 0; i < 100; ++i) {
    msg.sample_count = static_cast<uint16_t>(i);
    msg.amplitude[495] = static_cast<int16_t>(-i);
    ASSERT_TRUE(pub.publish(msg));
    ASSERT_TRUE(sub.update(&out));
    ASSERT_EQ(out.sample_count, i);
    ASSERT_EQ(out.amplitude[495], -i);
  }
  EXPECT_EQ(g_allocations.load(), before);
}

// Writers publish messages whose every word carries the same sequence number; readers on other
// threads check every copy is whole (no torn message) and that sequence numbers only increase.
// Run it under ThreadSanitizer with `make tsan`.
TEST_F(Bus, ConcurrentPublishersAndReadersNeverSeeTornMessages) {
  constexpr int kMessages = 200000;
  Publication<echometer_ascan_s> pub{ORB_ID(echometer_ascan)};
  Publication<vehicle_command_s> cmd_pub{ORB_ID(vehicle_command)};
  ASSERT_TRUE(pub.advertise());
  ASSERT_TRUE(cmd_pub.advertise());
  std::atomic<bool> done{false};
  std::atomic<int> torn{0}, backwards{0}, reads{0};
  auto reader = [&] {
    Subscription sub{ORB_ID(echometer_ascan)};
    Subscription cmd_sub{ORB_ID(vehicle_command)};
    echometer_ascan_s m;
    vehicle_command_s c;
    uint64_t last = 0, last_cmd = 0;
    while (!done.load(std::memory_order_relaxed)) {
      if (sub.update(&m)) {
        reads.fetch_add(1, std::memory_order_relaxed);
        for (int i = 0; i < 496; ++i) {
          if (m.amplitude[i] != static_cast<int16_t>(m.timestamp)) {
            torn.fetch_add(1);
            break;
          }
        }
        if (m.timestamp < last) backwards.fetch_add(1);
        last = m.timestamp;
      }
      while (cmd_sub.update(&c)) {
        if (c.param5 != static_cast<double>(c.timestamp)) torn.fetch_add(1);
        if (c.timestamp <= last_cmd) backwards.fetch_add(1);
        last_cmd = c.timestamp;
      }
    }
  };
  std::thread r1(reader), r2(reader);
  std::thread w2([&] {
    vehicle_command_s c{};
    for (int i = 1; i <= kMessages; ++i) {
      c.timestamp = static_cast<uint64_t>(i);
      c.param5 = static_cast<double>(i);
      cmd_pub.publish(c);
    }
  });
  echometer_ascan_s m{};
  for (int i = 1; i <= kMessages; ++i) {
    m.timestamp = static_cast<uint64_t>(i);
    for (auto &a : m.amplitude) a = static_cast<int16_t>(i);
    pub.publish(m);
  }
  w2.join();
  done = true;
  r1.join();
  r2.join();
  EXPECT_EQ(torn.load(), 0);
  EXPECT_EQ(backwards.load(), 0);
  EXPECT_GT(reads.load(), 0);
}

TEST_F(Bus, TwoPublishersOfOneInstanceAreSerialised) {
  Publication<vehicle_command_s> a{ORB_ID(vehicle_command)}, b{ORB_ID(vehicle_command)};
  std::atomic<int> torn{0};
  std::atomic<bool> done{false};
  std::thread reader([&] {
    Subscription sub{ORB_ID(vehicle_command)};
    vehicle_command_s c;
    while (!done) {
      while (sub.update(&c)) {
        if (c.param5 != c.param6) torn.fetch_add(1);
      }
    }
  });
  auto writer = [](Publication<vehicle_command_s> &p, double base) {
    vehicle_command_s c{};
    for (int i = 0; i < 50000; ++i) {
      c.param5 = c.param6 = base + i;
      p.publish(c);
    }
  };
  std::thread wa(writer, std::ref(a), 0.0), wb(writer, std::ref(b), 1e6);
  wa.join();
  wb.join();
  done = true;
  reader.join();
  EXPECT_EQ(torn.load(), 0);
  EXPECT_EQ(Manager::instance().node(ORB_ID(vehicle_command), 0)->generation(), 100000u);
}

TEST_F(Bus, MessageFormatParsesAndPrintsByFieldName) {
  const omnindt::Expected<std::vector<FieldDescription>> parsed = parse_fields(ORB_ID(cpuload)->o_fields, nullptr);
  ASSERT_TRUE(parsed.ok()) << parsed.error();
  const std::vector<FieldDescription> &fields = parsed.value();
  ASSERT_GE(fields.size(), 3u);
  EXPECT_EQ(fields[0].name, "timestamp");
  EXPECT_EQ(fields[1].offset, 8u);
  EXPECT_FALSE(parse_fields("float x", nullptr).ok());
  EXPECT_FALSE(parse_fields("mystery x;", nullptr).ok());
  EXPECT_FALSE(parse_fields("float[0] x;", nullptr).ok());
  std::ostringstream out;
  cpuload_s m = load(0.5f);
  m.ram_usage = 12.25f;
  print_message(out, ORB_ID(cpuload), &m);
  EXPECT_NE(out.str().find("load: 0.5\n"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("ram_usage: 12.25\n"), std::string::npos);
}

TEST_F(Bus, ListenerAndTopCommands) {
  platform::LockstepExecutor exec{0};
  platform::set_executor(&exec);
  std::ostringstream out;
  platform::Shell sh(out);
  sh.set_waiter([&](hrt_abstime us) { exec.run_until(hrt_absolute_time() + us); });
  register_commands(sh);
  EXPECT_EQ(sh.execute("listener"), 1);
  EXPECT_EQ(sh.execute("listener no_such_topic"), 1);
  EXPECT_EQ(sh.execute("listener cpuload"), 1);  // never published
  EXPECT_EQ(sh.execute("listener cpuload -n x"), 1);
  Publication<cpuload_s> pub{ORB_ID(cpuload)};
  pub.publish(load(0.75f));
  out.str("");
  EXPECT_EQ(sh.execute("listener cpuload"), 0);
  EXPECT_NE(out.str().find("TOPIC: cpuload instance 0"), std::string::npos);
  EXPECT_NE(out.str().find("load: 0.75"), std::string::npos);
  // Waiting for more samples times out in virtual time when nobody publishes.
  EXPECT_EQ(sh.execute("listener cpuload -n 2 -t 0.5"), 1);
  EXPECT_EQ(hrt_absolute_time() >= 500_ms, true);
  out.str("");
  EXPECT_EQ(sh.execute("uorb top"), 0);
  EXPECT_NE(out.str().find("cpuload"), std::string::npos);
  EXPECT_EQ(sh.execute("uorb bogus"), 1);
  EXPECT_EQ(sh.execute("uorb top -n 0"), 1);
  platform::set_executor(nullptr);
  platform::clock_use_realtime();
}

TEST_F(Bus, TopRefreshesEverySecondUntilInterruptedAndShowsTheRateOfEachRefresh) {
  platform::LockstepExecutor exec{0};
  platform::set_executor(&exec);
  std::ostringstream out;
  platform::Shell sh(out);
  Publication<cpuload_s> pub{ORB_ID(cpuload)};
  // A publisher at 10 Hz of virtual time, driven by the shell's waiting.
  sh.set_waiter([&](hrt_abstime us) {
    const hrt_abstime end = hrt_absolute_time() + us;
    while (hrt_absolute_time() < end) {
      const hrt_abstime next = std::min(end, (hrt_absolute_time() / 100000 + 1) * 100000);
      exec.run_until(next);
      if (next % 100000 == 0) pub.publish(load(0.5f));
    }
  });
  register_commands(sh);
  EXPECT_EQ(sh.execute("uorb top -1"), 0);  // the baseline for the rates
  out.str("");
  // -n 3: three tables, one second of virtual time apart, each with the rate since the last.
  const hrt_abstime start = hrt_absolute_time();
  EXPECT_EQ(sh.execute("uorb top -n 3"), 0);
  EXPECT_EQ(hrt_absolute_time() - start, 2000000u);
  const std::string text = out.str();
  size_t tables = 0;
  for (size_t at = text.find("TOPIC NAME"); at != std::string::npos; at = text.find("TOPIC NAME", at + 1)) ++tables;
  EXPECT_EQ(tables, 3u);
  EXPECT_NE(text.rfind("10.0\n"), std::string::npos) << text;
  EXPECT_EQ(text.find("\033[2J"), std::string::npos);  // no terminal: no screen clearing

  // With a terminal and no -n it refreshes until a key arrives.
  int polls = 0;
  sh.set_interrupt_check([&polls] { return ++polls > 250; });  // 10 ms polls: 2.5 s
  out.str("");
  const hrt_abstime before = hrt_absolute_time();
  EXPECT_EQ(sh.execute("uorb top"), 0);
  EXPECT_GE(hrt_absolute_time() - before, 2000000u);
  EXPECT_LT(hrt_absolute_time() - before, 3000000u);
  EXPECT_NE(out.str().find("\033[2J"), std::string::npos);
  platform::set_executor(nullptr);
  platform::clock_use_realtime();
}

TEST_F(Bus, PublishCommandSetsFieldsByNameAndRefusesWhatDoesNotFit) {
  platform::LockstepExecutor exec{0};
  platform::set_executor(&exec);
  std::ostringstream out;
  platform::Shell sh(out);
  sh.set_waiter([&](hrt_abstime us) { exec.run_until(hrt_absolute_time() + us); });
  register_commands(sh);
  Subscription sub{ORB_ID(vehicle_command)};
  EXPECT_EQ(sh.execute("uorb publish vehicle_command command=31010 param1=1 param5=2.5 from_external=true -n 3 -r 10"), 0);
  vehicle_command_s c{};
  int got = 0;
  while (sub.update(&c)) ++got;
  EXPECT_EQ(got, 3);
  EXPECT_EQ(c.command, 31010u);
  EXPECT_EQ(c.param1, 1.f);
  EXPECT_EQ(c.param5, 2.5);
  EXPECT_TRUE(c.from_external);
  EXPECT_GE(hrt_absolute_time(), 200_ms) << "-r paces the repeats in platform time";
  Subscription load_sub{ORB_ID(cpuload)};
  EXPECT_EQ(sh.execute("uorb publish cpuload timestamp=77 load=0.5"), 0);
  cpuload_s l{};
  ASSERT_TRUE(load_sub.update(&l));
  EXPECT_EQ(l.timestamp, 77u);
  for (const char *bad : {"uorb publish", "uorb publish no_topic", "uorb publish vehicle_command nofield=1",
                          "uorb publish vehicle_command command=-1", "uorb publish vehicle_command target_system=256",
                          "uorb publish vehicle_command confirmation=1.5", "uorb publish vehicle_command from_external=2",
                          "uorb publish vehicle_command param1=1e300", "uorb publish vehicle_command command",
                          "uorb publish vehicle_command -n 0"}) {
    EXPECT_EQ(sh.execute(bad), 1) << bad;
  }
  platform::set_executor(nullptr);
  platform::clock_use_realtime();
}

// SubscriptionMultiArray: the instances of one topic as one object.
TEST_F(Bus, MultiArrayElementIIsInstanceIAndBindsWhenThatInstanceAppears) {
  SubscriptionMultiArray<cpuload_s> subs{ORB_ID(cpuload)};
  static_assert(SubscriptionMultiArray<cpuload_s>::size() == ORB_MULTI_MAX_INSTANCES);
  for (uint8_t i = 0; i < subs.size(); ++i) EXPECT_EQ(subs[i].get_instance(), i);
  EXPECT_FALSE(subs.advertised());
  EXPECT_FALSE(subs.updated());

  PublicationMulti<cpuload_s> first{ORB_ID(cpuload)}, second{ORB_ID(cpuload)};
  ASSERT_TRUE(first.publish(load(0.1f)));
  EXPECT_EQ(subs.advertised_count(), 1);
  ASSERT_TRUE(second.publish(load(0.2f)));
  EXPECT_EQ(subs.advertised_count(), 2);
  EXPECT_TRUE(subs.updated());

  cpuload_s out{};
  ASSERT_TRUE(subs.update(1, &out));
  EXPECT_FLOAT_EQ(out.load, 0.2f);
  ASSERT_TRUE(subs.update(0, &out));
  EXPECT_FLOAT_EQ(out.load, 0.1f);
  EXPECT_FALSE(subs.updated());
  EXPECT_FALSE(subs.update(2, &out));
  EXPECT_FALSE(subs.update(7, &out)) << "an instance beyond the array is refused, not read out of bounds";
  EXPECT_TRUE(subs.copy(0, &out));
}

TEST_F(Bus, MultiArrayIteratesEveryInstanceAndSmallerArraysStopAtN) {
  SubscriptionMultiArray<cpuload_s, 2> subs{ORB_ID(cpuload)};
  PublicationMulti<cpuload_s> a{ORB_ID(cpuload)}, b{ORB_ID(cpuload)}, c{ORB_ID(cpuload)};
  a.publish(load(1.f));
  b.publish(load(2.f));
  c.publish(load(3.f));  // instance 2: outside a two-element array
  float sum = 0.f;
  int count = 0;
  for (Subscription &s : subs) {
    cpuload_s m{};
    if (s.update(&m)) {
      sum += m.load;
      ++count;
    }
  }
  EXPECT_EQ(count, 2);
  EXPECT_FLOAT_EQ(sum, 3.f);
  EXPECT_EQ(subs.advertised_count(), 2);
}
