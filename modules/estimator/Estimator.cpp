#include "Estimator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace omnindt {

using estimator::Quaterniond;
using estimator::Vector3d;

namespace {

bool allNaN(const float *v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isnan(v[i])) return false;
  }
  return true;
}

Vector3d vec(const float v[3]) { return Vector3d(v[0], v[1], v[2]); }

void put(float dst[3], const Vector3d &v) {
  for (int i = 0; i < 3; ++i) dst[i] = static_cast<float>(v(i));
}

void putQ(float dst[4], const Quaterniond &q) {
  dst[0] = static_cast<float>(q.w());
  dst[1] = static_cast<float>(q.x());
  dst[2] = static_cast<float>(q.y());
  dst[3] = static_cast<float>(q.z());
}

float sqrtPos(double v) { return static_cast<float>(std::sqrt(std::max(v, 0.0))); }

}  // namespace

bool visionFromOdometry(const vehicle_odometry_s &msg, estimator::VisionSample &out, std::uint32_t &frame_rejected) {
  out = estimator::VisionSample{};
  out.time_us = msg.timestamp_sample != 0 ? msg.timestamp_sample : msg.timestamp;
  out.reset_counter = msg.reset_counter;
  // FRD world frames are taken as NED: the feed is expected to be gravity-aligned and the
  // estimator has no frame-offset states (documented limit).
  const bool pose_frame_ok =
      msg.pose_frame == vehicle_odometry_s::POSE_FRAME_NED || msg.pose_frame == vehicle_odometry_s::POSE_FRAME_FRD;
  const bool pos_given = !allNaN(msg.position, 3);
  const bool q_given = !allNaN(msg.q, 4);
  const bool vel_given = !allNaN(msg.velocity, 3);
  bool frame_bad = false;
  if (pose_frame_ok) {
    out.has_pos = pos_given;
    out.has_att = q_given;
    out.pos = vec(msg.position);
    out.q = Quaterniond(msg.q[0], msg.q[1], msg.q[2], msg.q[3]);
    out.pos_var = vec(msg.position_variance);
    out.att_var = vec(msg.orientation_variance);
  } else if (pos_given || q_given) {
    frame_bad = true;
  }
  if (vel_given) {
    out.vel = vec(msg.velocity);
    out.vel_var = vec(msg.velocity_variance);
    switch (msg.velocity_frame) {
      case vehicle_odometry_s::VELOCITY_FRAME_NED:
      case vehicle_odometry_s::VELOCITY_FRAME_FRD:
        out.has_vel = true;
        break;
      case vehicle_odometry_s::VELOCITY_FRAME_BODY_FRD: {
        // Rotated with the feed's own attitude (it is the one the velocity was expressed in).
        const double n = out.q.norm();
        if (out.has_att && out.q.coeffs().allFinite() && n > 0.5 && n < 1.5) {
          const Quaterniond q = out.q.normalized();
          out.vel = q * out.vel;
          out.vel_var = (q.toRotationMatrix().cwiseAbs2() * out.vel_var).eval();
          out.has_vel = true;
        }
        break;
      }
      default:
        frame_bad = true;
        break;
    }
  }
  if (frame_bad) ++frame_rejected;
  return out.has_pos || out.has_att || out.has_vel;
}

Estimator::Estimator() : WorkItem("estimator", platform::wq_configurations::nav_and_controllers) {}

Estimator::~Estimator() { Deinit(); }

std::unique_ptr<Estimator> Estimator::create(platform::Shell &, const platform::Args &, std::string &error) {
  auto module = std::make_unique<Estimator>();
  if (const Status started = module->init(); !started) {
    error = started.error();
    return nullptr;
  }
  return module;
}

Status Estimator::init() {
  updateParams();
  if (!imu_sub_.registerCallback()) return Status::failure("cannot register the sensor_combined callback");
  return Status::success();
}

void Estimator::updateParams() {
  ModuleParams::updateParams();
  estimator::EkfParams p = ekf_.params();
  p.gyro_noise = param_gyr_noise_.get();
  p.accel_noise = param_acc_noise_.get();
  p.gyro_bias_noise = param_gyr_b_noise_.get();
  p.accel_bias_noise = param_acc_b_noise_.get();
  const int ctrl = param_ev_ctrl_.get();
  p.fuse_ev_pos = (ctrl & 1) != 0;
  p.fuse_ev_vel = (ctrl & 2) != 0;
  p.fuse_ev_att = (ctrl & 4) != 0;
  p.ev_pos_noise = param_evp_noise_.get();
  p.ev_att_noise = param_eva_noise_.get();
  p.ev_vel_noise = param_evv_noise_.get();
  p.ev_pos_gate = param_evp_gate_.get();
  p.ev_att_gate = param_eva_gate_.get();
  p.ev_vel_gate = param_evv_gate_.get();
  auto us = [](double seconds) { return static_cast<std::uint32_t>(std::clamp(seconds, 0.0, 3600.0) * 1e6); };
  p.horizon_us = us(static_cast<double>(param_delay_max_.get()) * 1e-3);
  p.pred_dt_us = us(static_cast<double>(param_pred_dt_.get()) * 1e-3);
  p.ev_lost_us = us(param_ev_lost_t_.get());
  p.noaid_us = us(param_noaid_t_.get());
  p.reject_reset_us = us(param_rej_rst_t_.get());
  ekf_.setParams(p);
  sensors::AngularVelocityFilterConfig f;
  f.gyro_cutoff_hz = param_gyro_cutoff_.get();
  f.derivative_cutoff_hz = param_dgyro_cutoff_.get();
  f.notch_hz = param_notch_frq_.get();
  f.notch_bandwidth_hz = param_notch_bw_.get();
  rate_filter_.setConfig(f);
}

