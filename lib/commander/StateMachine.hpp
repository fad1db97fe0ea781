#pragma once
// The commander's law (PX4's commander + failsafe framework, reduced): arming checks, arming and
// disarming from the RC switch or commands, the pilot's mode (user intention), failsafes that
// override it (vision/estimate loss -> descend, RC loss -> hold then land, offboard loss -> hold),
// the kill switch, takeoff completion, landed detection and auto-disarm.
// The arm on the wall: a failsafe descent or landing waits (bounded) until the probe is off the
// wall, then backs the vehicle off along the approach axis; a silent arm chain (arm_status or
// F/T) after contact, or an NDT abort for over-force, backs the vehicle off and holds. Battery
// levels (low / critical / emergency, PX4's COM_LOW_BAT_ACT): low warns (ndt_mission refuses and
// ends cycles), critical lands once the arm is off the wall, emergency lands at once. A failed
// tilt servo (failure_detector_status) aborts the NDT cycle (Status::ndt_abort_sequence), then
// lands through the same gate: probe off the wall, back-off, land.
// Pure: time and every input arrive in update(); refusals come back with a reason. Limits: one
// vehicle, local frame only (home is the arming point), no geofence, no return to home.

#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "commander/LandDetector.hpp"

namespace commander {

// Values equal vehicle_status NAVIGATION_STATE_* (checked in the module).
// kAltitude (PX4's ALTCTL) is a failsafe state only here: level, constant height, no position
// (a failsafe descent waits in it for the probe to leave the wall without a position estimate).
enum class NavState : uint8_t {
  kAltitude = 1, kPosctl = 2, kHold = 4, kDescend = 12, kOffboard = 14, kTakeoff = 17, kLand = 18
};
const char *toString(NavState s);
// "position"/"posctl", "hold"/"loiter", "offboard", "takeoff", "land"; false for anything else.
bool parseNavState(std::string_view name, NavState &out);

// vehicle_status.arming_checks_failed bits.
enum ArmingCheck : uint32_t {
  kCheckEstimateStale = 1u << 0,   // no recent vehicle_local_position
  kCheckPositionXy = 1u << 1,      // xy not valid
  kCheckPositionZ = 1u << 2,       // z not valid
  kCheckVision = 1u << 3,          // external vision feed lost, or estimate dead reckoning
  kCheckRc = 1u << 4,              // no usable RC
  kCheckKillSwitch = 1u << 5,      // kill switch engaged
  kCheckOffboard = 1u << 6,        // offboard selected without recent offboard setpoints
  kCheckFailsafe = 1u << 7,        // a failsafe would be active right after arming
  kCheckRecovering = 1u << 8,      // vision/estimate good again, but not yet for COM_VIS_REC_T
  kCheckChain = 1u << 9,           // the controller or the allocator fell silent, a rotor or a tilt servo failed
  kCheckBattery = 1u << 10,        // battery at the critical level or below
};
// "estimate stale, RC missing" for the set bits; "none" for 0.
std::string describeChecks(uint32_t bits);

// vehicle_status.failure_detector_status bits (same values as FAILURE_*).
// kFailureActuator: the actuators are no longer commanded (controller or allocator output silent),
// a rotor or a tilt servo failed.
// kFailureArmChain: arm_status or the F/T wrench fell silent after contact.
// kFailureBattery: battery at the critical level or below.
enum FailureBit : uint8_t {
  kFailureRcLost = 1, kFailureVisionLost = 2, kFailureEstimate = 4, kFailureActuator = 8, kFailureArmChain = 16,
  kFailureBattery = 32
};

// Why a failsafe overrides the pilot (vehicle_status.failsafe_cause, same values as FAILSAFE_CAUSE_*).
enum class FailsafeCause : uint8_t {
  kNone = 0,
  kVision = 1,           // vision or the position estimate lost: descend
  kRc = 2,               // RC lost: hold, then land
  kOffboard = 3,         // offboard setpoints lost: hold
  kArmChain = 4,         // arm_status or F/T silent while the probe was on the wall: back off, hold
  kWallForce = 5,        // the NDT cycle aborted for over-force: back off, hold
  kBatteryCritical = 6,  // land once the arm is off the wall
  kBatteryEmergency = 7, // land now
  kServo = 8,            // a tilt servo failed: NDT cycle aborted, back off, land (after the arm is off the wall)
};
const char *toString(FailsafeCause c);

// Battery level as PX4's battery_status.warning (NONE, LOW, CRITICAL, EMERGENCY).
enum class BatteryLevel : uint8_t { kNone = 0, kLow = 1, kCritical = 2, kEmergency = 3 };
// The level of `remaining` against the thresholds (NaN: kNone), at least `driver_warning`.
BatteryLevel batteryLevel(float remaining, int driver_warning, float low, float critical, float emergency);

// The NDT cycle's phase and last reason, as ndt_mission_status carries them.
inline constexpr uint8_t kNdtPhaseAbort = 8;
inline constexpr uint8_t kNdtReasonForceLimit = 2;

struct Config {
  float rc_loss_timeout_s{0.5f};      // no usable RC for this long -> RC lost
  float rc_loss_land_s{5.f};          // hold this long after RC loss, then land
  bool rc_loss_offboard_exempt{false};  // RC loss does not interrupt offboard
  float vision_loss_timeout_s{0.3f};  // vision feed older than this -> lost
  float vision_recover_s{1.f};        // feed and estimate good this long -> recovered
  float estimate_timeout_s{0.5f};     // vehicle_local_position older than this -> stale
  float offboard_timeout_s{0.5f};     // offboard setpoint older than this -> offboard lost
  // Controller (vehicle_thrust_setpoint) or allocator (actuator_motors) output older than this,
  // once seen, while armed: the actuators are no longer commanded -> flight termination.
  float chain_timeout_s{0.3f};
  float disarm_land_s{2.f};           // auto-disarm after landing (0: off)
  float disarm_preflight_s{10.f};     // auto-disarm when armed but never took off (0: off)
  float takeoff_alt_m{1.5f};          // default takeoff altitude above home
  float takeoff_accept_m{0.1f};       // takeoff done within this of the target altitude
  // The arm on the wall.
  float arm_retract_wait_s{4.f};      // a failsafe descent/land waits at most this for the probe off the wall
  float arm_stale_s{0.3f};            // arm_status or F/T older than this (once seen) is silent
  float probe_free_force_n{0.2f};     // probe force below this (and no contact flag) ...
  float probe_free_time_s{0.3f};      // ... this long: off the wall (a force ramping down to zero is still
                                      // a probe on the wall for its last tenths of a newton)
  float backoff_m{0.6f};              // back-off distance against the approach axis (0: none)
  float backoff_speed_m_s{0.3f};      // its speed
  // Battery (thresholds on battery_status.remaining; the driver's warning counts too).
  int low_bat_action{1};              // 0: warn only; 1: land at critical (arm off the wall first), at once at emergency
  float bat_low_thr{0.15f};
  float bat_crit_thr{0.07f};
  float bat_emergen_thr{0.03f};
  LandDetectorConfig land{};
};

// One manual_control_setpoint sample (PX4 semantics).
struct ManualInput {
  uint64_t timestamp_us{0};
  bool valid{false};
  float roll{0}, pitch{0}, yaw{0}, throttle{0};
  float aux1{0}, aux2{0}, aux3{0};
  uint8_t arm_switch{0};  // 0 unknown, 1 disarm, 2 arm
};
// Valid flag set, every stick and switch finite and within [-1, 1].
bool manualInputUsable(const ManualInput &m);

struct Inputs {
  uint64_t now_us{0};
  bool rc_new{false};  // `rc` holds a sample received since the previous update
  ManualInput rc{};
  uint64_t estimate_timestamp_us{0};  // 0: never received
  bool xy_valid{false}, z_valid{false}, v_xy_valid{false}, v_z_valid{false}, dead_reckoning{false};
  float z{0}, vx{0}, vy{0}, vz{0};    // NED
  uint64_t vision_timestamp_us{0};    // last vehicle_visual_odometry (0: never; then not "lost")
  uint64_t offboard_timestamp_us{0};  // last offboard setpoint (0: never)
  uint64_t controller_timestamp_us{0};  // last vehicle_thrust_setpoint (0: never; then not monitored)
  uint64_t actuator_timestamp_us{0};    // last actuator_motors (0: never; then not monitored)
  uint16_t failed_rotor_mask{0};        // failure_detector_status: bit i, rotor i failed
  uint8_t failed_servo_mask{0};         // failure_detector_status: bit j, tilt servo j failed
  int rotor_count{8};
  // For the land detector without an estimate: |body-z thrust setpoint| (normalised; NaN: none),
  // low-passed specific force magnitude and body rate magnitude from the IMU (0: no IMU yet).
  float thrust_z{NAN};
  uint64_t imu_timestamp_us{0};
  float specific_force_m_s2{0.f};
  float rate_rad_s{0.f};
  // The arm (arrival times; 0: never received, then not monitored).
  uint64_t arm_status_timestamp_us{0};
  bool arm_contact{false};          // arm_status.contact
  float arm_contact_force_n{0.f};   // arm_status.contact_force (NaN counts as on the wall)
  uint64_t ft_timestamp_us{0};      // ft_sensor_wrench
  // The probe's approach axis (out of the tip, towards the wall) in NED, from the last arm_status
  // and the attitude; invalid when unknown or not finite.
  bool approach_axis_valid{false};
  float approach_axis[3]{0.f, 0.f, 0.f};
  uint64_t ndt_timestamp_us{0};     // ndt_mission_status
  uint8_t ndt_phase{0};
  uint8_t ndt_last_reason{0};
  uint64_t battery_timestamp_us{0}; // battery_status
  float battery_remaining{NAN};
  int battery_warning{0};
};

struct Command {
  uint32_t command{0};
  float param1{0}, param2{0}, param3{0}, param4{0}, param7{0};
};
inline constexpr uint32_t kCmdNavLand = 21, kCmdNavTakeoff = 22, kCmdDoSetMode = 176, kCmdArmDisarm = 400;
inline constexpr float kForceDisarmMagic = 21196.f;  // ARM_DISARM param2: disarm even in flight
// DO_SET_MODE param2 (PX4 custom main mode) and param3 (auto sub mode).
inline constexpr int kMainModePosctl = 3, kMainModeAuto = 4, kMainModeOffboard = 6;
inline constexpr int kSubModeTakeoff = 2, kSubModeLoiter = 3, kSubModeLand = 6;

struct Result {
  bool accepted{false};
  std::string reason;  // why it was refused (empty when accepted)
};

struct Status {
  bool armed{false};
  bool killed{false};  // kill switch engaged: motors off (termination)
  uint64_t armed_time_us{0}, takeoff_time_us{0};
  NavState nav_state{NavState::kPosctl};
  NavState user_intention{NavState::kPosctl};
  bool failsafe{false};
  bool rc_lost{true};
  bool vision_lost{false};
  bool estimate_lost{true};  // stale or xy/z invalid
  bool offboard_lost{true};
  bool landed{true};
  uint32_t checks_failed{0};
  uint8_t failure_bits{0};
  float home_z{0.f};           // z at arming (NED)
  float takeoff_z{0.f};        // takeoff target (NED)
  uint32_t mode_sequence{0};   // changes on every nav_state change and every new takeoff target
  uint64_t rc_lost_since_us{0};
  bool chain_lost{false};      // controller or allocator output silent (once seen)
  uint16_t failed_rotors{0};
  uint8_t failed_servos{0};    // latched while armed (a servo that failed in flight is not trusted again)
  // A change asks ndt_mission to abort its cycle (vehicle_command DO_NDT abort): a tilt servo failed.
  uint32_t ndt_abort_sequence{0};
  FailsafeCause failsafe_cause{FailsafeCause::kNone};
  bool probe_on_wall{false};   // the last fresh arm_status showed the probe pushing (or did < probe_free_time_s ago)
  bool arm_chain_lost{false};  // arm_status or F/T silent while the probe was on the wall
  BatteryLevel battery{BatteryLevel::kNone};  // latched while armed (never improves in flight)
  // Back-off for flight_mode_manager: a new sequence moves the hold target by offset (NED, m)
  // at speed (m/s).
  uint32_t backoff_sequence{0};
  float backoff_offset[2]{0.f, 0.f};
  float backoff_speed_m_s{0.f};
};

class StateMachine {
 public:
  explicit StateMachine(const Config &config = {});
  void setConfig(const Config &config);
  const Config &config() const { return config_; }

