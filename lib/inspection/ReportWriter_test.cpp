// The inspection report's durability: one complete JSON line per record, torn tails cut on open,
// short writes rolled back, kills leave only complete records, a restart appends.
#include "inspection/ReportWriter.hpp"

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

using namespace omnindt::inspection;
using omnindt::Expected;
using omnindt::Status;
namespace fs = std::filesystem;

namespace {

class TempDir {
 public:
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "ndt_report_XXXXXX").string();
    path_ = mkdtemp(tmpl.data());
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string file(const std::string &name) const { return (fs::path(path_) / name).string(); }

 private:
  std::string path_;
};

MeasurementRecord goodRecord(uint32_t point = 3, uint16_t cycle = 2) {
  MeasurementRecord r;
  r.timestamp_us = 12'500'000;
  r.cycle_start_us = 2'000'000;
  r.window_start_us = 10'000'000;
  r.window_end_us = 12'000'000;
  r.utc = "2026-12-16T11:01:06.123Z";
  r.point_id = point;
  r.cycle = cycle;
  r.ok = true;
  r.reason = "none";
  r.source = "rc";
  r.thickness_mean_mm = 19.01;
  r.thickness_std_mm = 0.02;
  r.thickness_min_mm = 18.98;
  r.thickness_max_mm = 19.04;
  r.sample_count = 6;
  r.no_reading_count = 1;
  r.echo_count = 3;
  r.velocity_m_s = 5920.0;
  r.force_setpoint_n = 3.5;
  r.force_mean_n = 3.49;
  r.force_std_n = 0.03;
  r.force_rmse_n = 0.0316;
  r.alignment_error_deg = 1.2;
  r.ee_position_ned_m = {1.0, 0.0, -1.4};
  r.ee_q_ned = {1.0, 0.0, 0.0, 0.0};
  r.base_position_ned_m = {0.55, 0.0, -1.5};
  r.base_q_ned = {1.0, 0.0, 0.0, 0.0};
  r.base_drift_max_m = 0.004;
  r.reseats = 0;
  return r;
}

MeasurementRecord failedRecord() {
  MeasurementRecord r = goodRecord();
  r.ok = false;
  r.reason_code = 5;
  r.reason = "no_reading";
  r.thickness_mean_mm = 19.0;  // must never reach the report
  r.sample_count = 0;
  return r;
}

std::string slurp(const std::string &path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const std::string &path, const std::string &bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

}  // namespace

TEST(ReportWriter, AppendsOneLinePerRecordThatReadsBackEqual) {
  TempDir dir;
  const std::string path = dir.file("inspection/report.jsonl");  // the directory is created
  ReportWriter w;
  ASSERT_TRUE(w.open(path).ok());
  ASSERT_TRUE(w.append(goodRecord(1, 1)).ok());
  ASSERT_TRUE(w.append(failedRecord()).ok());
  EXPECT_EQ(w.recordsWritten(), 2u);
  const std::string text = slurp(path);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 2);
  EXPECT_EQ(text.back(), '\n');

  const Expected<ReportContents> read_c = readReport(path);
  ASSERT_TRUE(read_c) << read_c.error();
  const ReportContents &c = read_c.value();
  ASSERT_EQ(c.records.size(), 2u);
  EXPECT_EQ(c.partial_tail_bytes, 0u);
  const MeasurementRecord &a = c.records[0];
  EXPECT_TRUE(a.ok);
  EXPECT_EQ(a.point_id, 1u);
  EXPECT_DOUBLE_EQ(a.thickness_mean_mm, 19.01);
  EXPECT_DOUBLE_EQ(a.force_rmse_n, 0.0316);
  EXPECT_EQ(a.ee_position_ned_m[2], -1.4);
  EXPECT_EQ(a.utc, "2026-12-16T11:01:06.123Z");
  EXPECT_FALSE(c.records[1].ok);
  EXPECT_TRUE(std::isnan(c.records[1].thickness_mean_mm));
}

TEST(ReportWriter, AFailedRecordNeverCarriesAThicknessAndNaNIsNull) {
  MeasurementRecord r = failedRecord();
  r.alignment_error_deg = MeasurementRecord::kNaN;
  const nlohmann::json j = toJson(r);
  for (const char *k : {"thickness_mean_mm", "thickness_std_mm", "thickness_min_mm", "thickness_max_mm", "alignment_error_deg"}) {
    EXPECT_TRUE(j.at(k).is_null()) << k;
  }
  EXPECT_EQ(j.at("status"), "failed");
  EXPECT_EQ(j.at("reason"), "no_reading");
  // A reader refuses a failed record that carries a thickness.
  nlohmann::json bad = j;
  bad["thickness_mean_mm"] = 19.0;
  const Expected<MeasurementRecord> back = fromJson(bad);
  EXPECT_FALSE(back);
  EXPECT_NE(back.error().find("failed record"), std::string::npos) << back.error();
}

