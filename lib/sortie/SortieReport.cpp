#include "sortie/SortieReport.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "inspection/ReportWriter.hpp"

namespace omnindt::sortie {

using nlohmann::json;

namespace {

constexpr double kThicknessGainMm = 0.2;  // reading above the previous by more: flagged (a suspect reading)
constexpr double kAlignmentFlagDeg = 5.0;

json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
json opt(const std::optional<double> &v) { return v && std::isfinite(*v) ? json(*v) : json(nullptr); }
double get(const json &j, const char *key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : std::nan("");
}
std::string str(const json &j, const char *key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
}

}  // namespace

json toJson(const SortieLog &log) {
  json points = json::array();
  for (const PointLog &p : log.points) {
    points.push_back({{"id", p.id}, {"status", p.status}, {"reason", p.reason}, {"tries", p.tries},
                      {"flight_s", num(p.flight_s)}, {"measure_s", num(p.measure_s)}});
  }
  return {{"schema", kReportSchema}, {"plan", log.plan}, {"start_utc", log.start_utc}, {"start_us", log.start_us},
          {"end_us", log.end_us}, {"end_reason", log.end_reason}, {"battery_start", num(log.battery_start)},
          {"battery_end", num(log.battery_end)}, {"total_s", num(log.total_s)}, {"points", points}};
}

Expected<SortieLog> sortieLogFromJson(const json &j) {
  if (!j.is_object() || !j.contains("points") || !j["points"].is_array()) {
    return Expected<SortieLog>::failure("not a sortie log (no points list)");
  }
  SortieLog log;
  log.plan = str(j, "plan");
  log.start_utc = str(j, "start_utc");
  log.start_us = j.value("start_us", uint64_t{0});
  log.end_us = j.value("end_us", uint64_t{0});
  log.end_reason = str(j, "end_reason");
  log.battery_start = get(j, "battery_start");
  log.battery_end = get(j, "battery_end");
  log.total_s = get(j, "total_s");
  for (const json &p : j["points"]) {
    if (!p.is_object()) return Expected<SortieLog>::failure("a sortie log point is not an object");
    PointLog pl;
    pl.id = str(p, "id");
    pl.status = str(p, "status");
    pl.reason = str(p, "reason");
    pl.tries = p.value("tries", 0);
    pl.flight_s = get(p, "flight_s");
    pl.measure_s = get(p, "measure_s");
    log.points.push_back(pl);
  }
  return log;
}

Expected<json> buildReport(const InspectionPlan &plan, const std::vector<inspection::MeasurementRecord> &records,
                           const std::optional<SortieLog> &log, const ReportOptions &options) {
  std::vector<const inspection::MeasurementRecord *> mine;
  for (const inspection::MeasurementRecord &r : records) {
    if (r.source != "sortie") continue;
    if (log && log->end_us > 0 && (r.cycle_start_us < log->start_us || r.cycle_start_us > log->end_us)) continue;
    mine.push_back(&r);
  }
  std::optional<Date> survey = options.survey_date;
  if (!survey && log && !log->start_utc.empty()) {
    const Expected<Date> d = parseDate(log->start_utc);
    if (d) survey = d.value();
  }
  if (!survey) {
    for (const inspection::MeasurementRecord *r : mine) {
      const Expected<Date> d = parseDate(r->utc);
      if (d) survey = d.value();
    }
  }
  if (!survey) return Expected<json>::failure("no survey date: no sortie log start, no dated record, none given");

  json points = json::array();
  int measured = 0, flagged = 0, not_reached = 0, skipped = 0;
  for (size_t i = 0; i < plan.points.size(); ++i) {
    const PlanPoint &p = plan.points[i];
    const PointLog *pl = nullptr;
    if (log) {
      for (const PointLog &x : log->points) {
        if (x.id == p.id) pl = &x;
      }
    }
    const inspection::MeasurementRecord *good = nullptr, *last_failed = nullptr;
    int attempts = 0;
    for (const inspection::MeasurementRecord *r : mine) {
      if (r->point_id != i) continue;
      ++attempts;
      if (r->ok) good = r;
      else last_failed = r;
    }
    json flags = json::array();
    json j = {{"id", p.id},
              {"index", i},
              {"surface", p.surface},
              {"position_ned_m", {p.position.x(), p.position.y(), p.position.z()}},
              {"normal_ned", {p.normal.x(), p.normal.y(), p.normal.z()}},
              {"nominal_mm", p.nominal_mm},
              {"t_required_mm", p.t_required_mm},
              {"force_setpoint_n", p.force_n},
              {"attempts", attempts}};
    json previous = json::array();
    for (const Reading &r : p.readings) previous.push_back({{"date", toString(r.date)}, {"thickness_mm", r.thickness_mm}});
    j["previous_readings"] = previous;
    std::string status = good ? "measured" : (attempts > 0 ? "skipped" : "not_reached");
    std::string reason = good ? "" : (last_failed ? last_failed->reason : "");
    if (pl && !good) {
      if (pl->status == "not_reached" || pl->status == "skipped") status = pl->status;
      if (!pl->reason.empty()) reason = pl->reason;
    }
    j["status"] = status;
    j["reason"] = reason;
    j["flight_s"] = pl ? num(pl->flight_s) : json(nullptr);
    j["measure_s"] = pl ? num(pl->measure_s) : json(nullptr);
    j["time_s"] = pl ? num(pl->flight_s + pl->measure_s) : json(nullptr);
    if (good) {
      const inspection::MeasurementRecord &r = *good;
      ++measured;
      j["reading"] = {{"mean_mm", num(r.thickness_mean_mm)}, {"std_mm", num(r.thickness_std_mm)},
                      {"min_mm", num(r.thickness_min_mm)},   {"max_mm", num(r.thickness_max_mm)},
                      {"n", r.sample_count},               {"no_reading_count", r.no_reading_count},
                      {"echo_count", r.echo_count},        {"velocity_m_s", num(r.velocity_m_s)}};
      j["force"] = {{"setpoint_n", num(r.force_setpoint_n)}, {"mean_n", num(r.force_mean_n)}, {"std_n", num(r.force_std_n)},
                    {"rmse_n", num(r.force_rmse_n)}};
      j["alignment_error_deg"] = num(r.alignment_error_deg);
      j["cycle_s"] = r.durationS();
      j["utc"] = r.utc;
      j["t_actual_mm"] = num(r.thickness_mean_mm);
      std::vector<Reading> history = p.readings;
      if (plan.installed) history.push_back({*plan.installed, p.nominal_mm});
      const Expected<Assessment> a =
          assess(r.thickness_mean_mm, *survey, p.t_required_mm, history, plan.report.max_interval_years);
      if (!a) return Expected<json>::failure("point " + p.id + ": " + a.error());
      const Assessment &as = a.value();
      j["long_term_rate_mm_y"] = opt(as.long_term_rate_mm_year);
      j["short_term_rate_mm_y"] = opt(as.short_term_rate_mm_year);
      j["governing_rate_mm_y"] = opt(as.governing_rate_mm_year);
      j["remaining_life_y"] = opt(as.remaining_life_years);
      j["remaining_life_unbounded"] = as.unbounded_life;
      j["next_inspection"] = toString(as.next_inspection);
      if (as.below_required) flags.push_back("below_t_required");
      if (as.remaining_life_years && *as.remaining_life_years < plan.report.flag_remaining_life_years && !as.below_required) {
        flags.push_back("remaining_life_short");
      }
      if (!p.readings.empty()) {
        const Reading latest = *std::max_element(p.readings.begin(), p.readings.end(),
                                                 [](const Reading &x, const Reading &y) { return x.date < y.date; });
        if (r.thickness_mean_mm > latest.thickness_mm + kThicknessGainMm) flags.push_back("thickness_gain");
      }
      if (std::isfinite(r.alignment_error_deg) && r.alignment_error_deg > kAlignmentFlagDeg) flags.push_back("misaligned");
    } else {
      for (const char *k : {"reading", "force", "alignment_error_deg", "t_actual_mm", "long_term_rate_mm_y",
                            "short_term_rate_mm_y", "governing_rate_mm_y", "remaining_life_y", "next_inspection"}) {
        j[k] = nullptr;
      }
      j["remaining_life_unbounded"] = false;
      flags.push_back(status == "not_reached" ? "not_reached" : "no_reading");
      if (status == "not_reached") ++not_reached;
      else ++skipped;
    }
    if (!flags.empty() && good) ++flagged;
    j["flags"] = flags;
    points.push_back(j);
  }
  json report = {{"schema", kReportSchema},
                 {"plan", plan.name},
                 {"plan_file", plan.source},
                 {"survey_date", toString(*survey)},
                 {"max_interval_years", plan.report.max_interval_years},
                 {"flag_remaining_life_years", plan.report.flag_remaining_life_years},
                 {"summary",
                  {{"points", plan.points.size()},
                   {"measured", measured},
                   {"flagged", flagged},
                   {"skipped", skipped},
                   {"not_reached", not_reached}}},
                 {"points", points}};
  if (log) report["sortie"] = toJson(*log);
  return report;
}

// ---- HTML

namespace {

std::string escape(const std::string &s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string fixed(double v, int digits) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}
std::string cell(const json &j, const char *key, int digits) {
  return fixed(get(j, key), digits);
}

// Colour class of a point: below t_required or no reading (red / grey), short life (amber), ok.
std::string condition(const json &p, double flag_life) {
  const std::string status = str(p, "status");
  if (status != "measured") return "none";
  const double rl = get(p, "remaining_life_y");
  bool below = false;
  for (const json &f : p["flags"]) below = below || f == "below_t_required";
  if (below) return "bad";
  if (std::isfinite(rl) && rl < flag_life) return "poor";
  if (std::isfinite(rl) && rl < 2.0 * flag_life) return "fair";
  return "good";
}

// One elevation per surface: a wall seen from its front (along, up), a cylinder unrolled.
std::string elevation(const Surface &s, const json &points, double flag_life) {
  constexpr double kScale = 80.0;  // px per metre
  constexpr double kPad = 30.0;
  double width = 0, height = 0, left = 0, top = 0;
  if (s.kind == Surface::Kind::kWall) {
    width = s.wall.width_m;
    height = s.wall.height_m;
    left = -0.5 * width;
    top = -s.wall.center.z() + 0.5 * height;  // up coordinate of the top edge
  } else {
    width = 2.0 * M_PI * s.cylinder.radius_m;
    height = s.cylinder.bottom_m - s.cylinder.top_m;
    left = 0;
    top = -s.cylinder.top_m;
  }
  const double w = width * kScale + 2 * kPad, h = height * kScale + 2 * kPad;
  std::ostringstream o;
  o << "<figure><svg class=\"elevation\" data-surface=\"" << escape(s.id) << "\" viewBox=\"0 0 " << fixed(w, 0) << ' '
    << fixed(h, 0) << "\" width=\"" << fixed(w, 0) << "\" height=\"" << fixed(h, 0) << "\" role=\"img\">"
    << "<rect class=\"face\" x=\"" << kPad << "\" y=\"" << kPad << "\" width=\"" << fixed(width * kScale, 1)
    << "\" height=\"" << fixed(height * kScale, 1) << "\"/>";
  for (const json &p : points) {
    if (str(p, "surface") != s.id) continue;
    const json &pos = p["position_ned_m"];
    const Eigen::Vector3d x(pos[0].get<double>(), pos[1].get<double>(), pos[2].get<double>());
    double u = 0;
    if (s.kind == Surface::Kind::kWall) {
      u = (x - s.wall.center).dot(s.wall.along());
    } else {
      double angle = std::atan2(x.y() - s.cylinder.axis.y(), x.x() - s.cylinder.axis.x());
      if (angle < 0) angle += 2.0 * M_PI;
      u = angle * s.cylinder.radius_m;
    }
    const double px = kPad + (u - left) * kScale, py = kPad + (top - (-x.z())) * kScale;
    const std::string id = escape(str(p, "id"));
    o << "<g class=\"point " << condition(p, flag_life) << "\" data-point=\"" << id << "\"><circle cx=\"" << fixed(px, 1)
      << "\" cy=\"" << fixed(py, 1) << "\" r=\"9\"><title>" << id << ": " << escape(str(p, "status"));
    const double t = get(p, "t_actual_mm");
    if (std::isfinite(t)) o << ", " << fixed(t, 2) << " mm";
    o << "</title></circle><text x=\"" << fixed(px + 12, 1) << "\" y=\"" << fixed(py + 4, 1) << "\">" << id << "</text></g>";
  }
  o << "</svg><figcaption>" << escape(s.id) << (s.kind == Surface::Kind::kWall ? " (wall, front view)" : " (cylinder, unrolled)")
    << "</figcaption></figure>";
  return o.str();
}

constexpr const char *kStyle = R"(
body{font-family:sans-serif;margin:1.5em;color:#222}
h1{font-size:1.4em} table{border-collapse:collapse;font-size:0.85em}
th,td{border:1px solid #bbb;padding:3px 6px;text-align:right} td.t{text-align:left}
th{background:#eee;cursor:pointer;user-select:none} th.sorted-asc::after{content:" \25B2"} th.sorted-desc::after{content:" \25BC"}
figure{display:inline-block;margin:0 1em 1em 0} .face{fill:#e8e8e8;stroke:#555}
.point circle{stroke:#222;stroke-width:1} .point text{font-size:11px}
.good circle{fill:#3a3} .fair circle{fill:#cc3} .poor circle{fill:#e80} .bad circle{fill:#d22} .none circle{fill:#999}
.flag{display:inline-block;background:#fdd;border:1px solid #d99;border-radius:3px;padding:0 4px;margin:1px;text-align:left}
.legend span{display:inline-block;width:0.9em;height:0.9em;border:1px solid #222;margin:0 0.3em 0 1em}
)";

// Click a header to sort by it (numbers numerically, blanks last); sorted by remaining life at load.
constexpr const char *kScript = R"(
(function(){
  var table=document.getElementById('points');
  function key(td){var v=td.getAttribute('data-sort');if(v===null)v=td.textContent;var n=parseFloat(v);return isNaN(n)?v:n;}
  function sortBy(col,dir){
    var body=table.tBodies[0],rows=Array.prototype.slice.call(body.rows);
    rows.sort(function(a,b){var x=key(a.cells[col]),y=key(b.cells[col]);
      var xe=(x===''),ye=(y==='');if(xe||ye)return xe===ye?0:(xe?1:-1);
      if(typeof x===typeof y)return (x<y?-1:x>y?1:0)*dir;return (typeof x==='number'?-1:1)*dir;});
    rows.forEach(function(r){body.appendChild(r);});
    var ths=table.tHead.rows[0].cells;
    for(var i=0;i<ths.length;i++){ths[i].className='';}
    ths[col].className=dir>0?'sorted-asc':'sorted-desc';
    table.setAttribute('data-sorted-by',ths[col].getAttribute('data-key')+(dir>0?' asc':' desc'));
  }
  var ths=table.tHead.rows[0].cells;
  for(var i=0;i<ths.length;i++){(function(i){ths[i].addEventListener('click',function(){
    sortBy(i,ths[i].className==='sorted-asc'?-1:1);});})(i);}
  for(var i=0;i<ths.length;i++){if(ths[i].getAttribute('data-key')==='remaining_life'){sortBy(i,1);}}
})();
)";

}  // namespace

std::string renderHtml(const json &report, const InspectionPlan &plan) {
  const double flag_life = get(report, "flag_remaining_life_years");
  const json &points = report["points"];
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>Inspection report: "
    << escape(str(report, "plan")) << "</title><style>" << kStyle << "</style></head><body>\n";
  o << "<h1>Inspection report: " << escape(str(report, "plan")) << "</h1>\n";
  const json &sum = report["summary"];
  o << "<p id=\"summary\">Survey " << escape(str(report, "survey_date")) << ". " << sum["points"].get<int>() << " points: "
    << sum["measured"].get<int>() << " measured, " << sum["flagged"].get<int>() << " flagged, "
    << sum["skipped"].get<int>() << " skipped, " << sum["not_reached"].get<int>() << " not reached.";
  if (report.contains("sortie")) {
    const json &s = report["sortie"];
    o << " Sortie: " << escape(str(s, "end_reason")) << ", " << fixed(get(s, "total_s"), 0) << " s";
    const double b0 = get(s, "battery_start"), b1 = get(s, "battery_end");
    if (std::isfinite(b0) && std::isfinite(b1)) o << ", battery " << fixed(100 * b0, 0) << " % to " << fixed(100 * b1, 0) << " %";
    o << '.';
  }
  o << " Rates per API 570 (long-term from the first reading, short-term from the latest); next inspection at most half "
       "the remaining life and at most " << fixed(get(report, "max_interval_years"), 0) << " years.</p>\n";
  o << "<p class=\"legend\">Remaining life:<span style=\"background:#3a3\"></span>&ge; " << fixed(2 * flag_life, 0)
    << " y<span style=\"background:#cc3\"></span>&lt; " << fixed(2 * flag_life, 0) << " y<span style=\"background:#e80\"></span>&lt; "
    << fixed(flag_life, 0) << " y<span style=\"background:#d22\"></span>below t_required<span style=\"background:#999\"></span>no reading</p>\n";
  o << "<div id=\"structure\">";
  for (const Surface &s : plan.structure) o << elevation(s, points, flag_life);
  o << "</div>\n";

  struct Column {
    const char *key, *title;
  };
  static const Column kColumns[] = {
      {"id", "Point"},         {"surface", "Surface"},       {"status", "Status"},
      {"t_actual", "t actual [mm]"}, {"t_required", "t required [mm]"}, {"nominal", "Nominal [mm]"},
      {"lt", "LT rate [mm/y]"}, {"st", "ST rate [mm/y]"},    {"remaining_life", "Remaining life [y]"},
      {"next", "Next inspection"}, {"n", "n"},               {"std", "Std [mm]"},
      {"echoes", "Echoes"},    {"force", "Force [N]"},      {"rmse", "Force RMSE [N]"},
      {"align", "Alignment [deg]"}, {"tries", "Tries"},     {"time", "Time [s]"},
      {"flags", "Flags"}};
  o << "<table id=\"points\"><thead><tr>";
  for (const Column &c : kColumns) o << "<th data-key=\"" << c.key << "\">" << c.title << "</th>";
  o << "</tr></thead><tbody>\n";
  for (const json &p : points) {
    const std::string id = escape(str(p, "id"));
    o << "<tr data-point=\"" << id << "\" class=\"" << condition(p, flag_life) << "\">";
    o << "<td class=\"t\">" << id << "</td><td class=\"t\">" << escape(str(p, "surface")) << "</td><td class=\"t\">"
      << escape(str(p, "status"));
    if (!str(p, "reason").empty()) o << " (" << escape(str(p, "reason")) << ")";
    o << "</td>";
    o << "<td>" << cell(p, "t_actual_mm", 3) << "</td><td>" << cell(p, "t_required_mm", 2) << "</td><td>"
      << cell(p, "nominal_mm", 2) << "</td><td>" << cell(p, "long_term_rate_mm_y", 4) << "</td><td>"
      << cell(p, "short_term_rate_mm_y", 4) << "</td>";
    const double rl = get(p, "remaining_life_y");
    const bool unbounded = p.value("remaining_life_unbounded", false);
    // Sort key: unbounded life sorts after every finite one, no reading last (blank).
    o << "<td data-sort=\"" << (std::isfinite(rl) ? fixed(rl, 6) : (unbounded ? "1e9" : "")) << "\">"
      << (std::isfinite(rl) ? fixed(rl, 2) : (unbounded ? "no loss" : "")) << "</td>";
    o << "<td class=\"t\">" << escape(p["next_inspection"].is_string() ? p["next_inspection"].get<std::string>() : "") << "</td>";
    const json &rd = p["reading"];
    const json &f = p["force"];
    o << "<td>" << (rd.is_object() ? std::to_string(rd.value("n", 0)) : "") << "</td><td>"
      << (rd.is_object() ? cell(rd, "std_mm", 3) : "") << "</td><td>"
      << (rd.is_object() ? std::to_string(rd.value("echo_count", 0)) : "") << "</td><td>"
      << (f.is_object() ? cell(f, "mean_n", 2) : "") << "</td><td>" << (f.is_object() ? cell(f, "rmse_n", 3) : "")
      << "</td><td>" << cell(p, "alignment_error_deg", 1) << "</td><td>" << p.value("attempts", 0) << "</td><td>"
      << cell(p, "time_s", 0) << "</td><td class=\"t\">";
    for (const json &fl : p["flags"]) o << "<span class=\"flag\">" << escape(fl.get<std::string>()) << "</span>";
    o << "</td></tr>\n";
  }
  o << "</tbody></table>\n<script>" << kScript << "</script>\n</body></html>\n";
  return o.str();
}

namespace {
Status writeAtomically(const std::string &path, const std::string &text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << text;
    out.flush();
    if (!out) return Status::failure(tmp + ": cannot be written");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) return Status::failure(path + ": " + ec.message());
  return Status::success();
}
}  // namespace

Expected<SortieLog> loadSortieLog(const std::string &path) {
  std::ifstream in(path);
  if (!in) return Expected<SortieLog>::failure(path + ": cannot be read");
  const json j = json::parse(in, nullptr, false);
  if (j.is_discarded()) return Expected<SortieLog>::failure(path + ": not JSON");
  Expected<SortieLog> log = sortieLogFromJson(j);
  if (!log) return Expected<SortieLog>::failure(path + ": " + log.error());
  return log;
}

Status saveSortieLog(const SortieLog &log, const std::string &path) {
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path(), ec);
  return writeAtomically(path, toJson(log).dump(2) + "\n");
}

Expected<ReportFiles> writeReportFiles(const InspectionPlan &plan, const std::string &records_path,
                                       const std::string &sortie_log_path, const std::string &out_dir,
                                       const ReportOptions &options) {
  Expected<inspection::ReportContents> read = inspection::readReport(records_path);
  if (!read) return Expected<ReportFiles>::failure(read.error());
  const inspection::ReportContents &contents = read.value();
  std::optional<SortieLog> log;
  if (!sortie_log_path.empty()) {
    Expected<SortieLog> l = loadSortieLog(sortie_log_path);
    if (!l) return Expected<ReportFiles>::failure(l.error());
    log = std::move(l).value();
  }
  Expected<json> report = buildReport(plan, contents.records, log, options);
  if (!report) return Expected<ReportFiles>::failure(report.error());
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  ReportFiles files;
  files.json = (std::filesystem::path(out_dir) / "sortie_report.json").string();
  files.html = (std::filesystem::path(out_dir) / "sortie_report.html").string();
  if (Status s = writeAtomically(files.json, report.value().dump(2) + "\n"); !s) return Expected<ReportFiles>::failure(s.error());
  if (Status s = writeAtomically(files.html, renderHtml(report.value(), plan)); !s) return Expected<ReportFiles>::failure(s.error());
  files.report = std::move(report).value();
  return files;
}

}  // namespace omnindt::sortie
