#include "sortie/Sortie.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>

#include <Eigen/Geometry>

namespace omnindt::sortie {

namespace {

Eigen::Vector2d xy(const Eigen::Vector3d &v) { return {v.x(), v.y()}; }

constexpr double kArmHomeTimeout = 30.0;  // s after a record for the NDT cycle to be idle

template <class... A>
std::string fmt(const char *format, A... args) {
  char buf[160];
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wformat-nonliteral"
  std::snprintf(buf, sizeof(buf), format, args...);
#pragma GCC diagnostic pop
  return buf;
}

// The re-seat offsets along the surface: 0, +d, −d, +2d, ...
double reseatAlong(int attempt, double d) {
  if (attempt <= 0) return 0.0;
  const int k = (attempt + 1) / 2;
  return (attempt % 2 == 1 ? 1.0 : -1.0) * k * d;
}

}  // namespace

const char *toString(SortiePhase phase) {
  static const char *const names[] = {"idle", "takeoff", "transit", "settle", "measure", "return", "land", "done",
                                      "pilot_control"};
  const auto i = static_cast<size_t>(phase);
  return i < sizeof(names) / sizeof(names[0]) ? names[i] : "?";
}

Status validate(const SortieConfig &c) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!c.tip_home_body_m.allFinite()) return Status::failure("tip position not finite");
  if (!std::isfinite(c.probe_yaw_rad)) return Status::failure("probe yaw not finite");
  if (!positive(c.route.speed_m_s) || !positive(c.route.accel_m_s2) || !positive(c.route.yaw_rate_rad_s) || !positive(c.route.yaw_accel_rad_s2)) {
    return Status::failure("route speed and acceleration limits must be finite and > 0");
  }
  if (!positive(c.approach_speed_m_s) || !positive(c.settle_position_m) || !positive(c.settle_speed_m_s) || !positive(c.settle_timeout_s) ||
      !positive(c.request_retry_s) || !positive(c.start_timeout_s) || !positive(c.measure_estimate_s) || !positive(c.land_speed_m_s)) {
    return Status::failure("speeds, tolerances and timeouts must be finite and > 0");
  }
  if (!std::isfinite(c.entry_margin_m) || c.entry_margin_m < 0 || !std::isfinite(c.settle_time_s) || c.settle_time_s < 0 ||
      !std::isfinite(c.rate_after_s) || c.rate_after_s < 0 || !std::isfinite(c.wind_sustain_s) || c.wind_sustain_s < 0 ||
      !std::isfinite(c.lull_wind_m_s) || c.lull_wind_m_s < 0 || !std::isfinite(c.lull_wait_s) || c.lull_wait_s < 0) {
    return Status::failure("margins and times must be finite and >= 0");
  }
  if (c.request_tries < 1) return Status::failure("request tries must be >= 1");
  if (c.defer_max < 0) return Status::failure("deferrals per point must be >= 0");
  return Status::success();
}

Waypoint standoffPose(const PlanPoint &p, const SortieConfig &config, double along) {
  const Eigen::Vector3d n = p.normal.normalized();
  const Eigen::Vector3d tangent(-n.y(), n.x(), 0.0);
  Waypoint w;
  w.yaw_rad = wrapPi(std::atan2(-n.y(), -n.x()) - config.probe_yaw_rad);
  const Eigen::Vector3d tip = p.position + along * tangent + p.standoff_m * n;
  w.position = tip - Eigen::AngleAxisd(w.yaw_rad, Eigen::Vector3d::UnitZ()) * config.tip_home_body_m;
  return w;
}

Waypoint entryPose(const PlanPoint &p, const Surface &surface, const Waypoint &standoff, double clearance, double margin) {
  Waypoint w = standoff;
  const double d = surface.signedDistance(standoff.position);
  w.position += std::max(0.0, clearance + margin - d) * p.normal.normalized();
  return w;
}

Waypoint Sortie::hoverHome() const {
  Waypoint w;
  w.position = home_ - plan_.flight.takeoff_altitude_m * Eigen::Vector3d::UnitZ();
  w.yaw_rad = home_yaw_;
  return w;
}

