#include "ArmSim.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sortie/InspectionPlan.hpp"
#include "ulog/log.hpp"

namespace omnindt {

using arm::JointVector;
using Eigen::Vector3d;

ArmSim::ArmSim(arm::ArmModel model) : WorkItem("arm_sim", platform::wq_configurations::sim) {
  ModuleParams::updateParams();
  plant_ = std::make_unique<sim::ArmPlant>(std::move(model), plantParams(), arm_geometry_.home());
  plant_->setSurface(surfaceFromParams());
}

ArmSim::~ArmSim() { Deinit(); }

std::unique_ptr<ArmSim> ArmSim::create(platform::Shell &, const platform::Args &args, std::string &error) {
  const Expected<std::string> path = armmod::urdfPathFromArgs(args);
  if (!path) {
    error = path.error();
    return nullptr;
  }
  auto model = arm::ArmModel::fromFile(path.value());
  if (!model) {
    error = "arm_sim: " + model.error();
    return nullptr;
  }
  auto module = std::make_unique<ArmSim>(std::move(model).value());
  module->ScheduleOnInterval(kStepUs);
  return module;
}

sim::ArmPlantParams ArmSim::plantParams() const {
  auto d = [](float f) { return static_cast<double>(f); };
  const vehicle::DescriptionValues v = description_.values();
  sim::ArmPlantParams p;
  p.mount = arm_geometry_.mount();
  p.servo.time_constant_s = d(param_srv_tau_.get());
  p.servo.max_rate_rad_s = d(param_srv_rmax_.get());
  p.servo.max_accel_rad_s2 = d(param_srv_amax_.get());
  p.carriage.mass_kg = v.battery_mass_kg;
  p.carriage.z_m = v.battery_z_m;
  p.carriage.x_min_m = v.battery_x_min_m;
  p.carriage.x_max_m = v.battery_x_max_m;
  p.carriage.max_rate_m_s = v.battery_rate_m_s;
  p.carriage.start_x_m = v.battery_x0_m;
  p.carriage.time_constant_s = d(param_bat_tau_.get());
  p.ft.rate_hz = d(param_ft_rate_.get());
  p.ft.force_noise_n = d(param_ft_nf_.get());
  p.ft.torque_noise_nm = d(param_ft_nt_.get());
  p.ft.initial_bias_n = d(param_ft_bias_.get());
  p.ft.bias_drift_n_sqrt_s = d(param_ft_drift_.get());
  p.seed = static_cast<uint64_t>(param_seed_.get());
  return p;
}

sim::ContactPlane ArmSim::surfaceFromParams() const {
  auto d = [](float f) { return static_cast<double>(f); };
  sim::ContactPlane c;
  c.enabled = param_surf_en_.get();
  c.point_ned = Vector3d(d(param_surf_n_.get()), d(param_surf_e_.get()), d(param_surf_d_.get()));
  const Vector3d n(d(param_surf_nx_.get()), d(param_surf_ny_.get()), d(param_surf_nz_.get()));
  c.normal_ned = n.norm() > 1e-6 ? n.normalized() : -Vector3d::UnitX();
  c.stiffness_n_m = d(param_surf_k_.get());
  c.damping_n_s_m = d(param_surf_c_.get());
  c.friction_coefficient = d(param_surf_mu_.get());
  return c;
}

void ArmSim::updateParams() {
  ModuleParams::updateParams();
  if (!plant_) return;
  plant_->setParams(plantParams());
  if (structure_.empty()) {
    plant_->setSurface(surfaceFromParams());
  } else {
    structure_surface_ = nullptr;  // re-select with the new stiffness, damping and friction
    followStructure();
  }
}

// The plane under the tip (as the last step left it): set only when it changes, so that the
// plant's friction anchor survives while the tip stays on one wall.
void ArmSim::followStructure() {
  constexpr double kExtentMargin = 0.02;  // m beyond a surface's edge still touches it
  constexpr double kMoveTolerance = 1e-3;  // a cylinder's tangent point follows the tip by this
  const sortie::LocalPlane local = sortie::planeUnder(structure_, plant_->contact().tip_ned_m, kExtentMargin);
  sim::ContactPlane c = surfaceFromParams();
  c.enabled = local.valid;
  c.point_ned = local.point;
  c.normal_ned = local.normal;
  const bool changed = local.surface != structure_surface_ || c.enabled != structure_plane_.enabled ||
                       (c.point_ned - structure_plane_.point_ned).norm() > kMoveTolerance ||
                       (c.normal_ned - structure_plane_.normal_ned).norm() > kMoveTolerance;
  if (!changed) return;
  structure_surface_ = local.surface;
  structure_plane_ = c;
  plant_->setSurface(c);
}

int ArmSim::structureCommand(platform::Shell &shell, const platform::Args &args) {
  if (args.size() != 3) return shell.usage("arm_sim", "arm_sim structure <plan.yaml> | off   (relative names under ROMFS)");
  if (args[2] == "off") {
    structure_.clear();
    structure_file_.clear();
    structure_surface_ = nullptr;
    plant_->setSurface(surfaceFromParams());
    OMNI_INFO("arm_sim: structure off, surface from ASIM_SURF_*");
    return 0;
  }
  const std::string path = platform::romfs_path(args[2]);
  const auto plan = sortie::loadPlan(path);
  if (!plan) {
    OMNI_ERR("arm_sim: structure refused: %s", plan.error().c_str());
    shell.out() << "arm_sim: structure refused: " << plan.error() << '\n';
    return 1;
  }
  structure_ = plan.value().structure;
  structure_file_ = path;
  structure_surface_ = nullptr;
  structure_plane_ = sim::ContactPlane{};
  followStructure();
  OMNI_INFO("arm_sim: structure of %s: %zu surfaces", path.c_str(), structure_.size());
  return 0;
}

void ArmSim::Run() {
  if (parameter_update_sub_.updated()) {
    parameter_update_s u;
    parameter_update_sub_.update(&u);
    updateParams();
  }
  const hrt_abstime now = hrt_absolute_time();
  arm_joint_setpoint_s sp;
  if (setpoint_sub_.update(&sp)) {
    JointVector q, qd;
    for (int i = 0; i < arm::kJoints; ++i) {
      q[i] = static_cast<double>(sp.position[i]);
      qd[i] = static_cast<double>(sp.velocity[i]);
    }
    plant_->commandJoints(q, qd, sp.timestamp_sample != 0 ? sp.timestamp_sample : now);
  }
  battery_carriage_s bc;
  if (carriage_sub_.update(&bc)) plant_->commandCarriage(static_cast<double>(bc.position_setpoint));
  if (push_until_ != 0 && now >= push_until_) {
    plant_->setTipForce(Vector3d::Zero());
    push_until_ = 0;
  }
  // The vehicle as the simulator left it this tick (SIM_GT_RATE 1000: every step).
  vehicle_odometry_s o;
  if (truth_sub_.update(&o)) {
    body_.position_m = armmod::vec3(o.position);
    body_.velocity_m_s = armmod::vec3(o.velocity);
    body_.angular_velocity_rad_s = armmod::vec3(o.angular_velocity);
    const Eigen::Quaterniond q = armmod::quatFrom(o.q);
    if (q.coeffs().allFinite() && q.norm() > 0.5) body_.attitude = q.normalized();
    have_truth_ = true;
  }
  vehicle_local_position_s lp;
  if (truth_accel_sub_.update(&lp)) {
    body_.acceleration_m_s2 = Vector3d(static_cast<double>(lp.ax), static_cast<double>(lp.ay), static_cast<double>(lp.az));
  }
  if (!structure_.empty()) followStructure();
  const bool ft_ready = plant_->step(now, static_cast<double>(kStepUs) * 1e-6, body_);
  publish(now, ft_ready);
}

void ArmSim::publish(hrt_abstime now, bool ft_ready) {
  const sim::ArmPlant &p = *plant_;
  sim::Wrench6 reported;
  if (ft_ready && ft_fault_.apply(p.ft().wrench, p.params().ft.full_scale_force_n, p.params().ft.full_scale_torque_nm, reported)) {
    sensor_ft_raw_s m{};
    m.timestamp = now;
    m.timestamp_sample = p.ft().time_us;
    for (int k = 0; k < 3; ++k) {
      m.force[k] = static_cast<float>(reported[k]);
      m.torque[k] = static_cast<float>(reported[3 + k]);
    }
    ft_pub_.publish(m);
  }

  if (ft_ready) {  // the servos report on the same bus cycle as the F/T sensor
    arm_joint_state_s js{};
    js.timestamp = js.timestamp_sample = now;
    for (int i = 0; i < arm::kJoints; ++i) {
      js.position[i] = static_cast<float>(p.q()[i]);
      js.velocity[i] = static_cast<float>(p.qd()[i]);
      js.effort[i] = static_cast<float>(p.effort()[i]);
    }
    state_pub_.publish(js);
  }

  const sim::ArmBodyLoad &b = p.load();
  const sim::ContactTruth &c = p.contact();
  sim_arm_body_load_s l{};
  l.timestamp = now;
  armmod::toFloat(b.force_n, l.force);
  armmod::toFloat(b.torque_nm, l.torque);
  armmod::toFloat(b.point_m, l.point);
  l.arm_mass = static_cast<float>(b.arm.mass);
  armmod::toFloat(b.arm.com, l.arm_com);
  for (int i = 0; i < 9; ++i) l.arm_inertia[i] = static_cast<float>(b.arm.inertia(i / 3, i % 3));
  l.carriage_mass = static_cast<float>(b.carriage_mass_kg);
  armmod::toFloat(b.carriage_com_m, l.carriage_com);
  l.carriage_position = static_cast<float>(b.carriage_x_m);
  armmod::toFloat(c.force_ned_n, l.contact_force);
  l.contact_normal_force = static_cast<float>(c.normal_force_n);
  armmod::toFloat(c.tip_ned_m, l.tip_position);
  armmod::toFloat(c.probe_axis_ned, l.probe_axis);
  armmod::toFloat(p.surface().normal_ned, l.surface_normal);
  l.penetration = static_cast<float>(c.penetration_m);
  l.in_contact = c.in_contact;
  l.surface_enabled = p.surface().enabled;
  load_pub_.publish(l);
}

// `surface at <gap> [k] [c]`: the plane `gap` ahead of the probe tip along its approach axis,
// normal against it. Written to the ASIM_SURF_* parameters, so the flight log records it.
int ArmSim::surfaceAt(platform::Shell &shell, const platform::Args &args) {
  double gap = 0, k = param_surf_k_.get(), c = param_surf_c_.get();
  const char *usage = "arm_sim surface at <gap_m> [stiffness_N_m] [damping_N_s_m]   (gap along the probe axis, >= 0)";
  if (args.size() < 4 || args.size() > 6 || !platform::parse_double(args[3], gap) || !(gap >= 0.0) || gap > 5.0 ||
      (args.size() > 4 && (!platform::parse_double(args[4], k) || !(k >= 1.0) || k > 1e6)) ||
      (args.size() > 5 && (!platform::parse_double(args[5], c) || !(c >= 0.0) || c > 1e4))) {
    return shell.usage("arm_sim", usage);
  }
  if (!have_truth_) {
    shell.out() << "arm_sim: no vehicle pose yet, cannot place the surface\n";
    return 1;
  }
  const sim::ContactTruth &t = plant_->contact();
  const Vector3d axis = t.probe_axis_ned.normalized();
  const Vector3d point = t.tip_ned_m + gap * axis;
  const bool ok = param_surf_n_.commit(static_cast<float>(point.x())) && param_surf_e_.commit(static_cast<float>(point.y())) &&
                  param_surf_d_.commit(static_cast<float>(point.z())) && param_surf_nx_.commit(static_cast<float>(-axis.x())) &&
                  param_surf_ny_.commit(static_cast<float>(-axis.y())) && param_surf_nz_.commit(static_cast<float>(-axis.z())) &&
                  param_surf_k_.commit(static_cast<float>(k)) && param_surf_c_.commit(static_cast<float>(c)) &&
                  param_surf_en_.commit(true);
  if (!ok) {
    shell.out() << "arm_sim: surface parameters refused (out of range)\n";
    return 1;
  }
  plant_->setSurface(surfaceFromParams());
  char line[200];
  std::snprintf(line, sizeof(line), "arm_sim: surface %.3f m ahead at NED (%.3f, %.3f, %.3f), normal (%.3f, %.3f, %.3f), k %.0f N/m, c %.1f N s/m\n",
                gap, point.x(), point.y(), point.z(), -axis.x(), -axis.y(), -axis.z(), k, c);
  shell.out() << line;
  return 0;
}

int ArmSim::custom_command(platform::Shell &shell, const platform::Args &args) {
  if (args[1] == "surface") {
    if (args.size() == 3 && (args[2] == "on" || args[2] == "off")) {
      param_surf_en_.commit(args[2] == "on");
      plant_->setSurface(surfaceFromParams());
      return 0;
    }
    if (args.size() >= 3 && args[2] == "at") return surfaceAt(shell, args);
    return shell.usage("arm_sim", "arm_sim surface on|off | surface at <gap_m> [stiffness_N_m] [damping_N_s_m]");
  }
  if (args[1] == "structure") return structureCommand(shell, args);
  if (args[1] == "push") {
    double f[3] = {0, 0, 0}, seconds = 0;
    if (args.size() != 6 || !platform::parse_double(args[2], f[0]) || !platform::parse_double(args[3], f[1]) ||
        !platform::parse_double(args[4], f[2]) || !platform::parse_double(args[5], seconds) || !(seconds >= 0) ||
        seconds > 1e6 || !(Vector3d(f[0], f[1], f[2]).norm() <= 50.0)) {
      return shell.usage("arm_sim", "arm_sim push <fn> <fe> <fd> <seconds>   (N on the probe tip, world NED, |f| <= 50; 0 s = until cleared)");
    }
    plant_->setTipForce(Vector3d(f[0], f[1], f[2]));
    push_until_ = seconds > 0 ? hrt_absolute_time() + static_cast<hrt_abstime>(seconds * 1e6) : 0;
    return 0;
  }
  if (args[1] == "ft") return ftCommand(shell, args);
  if (args[1] == "carriage") return carriageCommand(shell, args);
  return -1;
}

int ArmSim::ftCommand(platform::Shell &shell, const platform::Args &args) {
  // F/T faults as the sensor would show them (lib/simulation SensorFaults.hpp); `ok` clears all.
  const char *usage = "arm_sim ft ok|stale|drop|nan|saturate | ft bias <fx> <fy> <fz> [<tx> <ty> <tz>]   "
                      "(bias jump: N each within +-50, N m each within +-5)";
  using Kind = sim::FtSensorFault::Kind;
  if (args.size() == 3) {
    const std::string &what = args[2];
    if (what == "ok") {
      ft_fault_ = sim::FtSensorFault{};
    } else if (what == "stale" || what == "drop") {
      ft_fault_.kind = Kind::kDropout;
    } else if (what == "nan") {
      ft_fault_.kind = Kind::kNotFinite;
    } else if (what == "saturate") {
      ft_fault_.kind = Kind::kSaturated;
    } else {
      return shell.usage("arm_sim", usage);
    }
    if (ft_fault_.active()) OMNI_WARN("arm_sim: fault: F/T %s", sim::toString(ft_fault_.kind));
    return 0;
  }
  if ((args.size() != 6 && args.size() != 9) || args[2] != "bias") return shell.usage("arm_sim", usage);
  sim::Wrench6 jump = sim::Wrench6::Zero();
  for (size_t k = 0; k + 3 < args.size(); ++k) {
    const double limit = k < 3 ? 50.0 : 5.0;
    const Expected<double> v = platform::parse_double_in(args[3 + k], -limit, limit);
    if (!v) {
      shell.out() << "arm_sim: " << v.error() << '\n';
      return shell.usage("arm_sim", usage);
    }
    jump[static_cast<Eigen::Index>(k)] = v.value();
  }
  ft_fault_.bias_jump = jump;
  OMNI_WARN("arm_sim: fault: F/T bias jump (%.2f %.2f %.2f) N", jump[0], jump[1], jump[2]);
  return 0;
}

int ArmSim::carriageCommand(platform::Shell &shell, const platform::Args &args) {
  // A jammed carriage belt: the batteries stay where they are while the arm moves its CoM.
  if (args.size() != 3 || (args[2] != "stuck" && args[2] != "free")) {
    return shell.usage("arm_sim", "arm_sim carriage stuck|free   (battery carriage fault)");
  }
  plant_->setCarriageStuck(args[2] == "stuck");
  if (args[2] == "stuck") {
    OMNI_WARN("arm_sim: fault: battery carriage stuck at %.3f m", plant_->carriageX());
  } else {
    OMNI_INFO("arm_sim: battery carriage free");
  }
  return 0;
}

void ArmSim::print_status(std::ostream &out) const {
  const sim::ArmPlant &p = *plant_;
  const sim::ContactTruth &c = p.contact();
  char line[320];
  std::snprintf(line, sizeof(line),
                "joints [%.3f %.3f %.3f %.3f %.3f] rad, surface %s, contact %s (normal %.3f N, depth %.3f mm), "
                "tip NED (%.3f %.3f %.3f), carriage %.3f m%s, F/T fault %s (bias jump %.2f N)\n",
                p.q()[0], p.q()[1], p.q()[2], p.q()[3], p.q()[4], p.surface().enabled ? "on" : "off",
                c.in_contact ? "yes" : "no", c.normal_force_n, 1e3 * c.penetration_m, c.tip_ned_m.x(), c.tip_ned_m.y(),
                c.tip_ned_m.z(), p.carriageX(), p.carriageStuck() ? " (STUCK)" : "", sim::toString(ft_fault_.kind),
                ft_fault_.bias_jump.head<3>().norm());
  out << line;
  if (!structure_.empty()) {
    out << "  structure " << structure_file_ << ": " << structure_.size() << " surfaces, under the tip: "
        << (structure_surface_ && structure_plane_.enabled ? structure_surface_->id : std::string("none")) << '\n';
  }
}

}  // namespace omnindt

void register_module_arm_sim(platform::ModuleRegistry &registry, platform::Shell &shell) {
  registry.add(shell, platform::make_module_info<omnindt::ArmSim>(
                          "arm_sim", "SITL arm: joint servos, contact surface, F/T sensor, battery carriage (lib/simulation)",
                          "  start [-u <urdf>]\n  surface on|off          add/remove the contact plane (ASIM_SURF_*)\n"
                          "  surface at <gap_m> [k_N_m] [c_N_s_m]  the plane gap ahead of the probe tip, normal to its axis\n"
                          "  push <fn> <fe> <fd> <s>  force on the probe tip (N, world NED) for s seconds\n"
                          "  ft ok|stale|drop|nan|saturate  F/T fault injection (stale = drop: no samples)\n"
                          "  ft bias <fx> <fy> <fz> [<tx> <ty> <tz>]  F/T bias jump (N, N m)\n"
                          "  carriage stuck|free      battery carriage jammed / free\n"
                          "  structure <plan.yaml>|off  contact world from an inspection plan's structure\n"));
}
