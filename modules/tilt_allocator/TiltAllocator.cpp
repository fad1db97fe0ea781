#include "TiltAllocator.hpp"

#include "ulog/log.hpp"

#include <cmath>
#include <cstdio>

namespace omnindt {

using namespace allocation;

TiltAllocator::TiltAllocator() : WorkItem("tilt_allocator", platform::wq_configurations::rate_ctrl) {}

TiltAllocator::~TiltAllocator() { Deinit(); }

std::unique_ptr<TiltAllocator> TiltAllocator::create(platform::Shell &, const platform::Args &, std::string &error) {
  auto module = std::make_unique<TiltAllocator>();
  if (const Status started = module->init(); !started) {
    error = started.error();
    return nullptr;
  }
  return module;
}

Status TiltAllocator::init() {
  if (Status configured = reconfigure(); !configured) return configured;
  if (!thrust_sub_.registerCallback() || !torque_sub_.registerCallback()) {
    return Status::failure("cannot register setpoint callbacks");
  }
  return Status::success();
}

void TiltAllocator::updateParams() {
  ModuleParams::updateParams();
  if (!reconfigure()) {
    OMNI_WARN("tilt_allocator: parameters refused (%s); keeping the previous configuration", config_error_.c_str());
  }
}

Status TiltAllocator::reconfigure() {
  const auto description = description_.describe();
  if (!description) {
    config_error_ = description.error();
    return Status::failure(config_error_);  // the previous configuration (if any) stays in use
  }
  const vehicle::VehicleDescription &d = description.value();
  AllocatorParameters p;
  p.least_tilt_motion = param_ns_tilt_.get();
  p.motor_normalisation = d.motor_mapping == vehicle::MotorMapping::kSpeedLinear ? MotorNormalisation::kSpeedLinear
                                                                                 : MotorNormalisation::kThrustLinear;
  p.torque_priority_weight = param_trq_prio_.get();
  const ConfigureError result = allocator_.configure(d.geometry, p, failed_rotors_);
  if (result != ConfigureError::kOk) {
    config_error_ = toString(result);
    return Status::failure(config_error_);  // the previous configuration (if any) stays in use
  }
  config_error_.clear();
  scale_ = d.wrench_scale;
  if (Status monitor = configureMonitor(); !monitor) {
    OMNI_WARN("tilt_allocator: servo monitor parameters refused (%s); keeping the previous ones", monitor.error().c_str());
  }
  return Status::success();
}

Status TiltAllocator::configureMonitor() {
  const AirframeGeometry &g = allocator_.geometry();
  std::array<ServoUnitModel, kMaxTiltUnits> units{};
  for (int j = 0; j < g.unit_count; ++j) {
    units[static_cast<size_t>(j)] = ServoUnitModel{g.units[j].rate_limit_rad_s, g.units[j].angle_min_rad, g.units[j].angle_max_rad};
  }
  ServoMonitorConfig c;
  c.error_max_rad = param_srv_err_max_.get();
  c.error_time_s = param_srv_err_t_.get();
  c.feedback_timeout_s = param_srv_fb_tmo_.get();
  c.time_constant_s = param_srv_tau_.get();
  return monitor_.configure(c, g.unit_count, units);
}

void TiltAllocator::monitorServos(hrt_abstime now) {
  actuator_servos_status_s fb;
  while (servo_feedback_sub_.update(&fb)) {
    std::array<double, kMaxTiltUnits> measured{};
    for (int j = 0; j < kMaxTiltUnits; ++j) measured[static_cast<size_t>(j)] = static_cast<double>(fb.angle[j]);
    monitor_.measurement(now, fb.timestamp, fb.timestamp_sample, measured);
  }
  monitor_.update(now);
  // A unit that does not follow its command is held where it is measured to be: a thrust
  // source of known direction. A silent one keeps being commanded (nothing says where it is).
  const uint16_t stuck = monitor_.stuckMask();
  for (int j = 0; j < allocator_.effectiveness().unit_count; ++j) {
    if (!((stuck >> j) & 1u)) continue;
    const double angle = monitor_.measuredAngle(j);
    if (std::isfinite(angle)) state_.fixed_angle_rad[static_cast<size_t>(j)] = angle;
    if (!((state_.fixed_units >> j) & 1u)) {
      state_.fixed_units = static_cast<uint16_t>(state_.fixed_units | (1u << j));
      OMNI_ERR("tilt_allocator: tilt servo %d failed (%s, error %.3f rad): held at its measured %.3f rad", j,
               toString(monitor_.health(j)), monitor_.error(j), state_.fixed_angle_rad[static_cast<size_t>(j)]);
    }
  }
  const uint16_t failed = monitor_.failedMask();
  if (failed != published_servo_mask_) {
    for (int j = 0; j < kMaxTiltUnits; ++j) {
      if (((failed & ~published_servo_mask_) >> j) & 1u && monitor_.health(j) == ServoHealth::kSilent) {
        OMNI_ERR("tilt_allocator: tilt servo %d feedback silent > %.2f s: reported failed", j,
                 monitor_.config().feedback_timeout_s);
      }
    }
    failure_detector_status_s f = failure_;  // the rotor detector's bits stay
    f.timestamp = now;
    f.servo_failure_mask = static_cast<uint8_t>(failed);
    failure_pub_.publish(f);
    published_servo_mask_ = failed;
  }
}

void TiltAllocator::Run() {
  if (parameter_update_sub_.updated()) {
    parameter_update_s update;
    parameter_update_sub_.update(&update);
    updateParams();
  }
  if (failure_sub_.update(&failure_) && failure_.motor_failure_mask != failed_rotors_) {
    failed_rotors_ = failure_.motor_failure_mask;
    (void)reconfigure();  // a refusal keeps the previous allocator and shows in print_status
  }
  // The rotor detector does not know the servo bits: publish ours again if it dropped them.
  if (failure_.servo_failure_mask != published_servo_mask_) published_servo_mask_ = failure_.servo_failure_mask;
  monitorServos(hrt_absolute_time());

  // One allocation per setpoint pair: thrust and torque computed from the same estimate carry
  // the same timestamp_sample. Runs on either callback; whichever half comes first waits for
  // the other, so the order of the controller's two publishes does not matter and a mixed pair
  // (new thrust, old torque) is never allocated.
  const bool new_thrust = thrust_sub_.update(&thrust_sp_);
  const bool new_torque = torque_sub_.update(&torque_sp_);
  if (!new_thrust && !new_torque) {
    return;
  }
  if (!isNewPair(thrust_sp_, torque_sp_)) {
    ++unpaired_;
    return;
  }
  const hrt_abstime sample = thrust_sp_.timestamp_sample;
  have_pair_ = true;
  last_pair_sample_ = sample;
  // dt for the servo rate limit: from the setpoints' sample times, bounded so that a gap
  // (first cycle, a pause) never allows a jump larger than 20 ms of motion.
  double dt = last_sample_ > 0 && sample > last_sample_ ? static_cast<double>(sample - last_sample_) * 1e-6 : 0.0025;
  dt = std::clamp(dt, 0.0005, 0.02);

  const Eigen::Vector3d thrust(thrust_sp_.xyz[0], thrust_sp_.xyz[1], thrust_sp_.xyz[2]);
  const Eigen::Vector3d torque(torque_sp_.xyz[0], torque_sp_.xyz[1], torque_sp_.xyz[2]);
  // Inf would be clamped to full scale by the normalisation: reject it here, like NaN.
  const bool finite = thrust.allFinite() && torque.allFinite();
  const Vector6d wrench = wrenchFromNormalised(thrust, torque, scale_);

  const hrt_abstime begin = platform::wall_time_us();
  AllocatorOutput out;
  const AllocationError result =
      finite ? allocator_.allocate(wrench, dt, state_, out) : AllocationError::kNonFiniteSetpoint;
  compute_time_us_ = static_cast<float>(platform::wall_time_us() - begin);
  if (result != AllocationError::kOk) {
    ++rejected_;
    rejected_perf_.count();
    last_rejected_ = true;
    if (have_output_) {
      publish(sample);  // the last valid outputs stay
    }
    return;
  }
  last_rejected_ = false;
  output_ = out;
  monitor_.command(hrt_absolute_time(), out.unit_angle_rad);
  wrench_sp_ = wrench;
  have_output_ = true;
  last_sample_ = sample;
  publish(sample);
}

bool TiltAllocator::isNewPair(const vehicle_thrust_setpoint_s &thrust, const vehicle_torque_setpoint_s &torque) const {
  const bool both_received = thrust.timestamp != 0 && torque.timestamp != 0;
  const bool same_sample = thrust.timestamp_sample == torque.timestamp_sample;
  return both_received && same_sample && (!have_pair_ || thrust.timestamp_sample > last_pair_sample_);
}

void TiltAllocator::publish(hrt_abstime timestamp_sample) {
  const hrt_abstime now = hrt_absolute_time();
  const Effectiveness &eff = allocator_.effectiveness();

  actuator_motors_s motors{};
  motors.timestamp = now;
  motors.timestamp_sample = timestamp_sample;
  for (int i = 0; i < actuator_motors_s::NUM_CONTROLS; ++i) {
    motors.control[i] = i < eff.rotor_count ? static_cast<float>(output_.motor_command[static_cast<size_t>(i)]) : NAN;
  }
  motors_pub_.publish(motors);

  actuator_servos_s servos{};
  servos.timestamp = now;
  servos.timestamp_sample = timestamp_sample;
  for (int j = 0; j < actuator_servos_s::NUM_CONTROLS; ++j) {
    servos.control[j] = j < eff.unit_count ? static_cast<float>(output_.servo_command[static_cast<size_t>(j)]) : NAN;
  }
  servos_pub_.publish(servos);

  tilt_allocator_status_s status{};
  status.timestamp = now;
  status.timestamp_sample = timestamp_sample;
  for (int k = 0; k < 6; ++k) {
    status.wrench_setpoint[k] = static_cast<float>(wrench_sp_(k));
    status.wrench_achieved[k] = static_cast<float>(output_.achieved_wrench(k));
    status.wrench_unallocated[k] = static_cast<float>(output_.unallocated_wrench(k));
  }
  for (int j = 0; j < 8; ++j) {
    status.unit_thrust[j] = j < eff.unit_count ? static_cast<float>(output_.unit_thrust_n[static_cast<size_t>(j)]) : 0.f;
    status.unit_angle[j] = j < eff.unit_count ? static_cast<float>(output_.unit_angle_rad[static_cast<size_t>(j)]) : 0.f;
  }
  for (int i = 0; i < 12; ++i) {
    status.rotor_thrust[i] = i < eff.rotor_count ? static_cast<float>(output_.rotor_thrust_n[static_cast<size_t>(i)]) : 0.f;
  }
  status.compute_time_us = compute_time_us_;
  status.rejected_count = rejected_;
  status.motor_saturated_upper = static_cast<uint16_t>(output_.motor_saturated_upper);
  status.motor_saturated_lower = static_cast<uint16_t>(output_.motor_saturated_lower);
  status.failed_rotor_mask = static_cast<uint16_t>(failed_rotors_);
  status.servo_saturated_angle = static_cast<uint8_t>(output_.servo_saturated_angle);
  status.servo_saturated_rate = static_cast<uint8_t>(output_.servo_saturated_rate);
  status.unit_count = static_cast<uint8_t>(eff.unit_count);
  const double torque_err = output_.unallocated_wrench.tail<3>().norm();
  const double force_err = output_.unallocated_wrench.head<3>().norm();
  status.torque_achieved = torque_err <= 1e-6 * (1.0 + wrench_sp_.tail<3>().norm());
  status.force_achieved = force_err <= 1e-6 * (1.0 + wrench_sp_.head<3>().norm());
  status.setpoint_rejected = last_rejected_;
  status.servo_failed_mask = static_cast<uint8_t>(monitor_.failedMask());
  status.servo_silent_mask = static_cast<uint8_t>(monitor_.silentMask());
  for (int j = 0; j < 8; ++j) status.servo_angle_error[j] = static_cast<float>(monitor_.error(j));
  status_pub_.publish(status);
}

void TiltAllocator::print_status(std::ostream &out) const {
  const Effectiveness &eff = allocator_.effectiveness();
  char line[256];
  std::snprintf(line, sizeof(line),
                "%d rotors on %d tilt units, null space %d, failed mask 0x%x, %u rejected, %u half pairs waited%s%s\n",
                eff.rotor_count, eff.unit_count, allocator_.nullSpaceDimension(), failed_rotors_, rejected_, unpaired_,
                config_error_.empty() ? "" : ", last parameter error: ", config_error_.c_str());
  out << line;
  std::snprintf(line, sizeof(line), "  setpoint   [%7.2f %7.2f %7.2f | %6.3f %6.3f %6.3f]\n  unallocated[%7.3f %7.3f %7.3f | %6.3f %6.3f %6.3f]\n",
                wrench_sp_(0), wrench_sp_(1), wrench_sp_(2), wrench_sp_(3), wrench_sp_(4), wrench_sp_(5),
                output_.unallocated_wrench(0), output_.unallocated_wrench(1), output_.unallocated_wrench(2),
                output_.unallocated_wrench(3), output_.unallocated_wrench(4), output_.unallocated_wrench(5));
  out << line;
  for (int j = 0; j < eff.unit_count; ++j) {
    std::snprintf(line, sizeof(line), "  unit %d: thrust %6.2f N, angle %7.3f rad, servo %s (error %.3f rad)%s\n", j,
                  output_.unit_thrust_n[static_cast<size_t>(j)], output_.unit_angle_rad[static_cast<size_t>(j)],
                  toString(monitor_.health(j)), monitor_.error(j), (state_.fixed_units >> j) & 1u ? ", HELD" : "");
    out << line;
  }
}

}  // namespace omnindt

void register_module_tilt_allocator(platform::ModuleRegistry &registry, platform::Shell &shell) {
  registry.add(shell, platform::make_module_info<omnindt::TiltAllocator>(
                          "tilt_allocator", "wrench setpoint -> rotor thrusts and tilt servo angles", ""));
}
