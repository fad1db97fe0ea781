// Unit tests of the estimator library on analytic trajectories (see TrajectorySim_test.hpp).
#include "estimator/Ekf.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "TrajectorySim_test.hpp"

using namespace omnindt::estimator;
using namespace omnindt::estimator::test;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

TEST(EstimatorMath, RotationVectorRoundTripAndSmallAngles) {
  const Vector3d v(0.3, -1.2, 2.0);
  EXPECT_LT((rotationVectorFromQuat(quatFromRotationVector(v)) - v).norm(), 1e-12);
  const Vector3d tiny(1e-12, 0, 0);
  EXPECT_LT((rotationVectorFromQuat(quatFromRotationVector(tiny)) - tiny).norm(), 1e-15);
  EXPECT_TRUE(rotationVectorFromQuat(Quaterniond::Identity()).isZero());
  // q and -q are the same rotation: the shortest vector either way.
  Quaterniond q = quatFromRotationVector(v);
  q.coeffs() = -q.coeffs();
  EXPECT_LT((rotationVectorFromQuat(q) - v).norm(), 1e-12);
}

TEST(EstimatorEkf, StaticAtRestConvergesStaysAndEstimatesBiases) {
  Ekf ekf;
  SimConfig cfg;
  cfg.traj.moving = false;
  cfg.duration_s = 60.0;
  cfg.eval_after_s = 20.0;
  Vector3d drift_start = Vector3d::Zero();
  cfg.step_hook = [&](double t, const Ekf &e) {
    if (std::abs(t - 20.0) < 1e-9) drift_start = e.output().state.pos;
  };
  const SimResult r = runSim(ekf, cfg);
  const Truth truth = cfg.traj.at(0);
  const EkfOutput &o = ekf.output();
  std::printf("static: pos rmse %.4f m, att rms %.3f deg, gyro bias err %.2e, accel bias err %.3f\n", r.pos_rmse,
              r.att_rms_deg, (o.state.gyro_bias - cfg.gyro_bias).norm(), (o.state.accel_bias - cfg.accel_bias).norm());
  EXPECT_TRUE(r.all_finite);
  EXPECT_TRUE(ekf.status().aligned);
  EXPECT_LT(r.pos_rmse, 0.005);
  EXPECT_LT(r.att_max_deg, 0.3);
  EXPECT_LT((o.state.pos - drift_start).norm(), 0.005);  // no drift over the last 40 s
  EXPECT_LT((o.state.pos - truth.pos).norm(), 0.005);
  EXPECT_LT(o.state.vel.norm(), 0.01);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(o.state.gyro_bias(i), cfg.gyro_bias(i), 1e-3) << i;
    EXPECT_NEAR(o.state.accel_bias(i), cfg.accel_bias(i), 0.05) << i;
  }
  EXPECT_TRUE(o.pos_valid);
  EXPECT_TRUE(o.vel_valid);
  EXPECT_FALSE(o.dead_reckoning);
  EXPECT_FALSE(ekf.status().vision_lost);
  EXPECT_EQ(ekf.status().ev_pos_rejected, 0u);
  EXPECT_EQ(ekf.status().pos_reset_counter, 1u);  // the alignment on the first sample
}

TEST(EstimatorEkf, CircleWithYawDelayCompensatedBeatsFusingAsIfCurrent) {
  SimConfig cfg;
  cfg.duration_s = 30.0;
  cfg.eval_after_s = 10.0;
  Ekf ekf;
  const SimResult r = runSim(ekf, cfg);
  // The same data, each vision sample fused as if it had been taken when it arrived.
  EkfParams naive_params;
  naive_params.horizon_us = 0;
  Ekf naive(naive_params);
  SimConfig naive_cfg = cfg;
  naive_cfg.naive_delay = true;
  const SimResult n = runSim(naive, naive_cfg);
  std::printf("circle 2 m/s: compensated pos rmse %.4f m vel rmse %.4f m/s att rms %.3f max %.3f deg\n", r.pos_rmse,
              r.vel_rmse, r.att_rms_deg, r.att_max_deg);
  std::printf("              as-if-current pos rmse %.4f m vel rmse %.4f m/s att rms %.3f deg (rejected %u)\n",
              n.pos_rmse, n.vel_rmse, n.att_rms_deg, naive.status().ev_pos_rejected);
  EXPECT_TRUE(r.all_finite);
  EXPECT_LT(r.pos_rmse, 0.01);
  EXPECT_LT(r.pos_max, 0.03);
  EXPECT_LT(r.vel_rmse, 0.05);
  EXPECT_LT(r.att_rms_deg, 0.3);
  EXPECT_LT(r.att_max_deg, 1.0);
  EXPECT_EQ(ekf.status().ev_pos_rejected, 0u);
  EXPECT_EQ(ekf.status().ev_too_old, 0u);
  EXPECT_GT(n.pos_rmse, 3.0 * r.pos_rmse);
  EXPECT_GT(n.pos_rmse, 0.03);
}

