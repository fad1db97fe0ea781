// Soak (issue 13 item 7): one hour of simulated flight in lockstep with random faults and 30
// measurement cycles, as the image boots (the omnindt process, default parameters, seeded):
// ten sorties at the mock-up wall, each taking off, running three NDT cycles from the RC switch
// while random recoverable faults come and go (F/T dropout and saturation, a silent or garbling
// gauge, a failed rotor, a stuck battery carriage, RC loss, a vision dropout or
// jump, a gust, the surface removed), then landing, disarming and swapping the battery.
// Asserts: no crash (the job ends with shutdown, exit 0), memory flat (the process's RSS sampled
// from /proc every 100 ms of wall time), every cycle the pilot started recorded (a measurement
// or a failure in the report and in the ULog, or a refusal with its reason in the ULog).
// `make soak` runs it (a few minutes); ctest does not (DISABLED_).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "FlightLog.hpp"

extern char **environ;

namespace {

namespace fs = std::filesystem;

constexpr int kSorties = 10;
constexpr int kCyclesPerSortie = 3;
constexpr double kSortieS = 360.0;  // ten sorties: one hour
constexpr unsigned kSeed = 20261216;

struct Event {
  double t;
  std::string command;
};

struct Plan {
  std::string scenario;  // the pilot (rc_sim)
  std::vector<Event> job;  // fault and battery commands at simulated times
  std::map<std::string, int> faults;  // kind -> count
};

Plan makePlan(unsigned seed) {
  std::mt19937 rng(seed);
  auto uniform = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  auto pick = [&](int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng); };
  Plan plan;
  std::ostringstream s;
  s << "# soak: " << kSorties << " sorties of " << kCyclesPerSortie << " NDT cycles at the mock-up wall (generated, seed " << seed
    << ")\n";
  for (int k = 0; k < kSorties; ++k) {
    const double t0 = k * kSortieS;
    s << "t=" << t0 + 0.5 << " mode hold\nt=" << t0 + 2 << " arm\nt=" << t0 + 3 << " takeoff 1.5\n";
    if (k == 0) {  // to the wall once; later sorties land and take off in front of it
      s << "t=" << t0 + 6 << " mode position\nt=" << t0 + 6 << " sticks pitch=0.55\nt=" << t0 + 9 << " center\nt=" << t0 + 10
        << " mode hold\n";
    }
    plan.job.push_back({t0 + 1.0, "simulator battery 1"});  // a fresh battery on the ground
    for (int c = 0; c < kCyclesPerSortie; ++c) {
      const double on = t0 + 12 + c * 95.0;
      s << "t=" << on << " ndt on\nt=" << on + 60 << " ndt off\n";
      const double at = on + uniform(1.0, 30.0);
      switch (pick(13)) {
        case 0: plan.job.push_back({at, "arm_sim ft drop"}); plan.job.push_back({at + 2, "arm_sim ft ok"}); plan.faults["F/T dropout"]++; break;
        case 1: plan.job.push_back({at, "arm_sim ft saturate"}); plan.job.push_back({at + 1, "arm_sim ft ok"}); plan.faults["F/T saturated"]++; break;
        case 2: plan.job.push_back({at, "gauge_sim silent"}); plan.job.push_back({at + 6, "gauge_sim ok"}); plan.faults["gauge silent"]++; break;
        case 3: plan.job.push_back({at, "gauge_sim garbage"}); plan.job.push_back({at + 6, "gauge_sim ok"}); plan.faults["gauge garbage"]++; break;
        case 4: {
          const std::string r = std::to_string(pick(8));
          plan.job.push_back({at, "simulator fail " + r});
          plan.job.push_back({at + 8, "simulator repair " + r});
          plan.faults["rotor failed"]++;
          break;
        }
        case 5: plan.job.push_back({at, "rc_sim loss"}); plan.job.push_back({at + 1.5, "rc_sim resume"}); plan.faults["RC loss"]++; break;
        case 6: {
          char g[80];
          std::snprintf(g, sizeof(g), "simulator gust %.1f %.1f 2", uniform(-4, 4), uniform(-4, 4));
          plan.job.push_back({at, g});
          plan.faults["gust"]++;
          break;
        }
        case 7: plan.job.push_back({at, "simulator vision off 1"}); plan.faults["vision dropout"]++; break;
        case 8: plan.job.push_back({at, "simulator vision_jump 0.05 0.02 0"}); plan.faults["vision jump"]++; break;
        case 9: plan.job.push_back({at, "arm_sim surface off"}); plan.job.push_back({at + 3, "arm_sim surface on"}); plan.faults["surface removed"]++; break;
        // No seized tilt servo here: it is not a recoverable fault. Once found, the failure is
        // latched, the vehicle lands and arming stays blocked (the fault matrix's Servo* rows);
        // with it the soak flew 3 of its 30 cycles and refused 27 starts.
        case 10: plan.job.push_back({at, "arm_sim carriage stuck"}); plan.job.push_back({at + 5, "arm_sim carriage free"}); plan.faults["carriage stuck"]++; break;
        default: plan.faults["none"]++; break;
      }
    }
    s << "t=" << t0 + 300 << " land\nt=" << t0 + 330 << " disarm\n";
  }
  s << "t=" << kSorties * kSortieS << " end\n";
  plan.scenario = s.str();
  std::stable_sort(plan.job.begin(), plan.job.end(), [](const Event &a, const Event &b) { return a.t < b.t; });
  return plan;
}