Waypoint Sortie::here(const SortieInput &in) const {
  Waypoint w;
  w.position = in.position;
  w.yaw_rad = in.yaw_rad;
  return w;
}

Expected<std::vector<Waypoint>> Sortie::legBetween(const Waypoint &from, const std::optional<size_t> &from_point,
                                                   const Waypoint &to, const std::optional<size_t> &to_point,
                                                   bool to_home) const {
  using Leg = std::vector<Waypoint>;
  const double clearance = plan_.flight.clearance_m;
  Leg leg = {from};
  Waypoint a = from, b = to;
  if (from_point) {
    const PlanPoint &p = plan_.points[*from_point];
    a = entryPose(p, plan_.structure[p.surface_index], from, clearance, config_.entry_margin_m);
    a.speed_m_s = config_.approach_speed_m_s;
    leg.push_back(a);
  }
  if (to_point) {
    const PlanPoint &p = plan_.points[*to_point];
    b = entryPose(p, plan_.structure[p.surface_index], to, clearance, config_.entry_margin_m);
  }
  (void)to_home;
  const auto path = planner_->plan(xy(a.position), xy(b.position));
  if (!path) return Expected<Leg>::failure(path.error());
  const double total = pathLength(path.value());
  double s = 0;
  const double turn = wrapPi(b.yaw_rad - a.yaw_rad);
  for (size_t i = 1; i + 1 < path.value().size(); ++i) {
    s += (path.value()[i] - path.value()[i - 1]).norm();
    const double f = total > 0 ? s / total : 1.0;
    Waypoint w;
    w.position << path.value()[i].x(), path.value()[i].y(), a.position.z() + f * (b.position.z() - a.position.z());
    w.yaw_rad = wrapPi(a.yaw_rad + f * turn);
    leg.push_back(w);
  }
  b.speed_m_s = std::numeric_limits<double>::infinity();
  leg.push_back(b);
  if (to_point) {
    Waypoint last = to;
    last.speed_m_s = config_.approach_speed_m_s;
    leg.push_back(last);
  }
  return leg;
}

