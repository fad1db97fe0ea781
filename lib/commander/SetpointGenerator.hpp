#pragma once
// Flight-mode setpoint generation (PX4's flight_mode_manager role): turns the nav state, the
// sticks and the estimate into a trajectory setpoint (NED, NaN = not controlled).
//  position: sticks are velocity references (deadband, max speeds) integrated into a position
//            reference that is kept within a distance of the estimate (no windup);
//  hold: the stopping point where the mode was entered; takeoff: climb at a rate to a target z;
//  land: hold xy, descend at a rate; descend: level, slow descent, velocity only;
//  offboard: an external setpoint passed through when sane, else the last sane one.
// Pure: time comes in as dt. Limits: no jerk limiting, no obstacle or geofence handling.

#include <cstdint>

#include "commander/StateMachine.hpp"

namespace commander {

struct GeneratorConfig {
  float deadband{0.1f};          // stick deadband (fraction of full deflection)
  float vel_xy_max{2.f};         // full stick horizontal speed (m/s)
  float vel_up_max{1.f};         // full throttle climb rate (m/s)
  float vel_down_max{0.7f};      // full down throttle descent rate (m/s)
  float yawrate_max{1.f};        // full yaw stick (rad/s)
  float ref_max_xy{0.5f};        // position reference kept within this of the estimate (m)
  float ref_max_z{0.3f};
  float brake_acc{2.f};          // deceleration assumed for the hold stopping point (m/s^2)
  float takeoff_speed{0.7f};     // (m/s)
  float land_speed{0.5f};        // (m/s)
  float descend_speed{0.3f};     // vision-loss descent (m/s)
};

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
};

class SetpointGenerator {
 public:
  explicit SetpointGenerator(const GeneratorConfig &config = {}) : config_(config) {}
  void setConfig(const GeneratorConfig &config) { config_ = config; }
  const GeneratorConfig &config() const { return config_; }
  // Forget the mode: the next step enters it again from the estimate (call on disarm).
  void reset() { initialised_ = false; }
  // One step; false if no setpoint can be made (no valid estimate yet to enter the mode from).
  bool step(const GeneratorInput &in, Setpoint &out);
  uint32_t rejected_offboard() const { return rejected_offboard_; }

 private:
  bool enter(const GeneratorInput &in);
  void applyEstimatorReset(const Estimate &e);
  void positionMode(const GeneratorInput &in, Setpoint &out);

  GeneratorConfig config_;
  bool initialised_{false};
  NavState mode_{NavState::kHold};
  uint32_t sequence_{0};
  float ref_[3]{0, 0, 0};   // position reference / hold point / takeoff column
  float yaw_ref_{0};
  float takeoff_z_sp_{0};   // ramped takeoff altitude
  bool hold_ramp_{false};   // hold entered from takeoff: finish the climb ramp
  Estimate last_est_{};
  bool have_offboard_{false};
  Setpoint offboard_{};
  uint32_t rejected_offboard_{0};
};

}  // namespace commander