TEST(EstimatorEkf, ConvergesFromTwoMetresAndThirtyDegreesOff) {
  SimConfig cfg;
  cfg.duration_s = 15.0;
  cfg.eval_after_s = 10.0;
  const Truth start = cfg.traj.at(0);
  NominalState wrong;
  wrong.pos = start.pos + Vector3d(2.0, 0.0, 0.0);
  wrong.vel = start.vel;
  wrong.q = Eigen::AngleAxisd(30.0 * std::numbers::pi / 180.0, Vector3d::UnitZ()) * start.q;
  Ekf ekf;
  ekf.initialize(wrong, 1000000);
  double err_at_3s = 0;
  cfg.step_hook = [&](double t, const Ekf &e) {
    if (std::abs(t - 3.0) < 1e-9) err_at_3s = (e.output().state.pos - cfg.traj.at(t).pos).norm();
  };
  const SimResult r = runSim(ekf, cfg);
  std::printf("wrong start: pos err at 3 s %.4f m, rmse after 10 s %.4f m, att rms %.3f deg, resets %u/%u\n",
              err_at_3s, r.pos_rmse, r.att_rms_deg, ekf.status().pos_reset_counter, ekf.status().quat_reset_counter);
  EXPECT_TRUE(r.all_finite);
  EXPECT_LT(err_at_3s, 0.05);
  EXPECT_LT(r.pos_rmse, 0.01);
  EXPECT_LT(r.att_max_deg, 1.0);
  EXPECT_EQ(ekf.status().pos_reset_counter, 0u);  // converged by fusion, within the gates
  EXPECT_EQ(ekf.status().quat_reset_counter, 0u);
}

TEST(EstimatorEkf, FarOffStartIsRejectedThenResetToVision) {
  SimConfig cfg;
  cfg.duration_s = 6.0;
  cfg.eval_after_s = 3.0;
  const Truth start = cfg.traj.at(0);
  NominalState wrong;
  wrong.pos = start.pos + Vector3d(30.0, -20.0, 5.0);
  wrong.q = Eigen::AngleAxisd(2.5, Vector3d::UnitZ()) * Eigen::AngleAxisd(0.7, Vector3d::UnitX()) * start.q;
  Ekf ekf;
  ekf.initialize(wrong, 1000000);
  const SimResult r = runSim(ekf, cfg);
  std::printf("far start: rmse %.4f m after 3 s, rejected %u pos %u att, resets %u/%u\n", r.pos_rmse,
              ekf.status().ev_pos_rejected, ekf.status().ev_att_rejected, ekf.status().pos_reset_counter,
              ekf.status().quat_reset_counter);
  EXPECT_GT(ekf.status().ev_pos_rejected, 5u);
  EXPECT_GT(ekf.status().ev_att_rejected, 5u);
  EXPECT_GE(ekf.status().pos_reset_counter, 1u);
  EXPECT_GE(ekf.status().quat_reset_counter, 1u);
  EXPECT_LT(r.pos_rmse, 0.03);
  EXPECT_LT(r.att_max_deg, 1.5);
}

