#pragma once
// The sortie: an inspection plan flown without a pilot, as a pure state machine (no bus; the
// NDT mission module runs it and wires it to the topics). One step() per mission period with a
// plain input; it returns the offboard setpoint, requests to the vehicle (arm, takeoff, offboard,
// hold, land), requests to the NDT cycle (start on a point with its force, abort), the status
// and, when it ends, the final SortieLog (lib/sortie/SortieReport).
//
//   IDLE -start-> TAKEOFF (arm, commander takeoff, then offboard on a streamed hold setpoint)
//     -> for each point: TRANSIT (standoff -> entry -> around the structure -> entry -> standoff)
//        -> SETTLE (still at the standoff pose) -> MEASURE (one NDT cycle, until it is idle again
//        with the arm home: the vehicle never moves while the probe may touch; a failure retries
//        from a standoff offset along the surface by reseat_offset, skipped after max_tries)
//     -> the points deferred in wind, once more (see below)
//     -> RETURN (to above home) -> LAND -> DONE
//
// Wind (when lull_wind_m_s > 0 and an estimate is given), as a crew does it: a try that fails
// while the estimate is at or above lull_wind_m_s is not retried into the same gust at once.
// Before the retry of a point that failed in wind the vehicle waits at the standoff pose for a
// lull (the estimate below lull_wind_m_s), at most lull_wait_s and never beyond the time budget or
// the battery reserve; then it tries anyway. With defer_max > 0 the point first goes to the end of
// the list (at most defer_max times), keeps its tries, and is retried at its next re-seat offset
// after the other points, when the gust may have passed.
//
// Standoff pose: facing the point's normal (the probe axis along −normal), the probe tip at the
// arm's home `standoff` in front of the point. Entry pose: the standoff pose backed off along the
// normal to the plan's clearance; between entries the path keeps the clearance (PathPlanner).
// start() plans every leg before take-off and refuses a plan it cannot fly.
//
// Ending early: the battery reserve would be crossed (remaining − rate × time to get home and
// land < reserve, with the rate measured in flight; checked before each point and all along),
// the time budget, the wind (when an estimate is given: above the plan's max_wind for
// wind_sustain_s, so that one gust does not end it; a wind already above it refuses the start), a shell abort: an NDT cycle under way is
// aborted first, then RETURN. The pilot wins at any time: once the vehicle is in offboard, any
// other mode the sortie did not ask for (the pilot's mode switch, a failsafe) ends the sortie at
// once (PILOT_CONTROL): the setpoint stops, an NDT cycle under way is aborted (the arm retracts)
// and the vehicle is the pilot's (or the failsafe's). A pilot abort of a cycle (NDT switch) ends
// the sortie too and asks the commander to hold.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sortie/InspectionPlan.hpp"
#include "sortie/PathPlanner.hpp"
#include "sortie/Route.hpp"
#include "sortie/SortieReport.hpp"
#include "util/Expected.hpp"

