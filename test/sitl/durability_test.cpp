// Durability (issue 13 item 8): the image process killed with SIGKILL during a measurement leaves
// the inspection report (JSON lines) and the flight's ULog intact up to their last complete
// record, and a restart in the same working directory appends to the report.
//
// A real process: the omnindt executable runs the reference experiment (ROMFS/sitl/default_job's
// flight: two NDT cycles) in lockstep; the test reads its console and sends SIGKILL as soon as the
// second cycle enters MEASURE (the first cycle's record is in the report by then). Nothing in the
// image gets a chance to flush or close anything.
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
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "FlightLog.hpp"
#include "inspection/ReportWriter.hpp"
#include "ulog/ulog_reader.hpp"

extern char **environ;

namespace {

namespace fs = std::filesystem;

#ifndef OMNINDT_IMAGE
#error "OMNINDT_IMAGE: path of the omnindt executable"
#endif

// Runs the image with `args`; calls `on_line` with each console line (stdout and stderr) and
// SIGKILLs the process when it returns true. Returns the wait status (or -1), and the console.
struct ImageRun {
  int status{-1};
  bool killed{false};
  std::string console;
};

ImageRun runImage(const std::vector<std::string> &args, const std::function<bool(const std::string &)> &kill_when,
             double timeout_s = 120.0) {
  ImageRun run;
  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) return run;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDERR_FILENO);
  posix_spawn_file_actions_addclose(&actions, pipe_fds[0]);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  std::vector<std::string> argv_store{OMNINDT_IMAGE};
  argv_store.insert(argv_store.end(), args.begin(), args.end());
  std::vector<char *> argv;
  for (std::string &a : argv_store) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int spawned = posix_spawn(&pid, OMNINDT_IMAGE, &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(pipe_fds[1]);
  if (spawned != 0) {
    close(pipe_fds[0]);
    return run;
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  std::string pending;
  char buffer[4096];
  for (;;) {
    pollfd p{pipe_fds[0], POLLIN, 0};
    const int ready = poll(&p, 1, 100);
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      run.console += "\n[test: timeout, killed]\n";
      break;
    }
    if (ready <= 0) continue;
    const ssize_t n = read(pipe_fds[0], buffer, sizeof(buffer));
    if (n <= 0) break;  // the image closed its output (exited)
    pending.append(buffer, static_cast<size_t>(n));
    size_t nl;
    while ((nl = pending.find('\n')) != std::string::npos) {
      const std::string line = pending.substr(0, nl);
      pending.erase(0, nl + 1);
      run.console += line + "\n";
      if (!run.killed && kill_when && kill_when(line)) {
        kill(pid, SIGKILL);
        run.killed = true;
      }
    }
  }
  close(pipe_fds[0]);
  int status = 0;
  if (waitpid(pid, &status, 0) == pid) run.status = status;
  return run;
}