TEST(EstimatorEkf, OutliersAreRejectedAndCounted) {
  SimConfig cfg;
  cfg.duration_s = 20.0;
  cfg.eval_after_s = 5.0;
  int injected = 0;
  cfg.vision_hook = [&](double t, VisionSample &ev) {
    // Every 2 s after 5 s one sample 1.5 m off, and one 25 deg off in yaw.
    const int k = static_cast<int>(std::floor(t * 30.0 + 0.5));
    if (t > 5.0 && k % 60 == 0) {
      ev.pos += Vector3d(1.5, -0.5, 0.3);
      ++injected;
    }
    if (t > 5.0 && k % 60 == 30) {
      ev.q = Eigen::AngleAxisd(0.44, Vector3d::UnitZ()) * ev.q;
      ++injected;
    }
    return true;
  };
  Ekf ekf;
  const SimResult r = runSim(ekf, cfg);
  const EkfStatus &s = ekf.status();
  std::printf("outliers: %d injected, rejected pos %u att %u vel %u, pos rmse %.4f m, max %.4f m\n", injected,
              s.ev_pos_rejected, s.ev_att_rejected, s.ev_vel_rejected, r.pos_rmse, r.pos_max);
  EXPECT_GE(injected, 12);
  EXPECT_EQ(s.ev_pos_rejected, static_cast<std::uint32_t>(injected / 2));
  EXPECT_EQ(s.ev_att_rejected, static_cast<std::uint32_t>(injected / 2));
  EXPECT_EQ(s.pos_reset_counter, 1u);  // alignment only: single outliers never reset
  EXPECT_LT(r.pos_rmse, 0.01);
  EXPECT_LT(r.pos_max, 0.03);
  EXPECT_LT(r.att_max_deg, 1.0);
}

TEST(EstimatorEkf, VisionLossFlaggedWithin200msAndValidityDropsAfterTimeout) {
  SimConfig cfg;
  cfg.duration_s = 12.0;
  const double loss_start = 5.0, loss_end = 8.0;
  cfg.vision_hook = [&](double t, VisionSample &) { return t < loss_start || t >= loss_end; };
  double lost_at = -1, invalid_at = -1, regained_at = -1, last_fused_s = 0;
  bool valid_during_grace = true;
  Ekf ekf;
  cfg.step_hook = [&](double t, const Ekf &e) {
    const EkfStatus &s = e.status();
    if (t < loss_start + 0.5 && s.last_fused_sample_us > 0) last_fused_s = static_cast<double>(s.last_fused_sample_us - 1000000) * 1e-6;
    if (t > loss_start && lost_at < 0 && s.vision_lost) lost_at = t;
    if (t > loss_start && invalid_at < 0 && !e.output().pos_valid) invalid_at = t;
    if (t > loss_start && t < last_fused_s + 0.9 && !e.output().pos_valid) valid_during_grace = false;
    if (t > loss_end && regained_at < 0 && !s.vision_lost && e.output().pos_valid) regained_at = t;
  };
  const SimResult r = runSim(ekf, cfg);
  std::printf("vision loss: last fused sample %.3f s, lost flagged %.3f s (+%.0f ms), invalid %.3f s, regained %.3f s\n",
              last_fused_s, lost_at, (lost_at - last_fused_s) * 1e3, invalid_at, regained_at);
  EXPECT_TRUE(r.all_finite);
  ASSERT_GT(lost_at, 0);
  EXPECT_LE(lost_at - last_fused_s, 0.200);
  EXPECT_GT(lost_at - last_fused_s, 0.1);  // not on a normal gap
  EXPECT_TRUE(valid_during_grace);
  EXPECT_NEAR(invalid_at - last_fused_s, 1.0, 0.01);  // EKF_NOAID_T
  EXPECT_GT(regained_at, loss_end);
  EXPECT_LT(regained_at, loss_end + 0.2);
  EXPECT_EQ(ekf.status().pos_reset_counter, 1u);  // 3 s of dead reckoning stays within the gates
  EXPECT_LT(r.pos_rmse, 0.5);
}

