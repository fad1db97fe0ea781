// DDS egress benchmark (issue 11): the telemetry set at its rates (test/bench/dds_bench_topics.yaml:
// ~430 samples/s of 8 topics, the default table's rate limits), vehicle -> companion over loopback,
// through the bridge (uORB -> dds_bridge -> DDS) and through a bare Fast DDS writer of the same
// fastddsgen types (same QoS, same transports), in the same run.
//   CPU: the vehicle process's CPU time (user + system, every thread) per second of flight.
//   Latency: publication (uORB publish / bare write) -> the companion's reader callback, in a
//   separate process (forked at start, before any DDS or executor thread exists); one clock.
// Targets: bridge CPU <= 1.2x bare, bridge p99 <= 1 ms. Runs itself inside
// test/support/dds_netns.sh (own network namespace).
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <sstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "DdsBridge.hpp"
#include "dds/BareFastdds.hpp"
#include "dds/DdsParticipant.hpp"
#include "dds/TopicTable.hpp"
#include "platform/shell.hpp"
#include "platform/work_queue.hpp"
#include <benchmark/benchmark.h>
#include "uorb/DeviceNode.hpp"

namespace {

using namespace omnindt;
using Clock = std::chrono::steady_clock;

constexpr int kFirstDomain = 220;  // one domain per round and variant (220..229)
double g_seconds = 6.0;

struct Results {
  uint64_t samples;
  double p50_us, p99_us, max_us;
};

struct Companion {
  pid_t pid{-1};
  int to_child{-1};
  int from_child{-1};
};

dds::TopicTable load_table() {
  auto t = dds::load_topic_table(OMNINDT_DDS_BENCH_TOPICS);
  if (!t.ok()) {
    std::fprintf(stderr, "dds_bench: %s\n", t.error().c_str());
    std::exit(1);
  }
  return std::move(t.value());
}

// The companion process: subscribes to every topic with the QoS a well-behaved subscriber uses
// (the writer's own reliability and durability), records publication -> callback latency.
[[noreturn]] void companion_main(int domain, int in_fd, int out_fd) {
  char c = 0;
  if (read(in_fd, &c, 1) != 1) _exit(1);  // go: the vehicle's writers exist
  const dds::TopicTable table = load_table();
  dds::ParticipantConfig cfg;
  cfg.domain_id = domain;
  cfg.name = "bench_companion";
  auto p = dds::DdsParticipant::create(cfg);
  if (!p.ok()) _exit(1);
  std::mutex m;
  std::vector<uint32_t> latency;
  latency.reserve(200000);
  std::atomic<bool> recording{false};
  std::vector<std::unique_ptr<dds::DdsReader>> readers;
  for (const dds::TopicEntry &e : table.publications) {
    auto r = p.value()->create_reader(dds::wire_topic("", true, e.wire_name), *e.codec, e.qos,
                                      [&](const void *s, const dds::SampleMeta &) {
                                        const uint64_t now = hrt_absolute_time();
                                        uint64_t ts;
                                        std::memcpy(&ts, s, sizeof ts);  // every message starts with its timestamp
                                        if (!recording.load(std::memory_order_relaxed)) return;
                                        std::lock_guard l(m);
                                        latency.push_back(static_cast<uint32_t>(now > ts ? now - ts : 0));
                                      });
    if (!r.ok()) _exit(1);
    readers.push_back(std::move(r.value()));
  }
  for (int i = 0; i < 1000; ++i) {
    int matched = 0;
    for (const auto &r : readers) matched += r->matched_writers() > 0 ? 1 : 0;
    if (matched == static_cast<int>(readers.size())) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  recording = true;
  if (write(out_fd, "r", 1) != 1) _exit(1);   // ready
  if (read(in_fd, &c, 1) != 1) _exit(1);       // stop
  recording = false;
  std::vector<uint32_t> v;
  {
    std::lock_guard l(m);
    v = latency;
  }
  std::sort(v.begin(), v.end());
  Results res{v.size(), 0, 0, 0};
  if (!v.empty()) {
    res.p50_us = v[v.size() / 2];
    res.p99_us = v[std::min(v.size() - 1, v.size() * 99 / 100)];
    res.max_us = v.back();
  }
  if (write(out_fd, &res, sizeof res) != static_cast<ssize_t>(sizeof res)) _exit(1);
  _exit(0);
}

Companion fork_companion(int domain) {
  int down[2], up[2];
  if (pipe(down) != 0 || pipe(up) != 0) std::exit(1);
  const pid_t pid = fork();
  if (pid == 0) {
    close(down[1]);
    close(up[0]);
    companion_main(domain, down[0], up[1]);
  }
  close(down[0]);
  close(up[1]);
  return Companion{pid, down[1], up[0]};
}

constexpr int kRounds = 5;  // bare, bridge, bare, bridge, ...: medians of interleaved rounds
std::vector<Companion> g_companions;  // 2 per round, forked before any thread exists

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

long context_switches() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_nvcsw + u.ru_nivcsw;
}


// Publishes every topic of the table at its rate for `seconds`, through `publish(index, timestamp)`.
template <class Publish>
uint64_t run_source(const dds::TopicTable &table, double seconds, Publish publish) {
  struct Due {
    Clock::duration period;
    Clock::time_point next;
  };
  std::vector<Due> due;
  const auto start = Clock::now();
  for (const dds::TopicEntry &e : table.publications) {
    // Published at half the table's limit: the default table's rates (see dds_bench_topics.yaml).
    due.push_back({std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(2.0 / e.rate_limit_hz)), start});
  }
  const auto end = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  uint64_t published = 0;
  while (Clock::now() < end) {
    Clock::time_point next = end;
    for (size_t i = 0; i < due.size(); ++i) {
      if (Clock::now() >= due[i].next) {
        publish(i, hrt_absolute_time());
        ++published;
        due[i].next += due[i].period;
      }
      next = std::min(next, due[i].next);
    }
    std::this_thread::sleep_until(next);
  }
  return published;
}

