#pragma once
// Test harness: an analytic trajectory (circle + vertical and attitude oscillation) turned into
// exact IMU delta angles / specific force (plus bias and white noise) and a delayed, noisy
// vision feed; runs an Ekf on it and records the output error against truth at every IMU step.

#include "estimator/Ekf.hpp"

#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <random>
#include <vector>

namespace omnindt::estimator::test {

struct Truth {
  Vector3d pos, vel, acc;
  Quaterniond q;
};

struct Trajectory {
  double radius{2.0};         // m
  double omega{1.0};          // rad/s around the circle
  double height{1.5};         // m above the origin
  double z_amp{0.2}, z_omega{0.7};
  double yaw_amp{1.0}, yaw_omega{0.5}, yaw0{0.4};
  double tilt_amp{0.15}, tilt_omega{1.3};
  bool moving{true};

  Truth at(double t) const {
    Truth x;
    if (!moving) {
      x.pos = Vector3d(0.3, -0.2, -height);
      x.vel.setZero();
      x.acc.setZero();
      x.q = Eigen::AngleAxisd(yaw0, Vector3d::UnitZ()) * Eigen::AngleAxisd(0.02, Vector3d::UnitY()) *
            Eigen::AngleAxisd(-0.03, Vector3d::UnitX());
      return x;
    }
    const double c = std::cos(omega * t), s = std::sin(omega * t);
    x.pos = Vector3d(radius * c, radius * s, -height + z_amp * std::sin(z_omega * t));
    x.vel = Vector3d(-radius * omega * s, radius * omega * c, z_amp * z_omega * std::cos(z_omega * t));
    x.acc = Vector3d(-radius * omega * omega * c, -radius * omega * omega * s,
                     -z_amp * z_omega * z_omega * std::sin(z_omega * t));
    const double yaw = yaw0 + yaw_amp * std::sin(yaw_omega * t);
    const double roll = tilt_amp * std::sin(tilt_omega * t);
    const double pitch = tilt_amp * std::cos(0.8 * tilt_omega * t);
    x.q = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Vector3d::UnitX());
    return x;
  }
};

struct SimConfig {
  Trajectory traj{};
  double duration_s{20.0};
  double imu_rate_hz{1000.0};
  Vector3d gyro_bias{0.01, -0.008, 0.005};
  Vector3d accel_bias{0.15, -0.1, 0.2};
  double gyro_sigma{0.0107};  // per sample: 3.4e-4 rad/s/√Hz at 1 kHz
  double accel_sigma{0.126};  // 4e-3 m/s²/√Hz at 1 kHz
  double ev_period_s{1.0 / 30.0};
  double ev_latency_s{0.040};
  double ev_pos_sigma{0.005}, ev_att_sigma{0.005}, ev_vel_sigma{0.02};
  bool ev_vel{true};
  bool naive_delay{false};  // stamp vision with its arrival time (fuse it as if it were current)
  double eval_after_s{5.0};
  std::uint32_t seed{7};
  // Hooks: change a vision sample before delivery (return false to drop it), or an IMU sample.
  std::function<bool(double t_sample, VisionSample &)> vision_hook{};
  std::function<void(double t, ImuSample &)> imu_hook{};
  std::function<void(double t, const Ekf &)> step_hook{};
};

struct SimResult {
  double pos_rmse{0}, vel_rmse{0}, att_rms_deg{0}, att_max_deg{0}, pos_max{0};
  int samples{0};
  bool all_finite{true};
};

inline double angleDeg(const Quaterniond &a, const Quaterniond &b) {
  return rotationVectorFromQuat(a * b.conjugate()).norm() * 180.0 / std::numbers::pi;
}