namespace omnindt::sortie {

// Values mirror msg/NdtMissionStatus.msg SORTIE_* (the module static_asserts them).
enum class SortiePhase : uint8_t { Idle = 0, Takeoff, Transit, Settle, Measure, Return, Land, Done, PilotControl };
const char *toString(SortiePhase phase);  // "idle", "takeoff", ...

enum class NavMode : uint8_t { Other = 0, Position, Hold, Offboard, Takeoff, Land, Descend };

struct SortieConfig {
  // The probe tip at the arm's home in the body frame (FRD) and the probe axis's heading in the
  // body (0: body x).
  Eigen::Vector3d tip_home_body_m{0.6, 0.0, 0.0};
  double probe_yaw_rad{0.0};
  RouteLimits route{};              // speed is the plan's cruise speed
  double approach_speed_m_s{0.3};   // entry -> standoff and re-seat moves [m/s]
  double entry_margin_m{0.05};      // entry poses this far beyond the clearance [m]
  double settle_position_m{0.03};   // within this of the standoff pose ... [m]
  double settle_speed_m_s{0.05};    // ... slower than this ... [m/s]
  double settle_time_s{3.0};        // ... for this long: start the cycle [s]
  double settle_timeout_s{15.0};    // not settled: start anyway (the NDT cycle checks hovering) [s]
  double request_retry_s{1.0};      // a vehicle request not in effect is repeated after this [s]
  int request_tries{5};             // then the sortie ends (e.g. arming refused)
  double start_timeout_s{1.0};      // NDT start neither active nor refused after this: a failed try [s]
  double measure_estimate_s{45.0};  // one NDT cycle, until one was measured [s]
  double land_speed_m_s{0.5};       // for the time to land [m/s]
  double rate_after_s{20.0};        // the battery rate counts after this long in flight [s]
  double wind_sustain_s{10.0};      // the wind above the plan's max_wind this long ends the sortie (one gust does not) [s]
  double lull_wind_m_s{0.0};        // a wind estimate below this is a lull; a try failed at or above it is deferred (0: off) [m/s]
  int defer_max{0};                 // times a point may be deferred to the end of the list (0: retry in place)
  double lull_wait_s{0.0};          // before retrying a point that failed in wind, wait this long at most for a lull [s]
};
// Success, or what is wrong.
Status validate(const SortieConfig &config);

struct SortieInput {
  uint64_t now_us{0};
  bool armed{false}, landed{true};
  NavMode nav{NavMode::Other};
  bool pose_valid{false};
  Eigen::Vector3d position{Eigen::Vector3d::Zero()};  // NED [m]
  Eigen::Vector3d velocity{Eigen::Vector3d::Zero()};  // NED [m/s]
  double yaw_rad{0.0};
  double battery{NAN};      // remaining [0, 1]; NaN unknown (not checked)
  int battery_warning{0};   // BATTERY_WARNING_*: LOW (1) or above returns
  double wind_m_s{NAN};     // horizontal wind speed estimate; NaN unknown (not checked)
  bool ndt_active{false};   // an NDT cycle is running
  struct CycleEnd {
    bool ok{false};
    std::string reason;  // ndt::toString(Reason) of a failed cycle
  };
  std::optional<CycleEnd> cycle_ended;       // a cycle's record came out this step
  std::optional<std::string> start_refused;  // the NDT start was refused this step (why)
};

struct VehicleRequest {
  enum class Kind : uint8_t { Arm, Takeoff, Offboard, Hold, Land } kind{Kind::Arm};
  double altitude_m{NAN};  // takeoff, above home
};
struct NdtRequest {
  enum class Kind : uint8_t { Start, Abort } kind{Kind::Start};
  uint32_t point{0};  // plan index
  double force_n{0.0};  // F_D of the point
};
struct SortieLogLine {
  bool warning{false};
  std::string text;
};

struct SortieOutput {
  bool setpoint_valid{false};  // publish `setpoint` as the offboard setpoint
  RouteSetpoint setpoint{};
  std::vector<VehicleRequest> vehicle;
  std::optional<NdtRequest> ndt;
  bool status_changed{false};
  std::vector<SortieLogLine> log;
  bool finished{false};  // ended this step: log() is final
};

// The pose from which point `p` is measured (see the header comment), offset along the surface
// by `along` [m].
Waypoint standoffPose(const PlanPoint &p, const SortieConfig &config, double along = 0.0);
// The standoff pose backed off along the normal until the clearance (+ margin).
Waypoint entryPose(const PlanPoint &p, const Surface &surface, const Waypoint &standoff, double clearance,
                   double margin);

class Sortie {
 public:
  // Plans every leg (home -> each point -> home) and starts: refused (nothing changes) if a
  // sortie runs, the vehicle is not on the ground with a valid pose, the config is invalid, the
  // plan has no point, a standoff or entry pose is within the clearance of another surface or
  // unreachable, the battery is already at the reserve or the wind estimate above max_wind.
  Status start(const InspectionPlan &plan, const SortieConfig &config, const SortieInput &in, std::string start_utc);
  SortieOutput step(const SortieInput &in);
  // A shell abort: the cycle under way is aborted, then home and land ("aborted").
  void abort();

  bool active() const { return phase_ != SortiePhase::Idle && phase_ != SortiePhase::Done && phase_ != SortiePhase::PilotControl; }
  SortiePhase phase() const { return phase_; }
  size_t pointIndex() const { return order_.empty() ? 0 : order_[std::min(cursor_, order_.size() - 1)]; }
  // Points finished (measured or skipped for good), counted once however often deferred.
  size_t pointsDone() const { return cursor_ - std::min(cursor_, deferrals_); }
  size_t pointCount() const { return plan_.points.size(); }
  int tries() const { return tries_; }
  const SortieLog &log() const { return log_; }
  const InspectionPlan &plan() const { return plan_; }
  const Route &route() const { return route_; }
  double batteryRate() const { return battery_rate_; }  // fraction per second (NaN unknown)

