#include "estimator/WindEstimator.hpp"

#include <algorithm>
#include <cmath>

namespace omnindt::estimator {

namespace {

bool finitePositive(double v) { return std::isfinite(v) && v > 0.0; }

}  // namespace

double DragModel::specificForce(int axis, double v) const {
  const double b = axis == 0 ? bcoef_x_kg_m2 : bcoef_y_kg_m2;
  const double k = b > 0.0 ? air_density_kg_m3 / (2.0 * b) : 0.0;
  return -(k * v * std::abs(v) + mcoef_1_s * v);
}

double DragModel::airVelocity(int axis, double s) const {
  const double b = axis == 0 ? bcoef_x_kg_m2 : bcoef_y_kg_m2;
  const double k = b > 0.0 ? air_density_kg_m3 / (2.0 * b) : 0.0;
  const double a = std::abs(s);
  // k |v|² + c |v| = |s|, the positive root (written to stay exact as k -> 0).
  const double speed = k > 0.0 ? 2.0 * a / (mcoef_1_s + std::sqrt(mcoef_1_s * mcoef_1_s + 4.0 * k * a)) : a / mcoef_1_s;
  return s > 0.0 ? -speed : speed;  // drag opposes the air-relative velocity
}

double DragModel::slope(int axis, double v) const {
  const double b = axis == 0 ? bcoef_x_kg_m2 : bcoef_y_kg_m2;
  const double k = b > 0.0 ? air_density_kg_m3 / (2.0 * b) : 0.0;
  return mcoef_1_s + 2.0 * k * std::abs(v);
}

Status validate(const WindEstimatorConfig &c) {
  const DragModel &d = c.drag;
  if (!finitePositive(c.mass_kg)) return Status::failure("mass must be positive");
  if (!std::isfinite(d.bcoef_x_kg_m2) || !std::isfinite(d.bcoef_y_kg_m2) || d.bcoef_x_kg_m2 < 0.0 || d.bcoef_y_kg_m2 < 0.0) {
    return Status::failure("ballistic coefficients must be >= 0 (0: no quadratic drag)");
  }
  // The inversion needs a drag that grows from zero airspeed on: without the momentum term the
  // slope at zero is zero and a calm air measurement would carry no information at all.
  if (!finitePositive(d.mcoef_1_s)) return Status::failure("the momentum drag coefficient must be positive");
  if (!finitePositive(d.air_density_kg_m3)) return Status::failure("air density must be positive");
  if (!finitePositive(c.drag_noise_m_s2) || !finitePositive(c.process_noise) || !finitePositive(c.initial_std_m_s) ||
      !finitePositive(c.max_variance)) {
    return Status::failure("noises and variances must be positive");
  }
  if (!std::isfinite(c.loaded_holdoff_s) || c.loaded_holdoff_s < 0.0 || !std::isfinite(c.airborne_holdoff_s) ||
      c.airborne_holdoff_s < 0.0) {
    return Status::failure("hold-off times must be >= 0");
  }
  if (!(c.max_tilt_rad > 0.0 && c.max_tilt_rad < 1.5)) return Status::failure("max tilt must be in (0, 1.5) rad");
  return Status::success();
}

WindEstimator::WindEstimator(const WindEstimatorConfig &config) {
  if (validate(config)) config_ = config;
  reset();
}

Status WindEstimator::setConfig(const WindEstimatorConfig &config) {
  if (const Status s = validate(config); !s) return s;
  config_ = config;
  return Status::success();
}

void WindEstimator::reset() {
  est_ = WindEstimate{};
  est_.covariance = Eigen::Matrix2d::Identity() * config_.initial_std_m_s * config_.initial_std_m_s;
  held_until_s_ = 0.0;
  was_airborne_ = false;
}

void WindEstimator::predict(double dt) {
  est_.covariance += Eigen::Matrix2d::Identity() * config_.process_noise * config_.process_noise * dt;
  const double largest = std::max(est_.covariance(0, 0), est_.covariance(1, 1));
  if (largest > config_.max_variance) est_.covariance *= config_.max_variance / largest;
}

const WindEstimate &WindEstimator::update(const WindInput &in) {
  est_.frozen = true;
  const bool first = est_.time_us == 0;
  if (!first && in.time_us <= est_.time_us) {
    ++est_.skipped;
    return est_;
  }
  const double dt = first ? 0.0 : 1e-6 * static_cast<double>(in.time_us - est_.time_us);
  est_.time_us = in.time_us;
  predict(dt);
  const double t = 1e-6 * static_cast<double>(in.time_us);
  if (!in.airborne) {
    was_airborne_ = false;
    return est_;
  }
  if (!was_airborne_) held_until_s_ = std::max(held_until_s_, t + config_.airborne_holdoff_s);
  was_airborne_ = true;
  if (in.probe_loaded) held_until_s_ = std::max(held_until_s_, t + config_.loaded_holdoff_s);
  if (t < held_until_s_) return est_;

  const bool finite = in.specific_force_body.allFinite() && in.attitude.coeffs().allFinite() &&
                      in.velocity_ned.allFinite() && in.rotor_force_body.allFinite() && in.arm_force_body.allFinite();
  const double qn = finite ? in.attitude.norm() : 0.0;
  if (!finite || qn < 0.5 || qn > 1.5) {
    ++est_.skipped;
    return est_;
  }
  const Eigen::Matrix3d r = in.attitude.normalized().toRotationMatrix();  // body -> NED
  if (std::acos(std::clamp(r(2, 2), -1.0, 1.0)) > config_.max_tilt_rad) {
    ++est_.skipped;
    return est_;
  }
  const Eigen::Vector3d external = in.specific_force_body - (in.rotor_force_body + in.arm_force_body) / config_.mass_kg;
  const DragModel &d = config_.drag;
  const Eigen::Vector2d v_air(d.airVelocity(0, external.x()), d.airVelocity(1, external.y()));
  est_.air_velocity_body = v_air;
  // Body x, y of Rᵀ (v_ground - w) with w = (wn, we, 0): A w = (Rᵀ v_ground)_xy - v_air.
  const Eigen::Matrix3d rt = r.transpose();
  const Eigen::Matrix2d a = rt.topLeftCorner<2, 2>();
  const Eigen::Vector2d ground_body = (rt * in.velocity_ned).head<2>();
  const Eigen::Matrix2d a_inv = a.inverse();  // |det A| = cos(tilt) >= cos(max_tilt) > 0
  const Eigen::Vector2d measured = a_inv * (ground_body - v_air);
  Eigen::Matrix2d noise = Eigen::Matrix2d::Zero();
  for (int i = 0; i < 2; ++i) {
    const double sigma = config_.drag_noise_m_s2 / d.slope(i, v_air(i));
    noise(i, i) = sigma * sigma;
  }
  const Eigen::Matrix2d measurement_cov = a_inv * noise * a_inv.transpose();

  Eigen::Matrix2d &p = est_.covariance;
  const Eigen::Vector2d innovation = measured - est_.wind_ne;
  const Eigen::Matrix2d gain = p * (p + measurement_cov).inverse();
  est_.wind_ne += gain * innovation;
  // Joseph form: stays symmetric positive definite with any gain rounding.
  const Eigen::Matrix2d ikh = Eigen::Matrix2d::Identity() - gain;
  p = ikh * p * ikh.transpose() + gain * measurement_cov * gain.transpose();
  est_.innovation = innovation;
  est_.fitted = true;
  est_.frozen = false;
  ++est_.fused;
  return est_;
}

}  // namespace omnindt::estimator
