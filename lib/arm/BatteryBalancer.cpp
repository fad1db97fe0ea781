#include "arm/BatteryBalancer.hpp"

#include <algorithm>
#include <cmath>

namespace omnindt::arm {

Status validate(const BalancerConfig &c) {
  if (!(c.armMass >= 0.0) || !(c.batteryMass > 0.0) || !std::isfinite(c.armMass) || !std::isfinite(c.batteryMass))
    return Status::failure("masses must be finite, battery mass > 0");
  if (!std::isfinite(c.gain) || !std::isfinite(c.neutralPosition) || !c.armReferenceCom.allFinite())
    return Status::failure("gain, neutral position and reference CoM must be finite");
  if (!(c.strokeMin < c.strokeMax) || !std::isfinite(c.strokeMin) || !std::isfinite(c.strokeMax))
    return Status::failure("stroke must satisfy min < max");
  if (!(c.neutralPosition >= c.strokeMin && c.neutralPosition <= c.strokeMax)) {
    return Status::failure("x0 must lie within the stroke");
  }
  if (!(c.maxSpeed > 0.0) || !std::isfinite(c.maxSpeed)) return Status::failure("max speed must be > 0");
  return Status::success();
}

BatteryBalancer::BatteryBalancer(const BalancerConfig &config) : config_(config), position_(config.neutralPosition) {
  out_.position = position_;
}

Status BatteryBalancer::setConfig(const BalancerConfig &config) {
  Status status = validate(config);
  if (status) {
    config_ = config;
  }
  return status;
}

void BatteryBalancer::reset(double carriagePosition) {
  position_ = std::clamp(std::isfinite(carriagePosition) ? carriagePosition : config_.neutralPosition,
                         config_.strokeMin, config_.strokeMax);
  out_ = BalancerOutput{};
  out_.position = position_;
}

const BalancerOutput &BatteryBalancer::update(const Eigen::Vector3d &armComBody, const Eigen::Vector3d &gravityBody,
                                              double dt) {
  if (!armComBody.allFinite() || !gravityBody.allFinite() || !std::isfinite(dt) || dt < 0.0) {
    out_.hold = true;  // keep the carriage where it is
    out_.position = position_;
    return out_;
  }
  const double xg = armComBody.x() - config_.armReferenceCom.x();
  const double target = config_.neutralPosition + config_.gain * xg;
  const double limited = std::clamp(target, config_.strokeMin, config_.strokeMax);
  const double maxStep = config_.maxSpeed * dt;
  const double next = position_ + std::clamp(limited - position_, -maxStep, maxStep);
  out_.hold = false;
  out_.target = target;
  out_.strokeLimited = limited != target;
  out_.speedLimited = next != limited;
  position_ = next;
  out_.position = position_;
  const Eigen::Vector3d firstMoment = config_.armMass * (armComBody - config_.armReferenceCom) +
                                      config_.batteryMass * (position_ - config_.neutralPosition) * Eigen::Vector3d::UnitX();
  out_.residualMoment = firstMoment.x();
  out_.residualTorque = firstMoment.cross(gravityBody);
  return out_;
}

}  // namespace omnindt::arm