struct Figures {
  double cpu_ms_per_s{0};
  long switches_per_s{0};
  Results latency{};
};

bool wait_ready(Companion &c) {
  const char go = 'g';
  if (write(c.to_child, &go, 1) != 1) return false;
  char ready = 0;
  return read(c.from_child, &ready, 1) == 1 && ready == 'r';
}

Results finish(Companion &c) {
  const char stop = 's';
  Results r{};
  if (write(c.to_child, &stop, 1) != 1 || read(c.from_child, &r, sizeof r) != static_cast<ssize_t>(sizeof r)) {
    std::fprintf(stderr, "dds_bench: the companion did not report\n");
  }
  waitpid(c.pid, nullptr, 0);
  return r;
}

// One round through the bridge: a threaded executor, the bridge module, uORB publishers.
Expected<Figures> bridge_round(Companion &c, int domain) {
  const dds::TopicTable table = load_table();
  std::string error;
  platform::ThreadedExecutor exec;
  platform::set_executor(&exec);
  std::ostringstream out;
  platform::Shell shell(out);
  auto bridge = DdsBridge::create(shell, {"dds_bridge", "start", "-d", std::to_string(domain), "-t", OMNINDT_DDS_BENCH_TOPICS},
                                  error);
  if (bridge == nullptr) return Expected<Figures>::failure(error);
  std::vector<uORB::DeviceNode *> nodes;
  std::vector<std::vector<uint64_t>> samples;
  for (const dds::TopicEntry &e : table.publications) {
    nodes.push_back(uORB::Manager::instance().get_or_create(e.meta, 0));
    nodes.back()->add_publisher();
    samples.emplace_back(e.meta->o_size / 8 + 1, 0);
  }
  if (!wait_ready(c)) return Expected<Figures>::failure("companion not ready");
  Figures f{};
  const double cpu0 = cpu_seconds();
  const long sw0 = context_switches();
  run_source(table, g_seconds, [&](size_t i, uint64_t ts) {
    std::memcpy(samples[i].data(), &ts, sizeof ts);
    nodes[i]->publish(samples[i].data());
  });
  f.cpu_ms_per_s = (cpu_seconds() - cpu0) * 1e3 / g_seconds;
  f.switches_per_s = static_cast<long>(static_cast<double>(context_switches() - sw0) / g_seconds);
  f.latency = finish(c);
  bridge.reset();
  for (auto *n : nodes) n->remove_publisher();
  platform::set_executor(nullptr);
  return f;
}

// One round with plain Fast DDS writers of the same fastddsgen types, written where published.
Expected<Figures> bare_round(Companion &c, int domain) {
  const dds::TopicTable table = load_table();
  auto participant = dds::BareParticipant::create(domain);
  if (!participant) return Expected<Figures>::failure(participant.error());
  std::vector<std::unique_ptr<dds::BareWriter>> writers;
  for (const dds::TopicEntry &e : table.publications) {
    auto writer = participant.value()->writer(dds::wire_topic("", true, e.wire_name), e.wire->ros_type, e.qos);
    if (!writer) return Expected<Figures>::failure(writer.error());
    writers.push_back(std::move(writer).value());
  }
  if (!wait_ready(c)) return Expected<Figures>::failure("companion not ready");
  Figures f{};
  const double cpu0 = cpu_seconds();
  const long sw0 = context_switches();
  run_source(table, g_seconds, [&](size_t i, uint64_t ts) { writers[i]->write(ts); });
  f.cpu_ms_per_s = (cpu_seconds() - cpu0) * 1e3 / g_seconds;
  f.switches_per_s = static_cast<long>(static_cast<double>(context_switches() - sw0) / g_seconds);
  f.latency = finish(c);
  return f;
}

