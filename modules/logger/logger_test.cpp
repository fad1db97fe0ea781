// Logger tests on the real bus: every instance (also late ones), queued topics in full,
// throttled big topics, text and parameter changes; and a slow disk under a control loop.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <mutex>
#include <thread>

#include "LoggerCore.hpp"
#include "parameters/param.hpp"
#include "platform/work_queue.hpp"
#include "ulog/log.hpp"
#include "ulog/ulog_reader.hpp"
#include "uorb/Publication.hpp"
#include "uorb/topics/cpuload.hpp"
#include "uorb/topics/echometer_ascan.hpp"
#include "uorb/topics/uorb_topics.hpp"
#include "uorb/topics/vehicle_command.hpp"

namespace {

class MemorySink final : public ulog::Sink {
 public:
  MemorySink(std::vector<uint8_t> *out, std::chrono::microseconds delay = {}) : out_(out), delay_(delay) {}
  bool write(const uint8_t *data, size_t size) override {
    if (delay_.count() > 0) std::this_thread::sleep_for(delay_);
    std::lock_guard<std::mutex> lock(m_);
    out_->insert(out_->end(), data, data + size);
    return true;
  }
  bool sync() override { return true; }
  void close() override {}

 private:
  std::vector<uint8_t> *out_;
  std::chrono::microseconds delay_;
  std::mutex m_;
};

class ULogLogger : public ::testing::Test {
 protected:
  void SetUp() override {
    uORB::Manager::instance().reset_for_tests();
    platform::clock_use_lockstep(0);
    ulog::log_set_echo(false);
  }
  void TearDown() override {
    omnindt::ParamStore::instance().reset_all();
    uORB::Manager::instance().reset_for_tests();
  }
  static void advance(hrt_abstime dt) { platform::clock_set_lockstep_time(hrt_absolute_time() + dt); }
  static ulog::Reader read(const std::vector<uint8_t> &bytes) {
    ulog::Reader r;
    const omnindt::Status parsed = r.parse(bytes.data(), bytes.size());
    EXPECT_TRUE(parsed.ok()) << parsed.error();
    return r;
  }
};

TEST_F(ULogLogger, LogsEveryInstanceLateInstancesTextAndParameterChanges) {
  std::vector<uint8_t> file;
  {
    uORB::PublicationMulti<cpuload_s> load0{ORB_ID(cpuload)};
    uORB::Publication<vehicle_command_s> cmd{ORB_ID(vehicle_command)};
    cpuload_s c{};
    c.timestamp = 1;
    c.load = 0.25f;
    load0.publish(c);

    logger::LoggerCore core(logger::Profile::default_profile(), {});
    logger::SessionInfo info;
    info.ver_sw = "9.9.9";
    info.airframe = "4100_omnindt_octa";
    std::string error;
    ASSERT_TRUE(core.start(std::make_unique<MemorySink>(&file), info).ok());
    core.update();
    // A queued topic: all 5 samples published between two polls are logged.
    for (int i = 0; i < 5; ++i) {
      advance(1000);
      vehicle_command_s v{};
      v.timestamp = hrt_absolute_time();
      v.command = static_cast<uint32_t>(100 + i);
      v.param5 = 1.5 * i;
      cmd.publish(v);
    }
    core.update();
    // A second instance appears after logging started.
    uORB::PublicationMulti<cpuload_s> load1{ORB_ID(cpuload)};
    for (int k = 0; k < 3; ++k) {
      advance(10000);
      c.timestamp = hrt_absolute_time();
      c.load = 0.5f + static_cast<float>(k);
      load1.publish(c);
      c.load = 0.125f;
      load0.publish(c);
      core.update();
    }
    OMNI_INFO("hello %d", 42);
    OMNI_WARN("careful");
    omnindt::ParamStore &ps = omnindt::ParamStore::instance();
    const omnindt::Status set = ps.set(ps.find("LM_INTERVAL"), 2.0);
    ASSERT_TRUE(set.ok()) << set.error();
    for (int i = 0; i < 250; ++i) {  // 2.5 s at 100 Hz: sync markers
      advance(10000);
      core.update();
    }
    EXPECT_EQ(core.announced_count(), 4u);  // cpuload x2, vehicle_command, parameter_update
    core.stop();
  }
  const ulog::Reader r = read(file);
  EXPECT_FALSE(r.truncated());
  for (const std::string &w : r.warnings()) ADD_FAILURE() << w;
  EXPECT_EQ(r.info("sys_name")->as_string(), "omnindt");
  EXPECT_EQ(r.info("ver_sw")->as_string(), "9.9.9");
  EXPECT_EQ(r.info("airframe")->as_string(), "4100_omnindt_octa");
  ASSERT_TRUE(r.multi_infos().count("logger_profile"));
  EXPECT_EQ(r.multi_infos().at("logger_profile")[0].as_string(), logger::Profile::default_profile().to_text());
  // Every topic of the image has its format (log_message aside), each exactly once.
  for (size_t i = 0; i < uORB::kTopicCount; ++i) {
    const orb_metadata *m = uORB::topics()[i];
    if (std::strcmp(m->o_name, "log_message") == 0) continue;
    EXPECT_TRUE(r.formats().count(m->o_name)) << m->o_name;
  }
  EXPECT_EQ(r.message_type_counts().at('F'), r.formats().size());
  // The full parameter set, with defaults, and the change made in flight.
  EXPECT_EQ(r.parameters().size(), omnindt::kParamCount);
  EXPECT_GE(r.default_parameters().size(), omnindt::kParamCount);
  EXPECT_EQ(r.parameter_changes(), 1u);
  EXPECT_EQ(r.parameter("LM_INTERVAL")->as_double(), 2.0);
  EXPECT_EQ(r.parameter("LM_INTERVAL")->type, "float");
  EXPECT_EQ(r.parameter("SYS_AUTOSTART")->type, "int32_t");
  EXPECT_EQ(r.compat_flags()[0], ulog::kCompatFlag0DefaultParameters);

  const ulog::LoggedSubscription *l0 = r.subscription("cpuload", 0), *l1 = r.subscription("cpuload", 1);
  ASSERT_NE(l0, nullptr);
  ASSERT_NE(l1, nullptr);
  EXPECT_NE(l0->msg_id, l1->msg_id);
  ASSERT_EQ(l0->samples.size(), 4u);
  ASSERT_EQ(l1->samples.size(), 3u);
  for (const auto &s : l1->samples) EXPECT_EQ(s.size(), ORB_ID(cpuload)->o_size_no_padding) << "trailing padding is not logged";
  omnindt::Expected<std::vector<ulog::Column>> flattened = r.flatten("cpuload");
  ASSERT_TRUE(flattened.ok()) << flattened.error();
  std::vector<ulog::Column> cols = std::move(flattened).value();
  const auto value = [&](const std::vector<uint8_t> &s, const char *name) {
    for (const auto &col : cols)
      if (col.name == name) return ulog::Reader::value_as_double(col.type, s.data() + col.offset);
    return -1.0;
  };
  EXPECT_EQ(value(l0->samples[0], "load"), 0.25);
  EXPECT_EQ(value(l0->samples[1], "load"), 0.125);
  EXPECT_EQ(value(l1->samples[2], "load"), 2.5);
  const ulog::LoggedSubscription *vc = r.subscription("vehicle_command", 0);
  ASSERT_NE(vc, nullptr);
  ASSERT_EQ(vc->samples.size(), 5u);
  flattened = r.flatten("vehicle_command");
  ASSERT_TRUE(flattened.ok()) << flattened.error();
  cols = std::move(flattened).value();
  for (size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(value(vc->samples[i], "command"), 100.0 + static_cast<double>(i));
    EXPECT_EQ(value(vc->samples[i], "param5"), 1.5 * static_cast<double>(i));
  }
  ASSERT_EQ(r.logged().size(), 2u);
  EXPECT_EQ(r.logged()[0].text, "hello 42");
  EXPECT_EQ(r.logged()[0].level, '6');
  EXPECT_EQ(r.logged()[1].level, '4');
  EXPECT_GE(r.sync_count(), 2u);
}

// Topics that share a message type (# TOPICS) are logged under their own topic names.
TEST_F(ULogLogger, TopicsSharingAMessageTypeStayApart) {
  const orb_metadata *a = nullptr, *b = nullptr;
  for (size_t i = 0; i < uORB::kTopicCount && b == nullptr; ++i) {
    const orb_metadata *m = uORB::topics()[i];
    if (std::strcmp(m->o_name, m->o_message) == 0) continue;
    a = uORB::topic_by_name(m->o_message);
    b = m;
  }
  if (a == nullptr || b == nullptr) GTEST_SKIP() << "no message with several topics in this image";
  std::vector<uint8_t> file;
  {
    // Raw nodes: this test must not depend on one message's generated struct.
    uORB::DeviceNode *na = uORB::Manager::instance().get_or_create(a, 0);
    uORB::DeviceNode *nb = uORB::Manager::instance().get_or_create(b, 0);
    na->add_publisher();
    nb->add_publisher();
    logger::LoggerCore core(logger::Profile::default_profile(), {});
    std::string error;
    ASSERT_TRUE(core.start(std::make_unique<MemorySink>(&file), {}).ok());
    std::vector<uint64_t> msg(a->o_size / 8, 0);
    for (uint64_t k = 1; k <= 3; ++k) {
      advance(1000);
      msg[0] = hrt_absolute_time();
      na->publish(msg.data());
      if (k < 3) nb->publish(msg.data());
      core.update();
    }
    core.stop();
    na->remove_publisher();
    nb->remove_publisher();
  }
  const ulog::Reader r = read(file);
  for (const std::string &w : r.warnings()) ADD_FAILURE() << w;
  ASSERT_NE(r.subscription(a->o_name), nullptr) << a->o_name;
  ASSERT_NE(r.subscription(b->o_name), nullptr) << b->o_name;
  EXPECT_EQ(r.subscription(a->o_name)->samples.size(), 3u);
  EXPECT_EQ(r.subscription(b->o_name)->samples.size(), 2u);
  EXPECT_TRUE(r.formats().count(b->o_name)) << "a format named after the topic";
  EXPECT_EQ(r.type_size(b->o_name), b->o_size);
}

TEST_F(ULogLogger, ProfileIntervalThrottlesBigTopics) {
  const omnindt::Expected<logger::Profile> typo = logger::Profile::parse("# big topic at 10 Hz\necheometer_ascan_typo 5\n");
  ASSERT_FALSE(typo.ok());
  EXPECT_NE(typo.error().find("unknown topic"), std::string::npos);
  EXPECT_FALSE(logger::Profile::parse("cpuload -3\n").ok());
  EXPECT_FALSE(logger::Profile::parse("cpuload 3 4\n").ok());
  const omnindt::Expected<logger::Profile> parsed = logger::Profile::parse("echometer_ascan 100   # 10 Hz\n\ncpuload\n");
  ASSERT_TRUE(parsed.ok()) << parsed.error();
  const logger::Profile &p = parsed.value();
  ASSERT_EQ(p.entries.size(), 2u);
  EXPECT_EQ(p.entries[0].interval_ms, 100u);
  // The default profile throttles the 1 KiB A-scan.
  for (const auto &e : logger::Profile::default_profile().entries) {
    if (e.topic == "echometer_ascan") {
      EXPECT_EQ(e.interval_ms, 100u);
    }
    if (e.topic == "cpuload") {
      EXPECT_EQ(e.interval_ms, 0u);
    }
    EXPECT_NE(e.topic, "log_message");
  }
  std::vector<uint8_t> file;
  {
    uORB::Publication<echometer_ascan_s> pub{ORB_ID(echometer_ascan)};
    logger::LoggerCore core(p, {});
    ASSERT_TRUE(core.start(std::make_unique<MemorySink>(&file), {}).ok());
    for (int i = 0; i < 1000; ++i) {  // 1 kHz for 1 s, polled at 200 Hz
      advance(1000);
      echometer_ascan_s a{};
      a.timestamp = hrt_absolute_time();
      a.amplitude[495] = static_cast<int16_t>(i);
      pub.publish(a);
      if (i % 5 == 4) core.update();
    }
    core.stop();
  }
  const ulog::Reader r = read(file);
  const ulog::LoggedSubscription *s = r.subscription("echometer_ascan");
  ASSERT_NE(s, nullptr);
  EXPECT_GE(s->samples.size(), 10u);
  EXPECT_LE(s->samples.size(), 11u);
  EXPECT_EQ(r.subscription("cpuload"), nullptr) << "never published: no subscription message";
}

// A control loop at 250 Hz and the logger share one work-queue thread (worst case: in SITL
// lockstep everything shares one thread). The sink stalls 100 ms on every write. If the logger
// ever waited for the disk, the loop would miss deadlines by ~100 ms; it must not.
struct LoopStats {
  std::vector<int64_t> intervals_us;
  int64_t max_publish_us{0};
  int64_t max_logger_us{0};
  ulog::WriterStats writer;
  size_t dropouts_in_file{0};
};

LoopStats run_loop(bool with_logger, std::chrono::milliseconds disk_delay) {
  platform::clock_use_realtime();
  platform::ThreadedExecutor exec;
  platform::set_executor(&exec);
  LoopStats st;
  std::vector<uint8_t> file;
  {
    struct Control final : platform::WorkItem {
      Control(LoopStats &s) : WorkItem("test_ctrl", platform::wq_configurations::rate_ctrl), st(s) {}
      void Run() override {
        const hrt_abstime now = platform::wall_time_us();
        if (last) st.intervals_us.push_back(static_cast<int64_t>(now - last));
        last = now;
        echometer_ascan_s a{};
        a.timestamp = hrt_absolute_time();
        vehicle_command_s v{};
        v.timestamp = a.timestamp;
        const hrt_abstime t0 = platform::wall_time_us();
        ascan.publish(a);
        cmd.publish(v);
        st.max_publish_us = std::max(st.max_publish_us, static_cast<int64_t>(platform::wall_time_us() - t0));
      }
      LoopStats &st;
      hrt_abstime last{0};
      uORB::Publication<echometer_ascan_s> ascan{ORB_ID(echometer_ascan)};
      uORB::Publication<vehicle_command_s> cmd{ORB_ID(vehicle_command)};
    };
    struct LogItem final : platform::WorkItem {
      LogItem(logger::LoggerCore &c, LoopStats &s) : WorkItem("test_log", platform::wq_configurations::rate_ctrl), core(c), st(s) {}
      void Run() override {
        const hrt_abstime t0 = platform::wall_time_us();
        core.update();
        st.max_logger_us = std::max(st.max_logger_us, static_cast<int64_t>(platform::wall_time_us() - t0));
      }
      logger::LoggerCore &core;
      LoopStats &st;
    };
    const omnindt::Expected<logger::Profile> parsed = logger::Profile::parse("echometer_ascan 0\nvehicle_command 0\n");
    EXPECT_TRUE(parsed.ok());
    const logger::Profile profile = parsed.ok() ? parsed.value() : logger::Profile{};
    ulog::LogWriter::Options opt;
    opt.buffer_bytes = 32 * 1024;  // ~30 ms of this data rate: a 100 ms stall must overflow it
    logger::LoggerCore core(profile, opt);
    if (with_logger) {
      EXPECT_TRUE(core.start(std::make_unique<MemorySink>(&file, disk_delay), {}).ok());
    }
    Control ctrl(st);
    LogItem log(core, st);
    ctrl.ScheduleOnInterval(4000);
    if (with_logger) log.ScheduleOnInterval(5000);
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    ctrl.Deinit();
    log.Deinit();
    st.writer = core.stats();
    core.stop();
  }
  platform::set_executor(nullptr);
  if (with_logger) {
    ulog::Reader r;
    EXPECT_TRUE(r.parse(file.data(), file.size()).ok());
    st.dropouts_in_file = r.dropouts().size();
  }
  return st;
}

int64_t percentile(std::vector<int64_t> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))];
}

