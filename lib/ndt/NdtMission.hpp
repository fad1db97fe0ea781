#pragma once
// The NDT inspection cycle as a pure state machine (no bus): one step() per mission period with
// a plain input struct; it returns the arm setpoint, the pump command, a tare request, the status
// and, when a cycle ends in MEASURE or fails, a measurement record.
//
//   IDLE -start-> HOME -> PRIME -> TARE -> APPROACH -> CONTACT -> MEASURE -> RETRACT -> HOME -> IDLE
//
// HOME     arm to the home pose (MODE_HOME) until the tip is still for settle_time_s.
// PRIME    one pump dose of prime_duration_s in free air (skipped when prime_duration_s is 0).
// TARE     once the tip is still, a tare request; its result comes back in the F/T input
//          (tare_command_id echoes the request). Refused or timed out: retried up to tare_tries.
// APPROACH the tip pose is latched (the home pose, at rest) and the arm is sent MODE_CONTACT
//          with the small touch_force_n: the force loop advances the probe along its x axis at the
//          arm's approach speed limit, impedance holds the other five directions (the arm library
//          makes first contact in its Contact phase: see lib/arm/README.md). Contact = the arm's
//          contact flag for touch_time_s; none within approach_timeout_s or approach_distance_m: NO_CONTACT.
// CONTACT  the force command ramps from touch_force_n to F_D at force_rate_n_s; once |λ − F_D| ≤
//          force_tolerance_n for seat_time_s (pushing seats the gel) → MEASURE.
// MEASURE  gauge samples are accepted when valid, finite, with ≥ min_echoes echoes and taken at
//          a force within force_tolerance_n; it completes when the accepted samples of the last
//          `window_s` seconds are ≥ samples_required and agree within thickness_tolerance_mm. With
//          settled_band_n > 0 the window holds a settled force only: for the first settled_wait_s
//          of MEASURE a force sample farther than that from F_D drops the samples accepted so far
//          (the window starts again); then until measure_timeout_s a window completes only with
//          its force RMSE about F_D within a band that widens from settled_band_n to
//          force_tolerance_n (gusts: the force never settles that well, and the better windows
//          are taken first). Timeout:
//          a re-seat (the force ramps down by reseat_drop_n and back up, phase CONTACT) up to
//          `reseats` times, then NO_READING.
// RETRACT  MODE_RETRACT to the latched pose: the arm ramps the force down and backs off.
// ABORT    any abort reason: a failed record (no thickness), then RETRACT if the probe may touch
//          the surface (aborted in APPROACH, CONTACT or MEASURE), then HOME, then IDLE.
//
// Commands (start / next / abort) come from the RC switch (edges of a level, see RcSwitch), from
// vehicle_command and from the shell with one meaning. Parameters apply from the next cycle on.
// Bad input never moves the arm: a start is refused unless every input it needs is fresh and
// finite; during a cycle, stale or non-finite input aborts to a retract to the (finite) latched
// pose; no output is ever non-finite.
// Limits: the mission does not command the vehicle (the pilot or the commander keep it
// hovering); the measured force direction gives the alignment only for a low-friction contact.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "inspection/MeasurementRecord.hpp"
#include "ndt/MeasurementStats.hpp"
#include "util/Expected.hpp"