TEST(ReportWriter, TornTailIsCutOnOpenAndTheNextRecordStartsOnItsOwnLine) {
  TempDir dir;
  const std::string path = dir.file("report.jsonl");
  {
    ReportWriter w;
    ASSERT_TRUE(w.open(path).ok());
    ASSERT_TRUE(w.append(goodRecord(1)).ok());
    ASSERT_TRUE(w.append(goodRecord(2)).ok());
  }
  const std::string complete = slurp(path);
  const std::string torn = toJson(goodRecord(3)).dump().substr(0, 57);  // what a kill mid-write leaves
  spit(path, complete + torn);

  const Expected<ReportContents> read_before = readReport(path);  // a reader ignores the torn tail
  ASSERT_TRUE(read_before) << read_before.error();
  const ReportContents &before = read_before.value();
  EXPECT_EQ(before.records.size(), 2u);
  EXPECT_EQ(before.partial_tail_bytes, torn.size());

  ReportWriter w;
  ASSERT_TRUE(w.open(path).ok());
  EXPECT_EQ(w.tornBytesRemoved(), torn.size());
  EXPECT_EQ(slurp(path), complete);
  ASSERT_TRUE(w.append(goodRecord(4)).ok());
  const Expected<ReportContents> read_after = readReport(path);
  ASSERT_TRUE(read_after) << read_after.error();
  const ReportContents &after = read_after.value();
  ASSERT_EQ(after.records.size(), 3u);
  EXPECT_EQ(after.records[2].point_id, 4u);
  EXPECT_EQ(after.partial_tail_bytes, 0u);
}

TEST(ReportWriter, NulBytesLeftByACrashAreCutToo) {
  TempDir dir;
  const std::string path = dir.file("report.jsonl");
  const std::string line = toJson(goodRecord()).dump() + "\n";
  spit(path, line + std::string(4096 + 17, '\0'));  // crosses a read block
  ReportWriter w;
  ASSERT_TRUE(w.open(path).ok());
  EXPECT_EQ(w.tornBytesRemoved(), 4096u + 17u);
  EXPECT_EQ(slurp(path), line);
}

TEST(ReportWriter, ATornFirstRecordLeavesAnEmptyReport) {
  TempDir dir;
  const std::string path = dir.file("report.jsonl");
  spit(path, "{\"schema\":1,\"utc\":\"20");
  ReportWriter w;
  ASSERT_TRUE(w.open(path).ok());
  EXPECT_EQ(slurp(path), "");
}

TEST(ReportWriter, ARestartAppends) {
  TempDir dir;
  const std::string path = dir.file("report.jsonl");
  for (uint32_t boot = 0; boot < 3; ++boot) {
    ReportWriter w;
    ASSERT_TRUE(w.open(path).ok());
    ASSERT_TRUE(w.append(goodRecord(boot, 1)).ok());
    ASSERT_TRUE(w.append(goodRecord(boot, 2)).ok());
  }
  const Expected<ReportContents> read_c = readReport(path);
  ASSERT_TRUE(read_c) << read_c.error();
  const ReportContents &c = read_c.value();
  ASSERT_EQ(c.records.size(), 6u);
  for (size_t i = 0; i < 6; ++i) EXPECT_EQ(c.records[i].point_id, i / 2);
}

// The number of complete lines in the file (0 if there is none).
size_t completeLines(const std::string &path) {
  const std::string text = fs::exists(path) ? slurp(path) : std::string();
  return static_cast<size_t>(std::count(text.begin(), text.end(), '\n'));
}

