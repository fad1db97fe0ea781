#include "Commander.hpp"

#include <cmath>
#include <cstdio>

#include "ulog/log.hpp"

namespace omnindt {

using commander::NavState;
using namespace time_literals;

static_assert(static_cast<uint8_t>(NavState::kPosctl) == vehicle_status_s::NAVIGATION_STATE_POSCTL);
static_assert(static_cast<uint8_t>(NavState::kHold) == vehicle_status_s::NAVIGATION_STATE_AUTO_LOITER);
static_assert(static_cast<uint8_t>(NavState::kDescend) == vehicle_status_s::NAVIGATION_STATE_DESCEND);
static_assert(static_cast<uint8_t>(NavState::kAltitude) == vehicle_status_s::NAVIGATION_STATE_ALTCTL);
static_assert(static_cast<uint8_t>(NavState::kOffboard) == vehicle_status_s::NAVIGATION_STATE_OFFBOARD);
static_assert(static_cast<uint8_t>(NavState::kTakeoff) == vehicle_status_s::NAVIGATION_STATE_AUTO_TAKEOFF);
static_assert(static_cast<uint8_t>(NavState::kLand) == vehicle_status_s::NAVIGATION_STATE_AUTO_LAND);
static_assert(commander::kFailureRcLost == vehicle_status_s::FAILURE_RC_LOST);
static_assert(commander::kFailureVisionLost == vehicle_status_s::FAILURE_VISION_LOST);
static_assert(commander::kFailureEstimate == vehicle_status_s::FAILURE_ESTIMATE);
static_assert(commander::kFailureArmChain == vehicle_status_s::FAILURE_ARM_CHAIN);
static_assert(commander::kFailureBattery == vehicle_status_s::FAILURE_BATTERY);
static_assert(static_cast<uint8_t>(commander::FailsafeCause::kBatteryEmergency) ==
              vehicle_status_s::FAILSAFE_CAUSE_BATTERY_EMERGENCY);
static_assert(static_cast<uint8_t>(commander::FailsafeCause::kWallForce) == vehicle_status_s::FAILSAFE_CAUSE_WALL_FORCE);
static_assert(static_cast<uint8_t>(commander::FailsafeCause::kServo) == vehicle_status_s::FAILSAFE_CAUSE_SERVO);
static_assert(commander::kNdtPhaseAbort == ndt_mission_status_s::PHASE_ABORT);
static_assert(commander::kNdtReasonForceLimit == ndt_mission_status_s::REASON_FORCE_LIMIT);

namespace {
constexpr hrt_abstime kRunInterval = 20_ms;     // 50 Hz, the RC rate
constexpr hrt_abstime kPublishInterval = 100_ms;  // at least 10 Hz
constexpr size_t kRecentMessages = 8;
}  // namespace

vehicle_control_mode_s controlModeFor(const commander::Status &s) {
  vehicle_control_mode_s m{};
  m.flag_armed = s.armed && !s.killed;
  m.flag_control_termination_enabled = s.killed;
  if (s.killed) return m;  // motors off: no loop engaged
  m.flag_control_rates_enabled = true;
  m.flag_control_attitude_enabled = true;
  m.flag_control_allocation_enabled = true;
  m.flag_control_climb_rate_enabled = true;
  switch (s.nav_state) {
    case NavState::kDescend:
    case NavState::kAltitude:
      break;  // no position: level attitude and climb rate only
    case NavState::kPosctl:
      m.flag_control_manual_enabled = true;
      [[fallthrough]];
    case NavState::kHold:
    case NavState::kTakeoff:
    case NavState::kLand:
      m.flag_control_position_enabled = true;
      m.flag_control_velocity_enabled = true;
      m.flag_control_altitude_enabled = true;
      m.flag_control_acceleration_enabled = true;
      break;
    case NavState::kOffboard:
      m.flag_control_offboard_enabled = true;
      m.flag_control_position_enabled = true;
      m.flag_control_velocity_enabled = true;
      m.flag_control_altitude_enabled = true;
      m.flag_control_acceleration_enabled = true;
      break;
  }
  return m;
}

Commander::Commander() : WorkItem("commander", platform::wq_configurations::hp_default) { updateParams(); }

Commander::~Commander() { Deinit(); }

std::unique_ptr<Commander> Commander::create(platform::Shell &, const platform::Args &, std::string &) {
  auto module = std::make_unique<Commander>();
  module->start();
  return module;
}

void Commander::start() { ScheduleOnInterval(kRunInterval); }

void Commander::updateParams() {
  ModuleParams::updateParams();
  commander::Config c;
  c.rc_loss_timeout_s = param_rc_loss_t_.get();
  c.rc_loss_land_s = param_rcl_land_t_.get();
  c.rc_loss_offboard_exempt = param_rcl_offb_.get();
  c.vision_loss_timeout_s = param_vis_loss_t_.get();
  c.vision_recover_s = param_vis_rec_t_.get();
  c.estimate_timeout_s = param_pos_stale_t_.get();
  c.offboard_timeout_s = param_of_loss_t_.get();
  c.chain_timeout_s = param_chain_t_.get();
  c.disarm_land_s = param_disarm_land_.get();
  c.disarm_preflight_s = param_disarm_prflt_.get();
  c.takeoff_alt_m = param_tko_alt_.get();
  c.takeoff_accept_m = param_tko_acc_.get();
  c.land.vz_max_m_s = param_lnd_vz_.get();
  c.land.vxy_max_m_s = param_lnd_vxy_.get();
  c.land.alt_max_m = param_lnd_alt_.get();
  c.land.trigger_s = param_lnd_trig_.get();
  c.arm_retract_wait_s = param_arm_retr_t_.get();
  c.arm_stale_s = param_arm_stale_t_.get();
  c.backoff_m = param_backoff_d_.get();
  c.backoff_speed_m_s = param_backoff_v_.get();
  c.low_bat_action = param_low_bat_act_.get();
  c.bat_low_thr = param_bat_low_thr_.get();
  c.bat_crit_thr = param_bat_crit_thr_.get();
  c.bat_emergen_thr = param_bat_emrg_thr_.get();
  sm_.setConfig(c);
}

void Commander::Run() {
  if (parameter_update_sub_.updated()) {
    parameter_update_s update;
    parameter_update_sub_.update(&update);
    updateParams();
  }
  const hrt_abstime now = hrt_absolute_time();
  inputs_.now_us = now;

  // Freshness is judged by arrival time: the feeds' own timestamps may lag (vision latency).
  manual_control_setpoint_s manual;
  inputs_.rc_new = manual_sub_.update(&manual);
  if (inputs_.rc_new) {
    commander::ManualInput &m = inputs_.rc;
    m.timestamp_us = now;
    m.valid = manual.valid;
    m.roll = manual.roll;
    m.pitch = manual.pitch;
    m.yaw = manual.yaw;
    m.throttle = manual.throttle;
    m.aux1 = manual.aux1;
    m.aux2 = manual.aux2;
    m.aux3 = manual.aux3;
    m.arm_switch = manual.arm_switch;
  }
  vehicle_local_position_s lpos;
  if (local_pos_sub_.update(&lpos)) {
    inputs_.estimate_timestamp_us = now;
    const bool finite = std::isfinite(lpos.x) && std::isfinite(lpos.y) && std::isfinite(lpos.z);
    const bool vfinite = std::isfinite(lpos.vx) && std::isfinite(lpos.vy) && std::isfinite(lpos.vz);
    inputs_.xy_valid = lpos.xy_valid && finite;
    inputs_.z_valid = lpos.z_valid && finite;
    inputs_.v_xy_valid = lpos.v_xy_valid && vfinite;
    inputs_.v_z_valid = lpos.v_z_valid && vfinite;
    inputs_.dead_reckoning = lpos.dead_reckoning;
    if (finite) inputs_.z = lpos.z;
    if (vfinite) {
      inputs_.vx = lpos.vx;
      inputs_.vy = lpos.vy;
      inputs_.vz = lpos.vz;
    }
  }
  vehicle_odometry_s vision;
  if (vision_sub_.update(&vision)) inputs_.vision_timestamp_us = now;
  offboard_trajectory_setpoint_s offboard;
  if (offboard_sub_.update(&offboard)) inputs_.offboard_timestamp_us = now;
  vehicle_thrust_setpoint_s thrust_sp;
  if (thrust_sp_sub_.update(&thrust_sp)) {
    inputs_.controller_timestamp_us = now;
    inputs_.thrust_z = std::fabs(thrust_sp.xyz[2]);
  }
  sensor_combined_s imu;
  if (imu_sub_.update(&imu)) {
    // The latest sample each cycle, low-passed (tau ~0.3 s): rotor vibration averages out.
    constexpr float kAlpha = 0.067f;
    for (int k = 0; k < 3; ++k) {
      const float a = imu.accelerometer_m_s2[k];
      if (!std::isfinite(a)) continue;
      accel_lp_[k] = accel_lp_init_ ? accel_lp_[k] + kAlpha * (a - accel_lp_[k]) : a;
    }
    accel_lp_init_ = true;
    inputs_.imu_timestamp_us = now;
    inputs_.specific_force_m_s2 = std::sqrt(accel_lp_[0] * accel_lp_[0] + accel_lp_[1] * accel_lp_[1] + accel_lp_[2] * accel_lp_[2]);
    inputs_.rate_rad_s = std::sqrt(imu.gyro_rad[0] * imu.gyro_rad[0] + imu.gyro_rad[1] * imu.gyro_rad[1] + imu.gyro_rad[2] * imu.gyro_rad[2]);
  }
  actuator_motors_s motors;
  if (motors_sub_.update(&motors)) inputs_.actuator_timestamp_us = now;
  failure_detector_status_s failure;
  if (failure_sub_.update(&failure)) {
    inputs_.failed_rotor_mask = failure.motor_failure_mask;
    inputs_.failed_servo_mask = failure.servo_failure_mask;
  }
  vehicle_attitude_s att;
  if (attitude_sub_.update(&att)) {
    const Eigen::Quaterniond q = armmod::quatFrom(att.q);
    if (q.coeffs().allFinite() && q.norm() > 0.5) {
      attitude_ = q.normalized();
      have_attitude_ = true;
    }
  }
  arm_status_s arm;
  if (arm_status_sub_.update(&arm)) {
    inputs_.arm_status_timestamp_us = now;
    inputs_.arm_contact = arm.contact;
    inputs_.arm_contact_force_n = arm.contact_force;
    // The probe's x axis (out of the tip) in NED: tool -> arm base -> body -> NED.
    const Eigen::Quaterniond tool = armmod::quatFrom(arm.ee_q);
    inputs_.approach_axis_valid = false;
    if (have_attitude_ && tool.coeffs().allFinite() && tool.norm() > 0.5) {
      const Eigen::Vector3d axis =
          attitude_ * (arm_geometry_.mount().linear() * (tool.normalized() * Eigen::Vector3d::UnitX()));
      if (axis.allFinite()) {
        for (int k = 0; k < 3; ++k) inputs_.approach_axis[k] = static_cast<float>(axis[k]);
        inputs_.approach_axis_valid = true;
      }
    }
  }
  ft_sensor_wrench_s wrench;
  if (wrench_sub_.update(&wrench)) inputs_.ft_timestamp_us = now;
  ndt_mission_status_s ndt;
  if (ndt_status_sub_.update(&ndt)) {
    inputs_.ndt_timestamp_us = now;
    inputs_.ndt_phase = ndt.phase;
    inputs_.ndt_last_reason = ndt.last_reason;
  }
  battery_status_s battery;
  if (battery_sub_.update(&battery)) {
    inputs_.battery_timestamp_us = now;
    inputs_.battery_remaining = battery.connected ? battery.remaining : NAN;
    inputs_.battery_warning = battery.connected ? battery.warning : 0;
  }

  sm_.update(inputs_);

  vehicle_command_s cmd;
  for (int i = 0; i < 8 && command_sub_.update(&cmd); ++i) {
    if (cmd.command == vehicle_command_s::VEHICLE_CMD_DO_NDT) continue;  // ndt_mission's, not ours
    commander::Command c;
    c.command = cmd.command;
    c.param1 = cmd.param1;
    c.param2 = cmd.param2;
    c.param3 = cmd.param3;
    c.param4 = cmd.param4;
    c.param7 = cmd.param7;
    sm_.command(c);
  }

  // A tilt servo failed in flight: ndt_mission aborts its cycle (safe retract), as if the pilot
  // had; the descent gate then waits for the probe to leave the wall.
  if (sm_.status().ndt_abort_sequence != last_ndt_abort_sequence_) {
    last_ndt_abort_sequence_ = sm_.status().ndt_abort_sequence;
    vehicle_command_s abort{};
    abort.timestamp = now;
    abort.command = vehicle_command_s::VEHICLE_CMD_DO_NDT;
    abort.param1 = vehicle_command_s::NDT_ACTION_ABORT;
    abort.param2 = -1.f;  // keep the point
    abort.param7 = NAN;
    abort.source_component = 1;
    command_pub_.publish(abort);
  }

  for (std::string &text : sm_.takeMessages()) {
    OMNI_INFO("commander: %s", text.c_str());
    recent_.push_back(std::move(text));
    if (recent_.size() > kRecentMessages) recent_.pop_front();
  }
  publish(now);
}

void Commander::publish(hrt_abstime now) {
  const commander::Status &s = sm_.status();
  vehicle_status_s vs{};
  vs.armed_time = s.armed_time_us;
  vs.takeoff_time = s.takeoff_time_us;
  vs.arming_state = s.armed ? vehicle_status_s::ARMING_STATE_ARMED : vehicle_status_s::ARMING_STATE_DISARMED;
  vs.nav_state = static_cast<uint8_t>(s.nav_state);
  vs.nav_state_user_intention = static_cast<uint8_t>(s.user_intention);
  vs.failure_detector_status = s.failure_bits;
  vs.failsafe = s.failsafe;
  vs.rc_signal_lost = s.rc_lost;
  vs.vision_lost = s.vision_lost;
  vs.pre_flight_checks_pass = s.checks_failed == 0;
  vs.landed = s.landed;
  vs.arming_checks_failed = s.checks_failed;
  vs.failsafe_cause = static_cast<uint8_t>(s.failsafe_cause);

  const bool changed = !published_once_ || vs.arming_state != last_status_.arming_state ||
                       vs.nav_state != last_status_.nav_state ||
                       vs.nav_state_user_intention != last_status_.nav_state_user_intention ||
                       vs.failsafe != last_status_.failsafe || vs.rc_signal_lost != last_status_.rc_signal_lost ||
                       vs.vision_lost != last_status_.vision_lost || vs.landed != last_status_.landed ||
                       vs.arming_checks_failed != last_status_.arming_checks_failed ||
                       vs.failure_detector_status != last_status_.failure_detector_status ||
                       vs.failsafe_cause != last_status_.failsafe_cause ||
                       vs.takeoff_time != last_status_.takeoff_time ||
                       s.backoff_sequence != last_backoff_sequence_;
  if (!changed && now - last_publish_ < kPublishInterval) return;

  vs.timestamp = now;
  status_pub_.publish(vs);
  vehicle_control_mode_s mode = controlModeFor(s);
  mode.timestamp = now;
  control_mode_pub_.publish(mode);
  commander_status_s cs{};
  cs.timestamp = now;
  cs.home_z = s.home_z;
  cs.takeoff_z = s.takeoff_z;
  cs.mode_sequence = s.mode_sequence;
  cs.arming_checks_failed = s.checks_failed;
  cs.rc_lost_since = s.rc_lost_since_us;
  cs.nav_state = vs.nav_state;
  cs.user_intention = vs.nav_state_user_intention;
  cs.killed = s.killed;
  cs.offboard_lost = s.offboard_lost;
  cs.estimate_lost = s.estimate_lost;
  cs.backoff_sequence = s.backoff_sequence;
  cs.backoff_offset[0] = s.backoff_offset[0];
  cs.backoff_offset[1] = s.backoff_offset[1];
  cs.backoff_speed = s.backoff_speed_m_s;
  cs.battery_level = static_cast<uint8_t>(s.battery);
  cs.probe_on_wall = s.probe_on_wall;
  commander_status_pub_.publish(cs);
  last_status_ = vs;
  last_backoff_sequence_ = s.backoff_sequence;
  last_publish_ = now;
  published_once_ = true;
}

void Commander::print_status(std::ostream &out) const {
  const commander::Status &s = sm_.status();
  char line[256];
  std::snprintf(line, sizeof(line), "%s%s, nav %s (pilot: %s)%s, %s\n", s.armed ? "armed" : "disarmed",
                s.killed ? " [KILLED]" : "", commander::toString(s.nav_state), commander::toString(s.user_intention),
                s.failsafe ? " FAILSAFE" : "", s.landed ? "landed" : "in air");
  out << line;
  out << "  arming checks: " << commander::describeChecks(s.checks_failed) << '\n';
  std::snprintf(line, sizeof(line), "  RC %s, vision %s, estimate %s, offboard %s\n", s.rc_lost ? "LOST" : "ok",
                s.vision_lost ? "LOST" : "ok", s.estimate_lost ? "LOST" : "ok", s.offboard_lost ? "none" : "ok");
  out << line;
  if (s.failsafe) out << "  failsafe cause: " << commander::toString(s.failsafe_cause) << '\n';
  std::snprintf(line, sizeof(line), "  probe %s, arm chain %s, battery level %d, back-offs %u\n",
                s.probe_on_wall ? "on the wall" : "off the wall", s.arm_chain_lost ? "SILENT" : "ok",
                static_cast<int>(s.battery), static_cast<unsigned>(s.backoff_sequence));
  out << line;
  std::snprintf(line, sizeof(line), "  home z %.2f m, takeoff z %.2f m\n", static_cast<double>(s.home_z),
                static_cast<double>(s.takeoff_z));
  out << line;
  for (const std::string &m : recent_) out << "  > " << m << '\n';
}

int Commander::custom_command(platform::Shell &shell, const platform::Args &args) {
  const std::string &verb = args[1];
  vehicle_command_s cmd{};
  cmd.param7 = NAN;
  const bool force = args.size() > 2 && args[2] == "-f";
  if (verb == "arm" || verb == "disarm") {
    if (args.size() > 3 || (args.size() == 3 && !force)) return shell.usage("commander", verb + " [-f]");
    cmd.command = vehicle_command_s::VEHICLE_CMD_COMPONENT_ARM_DISARM;
    cmd.param1 = verb == "arm" ? 1.f : 0.f;
    cmd.param2 = force ? commander::kForceDisarmMagic : 0.f;
  } else if (verb == "takeoff") {
    cmd.command = vehicle_command_s::VEHICLE_CMD_NAV_TAKEOFF;
    if (args.size() > 3) return shell.usage("commander", "takeoff [altitude_m]");
    if (args.size() == 3) {
      double alt = 0;
      if (!platform::parse_double(args[2], alt)) return shell.usage("commander", "takeoff [altitude_m]");
      cmd.param7 = static_cast<float>(alt);
    }
  } else if (verb == "land") {
    if (args.size() != 2) return shell.usage("commander", "land");
    cmd.command = vehicle_command_s::VEHICLE_CMD_NAV_LAND;
  } else if (verb == "mode") {
    NavState mode;
    if (args.size() != 3 || !commander::parseNavState(args[2], mode)) {
      return shell.usage("commander", "mode position|hold|offboard|takeoff|land");
    }
    cmd.command = vehicle_command_s::VEHICLE_CMD_DO_SET_MODE;
    cmd.param1 = 1.f;  // MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
    switch (mode) {
      case NavState::kPosctl: cmd.param2 = commander::kMainModePosctl; break;
      case NavState::kOffboard: cmd.param2 = commander::kMainModeOffboard; break;
      case NavState::kHold: cmd.param2 = commander::kMainModeAuto; cmd.param3 = commander::kSubModeLoiter; break;
      case NavState::kLand: cmd.param2 = commander::kMainModeAuto; cmd.param3 = commander::kSubModeLand; break;
      default: cmd.param2 = commander::kMainModeAuto; cmd.param3 = commander::kSubModeTakeoff; break;
    }
  } else {
    return -1;
  }
  cmd.timestamp = hrt_absolute_time();
  cmd.source_component = 1;  // the local shell
  command_pub_.publish(cmd);
  shell.out() << "commander: " << verb << " sent (result in `commander status` and the log)\n";
  return 0;
}

}  // namespace omnindt

void register_module_commander(platform::ModuleRegistry &registry, platform::Shell &shell) {
  registry.add(shell, platform::make_module_info<omnindt::Commander>(
                          "commander", "arming, flight modes, failsafes: vehicle_status and vehicle_control_mode",
                          "  arm [-f] | disarm [-f]      publish ARM_DISARM (-f: disarm in flight)\n"
                          "  takeoff [altitude_m]        publish NAV_TAKEOFF (default COM_TKO_ALT)\n"
                          "  land                        publish NAV_LAND\n"
                          "  mode position|hold|offboard|takeoff|land   publish DO_SET_MODE\n"));
}
