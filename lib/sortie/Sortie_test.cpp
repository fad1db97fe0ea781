// The sortie's logic against a fake world (a vehicle that follows the offboard setpoint, a
// commander that honours the requests, an NDT cycle that takes 30 s and fails where told to, a
// battery that drains at a constant rate): the bundled plan flown point by point, the clearance
// kept, retries with re-seat offsets then a skip with the reason, the early return on the
// battery reserve, the pilot's takeover, and the plans refused before take-off.
#include <gtest/gtest.h>

#include <functional>
#include <map>
#include <set>

#include <Eigen/Geometry>

#include "sortie/Sortie.hpp"

using namespace omnindt::sortie;
using Eigen::Vector3d;
using omnindt::Status;

namespace {

const std::string kExample = std::string(OMNINDT_ROMFS) + "/sortie/two_walls.plan.yaml";

InspectionPlan examplePlan() {
  auto p = loadPlan(kExample);
  EXPECT_TRUE(p) << p.error();
  return p.value();
}

SortieConfig config() {
  SortieConfig c;
  c.tip_home_body_m = Vector3d(0.62, 0.0, 0.05);
  return c;
}

// Steps the sortie at 50 Hz in a fake world.
struct FakeWorld {
  Sortie sortie;
  SortieInput in;
  double t{0};
  double cycle_s{30.0};
  double drain_per_s{0.0};  // battery fraction per second while armed
  std::function<bool(size_t point, int attempt)> cycleOk = [](size_t, int) { return true; };
  std::function<void(FakeWorld &)> each;  // after every step
  std::map<size_t, int> attempts;
  SortieConfig cfg{config()};
  std::vector<Vector3d> start_positions;  // where each cycle started
  std::vector<double> start_times;        // when
  std::vector<size_t> start_points;       // on which point
  std::vector<RouteSetpoint> setpoints;
  std::vector<SortiePhase> phases;
  bool aborted{false};
  std::optional<double> cycle_end, idle_at;  // the record, then the arm home (3 s later)
  double moved_while_active{0};  // largest setpoint move while an NDT cycle ran [m]
  std::optional<Vector3d> active_at;
  size_t cycle_point{0};
  double offboard_setpoint_at{-1};
  bool finished{false};

  FakeWorld() {
    in.pose_valid = true;
    in.landed = true;
    in.battery = 1.0;
    in.nav = NavMode::Position;
  }
  Status start(const InspectionPlan &plan) { return sortie.start(plan, cfg, in, "2026-12-16T10:00:00Z"); }