namespace omnindt::ndt {

// Values mirror msg/NdtMissionStatus.msg, msg/ArmSetpoint.msg and msg/FtSensorWrench.msg (the
// module static_asserts them).
enum class Phase : uint8_t { Idle = 0, Home, Prime, Tare, Approach, Contact, Measure, Retract, Abort };
enum class Reason : uint8_t {
  None = 0, ContactLost, ForceLimit, FtStale, FtSaturated, NoReading, RcLoss, VisionLoss, BaseDrift,
  LowBattery, PilotAbort, CommandAbort, ArmFault, TareFailed, PumpFailed, NotFlying, NoContact
};
enum class Source : uint8_t { None = 0, Rc, Command, Shell, Sortie };
enum class ArmMode : uint8_t { Idle = 0, Home, Approach, Contact, Retract, Hold };
enum class ArmHoldReason : uint8_t { None = 0, NotInitialised, FtInvalid, SetpointInvalid, Commanded, Other };
enum class TareState : uint8_t { Idle = 0, Collecting, Done, RefusedMoving, RefusedNoisy };
enum class Action : uint8_t { Start, Next, Abort };

const char *toString(Phase phase);    // "HOME", ...
const char *toString(Reason reason);  // "contact_lost", ... (the report's reason names)
const char *toString(Source source);  // "rc", "command", "shell", "sortie"

struct Config {
  // Inputs older than this are stale (arm status, F/T, vehicle status and pose) [s].
  double stale_timeout_s{0.2};
  // HOME: done once the tip moved slower than still_speed_m_s for settle_time_s.
  double home_timeout_s{10.0};    // [s] not settled: ARM_FAULT
  double still_speed_m_s{0.005};  // [m/s]
  double settle_time_s{0.5};      // [s]
  // PRIME
  double prime_duration_s{1.0};  // pump dose [s]; 0 skips PRIME
  double pump_timeout_s{2.0};    // beyond the dose, for the pump to report it [s]
  // TARE
  int tare_tries{3};
  double tare_timeout_s{3.0};    // per try, waiting for stillness included [s]
  // APPROACH
  double touch_force_n{0.6};         // force command of the approach [N] (above the arm's contact flag, 0.5 N)
  double touch_time_s{0.1};          // contact flag held this long: contact [s]
  double approach_timeout_s{15.0};   // [s]
  double approach_distance_m{0.25};  // tip travel along the approach axis [m]
  // CONTACT
  double force_setpoint_n{3.5};    // F_D [N]
  double force_rate_n_s{2.0};      // ramp of the force command [N/s]
  double force_tolerance_n{0.5};   // |λ − F_D| band for seating and for accepting samples [N]
  double seat_time_s{1.0};         // [s]
  double contact_timeout_s{10.0};  // force not settled after the ramp: MEASURE anyway [s]
  // MEASURE
  int samples_required{5};
  double window_s{2.0};                 // [s]
  double settled_band_n{0.0};           // |λ − F_D| beyond this restarts the window (0: off) [N]
  double settled_wait_s{5.0};           // ... during this long after MEASURE begins; then until measure_timeout_s
                                        // the window's force RMSE must be within the band widening to force_tolerance_n [s]
  double thickness_tolerance_mm{0.1};   // max − min of the window's samples [mm]
  int min_echoes{1};
  double measure_timeout_s{10.0};      // [s] then a re-seat
  int reseats{2};
  double reseat_drop_n{1.0};           // [N]
  // RETRACT (and the retract of an abort)
  double free_force_n{0.2};            // force below this: released [N]
  double position_tolerance_m{0.01};   // tip back within this of the latched pose [m]
  double retract_timeout_s{10.0};      // [s] then HOME anyway
  // Abort limits
  double force_max_n{8.0};      // λ above this (or the arm's own over-force latch): FORCE_LIMIT [N]
  double loss_force_n{0.2};     // λ below this for loss_time_s after contact: CONTACT_LOST [N]
  double loss_time_s{0.1};      // [s]
  double drift_max_m{0.05};     // vehicle displacement from where contact started [m]
  double battery_min{0.15};     // remaining fraction below this: LOW_BATTERY
  int battery_warning{1};       // battery warning at or above this level: LOW_BATTERY (0: ignore)
  double arm_hold_time_s{0.2};  // the arm holding (not for an untared F/T) this long: ARM_FAULT [s]
  // Start
  bool require_flying{true};    // start only while hovering (false: bench use on the ground)
  double hover_speed_m_s{0.3};  // vehicle speed below this counts as hovering [m/s]
  double point_radius_m{0.5};   // RC start within this of the last cycle's spot = next cycle there [m]
  // Geometry: arm base in the body (FRD) frame, and the F/T frame's axes in the tool frame.
  Eigen::Vector3d mount_translation_m{Eigen::Vector3d::Zero()};
  Eigen::Matrix3d mount_rotation{Eigen::Matrix3d::Identity()};
  Eigen::Matrix3d ft_to_tool{Eigen::Matrix3d::Identity()};
};

// Refused with what is wrong (the first problem found) when invalid.
omnindt::Status validate(const Config &config);

// ---- Input: one plain struct per step. `received_us` = arrival time of the latest message (0:
// never); freshness is judged against it, never against a producer's own clock.
struct ArmInput {
  uint64_t received_us{0};
  ArmMode mode{ArmMode::Idle};
  Eigen::Vector3d tip_position_m{Eigen::Vector3d::Zero()};             // arm base frame [m]
  Eigen::Quaterniond tip_orientation{Eigen::Quaterniond::Identity()};  // arm base frame
  double contact_force_n{0.0};                                         // λ [N], > 0 pushing
  bool contact{false};
  bool contact_lost{false};
  bool aborted{false};       // the arm's latched over-force abort
  bool hold{false};
  ArmHoldReason hold_reason{ArmHoldReason::None};
};
struct FtInput {
  uint64_t received_us{0};
  bool stale{false}, saturated{false}, not_finite{false}, tared{false};
  TareState tare_state{TareState::Idle};
  uint32_t tare_command_id{0};                     // the last tare request acted on
  Eigen::Vector3d force{Eigen::Vector3d::Zero()};  // compensated, F/T frame [N]
};
struct GaugeInput {
  bool fresh{false};  // a new sample this step
  uint64_t timestamp_us{0};
  bool valid{false};
  double thickness{0.0};  // mm
  uint8_t echo_count{0};
  double velocity{0.0};   // m/s
};
struct PumpInput {
  uint64_t received_us{0};
  uint32_t command_id{0};  // the last command acted on
  bool running{false};
  double ran_for_s{0.0};     // time run for that command [s]
  bool empty{false};
};
struct VehicleInput {
  uint64_t status_received_us{0};
  bool armed{false}, landed{true}, position_mode{false}, rc_lost{false}, vision_lost{false};
  uint64_t pose_received_us{0};
  Eigen::Vector3d position{Eigen::Vector3d::Zero()};            // NED [m]
  Eigen::Vector3d velocity{Eigen::Vector3d::Zero()};            // NED [m/s]
  Eigen::Quaterniond attitude{Eigen::Quaterniond::Identity()};  // body FRD -> NED
  uint64_t battery_received_us{0};
  double battery_remaining{1.0};  // [0, 1]; NaN unknown
  int battery_warning{0};         // BatteryStatus BATTERY_WARNING_*
};
struct RcInput {
  uint64_t received_us{0};
  bool valid{false};
  double ndt_switch{0.0};  // aux1: −1 off, +1 on
};
struct Input {
  uint64_t now_us{0};
  ArmInput arm;
  FtInput ft;
  GaugeInput gauge;
  PumpInput pump;
  VehicleInput vehicle;
  RcInput rc;
};

struct CommandRequest {
  Action action{Action::Start};
  Source source{Source::Shell};
  int64_t point_id{-1};  // < 0: start → a new point (last + 1), next → the same point
  uint32_t tag{0};       // opaque, returned with the result (e.g. for an acknowledgement)
};
struct CommandResult {
  uint32_t tag{0};
  Action action{Action::Start};
  Source source{Source::Shell};
  bool accepted{false};
  Reason reason{Reason::None};  // why a start was refused (None: busy or a bad argument)
  std::string message;
};

// ---- Output
struct ArmSetpoint {
  bool publish{false};  // false until the first cycle: the arm is left to other users
  ArmMode mode{ArmMode::Idle};
  Eigen::Vector3d position{Eigen::Vector3d::Zero()};                 // arm base frame [m]
  Eigen::Quaterniond orientation{Eigen::Quaterniond::Identity()};
  double force{0.0};  // [N], used in MODE_CONTACT
};
struct PumpCommand {
  bool publish{false};
  uint32_t command_id{0};
  bool run{false};
  double duration{0.0};
};
struct TareRequest {
  bool publish{false};
  uint32_t command_id{0};
};
struct Status {
  Phase phase{Phase::Idle};
  double progress{0.0};  // 0..1 within the phase
  uint32_t point_id{0};
  uint16_t cycle{0};
  uint16_t cycles_ok{0}, cycles_failed{0};
  uint16_t reseats{0};
  Source source{Source::None};
  Reason last_reason{Reason::None};
  bool active{false};
  bool sameAs(const Status &o) const;  // equal but for progress
};
struct LogLine {
  bool warning{false};
  std::string text;
};
struct Output {
  ArmSetpoint arm;
  PumpCommand pump;
  TareRequest tare;
  Status status;
  bool status_changed{false};
  std::optional<inspection::MeasurementRecord> record;
  std::vector<CommandResult> results;
  std::vector<LogLine> log;  // one line per phase change, refusals, aborts
};

// The pilot's NDT switch as a level with hysteresis (on > 0.5, off < −0.5). The first valid
// value after boot or after an RC loss only sets the level: an edge needs a seen opposite level,
// so a switch left on through a loss never starts a cycle by itself.
class RcSwitch {
 public:
  enum class Edge { None, Rising, Falling };
  Edge update(bool available, double value);
  bool known() const { return level_ != Level::Unknown; }
  bool on() const { return level_ == Level::On; }

