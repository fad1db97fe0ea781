#pragma once
// gauge_sim (SITL only): the ultrasonic thickness gauge and the couplant pump. It writes the
// gauge's real Cygnus bytes (lib/echometer encoder) into a pseudo-terminal whose slave the
// echometer driver opens, GSIM_RATE_HZ packets per second: a reading of the plate
// (GSIM_THICK at GSIM_VEL, noise, the gauge's resolution) while the probe is coupled according to
// sim_arm_body_load (lib/simulation GaugeSim: gel, force band, alignment), a no-reading otherwise.
// The pump executes couplant_pump commands and publishes couplant_pump_status.
// Lockstep: each packet is written in one 10 ms step and confirmed readable on the slave before
// the step ends (PseudoTerminal::write), so the driver reads it at its next poll (the same virtual
// instant when their periods coincide), whatever the ratio of virtual to wall time.
// Faults from the shell: `gauge_sim silent|garbage|ok`, `gauge_sim thickness <mm>`, `gauge_sim wipe`.
// `gauge_sim truth <truth.yaml>` (lib/sortie WorldTruth): the plate's thickness where the probe
// touches is the true thickness of the plan point within the truth's point radius of the tip,
// else the truth's default (GSIM_THICK no longer applies); `truth off` returns to GSIM_THICK.

#include <memory>
#include <ostream>
#include <string>

#include "echometer/CygnusProtocol.hpp"
#include "echometer/PseudoTerminal.hpp"
#include "parameters/param.hpp"
#include "platform/module.hpp"
#include "simulation/GaugeSim.hpp"
#include "simulation/Random.hpp"
#include "sortie/InspectionPlan.hpp"
#include "uorb/Publication.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/topics/couplant_pump.hpp"
#include "uorb/topics/parameter_update.hpp"
#include "uorb/topics/sim_arm_body_load.hpp"

namespace omnindt {

using namespace time_literals;

class GaugeSimModule final : public platform::ModuleBase, public platform::ScheduledWorkItem, public ModuleParams {
 public:
  static constexpr hrt_abstime kStepUs = 10_ms;
  // Unread bytes beyond this mean nobody drains the pty: stop writing rather than fill it.
  static constexpr int kMaxBacklog = 1024;
  enum class Mode : uint8_t { kOk, kSilent, kGarbage };

  explicit GaugeSimModule(std::unique_ptr<echometer::PseudoTerminal> pty);
  ~GaugeSimModule() override;
  static std::unique_ptr<GaugeSimModule> create(platform::Shell &shell, const platform::Args &args, std::string &error);
  platform::WorkItem *work_item() override { return this; }
  void print_status(std::ostream &out) const override;
  int custom_command(platform::Shell &shell, const platform::Args &args) override;

  const sim::GaugeSim &model() const { return *model_; }
  const std::string &device() const { return pty_->linkPath(); }
  uint64_t lateWrites() const { return late_; }

 private:
  void Run() override;
  void updateParams() override;
  sim::GaugeSimConfig buildConfig() const;
  void readContact(hrt_abstime now);
  void readPumpCommand(hrt_abstime now);
  void emitPacket(hrt_abstime now);
  void write(std::span<const uint8_t> bytes);
  void publishPump(hrt_abstime now);  // on every change, else 10 Hz pumping / 1 Hz idle
  int truthCommand(platform::Shell &shell, const platform::Args &args);
  double plateAt(const Eigen::Vector3d &tip) const;  // the truth's thickness there [mm]
  void applyPlate(double mm);

  std::unique_ptr<echometer::PseudoTerminal> pty_;
  std::unique_ptr<sim::GaugeSim> model_;  // made once the parameters are read (the reservoir's start level)
  sim::Rng noise_rng_;
  sim::Rng garbage_rng_;
  Mode mode_{Mode::kOk};
  hrt_abstime next_packet_{0};
  hrt_abstime next_pump_status_{0};
  sim::PumpState last_pump_{};
  std::string config_error_;
  double last_raw_{NAN};
  sim::Coupling last_coupling_{sim::Coupling::kNoTruth};
  double last_force_{NAN};
  uint64_t readings_{0}, no_readings_{0}, garbage_bytes_{0}, bytes_{0}, dropped_{0}, late_{0}, write_errors_{0};
  double max_wait_us_{0.0};  // wall-clock wait for the kernel to deliver a write (lockstep)
  bool warned_encode_{false};
  // The world's truth (gauge_sim truth): the points' positions (from the plan) and thicknesses.
  bool have_truth_{false};
  std::string truth_file_;
  sortie::WorldTruth truth_;
  std::vector<std::pair<Eigen::Vector3d, double>> truth_points_;
  double plate_mm_{NAN};  // the plate under the probe now (truth), NaN: GSIM_THICK

  uORB::Subscription load_sub_{ORB_ID(sim_arm_body_load)};
  uORB::Subscription pump_sub_{ORB_ID(couplant_pump)};
  uORB::SubscriptionInterval parameter_update_sub_{ORB_ID(parameter_update), 100_ms};
  uORB::Publication<couplant_pump_s> pump_status_pub_{ORB_ID(couplant_pump_status)};

  ParamFloat<params::GSIM_THICK> param_thick_{this};
  ParamFloat<params::GSIM_VEL> param_vel_{this};
  ParamFloat<params::GSIM_NOISE> param_noise_{this};
  ParamBool<params::GSIM_HIRES> param_hires_{this};
  ParamBool<params::GSIM_INCH> param_inch_{this};
  ParamInt<params::GSIM_ECHOES> param_echoes_{this};
  ParamFloat<params::GSIM_RATE_HZ> param_rate_{this};
  ParamFloat<params::GSIM_F_MIN> param_f_min_{this};
  ParamFloat<params::GSIM_F_MAX> param_f_max_{this};
  ParamFloat<params::GSIM_ALIGN_DEG> param_align_{this};
  ParamFloat<params::GSIM_PUMP_MLS> param_pump_rate_{this};
  ParamFloat<params::GSIM_DOSE_ML> param_dose_{this};
  ParamFloat<params::GSIM_GEL_ML> param_gel_{this};
  ParamFloat<params::GSIM_PUMP_TMAX> param_pump_tmax_{this};
  ParamInt<params::GSIM_GEL_USES> param_gel_uses_{this};
  ParamInt<params::GSIM_SEED> param_seed_{this};
};

}  // namespace omnindt