Status Sortie::start(const InspectionPlan &plan, const SortieConfig &config, const SortieInput &in, std::string start_utc) {
  if (active()) return Status::failure("a sortie is under way");
  if (const Status valid = validate(config); !valid) return Status::failure("sortie settings invalid: " + valid.error());
  if (plan.points.empty()) return Status::failure(plan.source + ": the plan has no point");
  if (!in.pose_valid || !in.position.allFinite() || !std::isfinite(in.yaw_rad)) return Status::failure("no valid position estimate");
  if (!in.landed) return Status::failure("the vehicle is not on the ground (a sortie starts landed)");
  if (std::isfinite(in.battery) && in.battery <= plan.limits.battery_reserve) {
    return Status::failure(fmt("battery %.0f %% is at or below the reserve %.0f %%", 100 * in.battery,
                               100 * plan.limits.battery_reserve));
  }
  if (std::isfinite(in.wind_m_s) && in.wind_m_s > plan.limits.max_wind_m_s) {
    return Status::failure(fmt("wind %.1f m/s is above the plan's limit %.1f m/s", in.wind_m_s, plan.limits.max_wind_m_s));
  }
  plan_ = plan;
  config_ = config;
  config_.route.speed_m_s = plan.flight.cruise_speed_m_s;
  if (const Status valid = validate(config_); !valid) return Status::failure("sortie settings invalid: " + valid.error());
  planner_.emplace(plan_.structure, plan_.flight.clearance_m);
  home_ = in.position;
  home_yaw_ = in.yaw_rad;
  const size_t n = plan_.points.size();
  standoffs_.clear();
  entries_.clear();
  auto where = [&](size_t i) { return plan_.source + ":" + std::to_string(plan_.points[i].line) + ": point " + plan_.points[i].id; };
  for (size_t i = 0; i < n; ++i) {
    const PlanPoint &p = plan_.points[i];
    standoffs_.push_back(standoffPose(p, config_));
    entries_.push_back(entryPose(p, plan_.structure[p.surface_index], standoffs_.back(), plan_.flight.clearance_m, config_.entry_margin_m));
    if (planner_->blocked(xy(entries_.back().position))) {
      return Status::failure(where(i) + ": its entry pose is within the clearance of another surface");
    }
    for (size_t k = 0; k < plan_.structure.size(); ++k) {
      if (k != p.surface_index && plan_.structure[k].distance(standoffs_.back().position) < 0.5 * plan_.flight.clearance_m) {
        return Status::failure(where(i) + ": at its standoff pose the vehicle is within half the clearance of " +
                               plan_.structure[k].id);
      }
    }
    if (standoffs_.back().position.z() > home_.z() - 0.3) {
      return Status::failure(where(i) + ": its standoff pose is less than 0.3 m above the ground");
    }
  }
  // The order: listed, or the nearest unvisited entry next (by path length).
  order_.clear();
  std::vector<bool> used(n, false);
  Waypoint from = hoverHome();
  for (size_t k = 0; k < n; ++k) {
    size_t best = k;
    if (plan_.flight.nearest_next) {
      double best_length = std::numeric_limits<double>::infinity();
      for (size_t i = 0; i < n; ++i) {
        if (used[i]) continue;
        const auto path = planner_->plan(xy(from.position), xy(entries_[i].position));
        if (path && pathLength(path.value()) < best_length) {
          best_length = pathLength(path.value());
          best = i;
        }
      }
    }
    used[best] = true;
    order_.push_back(best);
    from = entries_[best];
  }
  // Every leg flies, and what it takes to get home from each point.
  return_s_.assign(n, 0.0);
  const double land_s = plan_.flight.takeoff_altitude_m / config_.land_speed_m_s + 3.0;
  std::optional<size_t> previous;
  for (size_t k = 0; k <= n; ++k) {
    const std::optional<size_t> next = k < n ? std::optional<size_t>(order_[k]) : std::nullopt;
    const auto leg = legBetween(previous ? standoffs_[*previous] : hoverHome(), previous,
                                next ? standoffs_[*next] : hoverHome(), next, !next);
    if (!leg) {
      return Status::failure((next ? where(*next) : std::string("home")) + ": no path from " +
                             (previous ? plan_.points[*previous].id : std::string("home")) + ": " + leg.error());
    }
    if (next) {
      const auto back = legBetween(standoffs_[*next], next, hoverHome(), std::nullopt, true);
      if (!back) return Status::failure(where(*next) + ": no path home: " + back.error());
      return_s_[*next] = Route(back.value(), config_.route).duration() + land_s;
    }
    previous = next;
  }
  return_home_s_ = land_s;

  log_ = SortieLog{};
  log_.plan = plan_.source;
  log_.start_utc = std::move(start_utc);
  log_.start_us = in.now_us;
  log_.battery_start = in.battery;
  for (const PlanPoint &p : plan_.points) {
    PointLog pl;
    pl.id = p.id;
    log_.points.push_back(pl);
  }
  cursor_ = 0;
  tries_ = 0;
  deferrals_ = 0;
  tries_by_point_.assign(n, 0);
  deferred_.assign(n, 0);
  failed_in_wind_.assign(n, false);
  lull_wait_since_ = NAN;
  at_point_.reset();
  in_offboard_ = false;
  abort_requested_ = false;
  pending_return_.clear();
  cycle_result_.reset();
  measured_cycle_s_ = 0;
  measured_cycles_ = 0;
  battery_rate_ = NAN;
  battery_start_ = in.battery;
  wind_above_since_ = NAN;
  start_time_ = t(in);
  airborne_since_ = NAN;
  SortieOutput ignored;
  enter(SortiePhase::Takeoff, ignored);
  setSub(Sub::Arming, in);
  return Status::success();
}

void Sortie::abort() {
  if (active()) abort_requested_ = true;
}