std::string readAll(const std::string &path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<fs::path> ulogs(const fs::path &workdir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto &e : fs::recursive_directory_iterator(workdir / "log", ec)) {
    if (e.path().extension() == ".ulg") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST(Durability, KilledDuringAMeasurementTheReportAndLogAreIntactAndARestartAppends) {
  const fs::path workdir = fs::path(OMNINDT_TEST_RUN_DIR) / "Durability.KillDuringMeasurement";
  std::error_code ec;
  fs::remove_all(workdir, ec);
  const std::string romfs = OMNINDT_ROMFS;
  const std::string report = (workdir / "inspection" / "report.jsonl").string();

  // 1. The reference experiment, killed as the second cycle starts measuring.
  const ImageRun first = runImage({"-d", workdir.string(), "-s", romfs + "/sitl/default_job"}, [](const std::string &line) {
    return line.find("ndt p0 c2: CONTACT -> MEASURE") != std::string::npos;
  });
  ASSERT_TRUE(first.killed) << first.console;
  ASSERT_TRUE(WIFSIGNALED(first.status) && WTERMSIG(first.status) == SIGKILL) << first.console;

  // The report: every line a complete record; the first cycle's, and nothing of the second.
  const std::string report_before = readAll(report);
  auto contents = omnindt::inspection::readReport(report);
  ASSERT_TRUE(contents) << contents.error();
  ASSERT_EQ(contents.value().records.size(), 1u) << report_before;
  EXPECT_TRUE(contents.value().records[0].ok);
  EXPECT_EQ(contents.value().partial_tail_bytes, 0u);
  ASSERT_FALSE(report_before.empty());
  EXPECT_EQ(report_before.back(), '\n');

  // The ULog: readable, every message up to the last complete one, and it reaches the kill
  // (the second cycle's CONTACT phase is in it).
  const std::vector<fs::path> logs = ulogs(workdir);
  ASSERT_EQ(logs.size(), 1u);
  const std::string killed_log = readAll(logs[0].string());
  ulog::Reader log;
  const omnindt::Status loaded = log.load_file(logs[0].string());
  ASSERT_TRUE(loaded.ok()) << loaded.error();
  EXPECT_TRUE(log.warnings().empty()) << log.warnings().front();
  EXPECT_LE(killed_log.size() - log.valid_bytes(), 65535u + 3u) << "at most one message is cut";
  bool saw_second_contact = false;
  for (const auto &m : log.logged()) {
    if (m.text.find("ndt p0 c2: APPROACH -> CONTACT") != std::string::npos) saw_second_contact = true;
  }
  EXPECT_TRUE(saw_second_contact) << "the log stops before the kill";
  // Killed while measuring: the log's last mission state is the second cycle's MEASURE (or
  // CONTACT, if the logger had not yet written the last change).
  const omnindt::test::FlightLog flight = omnindt::test::FlightLog::fromWorkdir(workdir.string());
  ASSERT_TRUE(flight.ok()) << flight.error();
  const omnindt::test::Series phase = flight.series("ndt_mission_status", "phase");
  const omnindt::test::Series cycle = flight.series("ndt_mission_status", "cycle");
  ASSERT_FALSE(phase.empty());
  EXPECT_EQ(cycle.v.back(), 2.0);
  EXPECT_TRUE(phase.v.back() == 6.0 || phase.v.back() == 5.0) << "last phase " << phase.v.back();
  std::printf("killed in the second MEASURE: report %zu bytes (1 record), log %zu bytes, %zu valid, %s, %zu messages\n",
              report_before.size(), killed_log.size(), log.valid_bytes(), log.truncated() ? "tail cut" : "no cut tail",
              log.message_count());

  // A kill in the middle of a report write leaves a torn tail: the restart must cut it.
  const std::string torn = "{\"point_id\":0,\"cycle\":2,\"status\":\"ok\",\"thickness_mean_mm\":1";
  {
    std::ofstream out(report, std::ios::app | std::ios::binary);
    out << torn;
  }

  // 2. Restart in the same working directory: one cycle, then a clean shutdown.
  const std::string job = (workdir / "one_cycle_job").string();
  {
    std::ofstream out(job);
    out << "source sitl/mockup_wall\nrc_sim play ndt_reference.scenario\nsleep 46\nndt_mission status\nshutdown\n";
  }
  const ImageRun second = runImage({"-d", workdir.string(), "-s", job}, {});
  ASSERT_TRUE(WIFEXITED(second.status) && WEXITSTATUS(second.status) == 0) << second.console;
  EXPECT_NE(second.console.find("cut a torn last"), std::string::npos) << second.console;

  const std::string report_after = readAll(report);
  ASSERT_GE(report_after.size(), report_before.size());
  EXPECT_EQ(report_after.substr(0, report_before.size()), report_before) << "the old records are kept byte for byte";
  contents = omnindt::inspection::readReport(report);
  ASSERT_TRUE(contents) << contents.error();
  ASSERT_EQ(contents.value().records.size(), 2u) << report_after;
  EXPECT_TRUE(contents.value().records[1].ok);
  EXPECT_EQ(report_after.find(torn), std::string::npos) << "the torn record is gone";
  // The killed flight's log is left as it was; the restart writes a log of its own.
  EXPECT_EQ(readAll(logs[0].string()), killed_log);
  EXPECT_EQ(ulogs(workdir).size(), 2u);
  if (!::testing::Test::HasFailure()) fs::remove_all(workdir, ec);
}
