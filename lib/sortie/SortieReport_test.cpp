// The sortie report: per point figures against a hand computation, flags, failed and unreached
// points, the HTML page in a real headless browser (Debian's chromium), and the Tools/ command.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "inspection/ReportWriter.hpp"
#include "sortie/SortieReport.hpp"

using namespace omnindt;
using namespace omnindt::sortie;
using nlohmann::json;

namespace {

const std::string kPlan = std::string(OMNINDT_ROMFS) + "/sortie/two_walls.plan.yaml";
const std::string kTruth = std::string(OMNINDT_ROMFS) + "/sortie/two_walls.truth.yaml";

inspection::MeasurementRecord record(uint32_t point, bool ok, double thickness, uint64_t start_us) {
  inspection::MeasurementRecord r;
  r.point_id = point;
  r.cycle = 1;
  r.ok = ok;
  r.source = "sortie";
  r.reason = ok ? "none" : "no_reading";
  r.reason_code = ok ? 0 : 5;
  r.cycle_start_us = start_us;
  r.timestamp_us = start_us + 30000000;
  r.utc = "2026-06-01T10:00:00.000Z";
  if (ok) {
    r.thickness_mean_mm = r.thickness_min_mm = r.thickness_max_mm = thickness;
    r.thickness_std_mm = 0.0;
    r.sample_count = 5;
    r.echo_count = 3;
  }
  r.force_setpoint_n = 3.5;
  r.force_mean_n = 3.5;
  r.force_std_n = 0.03;
  r.force_rmse_n = 0.03;
  r.alignment_error_deg = 0.5;
  return r;
}

// Every point read at its true thickness but W-04, which failed its three tries.
std::vector<inspection::MeasurementRecord> sortieRecords(const InspectionPlan &plan, const WorldTruth &truth) {
  std::vector<inspection::MeasurementRecord> out;
  uint64_t t = 10000000;
  for (size_t i = 0; i < plan.points.size(); ++i) {
    double mm = truth.default_thickness_mm;
    for (const auto &[id, v] : truth.thickness_mm) {
      if (id == plan.points[i].id) mm = v;
    }
    const int tries = plan.points[i].id == "W-04" ? 3 : 1;
    for (int k = 0; k < tries; ++k) out.push_back(record(static_cast<uint32_t>(i), plan.points[i].id != "W-04", mm, t += 40000000));
  }
  inspection::MeasurementRecord pilot = record(0, true, 1.0, 5000000);  // not the sortie's: ignored
  pilot.source = "rc";
  out.push_back(pilot);
  return out;
}

const json &point(const json &report, const std::string &id) {
  for (const json &p : report["points"]) {
    if (p["id"] == id) return p;
  }
  static const json none;
  ADD_FAILURE() << "no point " << id;
  return none;
}

std::vector<std::string> flags(const json &p) {
  std::vector<std::string> out;
  for (const json &f : p["flags"]) out.push_back(f.get<std::string>());
  return out;
}

std::string tempDir(const std::string &name) {
  const auto dir = std::filesystem::temp_directory_path() / ("omnindt_sortie_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

std::string run(const std::string &command, int &status) {
  std::string out;
  FILE *p = ::popen((command + " 2>&1").c_str(), "r");
  if (!p) {
    status = -1;
    return out;
  }
  char buf[4096];
  size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof(buf), p)) > 0) out.append(buf, n);
  status = ::pclose(p);
  return out;
}

std::string chromium() {
  for (const char *c : {"/usr/bin/chromium", "/usr/bin/chromium-browser"}) {
    if (std::filesystem::exists(c)) return c;
  }
  return {};
}

}  // namespace

