#include "OmniControlModule.hpp"

#include "ulog/log.hpp"

#include <cmath>
#include <cstdio>

namespace omnindt {

using namespace time_literals;

OmniControlModule::OmniControlModule() : WorkItem("omni_control", platform::wq_configurations::nav_and_controllers) {}

OmniControlModule::~OmniControlModule() { Deinit(); }

std::unique_ptr<OmniControlModule> OmniControlModule::create(platform::Shell &, const platform::Args &, std::string &error) {
  auto m = std::make_unique<OmniControlModule>();
  if (!m->init(error)) return nullptr;
  return m;
}

bool OmniControlModule::init(std::string &error) {
  updateParams();
  if (!config_error_.empty()) {
    error = config_error_;
    return false;
  }
  if (!odometry_sub_.registerCallback()) {
    error = "cannot register the estimate callback";
    return false;
  }
  return true;
}

void OmniControlModule::updateParams() {
  ModuleParams::updateParams();
  control::PositionGains pg;
  pg.pos_p = Eigen::Vector3d(p_xy_p_.get(), p_xy_p_.get(), p_z_p_.get());
  pg.vel_p = Eigen::Vector3d(p_xy_vel_p_.get(), p_xy_vel_p_.get(), p_z_vel_p_.get());
  pg.vel_i = Eigen::Vector3d(p_xy_vel_i_.get(), p_xy_vel_i_.get(), p_z_vel_i_.get());
  pg.vel_d = Eigen::Vector3d(p_xy_vel_d_.get(), p_xy_vel_d_.get(), p_z_vel_d_.get());
  pg.max_speed_xy = p_xy_vel_max_.get();
  pg.max_speed_up = p_z_vel_up_.get();
  pg.max_speed_down = p_z_vel_dn_.get();
  pg.max_accel_xy = p_acc_xy_.get();
  pg.max_accel_z = p_acc_z_.get();
  pg.velocity_derivative_cutoff_hz = p_veld_lp_.get();
  control::AttitudeGains ag;
  ag.att_p = Eigen::Vector3d(p_roll_p_.get(), p_pitch_p_.get(), p_yaw_p_.get());
  ag.rate_p = Eigen::Vector3d(p_rr_p_.get(), p_pr_p_.get(), p_yr_p_.get());
  ag.rate_i = Eigen::Vector3d(p_rr_i_.get(), p_pr_i_.get(), p_yr_i_.get());
  ag.rate_d = Eigen::Vector3d(p_rr_d_.get(), p_pr_d_.get(), 0.0);
  ag.max_rate = Eigen::Vector3d(p_rate_max_rp_.get(), p_rate_max_rp_.get(), p_rate_max_y_.get());
  controller_.set_gains(pg, ag);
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
  controller_.set_vehicle(vp);
  scale_ = description.value().wrench_scale;
}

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

  const hrt_abstime now = hrt_absolute_time();
  control::VehicleEstimate est;
  est.position = Eigen::Vector3d(odom.position[0], odom.position[1], odom.position[2]);
  est.velocity = Eigen::Vector3d(odom.velocity[0], odom.velocity[1], odom.velocity[2]);
  est.attitude = Eigen::Quaterniond(odom.q[0], odom.q[1], odom.q[2], odom.q[3]);
  // The rate loop's angular velocity and acceleration, filtered by the sensor pipeline; the
  // estimate's own (unfiltered) rate only until the first filtered sample.
  const bool have_filtered = angular_velocity_.timestamp != 0 && now - angular_velocity_.timestamp < 20_ms;
  est.angular_velocity = have_filtered
                             ? Eigen::Vector3d(angular_velocity_.xyz[0], angular_velocity_.xyz[1], angular_velocity_.xyz[2])
                             : Eigen::Vector3d(odom.angular_velocity[0], odom.angular_velocity[1], odom.angular_velocity[2]);
  if (have_filtered) {
    est.angular_acceleration = Eigen::Vector3d(angular_velocity_.xyz_derivative[0], angular_velocity_.xyz_derivative[1],
                                               angular_velocity_.xyz_derivative[2]);
  }
  const Eigen::Vector3d forward = est.attitude.normalized() * Eigen::Vector3d::UnitX();
  const double yaw_now = std::atan2(forward.y(), forward.x());

  // An estimator reset moves the estimate at once; a setpoint computed before it would turn the
  // jump into a position error and a lunge. Shift such setpoints (and the hold point) by the
  // jump until the setpoint source has caught up (a trajectory setpoint newer than the reset).
  if (have_prev_estimate_ && odom.reset_counter != prev_reset_counter_ && est.position.allFinite()) {
    const double dt_prev = static_cast<double>(odom.timestamp_sample - prev_sample_) * 1e-6;
    const Eigen::Vector3d jump = est.position - (prev_position_ + prev_velocity_ * dt_prev);
    reset_shift_ += jump;
    hold_position_ += jump;
    reset_trajectory_stamp_ = trajectory_.timestamp;
    ++resets_seen_;
  }
  if (est.position.allFinite() && est.velocity.allFinite()) {
    have_prev_estimate_ = true;
    prev_reset_counter_ = odom.reset_counter;
    prev_position_ = est.position;
    prev_velocity_ = est.velocity;
    prev_sample_ = odom.timestamp_sample;
  }
  if (trajectory_.timestamp > reset_trajectory_stamp_) {
    reset_shift_.setZero();
  }