  void run(double seconds) {
    const double end = t + seconds;
    while (t < end && !finished) {
      in.now_us = static_cast<uint64_t>(t * 1e6);
      SortieOutput out = sortie.step(in);
      in.cycle_ended.reset();
      in.start_refused.reset();
      if (out.status_changed) phases.push_back(sortie.phase());
      if (out.finished) finished = true;
      for (const VehicleRequest &r : out.vehicle) apply(r);
      if (out.ndt) {
        if (out.ndt->kind == NdtRequest::Kind::Start && !in.ndt_active) {
          in.ndt_active = true;
          cycle_point = out.ndt->point;
          cycle_end = t + cycle_s;
          start_positions.push_back(in.position);
          start_times.push_back(t);
          start_points.push_back(cycle_point);
        } else if (out.ndt->kind == NdtRequest::Kind::Abort && in.ndt_active) {
          aborted = true;
          cycle_end = t + 2.0;  // the retract
        }
      }
      if (out.setpoint_valid) {
        if (in.ndt_active && active_at) moved_while_active = std::max(moved_while_active, (out.setpoint.position - *active_at).norm());
        active_at = in.ndt_active ? std::optional<Vector3d>(active_at.value_or(out.setpoint.position)) : std::nullopt;
        setpoints.push_back(out.setpoint);
        offboard_setpoint_at = t;
        if (in.nav == NavMode::Offboard) {  // a perfect position controller
          in.position = out.setpoint.position;
          in.velocity = out.setpoint.velocity;
          in.yaw_rad = out.setpoint.yaw_rad;
        }
      }
      if (in.nav == NavMode::Takeoff) {
        in.landed = false;
        in.position.z() -= 0.7 * 0.02;
        if (in.position.z() <= -1.5) in.nav = NavMode::Hold;
      }
      if (in.nav == NavMode::Land) {
        in.position.z() = std::min(0.0, in.position.z() + 0.5 * 0.02);
        if (in.position.z() >= 0.0) in.landed = true;
      }
      if (idle_at && t >= *idle_at) {
        in.ndt_active = false;
        idle_at.reset();
      }
      if (in.ndt_active && cycle_end && t >= *cycle_end) {
        idle_at = t + 3.0;
        const int attempt = attempts[cycle_point]++;
        SortieInput::CycleEnd e;
        e.ok = !aborted && cycleOk(cycle_point, attempt);
        e.reason = aborted ? "command_abort" : (e.ok ? "" : "no_reading");
        in.cycle_ended = e;
        aborted = false;
        cycle_end.reset();
      }
      if (in.armed && std::isfinite(in.battery)) in.battery -= drain_per_s * 0.02;
      if (each) each(*this);
      t += 0.02;
    }
  }
  void apply(const VehicleRequest &r) {
    switch (r.kind) {
      case VehicleRequest::Kind::Arm: in.armed = true; break;
      case VehicleRequest::Kind::Takeoff: if (in.armed) in.nav = NavMode::Takeoff; break;
      case VehicleRequest::Kind::Offboard: if (t - offboard_setpoint_at < 0.5) in.nav = NavMode::Offboard; break;
      case VehicleRequest::Kind::Hold: in.nav = NavMode::Hold; break;
      case VehicleRequest::Kind::Land: in.nav = NavMode::Land; break;
    }
  }
};

}  // namespace

TEST(SortieRoute, ConsistentWithinTheLimitsAndEndsAtTheLastWaypoint) {
  RouteLimits limits;
  limits.speed_m_s = 1.0;
  limits.accel_m_s2 = 0.5;
  const Route route({{Vector3d(0, 0, -1.5), 0.0}, {Vector3d(3, 0, -1.5), 0.0}, {Vector3d(3, 0.2, -2.0), M_PI / 2}},
                    limits);
  EXPECT_NEAR(route.length(), 3.0 + std::hypot(0.2, 0.5), 1e-12);
  const double dt = 1e-3;
  double max_speed = 0, max_accel = 0, max_yaw_rate = 0;
  for (double t = dt; t < route.duration() - dt; t += 0.01) {
    const RouteSetpoint a = route.at(t - dt), b = route.at(t + dt), s = route.at(t);
    EXPECT_LT(((b.position - a.position) / (2 * dt) - s.velocity).norm(), 1e-3) << t;  // v is dp/dt
    EXPECT_NEAR(wrapPi(b.yaw_rad - a.yaw_rad) / (2 * dt), s.yawspeed_rad_s, 1e-3) << t;
    max_speed = std::max(max_speed, s.velocity.norm());
    max_accel = std::max(max_accel, s.acceleration.norm());
    max_yaw_rate = std::max(max_yaw_rate, std::abs(s.yawspeed_rad_s));
  }
  EXPECT_LE(max_speed, 1.0 + 1e-9);
  EXPECT_GT(max_speed, 0.95);  // the 3 m leg reaches the cruise speed
  EXPECT_LE(max_accel, 0.5 + 1e-9);
  EXPECT_LE(max_yaw_rate, 0.5 + 1e-9);
  const RouteSetpoint end = route.at(route.duration() + 1.0);
  EXPECT_TRUE(end.done);
  EXPECT_TRUE(end.position.isApprox(Vector3d(3, 0.2, -2.0)));
  EXPECT_TRUE(route.at(NAN).done);  // bad time: hold the end, never NaN
  // Stops at each vertex: the corner is passed at rest.
  const Route corner({{Vector3d(0, 0, 0), 0}, {Vector3d(1, 0, 0), 0}, {Vector3d(1, 1, 0), 0}}, limits);
  double at_corner = INFINITY;
  for (double t = 0; t < corner.duration(); t += 0.001) {
    const RouteSetpoint s = corner.at(t);
    if ((s.position - Vector3d(1, 0, 0)).norm() < 1e-3) at_corner = std::min(at_corner, s.velocity.norm());
  }
  EXPECT_LT(at_corner, 0.05);
}