void Sortie::enter(SortiePhase phase, SortieOutput &out, const std::string &why) {
  phase_ = phase;
  out.status_changed = true;
  if (phase == SortiePhase::Idle || phase == SortiePhase::Done || phase == SortiePhase::PilotControl) return;
  std::string text = "sortie: ";
  if (phase == SortiePhase::Transit || phase == SortiePhase::Settle || phase == SortiePhase::Measure) {
    // Its place in the order (a deferred point keeps the one it had).
    const size_t place = static_cast<size_t>(std::find(order_.begin(), order_.end(), pointIndex()) - order_.begin());
    text += "point " + std::to_string(place + 1) + "/" + std::to_string(pointCount()) + " " + plan_.points[pointIndex()].id + ": ";
  }
  text += toString(phase);
  if (!why.empty()) text += " (" + why + ")";
  out.log.push_back({false, text});
}

void Sortie::info(SortieOutput &out, std::string text, bool warning) { out.log.push_back({warning, "sortie: " + std::move(text)}); }

void Sortie::setSub(Sub sub, const SortieInput &in) {
  sub_ = sub;
  sub_start_ = t(in);
  request_time_ = -1e9;
  request_count_ = 0;
}

bool Sortie::request(const SortieInput &in, SortieOutput &out, VehicleRequest::Kind kind, double altitude) {
  if (t(in) - request_time_ < config_.request_retry_s) return true;
  if (request_count_ >= config_.request_tries) return false;
  out.vehicle.push_back({kind, altitude});
  request_time_ = t(in);
  ++request_count_;
  return true;
}

std::optional<std::string> Sortie::earlyReturnReason(const SortieInput &in, double extra_s, double return_s) const {
  if (abort_requested_) return std::string("aborted");
  if (std::isfinite(wind_above_since_) && t(in) - wind_above_since_ >= config_.wind_sustain_s) return std::string("wind");
  if (std::isfinite(in.battery)) {
    if (in.battery_warning >= 1) return std::string("low_battery");
    const double need = std::isfinite(battery_rate_) ? battery_rate_ * (extra_s + return_s) : 0.0;
    if (in.battery - need < plan_.limits.battery_reserve) return std::string("low_battery");
  }
  if (t(in) - start_time_ + extra_s + return_s > plan_.limits.time_budget_s) return std::string("time_budget");
  return std::nullopt;
}

double Sortie::cycleEstimate() const {
  return measured_cycles_ > 0 ? std::max(measured_cycle_s_ / measured_cycles_, 1.0) : config_.measure_estimate_s;
}

void Sortie::goToPoint(const SortieInput &in, SortieOutput &out) {
  if (cursor_ >= order_.size()) {
    startReturn(in, out, "complete");
    return;
  }
  const size_t i = order_[cursor_];
  // A deferred point comes back at its next re-seat offset.
  const Waypoint target = tries_by_point_[i] > 0
                              ? standoffPose(plan_.points[i], config_, reseatAlong(tries_by_point_[i], plan_.flight.reseat_offset_m))
                              : standoffs_[i];
  const auto leg = legBetween(at_point_ ? hold_ : here(in), at_point_, target, i, false);
  if (!leg) {  // planned at start from the same poses: only a re-seat offset could change it
    PointLog &pl = log_.points[i];
    pl.status = "skipped";
    pl.reason = "no path: " + leg.error();
    info(out, plan_.points[i].id + ": skipped, " + pl.reason, true);
    ++cursor_;
    goToPoint(in, out);
    return;
  }
  const Route route(leg.value(), config_.route);
  if (const auto why = earlyReturnReason(in, route.duration() + cycleEstimate(), return_s_[i])) {
    startReturn(in, out, *why);
    return;
  }
  route_ = route;
  route_start_ = t(in);
  point_leave_ = t(in);
  tries_ = tries_by_point_[i];
  cycle_first_start_ = NAN;
  measure_before_s_ = log_.points[i].measure_s;
  lull_wait_since_ = NAN;
  at_ = target;
  enter(SortiePhase::Transit, out, fmt("%.1f m, %.0f s", route_.length(), route_.duration()) +
                                       (deferred_[i] > 0 ? std::string(", deferred retry") : std::string()));
}

