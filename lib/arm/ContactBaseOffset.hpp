#pragma once
// The vehicle's motion along the contact normal while the probe is held against a surface,
// measured by the arm instead of the estimator. The surface holds the tip and the measured
// joints give the tip against the base, so along the approach axis
//   base + extension = surface + λ / k_e   (the tip sinks λ/k_e into the compliant surface)
// and the base's displacement since the reference is
//   offset = (extension_ref − extension) + (λ − λ_ref) / k̂_e.
// Measured in SITL (1e4 N/m, 3.5 N): this offset is within 0.06 mm of the true base motion and
// its rate within 0.3 mm/s, against 1.2 mm and 3.5 mm/s for the estimate. The reference is taken
// once the contact has loaded (`ready` for a dwell) and the probe has stopped sinking in, so the
// compression while the force rises is not taken for base motion; k̂_e's error then only scales
// the small force wander after it.
// Pure: plain numbers in, plain numbers out; invalid until the reference is taken, and again
// (reset) whenever the probe stops pushing or an input is not finite.

namespace omnindt::arm {

struct ContactOffsetConfig {
  double force_cutoff_hz{5.0};  // low-pass on λ before the compression term [Hz]
  double rate_cutoff_hz{10.0};  // low-pass on the difference quotients [Hz]
  // The reference is taken once `ready` has held this long: while the probe still sinks in
  // (90 mm/s at 1e2 N/m) the surface's damping carries part of λ, and λ/k̂ is no compression.
  double ready_dwell_s{0.3};
};

class ContactBaseOffset {
 public:
  explicit ContactBaseOffset(const ContactOffsetConfig &config = {}) : config_(config) {}

  // One step of dt seconds. pushing: the probe is in force control against the surface;
  // ready: the contact has loaded (the reference is taken once it has held ready_dwell_s while
  // pushing). extension_m: the tip along the approach axis from the arm base (measured joints)
  // [m]; force_n: λ [N]; stiffness_n_m: k̂_e [N/m].
  void update(bool pushing, bool ready, double extension_m, double force_n, double stiffness_n_m, double dt);
  void reset();

  bool valid() const { return valid_; }
  double offsetM() const { return offset_m_; }     // + towards the surface [m]
  double rateMS() const { return rate_m_s_; }      // [m/s]

 private:
  ContactOffsetConfig config_;
  bool valid_{false};
  double extension_ref_m_{0.0};
  double force_ref_n_{0.0};
  double force_filtered_n_{0.0};
  double offset_m_{0.0};
  double rate_m_s_{0.0};
  double ready_for_s_{0.0};
};

}  // namespace omnindt::arm