TEST(SortieGeometry, StandoffPoseFacesTheNormalWithTheTipAtTheStandoff) {
  const InspectionPlan plan = examplePlan();
  const SortieConfig c = config();
  for (const PlanPoint &p : plan.points) {
    const Waypoint w = standoffPose(p, c);
    const Vector3d tip = w.position + Eigen::AngleAxisd(w.yaw_rad, Vector3d::UnitZ()) * c.tip_home_body_m;
    EXPECT_LT((tip - (p.position + p.standoff_m * p.normal)).norm(), 1e-9) << p.id;
    const Vector3d probe = Eigen::AngleAxisd(w.yaw_rad, Vector3d::UnitZ()) * Vector3d::UnitX();
    EXPECT_NEAR(probe.dot(-p.normal), 1.0, 1e-9) << p.id;
    const Waypoint e = entryPose(p, plan.structure[p.surface_index], w, plan.flight.clearance_m, c.entry_margin_m);
    EXPECT_NEAR(plan.structure[p.surface_index].signedDistance(e.position), plan.flight.clearance_m + c.entry_margin_m, 1e-9);
  }
}

TEST(SortieRun, FliesTheBundledPlanPointByPointKeepingTheClearanceAndLandsHome) {
  const InspectionPlan plan = examplePlan();
  FakeWorld w;
  ASSERT_TRUE(w.start(plan));
  w.run(2000);
  ASSERT_TRUE(w.finished);
  const SortieLog &log = w.sortie.log();
  EXPECT_EQ(log.end_reason, "complete");
  EXPECT_EQ(w.sortie.phase(), SortiePhase::Done);
  ASSERT_EQ(log.points.size(), 10u);
  for (const PointLog &p : log.points) {
    EXPECT_EQ(p.status, "measured") << p.id;
    EXPECT_EQ(p.tries, 1) << p.id;
    EXPECT_GT(p.flight_s, 1.0) << p.id;
    EXPECT_NEAR(p.measure_s, 33.0, 0.1) << p.id;  // the cycle until the arm is home
  }
  // Each cycle started at its point's standoff pose, in the listed order.
  ASSERT_EQ(w.start_positions.size(), 10u);
  for (size_t i = 0; i < 10; ++i) {
    EXPECT_LT((w.start_positions[i] - standoffPose(plan.points[i], config()).position).norm(), 1e-6) << i;
  }
  // The vehicle never came closer to a surface than its standoff, and kept the clearance from
  // every surface but the one it measures on.
  for (const RouteSetpoint &s : w.setpoints) {
    for (const Surface &f : plan.structure) EXPECT_GT(f.distance(s.position), 0.55) << s.position.transpose();
    EXPECT_TRUE(s.position.allFinite() && s.velocity.allFinite() && s.acceleration.allFinite() && std::isfinite(s.yaw_rad));
  }
  EXPECT_EQ(w.moved_while_active, 0.0);  // never a move while the probe may touch
  EXPECT_TRUE(w.in.landed);
  EXPECT_LT(w.in.position.head<2>().norm(), 1e-6);  // home
  EXPECT_GT(log.total_s, 10 * 30.0);
  EXPECT_LT(log.total_s, plan.limits.time_budget_s);
}

