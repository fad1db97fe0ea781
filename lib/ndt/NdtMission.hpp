#pragma once
// The NDT inspection cycle as a pure state machine (no bus): one step() per mission period with
// a plain input struct; it returns the arm setpoint, the pump command, a tare request, the status
// and, when a cycle ends in MEASURE or fails, a measurement record.
//
//   IDLE -start-> HOME -> PRIME -> TARE -> APPROACH -> CONTACT -> MEASURE -> RETRACT -> HOME -> IDLE
//
// HOME     arm to the home pose (MODE_HOME) until the tip is still for settleTime.
// PRIME    one pump dose of primeDuration in free air (skipped when primeDuration is 0).
// TARE     once the tip is still, a tare request; its result comes back in the F/T input
//          (tareCommandId echoes the request). Refused or timed out: retried up to tareTries.
// APPROACH the tip pose is latched (the home pose, at rest) and the arm is sent MODE_CONTACT
//          with the small touchForce: the force loop advances the probe along its x axis at the
//          arm's approach speed limit, impedance holds the other five directions (the arm library
//          makes first contact in its Contact phase: see lib/arm/README.md). Contact = the arm's
//          contact flag for touchTime; none within approachTimeout or approachDistance: NO_CONTACT.
// CONTACT  the force command ramps from touchForce to F_D at forceRate; once |λ − F_D| ≤
//          forceTolerance for seatTime (pushing seats the gel) → MEASURE.
// MEASURE  gauge samples are accepted when valid, finite, with ≥ minEchoes echoes and taken at
//          a force within forceTolerance; it completes when the accepted samples of the last
//          `window` seconds are ≥ samplesRequired and agree within thicknessTolerance. Timeout:
//          a re-seat (the force ramps down by reseatDrop and back up, phase CONTACT) up to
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
  double staleTimeout{0.2};
  // HOME: done once the tip moved slower than stillSpeed for settleTime.
  double homeTimeout{10.0};   // [s] not settled: ARM_FAULT
  double stillSpeed{0.005};   // [m/s]
  double settleTime{0.5};     // [s]
  // PRIME
  double primeDuration{1.0};  // pump dose [s]; 0 skips PRIME
  double pumpTimeout{2.0};    // beyond the dose, for the pump to report it [s]
  // TARE
  int tareTries{3};
  double tareTimeout{3.0};    // per try, waiting for stillness included [s]
  // APPROACH
  double touchForce{0.6};         // force command of the approach [N] (above the arm's contact flag, 0.5 N)
  double touchTime{0.1};          // contact flag held this long: contact [s]
  double approachTimeout{15.0};   // [s]
  double approachDistance{0.25};  // tip travel along the approach axis [m]
  // CONTACT
  double forceSetpoint{3.5};   // F_D [N]
  double forceRate{2.0};       // ramp of the force command [N/s]
  double forceTolerance{0.5};  // |λ − F_D| band for seating and for accepting samples [N]
  double seatTime{1.0};        // [s]
  double contactTimeout{10.0}; // force not settled after the ramp: MEASURE anyway [s]
  // MEASURE
  int samplesRequired{5};
  double window{2.0};               // [s]
  double thicknessTolerance{0.1};   // max − min of the window's samples [mm]
  int minEchoes{1};
  double measureTimeout{10.0};      // [s] then a re-seat
  int reseats{2};
  double reseatDrop{1.0};           // [N]
  // RETRACT (and the retract of an abort)
  double freeForce{0.2};            // force below this: released [N]
  double positionTolerance{0.01};   // tip back within this of the latched pose [m]
  double retractTimeout{10.0};      // [s] then HOME anyway
  // Abort limits
  double forceMax{8.0};     // λ above this (or the arm's own over-force latch): FORCE_LIMIT [N]
  double lossForce{0.2};    // λ below this for lossTime after contact: CONTACT_LOST [N]
  double lossTime{0.1};     // [s]
  double driftMax{0.05};    // vehicle displacement from where contact started [m]
  double batteryMin{0.15};  // remaining fraction below this: LOW_BATTERY
  int batteryWarning{1};    // battery warning at or above this level: LOW_BATTERY (0: ignore)
  double armHoldTime{0.2};  // the arm holding (not for an untared F/T) this long: ARM_FAULT [s]
  // Start
  bool requireFlying{true};  // start only while hovering (false: bench use on the ground)
  double hoverSpeed{0.3};    // vehicle speed below this counts as hovering [m/s]
  double pointRadius{0.5};   // RC start within this of the last cycle's spot = next cycle there [m]
  // Geometry: arm base in the body (FRD) frame, and the F/T frame's axes in the tool frame.
  Eigen::Vector3d mountTranslation{Eigen::Vector3d::Zero()};
  Eigen::Matrix3d mountRotation{Eigen::Matrix3d::Identity()};
  Eigen::Matrix3d ftToTool{Eigen::Matrix3d::Identity()};
};

// Refused with what is wrong (the first problem found) when invalid.
omnindt::Status validate(const Config &config);