void Sortie::startReturn(const SortieInput &in, SortieOutput &out, const std::string &reason) {
  log_.end_reason = reason;
  for (size_t k = cursor_; k < order_.size(); ++k) {
    PointLog &pl = log_.points[order_[k]];
    if (pl.status == "not_reached") pl.reason = reason;
  }
  Waypoint start = phase_ == SortiePhase::Transit ? here(in) : hold_;
  if (phase_ == SortiePhase::Transit) {
    // Mid-leg: from the setpoint where it is now (no jump back to the last point).
    const RouteSetpoint sp = route_.at(t(in) - route_start_);
    start.position = sp.position;
    start.yaw_rad = sp.yaw_rad;
  }
  const std::optional<size_t> at_point = phase_ == SortiePhase::Transit ? std::nullopt : at_point_;
  auto leg = legBetween(start, at_point, hoverHome(), std::nullopt, true);
  if (!leg) {
    info(out, "no path home keeping the clearance (" + leg.error() + "): straight back", true);
    leg = std::vector<Waypoint>{start, hoverHome()};
  }
  route_ = Route(leg.value(), config_.route);
  route_start_ = t(in);
  enter(SortiePhase::Return, out, reason);
}

void Sortie::finish(const SortieInput &in, SortieOutput &out, const std::string &reason) {
  if (log_.end_reason.empty() || phase_ != SortiePhase::Land) log_.end_reason = reason;
  for (PointLog &pl : log_.points) {
    if (pl.status == "not_reached" && pl.reason.empty()) pl.reason = log_.end_reason;
  }
  log_.end_us = in.now_us;
  log_.total_s = t(in) - start_time_;
  log_.battery_end = in.battery;
  in_offboard_ = false;
  const bool pilot = reason == "pilot_takeover" || reason == "failsafe" || reason == "pilot_abort" || reason == "disarmed";
  info(out, "ended: " + log_.end_reason + fmt(", %.0f s", log_.total_s), pilot);
  enter(pilot ? SortiePhase::PilotControl : SortiePhase::Done, out);
  out.finished = true;
}

void Sortie::cycleFailed(const SortieInput &in, SortieOutput &out, const std::string &reason) {
  const size_t i = pointIndex();
  PointLog &pl = log_.points[i];
  pl.reason = pending_return_.empty() ? reason : pending_return_;
  pl.measure_s = measure_before_s_ + t(in) - cycle_first_start_;
  failed_in_wind_[i] = windy(in);
  if (reason == "pilot_abort") {  // the pilot's NDT switch: the pilot wins
    pl.status = "skipped";
    ++cursor_;
    out.vehicle.push_back({VehicleRequest::Kind::Hold, NAN});
    finish(in, out, "pilot_abort");
    return;
  }
  if (reason == "low_battery" || !pending_return_.empty()) {
    pl.status = "skipped";
    ++cursor_;
    startReturn(in, out, pending_return_.empty() ? reason : pending_return_);
    return;
  }
  // Failed in wind with tries left and other points to do: come back after them (the gust may
  // have passed) rather than try again into it now.
  if (tries_ < plan_.flight.max_tries && failed_in_wind_[i] && deferred_[i] < config_.defer_max && cursor_ + 1 < order_.size()) {
    pl.status = "skipped";  // for now: what the report says if the sortie ends before the retry
    ++deferred_[i];
    ++deferrals_;
    order_.push_back(i);
    info(out, plan_.points[i].id + ": try " + std::to_string(tries_) + " failed (" + reason +
                  fmt(") in %.1f m/s of wind: deferred to after the other points", in.wind_m_s),
         true);
    ++cursor_;
    goToPoint(in, out);
    return;
  }
  if (tries_ < plan_.flight.max_tries) {
    lull_wait_since_ = NAN;
    const double along = reseatAlong(tries_, plan_.flight.reseat_offset_m);
    at_ = standoffPose(plan_.points[i], config_, along);
    Waypoint to = at_;
    to.speed_m_s = config_.approach_speed_m_s;
    route_ = Route({hold_, to}, config_.route);
    route_start_ = t(in);
    info(out, plan_.points[i].id + ": try " + std::to_string(tries_) + " failed (" + reason + "), re-seat " +
                  fmt("%+.0f mm along the surface", 1e3 * along),
         true);
    enter(SortiePhase::Transit, out, "re-seat");
    return;
  }
  pl.status = "skipped";
  info(out, plan_.points[i].id + ": skipped after " + std::to_string(tries_) + " tries (" + reason + ")", true);
  ++cursor_;
  goToPoint(in, out);
}

