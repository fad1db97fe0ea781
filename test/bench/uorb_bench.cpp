// Bus benchmarks (issue: foundation). Targets on a 2-core machine:
//  - publish + copy <= 3x a plain memcpy + atomic store of the same size (64 B and 1 KiB);
//  - publish -> callback -> work item on another thread: p50 <= 10 us, p99 <= 50 us, shown next
//    to a condition-variable ping-pong measured in the same run;
//  - publications per second with 30 topic instances.
#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstring>
#include <ctime>
#include <mutex>
#include <thread>
#include <vector>

#include "platform/work_queue.hpp"
#include "ratio_reporter.hpp"
#include "uorb/Publication.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/SubscriptionCallback.hpp"
#include "uorb/topics/echometer_ascan.hpp"
#include "uorb/topics/uorb_topics.hpp"
#include "uorb/topics/vehicle_command.hpp"

namespace {

uint64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000000000ULL + static_cast<uint64_t>(ts.tv_nsec);
}

template <size_t N>
void BM_MemcpyAtomicBaseline(benchmark::State &state) {
  alignas(64) unsigned char src[N], dst[N], out[N];
  std::memset(src, 1, N);
  std::atomic<uint64_t> seq{0};
  for (auto _ : state) {
    std::memcpy(dst, src, N);
    seq.store(seq.load(std::memory_order_relaxed) + 1, std::memory_order_release);
    benchmark::DoNotOptimize(dst);
    if (seq.load(std::memory_order_acquire) != 0) std::memcpy(out, dst, N);
    benchmark::DoNotOptimize(out);
    benchmark::ClobberMemory();
    src[0]++;
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(N));
}

template <typename T>
void BM_PublishCopy(benchmark::State &state, const orb_metadata *meta) {
  uORB::Publication<T> pub{meta};
  uORB::Subscription sub{meta};
  T msg{}, out{};
  pub.advertise();
  for (auto _ : state) {
    msg.timestamp++;
    pub.publish(msg);
    sub.update(&out);
    benchmark::DoNotOptimize(out);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(sizeof(T)));
}

// 64 bytes: vehicle_command; 1 KiB: echometer_ascan. The baselines copy twice (in and out) like
// the bus does: the bus's work is one publish copy plus one subscriber copy.
void BM_Baseline_64B(benchmark::State &s) { BM_MemcpyAtomicBaseline<sizeof(vehicle_command_s)>(s); }
void BM_Baseline_1KiB(benchmark::State &s) { BM_MemcpyAtomicBaseline<sizeof(echometer_ascan_s)>(s); }
void BM_PublishCopy_64B(benchmark::State &s) { BM_PublishCopy<vehicle_command_s>(s, ORB_ID(vehicle_command)); }
void BM_PublishCopy_1KiB(benchmark::State &s) { BM_PublishCopy<echometer_ascan_s>(s, ORB_ID(echometer_ascan)); }
BENCHMARK(BM_Baseline_64B);
BENCHMARK(BM_PublishCopy_64B);
BENCHMARK(BM_Baseline_1KiB);
BENCHMARK(BM_PublishCopy_1KiB);

void report_percentiles(benchmark::State &state, std::vector<double> &lat_us) {
  std::sort(lat_us.begin(), lat_us.end());
  auto pct = [&](double p) { return lat_us[static_cast<size_t>(p * static_cast<double>(lat_us.size() - 1))]; };
  state.counters["p50_us"] = pct(0.50);
  state.counters["p99_us"] = pct(0.99);
  state.counters["max_us"] = lat_us.back();
  state.counters["samples"] = static_cast<double>(lat_us.size());
}

// Baseline: a condition-variable ping-pong between two threads (one-way wake latency).
void BM_CondvarWakeBaseline(benchmark::State &state) {
  std::mutex m;
  std::condition_variable cv;
  uint64_t sent_ns = 0;
  bool pending = false, done = false;
  std::vector<double> lat;
  lat.reserve(20000);
  std::atomic<bool> consumed{false};
  std::thread consumer([&] {
    std::unique_lock lock(m);
    while (!done) {
      cv.wait(lock, [&] { return pending || done; });
      if (pending) {
        lat.push_back(static_cast<double>(now_ns() - sent_ns) * 1e-3);
        pending = false;
        consumed.store(true, std::memory_order_release);
      }
    }
  });
  for (auto _ : state) {
    for (int i = 0; i < 10000; ++i) {
      consumed.store(false);
      {
        std::lock_guard lock(m);
        sent_ns = now_ns();
        pending = true;
      }
      cv.notify_one();
      while (!consumed.load(std::memory_order_acquire)) {
      }
      std::this_thread::sleep_for(std::chrono::microseconds(20));  // let the consumer sleep again
    }
  }
  {
    std::lock_guard lock(m);
    done = true;
  }
  cv.notify_one();
  consumer.join();
  report_percentiles(state, lat);
}
BENCHMARK(BM_CondvarWakeBaseline)->Iterations(1)->Unit(benchmark::kMillisecond);