inline SimResult runSim(Ekf &ekf, const SimConfig &cfg) {
  std::mt19937 rng(cfg.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  auto noise3 = [&](double s) { return Vector3d(s * n01(rng), s * n01(rng), s * n01(rng)); };
  const auto dt_us = static_cast<std::uint64_t>(std::llround(1e6 / cfg.imu_rate_hz));
  const double dt = static_cast<double>(dt_us) * 1e-6;
  const auto steps = static_cast<std::uint64_t>(cfg.duration_s / dt);
  const auto latency_us = static_cast<std::uint64_t>(cfg.ev_latency_s * 1e6);
  const auto ev_period_us = static_cast<std::uint64_t>(cfg.ev_period_s * 1e6);
  const std::uint64_t t0 = 1000000;  // boot time offset, like a real clock

  struct Pending {
    std::uint64_t arrive;
    VisionSample ev;
  };
  std::vector<Pending> pending;
  std::uint64_t next_ev = t0 + ev_period_us;
  SimResult r;
  double se_p = 0, se_v = 0, se_a = 0;
  for (std::uint64_t k = 1; k <= steps; ++k) {
    const std::uint64_t t_us = t0 + k * dt_us;
    const double t = static_cast<double>(t_us - t0) * 1e-6;
    const Truth a = cfg.traj.at(t - dt), b = cfg.traj.at(t), mid = cfg.traj.at(t - 0.5 * dt);
    ImuSample imu;
    imu.time_us = t_us;
    imu.dt = dt;
    imu.gyro = rotationVectorFromQuat(a.q.conjugate() * b.q) / dt + cfg.gyro_bias + noise3(cfg.gyro_sigma);
    imu.accel = mid.q.conjugate() * (mid.acc - Vector3d(0, 0, kGravity)) + cfg.accel_bias + noise3(cfg.accel_sigma);
    if (cfg.imu_hook) cfg.imu_hook(t, imu);
    ekf.predict(imu);

    if (t_us >= next_ev) {
      const Truth x = cfg.traj.at(static_cast<double>(next_ev - t0) * 1e-6);
      VisionSample ev;
      ev.time_us = next_ev;
      ev.has_pos = ev.has_att = true;
      ev.has_vel = cfg.ev_vel;
      ev.pos = x.pos + noise3(cfg.ev_pos_sigma);
      ev.q = (x.q * quatFromRotationVector(noise3(cfg.ev_att_sigma))).normalized();
      ev.vel = x.vel + noise3(cfg.ev_vel_sigma);
      ev.pos_var.setConstant(cfg.ev_pos_sigma * cfg.ev_pos_sigma);
      ev.att_var.setConstant(cfg.ev_att_sigma * cfg.ev_att_sigma);
      ev.vel_var.setConstant(cfg.ev_vel_sigma * cfg.ev_vel_sigma);
      const bool keep = !cfg.vision_hook || cfg.vision_hook(static_cast<double>(next_ev - t0) * 1e-6, ev);
      if (keep) pending.push_back({next_ev + latency_us, ev});
      next_ev += ev_period_us;
    }
    for (auto it = pending.begin(); it != pending.end();) {
      if (it->arrive <= t_us) {
        VisionSample ev = it->ev;
        if (cfg.naive_delay) ev.time_us = t_us;
        ekf.addVision(ev, t_us);
        it = pending.erase(it);
      } else {
        ++it;
      }
    }
    if (cfg.step_hook) cfg.step_hook(t, ekf);

    const EkfOutput &o = ekf.output();
    const bool fin = o.state.pos.allFinite() && o.state.vel.allFinite() && o.state.q.coeffs().allFinite() &&
                     o.angular_velocity.allFinite() && o.acceleration.allFinite() && o.pos_var.allFinite();
    r.all_finite = r.all_finite && fin;
    if (t >= cfg.eval_after_s) {
      const double ep = (o.state.pos - b.pos).norm();
      se_p += ep * ep;
      se_v += (o.state.vel - b.vel).squaredNorm();
      const double ea = angleDeg(o.state.q, b.q);
      se_a += ea * ea;
      r.att_max_deg = std::max(r.att_max_deg, ea);
      r.pos_max = std::max(r.pos_max, ep);
      ++r.samples;
    }
  }
  if (r.samples > 0) {
    r.pos_rmse = std::sqrt(se_p / r.samples);
    r.vel_rmse = std::sqrt(se_v / r.samples);
    r.att_rms_deg = std::sqrt(se_a / r.samples);
  }
  return r;
}

}  // namespace omnindt::estimator::test
