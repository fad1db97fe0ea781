#include "Simulator.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "ulog/log.hpp"

namespace omnindt {

Simulator::Simulator() : WorkItem("simulator", platform::wq_configurations::sim) {}

Simulator::~Simulator() { Deinit(); }

std::unique_ptr<Simulator> Simulator::create(platform::Shell &, const platform::Args &, std::string &error) {
  auto module = std::make_unique<Simulator>();
  if (const Status started = module->init(); !started) {
    error = started.error();
    return nullptr;
  }
  return module;
}

Status Simulator::init() {
  const auto description = description_.describe();
  if (!description) return Status::failure(description.error());
  const auto seed = static_cast<uint64_t>(param_seed_.get());
  auto d = [](float f) { return static_cast<double>(f); };
  sim::PlantErrors errors;
  errors.thrust_coefficient = d(param_kf_err_.get());
  errors.thrust_coefficient_spread = d(param_kf_spread_.get());
  errors.mass = d(param_mass_err_.get());
  errors.com_offset_m = Eigen::Vector3d(d(param_com_x_.get()), d(param_com_y_.get()), d(param_com_z_.get()));
  errors.inertia = d(param_i_err_.get());
  errors.servo_time_constant_s = d(param_srv_tau_.get());
  errors.servo_backlash_rad = d(param_srv_blash_.get());
  errors.seed = seed;
  const auto plant = sim::plantFromDescription(description.value(), errors);
  if (!plant) return Status::failure(plant.error());
  const sim::VehicleParams &vp = plant.value();
  sim::WindParams wind;
  wind.mean_m_s = Eigen::Vector3d(param_wind_n_.get(), param_wind_e_.get(), 0.0);
  const double turb = param_wind_turb_.get();
  wind.turbulence_sigma_m_s = Eigen::Vector3d(turb, turb, 0.5 * turb);
  if (param_gust_t_.get() >= 0.f) {
    sim::Gust gust;
    gust.start_s = param_gust_t_.get();
    gust.duration_s = param_gust_dur_.get();
    gust.velocity_m_s = Eigen::Vector3d(param_gust_n_.get(), param_gust_e_.get(), 0.0);
    wind.gusts.push_back(gust);
  }
  wind.seed = seed * 3 + 1;
  sim::ImuParams ip;
  ip.rate_hz = param_imu_rate_.get();
  ip.seed = seed * 3 + 2;
  ip.gravity_m_s2 = vp.gravity_m_s2;
  ip.vibration.accel_m_s2 = d(param_vib_acc_.get());
  ip.vibration.gyro_rad_s = d(param_vib_gyr_.get());
  ip.vibration.max_speed_rad_s = vp.rotors[0].max_speed_rad_s;
  for (int i = 0; i < sim::kRotorCount; ++i) {
    const int unit = vp.rotors[static_cast<size_t>(i)].tilt_unit;
    ip.vibration.unit[static_cast<size_t>(i)] = unit;
    ip.vibration.tilt_axis[static_cast<size_t>(i)] = vp.units[static_cast<size_t>(unit)].tilt_axis;
  }
  sim::VisualOdometryParams vio;
  vio.rate_hz = param_vio_rate_.get();
  vio.latency_s = param_vio_lat_.get();
  vio.position_sigma_m = param_vio_noise_.get();
  vio.attitude_sigma_rad = param_vio_noise_.get();
  if (param_vio_drop_t_.get() >= 0.f) {
    vio.dropouts.push_back({param_vio_drop_t_.get(), param_vio_drop_t_.get() + param_vio_drop_d_.get()});
  }
  vio.seed = seed * 3 + 3;
  try {
    model_ = std::make_unique<sim::VehicleModel>(vp, wind);
  } catch (const std::exception &e) {
    return Status::failure(e.what());
  }
  model_->reset(model_->restingState());
  imu_ = std::make_unique<sim::ImuModel>(ip);
  vio_ = std::make_unique<sim::VisualOdometryModel>(vio);
  if (param_srv_fb_rate_.get() > 0.f) {
    sim::ServoFeedbackParams fb;
    fb.rate_hz = d(param_srv_fb_rate_.get());
    fb.latency_s = d(param_srv_fb_lat_.get());
    fb.noise_sigma_rad = d(param_srv_fb_noise_.get());
    fb.quantisation_rad = d(param_srv_fb_res_.get());
    fb.seed = seed * 3 + 4;
    servo_feedback_ = std::make_unique<sim::ServoFeedbackModel>(fb);
  }
  gt_period_us_ = static_cast<hrt_abstime>(1e6 / static_cast<double>(param_gt_rate_.get()));
  t0_ = hrt_absolute_time();
  ScheduleOnInterval(kStepUs);
  return Status::success();
}

bool Simulator::setRotorFailed(int rotor, bool failed) {
  if (rotor < 0 || rotor >= sim::kRotorCount) {
    return false;
  }
  const auto bit = static_cast<uint16_t>(1u << rotor);
  failed_rotors_ = failed ? static_cast<uint16_t>(failed_rotors_ | bit) : static_cast<uint16_t>(failed_rotors_ & ~bit);
  failure_detector_status_s f{};
  failure_sub_.copy(&f);  // keep what other failure detectors set: only the motor fields are the simulator's
  f.timestamp = hrt_absolute_time();
  f.fd_motor = failed_rotors_ != 0;
  f.motor_failure_mask = failed_rotors_;
  failure_pub_.publish(f);
  return true;
}

void Simulator::Run() {
  vehicle_control_mode_s mode;
  if (control_mode_sub_.update(&mode)) {
    armed_ = mode.flag_armed && !mode.flag_control_termination_enabled;
  }
  const hrt_abstime now = hrt_absolute_time();
  if (motors_sub_.update(&motors_)) motors_received_at_ = now;
  servos_sub_.update(&servos_);
  // An ESC that gets no command for kEscSignalTimeout stops its motor (signal loss), as real
  // ESCs do: a stopped or hung allocator must not leave the rotors at their last command.
  const bool esc_signal = motors_received_at_ != 0 && now - motors_received_at_ <= kEscSignalTimeout;
  if (armed_ && motors_received_at_ != 0 && !esc_signal && !esc_signal_lost_) {
    OMNI_WARN("simulator: no actuator_motors for %.0f ms: the ESCs stop the motors (signal loss)",
              static_cast<double>(kEscSignalTimeout) * 1e-3);
  }
  esc_signal_lost_ = motors_received_at_ != 0 && !esc_signal;

  // The ESCs and servos: stopped unless armed; a failed rotor produces nothing.
  sim::ActuatorCommand cmd;
  for (int i = 0; i < sim::kRotorCount; ++i) {
    const bool running = armed_ && !(failed_rotors_ & (1u << i)) && motors_.timestamp != 0 && esc_signal;
    cmd.motors[static_cast<size_t>(i)] = running ? static_cast<double>(motors_.control[i]) : std::numeric_limits<double>::quiet_NaN();
  }
  for (int j = 0; j < sim::kTiltUnitCount; ++j) {
    const float s = servos_.control[j];
    cmd.servos[static_cast<size_t>(j)] = servos_.timestamp != 0 && std::isfinite(s) ? static_cast<double>(s) : 0.0;
  }
  if (push_until_ != 0 && hrt_absolute_time() >= push_until_) {
    model_->clearExternalWrench(kPushSlot);
    push_until_ = 0;
  }
  // SITL arm (arm_sim steps the arm over the same interval, from the state this step starts
  // from): contact, link and carriage motion as a wrench at the arm base, and the arm and
  // battery-carriage masses at their current CoM (their weights act there). Without arm_sim the
  // vehicle is one rigid body of the described mass.
  sim_arm_body_load_s arm;
  if (arm_load_sub_.update(&arm)) {
    auto v3 = [](const float *f) { return Eigen::Vector3f(f[0], f[1], f[2]).cast<double>().eval(); };
    sim::ExternalWrench w;
    w.force_n = v3(arm.force);
    w.torque_nm = v3(arm.torque);
    w.point_body_m = v3(arm.point);
    w.frame = sim::WrenchFrame::kBody;
    model_->setExternalWrench(kArmSlot, w);
    sim::AttachedBody a{static_cast<double>(arm.arm_mass), v3(arm.arm_com), Eigen::Matrix3d::Zero()};
    for (int i = 0; i < 9; ++i) a.inertia_com_kg_m2(i / 3, i % 3) = static_cast<double>(arm.arm_inertia[i]);
    // The arm and the batteries are part of the described vehicle: moving parts.
    model_->setMovingPart(kArmSlot, a);
    model_->setMovingPart(kArmSlot + 1, sim::AttachedBody{static_cast<double>(arm.carriage_mass), v3(arm.carriage_com), Eigen::Matrix3d::Zero()});
  }
  model_->step(cmd);
  ++steps_;

  const sim::VehicleTruth &truth = model_->truth();
  sim::ImuSample imu;
  if (imu_->update(truth, imu)) {
    publishImu(imu);
  }
  sim::OdometrySample odom;
  while (vio_->update(truth, odom)) {
    publishVision(odom);
  }
  publishServoFeedback();
  if (truth.time_us + t0_ >= next_gt_) {
    publishGroundTruth();
    next_gt_ = truth.time_us + t0_ + gt_period_us_;
  }
  updateBattery(truth.time_us + t0_);
}

void Simulator::updateBattery(hrt_abstime now) {
  if (battery_last_ == 0) battery_ = static_cast<double>(param_bat_start_.get());
  if (armed_ && battery_last_ != 0) {
    battery_ -= static_cast<double>(now - battery_last_) * 1e-6 / std::max(10.0, static_cast<double>(param_bat_t_.get()));
    battery_ = std::max(0.0, battery_);
  }
  battery_last_ = now;
  if (now < next_battery_) return;
  next_battery_ = now + 100_ms;
  battery_status_s b{};
  b.timestamp = now;
  b.connected = true;
  b.voltage_v = static_cast<float>(13.6 + 3.2 * battery_);  // 4S, roughly linear in the usable range
  b.current_a = -1.f;
  b.discharged_mah = -1.f;
  b.remaining = static_cast<float>(battery_);
  b.warning = battery_ < 0.03   ? battery_status_s::BATTERY_WARNING_EMERGENCY
              : battery_ < 0.07 ? battery_status_s::BATTERY_WARNING_CRITICAL
              : battery_ < 0.15 ? battery_status_s::BATTERY_WARNING_LOW
                                : battery_status_s::BATTERY_WARNING_NONE;
  battery_pub_.publish(b);
}

void Simulator::publishImu(const sim::ImuSample &s) {
  sensor_combined_s m{};
  m.timestamp = t0_ + s.timestamp_us;
  for (int k = 0; k < 3; ++k) {
    m.gyro_rad[k] = static_cast<float>(s.gyro_rad_s(k));
    m.accelerometer_m_s2[k] = static_cast<float>(s.accel_m_s2(k));
  }
  m.gyro_integral_dt = static_cast<uint32_t>(s.dt_s * 1e6);
  m.accelerometer_integral_dt = m.gyro_integral_dt;
  m.accelerometer_timestamp_relative = 0;
  imu_pub_.publish(m);
}

void Simulator::publishVision(const sim::OdometrySample &s) {
  vehicle_odometry_s m{};
  m.timestamp = t0_ + s.timestamp_us;
  m.timestamp_sample = t0_ + s.timestamp_sample_us;
  m.pose_frame = vehicle_odometry_s::POSE_FRAME_NED;
  m.velocity_frame = vehicle_odometry_s::VELOCITY_FRAME_NED;
  for (int k = 0; k < 3; ++k) {
    m.position[k] = static_cast<float>(s.position_ned_m(k) + vision_offset_(k));
    m.velocity[k] = static_cast<float>(s.velocity_ned_m_s(k));
    m.angular_velocity[k] = static_cast<float>(s.angular_velocity_body_rad_s(k));
    m.position_variance[k] = static_cast<float>(s.position_variance(k));
    m.orientation_variance[k] = static_cast<float>(s.orientation_variance(k));
    m.velocity_variance[k] = static_cast<float>(s.velocity_variance(k));
  }
  m.q[0] = static_cast<float>(s.attitude.w());
  m.q[1] = static_cast<float>(s.attitude.x());
  m.q[2] = static_cast<float>(s.attitude.y());
  m.q[3] = static_cast<float>(s.attitude.z());
  m.quality = 100;
  m.reset_counter = vision_reset_counter_;
  vio_pub_.publish(m);
}

void Simulator::publishServoFeedback() {
  if (!servo_feedback_) return;
  const sim::VehicleTruth &truth = model_->truth();
  sim::ServoFeedbackSample s;
  if (!servo_feedback_->update(truth.time_us, truth.tilt_angle_rad, s)) return;
  actuator_servos_status_s m{};
  m.timestamp = t0_ + s.timestamp_us;
  m.timestamp_sample = t0_ + s.timestamp_sample_us;
  for (int j = 0; j < actuator_servos_status_s::NUM_CONTROLS; ++j) {
    m.angle[j] = j < sim::kTiltUnitCount ? static_cast<float>(s.angle_rad[static_cast<size_t>(j)]) : NAN;
  }
  servo_feedback_pub_.publish(m);
}

void Simulator::publishGroundTruth() {
  const sim::VehicleTruth &t = model_->truth();
  const hrt_abstime now = t0_ + t.time_us;
  const Eigen::Vector3d &p = t.body.position_m, &v = t.body.velocity_m_s, &a = t.acceleration_ned_m_s2;
  const Eigen::Quaterniond &q = t.body.attitude;

  vehicle_odometry_s o{};
  o.timestamp = o.timestamp_sample = now;
  o.pose_frame = vehicle_odometry_s::POSE_FRAME_NED;
  o.velocity_frame = vehicle_odometry_s::VELOCITY_FRAME_NED;
  for (int k = 0; k < 3; ++k) {
    o.position[k] = static_cast<float>(p(k));
    o.velocity[k] = static_cast<float>(v(k));
    o.angular_velocity[k] = static_cast<float>(t.body.angular_velocity_rad_s(k));
  }
  o.q[0] = static_cast<float>(q.w());
  o.q[1] = static_cast<float>(q.x());
  o.q[2] = static_cast<float>(q.y());
  o.q[3] = static_cast<float>(q.z());
  o.quality = 100;
  gt_odom_pub_.publish(o);

  vehicle_attitude_s att{};
  att.timestamp = att.timestamp_sample = now;
  for (int k = 0; k < 4; ++k) att.q[k] = o.q[k];
  gt_att_pub_.publish(att);

  vehicle_local_position_s lp{};
  lp.timestamp = lp.timestamp_sample = now;
  lp.xy_valid = lp.z_valid = lp.v_xy_valid = lp.v_z_valid = true;
  lp.x = static_cast<float>(p.x());
  lp.y = static_cast<float>(p.y());
  lp.z = static_cast<float>(p.z());
  lp.vx = static_cast<float>(v.x());
  lp.vy = static_cast<float>(v.y());
  lp.vz = static_cast<float>(v.z());
  lp.ax = static_cast<float>(a.x());
  lp.ay = static_cast<float>(a.y());
  lp.az = static_cast<float>(a.z());
  const Eigen::Vector3d fwd = q * Eigen::Vector3d::UnitX();
  lp.heading = static_cast<float>(std::atan2(fwd.y(), fwd.x()));
  gt_lpos_pub_.publish(lp);

  wind_s w{};
  w.timestamp = w.timestamp_sample = now;
  w.windspeed_north = static_cast<float>(t.wind_ned_m_s.x());
  w.windspeed_east = static_cast<float>(t.wind_ned_m_s.y());
  w.source = wind_s::SOURCE_TRUTH;
  gt_wind_pub_.publish(w);
}

int Simulator::custom_command(platform::Shell &shell, const platform::Args &args) {
  if (args[1] == "vision_jump") {
    // The companion's SLAM re-localises: its frame jumps and it says so (reset_counter).
    // Bounded so that the offset position still fits vehicle_odometry's float32.
    double d[3] = {0, 0, 0};
    const char *usage = "simulator vision_jump <dn> <de> <dd>   (m, each within +-1000)";
    if (args.size() != 5) return shell.usage("simulator", usage);
    for (int k = 0; k < 3; ++k) {
      const Expected<double> v = platform::parse_double_in(args[2 + k], -1000.0, 1000.0);
      if (!v) {
        shell.out() << "simulator: " << v.error() << '\n';
        return shell.usage("simulator", usage);
      }
      d[k] = v.value();
    }
    vision_offset_ += Eigen::Vector3d(d[0], d[1], d[2]);
    ++vision_reset_counter_;
    return 0;
  }
  if (args[1] == "push") {
    // A world-frame force at the body origin for a while: a test disturbance (wind on a panel,
    // a bump). Slot 3 is reserved for it; the arm uses the others.
    double f[3] = {0, 0, 0}, seconds = 0;
    const char *usage = "simulator push <fn> <fe> <fd> <seconds>   (N, world NED, each |f| <= 500; 0 .. 1e6 s, 0 = until cleared)";
    if (args.size() != 6) return shell.usage("simulator", usage);
    for (int k = 0; k < 4; ++k) {
      const Expected<double> v =
          k < 3 ? platform::parse_double_in(args[2 + k], -500.0, 500.0) : platform::parse_double_in(args[5], 0.0, 1e6);
      if (!v) {
        shell.out() << "simulator: " << v.error() << '\n';
        return shell.usage("simulator", usage);
      }
      (k < 3 ? f[k] : seconds) = v.value();
    }
    sim::ExternalWrench w;
    w.force_n = Eigen::Vector3d(f[0], f[1], f[2]);
    w.frame = sim::WrenchFrame::kWorld;
    model_->setExternalWrench(kPushSlot, w);
    push_until_ = seconds > 0 ? hrt_absolute_time() + static_cast<hrt_abstime>(seconds * 1e6) : 0;
    return 0;
  }
  if (args[1] == "battery") {
    const char *usage = "simulator battery <remaining 0..1>";
    if (args.size() != 3) return shell.usage("simulator", usage);
    const Expected<double> remaining = platform::parse_double_in(args[2], 0.0, 1.0);
    if (!remaining) {
      shell.out() << "simulator: " << remaining.error() << '\n';
      return shell.usage("simulator", usage);
    }
    battery_ = remaining.value();
    if (battery_last_ == 0) battery_last_ = hrt_absolute_time();  // keep it over the boot value
    return 0;
  }
  if (args[1] == "servo") return servoCommand(shell, args);
  if (args[1] == "gust") return gustCommand(shell, args);
  if (args[1] == "vision") return visionCommand(shell, args);
  if (args[1] == "fail" || args[1] == "repair") {
    const char *usage = "simulator fail|repair <rotor 0..7>";
    if (args.size() != 3) return shell.usage("simulator", usage);
    const Expected<long long> rotor = platform::parse_int_in(args[2], 0, sim::kRotorCount - 1);
    if (!rotor) {
      shell.out() << "simulator: " << rotor.error() << '\n';
      return shell.usage("simulator", usage);
    }
    setRotorFailed(static_cast<int>(rotor.value()), args[1] == "fail");
    return 0;
  }
  return -1;
}

namespace {
// Reads args[first..] as numbers in [min, max]; prints the reason and returns false on the first bad one.
bool parseAll(platform::Shell &shell, const platform::Args &args, size_t first, double min, double max, double *out,
              size_t count) {
  for (size_t k = 0; k < count; ++k) {
    const Expected<double> v = platform::parse_double_in(args[first + k], min, max);
    if (!v) {
      shell.out() << "simulator: " << v.error() << '\n';
      return false;
    }
    out[k] = v.value();
  }
  return true;
}
}  // namespace

int Simulator::servoCommand(platform::Shell &shell, const platform::Args &args) {
  // A seized tilt servo: the unit keeps the angle it has now, whatever the allocator commands.
  // `servo feedback off|on`: the servos' angle reports stop (a dead bus) / resume.
  const char *usage = "simulator servo stuck|free <unit 0..3> | servo feedback off|on";
  if (args.size() == 4 && args[2] == "feedback" && (args[3] == "off" || args[3] == "on")) {
    if (!servo_feedback_) {
      shell.out() << "simulator: no servo feedback (SIM_SRV_FB_RATE 0)\n";
      return 1;
    }
    servo_feedback_->setSilent(args[3] == "off");
    if (args[3] == "off") {
      OMNI_WARN("simulator: fault: tilt servo feedback silent");
    } else {
      OMNI_INFO("simulator: tilt servo feedback back");
    }
    return 0;
  }
  if (args.size() != 4 || (args[2] != "stuck" && args[2] != "free")) return shell.usage("simulator", usage);
  const Expected<long long> unit = platform::parse_int_in(args[3], 0, sim::kTiltUnitCount - 1);
  if (!unit) {
    shell.out() << "simulator: " << unit.error() << '\n';
    return shell.usage("simulator", usage);
  }
  const int u = static_cast<int>(unit.value());
  model_->setServoStuck(u, args[2] == "stuck");
  if (args[2] == "stuck") {
    OMNI_WARN("simulator: fault: tilt servo %d stuck at %.3f rad", u, model_->truth().tilt_angle_rad[static_cast<size_t>(u)]);
  } else {
    OMNI_INFO("simulator: tilt servo %d free", u);
  }
  return 0;
}

int Simulator::gustCommand(platform::Shell &shell, const platform::Args &args) {
  // A horizontal gust from now on top of SIM_WIND_* (0.25 s cosine ramps), e.g. beyond what the
  // vehicle can hold (its thrust margin holds ~8 m/s of side wind at the reference mass).
  const char *usage = "simulator gust <vn> <ve> <seconds>   (m/s, world NED, each within +-50; 0.1 .. 1e6 s)";
  if (args.size() != 5) return shell.usage("simulator", usage);
  double v[2] = {0, 0}, seconds = 0;
  if (!parseAll(shell, args, 2, -50.0, 50.0, v, 2) || !parseAll(shell, args, 4, 0.1, 1e6, &seconds, 1)) {
    return shell.usage("simulator", usage);
  }
  sim::Gust gust;
  gust.start_s = static_cast<double>(model_->timeUs()) * 1e-6;
  gust.duration_s = seconds;
  gust.velocity_m_s = Eigen::Vector3d(v[0], v[1], 0.0);
  if (!model_->addGust(gust)) {
    shell.out() << "simulator: gust refused\n";
    return 1;
  }
  OMNI_WARN("simulator: fault: gust (%.1f, %.1f) m/s for %.1f s", v[0], v[1], seconds);
  return 0;
}

int Simulator::visionCommand(platform::Shell &shell, const platform::Args &args) {
  // The companion's SLAM loses track (no vehicle_visual_odometry) for a while or until `vision on`.
  const char *usage = "simulator vision off [seconds] | vision on   (0.01 .. 1e6 s; no time: until on)";
  const double now_s = static_cast<double>(model_->timeUs()) * 1e-6;
  if (args.size() == 3 && args[2] == "on") {
    vio_->endDropoutsAt(now_s);
    OMNI_INFO("simulator: vision back");
    return 0;
  }
  if ((args.size() != 3 && args.size() != 4) || args[2] != "off") return shell.usage("simulator", usage);
  double seconds = std::numeric_limits<double>::infinity();
  if (args.size() == 4 && !parseAll(shell, args, 3, 0.01, 1e6, &seconds, 1)) return shell.usage("simulator", usage);
  vio_->addDropout(sim::DropoutWindow{now_s, now_s + seconds});
  OMNI_WARN("simulator: fault: vision lost%s", std::isfinite(seconds) ? " for a while" : "");
  return 0;
}

void Simulator::print_status(std::ostream &out) const {
  const sim::VehicleTruth &t = model_->truth();
  char line[256];
  std::snprintf(line, sizeof(line),
                "t = %.3f s, %llu steps, %s, position NED (%.3f, %.3f, %.3f) m, velocity (%.3f, %.3f, %.3f) m/s, "
                "%d feet on ground, failed rotors 0x%x, stuck servos 0x%x, vision %s\n",
                static_cast<double>(t.time_us) * 1e-6, static_cast<unsigned long long>(steps_),
                armed_ ? "armed" : "disarmed", t.body.position_m.x(), t.body.position_m.y(), t.body.position_m.z(),
                t.body.velocity_m_s.x(), t.body.velocity_m_s.y(), t.body.velocity_m_s.z(), t.gear_contacts,
                failed_rotors_, stuckServos(), vio_->inDropout() ? "lost" : "ok");
  out << line;
}

}  // namespace omnindt

void register_module_simulator(platform::ModuleRegistry &registry, platform::Shell &shell) {
  registry.add(shell, platform::make_module_info<omnindt::Simulator>(
                          "simulator", "SITL dynamics, sensors and ground truth (owns lockstep time)",
                          "  fail <rotor>    stop a rotor and report it failed\n  repair <rotor>  undo it\n"
                          "  push <fn> <fe> <fd> <s>  apply a world-frame force (N) for s seconds\n"
                          "  vision_jump <dn> <de> <dd>  shift the vision frame (m) and count a reset\n"
                          "  battery <fraction>  set the simulated battery's remaining charge\n"
                          "  servo stuck|free <unit>  seize a tilt servo at its current angle / free it\n"
                          "  servo feedback off|on  the tilt servos' angle reports stop / resume\n"
                          "  gust <vn> <ve> <s>  a horizontal gust (m/s, NED) from now for s seconds\n"
                          "  vision off [s] | vision on  the companion's odometry stops (for s seconds) / resumes\n"));
}