 private:
  enum class Sub : uint8_t { None, Arming, TakeoffRequested, Climbing, OffboardRequested, StartRequested, ArmHome,
                             LandRequested, Landed };
  void enter(SortiePhase phase, SortieOutput &out, const std::string &why = "");
  void info(SortieOutput &out, std::string text, bool warning = false);
  bool request(const SortieInput &in, SortieOutput &out, VehicleRequest::Kind kind, double altitude = NAN);
  void goToPoint(const SortieInput &in, SortieOutput &out);
  void startReturn(const SortieInput &in, SortieOutput &out, const std::string &reason);
  void finish(const SortieInput &in, SortieOutput &out, const std::string &reason);
  void cycleFailed(const SortieInput &in, SortieOutput &out, const std::string &reason);
  void setSub(Sub sub, const SortieInput &in);
  // At the standoff pose of a point whose last try failed in wind: true while waiting for a lull.
  bool waitForLull(const SortieInput &in, SortieOutput &out);
  // Why the sortie must go home now, if it must, given `extra_s` more seconds of work and then
  // `return_s` to get home and land.
  bool windy(const SortieInput &in) const {
    return config_.lull_wind_m_s > 0.0 && std::isfinite(in.wind_m_s) && in.wind_m_s >= config_.lull_wind_m_s;
  }
  std::optional<std::string> earlyReturnReason(const SortieInput &in, double extra_s, double return_s) const;
  double cycleEstimate() const;  // one NDT cycle [s]
  double routeEnd() const { return route_start_ + route_.duration(); }
  Expected<std::vector<Waypoint>> legBetween(const Waypoint &from, const std::optional<size_t> &from_point,
                                             const Waypoint &to, const std::optional<size_t> &to_point,
                                             bool to_home) const;
  Waypoint hoverHome() const;
  Waypoint here(const SortieInput &in) const;
  double t(const SortieInput &in) const { return 1e-6 * static_cast<double>(in.now_us); }
  PointLog &pointLog() { return log_.points[pointIndex()]; }

  InspectionPlan plan_;
  SortieConfig config_;
  std::optional<PathPlanner> planner_;
  std::vector<Waypoint> standoffs_, entries_;
  std::vector<size_t> order_;
  size_t cursor_{0};
  SortiePhase phase_{SortiePhase::Idle};
  Sub sub_{Sub::None};
  Eigen::Vector3d home_{Eigen::Vector3d::Zero()};
  double home_yaw_{0.0};
  Route route_;
  double route_start_{0};
  Waypoint hold_{};           // the setpoint when not on a route
  Waypoint at_{};             // the standoff pose of the current try
  std::optional<size_t> at_point_;  // hold_ is this point's standoff pose (else home or mid-air)
  bool in_offboard_{false};   // the sortie flies the vehicle: any other mode is the pilot's
  std::vector<double> return_s_;  // from each point's standoff pose home and landed [s]
  double return_home_s_{0};
  double start_time_{0}, airborne_since_{NAN};
  double sub_start_{0}, request_time_{-1e9};
  int request_count_{0};
  double settled_since_{NAN};
  int tries_{0};
  size_t deferrals_{0};              // entries appended to order_ by a deferral
  std::vector<int> tries_by_point_;  // tries so far (a deferred point keeps them)
  std::vector<int> deferred_;        // times each point was deferred
  std::vector<bool> failed_in_wind_; // the point's last try failed in wind: wait for a lull first
  double lull_wait_since_{NAN};      // waiting at the standoff pose for a lull since [s]
  double measure_before_s_{0};       // the point's measurement time before this visit [s]
  double point_leave_{0}, cycle_first_start_{NAN};
  std::optional<SortieInput::CycleEnd> cycle_result_;  // the record is out, the cycle not yet idle
  std::string pending_return_;  // a return waits for the cycle under way to end
  bool abort_requested_{false};
  double battery_start_{NAN}, battery_rate_{NAN};
  double wind_above_since_{NAN};  // the wind estimate has been above max_wind since [s]
  double measured_cycle_s_{0};
  int measured_cycles_{0};
  double cycle_start_{0};
  SortieLog log_;
};

}  // namespace omnindt::sortie
