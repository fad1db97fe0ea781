#include "OmniControlModule.hpp"

#include "ulog/log.hpp"

#include <array>
#include <cmath>
#include <cstdio>

namespace omnindt {

using namespace time_literals;

OmniControlModule::OmniControlModule() : WorkItem("omni_control", platform::wq_configurations::nav_and_controllers) {}

OmniControlModule::~OmniControlModule() { Deinit(); }

std::unique_ptr<OmniControlModule> OmniControlModule::create(platform::Shell &, const platform::Args &, std::string &error) {
  auto m = std::make_unique<OmniControlModule>();
  if (const Status started = m->init(); !started) {
    error = started.error();
    return nullptr;
  }
  return m;
}

Status OmniControlModule::init() {
  updateParams();
  if (!config_error_.empty()) return Status::failure(config_error_);
  if (!odometry_sub_.registerCallback()) return Status::failure("cannot register the estimate callback");
  return Status::success();
}

void OmniControlModule::updateParams() {
  ModuleParams::updateParams();
  control::PositionGains pg;
  pg.pos_p = Eigen::Vector3d(param_xy_p_.get(), param_xy_p_.get(), param_z_p_.get());
  pg.vel_p = Eigen::Vector3d(param_xy_vel_p_.get(), param_xy_vel_p_.get(), param_z_vel_p_.get());
  pg.vel_i = Eigen::Vector3d(param_xy_vel_i_.get(), param_xy_vel_i_.get(), param_z_vel_i_.get());
  pg.vel_d = Eigen::Vector3d(param_xy_vel_d_.get(), param_xy_vel_d_.get(), param_z_vel_d_.get());
  pg.max_speed_xy = param_xy_vel_max_.get();
  pg.max_speed_up = param_z_vel_up_.get();
  pg.max_speed_down = param_z_vel_dn_.get();
  pg.max_accel_xy = param_acc_xy_.get();
  pg.max_accel_z = param_acc_z_.get();
  pg.velocity_derivative_cutoff_hz = param_veld_lp_.get();
  control::AttitudeGains ag;
  ag.att_p = Eigen::Vector3d(param_roll_p_.get(), param_pitch_p_.get(), param_yaw_p_.get());
  ag.rate_p = Eigen::Vector3d(param_rr_p_.get(), param_pr_p_.get(), param_yr_p_.get());
  ag.rate_i = Eigen::Vector3d(param_rr_i_.get(), param_pr_i_.get(), param_yr_i_.get());
  ag.rate_d = Eigen::Vector3d(param_rr_d_.get(), param_pr_d_.get(), 0.0);
  ag.max_rate = Eigen::Vector3d(param_rate_max_rp_.get(), param_rate_max_rp_.get(), param_rate_max_y_.get());
  controller_.setGains(pg, ag);
  setpoints_.setContactScale(param_cont_scl_.get());
  setpoints_.setContactMeasurement(param_cont_arm_.get() != 0);
  setpoints_.setFeedforwardLimits(param_ff_fmax_.get(), param_ff_mmax_.get());
  const auto description = description_.describe();
  if (!description) {
    config_error_ = description.error();
    OMNI_WARN("omni_control: %s; keeping the previous vehicle", config_error_.c_str());
    return;
  }
  config_error_.clear();
  control::VehicleProperties vp;
  vp.mass_kg = description.value().mass_kg;
  vp.inertia_kg_m2 = description.value().inertia_kg_m2;
  controller_.setVehicle(vp);
  scale_ = description.value().wrench_scale;
}

namespace {

Eigen::Vector3d vec3(const float (&v)[3]) { return Eigen::Vector3d(v[0], v[1], v[2]); }

control::EstimateInput toInput(const vehicle_odometry_s &odom) {
  control::EstimateInput e;
  e.timestamp_sample = odom.timestamp_sample;
  e.reset_counter = odom.reset_counter;
  e.position = vec3(odom.position);
  e.velocity = vec3(odom.velocity);
  e.attitude = Eigen::Quaterniond(odom.q[0], odom.q[1], odom.q[2], odom.q[3]);
  e.angular_velocity = vec3(odom.angular_velocity);
  return e;
}

control::FilteredRateInput toInput(const vehicle_angular_velocity_s &rate) {
  control::FilteredRateInput r;
  r.timestamp = rate.timestamp;
  r.angular_velocity = vec3(rate.xyz);
  r.angular_acceleration = vec3(rate.xyz_derivative);
  return r;
}

control::TrajectoryInput toInput(const trajectory_setpoint_s &sp) {
  control::TrajectoryInput t;
  t.timestamp = sp.timestamp;
  t.position = vec3(sp.position);
  t.velocity = vec3(sp.velocity);
  t.acceleration = vec3(sp.acceleration);
  t.yaw = sp.yaw;
  return t;
}

control::AttitudeInput toInput(const vehicle_attitude_setpoint_s &sp) {
  return {sp.timestamp, Eigen::Quaterniond(sp.q_d[0], sp.q_d[1], sp.q_d[2], sp.q_d[3])};
}

control::WrenchFeedforwardInput toInput(const external_wrench_feedforward_s &w) {
  return {w.timestamp, w.valid, vec3(w.force), vec3(w.torque), vec3(w.compliant_axis)};
}

control::ContactOffsetInput toInput(const arm_contact_offset_s &c) {
  return {c.timestamp, c.valid, vec3(c.axis), static_cast<double>(c.offset), static_cast<double>(c.rate)};
}

control::AllocatorFeedbackInput toInput(const tilt_allocator_status_s &status) {
  control::AllocatorFeedbackInput a;
  a.timestamp = status.timestamp;
  for (int k = 0; k < 6; ++k) a.unallocated(k) = status.wrench_unallocated[k];
  return a;
}

}  // namespace

void OmniControlModule::Run() {
  if (parameter_update_sub_.updated()) {
    parameter_update_s u;
    parameter_update_sub_.update(&u);
    updateParams();
  }
  vehicle_control_mode_s mode;
  if (control_mode_sub_.update(&mode)) {
    have_mode_ = true;
    armed_ = mode.flag_armed;
  }
  vehicle_odometry_s odom;
  if (!odometry_sub_.update(&odom)) return;
  angular_velocity_sub_.update(&angular_velocity_);
  trajectory_sub_.update(&trajectory_);
  attitude_sp_sub_.update(&attitude_sp_);
  allocator_sub_.update(&allocator_);
  std::array<control::WrenchFeedforwardInput, kWrenchSources> feedforward;
  for (uint8_t i = 0; i < kWrenchSources; ++i) {
    wrench_ff_sub_.update(i, &wrench_ff_[i]);
    feedforward[i] = toInput(wrench_ff_[i]);
  }

  // Before arming (or without a commander), hold wherever the vehicle is; integrators stay empty.
  if (have_mode_ && !armed_) {
    controller_.resetIntegrators();
    setpoints_.releaseHold();
  }
  contact_offset_sub_.update(&contact_offset_);
  control::CycleInputs in =
      setpoints_.prepare(hrt_absolute_time(), toInput(odom), toInput(angular_velocity_), toInput(trajectory_),
                         toInput(attitude_sp_), feedforward, toInput(allocator_));
  setpoints_.addContactOffset(hrt_absolute_time(), toInput(contact_offset_), in);
  if (setpoints_.feedforwardLimited() != ff_limited_reported_ &&
      hrt_absolute_time() - ff_limited_warned_ >= 1_s) {
    OMNI_WARN("omni_control: external wrench feed-forward beyond %.0f N / %.1f N m, cut to it (%u cycles)",
              static_cast<double>(param_ff_fmax_.get()), static_cast<double>(param_ff_mmax_.get()),
              setpoints_.feedforwardLimited());
    ff_limited_reported_ = setpoints_.feedforwardLimited();
    ff_limited_warned_ = hrt_absolute_time();
  }
  control::Output out;
  if (!controller_.update(in.estimate, in.setpoint, in.feedforward_force, in.feedforward_torque, in.unallocated, in.dt,
                          out)) {
    ++refused_by_cascade_;  // non-finite estimate or setpoint: keep the last command
    return;
  }
  setpoints_.accepted(odom.timestamp_sample);
  last_out_ = out;
  publish(out, odom.timestamp_sample);
}

void OmniControlModule::publish(const control::Output &out, hrt_abstime sample) {
  const hrt_abstime now = hrt_absolute_time();
  vehicle_thrust_setpoint_s t{};
  t.timestamp = now;
  t.timestamp_sample = sample;
  Eigen::Vector3d thrust, torque;
  allocation::Vector6d wrench;
  wrench << out.force_body, out.torque_body;
  allocation::normalisedFromWrench(wrench, scale_, thrust, torque);
  for (int k = 0; k < 3; ++k) t.xyz[k] = static_cast<float>(thrust(k));
  vehicle_torque_setpoint_s m{};
  m.timestamp = now;
  m.timestamp_sample = sample;
  for (int k = 0; k < 3; ++k) m.xyz[k] = static_cast<float>(torque(k));
  vehicle_rates_setpoint_s r{};
  r.timestamp = now;
  r.roll = static_cast<float>(out.rate_setpoint.x());
  r.pitch = static_cast<float>(out.rate_setpoint.y());
  r.yaw = static_cast<float>(out.rate_setpoint.z());
  for (int k = 0; k < 3; ++k) r.thrust_body[k] = t.xyz[k];
  // Both carry the estimate's sample: the allocator pairs them by it, in either order.
  thrust_pub_.publish(t);
  torque_pub_.publish(m);
  rates_pub_.publish(r);
}

void OmniControlModule::print_status(std::ostream &out) const {
  char line[256];
  std::snprintf(line, sizeof(line),
                "%s, estimate from %s, force body (%.2f, %.2f, %.2f) N, torque (%.3f, %.3f, %.3f) N m, "
                "vel integral (%.3f, %.3f, %.3f), %u rejected, feed-forward cut in %u cycles\n",
                armed_ ? "armed" : "disarmed", "vehicle_odometry",
                last_out_.force_body.x(), last_out_.force_body.y(), last_out_.force_body.z(), last_out_.torque_body.x(),
                last_out_.torque_body.y(), last_out_.torque_body.z(), last_out_.velocity_integral.x(),
                last_out_.velocity_integral.y(), last_out_.velocity_integral.z(),
                setpoints_.rejected() + refused_by_cascade_, setpoints_.feedforwardLimited());
  out << line;
}

}  // namespace omnindt

void register_module_omni_control(platform::ModuleRegistry &registry, platform::Shell &shell) {
  registry.add(shell, platform::make_module_info<omnindt::OmniControlModule>(
                          "omni_control", "position/velocity/attitude/rate cascade -> thrust and torque setpoints", ""));
}
