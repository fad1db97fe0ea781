#pragma once
// The inspector's report of a sortie: per plan point the reading (mean, std, n, echo count),
// force statistics, alignment, time and status, and against the plan t_actual vs t_required,
// long- and short-term corrosion rates, remaining life and the next inspection date
// (sortie/Corrosion), with flags. Built from the plan, the measurement records (lib/inspection,
// the JSON lines ndt_mission writes) and the sortie's own log (what it did at each point: tries,
// skip reasons, points not reached and why, times). JSON for machines (buildReport) and a
// self-contained HTML page (renderHtml: no network, inline SVG elevation of each surface with the
// points coloured by remaining life, a sortable table, the flags).

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "inspection/MeasurementRecord.hpp"
#include "sortie/Corrosion.hpp"
#include "sortie/InspectionPlan.hpp"
#include "util/Expected.hpp"

namespace omnindt::sortie {

inline constexpr int kReportSchema = 1;

// What the sortie did at one point (written by ndt_mission in sortie mode).
struct PointLog {
  std::string id;
  std::string status{"not_reached"};  // measured, skipped, not_reached
  std::string reason;                 // skipped: the last failure; not_reached: why the sortie ended
  int tries{0};
  double flight_s{0.0};   // from leaving the previous point (or take-off) to the start of the first cycle [s]
  double measure_s{0.0};  // first cycle start to the end of the last cycle [s]
};
struct SortieLog {
  std::string plan;                 // plan file
  std::string start_utc;            // wall clock at take-off (ISO 8601): the survey date
  uint64_t start_us{0}, end_us{0};  // since boot
  std::string end_reason;           // complete, low_battery, time_budget, wind, pilot_takeover, aborted, ...
  double battery_start{std::nan("")}, battery_end{std::nan("")};  // remaining fraction
  double total_s{0.0};  // take-off command to landed [s]
  std::vector<PointLog> points;
};
nlohmann::json toJson(const SortieLog &log);
Expected<SortieLog> sortieLogFromJson(const nlohmann::json &j);

struct ReportOptions {
  std::optional<Date> survey_date;  // default: the sortie log's start, else the last record's utc
};

// Records whose source is "sortie" count; records on point index i belong to plan point i
// (point ids in records are plan indices). With a sortie log, only records whose cycle started
// within [start_us, end_us] count (the report file accumulates boots).
Expected<nlohmann::json> buildReport(const InspectionPlan &plan, const std::vector<inspection::MeasurementRecord> &records,
                                     const std::optional<SortieLog> &log, const ReportOptions &options = {});

// The HTML page for a report (buildReport's JSON) and its plan's structure.
std::string renderHtml(const nlohmann::json &report, const InspectionPlan &plan);

// Reads the records (`records_path`, JSON lines) and the sortie log (`sortie_log_path`, optional:
// empty or missing file = none), builds the report and writes <out_dir>/sortie_report.json and
// .html (each through a temporary file and a rename). Returns the two paths.
struct ReportFiles {
  std::string json, html;
  nlohmann::json report;
};
Expected<ReportFiles> writeReportFiles(const InspectionPlan &plan, const std::string &records_path,
                                       const std::string &sortie_log_path, const std::string &out_dir,
                                       const ReportOptions &options = {});
Expected<SortieLog> loadSortieLog(const std::string &path);
Status saveSortieLog(const SortieLog &log, const std::string &path);

}  // namespace omnindt::sortie
