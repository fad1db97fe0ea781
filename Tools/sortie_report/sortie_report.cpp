// omnindt-sortie-report: regenerates a sortie's inspection report (JSON + self-contained HTML)
// from the plan, the measurement records and the sortie log (lib/sortie SortieReport).
//
//   omnindt-sortie-report --plan <plan.yaml> --records <workdir>/inspection/report.jsonl
//                         [--sortie <workdir>/inspection/sortie.json] [--date YYYY-MM-DD] [-o <dir>]
//
// Writes <dir>/sortie_report.json and <dir>/sortie_report.html (default dir: the records' folder)
// and prints one line per point. Exit 1 with the reason on a bad plan, records or log.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "sortie/SortieReport.hpp"

using namespace omnindt::sortie;

int main(int argc, char **argv) {
  std::string plan, records, sortie, out, date;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool value = i + 1 < argc;
    if (a == "--plan" && value) plan = argv[++i];
    else if (a == "--records" && value) records = argv[++i];
    else if (a == "--sortie" && value) sortie = argv[++i];
    else if (a == "--date" && value) date = argv[++i];
    else if (a == "-o" && value) out = argv[++i];
    else {
      std::fprintf(stderr,
                   "usage: omnindt-sortie-report --plan <plan.yaml> --records <report.jsonl> [--sortie <sortie.json>] "
                   "[--date YYYY-MM-DD] [-o <dir>]\n");
      return 2;
    }
  }
  if (plan.empty() || records.empty()) {
    std::fprintf(stderr, "omnindt-sortie-report: --plan and --records are required\n");
    return 2;
  }
  const auto p = loadPlan(plan);
  if (!p) {
    std::fprintf(stderr, "omnindt-sortie-report: %s\n", p.error().c_str());
    return 1;
  }
  ReportOptions options;
  if (!date.empty()) {
    const auto d = parseDate(date);
    if (!d) {
      std::fprintf(stderr, "omnindt-sortie-report: --date %s\n", d.error().c_str());
      return 1;
    }
    options.survey_date = d.value();
  }
  if (out.empty()) out = std::filesystem::path(records).parent_path().string();
  if (out.empty()) out = ".";
  const auto files = writeReportFiles(p.value(), records, sortie, out, options);
  if (!files) {
    std::fprintf(stderr, "omnindt-sortie-report: %s\n", files.error().c_str());
    return 1;
  }
  const nlohmann::json &r = files.value().report;
  for (const nlohmann::json &pt : r["points"]) {
    std::string flags;
    for (const auto &f : pt["flags"]) flags += (flags.empty() ? "" : ",") + f.get<std::string>();
    const double t = pt["t_actual_mm"].is_number() ? pt["t_actual_mm"].get<double>() : std::nan("");
    const double rl = pt["remaining_life_y"].is_number() ? pt["remaining_life_y"].get<double>() : std::nan("");
    std::printf("%-8s %-12s %8.3f mm  RL %7.2f y  next %-10s %s\n", pt["id"].get<std::string>().c_str(),
                pt["status"].get<std::string>().c_str(), t, rl,
                pt["next_inspection"].is_string() ? pt["next_inspection"].get<std::string>().c_str() : "-", flags.c_str());
  }
  std::printf("report: %s\n        %s\n", files.value().json.c_str(), files.value().html.c_str());
  return 0;
}
