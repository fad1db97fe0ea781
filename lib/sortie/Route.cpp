#include "sortie/Route.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace omnindt::sortie {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

double wrapPi(double a) {
  if (!std::isfinite(a)) return 0.0;
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a <= 0.0) a += 2.0 * M_PI;
  return a - M_PI;
}

Route::Route(std::vector<Waypoint> waypoints, const RouteLimits &l) : waypoints_(std::move(waypoints)) {
  const bool limits_ok = std::isfinite(l.speed_m_s) && l.speed_m_s > 0 && std::isfinite(l.accel_m_s2) && l.accel_m_s2 > 0 &&
                        std::isfinite(l.yaw_rate_rad_s) && l.yaw_rate_rad_s > 0 && std::isfinite(l.yaw_accel_rad_s2) && l.yaw_accel_rad_s2 > 0;
  if (!limits_ok && !waypoints_.empty()) waypoints_.resize(1);
  for (size_t i = 1; i < waypoints_.size(); ++i) {
    const double length = (waypoints_[i].position - waypoints_[i - 1].position).norm();
    const double turn = std::abs(wrapPi(waypoints_[i].yaw_rad - waypoints_[i - 1].yaw_rad));
    Leg leg;
    leg.start = duration_;
    if (length < 1e-9 && turn < 1e-9) {
      legs_.push_back(leg);
      continue;
    }
    // σ's limits: the tighter of translation and rotation.
    const double speed = std::min(l.speed_m_s, waypoints_[i].speed_m_s > 0 ? waypoints_[i].speed_m_s : l.speed_m_s);
    leg.vmax = std::min(length > 1e-9 ? speed / length : kInf, turn > 1e-9 ? l.yaw_rate_rad_s / turn : kInf);
    leg.amax = std::min(length > 1e-9 ? l.accel_m_s2 / length : kInf, turn > 1e-9 ? l.yaw_accel_rad_s2 / turn : kInf);
    if (leg.vmax * leg.vmax / leg.amax >= 1.0) {  // never reaches vmax: a triangle
      leg.accel_time_s = std::sqrt(1.0 / leg.amax);
      leg.vmax = leg.amax * leg.accel_time_s;
      leg.duration = 2.0 * leg.accel_time_s;
    } else {
      leg.accel_time_s = leg.vmax / leg.amax;
      leg.duration = 1.0 / leg.vmax + leg.accel_time_s;
    }
    duration_ += leg.duration;
    legs_.push_back(leg);
  }
}

double Route::length() const {
  double s = 0;
  for (size_t i = 1; i < waypoints_.size(); ++i) s += (waypoints_[i].position - waypoints_[i - 1].position).norm();
  return s;
}

RouteSetpoint Route::at(double t) const {
  RouteSetpoint sp;
  if (waypoints_.empty()) return sp;
  if (!(t < duration_) || legs_.empty()) {  // also NaN
    sp.position = waypoints_.back().position;
    sp.yaw_rad = wrapPi(waypoints_.back().yaw_rad);
    sp.done = true;
    return sp;
  }
  t = std::max(t, 0.0);
  size_t i = 0;
  while (i + 1 < legs_.size() && t >= legs_[i + 1].start) ++i;
  const Leg &leg = legs_[i];
  const double tau = std::clamp(t - leg.start, 0.0, leg.duration);
  double s = 1.0, v = 0.0, a = 0.0;
  if (leg.duration > 0) {
    const double ta = leg.accel_time_s, T = leg.duration;
    if (tau < ta) {
      a = leg.amax;
      v = leg.amax * tau;
      s = 0.5 * leg.amax * tau * tau;
    } else if (tau <= T - ta) {
      v = leg.vmax;
      s = 0.5 * leg.vmax * ta + leg.vmax * (tau - ta);
    } else {
      const double r = T - tau;
      a = -leg.amax;
      v = leg.amax * r;
      s = 1.0 - 0.5 * leg.amax * r * r;
    }
  }
  const Waypoint &p0 = waypoints_[i], &p1 = waypoints_[i + 1];
  const Eigen::Vector3d d = p1.position - p0.position;
  const double turn = wrapPi(p1.yaw_rad - p0.yaw_rad);
  sp.position = p0.position + s * d;
  sp.velocity = v * d;
  sp.acceleration = a * d;
  sp.yaw_rad = wrapPi(p0.yaw_rad + s * turn);
  sp.yawspeed_rad_s = v * turn;
  return sp;
}

}  // namespace omnindt::sortie