template <class Get>
double median(const std::vector<Figures> &v, Get get) {
  std::vector<double> x;
  for (const Figures &f : v) x.push_back(get(f));
  std::sort(x.begin(), x.end());
  return x[x.size() / 2];
}

void BM_TelemetryEgress(benchmark::State &state) {
  std::vector<Figures> bare, bridge;
  for (auto _ : state) {
    for (int round = 0; round < kRounds; ++round) {
      const Expected<Figures> bare_figures = bare_round(g_companions[2 * round], kFirstDomain + 2 * round);
      if (!bare_figures) {
        state.SkipWithError(bare_figures.error().c_str());
        return;
      }
      const Expected<Figures> bridge_figures = bridge_round(g_companions[2 * round + 1], kFirstDomain + 2 * round + 1);
      if (!bridge_figures) {
        state.SkipWithError(bridge_figures.error().c_str());
        return;
      }
      const Figures &fb = bare_figures.value();
      const Figures &fr = bridge_figures.value();
      bare.push_back(fb);
      bridge.push_back(fr);
      std::printf("round %d: bare %.1f ms/s (p50 %.0f us, p99 %.0f us, %llu samples, %ld sw/s) | "
                  "bridge %.1f ms/s (p50 %.0f us, p99 %.0f us, %llu samples, %ld sw/s)\n",
                  round + 1, fb.cpu_ms_per_s, fb.latency.p50_us, fb.latency.p99_us,
                  static_cast<unsigned long long>(fb.latency.samples), fb.switches_per_s, fr.cpu_ms_per_s,
                  fr.latency.p50_us, fr.latency.p99_us, static_cast<unsigned long long>(fr.latency.samples),
                  fr.switches_per_s);
      std::fflush(stdout);
    }
    state.SetIterationTime(2.0 * kRounds * g_seconds);
  }
  auto cpu = [](const Figures &f) { return f.cpu_ms_per_s; };
  auto p50 = [](const Figures &f) { return f.latency.p50_us; };
  auto p99 = [](const Figures &f) { return f.latency.p99_us; };
  state.counters["bare_cpu_ms_per_s"] = median(bare, cpu);
  state.counters["bridge_cpu_ms_per_s"] = median(bridge, cpu);
  state.counters["bare_p50_us"] = median(bare, p50);
  state.counters["bridge_p50_us"] = median(bridge, p50);
  state.counters["bare_p99_us"] = median(bare, p99);
  state.counters["bridge_p99_us"] = median(bridge, p99);
}

BENCHMARK(BM_TelemetryEgress)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

// Prints the ratio lines from the medians (same format as test/bench/ratio_reporter.hpp).
class EgressReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run> &runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run &r : runs) {
      for (const auto &[k, c] : r.counters) figures_[k] = c.value;
    }
  }
  void finish() {
    const double cpu = figures_["bridge_cpu_ms_per_s"] / figures_["bare_cpu_ms_per_s"];
    std::printf("\nRATIO bridge / bare Fast DDS#cpu_ms_per_s = %.2f (target <= 1.20) %s\n", cpu, cpu <= 1.2 ? "ok" : "MISSED");
    std::printf("RATIO bridge / bare Fast DDS#p50_us = %.2f\n", figures_["bridge_p50_us"] / figures_["bare_p50_us"]);
    std::printf("RATIO bridge / bare Fast DDS#p99_us = %.2f\n", figures_["bridge_p99_us"] / figures_["bare_p99_us"]);
    const double p99 = figures_["bridge_p99_us"];
    std::printf("TARGET bridge p99 = %.0f us (target <= 1000 us) %s\n", p99, p99 <= 1000 ? "ok" : "MISSED");
  }

 private:
  std::map<std::string, double> figures_;
};

}  // namespace

int main(int argc, char **argv) {
  if (std::getenv("OMNINDT_DDS_BENCH_NETNS") == nullptr) {
    setenv("OMNINDT_DDS_BENCH_NETNS", "1", 1);
    std::vector<char *> args{const_cast<char *>(OMNINDT_DDS_NETNS), argv[0]};
    for (int i = 1; i < argc; ++i) args.push_back(argv[i]);
    args.push_back(nullptr);
    execv(OMNINDT_DDS_NETNS, args.data());
    std::perror("dds_bench: cannot run inside test/support/dds_netns.sh");
    return 1;
  }
  if (const char *s = std::getenv("DDS_BENCH_SECONDS")) g_seconds = std::atof(s);
  platform::clock_use_realtime();
  // The companions fork before anything starts a thread.
  for (int i = 0; i < 2 * kRounds; ++i) g_companions.push_back(fork_companion(kFirstDomain + i));
  benchmark::Initialize(&argc, argv);
  EgressReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.finish();
  benchmark::Shutdown();
  return 0;
}
