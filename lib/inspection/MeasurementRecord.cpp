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

// Reads key `k` into `out`; null -> NaN. Returns false (with error) on a missing key or a type mismatch.
bool readNumber(const json &j, const char *k, double &out, std::string &error) {
  const auto it = j.find(k);
  if (it == j.end()) {
    error = std::string("missing key '") + k + "'";
    return false;
  }
  if (it->is_null()) {
    out = MeasurementRecord::kNaN;
    return true;
  }
  if (!it->is_number()) {
    error = std::string("key '") + k + "' is not a number";
    return false;
  }
  out = it->get<double>();
  return true;
}

template <typename T>
bool readUnsigned(const json &j, const char *k, T &out, std::string &error) {
  const auto it = j.find(k);
  if (it == j.end() || !it->is_number_integer() || (!it->is_number_unsigned() && it->get<int64_t>() < 0)) {
    error = std::string("key '") + k + "' missing or not an unsigned integer";
    return false;
  }
  const uint64_t v = it->get<uint64_t>();
  if (v > std::numeric_limits<T>::max()) {
    error = std::string("key '") + k + "' out of range";
    return false;
  }
  out = static_cast<T>(v);
  return true;
}

template <size_t N>
bool readArray(const json &j, const char *k, std::array<double, N> &out, std::string &error) {
  const auto it = j.find(k);
  if (it == j.end() || !it->is_array() || it->size() != N) {
    error = std::string("key '") + k + "' missing or not an array of " + std::to_string(N);
    return false;
  }
  for (size_t i = 0; i < N; ++i) {
    const json &v = (*it)[i];
    if (v.is_null()) {
      out[i] = MeasurementRecord::kNaN;
    } else if (v.is_number()) {
      out[i] = v.get<double>();
    } else {
      error = std::string("key '") + k + "' has a non-number element";
      return false;
    }
  }
  return true;
}

bool readString(const json &j, const char *k, std::string &out, std::string &error) {
  const auto it = j.find(k);
  if (it == j.end() || !it->is_string()) {
    error = std::string("key '") + k + "' missing or not a string";
    return false;
  }
  out = it->get<std::string>();
  return true;
}

}  // namespace

json toJson(const MeasurementRecord &r) {
  const auto thickness = [&](double v) { return r.ok ? number(v) : json(nullptr); };
  json j;
  j["schema"] = static_cast<unsigned>(kRecordSchema);
  j["utc"] = r.utc;
  j["timestamp_us"] = r.timestampUs;
  j["cycle_start_us"] = r.cycleStartUs;
  j["window_start_us"] = r.windowStartUs;
  j["window_end_us"] = r.windowEndUs;
  j["duration_s"] = r.durationS();
  j["point_id"] = r.pointId;
  j["cycle"] = r.cycle;
  j["status"] = r.ok ? "ok" : "failed";
  j["reason"] = r.reason;
  j["reason_code"] = r.reasonCode;
  j["source"] = r.source;
  j["thickness_mean_mm"] = thickness(r.thicknessMean);
  j["thickness_std_mm"] = thickness(r.thicknessStd);
  j["thickness_min_mm"] = thickness(r.thicknessMin);
  j["thickness_max_mm"] = thickness(r.thicknessMax);
  j["sample_count"] = r.sampleCount;
  j["no_reading_count"] = r.noReadingCount;
  j["echo_count"] = r.echoCount;
  j["velocity_m_s"] = number(r.velocity);
  j["force_setpoint_n"] = number(r.forceSetpoint);
  j["force_mean_n"] = number(r.forceMean);
  j["force_std_n"] = number(r.forceStd);
  j["force_rmse_n"] = number(r.forceRmse);
  j["alignment_error_deg"] = number(r.alignmentErrorDeg);
  j["ee_position_ned_m"] = array(r.eePosition);
  j["ee_q_ned"] = array(r.eeQ);
  j["base_position_ned_m"] = array(r.basePosition);
  j["base_q_ned"] = array(r.baseQ);
  j["base_drift_max_m"] = number(r.baseDriftMax);
  j["reseats"] = r.reseats;
  return j;
}

bool fromJson(const json &j, MeasurementRecord &r, std::string &error) {
  if (!j.is_object()) {
    error = "not a JSON object";
    return false;
  }
  int schema = 0;
  if (!readUnsigned(j, "schema", schema, error)) return false;
  if (schema != kRecordSchema) {
    error = "unsupported schema " + std::to_string(schema);
    return false;
  }
  std::string status;
  double ignored = 0.0;
  const bool read = readString(j, "utc", r.utc, error) && readUnsigned(j, "timestamp_us", r.timestampUs, error) &&
                    readUnsigned(j, "cycle_start_us", r.cycleStartUs, error) &&
                    readUnsigned(j, "window_start_us", r.windowStartUs, error) &&
                    readUnsigned(j, "window_end_us", r.windowEndUs, error) &&
                    readNumber(j, "duration_s", ignored, error) && readUnsigned(j, "point_id", r.pointId, error) &&
                    readUnsigned(j, "cycle", r.cycle, error) && readString(j, "status", status, error) &&
                    readString(j, "reason", r.reason, error) && readUnsigned(j, "reason_code", r.reasonCode, error) &&
                    readString(j, "source", r.source, error) &&
                    readNumber(j, "thickness_mean_mm", r.thicknessMean, error) &&
                    readNumber(j, "thickness_std_mm", r.thicknessStd, error) &&
                    readNumber(j, "thickness_min_mm", r.thicknessMin, error) &&
                    readNumber(j, "thickness_max_mm", r.thicknessMax, error) &&
                    readUnsigned(j, "sample_count", r.sampleCount, error) &&
                    readUnsigned(j, "no_reading_count", r.noReadingCount, error) &&
                    readUnsigned(j, "echo_count", r.echoCount, error) &&
                    readNumber(j, "velocity_m_s", r.velocity, error) &&
                    readNumber(j, "force_setpoint_n", r.forceSetpoint, error) &&
                    readNumber(j, "force_mean_n", r.forceMean, error) &&
                    readNumber(j, "force_std_n", r.forceStd, error) &&
                    readNumber(j, "force_rmse_n", r.forceRmse, error) &&
                    readNumber(j, "alignment_error_deg", r.alignmentErrorDeg, error) &&
                    readArray(j, "ee_position_ned_m", r.eePosition, error) && readArray(j, "ee_q_ned", r.eeQ, error) &&
                    readArray(j, "base_position_ned_m", r.basePosition, error) &&
                    readArray(j, "base_q_ned", r.baseQ, error) &&
                    readNumber(j, "base_drift_max_m", r.baseDriftMax, error) &&
                    readUnsigned(j, "reseats", r.reseats, error);
  if (!read) return false;
  if (status != "ok" && status != "failed") {
    error = "status '" + status + "' is neither ok nor failed";
    return false;
  }
  r.ok = status == "ok";
  if (!r.ok && std::isfinite(r.thicknessMean)) {
    error = "a failed record carries a thickness";
    return false;
  }
  return true;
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
