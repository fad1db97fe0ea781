#include "WindEstimatorModule.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "ulog/log.hpp"

namespace omnindt {

namespace {

constexpr double kGravity = 9.80665;

Eigen::Vector3d vec(const float v[3]) { return Eigen::Vector3f(v[0], v[1], v[2]).cast<double>(); }

}  // namespace

WindEstimatorModule::WindEstimatorModule() : WorkItem("wind_estimator", platform::wq_configurations::nav_and_controllers) {}

WindEstimatorModule::~WindEstimatorModule() { Deinit(); }

std::unique_ptr<WindEstimatorModule> WindEstimatorModule::create(platform::Shell &, const platform::Args &, std::string &error) {
  auto module = std::make_unique<WindEstimatorModule>();
  if (const Status started = module->init(); !started) {
    error = started.error();
    return nullptr;
  }
  return module;
}

Status WindEstimatorModule::init() {
  updateParams();
  if (!config_error_.empty()) return Status::failure("wind_estimator: " + config_error_);
  if (!odometry_sub_.registerCallback()) return Status::failure("cannot register the vehicle_odometry callback");
  return Status::success();
}

void WindEstimatorModule::updateParams() {
  ModuleParams::updateParams();
  estimator::WindEstimatorConfig c = estimator_.config();
  auto d = [](float f) { return static_cast<double>(f); };
  c.mass_kg = d(param_mass_.get());
  c.drag.bcoef_x_kg_m2 = d(param_bcoef_x_.get());
  c.drag.bcoef_y_kg_m2 = d(param_bcoef_y_.get());
  c.drag.mcoef_1_s = d(param_mcoef_.get());
  c.drag_noise_m_s2 = std::sqrt(std::max(0.0, d(param_drag_noise_.get())));
  c.process_noise = d(param_wind_nsd_.get());
  const Status s = estimator_.setConfig(c);
  if (!s) {
    config_error_ = s.error();
    OMNI_ERR("wind_estimator: parameters refused (%s): the previous ones stay", s.error().c_str());
  } else {
    config_error_.clear();
  }
}

void WindEstimatorModule::Run() {
  if (parameter_update_sub_.updated()) {
    parameter_update_s update;
    parameter_update_sub_.update(&update);
    updateParams();
  }
  const hrt_abstime now = hrt_absolute_time();
  vehicle_status_s vs;
  if (vehicle_status_sub_.update(&vs)) {
    landed_ = vs.landed;
    armed_ = vs.arming_state == vehicle_status_s::ARMING_STATE_ARMED;
  }
  arm_status_s arm;
  if (arm_status_sub_.update(&arm)) {
    probe_loaded_ = arm.contact || !(arm.contact_force < kLoadedForceN);  // NaN counts as loaded
    arm_at_ = now;
  }
  tilt_allocator_status_s alloc;
  if (allocator_sub_.update(&alloc)) {
    const Eigen::Vector3d f = vec(alloc.wrench_achieved);
    if (f.allFinite()) {
      rotor_sum_ += f;
      ++rotor_n_;
      allocator_at_ = now;
    }
  }
  loaded_seen_ = loaded_seen_ || probe_loaded_;

  vehicle_odometry_s odom;
  if (!odometry_sub_.update(&odom)) return;
  vehicle_local_position_s lp;
  if (!local_position_sub_.copy(&lp) || lp.timestamp_sample != odom.timestamp_sample) return;  // not the same sample
  const Eigen::Quaterniond q(odom.q[0], odom.q[1], odom.q[2], odom.q[3]);
  const Eigen::Vector3d acc(lp.ax, lp.ay, lp.az);
  if (q.coeffs().allFinite() && q.norm() > 0.5 && acc.allFinite()) {
    specific_sum_ += q.normalized().conjugate() * (acc - Eigen::Vector3d(0.0, 0.0, kGravity));
    ++specific_n_;
  }
  if (interval_start_ == 0) interval_start_ = odom.timestamp_sample;
  if (odom.timestamp_sample < interval_start_ + kUpdateInterval) return;
  interval_start_ = odom.timestamp_sample;
  if (param_ctrl_.get() == 0) return;

  estimator::WindInput in;
  in.time_us = odom.timestamp_sample;
  in.attitude = q;
  in.velocity_ned = vec(odom.velocity);
  if (odom.velocity_frame != vehicle_odometry_s::VELOCITY_FRAME_NED) in.velocity_ned.setConstant(std::nan(""));
  in.specific_force_body = specific_n_ > 0 ? Eigen::Vector3d(specific_sum_ / specific_n_) : Eigen::Vector3d::Constant(std::nan(""));
  const bool rotors = rotor_n_ > 0 && now - allocator_at_ < kInputTimeout;
  in.rotor_force_body = rotors ? Eigen::Vector3d(rotor_sum_ / rotor_n_) : Eigen::Vector3d::Constant(std::nan(""));
  Eigen::Vector3d arm_force = Eigen::Vector3d::Zero();
  for (uint8_t i = 0; i < kWrenchSources; ++i) {
    wrench_ff_sub_.update(i, &wrench_ff_[i]);
    const external_wrench_feedforward_s &w = wrench_ff_[i];
    if (w.valid && w.timestamp != 0 && now - w.timestamp < kInputTimeout) arm_force += vec(w.force);
  }
  in.arm_force_body = arm_force;
  // An arm that stopped reporting may be pushing: held, as when loaded.
  in.probe_loaded = loaded_seen_ || (arm_at_ != 0 && now - arm_at_ > kInputTimeout);
  // Airborne: the rotors carry most of the weight (touchdown and lift-off load the ground before
  // the land detector says so: the ground's friction is not wind either).
  const double weight = static_cast<double>(param_mass_.get()) * kGravity;
  in.airborne = armed_ && !landed_ && rotors && -in.rotor_force_body.z() > kLiftFraction * weight;
  estimator_.update(in);
  specific_sum_.setZero();
  rotor_sum_.setZero();
  specific_n_ = rotor_n_ = 0;
  loaded_seen_ = probe_loaded_;
  if (now - last_publish_ >= kPublishInterval) {
    publish(now, odom.timestamp_sample);
    last_publish_ = now;
  }
}

void WindEstimatorModule::publish(hrt_abstime now, hrt_abstime sample) {
  const estimator::WindEstimate &e = estimator_.estimate();
  wind_s w{};
  w.timestamp = now;
  w.timestamp_sample = sample;
  const bool known = e.fitted && e.wind_ne.allFinite() && e.covariance.allFinite();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  w.windspeed_north = known ? static_cast<float>(e.wind_ne.x()) : nan;
  w.windspeed_east = known ? static_cast<float>(e.wind_ne.y()) : nan;
  w.variance_north = known ? static_cast<float>(e.covariance(0, 0)) : nan;
  w.variance_east = known ? static_cast<float>(e.covariance(1, 1)) : nan;
  w.source = known ? wind_s::SOURCE_DRAG : wind_s::SOURCE_NONE;
  w.frozen = e.frozen;
  w.drag_innov[0] = known ? static_cast<float>(e.innovation.x()) : nan;
  w.drag_innov[1] = known ? static_cast<float>(e.innovation.y()) : nan;
  wind_pub_.publish(w);
}

void WindEstimatorModule::print_status(std::ostream &out) const {
  const estimator::WindEstimate &e = estimator_.estimate();
  char line[256];
  std::snprintf(line, sizeof(line),
                "wind %.2f %.2f m/s (std %.2f %.2f), %s%s; fused %u, skipped %u; airspeed body %.2f %.2f m/s\n",
                e.wind_ne.x(), e.wind_ne.y(), std::sqrt(e.covariance(0, 0)), std::sqrt(e.covariance(1, 1)),
                e.fitted ? "fitted" : "not fitted", e.frozen ? ", held" : "", e.fused, e.skipped, e.air_velocity_body.x(),
                e.air_velocity_body.y());
  out << line;
  if (!config_error_.empty()) out << "  parameters refused: " << config_error_ << '\n';
}

}  // namespace omnindt

void register_module_wind_estimator(platform::ModuleRegistry &registry, platform::Shell &shell) {
  registry.add(shell, platform::make_module_info<omnindt::WindEstimatorModule>(
                          "wind_estimator", "horizontal wind from the body drag -> wind (~10 Hz)", ""));
}
