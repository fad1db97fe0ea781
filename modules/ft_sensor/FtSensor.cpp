#include "FtSensor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "armmod/ArmCommon.hpp"
#include "ulog/log.hpp"

namespace omnindt {

using arm::Vector6;
using Eigen::Vector3d;

FtSensor::FtSensor(std::unique_ptr<arm::ArmModel> model)
    : WorkItem("ft_sensor", platform::wq_configurations::arm_ctrl), model_(std::move(model)) {
  ModuleParams::updateParams();
  processor_ = std::make_unique<arm::FtProcessor>(model_->ftPayload(), buildConfig());
  updateParams();
}

FtSensor::~FtSensor() { Deinit(); }

std::unique_ptr<FtSensor> FtSensor::create(platform::Shell &, const platform::Args &args, std::string &error) {
  const Expected<std::string> path = armmod::urdfPathFromArgs(args);
  if (!path) {
    error = path.error();
    return nullptr;
  }
  auto model = arm::ArmModel::fromFile(path.value());
  if (!model) {
    error = "ft_sensor: " + model.error();
    return nullptr;
  }
  auto module = std::make_unique<FtSensor>(std::make_unique<arm::ArmModel>(std::move(model).value()));
  if (const Status valid = arm::validate(module->buildConfig()); !valid) {
    error = "ft_sensor: parameters invalid: " + valid.error();
    return nullptr;
  }
  if (!module->raw_sub_.registerCallback()) {
    error = "ft_sensor: cannot register the sensor_ft_raw callback";
    return nullptr;
  }
  module->ScheduleOnInterval(kCheckUs);
  return module;
}

arm::FtConfig FtSensor::buildConfig() const {
  auto d = [](float v) { return static_cast<double>(v); };
  arm::FtConfig c;
  c.low_pass_cutoff_hz = d(param_lp_.get());
  c.force_deadband_n = d(param_db_f_.get());
  c.torque_deadband_nm = d(param_db_t_.get());
  c.stale_timeout_s = 1e-3 * param_stale_.get();
  const double f = d(param_sat_f_.get()), t = d(param_sat_t_.get());
  c.saturation << f, f, f, t, t, t;
  c.tare_samples = param_tare_n_.get();
  c.tare_max_joint_speed_rad_s = d(param_tare_qd_.get());
  c.tare_max_force_std_n = d(param_tare_fstd_.get());
  c.tare_max_torque_std_nm = d(param_tare_tstd_.get());
  c.tare_blend_time_s = d(param_tare_blend_.get());
  return c;
}

void FtSensor::updateParams() {
  ModuleParams::updateParams();
  mount_ = arm_geometry_.mount();
  const Status status = processor_->setConfig(buildConfig());
  config_error_ = status.error();  // empty once a set is accepted
  if (!status) {
    OMNI_WARN("ft_sensor: parameters refused (%s); keeping the previous configuration", config_error_.c_str());
  }
}

void FtSensor::Run() {
  if (parameter_update_sub_.updated()) {
    parameter_update_s u;
    parameter_update_sub_.update(&u);
    updateParams();
  }
  arm_joint_state_s js;
  if (joint_sub_.update(&js)) {
    arm::JointVector q;
    double speed = 0.0;
    for (int i = 0; i < arm::kJoints; ++i) {
      q[i] = static_cast<double>(js.position[i]);
      speed = std::max(speed, std::abs(static_cast<double>(js.velocity[i])));
    }
    if (q.allFinite()) {
      q_ = q;
      have_joints_ = true;
    }
    joint_speed_ = std::isfinite(speed) ? speed : 1e9;  // unknown speed: never "still"
  }
  vehicle_attitude_s att;
  if (attitude_sub_.update(&att)) {
    const Eigen::Quaterniond q = armmod::quatFrom(att.q);
    if (q.coeffs().allFinite() && q.norm() > 0.5) attitude_ = q.normalized();
  }

  ft_sensor_command_s command;
  if (command_sub_.update(&command) && command.command == ft_sensor_command_s::COMMAND_TARE) {
    // Same tare as the shell's; a moving arm makes the processor refuse it (TARE_REFUSED_MOVING).
    tare_command_id_ = command.command_id;
    processor_->startTare();
  }

  sensor_ft_raw_s raw;
  bool any = false;
  while (raw_sub_.update(&raw)) {
    if (!have_joints_) continue;  // no F/T frame without the joints: stays invalid (stale)
    arm::FtSample s;
    s.timestamp_us = raw.timestamp_sample;
    for (int k = 0; k < 3; ++k) {
      s.raw[k] = static_cast<double>(raw.force[k]);
      s.raw[3 + k] = static_cast<double>(raw.torque[k]);
    }
    // Gravity in the F/T frame: body attitude, mounting rotation, F/T frame from the joints.
    const Eigen::Matrix3d r_base_ft = model_->ftPose(q_).linear();
    s.gravity = (mount_.linear() * r_base_ft).transpose() * armmod::gravityBody(attitude_);
    s.joint_speed_rad_s = joint_speed_;
    publish(processor_->update(s), raw.timestamp_sample);
    ++samples_;
    any = true;
  }
  if (!any) {
    // The periodic check: a silent sensor becomes stale (and invalid) for the controller.
    const arm::FtOutput &out = processor_->check(hrt_absolute_time());
    if (out.flags & arm::kFtStale) publish(out, out.timestamp_us);
  }
}

void FtSensor::publish(const arm::FtOutput &out, hrt_abstime sample) {
  ft_sensor_wrench_s w{};
  w.timestamp = hrt_absolute_time();
  w.timestamp_sample = sample;
  for (int k = 0; k < 3; ++k) {
    w.force[k] = static_cast<float>(out.wrench[k]);
    w.torque[k] = static_cast<float>(out.wrench[3 + k]);
  }
  w.valid = out.valid;
  w.stale = (out.flags & arm::kFtStale) != 0;
  w.saturated = (out.flags & arm::kFtSaturated) != 0;
  w.not_finite = (out.flags & arm::kFtNotFinite) != 0;
  w.tared = processor_->tared();
  w.tare_state = static_cast<uint8_t>(processor_->tareState());
  w.tare_command_id = tare_command_id_;
  wrench_pub_.publish(w);
}

int FtSensor::custom_command(platform::Shell &shell, const platform::Args &args) {
  if (args[1] == "tare") {
    if (args.size() != 2) return shell.usage("ft_sensor", "ft_sensor tare");
    if (!have_joints_) {
      shell.out() << "ft_sensor: no arm_joint_state yet, cannot tare\n";
      return 1;
    }
    if (joint_speed_ > static_cast<double>(param_tare_qd_.get())) {
      shell.out() << "ft_sensor: tare refused, the arm is moving\n";
      return 1;
    }
    processor_->startTare();
    shell.out() << "ft_sensor: tare started (" << param_tare_n_.get() << " samples); see `ft_sensor status`\n";
    return 0;
  }
  return -1;
}

void FtSensor::print_status(std::ostream &out) const {
  static const char *const tare[] = {"idle", "collecting", "done", "refused: arm moving", "refused: wrench noisy"};
  const arm::FtOutput &o = processor_->output();
  const Vector6 &b = processor_->bias();
  char line[400];
  std::snprintf(line, sizeof(line),
                "%llu samples, %s (flags 0x%x: stale %d saturated %d not finite %d not tared %d), tare %s\n"
                "  wrench [%.3f %.3f %.3f N | %.4f %.4f %.4f N m]\n  bias   [%.3f %.3f %.3f N | %.4f %.4f %.4f N m]%s%s\n",
                static_cast<unsigned long long>(samples_), o.valid ? "valid" : "INVALID", o.flags,
                (o.flags & arm::kFtStale) != 0, (o.flags & arm::kFtSaturated) != 0, (o.flags & arm::kFtNotFinite) != 0,
                (o.flags & arm::kFtNotTared) != 0, tare[std::min<int>(static_cast<int>(processor_->tareState()), 4)],
                o.wrench[0], o.wrench[1], o.wrench[2], o.wrench[3], o.wrench[4], o.wrench[5], b[0], b[1], b[2], b[3],
                b[4], b[5], config_error_.empty() ? "" : "\n  last parameter error: ", config_error_.c_str());
  out << line;
}

}  // namespace omnindt

void register_module_ft_sensor(platform::ModuleRegistry &registry, platform::Shell &shell) {
  registry.add(shell, platform::make_module_info<omnindt::FtSensor>(
                          "ft_sensor", "F/T sensor: tare, payload gravity compensation, filter, validity",
                          "  start [-u <urdf>]\n  tare    average FTS_TARE_N still samples as the new bias\n"));
}