class LatencyProbe : public platform::WorkItem {
 public:
  LatencyProbe() : WorkItem("latency_probe", platform::wq_configurations::test1) { sub.registerCallback(); }
  ~LatencyProbe() override { Deinit(); }
  uORB::SubscriptionCallbackWorkItem sub{this, ORB_ID(vehicle_command)};
  std::vector<double> lat;
  std::atomic<int> received{0};
  const uint64_t start_ns = now_ns();

 protected:
  void Run() override {
    vehicle_command_s cmd;
    while (sub.update(&cmd)) {
      if (cmd.timestamp < start_ns) continue;  // left on the topic by an earlier benchmark
      lat.push_back(static_cast<double>(now_ns() - cmd.timestamp) * 1e-3);
      received.fetch_add(1, std::memory_order_release);
    }
  }
};

// publish -> callback -> ScheduleNow -> work-queue thread wakes -> Run() copies the sample.
void BM_PublishWakeWorkItem(benchmark::State &state) {
  platform::ThreadedExecutor exec;
  platform::set_executor(&exec);
  {
    LatencyProbe probe;
    probe.lat.reserve(20000);
    uORB::Publication<vehicle_command_s> pub{ORB_ID(vehicle_command)};
    vehicle_command_s cmd{};
    for (auto _ : state) {
      for (int i = 0; i < 10000; ++i) {
        const int before = probe.received.load(std::memory_order_acquire);
        cmd.timestamp = now_ns();
        pub.publish(cmd);
        while (probe.received.load(std::memory_order_acquire) == before) {
        }
        std::this_thread::sleep_for(std::chrono::microseconds(20));
      }
    }
    probe.Deinit();
    report_percentiles(state, probe.lat);
  }
  platform::set_executor(nullptr);
}
BENCHMARK(BM_PublishWakeWorkItem)->Iterations(1)->Unit(benchmark::kMillisecond);

// Publications per second over 30 topic instances (every topic of the image, up to 4
// instances each), each with one subscriber that reads every sample.
void BM_Publish30Instances(benchmark::State &state) {
  std::vector<uORB::DeviceNode *> nodes;
  std::vector<std::unique_ptr<uORB::Subscription>> subs;
  for (uint8_t inst = 0; inst < uORB::ORB_MULTI_MAX_INSTANCES && nodes.size() < 30; ++inst) {
    for (size_t t = 0; t < uORB::kTopicCount && nodes.size() < 30; ++t) {
      const orb_metadata *meta = uORB::topics()[t];
      uORB::DeviceNode *n = uORB::Manager::instance().get_or_create(meta, inst);
      n->add_publisher();
      nodes.push_back(n);
      subs.push_back(std::make_unique<uORB::Subscription>(meta, inst));
    }
  }
  alignas(8) unsigned char buffer[2048] = {};
  alignas(8) unsigned char out[2048];
  for (auto _ : state) {
    for (size_t i = 0; i < nodes.size(); ++i) {
      nodes[i]->publish(buffer);
      subs[i]->update(static_cast<void *>(out));
    }
    benchmark::DoNotOptimize(out);
  }
  for (auto *n : nodes) n->remove_publisher();
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(nodes.size()));
  state.counters["instances"] = static_cast<double>(nodes.size());
}
BENCHMARK(BM_Publish30Instances);

}  // namespace

int main(int argc, char **argv) {
  return bench::run_with_ratios(argc, argv,
                                {{"BM_PublishCopy_64B", "BM_Baseline_64B", 3.0},
                                 {"BM_PublishCopy_1KiB", "BM_Baseline_1KiB", 3.0},
                                 {"BM_PublishWakeWorkItem/iterations:1", "BM_CondvarWakeBaseline/iterations:1", 0, "p50_us"},
                                 {"BM_PublishWakeWorkItem/iterations:1", "BM_CondvarWakeBaseline/iterations:1", 0, "p99_us"}});
}
