#pragma once
// Flight-mode setpoint generation (PX4's flight_mode_manager role): turns the nav state, the
// sticks and the estimate into a trajectory setpoint (NED, NaN = not controlled).
// Position, hold, takeoff and land follow one jerk-limited trajectory per axis
// (JerkLimitedAxis), and the setpoint carries its position, velocity and acceleration (as
// feed-forward); the trajectory continues across these modes, so the setpoint is continuous,
// and starts from the estimate when there is none (after arming, offboard or descend).
//  position: sticks are velocity targets (deadband, max speeds), reached at the manual jerk
//            limit, x and y synchronised; centred sticks brake to the predicted stopping point
//            and lock there; the trajectory is kept within a distance of the estimate (no windup);
//  hold: brake to the stopping point (after takeoff: the takeoff target) and stay there;
//  takeoff: climb to the target z at the takeoff speed, arriving without passing it;
//  land: hold xy, descend at the land speed (z velocity only);
//  descend: level, slow descent, velocity only; altitude: level, zero vertical speed; offboard: an external setpoint passed through
//  when sane, else the last sane one.
// A back-off request (the commander's, away from a wall) moves the hold target horizontally by
// its offset once per request sequence, at its speed; the limits return with the next mode.
// Pure: time comes in as dt. Limits: no obstacle or geofence handling; yaw is not jerk-limited.

#include <cstdint>
#include <string>

#include "commander/JerkLimitedAxis.hpp"
#include "commander/StateMachine.hpp"

namespace commander {

struct GeneratorConfig {
  float deadband{0.1f};          // stick deadband (fraction of full deflection)
  float vel_xy_max{2.f};         // full stick horizontal speed (m/s)
  float vel_up_max{1.f};         // full throttle climb rate (m/s)
  float vel_down_max{0.7f};      // full down throttle descent rate (m/s)
  float yawrate_max{1.f};        // full yaw stick (rad/s)
  float ref_max_xy{0.5f};        // position-mode trajectory kept within this of the estimate (m)
  float ref_max_z{0.3f};
  float jerk_manual{8.f};        // position mode jerk limit (m/s^3)
  float jerk_auto{4.f};          // hold, takeoff, land jerk limit (m/s^3)
  float acc_hor{3.f};            // horizontal acceleration limit (m/s^2)
  float acc_up{4.f};             // upward acceleration limit (m/s^2)
  float acc_down{3.f};           // downward acceleration limit (m/s^2)
  float takeoff_speed{0.7f};     // (m/s)
  float land_speed{0.5f};        // (m/s)
  float descend_speed{0.3f};     // vision-loss descent (m/s)
};
// Refused with what is wrong unless speeds, limits and lead distances are finite and > 0.
omnindt::Status validate(const GeneratorConfig &config);

struct Estimate {
  bool xy_valid{false}, z_valid{false}, v_xy_valid{false}, v_z_valid{false};
  float x{0}, y{0}, z{0}, vx{0}, vy{0}, vz{0}, heading{0};
  uint8_t xy_reset_counter{0}, z_reset_counter{0};
};

struct Sticks {
  bool usable{false};  // false: treated as centred (see manualInputUsable)
  float roll{0}, pitch{0}, yaw{0}, throttle{0};
};

struct Setpoint {
  float position[3];
  float velocity[3];
  float acceleration[3];
  float yaw;
  float yawspeed;
};
Setpoint emptySetpoint();  // every field NaN

// Deadband with rescaling so the output is continuous and reaches +-1 at full stick.
float applyDeadband(float stick, float deadband);
// An offboard setpoint is sane if nothing is infinite and some component is set.
bool offboardSetpointSane(const Setpoint &sp);

struct GeneratorInput {
  NavState nav_state{NavState::kHold};
  uint32_t mode_sequence{0};  // a change re-enters the mode (new takeoff target, re-selection)
  bool landed{false};
  float takeoff_z{0.f};       // NED target for takeoff
  Estimate estimate{};
  Sticks sticks{};
  bool offboard_new{false};
  Setpoint offboard{};
  float dt_s{0.02f};
  // Back-off (commander_status): applied in hold when the sequence differs from the last applied.
  uint32_t backoff_sequence{0};
  float backoff_offset[2]{0.f, 0.f};  // NED north, east (m)
  float backoff_speed{0.f};           // m/s (> 0)
};

class SetpointGenerator {
 public:
  // An invalid config (see validate) is refused: the previous one stays and the error is returned.
  explicit SetpointGenerator(const GeneratorConfig &config = {}) { setConfig(config); }
  omnindt::Status setConfig(const GeneratorConfig &config);
  const GeneratorConfig &config() const { return config_; }
  // Forget the mode and the trajectory: the next step starts from the estimate (call on disarm).
  void reset() { initialised_ = trajectory_ = false; }
  // One step; false if no setpoint can be made (no valid estimate yet to enter the mode from).
  bool step(const GeneratorInput &in, Setpoint &out);
  uint32_t rejectedOffboard() const { return rejected_offboard_; }
  uint32_t backoffsApplied() const { return backoffs_applied_; }
  // Whether the last setpoint came from the trajectory (not descend, offboard or disarmed).
  bool trajectoryActive() const { return initialised_ && trajectory_; }
  // Position target of axis i in hold, takeoff (the column and the target z) and land (x, y).
  double target(int i) const { return target_[i]; }

 private:
  bool enter(const GeneratorInput &in);
  void applyEstimatorReset(const Estimate &e);
  void applyModeLimits();
  void positionMode(const GeneratorInput &in, float dt, Setpoint &out);
  void trackBackoff(const GeneratorInput &in, float dt);
  void applyBackoff(const GeneratorInput &in);
  void applyBackoffLimits();  // the back-off's horizontal speed (its share per axis)
  void keepNearEstimate(const GeneratorInput &in);
  void writeTrajectory(Setpoint &out) const;

  GeneratorConfig config_;
  bool initialised_{false};
  NavState mode_{NavState::kHold};
  uint32_t sequence_{0};
  bool trajectory_{false};  // axes_ hold the trajectory the last setpoint came from
  JerkLimitedAxis axes_[3];
  double target_[3]{0, 0, 0};
  float yaw_ref_{0};
  Estimate last_est_{};
  bool have_offboard_{false};
  Setpoint offboard_{};
  uint32_t rejected_offboard_{0};
  uint32_t backoff_sequence_{0};  // the last request seen (applied or not)
  bool backoff_seen_{false};
  bool backoff_pending_{false};
  float backoff_pending_s_{0.f};
  uint32_t backoffs_applied_{0};
  bool backoff_active_{false};  // hold runs at the back-off's speed until the mode changes
  float backoff_speed_{0.f};
  float backoff_direction_[2]{1.f, 1.f};  // |offset_i| / |offset| (at least 0.05)
};

}  // namespace commander