TEST_F(ULogLogger, SlowDiskCausesDropoutsNotControlLoopDelays) {
  const auto delay = std::chrono::milliseconds(100);
  const LoopStats base = run_loop(false, delay);
  const LoopStats logged = run_loop(true, delay);
  auto jitter = [](const LoopStats &s, double q) {
    std::vector<int64_t> j;
    for (int64_t i : s.intervals_us) j.push_back(std::abs(i - 4000));
    return percentile(j, q);
  };
  std::printf("control loop 250 Hz, sink stalls %lld ms per write:\n", static_cast<long long>(delay.count()));
  std::printf("  without logger: %zu runs, jitter p50 %lld us, p99 %lld us, max %lld us, max publish %lld us\n",
              base.intervals_us.size(), static_cast<long long>(jitter(base, 0.5)), static_cast<long long>(jitter(base, 0.99)),
              static_cast<long long>(jitter(base, 1.0)), static_cast<long long>(base.max_publish_us));
  std::printf("  with logger:    %zu runs, jitter p50 %lld us, p99 %lld us, max %lld us, max publish %lld us, max logger update %lld us\n",
              logged.intervals_us.size(), static_cast<long long>(jitter(logged, 0.5)),
              static_cast<long long>(jitter(logged, 0.99)), static_cast<long long>(jitter(logged, 1.0)),
              static_cast<long long>(logged.max_publish_us), static_cast<long long>(logged.max_logger_us));
  std::printf("  logger: queued %llu B, written %llu B, dropped %llu messages, %llu dropouts (%llu ms)\n",
              static_cast<unsigned long long>(logged.writer.bytes_queued),
              static_cast<unsigned long long>(logged.writer.bytes_written),
              static_cast<unsigned long long>(logged.writer.messages_dropped),
              static_cast<unsigned long long>(logged.writer.dropouts),
              static_cast<unsigned long long>(logged.writer.dropout_ms_total));
  EXPECT_GT(logged.writer.messages_dropped, 0u) << "the stalled disk must overflow the buffer";
  EXPECT_GT(logged.dropouts_in_file, 0u) << "and the file must say so";
  // The loop's thread never waits for the disk: its p99 jitter stays far below the 100 ms stall,
  // and no single cycle is late by a whole stall (every write stalls, so a logger that blocked
  // the loop would make many). The max alone is left to the machine: on a loaded 2-core machine
  // the scheduler can hold any thread for tens of ms, with or without a logger.
  const int64_t stall_us = std::chrono::duration_cast<std::chrono::microseconds>(delay).count();
  const int64_t limit_us = stall_us / 4;
  EXPECT_LT(logged.max_logger_us, limit_us);
  EXPECT_LT(logged.max_publish_us, limit_us);
  EXPECT_LT(jitter(logged, 0.99), limit_us);
  EXPECT_LT(jitter(logged, 1.0), stall_us);
  EXPECT_GT(logged.intervals_us.size(), 250u);
}

}  // namespace