  // Before arming (or without a commander), hold wherever the vehicle is; integrators stay empty.
  if (have_mode_ && !armed_) {
    controller_.reset_integrators();
    hold_valid_ = false;
  }
  if (!hold_valid_ && est.position.allFinite()) {
    hold_position_ = est.position;
    hold_yaw_ = yaw_now;
    hold_valid_ = true;
  }

  control::Setpoint sp;
  const bool trajectory_fresh = trajectory_.timestamp != 0 && now - trajectory_.timestamp < 500_ms;
  if (trajectory_fresh) {
    for (int k = 0; k < 3; ++k) {
      sp.position(k) = static_cast<double>(trajectory_.position[k]) + reset_shift_(k);
      sp.velocity(k) = trajectory_.velocity[k];
      sp.acceleration(k) = trajectory_.acceleration[k];
    }
    if (std::isfinite(trajectory_.yaw)) hold_yaw_ = trajectory_.yaw;
    if (sp.position.allFinite()) hold_position_ = sp.position;
  } else {
    sp.position = hold_position_;  // no setpoint source: hold
  }
  // A trajectory setpoint with Inf (NaN means "unused") is bad input: hold instead.
  if (!((sp.position.array().isFinite() || sp.position.array().isNaN()).all() &&
        (sp.velocity.array().isFinite() || sp.velocity.array().isNaN()).all() &&
        (sp.acceleration.array().isFinite() || sp.acceleration.array().isNaN()).all())) {
    ++rejected_;
    sp = control::Setpoint{};
    sp.position = hold_position_;
  }
  // The attitude setpoint is optional; a stale or malformed one (non-finite, not unit norm) is
  // ignored and the vehicle stays level at the held yaw.
  const Eigen::Quaterniond q_d(attitude_sp_.q_d[0], attitude_sp_.q_d[1], attitude_sp_.q_d[2], attitude_sp_.q_d[3]);
  const bool attitude_fresh = attitude_sp_.timestamp != 0 && now - attitude_sp_.timestamp < 500_ms;
  const bool attitude_valid = q_d.coeffs().allFinite() && std::abs(q_d.norm() - 1.0) < 0.01;
  if (attitude_fresh && !attitude_valid && attitude_sp_.timestamp != last_rejected_attitude_) {
    last_rejected_attitude_ = attitude_sp_.timestamp;
    ++rejected_;
  }
  sp.attitude = attitude_fresh && attitude_valid ? q_d.normalized()
                                                 : Eigen::Quaterniond(Eigen::AngleAxisd(hold_yaw_, Eigen::Vector3d::UnitZ()));

  Eigen::Vector3d ff_force = Eigen::Vector3d::Zero(), ff_torque = Eigen::Vector3d::Zero();
  for (int i = 0; i < 4; ++i) {
    wrench_ff_sub_[i].update(&wrench_ff_[i]);
    const auto &w = wrench_ff_[i];
    if (w.valid && now - w.timestamp < 200_ms) {
      const Eigen::Vector3d f(w.force[0], w.force[1], w.force[2]), m(w.torque[0], w.torque[1], w.torque[2]);
      const Eigen::Vector3d axis(w.compliant_axis[0], w.compliant_axis[1], w.compliant_axis[2]);
      if (f.allFinite() && m.allFinite()) {
        ff_force += f;
        ff_torque += m;
      }
      if (axis.allFinite() && axis.norm() > 0.5) {
        sp.compliant_axis = est.attitude.normalized() * axis;  // body -> NED
        sp.compliant_scale = p_cont_scl_.get();
      }
    }
  }
  Eigen::Matrix<double, 6, 1> unallocated = Eigen::Matrix<double, 6, 1>::Zero();
  if (allocator_.timestamp != 0 && now - allocator_.timestamp < 100_ms) {
    for (int k = 0; k < 6; ++k) unallocated(k) = allocator_.wrench_unallocated[k];
  }

  const double dt = last_sample_ > 0 && odom.timestamp_sample > last_sample_
                        ? std::min(static_cast<double>(odom.timestamp_sample - last_sample_) * 1e-6, 0.05)
                        : 0.004;
  control::Output out;
  if (!controller_.update(est, sp, ff_force, ff_torque, unallocated, dt, out)) {
    ++rejected_;  // non-finite estimate or setpoint: keep the last command
    return;
  }
  last_sample_ = odom.timestamp_sample;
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
  // Torque first: the allocator runs on either callback; publishing thrust last makes the
  // second run see both new setpoints.
  torque_pub_.publish(m);
  thrust_pub_.publish(t);
  rates_pub_.publish(r);
}

void OmniControlModule::print_status(std::ostream &out) const {
  char line[256];
  std::snprintf(line, sizeof(line),
                "%s, estimate from %s, force body (%.2f, %.2f, %.2f) N, torque (%.3f, %.3f, %.3f) N m, "
                "vel integral (%.3f, %.3f, %.3f), %u rejected\n",
                armed_ ? "armed" : "disarmed", "vehicle_odometry",
                last_out_.force_body.x(), last_out_.force_body.y(), last_out_.force_body.z(), last_out_.torque_body.x(),
                last_out_.torque_body.y(), last_out_.torque_body.z(), last_out_.velocity_integral.x(),
                last_out_.velocity_integral.y(), last_out_.velocity_integral.z(), rejected_);
  out << line;
}

}  // namespace omnindt

void register_module_omni_control(platform::ModuleRegistry &registry, platform::Shell &shell) {
  registry.add(shell, platform::make_module_info<omnindt::OmniControlModule>(
                          "omni_control", "position/velocity/attitude/rate cascade -> thrust and torque setpoints", ""));
}