TEST(SortieRun, RetriesWithAReseatOffsetThenSkipsWithTheReason) {
  const InspectionPlan plan = examplePlan();
  FakeWorld w;
  w.cycleOk = [](size_t point, int attempt) { return point != 2 && !(point == 4 && attempt == 0); };
  ASSERT_TRUE(w.start(plan));
  w.run(2500);
  ASSERT_TRUE(w.finished);
  const SortieLog &log = w.sortie.log();
  EXPECT_EQ(log.end_reason, "complete");
  EXPECT_EQ(log.points[2].status, "skipped");
  EXPECT_EQ(log.points[2].reason, "no_reading");
  EXPECT_EQ(log.points[2].tries, plan.flight.max_tries);
  EXPECT_EQ(log.points[4].status, "measured");  // the second try
  EXPECT_EQ(log.points[4].tries, 2);
  // Point 2's three starts: the standoff pose, then +1 cm and −1 cm along the wall.
  ASSERT_EQ(w.start_positions.size(), 9u + 3u + 1u);
  const Vector3d s0 = w.start_positions[2], s1 = w.start_positions[3], s2 = w.start_positions[4];
  EXPECT_NEAR((s1 - s0).norm(), plan.flight.reseat_offset_m, 1e-6);
  EXPECT_NEAR((s2 - s0).norm(), plan.flight.reseat_offset_m, 1e-6);
  EXPECT_NEAR((s2 - s1).norm(), 2 * plan.flight.reseat_offset_m, 1e-6);
  EXPECT_NEAR((s1 - s0).dot(plan.points[2].normal), 0.0, 1e-9);  // along the surface
}

TEST(SortieRun, ReturnsEarlyWithTheBatteryReserveIntact) {
  const InspectionPlan plan = examplePlan();  // reserve 0.30
  FakeWorld w;
  w.drain_per_s = 1.0 / 450;  // flat in 7.5 min: the reserve would be crossed after ~5 min
  ASSERT_TRUE(w.start(plan));
  w.run(2000);
  ASSERT_TRUE(w.finished);
  const SortieLog &log = w.sortie.log();
  EXPECT_EQ(log.end_reason, "low_battery") << "battery " << log.battery_end << " rate " << w.sortie.batteryRate();
  EXPECT_TRUE(w.in.landed);
  EXPECT_LT(w.in.position.head<2>().norm(), 1e-6);
  EXPECT_GE(log.battery_end, plan.limits.battery_reserve);
  EXPECT_LT(log.battery_end, plan.limits.battery_reserve + 0.15);  // not absurdly early
  int measured = 0, not_reached = 0;
  for (const PointLog &p : log.points) {
    if (p.status == "measured") ++measured;
    if (p.status == "not_reached") {
      ++not_reached;
      EXPECT_EQ(p.reason, "low_battery") << p.id;
    }
  }
  EXPECT_GE(measured, 4);
  EXPECT_GE(not_reached, 1);
  EXPECT_EQ(measured + not_reached + 0, static_cast<int>(log.points.size()) -
                                           static_cast<int>(std::count_if(log.points.begin(), log.points.end(),
                                                                          [](const PointLog &p) { return p.status == "skipped"; })));
}

