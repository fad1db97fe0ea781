#include "ArmController.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>

#include "armmod/ArmCommon.hpp"
#include "ulog/log.hpp"

namespace omnindt {

using arm::InteractionPhase;
using arm::JointVector;
using arm::Pose;
using arm::Vector6;
using Eigen::Vector3d;

arm::InteractionConfig interactionConfigFrom(double rate_hz, double ma_t, double ma_r, double kpa_t, double kpa_r,
                                               double kda_t, double kda_r, double kpf, double kdf, double c_gain) {
  arm::InteractionConfig c;
  c.dt = 1.0 / rate_hz;
  c.impedance_mass << ma_t, ma_t, ma_t, ma_r, ma_r, ma_r;
  c.impedance_stiffness << kpa_t, kpa_t, kpa_t, kpa_r, kpa_r, kpa_r;
  c.impedance_damping << kda_t, kda_t, kda_t, kda_r, kda_r, kda_r;
  c.force_gain_p = kpf;
  c.force_gain_d = kdf;
  c.force_loop_gain = c_gain;
  return c;
}

ArmController::ArmController(std::unique_ptr<arm::ArmModel> model)
    : WorkItem("arm_controller", platform::wq_configurations::arm_ctrl), model_(std::move(model)) {
  ModuleParams::updateParams();
  controller_ = std::make_unique<arm::InteractionController>(*model_, buildConfig());
  updateParams();
}

ArmController::~ArmController() { Deinit(); }

std::unique_ptr<ArmController> ArmController::create(platform::Shell &, const platform::Args &args, std::string &error) {
  const Expected<std::string> path = armmod::urdfPathFromArgs(args);
  if (!path) {
    error = path.error();
    return nullptr;
  }
  auto model = arm::ArmModel::fromFile(path.value());
  if (!model) {
    error = "arm_controller: " + model.error();
    return nullptr;
  }
  auto module = std::make_unique<ArmController>(std::make_unique<arm::ArmModel>(std::move(model).value()));
  if (const Status valid = arm::validate(module->buildConfig()); !valid) {
    error = "arm_controller: parameters invalid: " + valid.error();
    return nullptr;
  }
  module->rate_hz_ = module->param_rate_.get();
  module->ScheduleOnInterval(static_cast<hrt_abstime>(1e6 / module->rate_hz_));
  return module;
}

arm::InteractionConfig ArmController::buildConfig() const {
  auto d = [](float v) { return static_cast<double>(v); };
  arm::InteractionConfig c = interactionConfigFrom(
      param_rate_.get(), d(param_ma_t_.get()), d(param_ma_r_.get()), d(param_kpa_t_.get()), d(param_kpa_r_.get()),
      d(param_kda_t_.get()), d(param_kda_r_.get()), d(param_kpf_.get()), d(param_kdf_.get()), d(param_c_gain_.get()));
  c.stiffness_initial_n_m = d(param_k_init_.get());
  c.force_rise_rate_n_s = d(param_f_rise_.get());
  c.force_release_rate_n_s = d(param_f_rel_.get());
  c.blend_time_s = d(param_blend_t_.get());
  c.approach_speed_limit_m_s = d(param_v_appr_.get());
  c.touch_speed_m_s = d(param_v_touch_.get());
  c.contact_force_n = d(param_f_contact_.get());
  c.contact_loss_force_n = d(param_f_loss_.get());
  c.contact_loss_time_s = d(param_t_loss_.get());
  c.max_retouches = param_retouch_.get();
  c.abort_force_n = d(param_f_abort_.get());
  c.abort_torque_nm = d(param_m_abort_.get());
  c.gain_filter_time_s = d(param_gain_tau_.get());
  return c;
}

void ArmController::updateParams() {
  ModuleParams::updateParams();
  mount_ = arm_geometry_.mount();
  home_ = arm_geometry_.home();
  // Gains reach the law through its first-order filter (no step); a refused set keeps the old one.
  const Status status = controller_->setConfig(buildConfig());
  config_error_ = status.error();  // empty once a set is accepted
  if (!status) {
    OMNI_WARN("arm_controller: parameters refused (%s); keeping the previous configuration", config_error_.c_str());
  } else if (rate_hz_ != param_rate_.get()) {
    rate_hz_ = param_rate_.get();
    ScheduleOnInterval(static_cast<hrt_abstime>(1e6 / rate_hz_));
  }
}

void ArmController::Run() {
  if (parameter_update_sub_.updated()) {
    parameter_update_s u;
    parameter_update_sub_.update(&u);
    updateParams();
  }
  const hrt_abstime now = hrt_absolute_time();
  arm_joint_state_s js;
  if (joint_sub_.update(&js)) {
    JointVector q;
    for (int i = 0; i < arm::kJoints; ++i) q[i] = static_cast<double>(js.position[i]);
    if (q.allFinite()) {
      measured_ = q;
      have_joints_ = true;
    }
  }
  wrench_sub_.update(&wrench_);
  if (setpoint_sub_.update(&setpoint_)) {
    // Streamed: this sample came within the timeout of the previous one (ndt_mission streams at
    // NDT_RATE_HZ); a one-off command (a test, a companion, the shell) is not watched.
    const hrt_abstime timeout = static_cast<hrt_abstime>(param_sp_tmo_.get()) * 1000u;
    setpoint_streamed_ = setpoint_received_ != 0 && now - setpoint_received_ <= timeout;
    setpoint_received_ = now;
  }
  vehicle_attitude_s att;
  if (attitude_sub_.update(&att)) {
    const Eigen::Quaterniond q = armmod::quatFrom(att.q);
    if (q.coeffs().allFinite() && q.norm() > 0.5) attitude_ = q.normalized();
  }
  const Vector3d gravity_base = mount_.linear().transpose() * armmod::gravityBody(attitude_);

  mode_ = setpoint_.timestamp != 0 ? setpoint_.mode : arm_setpoint_s::MODE_IDLE;
  if (mode_ > arm_setpoint_s::MODE_HOLD) mode_ = arm_setpoint_s::MODE_HOLD;  // unknown mode: safest is to hold
  // A streamed setpoint that stops (ndt_mission stopped or hung) must not leave the probe pushing
  // or advancing: retract to its pose on our own. One-off setpoints are exempt (a person or a
  // script drives the arm and stops it with another command).
  const bool from_shell = setpoint_.timestamp != 0 && setpoint_.timestamp == shell_setpoint_stamp_;
  const hrt_abstime sp_timeout = static_cast<hrt_abstime>(param_sp_tmo_.get()) * 1000u;
  const bool sp_stale = setpoint_streamed_ && !from_shell && now - setpoint_received_ > sp_timeout;
  if (sp_stale && (mode_ == arm_setpoint_s::MODE_APPROACH || mode_ == arm_setpoint_s::MODE_CONTACT)) {
    if (!setpoint_stale_) {
      OMNI_WARN("arm_controller: arm_setpoint silent > %d ms in %s: retracting on its own", param_sp_tmo_.get(),
                mode_ == arm_setpoint_s::MODE_CONTACT ? "contact" : "approach");
    }
    setpoint_stale_ = true;
    mode_ = arm_setpoint_s::MODE_RETRACT;
  } else if (!sp_stale && setpoint_stale_) {
    setpoint_stale_ = false;
    OMNI_INFO("arm_controller: arm_setpoint back");
  }
  if (!have_joints_) {
    hold_reason_ = arm_status_s::HOLD_NOT_INITIALISED;
    return;
  }
  // IDLE: follow the measured joints so that the first command continues from where the arm is.
  // Leaving HOLD re-seeds the law from its own last command (phases restart in Approach).
  if (mode_ == arm_setpoint_s::MODE_IDLE || !synced_) {
    controller_->reset(measured_);
    synced_ = mode_ != arm_setpoint_s::MODE_IDLE;
  } else if (last_mode_ == arm_setpoint_s::MODE_HOLD && mode_ != arm_setpoint_s::MODE_HOLD) {
    controller_->reset(controller_->output().position);
  }
  last_mode_ = mode_;
  if (mode_ == arm_setpoint_s::MODE_IDLE) {
    hold_reason_ = arm_status_s::HOLD_NONE;
    publish(now, js.timestamp_sample, controller_->output(), false, gravity_base);
    return;
  }
  if (mode_ == arm_setpoint_s::MODE_HOLD) {
    hold_reason_ = arm_status_s::HOLD_COMMANDED;
    publish(now, js.timestamp_sample, controller_->output(), true, gravity_base);
    return;
  }

  arm::InteractionSetpoint sp;
  if (mode_ == arm_setpoint_s::MODE_HOME) {
    sp.desired_tool = model_->toolPose(home_);
  } else {
    const Eigen::Quaterniond q = armmod::quatFrom(setpoint_.q);
    sp.desired_tool.linear() = q.norm() > 0.5 ? q.normalized().toRotationMatrix()
                                             : Eigen::Matrix3d::Constant(std::numeric_limits<double>::quiet_NaN());
    sp.desired_tool.translation() = armmod::vec3(setpoint_.position);
  }
  const double fd_max = static_cast<double>(param_fd_.get());
  const double fd = static_cast<double>(setpoint_.force);
  sp.desired_force_n = std::isnan(fd) ? fd_max : std::min(fd, fd_max);  // negative: refused by the law (hold)
  desired_force_n_ = sp.desired_force_n;
  // Stowing and backing off: the arm never follows a pull along the probe axis (a +5 N F/T bias
  // jump had it follow the phantom force and hammer the wall at up to 94 N).
  sp.back_off_only = mode_ == arm_setpoint_s::MODE_HOME || mode_ == arm_setpoint_s::MODE_RETRACT;
  sp.requested = mode_ == arm_setpoint_s::MODE_CONTACT   ? InteractionPhase::Contact
                 : mode_ == arm_setpoint_s::MODE_RETRACT ? InteractionPhase::Retract
                                                         : InteractionPhase::Approach;
  arm::InteractionInput in;
  for (int k = 0; k < 3; ++k) {
    in.ft_wrench[k] = static_cast<double>(wrench_.force[k]);
    in.ft_wrench[3 + k] = static_cast<double>(wrench_.torque[k]);
  }
  const hrt_abstime timeout = static_cast<hrt_abstime>(param_ft_tmo_.get()) * 1000u;
  in.ft_valid = wrench_.valid && wrench_.timestamp != 0 && now - wrench_.timestamp <= timeout;
  in.gravity_base = gravity_base;
  in.ft_force_deadband_n = static_cast<double>(param_fts_db_f_.get());
  const arm::InteractionOutput &out = controller_->update(sp, in);
  if (out.hold) {
    ++holds_;
    const std::string_view r = out.hold_reason;
    hold_reason_ = r.find("F/T") != std::string_view::npos            ? arm_status_s::HOLD_FT_INVALID
                   : r.find("not initialised") != std::string_view::npos ? arm_status_s::HOLD_NOT_INITIALISED
                   : (r.find("setpoint") != std::string_view::npos || r.find("desired") != std::string_view::npos)
                       ? arm_status_s::HOLD_SETPOINT_INVALID
                       : arm_status_s::HOLD_OTHER;
  } else {
    hold_reason_ = arm_status_s::HOLD_NONE;
  }
  if (out.reach_limited) {
    if (!was_reach_limited_) {
      OMNI_WARN("arm_controller: tool setpoint out of reach, the arm stops short of its stretched configuration");
    }
    ++reach_limited_cycles_;
  }
  was_reach_limited_ = out.reach_limited;
  publish(now, js.timestamp_sample, out, true, gravity_base);
}

void ArmController::publish(hrt_abstime now, hrt_abstime sample, const arm::InteractionOutput &out, bool commanding,
                            const Vector3d &gravity_base) {
  const JointVector q = out.position;
  if (commanding) {
    arm_joint_setpoint_s js{};
    js.timestamp = now;
    js.timestamp_sample = sample;
    for (int i = 0; i < arm::kJoints; ++i) {
      js.position[i] = static_cast<float>(q[i]);
      js.velocity[i] = out.hold ? 0.f : static_cast<float>(out.velocity[i]);
    }
    joint_sp_pub_.publish(js);
  }

  // The library's reaction includes the weight; the feed-forward carries the rest (contact and
  // link motion), since the arm's weight is in VEH_MASS and its torque in the balancer's instance.
  // The law's own pass gives the tip and the CoM; only a held or idle command needs one here.
  const bool fresh = commanding && !out.hold && synced_;
  const Pose tool = fresh ? out.tool_pose : model_->toolPose(q);
  const Vector3d com_base = fresh ? out.center_of_mass : model_->centerOfMass(q);
  const Vector3d com_body = mount_ * com_base;
  Vector6 weight;
  weight << model_->mass() * gravity_base, com_base.cross(model_->mass() * gravity_base);
  const Vector6 reaction = fresh ? out.base_reaction : weight;
  auto to_body = [&](const Vector6 &w, Vector3d &f, Vector3d &m) {
    f = mount_.linear() * w.head<3>();
    m = mount_.linear() * w.tail<3>() + mount_.translation().cross(f);
  };
  Vector3d f_all, m_all, f_ff, m_ff;
  to_body(reaction, f_all, m_all);
  to_body(reaction - weight, f_ff, m_ff);
  // Lead: the wrench reaches the rotors tens of ms late; advance it by its (low-passed) rate.
  Vector6 ff;
  ff << f_ff, m_ff;
  const double dt = 1.0 / rate_hz_;
  if (fresh && ff_have_previous_ && ff.allFinite()) {
    ff_rate_ += (1.0 - std::exp(-2.0 * M_PI * 10.0 * dt)) * ((ff - ff_previous_) / dt - ff_rate_);
  } else {
    ff_rate_.setZero();
  }
  ff_previous_ = ff;
  ff_have_previous_ = fresh && ff.allFinite();
  Vector6 ff_led = ff + static_cast<double>(param_ff_lead_.get()) * ff_rate_;
  // Lead on the contact force predicted from the commanded motion: environment on tool along
  // the approach axis (−x of the task frame = −x of the tool), at the tip, moved to the body.
  // The predicted force λ + τ·dλ/dt is kept within [0, max(F_D, λ)]: an impact at the approach
  // speed (k̂·ẋ of thousands of N/s) must not kick the vehicle.
  if (fresh && out.contact_force_rate_n_s != 0.0) {
    const double lambda = std::max(out.contact_force_n, 0.0);
    const double lead = std::clamp(static_cast<double>(param_ff_pred_.get()) * out.contact_force_rate_n_s, -lambda,
                                   std::max(std::max(out.force_setpoint_n, lambda) - lambda, 0.0));
    Vector6 lead_base;
    lead_base.head<3>() = -lead * out.tool_pose.linear().col(0);
    lead_base.tail<3>() = out.tool_pose.translation().cross(lead_base.head<3>());
    Vector3d f_lead, m_lead;
    to_body(lead_base, f_lead, m_lead);
    ff_led.head<3>() += f_lead;
    ff_led.tail<3>() += m_lead;
  }
  f_ff = ff_led.head<3>();
  m_ff = ff_led.tail<3>();

  arm_status_s s{};
  s.timestamp = now;
  s.timestamp_sample = sample;
  s.mode = mode_;
  s.phase = static_cast<uint8_t>(out.phase);
  armmod::toFloat(tool.translation(), s.ee_position);
  armmod::toFloat(Eigen::Quaterniond(tool.linear()), s.ee_q);
  s.force_setpoint = static_cast<float>(out.force_setpoint_n);
  s.contact_force = static_cast<float>(out.contact_force_n);
  s.force_error = static_cast<float>(out.force_error_n);
  s.blend = static_cast<float>(out.blend);
  s.stiffness_estimate = static_cast<float>(out.stiffness_estimate_n_m);
  s.x_g = static_cast<float>(com_body.x());
  armmod::toFloat(com_body, s.com_body);
  armmod::toFloat(f_all, s.reaction_force);
  armmod::toFloat(m_all, s.reaction_torque);
  s.sigma_min = static_cast<float>(out.smallest_singular_value);
  s.contact = out.contact;
  s.contact_lost = out.contact_lost;
  s.retouches = static_cast<uint8_t>(out.retouches);
  s.aborted = out.aborted;
  s.hold = hold_reason_ != arm_status_s::HOLD_NONE;
  s.hold_reason = hold_reason_;
  status_pub_.publish(s);

  external_wrench_feedforward_s w{};
  w.timestamp = now;
  w.timestamp_sample = sample;
  armmod::toFloat(f_ff, w.force);
  armmod::toFloat(m_ff, w.torque);
  // In contact the base should yield along the approach axis: the wall holds it there and the
  // force loop owns the force (omni_control scales its feedback along it by OC_CONT_SCL).
  const bool pushing = fresh && out.phase != arm::InteractionPhase::Approach && out.blend > 0.5 && out.contact;
  armmod::toFloat(pushing ? Vector3d(mount_.linear() * out.tool_pose.linear().col(0)) : Vector3d::Zero(), w.compliant_axis);
  w.valid = fresh && f_ff.allFinite() && m_ff.allFinite();
  wrench_ff_pub_.publish(w);

  // The base along the approach axis, measured by the arm against the surface: the reference is
  // taken once the contact has loaded to ARM_OFS_READY of F_D (the compression while the force
  // rises is not base motion). The extension is the measured joints' (the commanded ones lead
  // them by the servo lag: 2-3 mm while the contact loads on a soft surface).
  const Vector3d axis_base = out.tool_pose.linear().col(0);
  const double extension = have_joints_ ? axis_base.dot(model_->toolPose(measured_).translation())
                                        : std::numeric_limits<double>::quiet_NaN();
  // Only while λ stays within (1 − ARM_OFS_READY)·F_D of F_D: outside it the contact is not
  // what the offset assumes (loading, a bounce, an F/T fault that reads a force jump as
  // compression), and the base falls back to the estimate; a new reference follows the dwell.
  const bool in_band = std::abs(out.contact_force_n - desired_force_n_) <=
                       (1.0 - static_cast<double>(param_ofs_ready_.get())) * desired_force_n_;
  contact_offset_.update(pushing && in_band, in_band, extension, out.contact_force_n, out.stiffness_estimate_n_m, dt);
  arm_contact_offset_s c{};
  c.timestamp = now;
  c.timestamp_sample = sample;
  armmod::toFloat(contact_offset_.valid() ? Vector3d(mount_.linear() * axis_base) : Vector3d::Zero(), c.axis);
  c.offset = static_cast<float>(contact_offset_.offsetM());
  c.rate = static_cast<float>(contact_offset_.rateMS());
  c.valid = contact_offset_.valid();
  contact_offset_pub_.publish(c);
}

int ArmController::custom_command(platform::Shell &shell, const platform::Args &args) {
  if (args[1] != "setpoint") return -1;
  static const char *const kUsage =
      "arm_controller setpoint home|approach|contact [force_N]|retract|hold|idle   (force <= ARM_FD, default ARM_FD)";
  if (args.size() < 3) return shell.usage("arm_controller", kUsage);
  const std::string &what = args[2];
  arm_setpoint_s s{};
  double force = param_fd_.get();
  if (what == "idle") {
    s.mode = arm_setpoint_s::MODE_IDLE;
  } else if (what == "home") {
    s.mode = arm_setpoint_s::MODE_HOME;
  } else if (what == "approach") {
    s.mode = arm_setpoint_s::MODE_APPROACH;
  } else if (what == "contact") {
    s.mode = arm_setpoint_s::MODE_CONTACT;
  } else if (what == "retract") {
    s.mode = arm_setpoint_s::MODE_RETRACT;
  } else if (what == "hold") {
    s.mode = arm_setpoint_s::MODE_HOLD;
  } else {
    return shell.usage("arm_controller", kUsage);
  }
  const bool takes_force = s.mode == arm_setpoint_s::MODE_CONTACT;
  if (args.size() > (takes_force ? 4u : 3u) ||
      (args.size() == 4 && (!platform::parse_double(args[3], force) || !(force >= 0.0) ||
                            force > static_cast<double>(param_fd_.get())))) {
    return shell.usage("arm_controller", kUsage);
  }
  const bool needs_pose = s.mode == arm_setpoint_s::MODE_APPROACH || s.mode == arm_setpoint_s::MODE_CONTACT ||
                          s.mode == arm_setpoint_s::MODE_RETRACT;
  if (needs_pose && !shell_pose_latched_) {
    if (!have_joints_) {
      shell.out() << "arm_controller: no arm_joint_state yet, no tip pose to latch\n";
      return 1;
    }
    shell_pose_ = model_->toolPose(measured_);
    shell_pose_latched_ = true;
  }
  if (s.mode == arm_setpoint_s::MODE_IDLE || s.mode == arm_setpoint_s::MODE_HOME) shell_pose_latched_ = false;
  s.timestamp = hrt_absolute_time();
  armmod::toFloat(Eigen::Vector3d(shell_pose_.translation()), s.position);
  armmod::toFloat(Eigen::Quaterniond(shell_pose_.linear()), s.q);
  s.force = static_cast<float>(force);
  shell_setpoint_stamp_ = s.timestamp;
  shell_setpoint_pub_.publish(s);
  return 0;
}

void ArmController::print_status(std::ostream &out) const {
  const arm::InteractionOutput &o = controller_->output();
  static const char *const modes[] = {"idle", "home", "approach", "contact", "retract", "hold"};
  static const char *const phases[] = {"approach", "contact", "retract"};
  char line[400];
  std::snprintf(line, sizeof(line),
                "%d Hz, mode %s, phase %s (blend %.2f), F_D %.3f N, lambda %.3f N, contact %d lost %d abort %d, "
                "k_hat %.3g N/m, sigma_min %.3f%s, %s%s (%llu held cycles, %llu at the reach bound)%s%s\n",
                rate_hz_, modes[std::min<int>(mode_, 5)], phases[std::min<int>(static_cast<int>(o.phase), 2)], o.blend,
                o.force_setpoint_n, o.contact_force_n, o.contact, o.contact_lost, o.aborted, o.stiffness_estimate_n_m,
                o.smallest_singular_value, o.reach_limited ? " (reach bound)" : "", o.hold ? "HOLD: " : "running",
                o.hold ? std::string(o.hold_reason).c_str() : "", static_cast<unsigned long long>(holds_),
                static_cast<unsigned long long>(reach_limited_cycles_), config_error_.empty() ? "" : ", last parameter error: ",
                config_error_.c_str());
  out << line;
  const Eigen::Vector3d tip = model_->toolPose(o.position).translation();
  std::snprintf(line, sizeof(line), "  q_cmd [%.3f %.3f %.3f %.3f %.3f] rad, tip (%.3f %.3f %.3f) m in arm base\n",
                o.position[0], o.position[1], o.position[2], o.position[3], o.position[4], tip.x(), tip.y(), tip.z());
  out << line;
}

}  // namespace omnindt

void register_module_arm_controller(platform::ModuleRegistry &registry, platform::Shell &shell) {
  registry.add(shell, platform::make_module_info<omnindt::ArmController>(
                          "arm_controller", "arm parallel force-impedance control -> joint position setpoints",
                          "  start [-u <urdf>]\n"
                          "  setpoint home|approach|contact [force_N]|retract|hold|idle  publish arm_setpoint; the tip\n"
                          "      pose is the current tip, latched at the first approach/contact/retract (cleared by home/idle)\n"));
}