TEST(EstimatorEkf, NonFiniteInputsAreSkippedCountedAndOutputsStayFinite) {
  SimConfig cfg;
  cfg.duration_s = 10.0;
  int bad_imu = 0, bad_ev = 0;
  cfg.imu_hook = [&](double t, ImuSample &imu) {
    const int k = static_cast<int>(std::lround(t * 1000.0));
    if (k % 97 == 0) { imu.gyro.x() = kNaN; ++bad_imu; }
    else if (k % 101 == 0) { imu.accel.z() = kInf; ++bad_imu; }
    else if (k % 103 == 0) { imu.dt = kNaN; ++bad_imu; }
  };
  cfg.vision_hook = [&](double t, VisionSample &ev) {
    const int k = static_cast<int>(std::floor(t * 30.0 + 0.5));
    if (k % 7 == 0) { ev.pos.y() = kNaN; ++bad_ev; }
    else if (k % 11 == 0) { ev.q.coeffs().setConstant(kInf); ++bad_ev; }
    else if (k % 13 == 0) { ev.vel.z() = -kInf; ++bad_ev; }
    else if (k % 17 == 0) { ev.pos_var.setConstant(kNaN); }  // unknown variance: the floor is used
    return true;
  };
  Ekf ekf;
  const SimResult r = runSim(ekf, cfg);
  std::printf("non-finite: %d bad IMU samples (rejected %u), %d bad vision (counted %u), pos rmse %.4f\n", bad_imu,
              ekf.status().imu_rejected, bad_ev, ekf.status().ev_nonfinite, r.pos_rmse);
  EXPECT_TRUE(r.all_finite);
  EXPECT_EQ(ekf.status().imu_rejected, static_cast<std::uint32_t>(bad_imu));
  EXPECT_EQ(ekf.status().ev_nonfinite, static_cast<std::uint32_t>(bad_ev) - 1);  // one falls before init
  EXPECT_EQ(ekf.status().numerical_resets, 0u);
  EXPECT_LT(r.pos_rmse, 0.02);

  // A whole-NaN sample changes nothing and an all-bad vision sample is refused.
  const EkfOutput before = ekf.output();
  ImuSample bad;
  bad.time_us = before.time_us + 1000;
  bad.dt = 0.001;
  bad.gyro.setConstant(kNaN);
  EXPECT_FALSE(ekf.predict(bad));
  EXPECT_EQ(ekf.output().state.pos, before.state.pos);
  VisionSample ev;
  ev.time_us = before.time_us - 30000;
  ev.has_pos = ev.has_att = true;
  ev.pos.setConstant(kNaN);
  ev.q.coeffs().setConstant(kNaN);
  EXPECT_FALSE(ekf.addVision(ev));
}

TEST(EstimatorEkf, ResetCounterChangeResetsAndPropagatesCounters) {
  SimConfig cfg;
  cfg.duration_s = 10.0;
  cfg.eval_after_s = 7.0;
  // SLAM relocalised at 6 s: a new map frame (rotated 1 rad in yaw and shifted), announced by
  // the counter. Pose and velocity are consistent in the new frame.
  const Vector3d shift(5.0, -3.0, 0.5);
  const Quaterniond rot(Eigen::AngleAxisd(1.0, Vector3d::UnitZ()));
  auto toNew = [&](const Truth &x) {
    Truth y = x;
    y.pos = rot * x.pos + shift;
    y.vel = rot * x.vel;
    y.q = rot * x.q;
    return y;
  };
  cfg.vision_hook = [&](double t, VisionSample &ev) {
    if (t >= 6.0) {
      ev.pos = rot * ev.pos + shift;
      ev.vel = rot * ev.vel;
      ev.q = rot * ev.q;
      ev.reset_counter = 1;
    }
    return true;
  };
  std::uint8_t counter_before = 0;
  double reset_at = -1;
  Vector3d pos_before_reset = Vector3d::Zero();
  Ekf ekf;
  cfg.step_hook = [&](double t, const Ekf &e) {
    if (std::abs(t - 5.9) < 1e-9) counter_before = e.status().pos_reset_counter;
    if (t > 5.9 && reset_at < 0) {
      if (e.status().pos_reset_counter != counter_before) reset_at = t;
      else pos_before_reset = e.output().state.pos;
    }
  };
  const SimResult r = runSim(ekf, cfg);
  const EkfStatus &s = ekf.status();
  const EkfOutput &o = ekf.output();
  const Truth now_new = toNew(cfg.traj.at(10.0));
  const Vector3d expected_delta = toNew(cfg.traj.at(reset_at)).pos - pos_before_reset;
  std::printf("reset counter: at %.3f s pos resets %u -> %u, quat resets %u, delta (%.2f %.2f %.2f), err %.4f m\n",
              reset_at, counter_before, s.pos_reset_counter, s.quat_reset_counter, s.pos_reset_delta.x(),
              s.pos_reset_delta.y(), s.pos_reset_delta.z(), (o.state.pos - now_new.pos).norm());
  EXPECT_TRUE(r.all_finite);
  EXPECT_GT(reset_at, 6.0);
  EXPECT_LT(reset_at, 6.1);  // at the horizon: 60 ms after the first new-frame sample
  EXPECT_EQ(s.pos_reset_counter, counter_before + 1);
  EXPECT_EQ(s.quat_reset_counter, 2u);  // alignment + relocalisation
  EXPECT_EQ(s.ev_reset_counter, 1u);
  EXPECT_LT((s.pos_reset_delta - expected_delta).norm(), 0.03);
  EXPECT_NEAR(rotationVectorFromQuat(s.quat_reset_delta).z(), 1.0, 0.02);
  EXPECT_EQ(s.ev_pos_rejected, 0u);  // the jump was not treated as an outlier
  EXPECT_LT((o.state.pos - now_new.pos).norm(), 0.02);
  EXPECT_LT(angleDeg(o.state.q, now_new.q), 1.0);
}