TEST(SortieRun, SustainedWindAboveTheLimitEndsItEarlyButOneGustDoesNot) {
  const InspectionPlan plan = examplePlan();  // max_wind 8 m/s
  FakeWorld w;
  double gustAt = NAN, windAt = NAN, homeAt = NAN;
  size_t doneAtWind = 0;
  w.each = [&](FakeWorld &f) {
    // A 9 m/s gust of 8 s (shorter than wind_sustain_s) in the first cycle, then from the third
    // point on a steady 9 m/s.
    if (std::isnan(gustAt) && f.in.ndt_active) gustAt = f.t;
    const bool gust = std::isfinite(gustAt) && f.t >= gustAt && f.t < gustAt + 8.0;
    if (std::isnan(windAt) && f.sortie.pointsDone() == 2) {
      windAt = f.t;
      doneAtWind = f.sortie.pointsDone();
    }
    f.in.wind_m_s = gust || std::isfinite(windAt) ? 9.0 : 3.0;
    if (std::isnan(homeAt) && f.sortie.phase() == SortiePhase::Return) homeAt = f.t;
  };
  ASSERT_TRUE(w.start(plan));
  w.run(2000);
  ASSERT_TRUE(w.finished);
  const SortieLog &log = w.sortie.log();
  EXPECT_EQ(log.end_reason, "wind");
  EXPECT_TRUE(w.in.landed);
  EXPECT_LT(w.in.position.head<2>().norm(), 1e-6);  // home
  EXPECT_EQ(log.points[0].status, "measured");       // the gust did not end it
  EXPECT_EQ(log.points[1].status, "measured");
  // Home once the wind lasted wind_sustain_s (the cycle under way aborted first, if any).
  ASSERT_TRUE(std::isfinite(homeAt));
  EXPECT_GE(homeAt - windAt, config().wind_sustain_s - 0.05);
  EXPECT_LT(homeAt - windAt, config().wind_sustain_s + 6.0);  // an abort retracts (2 s), the arm goes home (3 s)
  int notReached = 0;
  for (size_t i = doneAtWind + 1; i < log.points.size(); ++i) {
    EXPECT_EQ(log.points[i].status, "not_reached") << log.points[i].id;
    EXPECT_EQ(log.points[i].reason, "wind") << log.points[i].id;
    ++notReached;
  }
  EXPECT_GE(notReached, 6);
}

TEST(SortieRun, WindBelowTheLimitOrUnknownNeverEndsIt) {
  const InspectionPlan plan = examplePlan();
  FakeWorld w;
  w.each = [](FakeWorld &f) { f.in.wind_m_s = f.t < 100 ? 7.9 : std::nan(""); };
  ASSERT_TRUE(w.start(plan));
  w.run(2000);
  EXPECT_EQ(w.sortie.log().end_reason, "complete");
}

TEST(SortieRun, ThePilotTakesOverMidApproachAndWins) {
  const InspectionPlan plan = examplePlan();
  FakeWorld w;
  bool took_over = false;
  size_t setpoints_at_takeover = 0;
  w.each = [&](FakeWorld &f) {
    // On the way to the second point: the pilot flips the mode switch to position.
    if (!took_over && f.sortie.phase() == SortiePhase::Transit && f.sortie.pointsDone() == 1) {
      f.in.nav = NavMode::Position;
      took_over = true;
      setpoints_at_takeover = f.setpoints.size();
    }
  };
  ASSERT_TRUE(w.start(plan));
  w.run(1000);
  ASSERT_TRUE(took_over);
  ASSERT_TRUE(w.finished);
  EXPECT_EQ(w.sortie.phase(), SortiePhase::PilotControl);
  EXPECT_EQ(w.sortie.log().end_reason, "pilot_takeover");
  EXPECT_EQ(w.setpoints.size(), setpoints_at_takeover);  // not one setpoint after it
  EXPECT_EQ(w.in.nav, NavMode::Position);             // no request took the vehicle back
  EXPECT_EQ(w.sortie.log().points[0].status, "measured");
  EXPECT_EQ(w.sortie.log().points[1].status, "not_reached");
  EXPECT_EQ(w.sortie.log().points[1].reason, "pilot_takeover");
}

TEST(SortieRun, ThePilotTakingOverDuringACycleAbortsIt) {
  const InspectionPlan plan = examplePlan();
  FakeWorld w;
  bool abort_asked = false;
  w.each = [&](FakeWorld &f) {
    if (f.in.ndt_active && f.t > 60 && f.in.nav == NavMode::Offboard) f.in.nav = NavMode::Position;
    if (f.aborted) abort_asked = true;
  };
  ASSERT_TRUE(w.start(plan));
  w.run(1000);
  EXPECT_TRUE(abort_asked);
  EXPECT_EQ(w.sortie.log().end_reason, "pilot_takeover");
  EXPECT_EQ(w.moved_while_active, 0.0);
}