TEST(SortieReport, FiguresMatchTheHandComputationAndTheCorrodedPointsAreFlagged) {
  const InspectionPlan plan = loadPlan(kPlan).value();
  const WorldTruth truth = loadTruth(kTruth).value();
  ReportOptions options;
  options.survey_date = parseDate("2026-06-01").value();
  const auto report = buildReport(plan, sortieRecords(plan, truth), std::nullopt, options);
  ASSERT_TRUE(report) << report.error();
  const json &r = report.value();
  EXPECT_EQ(r["survey_date"], "2026-06-01");
  EXPECT_EQ(r["summary"]["measured"], 9);
  EXPECT_EQ(r["summary"]["skipped"], 1);

  // W-02 (see Corrosion_test): installed 2012-06-01 at 9.5, 2016 9.0, 2020 8.4, now 7.45.
  const json &w2 = point(r, "W-02");
  EXPECT_NEAR(w2["long_term_rate_mm_y"].get<double>(), (9.5 - 7.45) / (5113.0 / 365.25), 1e-9);
  EXPECT_NEAR(w2["short_term_rate_mm_y"].get<double>(), (8.4 - 7.45) / (2191.0 / 365.25), 1e-9);
  EXPECT_NEAR(w2["remaining_life_y"].get<double>(), 0.45 / ((8.4 - 7.45) / (2191.0 / 365.25)), 1e-9);
  EXPECT_EQ(w2["next_inspection"], "2027-11-01");
  EXPECT_EQ(flags(w2), std::vector<std::string>{"remaining_life_short"});
  // S-03: 9.20 mm under its 9.5 mm t_required: due now.
  const json &s3 = point(r, "S-03");
  EXPECT_EQ(flags(s3), std::vector<std::string>{"below_t_required"});
  EXPECT_DOUBLE_EQ(s3["remaining_life_y"].get<double>(), 0.0);
  EXPECT_EQ(s3["next_inspection"], "2026-06-01");
  // S-01: installed 12.7 (2012-06-01), 2020-06-01 12.5, now 12.45: LT 0.25 / 13.998631 y governs.
  const json &s1 = point(r, "S-01");
  EXPECT_NEAR(s1["long_term_rate_mm_y"].get<double>(), 0.25 / (5113.0 / 365.25), 1e-9);
  EXPECT_NEAR(s1["short_term_rate_mm_y"].get<double>(), 0.05 / (2191.0 / 365.25), 1e-9);
  EXPECT_NEAR(s1["remaining_life_y"].get<double>(), 2.95 / (0.25 / (5113.0 / 365.25)), 1e-9);
  EXPECT_EQ(s1["next_inspection"], "2036-05-31");  // 10-year cap: 3652.5 d -> 3652, 3 leap days
  EXPECT_TRUE(flags(s1).empty());
  // The corroded ones are the only flagged measured points.
  for (const json &p : r["points"]) {
    if (p["id"] != "S-03" && p["id"] != "W-02" && p["id"] != "W-04") {
      EXPECT_TRUE(flags(p).empty()) << p["id"];
    }
  }
  // W-04 failed three times: skipped with its reason, no thickness.
  const json &w4 = point(r, "W-04");
  EXPECT_EQ(w4["status"], "skipped");
  EXPECT_EQ(w4["reason"], "no_reading");
  EXPECT_EQ(w4["attempts"], 3);
  EXPECT_TRUE(w4["t_actual_mm"].is_null());
  EXPECT_TRUE(w4["reading"].is_null());
  EXPECT_EQ(flags(w4), std::vector<std::string>{"no_reading"});
  // The pilot's record on point 0 is not the sortie's.
  EXPECT_NEAR(point(r, "S-01")["t_actual_mm"].get<double>(), 12.45, 1e-12);
}

TEST(SortieReport, TheSortieLogNamesPointsNotReachedAndTheirReason) {
  const InspectionPlan plan = loadPlan(kPlan).value();
  SortieLog log;
  log.start_utc = "2026-06-01T09:58:00Z";
  log.start_us = 1;
  log.end_us = 1000000000;
  log.end_reason = "low_battery";
  for (size_t i = 0; i < plan.points.size(); ++i) {
    PointLog p;
    p.id = plan.points[i].id;
    if (i < 3) {
      p.status = "measured";
      p.tries = 1;
      p.flight_s = 8;
      p.measure_s = 30;
    } else {
      p.reason = "low_battery";
    }
    log.points.push_back(p);
  }
  std::vector<inspection::MeasurementRecord> records;
  for (uint32_t i = 0; i < 3; ++i) records.push_back(record(i, true, 12.4, 20000000 + i * 40000000ull));
  records.push_back(record(4, true, 12.4, 2000000000ull));  // after the sortie's end: another sortie
  const auto report = buildReport(plan, records, log);
  ASSERT_TRUE(report) << report.error();
  const json &r = report.value();
  EXPECT_EQ(r["survey_date"], "2026-06-01");  // from the log's start
  EXPECT_EQ(r["summary"]["measured"], 3);
  EXPECT_EQ(r["summary"]["not_reached"], 7);
  EXPECT_EQ(point(r, "S-05")["status"], "not_reached");
  EXPECT_EQ(point(r, "S-05")["reason"], "low_battery");
  EXPECT_EQ(flags(point(r, "S-05")), std::vector<std::string>{"not_reached"});
  EXPECT_DOUBLE_EQ(point(r, "S-02")["time_s"].get<double>(), 38.0);
  EXPECT_EQ(r["sortie"]["end_reason"], "low_battery");
  // JSON round trip of the log.
  const auto back = sortieLogFromJson(toJson(log));
  ASSERT_TRUE(back);
  EXPECT_EQ(back.value().points.size(), 10u);
  EXPECT_EQ(back.value().points[4].reason, "low_battery");
}

