#pragma once
// One inspection measurement record: what an inspector reads for one cycle on one point (the
// thickness statistics of the measurement window, the force that pressed the probe, the probe's
// alignment, where the probe and the vehicle were, when, and whether the cycle succeeded).
// A failed record never carries a thickness: its thickness fields are NaN in memory and null in
// JSON. JSON keys are flat (CSV-friendly) and documented in lib/inspection/README.md.

#include <array>
#include <cstdint>
#include <limits>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "util/Expected.hpp"

namespace omnindt::inspection {

inline constexpr int kRecordSchema = 1;

struct MeasurementRecord {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

  uint64_t timestamp_us{0};      // record time, since boot (us)
  uint64_t cycle_start_us{0};    // the cycle's start command (us)
  uint64_t window_start_us{0};   // measurement window (us); 0 if MEASURE was never reached
  uint64_t window_end_us{0};
  std::string utc;             // wall-clock time of the record (ISO 8601, UTC), for the inspector
  uint32_t point_id{0};
  uint16_t cycle{0};           // cycle on this point, 1-based
  bool ok{false};
  uint8_t reason_code{0};       // ndt_mission_status REASON_* (0 when ok)
  std::string reason{"none"};  // its name (contact_lost, no_reading, ...)
  std::string source;          // rc, command, shell, sortie
  double thickness_mean_mm{kNaN}, thickness_std_mm{kNaN}, thickness_min_mm{kNaN}, thickness_max_mm{kNaN};  // mm
  uint16_t sample_count{0};     // valid samples in the window
  uint16_t no_reading_count{0};  // no-reading packets in the window
  uint8_t echo_count{0};        // minimum echo count over the window's samples
  double velocity_m_s{kNaN};       // material sound velocity of the samples (m/s)
  double force_setpoint_n{kNaN};  // F_D (N)
  double force_mean_n{kNaN}, force_std_n{kNaN};  // contact force in the window (N)
  double force_rmse_n{kNaN};      // RMS of (force - F_D) in the window (N)
  double alignment_error_deg{kNaN};  // measured force direction vs the probe axis (deg)
  std::array<double, 3> ee_position_ned_m{kNaN, kNaN, kNaN};     // probe tip, world NED (m)
  std::array<double, 4> ee_q_ned{kNaN, kNaN, kNaN, kNaN};      // probe tip orientation, NED (w x y z)
  std::array<double, 3> base_position_ned_m{kNaN, kNaN, kNaN};   // vehicle, NED (m)
  std::array<double, 4> base_q_ned{kNaN, kNaN, kNaN, kNaN};    // vehicle attitude (w x y z)
  double base_drift_max_m{kNaN};   // largest vehicle displacement from where contact started (m)
  uint16_t reseats{0};         // re-seat attempts in the cycle
  double durationS() const { return timestamp_us >= cycle_start_us ? 1e-6 * static_cast<double>(timestamp_us - cycle_start_us) : 0.0; }
};

// JSON object of a record (NaN -> null; a failed record's thickness fields are always null).
nlohmann::json toJson(const MeasurementRecord &record);
// Back from JSON (null -> NaN); refused with a message when a key is missing or has the wrong type.
Expected<MeasurementRecord> fromJson(const nlohmann::json &j);

// The current wall-clock time as ISO 8601 UTC with milliseconds ("2026-12-16T11:01:06.123Z").
std::string utcNow();

}  // namespace omnindt::inspection