TEST(SortieStart, RefusedWhenFlyingOrWhenAPointCannotBeReached) {
  InspectionPlan plan = examplePlan();
  FakeWorld flying;
  flying.in.landed = false;
  EXPECT_FALSE(flying.start(plan));
  FakeWorld low;
  low.in.battery = 0.25;
  const Status s = low.start(plan);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().find("reserve"), std::string::npos) << s.error();
  FakeWorld windy;
  windy.in.wind_m_s = 8.5;  // the plan's max_wind is 8 m/s
  const Status ws = windy.start(plan);
  ASSERT_FALSE(ws);
  EXPECT_NE(ws.error().find("wind 8.5 m/s is above the plan's limit 8.0 m/s"), std::string::npos) << ws.error();
  EXPECT_FALSE(windy.sortie.active());
  // A pillar in front of S-03 and S-04 (the first in the plan is named).
  Surface pillar = plan.structure[0];
  pillar.id = "pillar";
  pillar.wall.center = Vector3d(3.2, 0.0, -2.0);
  pillar.wall.width_m = 0.4;
  plan.structure.push_back(pillar);
  FakeWorld corner;
  const Status c = corner.start(plan);
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().find("S-03"), std::string::npos) << c.error();
  EXPECT_NE(c.error().find(":" + std::to_string(plan.points[2].line) + ":"), std::string::npos) << c.error();
  EXPECT_FALSE(corner.sortie.active());
}

TEST(SortieStart, AnInvalidConfigIsRefusedWithWhatIsWrong) {
  EXPECT_TRUE(validate(config()).ok());
  SortieConfig bad_sustain = config();
  bad_sustain.wind_sustain_s = NAN;
  EXPECT_FALSE(validate(bad_sustain).ok());
  SortieConfig no_tries = config();
  no_tries.request_tries = 0;
  const Status refused = validate(no_tries);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error(), "request tries must be >= 1");
  SortieConfig bad_speed = config();
  bad_speed.approach_speed_m_s = NAN;
  EXPECT_FALSE(validate(bad_speed).ok());
  // start() refuses it too, and says why.
  FakeWorld world;
  const InspectionPlan plan = examplePlan();
  const Status started = world.sortie.start(plan, no_tries, world.in, "2026-12-16T12:00:00Z");
  ASSERT_FALSE(started.ok());
  EXPECT_NE(started.error().find("sortie settings invalid: request tries"), std::string::npos) << started.error();
  EXPECT_FALSE(world.sortie.active());
}

TEST(SortieRun, AShellAbortAbortsTheCycleThenGoesHomeAndLands) {
  const InspectionPlan plan = examplePlan();
  FakeWorld w;
  bool sent = false;
  w.each = [&](FakeWorld &f) {
    if (!sent && f.in.ndt_active && f.sortie.pointsDone() == 2) {
      f.sortie.abort();
      sent = true;
    }
  };
  ASSERT_TRUE(w.start(plan));
  w.run(1000);
  ASSERT_TRUE(sent);
  ASSERT_TRUE(w.finished);
  const SortieLog &log = w.sortie.log();
  EXPECT_EQ(log.end_reason, "aborted");
  EXPECT_EQ(w.sortie.phase(), SortiePhase::Done);
  EXPECT_TRUE(w.in.landed);
  EXPECT_LT(w.in.position.head<2>().norm(), 1e-6);
  EXPECT_EQ(w.moved_while_active, 0.0);
  EXPECT_EQ(log.points[1].status, "measured");
  EXPECT_EQ(log.points[2].status, "skipped");  // its cycle was aborted
  EXPECT_EQ(log.points[2].reason, "aborted");
  for (size_t i = 3; i < log.points.size(); ++i) {
    EXPECT_EQ(log.points[i].status, "not_reached");
    EXPECT_EQ(log.points[i].reason, "aborted");
  }
}