// ---- Input: one plain struct per step. `receivedUs` = arrival time of the latest message (0:
// never); freshness is judged against it, never against a producer's own clock.
struct ArmInput {
  uint64_t receivedUs{0};
  ArmMode mode{ArmMode::Idle};
  Eigen::Vector3d tipPosition{Eigen::Vector3d::Zero()};            // arm base frame [m]
  Eigen::Quaterniond tipOrientation{Eigen::Quaterniond::Identity()};  // arm base frame
  double contactForce{0.0};  // λ [N], > 0 pushing
  bool contact{false};
  bool contactLost{false};
  bool aborted{false};       // the arm's latched over-force abort
  bool hold{false};
  ArmHoldReason holdReason{ArmHoldReason::None};
};
struct FtInput {
  uint64_t receivedUs{0};
  bool stale{false}, saturated{false}, notFinite{false}, tared{false};
  TareState tareState{TareState::Idle};
  uint32_t tareCommandId{0};  // the last tare request acted on
  Eigen::Vector3d force{Eigen::Vector3d::Zero()};  // compensated, F/T frame [N]
};
struct GaugeInput {
  bool fresh{false};  // a new sample this step
  uint64_t timestampUs{0};
  bool valid{false};
  double thickness{0.0};  // mm
  uint8_t echoCount{0};
  double velocity{0.0};   // m/s
};
struct PumpInput {
  uint64_t receivedUs{0};
  uint32_t commandId{0};  // the last command acted on
  bool running{false};
  double ranFor{0.0};     // time run for that command [s]
  bool empty{false};
};
struct VehicleInput {
  uint64_t statusReceivedUs{0};
  bool armed{false}, landed{true}, positionMode{false}, rcLost{false}, visionLost{false};
  uint64_t poseReceivedUs{0};
  Eigen::Vector3d position{Eigen::Vector3d::Zero()};  // NED [m]
  Eigen::Vector3d velocity{Eigen::Vector3d::Zero()};  // NED [m/s]
  Eigen::Quaterniond attitude{Eigen::Quaterniond::Identity()};  // body FRD -> NED
  uint64_t batteryReceivedUs{0};
  double batteryRemaining{1.0};  // [0, 1]; NaN unknown
  int batteryWarning{0};         // BatteryStatus BATTERY_WARNING_*
};
struct RcInput {
  uint64_t receivedUs{0};
  bool valid{false};
  double ndtSwitch{0.0};  // aux1: −1 off, +1 on
};
struct Input {
  uint64_t nowUs{0};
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
  int64_t pointId{-1};  // < 0: start → a new point (last + 1), next → the same point
  uint32_t tag{0};      // opaque, returned with the result (e.g. for an acknowledgement)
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
  uint32_t commandId{0};
  bool run{false};
  double duration{0.0};
};
struct TareRequest {
  bool publish{false};
  uint32_t commandId{0};
};
struct Status {
  Phase phase{Phase::Idle};
  double progress{0.0};  // 0..1 within the phase
  uint32_t pointId{0};
  uint16_t cycle{0};
  uint16_t cyclesOk{0}, cyclesFailed{0};
  uint16_t reseats{0};
  Source source{Source::None};
  Reason lastReason{Reason::None};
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
  bool statusChanged{false};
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
  void startCycle(Source source, uint32_t pointId, bool samePoint);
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
  double stillSince(uint64_t sinceUs) const;  // still for this long, counted from sinceUs

  Config pending_;
  Config c_;  // the configuration of the current cycle
  Input in_{};
  uint64_t lastNowUs_{0};
  double dt_{0.0};
  Output out_;
  Status status_;
  Status lastPublished_;
  bool everActive_{false};
  RcSwitch rc_;

  // Cycle state
  Sub sub_{Sub::None};
  uint64_t cycleStartUs_{0};
  uint64_t phaseStartUs_{0};
  uint64_t subStartUs_{0};
  uint64_t tryStartUs_{0};
  ArmMode lastCommandedMode_{ArmMode::Idle};
  bool finalLeg_{false};    // RETRACT/HOME after a completed measurement
  bool mayTouch_{false};    // the probe may touch the surface (APPROACH reached)
  bool contactMade_{false};
  bool haveLatched_{false};
  Eigen::Vector3d latchedPosition_{Eigen::Vector3d::Zero()};
  Eigen::Quaterniond latchedOrientation_{Eigen::Quaterniond::Identity()};
  Eigen::Vector3d contactBase_{Eigen::Vector3d::Zero()};
  bool haveContactBase_{false};
  double driftMax_{0.0};
  Eigen::Vector3d cycleBase_{Eigen::Vector3d::Zero()};
  bool haveCycleBase_{false};
  bool anyCycle_{false};
  double stillFor_{0.0};
  Eigen::Vector3d lastTip_{Eigen::Vector3d::Zero()};
  bool haveLastTip_{false};
  double contactFor_{0.0};
  double lowForceFor_{0.0};
  double holdFor_{0.0};
  double modeMismatchFor_{0.0};
  double settleFor_{0.0};
  double forceCommand_{0.0};
  double rampTarget_{0.0};
  int tareTry_{0};
  uint32_t tareId_{0};
  uint32_t pumpId_{0};
  bool pumpRunning_{false};
  bool sawPumpRun_{false};
  uint16_t reseatsDone_{0};
  std::vector<GaugeReading> accepted_;
  std::vector<uint64_t> rejectedUs_;
  std::vector<ForceSample> forces_;
  uint64_t measureStartUs_{0};
  std::optional<inspection::MeasurementRecord> pendingRecord_;
  std::string lastDetail_;
};

}  // namespace omnindt::ndt
