#pragma once
// The SITL thickness gauge and couplant pump: from the contact truth, whether the probe is
// acoustically coupled and what the gauge reads; the pump moves gel from a reservoir to the tip.
//  - Coupled: gel on the tip, in contact, normal force in [force_min_n, force_max_n], probe axis
//    within max_misalignment_deg of the surface's inward normal, contact truth not older than
//    truth_timeout_s.
//  - Gel: a run pumps pump_rate_ml_s out of the reservoir (nothing once it is empty); every
//    dose_volume_ml that reaches the tip is one dose, which leaves the gel "applied" for gel_uses
//    contacts. A contact ends after contact_end_time_s of free air (so bounces while touching down
//    count once); each ended contact uses one use, and after the last the tip is dry. A new dose
//    restores all uses. Several uses per dose let the mission re-seat the probe inside one cycle.
//  - Reading: the plate's thickness plus N(0, noise_std_mm), expressed at the gauge's reference
//    velocity (a Cygnus reads at 6400 m/s: raw = true * reference_velocity_m_s /
//    material_velocity_m_s).
// Limits: coupling is all or nothing (no partial echo loss, no gel thickness in the reading); the
// pump has no lag; gel pumped while pressed counts like gel pumped in free air.

#include <Eigen/Core>

#include <cstdint>
#include <string>

#include "simulation/Random.hpp"
#include "util/Expected.hpp"

namespace omnindt::sim {

struct GaugeSimConfig {
  double plate_thickness_mm{19.0};
  double material_velocity_m_s{5920.0};   // the plate's (steel)
  double reference_velocity_m_s{6400.0};  // the gauge's
  double noise_std_mm{0.01};              // before the gauge rounds to its resolution
  double force_min_n{2.5};                // coupling band on the normal force
  double force_max_n{5.0};
  double max_misalignment_deg{3.0};       // between the probe axis and the surface's inward normal
  double pump_rate_ml_s{0.5};
  double dose_volume_ml{0.5};             // on the tip for a full dose
  double reservoir_volume_ml{20.0};       // at start
  double max_run_time_s{10.0};            // longest run command accepted
  int gel_uses{3};                        // contacts one dose lasts
  double contact_end_time_s{0.1};         // of free air that end a contact
  double truth_timeout_s{0.05};           // older contact truth: not coupled
};

// Refused with why unless the configuration is usable.
Status validate(const GaugeSimConfig &c);

// What the gauge needs of the contact (from the arm plant's truth). Not sim::ContactTruth
// (lib/simulation/ArmPlant.hpp): one name, one definition in the namespace.
struct GaugeContactTruth {
  double normal_force_n{0.0};
  bool in_contact{false};
  Eigen::Vector3d probe_axis_ned{Eigen::Vector3d::UnitX()};       // out of the tip
  Eigen::Vector3d surface_normal_ned{-Eigen::Vector3d::UnitX()};  // outward
};

enum class Coupling : uint8_t { kCoupled, kNoTruth, kNoContact, kNoGel, kForceLow, kForceHigh, kMisaligned };
const char *toString(Coupling c);

struct PumpCommand {
  uint32_t id{0};  // a new id is a new command; ids start at 1
  bool run{false};
  double duration_s{0.0};
};

struct PumpState {
  uint32_t command_id{0};    // the last command acted on (accepted or refused)
  bool running{false};
  double run_time_s{0.0};    // run for the last command
  double reservoir_ml{0.0};  // left
  uint16_t doses{0};         // full doses delivered to the tip since start
  bool empty{false};
};

class GaugeSim {
 public:
  explicit GaugeSim(const GaugeSimConfig &config);

  // Takes a new configuration (the reservoir keeps its level); refused with the reason if invalid.
  Status setConfig(const GaugeSimConfig &config);
  const GaugeSimConfig &config() const { return config_; }

  // A pump command at t_us. Repeated ids are ignored; run with a duration that is not finite, not
  // positive or above max_run_time_s is refused (with the reason): the pump stays off and the id is
  // acknowledged, so the commander sees the refusal instead of waiting. run = false stops.
  Status command(const PumpCommand &cmd, uint64_t t_us);
  // Advances the pump and the gel to t_us; `truth` is the latest contact truth if a new one came.
  void update(uint64_t t_us, const GaugeContactTruth *truth);

  Coupling coupling(uint64_t t_us) const;
  // Angle between the probe axis and the surface's inward normal (deg); NaN without truth.
  double misalignmentDeg() const { return misalignment_deg_; }
  // What the gauge measures now (mm at the reference velocity), whether coupled or not.
  double reading(Rng &rng) const;

  bool gelApplied() const { return uses_left_ > 0; }
  int gelUsesLeft() const { return uses_left_; }
  double tipGelMl() const { return tip_gel_; }  // ml towards the next dose
  uint32_t contacts() const { return contacts_; }
  const PumpState &pump() const { return pump_; }
  // Removes the gel from the tip (a wiped probe).
  void wipeGel();

 private:
  void advancePump(uint64_t t_us);
  void trackContact(uint64_t t_us, const GaugeContactTruth &truth);

  GaugeSimConfig config_;
  PumpState pump_;
  uint64_t pump_until_us_{0};
  uint64_t last_update_us_{0};
  double tip_gel_{0.0};
  int uses_left_{0};
  uint32_t contacts_{0};
  bool have_truth_{false};
  uint64_t truth_us_{0};
  GaugeContactTruth truth_{};
  double misalignment_deg_{NAN};
  bool touching_{false};
  uint64_t last_touch_us_{0};
};

}  // namespace omnindt::sim