 private:
  enum class Level { Unknown, Off, On };
  Level level_{Level::Unknown};
};

class NdtMission {
 public:
  explicit NdtMission(const Config &config = Config{});

  // Takes effect at the next cycle start. Refused (returns the reason) when invalid.
  omnindt::Status setConfig(const Config &config);
  const Config &config() const { return pending_; }

  const Output &step(const Input &input, const std::vector<CommandRequest> &commands = {});
  const Output &output() const { return out_; }
  const Status &status() const { return status_; }

 private:
  enum class Sub : uint8_t { None, WaitStill, TareRequested, RampDown, RampUp, Seat, AbortRetract, AbortHome };
  struct Health;

  Health assess(const Input &in) const;
  CommandResult handle(const CommandRequest &request, const Health &h);
  std::optional<Reason> startRefusal(const Health &h);
  std::optional<Reason> abortCheck(const Health &h);
  void startCycle(Source source, uint32_t point_id, bool same_point);
  void enter(Phase phase, Sub sub, const std::string &note, bool warning = false);
  void finish(const std::string &note, bool warning);
  void tareTryFailed(const std::string &why);
  double progress() const;
  void abort(Reason reason, const std::string &detail);
  void runPhase(const Health &h);
  void composeOutputs(const Health &h);
  void emitRecord(bool ok, Reason reason);
  void updateStillness();
  bool released() const;
  double stillSince(uint64_t since_us) const;  // still for this long, counted from since_us
  double settledBand(double in_measure_s) const;  // the settled force band at this time in MEASURE (inf: none) [N]

