#pragma once

// F/T sensor processing for the interaction controller: tare, payload gravity compensation,
// low-pass, continuous deadband and validity flags. Pure math, fed by the ft_sensor module.
//
// Sign convention: raw and output wrenches are what acts on the tool side of the sensor
// ([force; moment about the F/T origin], F/T frame). The compensated output is the wrench the
// environment exerts on the tool: compensated = raw − bias − (W_g(now) − W_g(tare)), where
// W_g(g) = [m g; c × m g] is the weight of the payload beyond the sensor (mass m, CoM c in the
// F/T frame) for the gravity acceleration g in the F/T frame. Pressing the probe tip onto a
// surface (x out of the tip) gives F_x < 0.
// Tare: averages N still samples (refused while the joints move or the wrench varies), stores
// the bias together with the payload gravity wrench at the tare pose, so re-orienting the probe
// afterwards does not leak m·g into the force; a re-tare blends in over tare_blend_time_s.
// Limits: payload inertial (acceleration) forces are not compensated; first-order filter only.

#include <cstdint>
#include <string>

#include "arm/ArmModel.hpp"
#include "util/Expected.hpp"

namespace omnindt::arm {

struct FtConfig {
  double low_pass_cutoff_hz{15.0};                                                // first-order low-pass cutoff [Hz]
  double force_deadband_n{0.03};                                                  // [N]
  double torque_deadband_nm{0.002};                                               // [N m]
  double stale_timeout_s{0.05};                                                   // no sample for longer: invalid [s]
  Vector6 saturation{(Vector6() << 60.0, 60.0, 60.0, 2.0, 2.0, 2.0).finished()};  // |raw| limits [N | N m]
  int tare_samples{100};
  double tare_max_joint_speed_rad_s{0.02};  // any joint faster: refuse to tare [rad/s]
  double tare_max_force_std_n{0.1};         // [N]
  double tare_max_torque_std_nm{0.005};     // [N m]
  double tare_blend_time_s{0.5};            // a re-tare moves the bias over this time [s]
};

// Refused with the first problem found.
Status validate(const FtConfig &config);

struct FtSample {
  uint64_t timestamp_us{0};
  Vector6 raw{Vector6::Zero()};                       // sensor reading, F/T frame
  Eigen::Vector3d gravity{Eigen::Vector3d::Zero()};   // gravity acceleration in the F/T frame [m/s²]
  double joint_speed_rad_s{0.0};                      // max |q̇| of the arm joints [rad/s]
};

enum FtFlag : uint8_t {
  kFtStale = 1u << 0,
  kFtSaturated = 1u << 1,
  kFtNotFinite = 1u << 2,
  kFtNotTared = 1u << 3,
};

struct FtOutput {
  uint64_t timestamp_us{0};
  Vector6 wrench{Vector6::Zero()};  // compensated, filtered, deadbanded
  bool valid{false};
  uint8_t flags{kFtNotTared};
};

enum class TareState : uint8_t { Idle, Collecting, Done, RefusedMoving, RefusedNoisy };

class FtProcessor {
public:
  FtProcessor(const MassProperties &payload, const FtConfig &config);
  Status setConfig(const FtConfig &config);

  void startTare();
  TareState tareState() const { return tare_state_; }
  bool tared() const { return tared_; }
  const Vector6 &bias() const { return bias_; }

  // A new sensor sample.
  const FtOutput &update(const FtSample &sample);
  // Called on the control tick: flags the data stale when no sample came for too long.
  const FtOutput &check(uint64_t now_us);
  const FtOutput &output() const { return out_; }

  // Weight of the payload as seen by the sensor, for gravity g in the F/T frame.
  Vector6 payloadGravityWrench(const Eigen::Vector3d &gravity) const;

private:
  Vector6 offset(const Eigen::Vector3d &gravity) const;

  MassProperties payload_;
  FtConfig config_;
  bool tared_{false};
  Vector6 bias_{Vector6::Zero()};
  Vector6 tare_gravity_wrench_{Vector6::Zero()};
  Vector6 previous_bias_{Vector6::Zero()};
  Vector6 previous_tare_gravity_wrench_{Vector6::Zero()};
  double tare_blend_{1.0};  // 0: previous tare, 1: current tare
  TareState tare_state_{TareState::Idle};
  int tare_count_{0};
  Vector6 tare_sum_{Vector6::Zero()};
  Vector6 tare_sum_squares_{Vector6::Zero()};
  Eigen::Vector3d tare_gravity_sum_{Eigen::Vector3d::Zero()};
  bool filter_initialised_{false};
  uint64_t last_sample_us_{0};
  bool have_sample_{false};
  Vector6 filtered_{Vector6::Zero()};
  FtOutput out_;
};

// Continuous deadband: sign(x)·max(|x| − t, 0).
inline double deadband(double x, double threshold) {
  const double magnitude = std::abs(x) - threshold;
  return magnitude > 0.0 ? std::copysign(magnitude, x) : 0.0;
}

}  // namespace omnindt::arm
