#include "estimator/Ekf.hpp"

#include <algorithm>
#include <cmath>

namespace omnindt::estimator {

namespace {

constexpr double kMaxGyroBias = 0.5;   // rad/s: beyond this the IMU is broken, not biased
constexpr double kMaxAccelBias = 3.0;  // m/s²
constexpr double kMinVar = 1e-12;
constexpr double kMaxVar = 1e6;

Matrix3d skew(const Vector3d &v) {
  Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

bool finite(const Vector3d &v) { return v.allFinite(); }
bool finite(const Quaterniond &q) { return q.coeffs().allFinite(); }
bool finite(const NominalState &s) {
  return finite(s.pos) && finite(s.vel) && finite(s.q) && finite(s.gyro_bias) && finite(s.accel_bias);
}

// Measurement variance: the feed's own when it is larger than the floor, else the floor.
double measVar(double feed_var, double noise) {
  const double floor = std::max(noise * noise, kMinVar);
  return std::isfinite(feed_var) && feed_var > floor ? feed_var : floor;
}

// Strapdown step of the nominal state (midpoint rotation). Optionally returns the world-frame
// specific-force delta and mean rotation for the covariance batch.
void integrate(NominalState &s, const ImuSample &m, Vector3d *dv_world, Matrix3d *r_mean) {
  const Vector3d w = m.gyro - s.gyro_bias;
  const Vector3d f = m.accel - s.accel_bias;
  const Matrix3d r0 = s.q.toRotationMatrix();
  s.q = (s.q * quatFromRotationVector(w * m.dt)).normalized();
  const Matrix3d rm = 0.5 * (r0 + s.q.toRotationMatrix());
  const Vector3d fw = rm * f;
  const Vector3d a = fw + Vector3d(0.0, 0.0, kGravity);
  s.pos += s.vel * m.dt + 0.5 * a * m.dt * m.dt;
  s.vel += a * m.dt;
  if (dv_world != nullptr) *dv_world = fw * m.dt;
  if (r_mean != nullptr) *r_mean = rm;
}

void clampBiases(NominalState &s) {
  for (int i = 0; i < 3; ++i) {
    s.gyro_bias(i) = std::clamp(s.gyro_bias(i), -kMaxGyroBias, kMaxGyroBias);
    s.accel_bias(i) = std::clamp(s.accel_bias(i), -kMaxAccelBias, kMaxAccelBias);
  }
}

void resetBlock(Covariance &P, int first, const Vector3d &var) {
  for (int i = 0; i < 3; ++i) {
    P.row(first + i).setZero();
    P.col(first + i).setZero();
    P(first + i, first + i) = var(i);
  }
}

}  // namespace

Quaterniond quatFromRotationVector(const Vector3d &v) {
  const double angle = v.norm();
  if (!(angle > 1e-9)) {
    return Quaterniond(1.0, 0.5 * v.x(), 0.5 * v.y(), 0.5 * v.z()).normalized();
  }
  const double s = std::sin(0.5 * angle) / angle;
  return Quaterniond(std::cos(0.5 * angle), s * v.x(), s * v.y(), s * v.z());
}

Vector3d rotationVectorFromQuat(const Quaterniond &q_in) {
  Quaterniond q = q_in;
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // shortest rotation
  const Vector3d u = q.vec();
  const double sn = u.norm();
  if (!(sn > 1e-9)) return 2.0 * u;
  return (2.0 * std::atan2(sn, q.w()) / sn) * u;
}

Ekf::Ekf(const EkfParams &params) { setParams(params); }

void Ekf::setParams(const EkfParams &params) {
  params_ = params;
  params_.horizon_us = std::min<std::uint32_t>(params_.horizon_us, 400000);
  params_.pred_dt_us = std::clamp<std::uint32_t>(params_.pred_dt_us, 1000, 20000);
}

void Ekf::restart() {
  const std::uint32_t numerical = status_.numerical_resets;
  const std::uint32_t imu_rejected = status_.imu_rejected;
  initialized_ = false;
  need_replay_ = pending_pos_reset_ = pending_att_reset_ = false;
  imu_head_ = imu_count_ = 0;
  ev_head_ = ev_count_ = 0;
  last_ev_queued_us_ = 0;
  have_ev_counter_ = false;
  pos_reject_since_ = att_reject_since_ = 0;
  last_pos_fused_us_ = last_vel_fused_us_ = 0;
  acc_dv_.setZero();
  acc_rdt_.setZero();
  acc_dt_ = 0.0;
  status_ = EkfStatus{};
  status_.numerical_resets = numerical;
  status_.imu_rejected = imu_rejected;
}

void Ekf::resetCovariance() {
  StateVector d;
  const double p = params_.init_pos_sd, v = params_.init_vel_sd, t = params_.init_tilt_sd, y = params_.init_yaw_sd;
  const double bg = params_.init_gyro_bias_sd, ba = params_.init_accel_bias_sd;
  d << p * p, p * p, p * p, v * v, v * v, v * v, t * t, t * t, y * y, bg * bg, bg * bg, bg * bg, ba * ba, ba * ba,
      ba * ba;
  P_ = d.cwiseMax(kMinVar).asDiagonal();
}

void Ekf::initialize(const NominalState &state, std::uint64_t time_us) {
  restart();
  x_ = state;
  x_.q.normalize();
  clampBiases(x_);
  y_ = x_;
  resetCovariance();
  horizon_us_ = time_us;
  last_imu_ = ImuSample{};
  last_imu_.time_us = time_us;
  status_.aligned = true;
  initialized_ = true;
}

void Ekf::startFromAccel(const ImuSample &imu) {
  // At rest the specific force is -g along body down: roll and pitch from its direction.
  const Vector3d f = imu.accel;
  NominalState s;
  if (f.norm() > 0.5 * kGravity && f.norm() < 2.0 * kGravity) {
    const double roll = std::atan2(-f.y(), -f.z());
    const double pitch = std::atan2(f.x(), std::hypot(f.y(), f.z()));
    s.q = Eigen::AngleAxisd(pitch, Vector3d::UnitY()) * Eigen::AngleAxisd(roll, Vector3d::UnitX());
  }
  initialize(s, imu.time_us);
  status_.aligned = false;  // heading and position come from the first vision sample
}

bool Ekf::predict(const ImuSample &imu) {
  const bool valid = finite(imu.gyro) && finite(imu.accel) && std::isfinite(imu.dt) && imu.dt > 0.0 && imu.dt <= 0.1 &&
                     (!initialized_ || imu.time_us > last_imu_.time_us);
  if (!valid) {
    ++status_.imu_rejected;
    return false;
  }
  if (!initialized_) {
    startFromAccel(imu);
    last_imu_ = imu;
  } else {
    last_imu_ = imu;
    if (imu_count_ == kImuCapacity) consumeOldest();  // horizon longer than the ring: shorten it
    imu_[static_cast<std::size_t>((imu_head_ + imu_count_) % kImuCapacity)] = imu;
    ++imu_count_;
    integrate(y_, imu, nullptr, nullptr);
    advanceHorizon();
    if (need_replay_) replayOutput();
  }
  updateFlags();
  return true;
}

void Ekf::consumeOldest() {
  const ImuSample &m = imuAt(0);
  Vector3d dv;
  Matrix3d rm;
  integrate(x_, m, &dv, &rm);
  acc_dv_ += dv;
  acc_rdt_ += rm * m.dt;
  acc_dt_ += m.dt;
  horizon_us_ = m.time_us;
  const double half_period_us = 0.5e6 * m.dt;
  imu_head_ = (imu_head_ + 1) % kImuCapacity;
  --imu_count_;
  // A vision sample is due at the IMU sample nearest to its sample time.
  const bool ev_due =
      ev_count_ > 0 && static_cast<double>(ev_[static_cast<std::size_t>(ev_head_)].time_us) <=
                           static_cast<double>(horizon_us_) + half_period_us;
  if (acc_dt_ * 1e6 >= static_cast<double>(params_.pred_dt_us) || ev_due) propagateCovariance();
  if (ev_due) fuseDue(static_cast<std::uint64_t>(static_cast<double>(horizon_us_) + half_period_us));
}

void Ekf::advanceHorizon() {
  const std::uint64_t now = last_imu_.time_us;
  while (imu_count_ > 0 && imuAt(0).time_us + params_.horizon_us <= now) {
    consumeOldest();
  }
}

Covariance transitionCovariance(const Covariance &P, double dt, const Vector3d &dv, const Matrix3d &rdt) {
  const Matrix3d dvx = skew(dv);
  const Matrix3d pos_att = -0.5 * dt * dvx, pos_ab = -0.5 * dt * rdt, vel_att = -dvx, vel_ab = -rdt, att_gb = -rdt;
  // A = F P (rows), then A Fᵀ (columns); F's non-identity blocks:
  // pos <- vel dt, att pos_att, accel bias pos_ab;  vel <- att vel_att, accel bias vel_ab;  att <- gyro bias att_gb.
  Covariance a = P;
  a.middleRows<3>(kPos) += dt * P.middleRows<3>(kVel) + pos_att * P.middleRows<3>(kAtt) + pos_ab * P.middleRows<3>(kAccelBias);
  a.middleRows<3>(kVel) += vel_att * P.middleRows<3>(kAtt) + vel_ab * P.middleRows<3>(kAccelBias);
  a.middleRows<3>(kAtt) += att_gb * P.middleRows<3>(kGyroBias);
  Covariance next = a;
  next.middleCols<3>(kPos) += dt * a.middleCols<3>(kVel) + a.middleCols<3>(kAtt) * pos_att.transpose() +
                              a.middleCols<3>(kAccelBias) * pos_ab.transpose();
  next.middleCols<3>(kVel) += a.middleCols<3>(kAtt) * vel_att.transpose() + a.middleCols<3>(kAccelBias) * vel_ab.transpose();
  next.middleCols<3>(kAtt) += a.middleCols<3>(kGyroBias) * att_gb.transpose();
  return next;
}

void Ekf::propagateCovariance() {
  const double dt = acc_dt_;
  if (!(dt > 0.0)) return;
  Covariance next = transitionCovariance(P_, dt, acc_dv_, acc_rdt_);
  const double qa = params_.accel_noise * params_.accel_noise * dt;
  const double qg = params_.gyro_noise * params_.gyro_noise * dt;
  const double qbg = params_.gyro_bias_noise * params_.gyro_bias_noise * dt;
  const double qba = params_.accel_bias_noise * params_.accel_bias_noise * dt;
  for (int i = 0; i < 3; ++i) {
    next(kPos + i, kPos + i) += qa * dt * dt / 3.0;
    next(kVel + i, kVel + i) += qa;
    next(kAtt + i, kAtt + i) += qg;
    next(kGyroBias + i, kGyroBias + i) += qbg;
    next(kAccelBias + i, kAccelBias + i) += qba;
  }
  P_ = 0.5 * (next + next.transpose());
  for (int i = 0; i < kStates; ++i) P_(i, i) = std::clamp(P_(i, i), kMinVar, kMaxVar);
  acc_dv_.setZero();
  acc_rdt_.setZero();
  acc_dt_ = 0.0;
}

void Ekf::fuseDue(std::uint64_t t_us) {
  while (ev_count_ > 0 && ev_[static_cast<std::size_t>(ev_head_)].time_us <= t_us) {
    const VisionSample ev = ev_[static_cast<std::size_t>(ev_head_)];
    ev_head_ = (ev_head_ + 1) % kEvCapacity;
    --ev_count_;
    fuse(ev);
  }
}

bool Ekf::addVision(const VisionSample &in, std::uint64_t now_us) {
  if (!initialized_) {
    ++status_.ev_too_old;
    return false;
  }
  const std::uint64_t now = now_us != 0 ? now_us : last_imu_.time_us;
  VisionSample ev = in;
  bool malformed = false;
  if (ev.has_pos && !finite(ev.pos)) {
    ev.has_pos = false;
    malformed = true;
  }
  if (ev.has_vel && !finite(ev.vel)) {
    ev.has_vel = false;
    malformed = true;
  }
  if (ev.has_att) {
    const double n = ev.q.norm();
    if (!finite(ev.q) || !(n > 0.5 && n < 1.5)) {
      ev.has_att = false;
      malformed = true;
    } else {
      ev.q.normalize();
    }
  }
  if (malformed) ++status_.ev_nonfinite;
  if (!(ev.has_pos || ev.has_att || ev.has_vel)) return false;
  // Sample time: not behind the horizon, in order, and not from the future.
  const bool too_old = ev.time_us == 0 || ev.time_us + 2000 < horizon_us_ ||
                       (ev_count_ > 0 && ev.time_us <= last_ev_queued_us_) || ev.time_us > now + 1000000;
  if (too_old) {
    ++status_.ev_too_old;
    return false;
  }
  if (ev_count_ == kEvCapacity) {
    ++status_.ev_queue_overflow;
    return false;
  }
  ev_[static_cast<std::size_t>((ev_head_ + ev_count_) % kEvCapacity)] = ev;
  ++ev_count_;
  last_ev_queued_us_ = ev.time_us;
  status_.last_ev_delay_us = now > ev.time_us ? now - ev.time_us : 0;
  return true;
}

void Ekf::resetToVision(const VisionSample &ev, bool pos, bool att) {
  if (pos && ev.has_pos) {
    x_.pos = ev.pos;
    resetBlock(P_, kPos,
               Vector3d(measVar(ev.pos_var.x(), params_.ev_pos_noise), measVar(ev.pos_var.y(), params_.ev_pos_noise),
                        measVar(ev.pos_var.z(), params_.ev_pos_noise)));
    if (ev.has_vel) {
      x_.vel = ev.vel;
      resetBlock(P_, kVel,
                 Vector3d(measVar(ev.vel_var.x(), params_.ev_vel_noise), measVar(ev.vel_var.y(), params_.ev_vel_noise),
                          measVar(ev.vel_var.z(), params_.ev_vel_noise)));
      last_vel_fused_us_ = ev.time_us;
    }
    ++status_.pos_reset_counter;
    last_pos_fused_us_ = ev.time_us;
    pos_reject_since_ = 0;
    pending_pos_reset_ = true;
  }
  if (att && ev.has_att) {
    x_.q = ev.q;
    resetBlock(P_, kAtt,
               Vector3d(measVar(ev.att_var.x(), params_.ev_att_noise), measVar(ev.att_var.y(), params_.ev_att_noise),
                        measVar(ev.att_var.z(), params_.ev_att_noise)));
    ++status_.quat_reset_counter;
    att_reject_since_ = 0;
    pending_att_reset_ = true;
  }
  if (pending_pos_reset_ || pending_att_reset_) {
    status_.last_fused_sample_us = ev.time_us;
    need_replay_ = true;
  }
}

void Ekf::fuse(const VisionSample &ev) {
  // The feed says it jumped (SLAM relocalised): take its pose, do not fuse across the jump.
  if (have_ev_counter_ && ev.reset_counter != status_.ev_reset_counter) {
    status_.ev_reset_counter = ev.reset_counter;
    resetToVision(ev, true, true);
    return;
  }
  have_ev_counter_ = true;
  status_.ev_reset_counter = ev.reset_counter;
  if (!status_.aligned) {
    resetToVision(ev, true, true);
    status_.aligned = ev.has_pos;
    return;
  }

  struct Group {
    bool use;
    int index;
    Vector3d innov;
    Vector3d r;
  };
  const bool use_pos = ev.has_pos && params_.fuse_ev_pos;
  const bool use_att = ev.has_att && params_.fuse_ev_att;
  const bool use_vel = ev.has_vel && params_.fuse_ev_vel;
  Quaterniond q_err = ev.q * x_.q.conjugate();
  Group groups[3] = {
      {use_pos, kPos, ev.pos - x_.pos, Vector3d::Zero()},
      {use_att, kAtt, rotationVectorFromQuat(q_err), Vector3d::Zero()},
      {use_vel, kVel, ev.vel - x_.vel, Vector3d::Zero()},
  };
  const Vector3d *vars[3] = {&ev.pos_var, &ev.att_var, &ev.vel_var};
  const double noise[3] = {params_.ev_pos_noise, params_.ev_att_noise, params_.ev_vel_noise};
  const double gate[3] = {params_.ev_pos_gate, params_.ev_att_gate, params_.ev_vel_gate};
  Vector3d *innov_out[3] = {&status_.pos_innov, &status_.att_innov, &status_.vel_innov};
  Vector3d *innov_var_out[3] = {&status_.pos_innov_var, &status_.att_innov_var, &status_.vel_innov_var};
  double *ratio_out[3] = {&status_.pos_test_ratio, &status_.att_test_ratio, &status_.vel_test_ratio};
  std::uint32_t *rejected_out[3] = {&status_.ev_pos_rejected, &status_.ev_att_rejected, &status_.ev_vel_rejected};

  // Gate each group on the prior covariance (whole group in or out, like PX4).
  bool accepted[3] = {false, false, false};
  for (int g = 0; g < 3; ++g) {
    Group &gr = groups[g];
    if (!gr.use) continue;
    double ratio = 0.0;
    Vector3d s;
    for (int i = 0; i < 3; ++i) {
      gr.r(i) = measVar((*vars[g])(i), noise[g]);
      s(i) = P_(gr.index + i, gr.index + i) + gr.r(i);
      const double g2 = std::max(gate[g] * gate[g], 1e-6);
      ratio = std::max(ratio, gr.innov(i) * gr.innov(i) / (g2 * s(i)));
    }
    *innov_out[g] = gr.innov;
    *innov_var_out[g] = s;
    *ratio_out[g] = std::isfinite(ratio) ? ratio : 1e9;
    accepted[g] = ratio <= 1.0;
    if (!accepted[g]) ++*rejected_out[g];
  }

  // Sequential scalar updates (H rows are unit vectors, R diagonal: equal to the batch update).
  StateVector dx = StateVector::Zero();
  bool any = false;
  for (int g = 0; g < 3; ++g) {
    if (!accepted[g]) continue;
    for (int i = 0; i < 3; ++i) {
      const int idx = groups[g].index + i;
      const double s = P_(idx, idx) + groups[g].r(i);
      if (!(s > kMinVar) || !std::isfinite(s)) continue;
      const StateVector k = P_.col(idx) / s;
      const Eigen::Matrix<double, 1, kStates> row = P_.row(idx);
      dx += k * (groups[g].innov(i) - dx(idx));
      P_ -= k * row;
      any = true;
    }
  }
  if (any) {
    P_ = 0.5 * (P_ + P_.transpose()).eval();
    for (int i = 0; i < kStates; ++i) P_(i, i) = std::clamp(P_(i, i), kMinVar, kMaxVar);
    x_.pos += dx.segment<3>(kPos);
    x_.vel += dx.segment<3>(kVel);
    x_.q = (quatFromRotationVector(dx.segment<3>(kAtt)) * x_.q).normalized();
    x_.gyro_bias += dx.segment<3>(kGyroBias);
    x_.accel_bias += dx.segment<3>(kAccelBias);
    clampBiases(x_);
    ++status_.ev_fused;
    status_.last_fused_sample_us = ev.time_us;
    need_replay_ = true;
  }
  if (accepted[0]) {
    last_pos_fused_us_ = ev.time_us;
    pos_reject_since_ = 0;
  }
  if (accepted[2]) last_vel_fused_us_ = ev.time_us;
  if (accepted[1]) att_reject_since_ = 0;

  // Persistent rejection means the filter, not the feed, is wrong (or the feed jumped without
  // saying so): after reject_reset_us of it, take the vision pose.
  if (use_pos && !accepted[0]) {
    if (pos_reject_since_ == 0) pos_reject_since_ = ev.time_us;
    if (ev.time_us - pos_reject_since_ >= params_.reject_reset_us) resetToVision(ev, true, false);
  }
  if (use_att && !accepted[1]) {
    if (att_reject_since_ == 0) att_reject_since_ = ev.time_us;
    if (ev.time_us - att_reject_since_ >= params_.reject_reset_us) resetToVision(ev, false, true);
  }
}

void Ekf::replayOutput() {
  const NominalState before = y_;
  y_ = x_;
  for (int i = 0; i < imu_count_; ++i) integrate(y_, imuAt(i), nullptr, nullptr);
  need_replay_ = false;
  if (pending_pos_reset_) status_.pos_reset_delta = y_.pos - before.pos;
  if (pending_att_reset_) status_.quat_reset_delta = (y_.q * before.q.conjugate()).normalized();
  pending_pos_reset_ = pending_att_reset_ = false;
}

void Ekf::updateFlags() {
  const std::uint64_t now = last_imu_.time_us;
  EkfOutput o;
  o.time_us = now;
  o.state = y_;
  o.angular_velocity = last_imu_.gyro - y_.gyro_bias;
  o.acceleration = y_.q * (last_imu_.accel - y_.accel_bias) + Vector3d(0.0, 0.0, kGravity);
  o.pos_var = P_.diagonal().segment<3>(kPos);
  o.vel_var = P_.diagonal().segment<3>(kVel);
  o.att_var = P_.diagonal().segment<3>(kAtt);
  auto recent = [now](std::uint64_t t, std::uint64_t limit) { return t != 0 && now >= t && now - t <= limit; };
  status_.horizon_time_us = horizon_us_;
  status_.vision_lost = !status_.aligned || !recent(status_.last_fused_sample_us, params_.ev_lost_us);
  o.attitude_valid = initialized_;
  o.pos_valid = status_.aligned && recent(last_pos_fused_us_, params_.noaid_us);
  o.vel_valid = o.pos_valid || (status_.aligned && recent(last_vel_fused_us_, params_.noaid_us));
  o.dead_reckoning = status_.vision_lost;

  const bool ok = finite(o.state) && finite(o.angular_velocity) && finite(o.acceleration) && finite(x_) &&
                  P_.allFinite();
  if (!ok) {
    // Never publish a non-finite value: keep the last output, flag it invalid and start over.
    ++status_.numerical_resets;
    restart();
    out_.attitude_valid = out_.pos_valid = out_.vel_valid = false;
    out_.dead_reckoning = true;
    return;
  }
  out_ = o;
}

}  // namespace omnindt::estimator
