#include "ArmSim.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "arm_controller/ArmCommon.hpp"

namespace omnindt {

using arm::JointVector;
using arm::Pose;
using arm::Vector6;
using Eigen::Vector3d;

ArmSim::ArmSim(arm::ArmModel model) : WorkItem("arm_sim", platform::wq_configurations::sim), model_(std::move(model)) {
  updateParams();
  rng_.seed(static_cast<uint64_t>(param_seed_.get()) * 7919u + 17u);
  // Fixed bias with seeded signs; the torque bias is 2 % of the force bias in N m.
  const double b = static_cast<double>(param_ft_bias_.get());
  for (int i = 0; i < 6; ++i) bias_[i] = (normal_(rng_) >= 0.0 ? 1.0 : -1.0) * (i < 3 ? b : 0.02 * b);
  q_ = arm_geometry_.home();
  target_ = q_;
  carriage_ = carriage_sp_ = static_cast<double>(param_bat_x0_.get());
  surface_on_ = param_surf_en_.get();
}

ArmSim::~ArmSim() { Deinit(); }

std::unique_ptr<ArmSim> ArmSim::create(platform::Shell &, const platform::Args &args, std::string &error) {
  std::string path;
  if (!armmod::urdf_path_from_args(args, path, error)) return nullptr;
  auto model = arm::ArmModel::fromFile(path);
  if (!model) {
    error = "arm_sim: " + model.error();
    return nullptr;
  }
  auto module = std::make_unique<ArmSim>(std::move(model).value());
  module->ScheduleOnInterval(kStepUs);
  return module;
}

void ArmSim::updateParams() {
  ModuleParams::updateParams();
  mount_ = arm_geometry_.mount();
  readSurface();
}

void ArmSim::readSurface() {
  surf_point_ = Vector3d(param_surf_n_.get(), param_surf_e_.get(), param_surf_d_.get());
  const Vector3d n(param_surf_nx_.get(), param_surf_ny_.get(), param_surf_nz_.get());
  if (n.norm() > 1e-6) surf_normal_ = n.normalized();
}

void ArmSim::Run() {
  if (parameter_update_sub_.updated()) {
    parameter_update_s u;
    parameter_update_sub_.update(&u);
    const bool was_on = param_surf_en_.get();
    updateParams();
    if (param_surf_en_.get() != was_on) surface_on_ = param_surf_en_.get();
  }
  const double dt = static_cast<double>(kStepUs) * 1e-6;
  const hrt_abstime now = hrt_absolute_time();

  // Servos: first order towards the (limit-clamped) command, then rate limited.
  arm_joint_setpoint_s sp;
  if (setpoint_sub_.update(&sp)) {
    for (int i = 0; i < arm::kJoints; ++i) {
      const double v = static_cast<double>(sp.position[i]);
      if (std::isfinite(v)) target_[i] = std::clamp(v, model_.limits().lower[i], model_.limits().upper[i]);
    }
  }
  const double tau = static_cast<double>(param_srv_tau_.get());
  const JointVector qd_prev = qd_;
  for (int i = 0; i < arm::kJoints; ++i) {
    const double rmax = std::min(static_cast<double>(param_srv_rmax_.get()), model_.limits().velocity[i]);
    const double rate = std::clamp((target_[i] - q_[i]) * (1.0 - std::exp(-dt / tau)) / dt, -rmax, rmax);
    q_[i] += rate * dt;
    qd_[i] = rate;
  }
  const JointVector qdd = (qd_ - qd_prev) / dt;

  // Battery carriage: first order, rate limited, along body X.
  battery_carriage_s bc;
  if (carriage_sub_.update(&bc) && std::isfinite(bc.position_setpoint)) carriage_sp_ = static_cast<double>(bc.position_setpoint);
  const double bat_rate = static_cast<double>(param_bat_rate_.get());
  carriage_ += std::clamp((carriage_sp_ - carriage_) * (1.0 - std::exp(-dt / static_cast<double>(param_bat_tau_.get()))),
                          -bat_rate * dt, bat_rate * dt);

  // Vehicle pose (ground truth, published every step with SIM_GT_RATE 1000).
  if (truth_sub_.update(&truth_)) have_truth_ = true;
  const Eigen::Quaterniond q_body = have_truth_ ? armmod::quat_from(truth_.q).normalized() : Eigen::Quaterniond::Identity();
  const Vector3d p_body = have_truth_ ? armmod::vec3(truth_.position) : Vector3d::Zero();
  const Eigen::Matrix3d r_world_base = q_body.toRotationMatrix() * mount_.linear();

  const Pose tool = model_.toolPose(q_);
  const Pose ft = model_.ftPose(q_);
  const Vector3d tip_body = mount_ * tool.translation();
  const Vector3d tip = p_body + q_body * tip_body;
  const Vector3d tip_vel = have_tip_ ? Vector3d((tip - last_tip_) / dt) : Vector3d::Zero();
  last_tip_ = tip;
  have_tip_ = true;

  // Contact: normal spring-damper (never pulls), stick-slip friction via an anchored spring.
  Vector3d f_contact = Vector3d::Zero();
  double f_normal = 0.0, depth = 0.0;
  const double s = (tip - surf_point_).dot(surf_normal_);
  if (surface_on_ && s < 0.0) {
    depth = -s;
    const double k = static_cast<double>(param_surf_k_.get());
    f_normal = std::max(0.0, k * depth - static_cast<double>(param_surf_c_.get()) * tip_vel.dot(surf_normal_));
    if (!touching_) anchor_ = tip;
    touching_ = true;
    Vector3d slip = tip - anchor_;
    slip -= slip.dot(surf_normal_) * surf_normal_;
    Vector3d f_t = -k * slip;
    const double mu = static_cast<double>(param_surf_mu_.get());
    if (f_t.norm() > mu * f_normal) {  // sliding: the anchor follows, friction at mu F_n
      f_t = mu * f_normal * f_t.normalized();
      anchor_ = tip - (mu * f_normal / k) * slip.normalized();
      if (!f_t.allFinite()) f_t.setZero();
    }
    f_contact = f_normal * surf_normal_ + f_t;
  } else {
    touching_ = false;
  }
  if (push_until_ != 0 && now >= push_until_) {
    push_.setZero();
    push_until_ = 0;
  }
  const Vector3d f_tip_world = f_contact + push_;  // environment on the probe tip

  // F/T sensor: contact moved to the sensor origin + payload weight + bias (random walk) + noise.
  const Eigen::Matrix3d r_world_ft = r_world_base * ft.linear();
  const Vector3d f_ft = r_world_ft.transpose() * f_tip_world;
  const Vector3d tip_in_ft = ft.inverse() * tool.translation();
  const Vector3d g_ft = r_world_ft.transpose() * Vector3d(0.0, 0.0, armmod::kGravity);
  const arm::MassProperties &payload = model_.ftPayload();
  const double drift = static_cast<double>(param_ft_drift_.get()) * std::sqrt(dt);
  Vector6 raw;
  raw.head<3>() = f_ft + payload.mass * g_ft;
  raw.tail<3>() = tip_in_ft.cross(f_ft) + payload.com.cross(payload.mass * g_ft);
  for (int i = 0; i < 6; ++i) {
    bias_[i] += (i < 3 ? drift : 0.02 * drift) * normal_(rng_);
    const double sigma = static_cast<double>(i < 3 ? param_ft_nf_.get() : param_ft_nt_.get());
    raw[i] += bias_[i] + sigma * normal_(rng_);
  }
  if (ft_fault_ != FtFault::kStale) {
    sensor_ft_raw_s m{};
    m.timestamp = m.timestamp_sample = now;
    for (int k = 0; k < 3; ++k) {
      m.force[k] = ft_fault_ == FtFault::kNan ? NAN : static_cast<float>(raw[k]);
      m.torque[k] = ft_fault_ == FtFault::kNan ? NAN : static_cast<float>(raw[3 + k]);
    }
    ft_pub_.publish(m);
  }

  arm_joint_state_s js{};
  js.timestamp = js.timestamp_sample = now;
  const JointVector effort = model_.gravityTorques(q_, r_world_base.transpose() * Vector3d(0.0, 0.0, armmod::kGravity));
  for (int i = 0; i < arm::kJoints; ++i) {
    js.position[i] = static_cast<float>(q_[i]);
    js.velocity[i] = static_cast<float>(qd_[i]);
    js.effort[i] = static_cast<float>(effort[i]);
  }
  state_pub_.publish(js);

  // What the arm does to the body besides its weight (the simulator carries the weights as
  // attached masses): contact transmitted through the stiff servos + the links' motion.
  Vector6 tool_wrench;
  tool_wrench << r_world_base.transpose() * f_tip_world, Vector3d::Zero();
  const Vector6 base = model_.baseReactionWrench(q_, qd_, qdd, Vector3d::Zero(), tool_wrench);
  sim_arm_body_load_s l{};
  l.timestamp = now;
  armmod::to_float(mount_.linear() * base.head<3>(), l.force);
  armmod::to_float(mount_.linear() * base.tail<3>(), l.torque);
  armmod::to_float(mount_.translation(), l.point);
  // Arm mass properties in the body frame: composite of the links about the arm CoM.
  std::array<Pose, arm::kJoints> frames;
  model_.jointFrames(q_, frames);
  const Vector3d com_base = model_.centerOfMass(q_);
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
  for (int i = 0; i < arm::kJoints; ++i) {
    const arm::MassProperties &b = model_.linkBody(i);
    const Eigen::Matrix3d r = frames[static_cast<size_t>(i)].linear();
    const Vector3d d = frames[static_cast<size_t>(i)] * b.com - com_base;
    inertia += r * b.inertia * r.transpose() + b.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
  inertia = mount_.linear() * inertia * mount_.linear().transpose();
  l.arm_mass = static_cast<float>(model_.mass());
  armmod::to_float(mount_ * com_base, l.arm_com);
  for (int i = 0; i < 9; ++i) l.arm_inertia[i] = static_cast<float>(inertia(i / 3, i % 3));
  l.carriage_mass = param_bat_mass_.get();
  armmod::to_float(Vector3d(carriage_, 0.0, static_cast<double>(param_bat_z_.get())), l.carriage_com);
  l.carriage_position = static_cast<float>(carriage_);
  armmod::to_float(f_contact, l.contact_force);
  l.contact_normal_force = static_cast<float>(f_normal);
  armmod::to_float(tip, l.tip_position);
  armmod::to_float(Vector3d(r_world_base * tool.linear().col(0)), l.probe_axis);
  armmod::to_float(surf_normal_, l.surface_normal);
  l.penetration = static_cast<float>(depth);
  l.in_contact = depth > 0.0;
  l.surface_enabled = surface_on_;
  load_ = l;
  load_pub_.publish(l);
}

int ArmSim::custom_command(platform::Shell &shell, const platform::Args &args) {
  if (args[1] == "surface") {
    if (args.size() == 3 && (args[2] == "on" || args[2] == "off")) {
      surface_on_ = args[2] == "on";
      readSurface();
      return 0;
    }
    return shell.usage("arm_sim", "arm_sim surface on|off");
  }
  if (args[1] == "push") {
    double f[3] = {0, 0, 0}, seconds = 0;
    if (args.size() != 6 || !platform::parse_double(args[2], f[0]) || !platform::parse_double(args[3], f[1]) ||
        !platform::parse_double(args[4], f[2]) || !platform::parse_double(args[5], seconds) || seconds < 0 ||
        Vector3d(f[0], f[1], f[2]).norm() > 50.0) {
      return shell.usage("arm_sim", "arm_sim push <fn> <fe> <fd> <seconds>   (N on the probe tip, world NED, |f| <= 50; 0 s = until cleared)");
    }
    push_ = Vector3d(f[0], f[1], f[2]);
    push_until_ = seconds > 0 ? hrt_absolute_time() + static_cast<hrt_abstime>(seconds * 1e6) : 0;
    return 0;
  }
  if (args[1] == "ft") {
    if (args.size() == 3 && (args[2] == "ok" || args[2] == "nan" || args[2] == "stale")) {
      ft_fault_ = args[2] == "nan" ? FtFault::kNan : args[2] == "stale" ? FtFault::kStale : FtFault::kNone;
      return 0;
    }
    return shell.usage("arm_sim", "arm_sim ft ok|nan|stale   (F/T fault injection)");
  }
  return -1;
}

void ArmSim::print_status(std::ostream &out) const {
  char line[320];
  std::snprintf(line, sizeof(line),
                "joints [%.3f %.3f %.3f %.3f %.3f] rad, surface %s, contact %s (normal %.3f N, depth %.3f mm), "
                "tip NED (%.3f %.3f %.3f), carriage %.3f m, F/T fault %d\n",
                q_[0], q_[1], q_[2], q_[3], q_[4], surface_on_ ? "on" : "off", load_.in_contact ? "yes" : "no",
                static_cast<double>(load_.contact_normal_force), 1e3 * static_cast<double>(load_.penetration),
                static_cast<double>(load_.tip_position[0]), static_cast<double>(load_.tip_position[1]),
                static_cast<double>(load_.tip_position[2]), carriage_, static_cast<int>(ft_fault_));
  out << line;
}

}  // namespace omnindt

void register_module_arm_sim(platform::ModuleRegistry &registry, platform::Shell &shell) {
  registry.add(shell, platform::make_module_info<omnindt::ArmSim>(
                          "arm_sim", "SITL arm: joint servos, contact surface, F/T sensor, battery carriage",
                          "  start [-u <urdf>]\n  surface on|off          add/remove the contact plane (ASIM_SURF_*)\n"
                          "  push <fn> <fe> <fd> <s>  force on the probe tip (N, world NED) for s seconds\n"
                          "  ft ok|nan|stale          F/T fault injection\n"));
}