long rssKiB(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  long value = -1;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmRSS:", 0) == 0) {
      std::istringstream(line.substr(6)) >> value;
      break;
    }
  }
  return value;
}

}  // namespace

TEST(DISABLED_Soak, OneHourTenSortiesThirtyCyclesRandomFaultsNoCrashFlatMemoryEveryCycleRecorded) {
  const fs::path workdir = fs::path(OMNINDT_TEST_RUN_DIR) / "Soak";
  std::error_code ec;
  fs::remove_all(workdir, ec);
  fs::create_directories(workdir);
  const Plan plan = makePlan(kSeed);
  const std::string scenario = (workdir / "soak.scenario").string();
  std::ofstream(scenario) << plan.scenario;
  // The job: a thin log (the full SITL profile writes ~1 MB per simulated second), the pilot,
  // the faults at their times, the status at the end, a clean shutdown.
  std::ostringstream job;
  job << "logger stop\nlogger start -p " << OMNINDT_ROMFS << "/logger/soak.profile\nsource sitl/mockup_wall\nrc_sim play "
      << scenario << "\n";
  double now = 0;
  for (const Event &e : plan.job) {
    if (e.t > now) job << "sleep " << e.t - now << "\n";
    now = std::max(now, e.t);
    job << e.command << "\n";
  }
  job << "sleep " << kSorties * kSortieS + 2 - now << "\nndt_mission status\ncommander status\nlogger stop\nshutdown\n";
  const std::string job_file = (workdir / "soak_job").string();
  std::ofstream(job_file) << job.str();

  // Run it, sampling the RSS.
  int pipe_fds[2];
  ASSERT_EQ(pipe(pipe_fds), 0);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDERR_FILENO);
  posix_spawn_file_actions_addclose(&actions, pipe_fds[0]);
  std::vector<std::string> args{OMNINDT_IMAGE, "-d", workdir.string(), "-s", job_file};
  std::vector<char *> argv;
  for (std::string &a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const auto wall0 = std::chrono::steady_clock::now();
  ASSERT_EQ(posix_spawn(&pid, OMNINDT_IMAGE, &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  close(pipe_fds[1]);
  std::string console;
  std::vector<long> rss;
  char buffer[8192];
  for (;;) {
    pollfd p{pipe_fds[0], POLLIN, 0};
    if (poll(&p, 1, 100) > 0) {
      const ssize_t n = read(pipe_fds[0], buffer, sizeof(buffer));
      if (n <= 0) break;
      console.append(buffer, static_cast<size_t>(n));
    }
    const long r = rssKiB(pid);
    if (r > 0) rss.push_back(r);
    if (std::chrono::steady_clock::now() - wall0 > std::chrono::minutes(30)) {
      kill(pid, SIGKILL);
      ADD_FAILURE() << "timeout";
      break;
    }
  }
  close(pipe_fds[0]);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  std::ofstream(workdir / "console.txt") << console;
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "the image did not end cleanly (console in " << workdir.string() << ")";

  // Memory: the largest RSS of the last quarter against that of the second quarter (after the
  // first sortie's start-up).
  ASSERT_GE(rss.size(), 40u);
  const size_t q = rss.size() / 4;
  const long q2 = *std::max_element(rss.begin() + static_cast<long>(q), rss.begin() + static_cast<long>(2 * q));
  const long q4 = *std::max_element(rss.end() - static_cast<long>(q), rss.end());
  const long first = rss.front(), peak = *std::max_element(rss.begin(), rss.end());

  // Records: the report, the ULog's thickness_measurement, the ULog's refusals.
  int report_ok = 0, report_failed = 0;
  std::ifstream report(workdir / "inspection" / "report.jsonl");
  for (std::string line; std::getline(report, line);) {
    (line.find("\"status\":\"ok\"") != std::string::npos ? report_ok : report_failed)++;
  }
  const omnindt::test::FlightLog log = omnindt::test::FlightLog::fromWorkdir(workdir.string());
  ASSERT_TRUE(log.ok()) << log.error();
  const omnindt::test::Series records = log.series("thickness_measurement", "status");
  int refused = 0, log_ok = 0;
  for (double v : records.v) log_ok += v == 0.0 ? 1 : 0;
  std::map<std::string, int> reasons;
  for (const auto &m : log.reader().logged()) {
    if (m.text.find("ndt: start refused") != std::string::npos) ++refused;
    const size_t abort = m.text.find("-> ABORT (");
    if (abort != std::string::npos) reasons[m.text.substr(abort + 10, m.text.find(' ', abort + 10) - abort - 10)]++;
  }
  const double sim_s = kSorties * kSortieS;
  std::printf("soak: %.0f s simulated in %.0f s wall (x%.0f), seed %u\n", sim_s, wall_s, sim_s / wall_s, kSeed);
  std::printf("  faults:");
  for (const auto &[kind, n] : plan.faults) std::printf(" %s %d;", kind.c_str(), n);
  std::printf("\n  cycles started %d: report %d ok + %d failed, ULog %zu records (%d ok), %d refused starts\n",
              kSorties * kCyclesPerSortie, report_ok, report_failed, records.size(), log_ok, refused);
  std::printf("  aborts:");
  for (const auto &[reason, n] : reasons) std::printf(" %s %d;", reason.c_str(), n);
  std::printf("\n  RSS: %ld KiB at start, %ld KiB peak, max %ld KiB in the 2nd quarter, %ld KiB in the last (%zu samples)\n",
              first, peak, q2, q4, rss.size());

  EXPECT_EQ(report_ok + report_failed, static_cast<int>(records.size())) << "report and ULog disagree";
  EXPECT_EQ(report_ok, log_ok);
  EXPECT_EQ(static_cast<int>(records.size()) + refused, kSorties * kCyclesPerSortie) << "a cycle left no trace";
  // A soak of measurement cycles flies them: starts refused all day (a latched failure) pass the
  // line above and test nothing.
  EXPECT_GE(static_cast<int>(records.size()), kSorties * kCyclesPerSortie - 3) << refused << " starts refused";
  EXPECT_LE(q4 - q2, 2048) << "RSS grows";
  if (!::testing::Test::HasFailure() && !std::getenv("OMNINDT_KEEP_RUNS")) fs::remove_all(workdir, ec);
}
