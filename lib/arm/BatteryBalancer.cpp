#include "arm/BatteryBalancer.hpp"

#include <algorithm>
#include <cmath>

namespace omnindt::arm {

Status validate(const BalancerConfig &c) {
  if (!(c.arm_mass_kg >= 0.0) || !(c.battery_mass_kg > 0.0) || !std::isfinite(c.arm_mass_kg) || !std::isfinite(c.battery_mass_kg))
    return Status::failure("masses must be finite, battery mass > 0");
  if (!std::isfinite(c.gain) || !std::isfinite(c.neutral_position_m) || !c.arm_reference_com_m.allFinite())
    return Status::failure("gain, neutral position and reference CoM must be finite");
  if (!(c.stroke_min_m < c.stroke_max_m) || !std::isfinite(c.stroke_min_m) || !std::isfinite(c.stroke_max_m))
    return Status::failure("stroke must satisfy min < max");
  if (!(c.neutral_position_m >= c.stroke_min_m && c.neutral_position_m <= c.stroke_max_m)) {
    return Status::failure("x0 must lie within the stroke");
  }
  if (!(c.max_speed_m_s > 0.0) || !std::isfinite(c.max_speed_m_s)) return Status::failure("max speed must be > 0");
  return Status::success();
}

BatteryBalancer::BatteryBalancer(const BalancerConfig &config) : config_(config), position_(config.neutral_position_m) {
  out_.position = position_;
}

Status BatteryBalancer::setConfig(const BalancerConfig &config) {
  Status status = validate(config);
  if (status) {
    config_ = config;
  }
  return status;
}

void BatteryBalancer::reset(double carriage_position_m) {
  position_ = std::clamp(std::isfinite(carriage_position_m) ? carriage_position_m : config_.neutral_position_m,
                         config_.stroke_min_m, config_.stroke_max_m);
  out_ = BalancerOutput{};
  out_.position = position_;
}

const BalancerOutput &BatteryBalancer::update(const Eigen::Vector3d &arm_com_body_m,
                                              const Eigen::Vector3d &gravity_body_m_s2, double dt) {
  if (!arm_com_body_m.allFinite() || !gravity_body_m_s2.allFinite() || !std::isfinite(dt) || dt < 0.0) {
    out_.hold = true;  // keep the carriage where it is
    out_.position = position_;
    return out_;
  }
  const double xg = arm_com_body_m.x() - config_.arm_reference_com_m.x();
  const double target = config_.neutral_position_m + config_.gain * xg;
  const double limited = std::clamp(target, config_.stroke_min_m, config_.stroke_max_m);
  const double maxStep = config_.max_speed_m_s * dt;
  const double next = position_ + std::clamp(limited - position_, -maxStep, maxStep);
  out_.hold = false;
  out_.target = target;
  out_.stroke_limited = limited != target;
  out_.speed_limited = next != limited;
  position_ = next;
  out_.position = position_;
  const Eigen::Vector3d first_moment = config_.arm_mass_kg * (arm_com_body_m - config_.arm_reference_com_m) +
                                      config_.battery_mass_kg * (position_ - config_.neutral_position_m) * Eigen::Vector3d::UnitX();
  out_.residual_moment_kg_m = first_moment.x();
  out_.residual_torque_nm = first_moment.cross(gravity_body_m_s2);
  return out_;
}

}  // namespace omnindt::arm