void Estimator::Run() {
  if (parameter_update_sub_.updated()) {
    parameter_update_s update;
    parameter_update_sub_.update(&update);
    updateParams();
  }
  sensor_combined_s imu;
  if (!imu_sub_.update(&imu)) {
    return;
  }
  estimator::ImuSample sample;
  sample.time_us = imu.timestamp;
  sample.gyro = Vector3d(imu.gyro_rad[0], imu.gyro_rad[1], imu.gyro_rad[2]);
  sample.accel = Vector3d(imu.accelerometer_m_s2[0], imu.accelerometer_m_s2[1], imu.accelerometer_m_s2[2]);
  if (imu.gyro_integral_dt > 0) {
    sample.dt = static_cast<double>(imu.gyro_integral_dt) * 1e-6;
  } else if (last_imu_us_ > 0 && imu.timestamp > last_imu_us_) {
    sample.dt = static_cast<double>(imu.timestamp - last_imu_us_) * 1e-6;
  } else {
    sample.dt = 0.001;  // first sample without an integration period: only its tilt is used
  }

  const auto begin = std::chrono::steady_clock::now();
  step_perf_.begin();
  const bool accepted = ekf_.predict(sample);
  if (accepted) last_imu_us_ = imu.timestamp;
  vehicle_odometry_s vision;
  if (vision_sub_.update(&vision)) {
    estimator::VisionSample ev;
    if (visionFromOdometry(vision, ev, frame_rejected_)) ekf_.addVision(ev, hrt_absolute_time());
  }
  step_perf_.end();
  compute_time_us_ = std::chrono::duration<float, std::micro>(std::chrono::steady_clock::now() - begin).count();
  if (accepted && ekf_.initialized()) publish(hrt_absolute_time());
}