TEST(SortieReport, HtmlIsSelfContained) {
  const InspectionPlan plan = loadPlan(kPlan).value();
  ReportOptions options;
  options.survey_date = parseDate("2026-06-01").value();
  const json r = buildReport(plan, sortieRecords(plan, loadTruth(kTruth).value()), std::nullopt, options).value();
  const std::string html = renderHtml(r, plan);
  EXPECT_EQ(html.find("http:"), std::string::npos);
  EXPECT_EQ(html.find("https:"), std::string::npos);
  EXPECT_EQ(html.find(" src="), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  for (const PlanPoint &p : plan.points) EXPECT_NE(html.find("data-point=\"" + p.id + "\""), std::string::npos) << p.id;
  EXPECT_NE(html.find("<svg"), std::string::npos);
}

// The page as a browser renders it (after its script ran): every point has a table row and a
// mark on the structure's picture, every flag is shown, and the table is sorted by remaining
// life (the corroded point first).
TEST(SortieReportBrowser, ChromiumShowsEveryPointAndFlag) {
  const std::string browser = chromium();
  if (browser.empty()) GTEST_SKIP() << "chromium not installed (Tools/setup.sh installs it): browser check skipped";
  const InspectionPlan plan = loadPlan(kPlan).value();
  const std::string dir = tempDir("browser");
  const std::string records = dir + "/report.jsonl";
  {
    inspection::ReportWriter w;
    ASSERT_TRUE(w.open(records).ok());
    for (const auto &r : sortieRecords(plan, loadTruth(kTruth).value())) ASSERT_TRUE(w.append(r).ok());
  }
  ReportOptions options;
  options.survey_date = parseDate("2026-06-01").value();
  const auto files = writeReportFiles(plan, records, "", dir, options);
  ASSERT_TRUE(files) << files.error();
  int status = 0;
  const std::string dom = run("timeout 120 " + browser + " --headless --no-sandbox --disable-gpu --no-first-run " +
                                  "--user-data-dir=" + dir + "/profile --dump-dom file://" + files.value().html,
                              status);
  ASSERT_EQ(status, 0) << dom;
  for (const PlanPoint &p : plan.points) {
    EXPECT_TRUE(std::regex_search(dom, std::regex("<tr data-point=\"" + p.id + "\""))) << p.id;
    EXPECT_TRUE(std::regex_search(dom, std::regex("<g class=\"point [a-z]+\" data-point=\"" + p.id + "\""))) << p.id;
  }
  for (const json &p : files.value().report["points"]) {
    for (const json &f : p["flags"]) {
      const std::regex row("<tr data-point=\"" + p["id"].get<std::string>() + "\"[^\n]*<span class=\"flag\">" +
                           f.get<std::string>() + "</span>");
      EXPECT_TRUE(std::regex_search(dom, row)) << p["id"] << " " << f;
    }
  }
  EXPECT_NE(dom.find("data-sorted-by=\"remaining_life asc\""), std::string::npos) << "the page's script did not run";
  const size_t first = dom.find("<tr data-point=");
  ASSERT_NE(first, std::string::npos);
  EXPECT_EQ(dom.substr(first, 21), "<tr data-point=\"S-03\"") << dom.substr(first, 60);
  EXPECT_NE(dom.find("<g class=\"point bad\" data-point=\"S-03\""), std::string::npos);
  EXPECT_NE(dom.find("<g class=\"point poor\" data-point=\"W-02\""), std::string::npos);
  EXPECT_NE(dom.find("<g class=\"point none\" data-point=\"W-04\""), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(SortieReportTool, RegeneratesTheReportFromTheRecords) {
  const InspectionPlan plan = loadPlan(kPlan).value();
  const std::string dir = tempDir("tool");
  {
    inspection::ReportWriter w;
    ASSERT_TRUE(w.open(dir + "/report.jsonl").ok());
    for (const auto &r : sortieRecords(plan, loadTruth(kTruth).value())) ASSERT_TRUE(w.append(r).ok());
  }
  int status = 0;
  const std::string out = run(std::string(OMNINDT_SORTIE_REPORT_TOOL) + " --plan " + kPlan + " --records " + dir +
                                  "/report.jsonl --date 2026-06-01",
                              status);
  EXPECT_EQ(status, 0) << out;
  EXPECT_NE(out.find("S-03     measured        9.200 mm  RL    0.00 y  next 2026-06-01 below_t_required"), std::string::npos) << out;
  EXPECT_TRUE(std::filesystem::exists(dir + "/sortie_report.json"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/sortie_report.html"));
  std::ifstream in(dir + "/sortie_report.json");
  const json j = json::parse(in);
  EXPECT_EQ(j["summary"]["measured"], 9);
  // A broken plan: refused with its line, nothing written.
  std::ofstream(dir + "/bad.yaml") << "name: x\nstructure: []\npoints: []\n";
  const std::string bad = run(std::string(OMNINDT_SORTIE_REPORT_TOOL) + " --plan " + dir + "/bad.yaml --records " + dir +
                                  "/report.jsonl -o " + dir + "/bad",
                              status);
  EXPECT_NE(status, 0);
  EXPECT_NE(bad.find("bad.yaml:2:1: structure must be a non-empty list"), std::string::npos) << bad;
  EXPECT_FALSE(std::filesystem::exists(dir + "/bad/sortie_report.json"));
  std::filesystem::remove_all(dir);
}