bool Sortie::waitForLull(const SortieInput &in, SortieOutput &out) {
  const size_t i = pointIndex();
  if (!failed_in_wind_[i] || config_.lull_wait_s <= 0.0) return false;
  const double now = t(in);
  if (!windy(in)) {
    if (std::isfinite(lull_wait_since_)) info(out, plan_.points[i].id + fmt(": lull (%.1f m/s) after %.0f s", in.wind_m_s, now - lull_wait_since_));
    failed_in_wind_[i] = false;
    return false;
  }
  if (std::isnan(lull_wait_since_)) {
    lull_wait_since_ = now;
    info(out, plan_.points[i].id + fmt(": failed in wind, %.1f m/s now: waiting up to %.0f s for a lull below %.1f m/s", in.wind_m_s,
                                       config_.lull_wait_s, config_.lull_wind_m_s));
  }
  // Waiting longer must leave the time and battery for the cycle and the way home.
  const bool out_of_time = earlyReturnReason(in, cycleEstimate(), return_s_[i]).has_value();
  if (now - lull_wait_since_ < config_.lull_wait_s && !out_of_time) return true;
  info(out, plan_.points[i].id + fmt(": no lull in %.0f s (%.1f m/s): trying anyway", now - lull_wait_since_, in.wind_m_s), true);
  failed_in_wind_[i] = false;
  return false;
}

