#pragma once
// arm_sim: the SITL arm (1 kHz on wq:sim, right after the simulator). A thin wrapper around the
// lib/simulation ArmPlant (servos, contact plane, F/T sensor, battery carriage): reads
// arm_joint_setpoint and battery_carriage, steps the plant over the interval the simulator steps
// next, from the vehicle's ground truth (the plant may see the truth; no controller does), and
// publishes arm_joint_state, sensor_ft_raw and sim_arm_body_load (which the simulator applies
// to the vehicle, with the contact truth for metrics and the simulated gauge).
// `arm_sim structure <plan.yaml>` builds the contact world from an inspection plan's structure
// (lib/sortie: walls, cylinders): each step the plane under the probe tip is the nearest
// surface's tangent plane, present only within that surface's extent; stiffness, damping and
// friction stay ASIM_SURF_K/C/MU. `structure off` returns to the single ASIM_SURF_* plane.

#include <memory>
#include <ostream>
#include <string>

#include "armmod/ArmCommon.hpp"
#include "parameters/param.hpp"
#include "platform/module.hpp"
#include "simulation/ArmPlant.hpp"
#include "simulation/SensorFaults.hpp"
#include "sortie/Structure.hpp"
#include "uorb/Publication.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/topics/arm_joint_setpoint.hpp"
#include "uorb/topics/arm_joint_state.hpp"
#include "uorb/topics/battery_carriage.hpp"
#include "uorb/topics/parameter_update.hpp"
#include "uorb/topics/sensor_ft_raw.hpp"
#include "uorb/topics/sim_arm_body_load.hpp"
#include "uorb/topics/vehicle_local_position.hpp"
#include "uorb/topics/vehicle_odometry.hpp"
#include "vehicle/VehicleDescriptionParams.hpp"

namespace omnindt {

using namespace time_literals;

class ArmSim final : public platform::ModuleBase, public platform::ScheduledWorkItem, public ModuleParams {
 public:
  static constexpr hrt_abstime kStepUs = 1_ms;

  explicit ArmSim(arm::ArmModel model);
  ~ArmSim() override;
  static std::unique_ptr<ArmSim> create(platform::Shell &shell, const platform::Args &args, std::string &error);
  platform::WorkItem *work_item() override { return this; }
  void print_status(std::ostream &out) const override;
  int custom_command(platform::Shell &shell, const platform::Args &args) override;

  const sim::ArmPlant &plant() const { return *plant_; }

 private:
  void Run() override;
  void updateParams() override;
  sim::ArmPlantParams plantParams() const;
  sim::ContactPlane surfaceFromParams() const;
  int surfaceAt(platform::Shell &shell, const platform::Args &args);
  int structureCommand(platform::Shell &shell, const platform::Args &args);
  int ftCommand(platform::Shell &shell, const platform::Args &args);
  int carriageCommand(platform::Shell &shell, const platform::Args &args);
  void followStructure();
  void publish(hrt_abstime now, bool ft_ready);

  std::unique_ptr<sim::ArmPlant> plant_;
  hrt_abstime push_until_{0};
  sim::FtSensorFault ft_fault_{};
  bool have_truth_{false};
  sim::BodyKinematics body_{};
  uint64_t setpoint_sequence_{0};
  std::vector<sortie::Surface> structure_;  // empty: the ASIM_SURF_* plane
  std::string structure_file_;
  const sortie::Surface *structure_surface_{nullptr};
  sim::ContactPlane structure_plane_{};

  uORB::Subscription setpoint_sub_{ORB_ID(arm_joint_setpoint)};
  uORB::Subscription truth_sub_{ORB_ID(vehicle_ground_truth_odometry)};
  uORB::Subscription truth_accel_sub_{ORB_ID(vehicle_local_position_groundtruth)};
  uORB::Subscription carriage_sub_{ORB_ID(battery_carriage)};
  uORB::SubscriptionInterval parameter_update_sub_{ORB_ID(parameter_update), 100_ms};
  uORB::Publication<arm_joint_state_s> state_pub_{ORB_ID(arm_joint_state)};
  uORB::Publication<sensor_ft_raw_s> ft_pub_{ORB_ID(sensor_ft_raw)};
  uORB::Publication<sim_arm_body_load_s> load_pub_{ORB_ID(sim_arm_body_load)};

  armmod::ArmGeometryParams arm_geometry_{this};
  vehicle::VehicleDescriptionParams description_{this};
  ParamFloat<params::ASIM_SRV_TAU> param_srv_tau_{this};
  ParamFloat<params::ASIM_SRV_RMAX> param_srv_rmax_{this};
  ParamFloat<params::ASIM_SRV_AMAX> param_srv_amax_{this};
  ParamBool<params::ASIM_SURF_EN> param_surf_en_{this};
  ParamFloat<params::ASIM_SURF_N> param_surf_n_{this};
  ParamFloat<params::ASIM_SURF_E> param_surf_e_{this};
  ParamFloat<params::ASIM_SURF_D> param_surf_d_{this};
  ParamFloat<params::ASIM_SURF_NX> param_surf_nx_{this};
  ParamFloat<params::ASIM_SURF_NY> param_surf_ny_{this};
  ParamFloat<params::ASIM_SURF_NZ> param_surf_nz_{this};
  ParamFloat<params::ASIM_SURF_K> param_surf_k_{this};
  ParamFloat<params::ASIM_SURF_C> param_surf_c_{this};
  ParamFloat<params::ASIM_SURF_MU> param_surf_mu_{this};
  ParamFloat<params::ASIM_FT_RATE> param_ft_rate_{this};
  ParamFloat<params::ASIM_FT_NF> param_ft_nf_{this};
  ParamFloat<params::ASIM_FT_NT> param_ft_nt_{this};
  ParamFloat<params::ASIM_FT_BIAS_F> param_ft_bias_{this};
  ParamFloat<params::ASIM_FT_DRIFT> param_ft_drift_{this};
  ParamInt<params::ASIM_SEED> param_seed_{this};
  ParamFloat<params::ASIM_BAT_TAU> param_bat_tau_{this};
};

}  // namespace omnindt