void Estimator::publish(hrt_abstime now) {
  const estimator::EkfOutput &o = ekf_.output();
  const estimator::EkfStatus &s = ekf_.status();
  const estimator::NominalState &x = o.state;
  const Vector3d forward = x.q * Vector3d::UnitX();  // body x in NED
  const float heading = static_cast<float>(std::atan2(forward.y(), forward.x()));

  vehicle_attitude_s att{};
  att.timestamp = now;
  att.timestamp_sample = o.time_us;
  putQ(att.q, x.q);
  putQ(att.delta_q_reset, s.quat_reset_delta);
  att.quat_reset_counter = s.quat_reset_counter;
  attitude_pub_.publish(att);

  vehicle_local_position_s lp{};
  lp.timestamp = now;
  lp.timestamp_sample = o.time_us;
  lp.xy_valid = lp.z_valid = o.pos_valid;
  lp.v_xy_valid = lp.v_z_valid = o.vel_valid;
  lp.x = static_cast<float>(x.pos.x());
  lp.y = static_cast<float>(x.pos.y());
  lp.z = static_cast<float>(x.pos.z());
  lp.xy_reset_counter = lp.z_reset_counter = s.pos_reset_counter;
  lp.vx = static_cast<float>(x.vel.x());
  lp.vy = static_cast<float>(x.vel.y());
  lp.vz = static_cast<float>(x.vel.z());
  lp.ax = static_cast<float>(o.acceleration.x());
  lp.ay = static_cast<float>(o.acceleration.y());
  lp.az = static_cast<float>(o.acceleration.z());
  lp.heading = heading;
  lp.dead_reckoning = o.dead_reckoning;
  lp.eph = sqrtPos(o.pos_var.x() + o.pos_var.y());
  lp.epv = sqrtPos(o.pos_var.z());
  lp.evh = sqrtPos(o.vel_var.x() + o.vel_var.y());
  lp.evv = sqrtPos(o.vel_var.z());
  local_position_pub_.publish(lp);

  // The rate loop's angular velocity first: omni_control runs on vehicle_odometry and reads it.
  if (last_rate_us_ > 0 && o.time_us > last_rate_us_) {
    rate_filter_.update(o.angular_velocity, static_cast<double>(o.time_us - last_rate_us_) * 1e-6);
  } else {
    rate_filter_.update(o.angular_velocity, 0.002);  // first sample: nominal interval
  }
  last_rate_us_ = o.time_us;
  vehicle_angular_velocity_s rate{};
  rate.timestamp = now;
  rate.timestamp_sample = o.time_us;
  put(rate.xyz, rate_filter_.output().rate);
  put(rate.xyz_derivative, rate_filter_.output().acceleration);
  angular_velocity_pub_.publish(rate);

  vehicle_odometry_s odom{};
  odom.timestamp = now;
  odom.timestamp_sample = o.time_us;
  odom.pose_frame = vehicle_odometry_s::POSE_FRAME_NED;
  put(odom.position, x.pos);
  putQ(odom.q, x.q);
  odom.velocity_frame = vehicle_odometry_s::VELOCITY_FRAME_NED;
  put(odom.velocity, x.vel);
  put(odom.angular_velocity, o.angular_velocity);
  put(odom.position_variance, o.pos_var);
  put(odom.orientation_variance, o.att_var);
  put(odom.velocity_variance, o.vel_var);
  odom.reset_counter = static_cast<std::uint8_t>(s.pos_reset_counter + s.quat_reset_counter);
  odom.quality = static_cast<std::int8_t>(o.pos_valid ? 100 : 0);
  odometry_pub_.publish(odom);


  estimator_status_s st{};
  st.timestamp = now;
  st.timestamp_sample = o.time_us;
  st.fusion_horizon_us = s.horizon_time_us;
  put(st.ev_pos_innov, s.pos_innov);
  put(st.ev_pos_innov_var, s.pos_innov_var);
  put(st.ev_att_innov, s.att_innov);
  put(st.ev_att_innov_var, s.att_innov_var);
  put(st.ev_vel_innov, s.vel_innov);
  put(st.ev_vel_innov_var, s.vel_innov_var);
  st.ev_pos_test_ratio = static_cast<float>(s.pos_test_ratio);
  st.ev_att_test_ratio = static_cast<float>(s.att_test_ratio);
  st.ev_vel_test_ratio = static_cast<float>(s.vel_test_ratio);
  st.time_since_ev_fused_us =
      s.last_fused_sample_us > 0 && o.time_us > s.last_fused_sample_us ? o.time_us - s.last_fused_sample_us : 0;
  st.ev_delay_us = static_cast<std::uint32_t>(std::min<std::uint64_t>(s.last_ev_delay_us, UINT32_MAX));
  st.aligned = s.aligned;
  st.vision_lost = s.vision_lost;
  st.dead_reckoning = o.dead_reckoning;
  st.ev_fused_count = s.ev_fused;
  st.ev_pos_rejected_count = s.ev_pos_rejected;
  st.ev_att_rejected_count = s.ev_att_rejected;
  st.ev_vel_rejected_count = s.ev_vel_rejected;
  st.ev_too_old_count = s.ev_too_old + s.ev_queue_overflow;
  st.ev_nonfinite_count = s.ev_nonfinite;
  st.ev_frame_rejected_count = frame_rejected_;
  st.imu_rejected_count = s.imu_rejected;
  st.numerical_reset_count = s.numerical_resets;
  st.pos_reset_counter = s.pos_reset_counter;
  st.quat_reset_counter = s.quat_reset_counter;
  st.ev_reset_counter = s.ev_reset_counter;
  put(st.pos_reset_delta, s.pos_reset_delta);
  putQ(st.quat_reset_delta, s.quat_reset_delta);
  put(st.gyro_bias, x.gyro_bias);
  put(st.accel_bias, x.accel_bias);
  const estimator::Covariance &P = ekf_.covariance();
  for (int i = 0; i < estimator::kStates; ++i) st.state_variance[i] = static_cast<float>(P(i, i));
  st.compute_time_us = compute_time_us_;
  status_pub_.publish(st);
}

void Estimator::print_status(std::ostream &out) const {
  const estimator::EkfOutput &o = ekf_.output();
  const estimator::EkfStatus &s = ekf_.status();
  char line[256];
  std::snprintf(line, sizeof(line),
                "%s, %s, pos (%.3f %.3f %.3f) m, vel (%.3f %.3f %.3f) m/s, valid xy/z %d, horizon %.0f ms behind\n",
                s.aligned ? "aligned" : "not aligned", s.vision_lost ? "vision LOST" : "vision ok", o.state.pos.x(),
                o.state.pos.y(), o.state.pos.z(), o.state.vel.x(), o.state.vel.y(), o.state.vel.z(), o.pos_valid,
                static_cast<double>(o.time_us - std::min(o.time_us, s.horizon_time_us)) * 1e-3);
  out << line;
  std::snprintf(line, sizeof(line),
                "  vision fused %u, rejected pos/att/vel %u/%u/%u, too old %u, non-finite %u, frame %u; imu rejected %u\n",
                s.ev_fused, s.ev_pos_rejected, s.ev_att_rejected, s.ev_vel_rejected, s.ev_too_old, s.ev_nonfinite,
                frame_rejected_, s.imu_rejected);
  out << line;
  std::snprintf(line, sizeof(line), "  resets pos %u quat %u, numerical %u, last step %.2f us\n", s.pos_reset_counter,
                s.quat_reset_counter, s.numerical_resets, static_cast<double>(compute_time_us_));
  out << line;
}

}  // namespace omnindt

void register_module_estimator(platform::ModuleRegistry &registry, platform::Shell &shell) {
  registry.add(shell, platform::make_module_info<omnindt::Estimator>(
                          "estimator", "IMU + delayed visual odometry EKF -> attitude, local position, odometry", ""));
}
