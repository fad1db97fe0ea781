#include "inspection/MeasurementRecord.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>

#include <nlohmann/json.hpp>

namespace omnindt::inspection {

using nlohmann::json;

namespace {

json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

template <size_t N>
json array(const std::array<double, N> &a) {
  json out = json::array();
  for (double v : a) out.push_back(number(v));
  return out;
}

// Reads the keys of one object; the first missing key or type mismatch is kept (later reads do
// nothing), so a record is read as a list of fields and checked once. null -> NaN.
class FieldReader {
 public:
  explicit FieldReader(const json &j) : j_(j) {}
  const std::string &error() const { return error_; }
  bool ok() const { return error_.empty(); }
  void fail(std::string message) {
    if (ok()) error_ = std::move(message);
  }

  void number(const char *k, double &out) {
    if (!ok()) return;
    const auto it = j_.find(k);
    if (it == j_.end()) return fail(std::string("missing key '") + k + "'");
    if (it->is_null()) {
      out = MeasurementRecord::kNaN;
      return;
    }
    if (!it->is_number()) return fail(std::string("key '") + k + "' is not a number");
    out = it->get<double>();
  }

  template <typename T>
  void unsignedInteger(const char *k, T &out) {
    if (!ok()) return;
    const auto it = j_.find(k);
    if (it == j_.end() || !it->is_number_integer() || (!it->is_number_unsigned() && it->get<int64_t>() < 0)) {
      return fail(std::string("key '") + k + "' missing or not an unsigned integer");
    }
    const uint64_t v = it->get<uint64_t>();
    if (v > std::numeric_limits<T>::max()) return fail(std::string("key '") + k + "' out of range");
    out = static_cast<T>(v);
  }

  template <size_t N>
  void array(const char *k, std::array<double, N> &out) {
    if (!ok()) return;
    const auto it = j_.find(k);
    if (it == j_.end() || !it->is_array() || it->size() != N) {
      return fail(std::string("key '") + k + "' missing or not an array of " + std::to_string(N));
    }
    for (size_t i = 0; i < N; ++i) {
      const json &v = (*it)[i];
      if (v.is_null()) {
        out[i] = MeasurementRecord::kNaN;
      } else if (v.is_number()) {
        out[i] = v.get<double>();
      } else {
        return fail(std::string("key '") + k + "' has a non-number element");
      }
    }
  }

  void string(const char *k, std::string &out) {
    if (!ok()) return;
    const auto it = j_.find(k);
    if (it == j_.end() || !it->is_string()) return fail(std::string("key '") + k + "' missing or not a string");
    out = it->get<std::string>();
  }

 private:
  const json &j_;
  std::string error_;
};

}  // namespace

json toJson(const MeasurementRecord &r) {
  const auto thickness = [&](double v) { return r.ok ? number(v) : json(nullptr); };
  json j;
  j["schema"] = static_cast<unsigned>(kRecordSchema);
  j["utc"] = r.utc;
  j["timestamp_us"] = r.timestamp_us;
  j["cycle_start_us"] = r.cycle_start_us;
  j["window_start_us"] = r.window_start_us;
  j["window_end_us"] = r.window_end_us;
  j["duration_s"] = r.durationS();
  j["point_id"] = r.point_id;
  j["cycle"] = r.cycle;
  j["status"] = r.ok ? "ok" : "failed";
  j["reason"] = r.reason;
  j["reason_code"] = r.reason_code;
  j["source"] = r.source;
  j["thickness_mean_mm"] = thickness(r.thickness_mean_mm);
  j["thickness_std_mm"] = thickness(r.thickness_std_mm);
  j["thickness_min_mm"] = thickness(r.thickness_min_mm);
  j["thickness_max_mm"] = thickness(r.thickness_max_mm);
  j["sample_count"] = r.sample_count;
  j["no_reading_count"] = r.no_reading_count;
  j["echo_count"] = r.echo_count;
  j["velocity_m_s"] = number(r.velocity_m_s);
  j["force_setpoint_n"] = number(r.force_setpoint_n);
  j["force_mean_n"] = number(r.force_mean_n);
  j["force_std_n"] = number(r.force_std_n);
  j["force_rmse_n"] = number(r.force_rmse_n);
  j["alignment_error_deg"] = number(r.alignment_error_deg);
  j["ee_position_ned_m"] = array(r.ee_position_ned_m);
  j["ee_q_ned"] = array(r.ee_q_ned);
  j["base_position_ned_m"] = array(r.base_position_ned_m);
  j["base_q_ned"] = array(r.base_q_ned);
  j["base_drift_max_m"] = number(r.base_drift_max_m);
  j["reseats"] = r.reseats;
  return j;
}

Expected<MeasurementRecord> fromJson(const json &j) {
  using Result = Expected<MeasurementRecord>;
  if (!j.is_object()) return Result::failure("not a JSON object");
  FieldReader in(j);
  int schema = 0;
  in.unsignedInteger("schema", schema);
  if (!in.ok()) return Result::failure(in.error());
  if (schema != kRecordSchema) return Result::failure("unsupported schema " + std::to_string(schema));
  MeasurementRecord r;
  std::string status;
  double ignored = 0.0;
  in.string("utc", r.utc);
  in.unsignedInteger("timestamp_us", r.timestamp_us);
  in.unsignedInteger("cycle_start_us", r.cycle_start_us);
  in.unsignedInteger("window_start_us", r.window_start_us);
  in.unsignedInteger("window_end_us", r.window_end_us);
  in.number("duration_s", ignored);
  in.unsignedInteger("point_id", r.point_id);
  in.unsignedInteger("cycle", r.cycle);
  in.string("status", status);
  in.string("reason", r.reason);
  in.unsignedInteger("reason_code", r.reason_code);
  in.string("source", r.source);
  in.number("thickness_mean_mm", r.thickness_mean_mm);
  in.number("thickness_std_mm", r.thickness_std_mm);
  in.number("thickness_min_mm", r.thickness_min_mm);
  in.number("thickness_max_mm", r.thickness_max_mm);
  in.unsignedInteger("sample_count", r.sample_count);
  in.unsignedInteger("no_reading_count", r.no_reading_count);
  in.unsignedInteger("echo_count", r.echo_count);
  in.number("velocity_m_s", r.velocity_m_s);
  in.number("force_setpoint_n", r.force_setpoint_n);
  in.number("force_mean_n", r.force_mean_n);
  in.number("force_std_n", r.force_std_n);
  in.number("force_rmse_n", r.force_rmse_n);
  in.number("alignment_error_deg", r.alignment_error_deg);
  in.array("ee_position_ned_m", r.ee_position_ned_m);
  in.array("ee_q_ned", r.ee_q_ned);
  in.array("base_position_ned_m", r.base_position_ned_m);
  in.array("base_q_ned", r.base_q_ned);
  in.number("base_drift_max_m", r.base_drift_max_m);
  in.unsignedInteger("reseats", r.reseats);
  if (!in.ok()) return Result::failure(in.error());
  if (status != "ok" && status != "failed") return Result::failure("status '" + status + "' is neither ok nor failed");
  r.ok = status == "ok";
  if (!r.ok && std::isfinite(r.thickness_mean_mm)) return Result::failure("a failed record carries a thickness");
  return r;
}

std::string utcNow() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[96];
  std::snprintf(buf, sizeof(buf), "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return buf;
}

}  // namespace omnindt::inspection