// Wind, as a crew handles it (SortieConfig::lull_wind_m_s, defer_max, lull_wait_s).
SortieConfig windAware(double lull_wait_s, int defer_max = 1) {
  SortieConfig c = config();
  c.lull_wind_m_s = 3.0;
  c.defer_max = defer_max;
  c.lull_wait_s = lull_wait_s;
  return c;
}

TEST(SortieWind, ATryFailedInWindIsDeferredToAfterTheOtherPointsAndRetriedAtItsNextReseatOffset) {
  const InspectionPlan plan = examplePlan();
  for (const bool aware : {true, false}) {
    FakeWorld w;
    if (aware) w.cfg = windAware(0.0);
    // A 5 m/s gust over the first 200 s (the first points); point 2's first try fails in it.
    w.each = [](FakeWorld &f) { f.in.wind_m_s = f.t < 200.0 ? 5.0 : 1.0; };
    w.cycleOk = [](size_t point, int attempt) { return !(point == 2 && attempt == 0); };
    ASSERT_TRUE(w.start(plan));
    w.run(2500);
    ASSERT_TRUE(w.finished);
    const SortieLog &log = w.sortie.log();
    EXPECT_EQ(log.end_reason, "complete");
    EXPECT_EQ(log.points[2].status, "measured");
    EXPECT_EQ(log.points[2].tries, 2);
    ASSERT_EQ(w.start_points.size(), 11u);
    if (!aware) {
      EXPECT_EQ(w.start_points[3], 2u);  // retried at once, into the gust
      EXPECT_LT(w.start_times[3], 200.0);
      continue;
    }
    // Deferred: the other points first, then point 2 once more, after the gust, at +1 cm.
    const std::vector<size_t> order = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 2};
    EXPECT_EQ(w.start_points, order);
    EXPECT_GT(w.start_times.back(), 200.0);
    const Vector3d offset = w.start_positions.back() - w.start_positions[2];
    EXPECT_NEAR(offset.norm(), plan.flight.reseat_offset_m, 1e-6);
    EXPECT_NEAR(offset.dot(plan.points[2].normal), 0.0, 1e-9);  // along the surface
    EXPECT_EQ(w.sortie.pointsDone(), 10u);                      // counted once
    EXPECT_EQ(w.moved_while_active, 0.0);
    // Its time: both flights to it and both measurements (33 s each, the cycle until the arm is home).
    EXPECT_NEAR(log.points[2].measure_s, 66.0, 0.2);
    EXPECT_GT(log.points[2].flight_s, log.points[3].flight_s);
  }
}

TEST(SortieWind, ADeferredPointTheSortieNeverCameBackToIsSkippedWithItsReason) {
  const InspectionPlan plan = examplePlan();
  FakeWorld w;
  w.cfg = windAware(0.0);
  w.each = [](FakeWorld &f) {
    f.in.wind_m_s = 5.0;
    if (f.sortie.pointsDone() == 5) f.sortie.abort();
  };
  w.cycleOk = [](size_t point, int) { return point != 1; };
  ASSERT_TRUE(w.start(plan));
  w.run(2500);
  ASSERT_TRUE(w.finished);
  const SortieLog &log = w.sortie.log();
  EXPECT_EQ(log.end_reason, "aborted");
  EXPECT_EQ(log.points[1].status, "skipped");
  EXPECT_EQ(log.points[1].reason, "no_reading");
  EXPECT_EQ(log.points[1].tries, 1);
}

