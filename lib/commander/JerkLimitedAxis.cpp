#include "commander/JerkLimitedAxis.hpp"

#include <algorithm>
#include <cmath>

namespace commander {

namespace {

// Bisection steps on the velocity target of stepPosition: 4 m/s of range / 2^32 is far below
// anything the controller could follow.
constexpr int kBisections = 32;

// Constant jerk j for t seconds from s.
MotionState integrate(MotionState s, double j, double t) {
  s.x += t * (s.v + t * (0.5 * s.a + t * j / 6.0));
  s.v += t * (s.a + 0.5 * j * t);
  s.a += j * t;
  s.j = j;
  return s;
}

bool positiveFinite(double v) { return std::isfinite(v) && v > 0.0; }

}  // namespace

omnindt::Status validate(const AxisLimits &l) {
  using omnindt::Status;  // commander::Status is the vehicle's status
  if (!positiveFinite(l.jerk)) return Status::failure("jerk limit must be finite and > 0");
  if (!positiveFinite(l.accel_pos) || !positiveFinite(l.accel_neg)) {
    return Status::failure("acceleration limits must be finite and > 0");
  }
  if (!positiveFinite(l.vel_pos) || !positiveFinite(l.vel_neg)) {
    return Status::failure("velocity limits must be finite and > 0");
  }
  return Status::success();
}

VelocityProfile planVelocity(const MotionState &s, double v_target, const AxisLimits &l) {
  VelocityProfile p;
  p.start = s;
  p.target = std::clamp(v_target, -l.vel_neg, l.vel_pos);
  const double J = l.jerk;
  const double a0 = s.a;
  const double dv = p.target - s.v;
  // Velocity reached if the acceleration is brought to zero at once: the first phase's jerk
  // points from there towards the target (on a tie, it only removes the acceleration).
  const double v_settled = s.v + a0 * std::fabs(a0) / (2.0 * J);
  const double gap = p.target - v_settled;
  const double d = gap > 0.0 ? 1.0 : gap < 0.0 ? -1.0 : (a0 > 0.0 ? 1.0 : a0 < 0.0 ? -1.0 : 0.0);
  if (d == 0.0) return p;  // at the target velocity with no acceleration
  const double j = d * J;
  // Without an acceleration limit the peak a1 satisfies dv = (2 a1^2 - a0^2) / (2 j).
  double a1 = d * std::sqrt(std::max(0.0, d * J * dv + 0.5 * a0 * a0));
  const double a_max = d > 0.0 ? l.accel_pos : l.accel_neg;
  p.j1 = j;
  p.j3 = -j;
  if (std::fabs(a1) <= a_max) {
    p.t1 = std::max(0.0, (a1 - a0) / j);
    p.t3 = std::max(0.0, a1 / j);
    return p;
  }
  a1 = d * a_max;
  if ((a1 - a0) / j < 0.0) a1 = a0;  // already beyond the limit: only decrease
  p.t1 = (a1 - a0) / j;
  p.t3 = a1 / j;
  const double dv_ramps = (a1 * a1 - a0 * a0) / (2.0 * j) + a1 * a1 / (2.0 * j);
  p.t2 = std::max(0.0, (dv - dv_ramps) / a1);
  return p;
}

VelocityProfile planVelocityInTime(const MotionState &s, double v_target, const AxisLimits &l, double total) {
  const VelocityProfile fastest = planVelocity(s, v_target, l);
  if (!fastest.moves() || !(total > fastest.duration()) || !std::isfinite(total)) return fastest;
  // A lower plateau a1 than the fastest profile's, with j its first jerk (direction d). Two
  // shapes: a1 beyond a0 (jerk j, then -j), where
  //   dv = a1 T - a1^2/j + a0 a1/j - a0^2/(2 j)   (quadratic in a1: gentler root first);
  // or a1 between 0 and a0 (jerk -j down to the plateau, then -j again to zero), where
  //   dv = a1 (T - a0/j) + a0^2/(2 j)             (linear in a1).
  const double j = fastest.j1, a0 = s.a, dv = fastest.target - s.v, T = total;
  const double a_max = std::max(j > 0.0 ? l.accel_pos : l.accel_neg, std::fabs(a0));
  VelocityProfile p = fastest;
  const auto fits = [&](double a1, double j1) {
    constexpr double kTol = 1e-9;
    const double t1 = (a1 - a0) / j1, t3 = a1 / j, t2 = T - t1 - t3;
    if (!(t1 >= -kTol && t3 >= -kTol && t2 >= -kTol && std::fabs(a1) <= a_max)) return false;
    p.j1 = j1;
    p.t1 = std::max(0.0, t1);
    p.t2 = std::max(0.0, t2);
    p.t3 = std::max(0.0, t3);
    return true;
  };
  const double b = j * T + a0;
  const double disc = b * b - 2.0 * a0 * a0 - 4.0 * j * dv;
  if (disc >= 0.0) {
    const double r = std::sqrt(disc);
    double roots[2] = {0.5 * (b - r), 0.5 * (b + r)};
    if (std::fabs(roots[1]) < std::fabs(roots[0])) std::swap(roots[0], roots[1]);
    for (const double a1 : roots) {
      if (fits(a1, j)) return p;
    }
  }
  const double den = T - a0 / j;
  if (den > 0.0 && fits((dv - a0 * a0 / (2.0 * j)) / den, -j)) return p;
  return fastest;
}

MotionState evaluate(const VelocityProfile &p, double t) {
  MotionState s = p.start;
  double left = std::max(0.0, t);
  const double phase[3][2] = {{p.j1, p.t1}, {0.0, p.t2}, {p.j3, p.t3}};
  for (const auto &[jerk, duration] : phase) {
    if (left < duration) return integrate(s, jerk, left);
    s = integrate(s, jerk, duration);
    left -= duration;
  }
  if (p.moves()) {  // the profile is complete: exactly at the target velocity
    s.a = 0.0;
    s.v = p.target;
  }
  return integrate(s, 0.0, left);
}

double stoppingPosition(const MotionState &s, const AxisLimits &l) {
  const VelocityProfile brake = planVelocity(s, 0.0, l);
  return evaluate(brake, brake.duration()).x;
}

void JerkLimitedAxis::follow(const VelocityProfile &p, double dt) { state_ = evaluate(p, dt); }

void JerkLimitedAxis::stepVelocity(double v_target, double dt) { follow(planVelocity(state_, v_target, limits_), dt); }

void JerkLimitedAxis::stepPosition(double x_target, double dt) {
  if (state_.x == x_target && atRest()) {
    state_.j = 0.0;
    return;
  }
  // Where the axis would stop after this step with velocity target vt; non-decreasing in vt.
  const auto stop_after = [&](double vt) {
    return commander::stoppingPosition(evaluate(planVelocity(state_, vt, limits_), dt), limits_);
  };
  double lo = -limits_.vel_neg, hi = limits_.vel_pos, v_target;
  if (stop_after(hi) <= x_target) {
    v_target = hi;
  } else if (stop_after(lo) >= x_target) {
    v_target = lo;
  } else {
    for (int i = 0; i < kBisections; ++i) {
      const double mid = 0.5 * (lo + hi);
      (stop_after(mid) <= x_target ? lo : hi) = mid;
    }
    // Keep the stopping point on the side of the target it is on now: never pass it.
    v_target = stoppingPosition() <= x_target ? lo : hi;
  }
  stepVelocity(v_target, dt);
  // The braking curve ends on the target up to rounding: rest there exactly.
  if (std::fabs(state_.x - x_target) < 1e-6 && std::fabs(state_.v) < 1e-5 && std::fabs(state_.a) < 1e-4) {
    state_ = MotionState{x_target, 0.0, 0.0, 0.0};
  }
}

void stepVelocitySynchronised(JerkLimitedAxis &a, JerkLimitedAxis &b, double va, double vb, double dt) {
  VelocityProfile pa = planVelocity(a.state(), va, a.limits());
  VelocityProfile pb = planVelocity(b.state(), vb, b.limits());
  const double total = std::max(pa.duration(), pb.duration());
  if (pa.duration() < total) pa = planVelocityInTime(a.state(), va, a.limits(), total);
  if (pb.duration() < total) pb = planVelocityInTime(b.state(), vb, b.limits(), total);
  a.follow(pa, dt);
  b.follow(pb, dt);
}

}  // namespace commander
