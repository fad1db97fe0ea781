#include "FlightModeManager.hpp"

#include <cmath>
#include <cstdio>

#include "ulog/log.hpp"

namespace omnindt {

using namespace time_literals;
using commander::NavState;

namespace {
constexpr hrt_abstime kRunInterval = 20_ms;
constexpr hrt_abstime kManualTimeout = 500_ms;  // older sticks count as centred

bool knownNavState(uint8_t s) {
  switch (s) {
    case vehicle_status_s::NAVIGATION_STATE_POSCTL:
    case vehicle_status_s::NAVIGATION_STATE_AUTO_LOITER:
    case vehicle_status_s::NAVIGATION_STATE_DESCEND:
    case vehicle_status_s::NAVIGATION_STATE_ALTCTL:
    case vehicle_status_s::NAVIGATION_STATE_OFFBOARD:
    case vehicle_status_s::NAVIGATION_STATE_AUTO_TAKEOFF:
    case vehicle_status_s::NAVIGATION_STATE_AUTO_LAND:
      return true;
    default:
      return false;
  }
}
}  // namespace

FlightModeManager::FlightModeManager() : WorkItem("flight_mode_manager", platform::wq_configurations::hp_default) {
  updateParams();
}

FlightModeManager::~FlightModeManager() { Deinit(); }

std::unique_ptr<FlightModeManager> FlightModeManager::create(platform::Shell &, const platform::Args &, std::string &) {
  auto module = std::make_unique<FlightModeManager>();
  module->start();
  return module;
}

void FlightModeManager::start() { ScheduleOnInterval(kRunInterval); }

void FlightModeManager::updateParams() {
  ModuleParams::updateParams();
  commander::GeneratorConfig c;
  c.deadband = param_deadband_.get();
  c.vel_xy_max = param_vel_xy_.get();
  c.vel_up_max = param_vel_up_.get();
  c.vel_down_max = param_vel_dn_.get();
  c.yawrate_max = param_yawrate_.get();
  c.ref_max_xy = param_ref_xy_.get();
  c.ref_max_z = param_ref_z_.get();
  c.jerk_manual = param_jerk_max_.get();
  c.jerk_auto = param_jerk_auto_.get();
  c.acc_hor = param_acc_hor_.get();
  c.acc_up = param_acc_up_.get();
  c.acc_down = param_acc_down_.get();
  c.takeoff_speed = param_tko_spd_.get();
  c.land_speed = param_land_spd_.get();
  c.descend_speed = param_desc_spd_.get();
  const omnindt::Status status = generator_.setConfig(c);
  if (!status) OMNI_WARN("flight_mode_manager: parameters refused, previous ones kept: %s", status.error().c_str());
}

void FlightModeManager::Run() {
  if (parameter_update_sub_.updated()) {
    parameter_update_s update;
    parameter_update_sub_.update(&update);
    updateParams();
  }
  const hrt_abstime now = hrt_absolute_time();
  input_.dt_s = last_run_ > 0 ? static_cast<float>(static_cast<double>(now - last_run_) * 1e-6) : 0.f;
  last_run_ = now;

  status_sub_.update(&status_);
  commander_status_s cs;
  if (commander_status_sub_.update(&cs)) {
    input_.takeoff_z = cs.takeoff_z;
    input_.mode_sequence = cs.mode_sequence;
    input_.backoff_sequence = cs.backoff_sequence;
    input_.backoff_offset[0] = cs.backoff_offset[0];
    input_.backoff_offset[1] = cs.backoff_offset[1];
    input_.backoff_speed = cs.backoff_speed;
  }
  vehicle_local_position_s lpos;
  if (local_pos_sub_.update(&lpos)) {
    commander::Estimate &e = input_.estimate;
    e.xy_valid = lpos.xy_valid && std::isfinite(lpos.x) && std::isfinite(lpos.y);
    e.z_valid = lpos.z_valid && std::isfinite(lpos.z);
    e.v_xy_valid = lpos.v_xy_valid && std::isfinite(lpos.vx) && std::isfinite(lpos.vy);
    e.v_z_valid = lpos.v_z_valid && std::isfinite(lpos.vz);
    e.x = lpos.x;
    e.y = lpos.y;
    e.z = lpos.z;
    e.vx = lpos.vx;
    e.vy = lpos.vy;
    e.vz = lpos.vz;
    e.heading = std::isfinite(lpos.heading) ? lpos.heading : 0.f;
    e.xy_reset_counter = lpos.xy_reset_counter;
    e.z_reset_counter = lpos.z_reset_counter;
  }
  if (manual_sub_.update(&manual_)) manual_received_ = now;
  commander::ManualInput m;
  m.valid = manual_.valid;
  m.roll = manual_.roll;
  m.pitch = manual_.pitch;
  m.yaw = manual_.yaw;
  m.throttle = manual_.throttle;
  m.aux1 = manual_.aux1;
  m.aux2 = manual_.aux2;
  m.aux3 = manual_.aux3;
  input_.sticks.usable = manual_received_ != 0 && now - manual_received_ < kManualTimeout && commander::manualInputUsable(m);
  input_.sticks.roll = m.roll;
  input_.sticks.pitch = m.pitch;
  input_.sticks.yaw = m.yaw;
  input_.sticks.throttle = m.throttle;

  offboard_trajectory_setpoint_s off;
  input_.offboard_new = offboard_sub_.update(&off);
  if (input_.offboard_new) {
    for (int i = 0; i < 3; ++i) {
      input_.offboard.position[i] = off.position[i];
      input_.offboard.velocity[i] = off.velocity[i];
      input_.offboard.acceleration[i] = off.acceleration[i];
    }
    input_.offboard.yaw = off.yaw;
    input_.offboard.yawspeed = off.yawspeed;
  }

  const bool armed = status_.arming_state == vehicle_status_s::ARMING_STATE_ARMED;
  if (!armed || !knownNavState(status_.nav_state)) {
    generator_.reset();  // arming re-enters the mode from the estimate
    active_ = false;
    return;
  }
  input_.nav_state = static_cast<NavState>(status_.nav_state);
  input_.landed = status_.landed;
  commander::Setpoint sp;
  active_ = generator_.step(input_, sp);
  if (!active_) return;

  trajectory_setpoint_s out{};
  out.timestamp = now;
  for (int i = 0; i < 3; ++i) {
    out.position[i] = sp.position[i];
    out.velocity[i] = sp.velocity[i];
    out.acceleration[i] = sp.acceleration[i];
    out.jerk[i] = NAN;
  }
  out.yaw = sp.yaw;
  out.yawspeed = sp.yawspeed;
  setpoint_pub_.publish(out);
  last_sp_ = sp;
  ++published_;
}

void FlightModeManager::print_status(std::ostream &out) const {
  char line[256];
  std::snprintf(line, sizeof(line), "%s, nav_state %u, %u setpoints, %u offboard setpoints rejected\n",
                active_ ? "active" : "idle (disarmed or no estimate)", static_cast<unsigned>(status_.nav_state),
                published_, generator_.rejectedOffboard());
  out << line;
  std::snprintf(line, sizeof(line), "  last: pos [%.2f %.2f %.2f] vel [%.2f %.2f %.2f] acc [%.2f %.2f %.2f] yaw %.2f\n",
                static_cast<double>(last_sp_.position[0]), static_cast<double>(last_sp_.position[1]),
                static_cast<double>(last_sp_.position[2]), static_cast<double>(last_sp_.velocity[0]),
                static_cast<double>(last_sp_.velocity[1]), static_cast<double>(last_sp_.velocity[2]),
                static_cast<double>(last_sp_.acceleration[0]), static_cast<double>(last_sp_.acceleration[1]),
                static_cast<double>(last_sp_.acceleration[2]), static_cast<double>(last_sp_.yaw));
  out << line;
  if (generator_.trajectoryActive()) {
    std::snprintf(line, sizeof(line), "  trajectory targets [%.2f %.2f %.2f]\n", generator_.target(0),
                  generator_.target(1), generator_.target(2));
    out << line;
  }
}

}  // namespace omnindt

void register_module_flight_mode_manager(platform::ModuleRegistry &registry, platform::Shell &shell) {
  registry.add(shell, platform::make_module_info<omnindt::FlightModeManager>(
                          "flight_mode_manager", "flight mode -> trajectory_setpoint (position, hold, takeoff, land, descend, offboard)", ""));
}