TEST(SortieWind, BeforeRetryingAPointThatFailedInWindItWaitsForALullAtMostLullWait) {
  const InspectionPlan plan = examplePlan();
  // Point 4's first try fails in 5 m/s; the wind drops 20 s after that try ended, or never. As
  // configured by default (no deferral) the retry is in place, after the wait.
  for (const bool lull : {true, false}) {
    FakeWorld w;
    w.cfg = windAware(40.0, 0);
    double failed_at = NAN;
    w.each = [&](FakeWorld &f) {
      if (std::isnan(failed_at) && f.start_points.size() == 5 && !f.in.ndt_active) failed_at = f.t;
      f.in.wind_m_s = lull && std::isfinite(failed_at) && f.t >= failed_at + 20.0 ? 1.0 : 5.0;
    };
    w.cycleOk = [](size_t point, int attempt) { return !(point == 4 && attempt == 0); };
    ASSERT_TRUE(w.start(plan));
    w.run(2500);
    ASSERT_TRUE(w.finished);
    ASSERT_EQ(w.start_points.size(), 11u);
    EXPECT_EQ(w.start_points[5], 4u);  // in place
    EXPECT_EQ(w.sortie.log().points[4].status, "measured");
    const double gap = w.start_times[5] - failed_at;
    if (lull) {
      EXPECT_GE(gap, 20.0);  // not into the wind
      EXPECT_LT(gap, 21.0);  // at the lull
    } else {
      EXPECT_GE(gap, 40.0 + config().settle_time_s);  // settled, waited lull_wait_s, then tried anyway
      EXPECT_LT(gap, 47.0);
    }
    // The re-seat offset as without wind.
    EXPECT_NEAR((w.start_positions[5] - w.start_positions[4]).norm(), plan.flight.reseat_offset_m, 1e-6);
  }
  // Without the lull logic: straight back at it.
  FakeWorld w;
  double failed_at = NAN;
  w.each = [&](FakeWorld &f) {
    if (std::isnan(failed_at) && f.start_points.size() == 5 && !f.in.ndt_active) failed_at = f.t;
    f.in.wind_m_s = 5.0;
  };
  w.cycleOk = [](size_t point, int attempt) { return !(point == 4 && attempt == 0); };
  ASSERT_TRUE(w.start(plan));
  w.run(2500);
  ASSERT_EQ(w.start_points.size(), 11u);
  EXPECT_LT(w.start_times[5] - failed_at, 10.0);
}

TEST(SortieWind, WaitingForALullNeverCrossesTheTimeBudget) {
  InspectionPlan plan = examplePlan();
  FakeWorld probe;  // the sortie's length when nothing fails
  ASSERT_TRUE(probe.start(plan));
  probe.run(2500);
  const double nominal = probe.sortie.log().total_s;
  // A budget with room for the retry's cycle but not for a 300 s wait.
  plan.limits.time_budget_s = nominal + 80.0;
  FakeWorld w;
  w.cfg = windAware(300.0, 0);
  w.each = [](FakeWorld &f) { f.in.wind_m_s = 5.0; };
  w.cycleOk = [](size_t point, int attempt) { return !(point == 9 && attempt == 0); };
  ASSERT_TRUE(w.start(plan));
  w.run(2500);
  ASSERT_TRUE(w.finished);
  EXPECT_LE(w.sortie.log().total_s, plan.limits.time_budget_s);
  ASSERT_EQ(w.start_points.size(), 11u);  // it tried again, without waiting the whole 300 s
  EXPECT_EQ(w.sortie.log().points[9].status, "measured");
}

TEST(SortieStart, LullSettingsOutOfRangeAreRefused) {
  FakeWorld w;
  w.cfg = windAware(-1.0);
  EXPECT_FALSE(w.start(examplePlan()));
  w.cfg = windAware(10.0);
  w.cfg.defer_max = -1;
  EXPECT_FALSE(w.start(examplePlan()));
  w.cfg = windAware(10.0);
  w.cfg.lull_wind_m_s = NAN;
  EXPECT_FALSE(w.start(examplePlan()));
}