  Config pending_;
  Config c_;  // the configuration of the current cycle
  Input in_{};
  uint64_t last_now_us_{0};
  double dt_{0.0};
  Output out_;
  Status status_;
  Status last_published_;
  bool ever_active_{false};
  RcSwitch rc_;

  // Cycle state
  Sub sub_{Sub::None};
  uint64_t cycle_start_us_{0};
  uint64_t phase_start_us_{0};
  uint64_t sub_start_us_{0};
  uint64_t try_start_us_{0};
  ArmMode last_commanded_mode_{ArmMode::Idle};
  bool final_leg_{false};    // RETRACT/HOME after a completed measurement
  bool may_touch_{false};    // the probe may touch the surface (APPROACH reached)
  bool contact_made_{false};
  bool have_latched_{false};
  Eigen::Vector3d latched_position_{Eigen::Vector3d::Zero()};
  Eigen::Quaterniond latched_orientation_{Eigen::Quaterniond::Identity()};
  Eigen::Vector3d contact_base_{Eigen::Vector3d::Zero()};
  bool have_contact_base_{false};
  double drift_max_m_{0.0};
  Eigen::Vector3d cycle_base_{Eigen::Vector3d::Zero()};
  bool have_cycle_base_{false};
  bool any_cycle_{false};
  double still_for_s_{0.0};
  Eigen::Vector3d last_tip_{Eigen::Vector3d::Zero()};
  bool have_last_tip_{false};
  double contact_for_s_{0.0};
  double low_force_for_s_{0.0};
  double hold_for_s_{0.0};
  double mode_mismatch_for_s_{0.0};
  double settle_for_s_{0.0};
  double force_command_n_{0.0};
  double ramp_target_n_{0.0};
  int tare_try_{0};
  uint32_t tare_id_{0};
  uint32_t pump_id_{0};
  bool pump_running_{false};
  bool saw_pump_run_{false};
  uint16_t reseats_done_{0};
  std::vector<GaugeReading> accepted_;
  std::vector<uint64_t> rejected_us_;
  std::vector<ForceSample> forces_;
  uint64_t measure_start_us_{0};
  std::optional<inspection::MeasurementRecord> pending_record_;
  std::string last_detail_;
};

}  // namespace omnindt::ndt