// A process killed (SIGKILL) at random moments while appending as fast as it can: after each
// kill, open() + read find only complete records, in order, and the next boot appends. The random
// moment is counted from the writer's first complete record, not from fork(): a slow start (a
// loaded machine, a sanitizer build) would otherwise be killed before it wrote anything.
TEST(ReportWriter, KilledWritersLeaveOnlyCompleteRecords) {
  TempDir dir;
  const std::string path = dir.file("report.jsonl");
  std::mt19937 rng(7);
  uint64_t cut = 0;
  for (int round = 0; round < 12; ++round) {
    const size_t lines_before = completeLines(path);
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      ReportWriter w;
      if (!w.open(path)) _exit(2);
      for (uint16_t i = 0;; ++i) {
        MeasurementRecord r = goodRecord(static_cast<uint32_t>(round), i);
        r.utc.assign(200u + (i % 7) * 300u, 'x');  // records of varied length
        if (!w.append(r)) _exit(3);
      }
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (completeLines(path) == lines_before && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    std::this_thread::sleep_for(std::chrono::microseconds(2000 + rng() % 20000));
    kill(child, SIGKILL);
    int status = 0;
    waitpid(child, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "writer exited on its own: " << WEXITSTATUS(status);

    ReportWriter w;
    ASSERT_TRUE(w.open(path).ok());
    cut += w.tornBytesRemoved();
    const Expected<ReportContents> read_c = readReport(path);
    ASSERT_TRUE(read_c) << read_c.error();
    const ReportContents &c = read_c.value();
    EXPECT_EQ(c.partial_tail_bytes, 0u);
  }
  const Expected<ReportContents> read_c = readReport(path);
  ASSERT_TRUE(read_c) << read_c.error();
  const ReportContents &c = read_c.value();
  EXPECT_GT(c.records.size(), 12u);
  // Within each writer's run the cycles are consecutive from 0: no record lost in the middle.
  std::map<uint32_t, uint16_t> next;
  for (const MeasurementRecord &r : c.records) {
    EXPECT_EQ(r.cycle, next[r.point_id]) << "point " << r.point_id;
    next[r.point_id] = static_cast<uint16_t>(r.cycle + 1);
  }
  std::printf("  %zu records over 12 kills, %llu torn bytes cut\n", c.records.size(), static_cast<unsigned long long>(cut));
}

// A file size limit makes write() short (as a full disk does): the partial record is rolled back.
TEST(ReportWriter, AShortWriteIsRolledBackAndReported) {
  TempDir dir;
  const std::string path = dir.file("report.jsonl");
  {
    ReportWriter w;
    ASSERT_TRUE(w.open(path).ok());
    ASSERT_TRUE(w.append(goodRecord(1)).ok());
  }
  const std::string before = slurp(path);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    signal(SIGXFSZ, SIG_IGN);
    ReportWriter w;
    if (!w.open(path)) _exit(2);
    rlimit limit{static_cast<rlim_t>(before.size() + 100), static_cast<rlim_t>(before.size() + 100)};
    if (setrlimit(RLIMIT_FSIZE, &limit) != 0) _exit(3);
    const std::string error = w.append(goodRecord(2)).error();
    _exit(error.find("cannot write") != std::string::npos ? 0 : 4);
  }
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_EQ(slurp(path), before);
}

TEST(ReportWriter, RefusesASymlinkAndANonDirectoryParent) {
  TempDir dir;
  const std::string target = dir.file("elsewhere.txt");
  spit(target, "precious\n");
  const std::string link = dir.file("report.jsonl");
  fs::create_symlink(target, link);
  ReportWriter w;
  EXPECT_FALSE(w.open(link).ok());
  EXPECT_FALSE(w.isOpen());
  EXPECT_EQ(slurp(target), "precious\n");

  const std::string file = dir.file("plain");
  spit(file, "");
  const Status refused = w.open(file + "/report.jsonl");
  EXPECT_FALSE(refused);
  EXPECT_NE(refused.error(), "");
  EXPECT_FALSE(w.append(goodRecord()).ok());  // not open: refused, no crash
}

TEST(ReportWriter, ALineWithANewlineIsRefused) {
  TempDir dir;
  ReportWriter w;
  ASSERT_TRUE(w.open(dir.file("r.jsonl")).ok());
  EXPECT_FALSE(w.appendLine("{\"a\":1}\n{\"b\":2}").ok());
  EXPECT_EQ(slurp(dir.file("r.jsonl")), "");
}

TEST(ReportWriter, AMalformedCompleteLineIsAnErrorNamingItsLine) {
  TempDir dir;
  const std::string path = dir.file("r.jsonl");
  spit(path, toJson(goodRecord()).dump() + "\n{not json}\n");
  const Expected<ReportContents> read = readReport(path);
  EXPECT_FALSE(read);
  EXPECT_NE(read.error().find(":2:"), std::string::npos) << read.error();
}

// The report tool's test data is what this writer produces: same keys, readable records.
TEST(ReportWriter, ToolSampleDataHasTheWritersSchema) {
  const Expected<ReportContents> read_c = readReport(OMNINDT_REPORT_SAMPLE);
  ASSERT_TRUE(read_c) << read_c.error();
  const ReportContents &c = read_c.value();
  EXPECT_GE(c.records.size(), 3u);
  std::set<std::string> keys;
  const nlohmann::json written = toJson(goodRecord());
  for (const auto &[k, v] : written.items()) keys.insert(k);
  std::ifstream in(OMNINDT_REPORT_SAMPLE);
  std::string line;
  while (std::getline(in, line)) {
    std::set<std::string> sample;
    const nlohmann::json j = nlohmann::json::parse(line);
    for (const auto &[k, v] : j.items()) sample.insert(k);
    EXPECT_EQ(sample, keys);
  }
}
