#include "BatteryBalancerModule.hpp"

#include "ulog/log.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "armmod/ArmCommon.hpp"

namespace omnindt {

using Eigen::Vector3d;

BatteryBalancerModule::BatteryBalancerModule(std::unique_ptr<arm::ArmModel> model)
    : WorkItem("battery_balancer", platform::wq_configurations::lp_default), model_(std::move(model)) {
  ModuleParams::updateParams();
  balancer_ = std::make_unique<arm::BatteryBalancer>(buildConfig());
  balancer_->reset(description_.values().battery_x0_m);
  updateParams();
}

BatteryBalancerModule::~BatteryBalancerModule() { Deinit(); }

std::unique_ptr<BatteryBalancerModule> BatteryBalancerModule::create(platform::Shell &, const platform::Args &args,
                                                                     std::string &error) {
  const Expected<std::string> path = armmod::urdfPathFromArgs(args);
  if (!path) {
    error = path.error();
    return nullptr;
  }
  auto model = arm::ArmModel::fromFile(path.value());
  if (!model) {
    error = "battery_balancer: " + model.error();
    return nullptr;
  }
  auto module = std::make_unique<BatteryBalancerModule>(std::make_unique<arm::ArmModel>(std::move(model).value()));
  if (const Status valid = arm::validate(module->buildConfig()); !valid) {
    error = "battery_balancer: parameters invalid: " + valid.error();
    return nullptr;
  }
  module->rate_hz_ = module->param_rate_.get();
  module->ScheduleOnInterval(static_cast<hrt_abstime>(1e6 / module->rate_hz_));
  return module;
}

arm::BalancerConfig BatteryBalancerModule::buildConfig() const {
  const vehicle::DescriptionValues v = description_.values();
  arm::BalancerConfig c;
  c.arm_mass_kg = model_->mass();
  c.battery_mass_kg = v.battery_mass_kg;
  c.gain = param_k_auto_.get() ? arm::BatteryBalancer::balancingGain(c.arm_mass_kg, c.battery_mass_kg)
                               : static_cast<double>(param_k_.get());
  c.neutral_position_m = v.battery_x0_m;
  // Reference: the arm CoM (body) in the home pose, where x0 balances the airframe.
  const arm::Pose mount = arm_geometry_.mount();
  arm::JointVector home;
  home = arm_geometry_.home();
  c.arm_reference_com_m = mount * model_->centerOfMass(home);
  c.stroke_min_m = v.battery_x_min_m;
  c.stroke_max_m = v.battery_x_max_m;
  c.max_speed_m_s = v.battery_rate_m_s;
  return c;
}

void BatteryBalancerModule::updateParams() {
  ModuleParams::updateParams();
  const Status status = balancer_->setConfig(buildConfig());
  config_error_ = status.error();  // empty once a set is accepted
  if (!status) {
    OMNI_WARN("battery_balancer: parameters refused (%s); keeping the previous configuration", config_error_.c_str());
  }
}

void BatteryBalancerModule::Run() {
  if (parameter_update_sub_.updated()) {
    parameter_update_s u;
    parameter_update_sub_.update(&u);
    updateParams();
  }
  const hrt_abstime now = hrt_absolute_time();
  const double dt = last_run_ != 0 ? std::min(1e-6 * static_cast<double>(now - last_run_), 0.1) : 1.0 / rate_hz_;
  last_run_ = now;
  status_sub_.update(&status_);
  vehicle_attitude_s att;
  if (attitude_sub_.update(&att)) {
    const Eigen::Quaterniond q = armmod::quatFrom(att.q);
    if (q.coeffs().allFinite() && q.norm() > 0.5) attitude_ = q.normalized();
  }
  const bool fresh = status_.timestamp != 0 && now - status_.timestamp <= static_cast<hrt_abstime>(param_tmo_.get()) * 1000u;
  const Vector3d com = armmod::vec3(status_.com_body);
  if (fresh && com.allFinite()) {
    out_ = balancer_->update(com, armmod::gravityBody(attitude_), dt);
  } else {
    out_.hold = true;  // no arm information: the carriage stays where it is
  }

  battery_carriage_s c{};
  c.timestamp = now;
  c.position_setpoint = static_cast<float>(out_.position);
  c.target = static_cast<float>(out_.target);
  c.x_g = static_cast<float>(com.x());
  armmod::toFloat(out_.residual_torque_nm, c.residual_torque);
  c.residual_moment = static_cast<float>(out_.residual_moment_kg_m);
  c.stroke_limited = out_.stroke_limited;
  c.speed_limited = out_.speed_limited;
  c.hold = out_.hold;
  carriage_pub_.publish(c);

  external_wrench_feedforward_s w{};
  w.timestamp = w.timestamp_sample = now;
  armmod::toFloat(out_.residual_torque_nm, w.torque);
  w.valid = fresh && !out_.hold && out_.residual_torque_nm.allFinite();
  wrench_ff_pub_.publish(w);
}

void BatteryBalancerModule::print_status(std::ostream &out) const {
  char line[320];
  std::snprintf(line, sizeof(line),
                "carriage %.3f m (target %.3f)%s%s%s, residual moment %.4f kg m, torque (%.3f %.3f %.3f) N m%s%s\n",
                out_.position, out_.target, out_.stroke_limited ? ", stroke limited" : "",
                out_.speed_limited ? ", speed limited" : "", out_.hold ? ", HOLD" : "", out_.residual_moment_kg_m,
                out_.residual_torque_nm.x(), out_.residual_torque_nm.y(), out_.residual_torque_nm.z(),
                config_error_.empty() ? "" : ", last parameter error: ", config_error_.c_str());
  out << line;
}

}  // namespace omnindt

void register_module_battery_balancer(platform::ModuleRegistry &registry, platform::Shell &shell) {
  registry.add(shell, platform::make_module_info<omnindt::BatteryBalancerModule>(
                          "battery_balancer", "battery carriage follows the arm CoM; residual CoM torque feed-forward",
                          "  start [-u <urdf>]\n"));
}