TEST(EstimatorEkf, UnannouncedJumpIsRejectedThenResetAfterTimeout) {
  SimConfig cfg;
  cfg.duration_s = 10.0;
  cfg.eval_after_s = 8.0;
  const Vector3d jump(0.0, 3.0, 0.0);
  cfg.vision_hook = [&](double t, VisionSample &ev) {
    if (t >= 6.0) ev.pos += jump;
    return true;
  };
  Ekf ekf;
  double reset_at = -1;
  cfg.step_hook = [&](double t, const Ekf &e) {
    if (reset_at < 0 && e.status().pos_reset_counter == 2) reset_at = t;
  };
  runSim(ekf, cfg);
  std::printf("unannounced jump: rejected %u, reset at %.3f s\n", ekf.status().ev_pos_rejected, reset_at);
  EXPECT_GT(reset_at, 6.5);
  EXPECT_LT(reset_at, 6.7);  // EKF_REJ_RST_T 0.5 s + horizon
  EXPECT_GE(ekf.status().ev_pos_rejected, 15u);
  EXPECT_LT((ekf.output().state.pos - (cfg.traj.at(10.0).pos + jump)).norm(), 0.03);
}

TEST(EstimatorEkf, VisionOutsideTheHorizonIsDroppedAndCounted) {
  SimConfig cfg;
  cfg.duration_s = 3.0;
  cfg.ev_latency_s = 0.080;  // beyond the 60 ms horizon
  Ekf ekf;
  runSim(ekf, cfg);
  EXPECT_GT(ekf.status().ev_too_old, 80u);
  EXPECT_FALSE(ekf.status().aligned);
  EXPECT_FALSE(ekf.output().pos_valid);
  // A longer horizon takes them.
  EkfParams p;
  p.horizon_us = 100000;
  Ekf longer(p);
  const SimResult r = runSim(longer, cfg);
  EXPECT_TRUE(longer.status().aligned);
  EXPECT_LT(r.pos_rmse, 0.02);
}

TEST(EkfCovariance, BlockTransitionEqualsTheDenseProduct) {
  // F P Fᵀ by blocks against the product of the full 15x15 matrices, for a random SPD P.
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  Covariance l = Covariance::Zero();
  for (int i = 0; i < kStates; ++i) {
    for (int j = 0; j <= i; ++j) l(i, j) = n(rng);
  }
  const Covariance P = l * l.transpose() + Covariance::Identity();
  const double dt = 0.005;
  const Vector3d dv(0.02, -0.01, -0.049);
  const Matrix3d rdt = Eigen::AngleAxisd(0.3, Vector3d(1, 2, 3).normalized()).toRotationMatrix() * dt;
  auto skew = [](const Vector3d &v) {
    Matrix3d m;
    m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    return m;
  };
  Covariance F = Covariance::Identity();
  F.block<3, 3>(kPos, kVel) = Matrix3d::Identity() * dt;
  F.block<3, 3>(kPos, kAtt) = -0.5 * dt * skew(dv);
  F.block<3, 3>(kPos, kAccelBias) = -0.5 * dt * rdt;
  F.block<3, 3>(kVel, kAtt) = -skew(dv);
  F.block<3, 3>(kVel, kAccelBias) = -rdt;
  F.block<3, 3>(kAtt, kGyroBias) = -rdt;
  const Covariance dense = F * P * F.transpose();
  EXPECT_LT((transitionCovariance(P, dt, dv, rdt) - dense).cwiseAbs().maxCoeff(), 1e-12 * dense.cwiseAbs().maxCoeff());
}
