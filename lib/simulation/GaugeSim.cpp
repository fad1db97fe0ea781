#include "simulation/GaugeSim.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace omnindt::sim {

namespace {
double seconds(uint64_t us) { return static_cast<double>(us) * 1e-6; }
uint64_t micros(double s) { return static_cast<uint64_t>(std::llround(s * 1e6)); }
}  // namespace

Status validate(const GaugeSimConfig &c) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(c.plate_thickness_mm)) return Status::failure("plate thickness must be positive");
  if (!positive(c.material_velocity_m_s) || !positive(c.reference_velocity_m_s)) {
    return Status::failure("sound velocities must be positive");
  }
  if (!std::isfinite(c.noise_std_mm) || c.noise_std_mm < 0.0) return Status::failure("noise must be finite and >= 0");
  if (!std::isfinite(c.force_min_n) || !std::isfinite(c.force_max_n) || c.force_min_n < 0.0 || c.force_max_n <= c.force_min_n) {
    return Status::failure("coupling force band must satisfy 0 <= min < max");
  }
  if (!positive(c.max_misalignment_deg) || c.max_misalignment_deg >= 90.0) {
    return Status::failure("misalignment limit must be in (0, 90) deg");
  }
  if (!positive(c.pump_rate_ml_s) || !positive(c.dose_volume_ml)) {
    return Status::failure("pump rate and dose volume must be positive");
  }
  if (!std::isfinite(c.reservoir_volume_ml) || c.reservoir_volume_ml < 0.0) {
    return Status::failure("reservoir must be finite and >= 0");
  }
  if (!positive(c.max_run_time_s)) return Status::failure("maximum run time must be positive");
  if (c.gel_uses < 1) return Status::failure("a dose must last at least one contact");
  if (!std::isfinite(c.contact_end_time_s) || c.contact_end_time_s < 0.0) {
    return Status::failure("contact end time must be >= 0");
  }
  if (!positive(c.truth_timeout_s)) return Status::failure("truth timeout must be positive");
  return Status::success();
}

const char *toString(Coupling c) {
  switch (c) {
    case Coupling::kCoupled: return "coupled";
    case Coupling::kNoTruth: return "no contact truth";
    case Coupling::kNoContact: return "not in contact";
    case Coupling::kNoGel: return "no gel on the tip";
    case Coupling::kForceLow: return "force below the band";
    case Coupling::kForceHigh: return "force above the band";
    case Coupling::kMisaligned: return "misaligned";
  }
  return "?";
}

GaugeSim::GaugeSim(const GaugeSimConfig &config) : config_(config) {
  pump_.reservoir_ml = std::max(0.0, config.reservoir_volume_ml);
  pump_.empty = pump_.reservoir_ml <= 0.0;
}

Status GaugeSim::setConfig(const GaugeSimConfig &config) {
  Status status = validate(config);
  if (!status) return status;
  config_ = config;
  uses_left_ = std::min(uses_left_, config_.gel_uses);
  return status;
}

Status GaugeSim::command(const PumpCommand &cmd, uint64_t t_us) {
  if (cmd.id == pump_.command_id) return Status::success();  // already acted on (re-published or stale)
  advancePump(t_us);
  pump_.command_id = cmd.id;
  if (!cmd.run) {
    pump_.running = false;
    return Status::success();
  }
  if (!std::isfinite(cmd.duration_s) || cmd.duration_s <= 0.0 || cmd.duration_s > config_.max_run_time_s) {
    pump_.running = false;
    pump_.run_time_s = 0.0;
    return Status::failure("run duration must be in (0, " + std::to_string(config_.max_run_time_s) + "] s");
  }
  pump_.running = true;
  pump_.run_time_s = 0.0;
  pump_until_us_ = t_us + micros(cmd.duration_s);
  return Status::success();
}

void GaugeSim::advancePump(uint64_t t_us) {
  if (t_us <= last_update_us_) return;
  if (pump_.running) {
    const uint64_t end = std::min(t_us, pump_until_us_);
    const double dt = end > last_update_us_ ? seconds(end - last_update_us_) : 0.0;
    pump_.run_time_s += dt;
    const double delivered = std::min(config_.pump_rate_ml_s * dt, pump_.reservoir_ml);
    pump_.reservoir_ml -= delivered;
    tip_gel_ += delivered;
    while (tip_gel_ >= config_.dose_volume_ml - 1e-12) {
      tip_gel_ = std::max(0.0, tip_gel_ - config_.dose_volume_ml);
      uses_left_ = config_.gel_uses;
      if (pump_.doses < UINT16_MAX) ++pump_.doses;
    }
    if (t_us >= pump_until_us_) pump_.running = false;
  }
  pump_.empty = pump_.reservoir_ml <= 1e-12;
  last_update_us_ = t_us;
}

void GaugeSim::trackContact(uint64_t t_us, const GaugeContactTruth &truth) {
  if (truth.in_contact) {
    touching_ = true;
    last_touch_us_ = t_us;
  } else if (touching_ && t_us - last_touch_us_ >= micros(config_.contact_end_time_s)) {
    touching_ = false;
    ++contacts_;
    if (uses_left_ > 0 && --uses_left_ == 0) tip_gel_ = 0.0;  // the last of the dose wiped off
  }
}

void GaugeSim::update(uint64_t t_us, const GaugeContactTruth *truth) {
  advancePump(t_us);
  if (truth != nullptr) {
    truth_ = *truth;
    truth_us_ = t_us;
    have_truth_ = true;
    const double na = truth->probe_axis_ned.norm(), nn = truth->surface_normal_ned.norm();
    if (std::isfinite(na) && std::isfinite(nn) && na > 1e-6 && nn > 1e-6) {
      const double c = std::clamp(-truth->probe_axis_ned.dot(truth->surface_normal_ned) / (na * nn), -1.0, 1.0);
      misalignment_deg_ = std::acos(c) * 180.0 / std::numbers::pi;
    } else {
      misalignment_deg_ = NAN;
    }
  }
  if (have_truth_) trackContact(t_us, truth_);
}

Coupling GaugeSim::coupling(uint64_t t_us) const {
  if (!have_truth_ || t_us - truth_us_ > micros(config_.truth_timeout_s) || !std::isfinite(truth_.normal_force_n)) {
    return Coupling::kNoTruth;
  }
  if (!truth_.in_contact) return Coupling::kNoContact;
  if (!gelApplied()) return Coupling::kNoGel;
  if (truth_.normal_force_n < config_.force_min_n) return Coupling::kForceLow;
  if (truth_.normal_force_n > config_.force_max_n) return Coupling::kForceHigh;
  if (!(misalignment_deg_ <= config_.max_misalignment_deg)) return Coupling::kMisaligned;  // NaN too
  return Coupling::kCoupled;
}

double GaugeSim::reading(Rng &rng) const {
  const double mm = config_.plate_thickness_mm + config_.noise_std_mm * rng.normal();
  return std::max(0.0, mm) * config_.reference_velocity_m_s / config_.material_velocity_m_s;
}

void GaugeSim::wipeGel() {
  uses_left_ = 0;
  tip_gel_ = 0.0;
}

}  // namespace omnindt::sim