  // One cycle: RC sample (switch edges), checks, land detector, takeoff completion, auto-disarm,
  // failsafes, nav state.
  void update(const Inputs &in);
  // A vehicle_command, evaluated against the inputs of the last update().
  Result command(const Command &cmd);
  Result requestArm(bool arm, bool force, const char *source);
  Result requestMode(NavState intention, const char *source);
  Result requestTakeoff(float altitude_m, const char *source);

  const Status &status() const { return status_; }
  // Human-readable events since the last call (arming, refusals, failsafes), oldest first.
  std::vector<std::string> takeMessages();

 private:
  uint32_t evaluateChecks() const;
  // The failsafe that overrides `intention`, if any; `gated`: with the descent gate applied
  // (a descent the gate holds back comes out as hold).
  bool selectFailsafe(NavState intention, bool gated, NavState &nav, FailsafeCause &cause) const;
  void evaluateNavState();
  void disarm(const char *why);
  void message(std::string text);
  void handleSwitches(const ManualInput &m);
  static int modeSlot(float aux2);
  void updateArm();
  void updateBattery();
  // Requests a back-off against the latched approach axis (false: axis unknown, nothing sent).
  bool requestBackoff(const char *why);
  double backoffDuration_s() const;  // COM_BACKOFF_D at COM_BACKOFF_V; 0 when either is off
  // A failsafe descent or landing waits (holding) until the probe is off the wall, or
  // arm_retract_wait_s; once the probe is off, the vehicle backs off first.
  void advanceDescentGate(bool wants_descent, FailsafeCause cause);

  Config config_;
  LandDetector land_detector_;
  Inputs in_{};
  Status status_{};
  ManualInput last_rc_{};
  uint64_t last_rc_usable_us_{0};
  bool rc_seen_{false};
  int last_mode_slot_{-2};   // -2: no switch position seen yet
  uint8_t last_arm_switch_{0};
  bool has_flown_{false};
  uint64_t vision_good_since_us_{0};
  bool vision_failsafe_{false};  // latched until recovered for vision_recover_s
  std::vector<std::string> messages_;
  // The arm on the wall.
  bool have_axis_{false};
  float axis_[3]{0.f, 0.f, 0.f};  // latched approach axis (NED) while the probe was on the wall
  uint8_t last_ndt_phase_{0};
  uint64_t wall_backoff_until_us_{0};  // kWallForce failsafe lasts until then (and the probe is off)
  // The gate of a failsafe descent.
  enum class DescentGate : uint8_t { kIdle, kWaitingForRetract, kBackingOff, kOpen };
  DescentGate gate_{DescentGate::kIdle};
  uint64_t gate_since_us_{0};
  uint64_t probe_free_since_us_{0};  // the force first read below probe_free_force_n (0: not below)

};

}  // namespace commander