SortieOutput Sortie::step(const SortieInput &in) {
  SortieOutput out;
  if (!active()) return out;
  const double now = t(in);
  // The battery's rate, once in the air long enough to mean something.
  if (!in.landed && std::isnan(airborne_since_)) airborne_since_ = now;
  if (std::isfinite(airborne_since_) && now - airborne_since_ >= config_.rate_after_s && std::isfinite(in.battery) &&
      std::isfinite(battery_start_)) {
    battery_rate_ = std::max(0.0, (battery_start_ - in.battery) / (now - start_time_));
  }
  // Sustained wind: how long the estimate has stayed above the limit (unknown breaks the run).
  if (!(std::isfinite(in.wind_m_s) && in.wind_m_s > plan_.limits.max_wind_m_s)) {
    wind_above_since_ = NAN;
  } else if (std::isnan(wind_above_since_)) {
    wind_above_since_ = now;
    info(out, fmt("wind %.1f m/s above the limit %.1f m/s: home if it lasts %.0f s", in.wind_m_s, plan_.limits.max_wind_m_s,
                  config_.wind_sustain_s),
         true);
  }
  // The pilot wins: in offboard, any mode the sortie did not ask for ends it.
  const bool landing = phase_ == SortiePhase::Land && in.nav == NavMode::Land;  // as asked
  if (in_offboard_ && in.nav != NavMode::Offboard && !landing) {
    if (in.ndt_active) out.ndt = NdtRequest{NdtRequest::Kind::Abort, static_cast<uint32_t>(pointIndex()), 0.0};
    const bool pilot = in.nav == NavMode::Position || in.nav == NavMode::Hold;
    info(out, pilot ? "the pilot took over" : "a failsafe took over", true);
    finish(in, out, pilot ? "pilot_takeover" : "failsafe");
    return out;
  }
  if (phase_ != SortiePhase::Takeoff && !in.armed) {
    if (phase_ == SortiePhase::Land && in.landed) {
      finish(in, out, log_.end_reason.empty() ? "complete" : log_.end_reason);
    } else {
      finish(in, out, "disarmed");
    }
    return out;
  }

  switch (phase_) {
    case SortiePhase::Takeoff: {
      if (abort_requested_ && in.landed) {
        finish(in, out, "aborted");
        break;
      }
      if (sub_ == Sub::Arming) {
        if (in.armed) {
          setSub(Sub::TakeoffRequested, in);
        } else if (!request(in, out, VehicleRequest::Kind::Arm)) {
          finish(in, out, "arming_refused");
        }
      }
      if (sub_ == Sub::TakeoffRequested) {
        if (in.nav == NavMode::Takeoff || !in.landed) {
          setSub(Sub::Climbing, in);
        } else if (!request(in, out, VehicleRequest::Kind::Takeoff, plan_.flight.takeoff_altitude_m)) {
          finish(in, out, "takeoff_refused");
        }
      }
      if (sub_ == Sub::Climbing) {
        if (in.nav == NavMode::Position || !in.armed) {
          finish(in, out, in.armed ? "pilot_takeover" : "disarmed");
          break;
        }
        if (in.nav == NavMode::Hold && !in.landed) {
          hold_ = hoverHome();
          hold_.position.head<2>() = in.position.head<2>();
          hold_.yaw_rad = in.yaw_rad;
          setSub(Sub::OffboardRequested, in);
        }
      }
      if (sub_ == Sub::OffboardRequested) {
        out.setpoint_valid = true;
        out.setpoint.position = hold_.position;
        out.setpoint.yaw_rad = hold_.yaw_rad;
        if (in.nav == NavMode::Offboard) {
          in_offboard_ = true;
          at_point_.reset();
          if (abort_requested_) {
            startReturn(in, out, "aborted");
          } else {
            goToPoint(in, out);
          }
        } else if (in.nav == NavMode::Position) {
          finish(in, out, "pilot_takeover");
        } else if (now - sub_start_ >= 0.3 && !request(in, out, VehicleRequest::Kind::Offboard)) {
          finish(in, out, "offboard_refused");
        }
      }
      break;
    }
    case SortiePhase::Transit: {
      const RouteSetpoint sp = route_.at(now - route_start_);
      out.setpoint_valid = true;
      out.setpoint = sp;
      if (const auto why = earlyReturnReason(in, 0.0, return_s_[pointIndex()])) {
        startReturn(in, out, *why);
        break;
      }
      if (sp.done) {
        hold_ = at_;
        at_point_ = pointIndex();
        settled_since_ = NAN;
        enter(SortiePhase::Settle, out);
      }
      break;
    }
    case SortiePhase::Settle: {
      out.setpoint_valid = true;
      out.setpoint.position = hold_.position;
      out.setpoint.yaw_rad = hold_.yaw_rad;
      if (const auto why = earlyReturnReason(in, 0.0, return_s_[pointIndex()])) {
        startReturn(in, out, *why);
        break;
      }
      const bool still = in.pose_valid && (in.position - hold_.position).norm() < config_.settle_position_m &&
                         in.velocity.norm() < config_.settle_speed_m_s;
      if (!still) {
        settled_since_ = NAN;
      } else if (std::isnan(settled_since_)) {
        settled_since_ = now;
      }
      const bool settled = std::isfinite(settled_since_) && now - settled_since_ >= config_.settle_time_s;
      if ((settled || now - routeEnd() >= config_.settle_timeout_s) && waitForLull(in, out)) break;
      if (settled || now - routeEnd() >= config_.settle_timeout_s) {
        if (!settled) info(out, plan_.points[pointIndex()].id + ": not settled, the cycle starts anyway", true);
        const size_t i = pointIndex();
        ++tries_;
        PointLog &pl = log_.points[i];
        pl.tries = tries_;
        tries_by_point_[i] = tries_;
        if (std::isnan(cycle_first_start_)) {
          cycle_first_start_ = now;
          pl.flight_s += now - point_leave_;  // a deferred point adds its second flight
        }
        cycle_start_ = now;
        out.ndt = NdtRequest{NdtRequest::Kind::Start, static_cast<uint32_t>(i), plan_.points[i].force_n};
        setSub(Sub::StartRequested, in);
        enter(SortiePhase::Measure, out, "try " + std::to_string(tries_) + "/" + std::to_string(plan_.flight.max_tries));
      }
      break;
    }
    case SortiePhase::Measure: {
      out.setpoint_valid = true;
      out.setpoint.position = hold_.position;
      out.setpoint.yaw_rad = hold_.yaw_rad;
      if (in.start_refused) {
        cycleFailed(in, out, "start refused: " + *in.start_refused);
        break;
      }
      if (sub_ == Sub::StartRequested && in.ndt_active) setSub(Sub::None, in);
      // The record comes out when the cycle's outcome is known; the arm then still retracts and
      // goes home: the vehicle stays where it is until the cycle is over (IDLE).
      if (in.cycle_ended) {
        cycle_result_ = in.cycle_ended;
        setSub(Sub::ArmHome, in);
      }
      if (cycle_result_) {
        if (in.ndt_active && now - sub_start_ < kArmHomeTimeout) break;
        if (in.ndt_active) info(out, "the NDT cycle is not idle " + fmt("%.0f s", kArmHomeTimeout) + " after its record; moving on", true);
        const SortieInput::CycleEnd result = *std::exchange(cycle_result_, std::nullopt);
        setSub(Sub::None, in);
        measured_cycle_s_ += now - cycle_start_;
        ++measured_cycles_;
        const size_t i = pointIndex();
        if (result.ok) {
          PointLog &pl = log_.points[i];
          pl.status = "measured";
          pl.reason.clear();
          pl.measure_s = measure_before_s_ + now - cycle_first_start_;
          info(out, plan_.points[i].id + fmt(": measured (flight %.1f s, measurement %.1f s)", pl.flight_s, pl.measure_s));
          ++cursor_;
          if (!pending_return_.empty()) {
            startReturn(in, out, pending_return_);
          } else {
            goToPoint(in, out);
          }
        } else {
          cycleFailed(in, out, result.reason);
        }
        break;
      }
      if (sub_ == Sub::StartRequested && !in.ndt_active && now - sub_start_ > config_.start_timeout_s) {
        cycleFailed(in, out, "start not taken");
        break;
      }
      if (pending_return_.empty() && sub_ != Sub::ArmHome) {
        if (const auto why = earlyReturnReason(in, 0.0, return_s_[pointIndex()])) {
          pending_return_ = *why;
          if (in.ndt_active) {
            out.ndt = NdtRequest{NdtRequest::Kind::Abort, static_cast<uint32_t>(pointIndex()), 0.0};
            info(out, "returning early (" + *why + "): the cycle under way is aborted", true);
          } else {
            PointLog &pl = log_.points[pointIndex()];
            if (pl.status == "not_reached" && tries_ > 0) pl.status = "skipped";
            ++cursor_;
            startReturn(in, out, *why);
          }
        }
      }
      break;
    }
    case SortiePhase::Return: {
      const RouteSetpoint sp = route_.at(now - route_start_);
      out.setpoint_valid = true;
      out.setpoint = sp;
      if (sp.done) {
        hold_ = hoverHome();
        setSub(Sub::LandRequested, in);
        enter(SortiePhase::Land, out);
      }
      break;
    }
    case SortiePhase::Land: {
      if (in.nav == NavMode::Land || in.landed) {
        in_offboard_ = false;  // landing is what the sortie asked for
      } else {
        out.setpoint_valid = true;
        out.setpoint.position = hold_.position;
        out.setpoint.yaw_rad = hold_.yaw_rad;
        if (!request(in, out, VehicleRequest::Kind::Land)) {
          info(out, "land refused: hovering above home, the vehicle is the pilot's", true);
          finish(in, out, "land_refused");
          break;
        }
      }
      if (in.landed && now - sub_start_ > 1.0) finish(in, out, log_.end_reason.empty() ? "complete" : log_.end_reason);
      break;
    }
    case SortiePhase::Idle:
    case SortiePhase::Done:
    case SortiePhase::PilotControl:
      break;
  }
  return out;
}

}  // namespace omnindt::sortie
