// Issue 4 and issue 9 acceptance: the full stack (simulator, estimator, omni_control,
// tilt_allocator, commander, flight_mode_manager, scripted RC pilot) flies the reference
// scenario in lockstep; takeoff overshoot, stick-release overshoot and hold RMSE are measured on
// ground truth over the whole phases (recomputable from the flight's ULog the same way).
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "SitlHarness.hpp"
#include "TopicDigest.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/Publication.hpp"
#include "uorb/topics/commander_status.hpp"
#include "uorb/topics/manual_control_setpoint.hpp"
#include "uorb/topics/trajectory_setpoint.hpp"
#include "uorb/topics/vehicle_attitude_setpoint.hpp"
#include "uorb/topics/vehicle_odometry.hpp"
#include "uorb/topics/vehicle_status.hpp"

using namespace omnindt;

namespace {

constexpr const char *kStack =
    "simulator start; tilt_allocator start; estimator start; omni_control start; "
    "commander start; flight_mode_manager start; rc_sim start";
// What the image boots (ROMFS/init.d/rcS without the logger and load monitor): the airframe's
// parameters and the arm modules.
constexpr const char *kImageStack =
    "source ROMFS/init.d/airframes/4100_omnindt_octa; simulator start; arm_sim start; tilt_allocator start; "
    "estimator start; omni_control start; ft_sensor start; arm_controller start; battery_balancer start; "
    "commander start; flight_mode_manager start; rc_sim start";

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The reference flight's phases (s since boot), from vehicle_status and the sticks: each is the
// first time it happens after the previous one.
struct Phases {
  double takeoff{kNaN};   // takeoff mode entered
  double position{kNaN};  // position mode entered after the takeoff
  double release{kNaN};   // the pitch stick back inside the deadband in position mode
  double hold{kNaN};      // hold entered after position mode: the 10 s hold
  double land{kNaN};      // land mode entered (the land command)
  double takeoff_z{kNaN};
};

// Ground truth and the setpoint in effect, at every new ground-truth sample.
struct FlightSample {
  double t;
  Eigen::Vector3d truth, setpoint, setpoint_velocity;
};

struct MissionResult {
  // Acceptance figures (issue 9), ground truth over the whole named windows:
  double hold_rmse{std::numeric_limits<double>::infinity()};  // 3-D, against the setpoint, hold .. land
  double takeoff_overshoot{std::numeric_limits<double>::infinity()};  // above the target, takeoff .. position
  double release_overshoot{std::numeric_limits<double>::infinity()};  // beyond the rest point, release .. land
  double max_altitude{0};
  double final_north{0};
  bool landed_disarmed{false};
  Phases phases;
  uint64_t digest{0};
  test::TopicDigest topics;
};

bool before(double t, double end) { return std::isnan(end) || t < end; }

void computeFigures(const std::vector<FlightSample> &samples, MissionResult &r) {
  const Phases &ph = r.phases;
  // Takeoff: the highest altitude above the target before the pilot takes over.
  double highest = -std::numeric_limits<double>::infinity();
  // Stick release: the point where the position-mode setpoint came to rest (its last value
  // before the hold) and the direction flown (the setpoint velocity just before the release).
  Eigen::Vector2d rest = Eigen::Vector2d::Constant(kNaN), direction = Eigen::Vector2d::Zero();
  for (const FlightSample &s : samples) {
    if (s.t >= ph.takeoff && s.t < ph.position) highest = std::max(highest, -s.truth.z());
    if (s.t < ph.release && s.setpoint_velocity.head<2>().norm() > 0.1) direction = s.setpoint_velocity.head<2>().normalized();
    if (s.t < ph.hold) rest = s.setpoint.head<2>();
  }
  r.takeoff_overshoot = highest + ph.takeoff_z;
  double furthest = 0, sum_sq = 0;
  int n = 0;
  for (const FlightSample &s : samples) {
    if (s.t >= ph.release && before(s.t, ph.land)) furthest = std::max(furthest, (s.truth.head<2>() - rest).dot(direction));
    if (s.t >= ph.hold && before(s.t, ph.land) && s.setpoint.allFinite()) {
      sum_sq += (s.truth - s.setpoint).squaredNorm();
      ++n;
    }
  }
  if (direction.norm() > 0 && rest.allFinite()) r.release_overshoot = furthest;
  if (n > 0) r.hold_rmse = std::sqrt(sum_sq / n);
}

// Plays takeoff_fly_hold_land.scenario for 32 s and measures it on ground truth.
MissionResult fly_reference_mission(const std::string &extra_params, const char *stack = kStack) {
  test::SitlHarness sitl;
  sitl.run(extra_params);
  sitl.run(stack);
  sitl.run("rc_sim play ROMFS/scenarios/takeoff_fly_hold_land.scenario");
  uORB::Subscription truth{ORB_ID(vehicle_ground_truth_odometry)};
  uORB::Subscription setpoint{ORB_ID(trajectory_setpoint)};
  uORB::Subscription status{ORB_ID(vehicle_status)};
  uORB::Subscription commander_status{ORB_ID(commander_status)};
  uORB::Subscription manual{ORB_ID(manual_control_setpoint)};
  test::TopicDigest digest;
  MissionResult r;
  Phases &ph = r.phases;
  std::vector<FlightSample> samples;
  samples.reserve(32000);
  trajectory_setpoint_s sp{};
  for (int i = 0; i < 3; ++i) sp.position[i] = sp.velocity[i] = NAN;
  bool stick_out = false;
  for (int step = 0; step < 32000; ++step) {  // 32 s in 1 ms steps
    sitl.advance(0.001);
    digest.sample();
    const double t = sitl.now();
    vehicle_status_s st;
    if (status.update(&st)) {
      const uint8_t nav = st.nav_state;
      if (std::isnan(ph.takeoff) && nav == vehicle_status_s::NAVIGATION_STATE_AUTO_TAKEOFF) ph.takeoff = t;
      if (!std::isnan(ph.takeoff) && std::isnan(ph.position) && nav == vehicle_status_s::NAVIGATION_STATE_POSCTL) ph.position = t;
      if (!std::isnan(ph.position) && std::isnan(ph.hold) && nav == vehicle_status_s::NAVIGATION_STATE_AUTO_LOITER) ph.hold = t;
      if (!std::isnan(ph.hold) && std::isnan(ph.land) && nav == vehicle_status_s::NAVIGATION_STATE_AUTO_LAND) ph.land = t;
    }
    commander_status_s cs;
    if (commander_status.update(&cs) && !std::isnan(ph.takeoff) && std::isnan(ph.takeoff_z)) ph.takeoff_z = cs.takeoff_z;
    manual_control_setpoint_s m;
    if (manual.update(&m) && !std::isnan(ph.position) && std::isnan(ph.release)) {
      const bool out = std::fabs(m.pitch) > 0.1f;  // FMM_HOLD_DZ
      if (stick_out && !out) ph.release = t;
      stick_out = out;
    }
    setpoint.update(&sp);
    vehicle_odometry_s o;
    if (!truth.update(&o)) continue;
    const auto v = [](const float *f) { return Eigen::Vector3f(f[0], f[1], f[2]).cast<double>().eval(); };
    samples.push_back({t, v(o.position), v(sp.position), v(sp.velocity)});
    r.max_altitude = std::max(r.max_altitude, -static_cast<double>(o.position[2]));
    r.final_north = o.position[0];
  }
  vehicle_status_s st{};
  status.copy(&st);
  r.landed_disarmed = st.landed && st.arming_state == vehicle_status_s::ARMING_STATE_DISARMED;
  computeFigures(samples, r);
  r.digest = digest.value();
  r.topics = digest;
  return r;
}

void printFigures(const char *name, const MissionResult &r) {
  const Phases &p = r.phases;
  std::printf("%s: takeoff overshoot %.1f mm, stick-release overshoot %.1f mm, hold RMSE %.1f mm over the whole "
              "hold (%.2f s); phases takeoff %.2f, position %.2f, release %.2f, hold %.2f, land %.2f s\n",
              name, r.takeoff_overshoot * 1e3, r.release_overshoot * 1e3, r.hold_rmse * 1e3, p.land - p.hold, p.takeoff,
              p.position, p.release, p.hold, p.land);
}

// Issue 9 acceptance for the reference flight: smooth setpoints leave no overshoot to hold.
void expectReferenceFlightFigures(const MissionResult &r) {
  EXPECT_LE(r.takeoff_overshoot, 0.03);
  EXPECT_LE(r.release_overshoot, 0.05);
  EXPECT_LE(r.hold_rmse, 0.02);
  EXPECT_NEAR(r.phases.land - r.phases.hold, 10.0, 0.1);  // the whole hold was measured
  EXPECT_NEAR(r.max_altitude, 1.75, 0.05);  // 1.5 m above the resting height
  EXPECT_NEAR(r.final_north, 3.0, 0.1);
  EXPECT_TRUE(r.landed_disarmed);
}

}  // namespace

TEST(Mission, TakeoffFlyForwardHoldLandWithoutWind) {
  const MissionResult r = fly_reference_mission("param set SIM_SEED 1");
  printFigures("no wind", r);
  expectReferenceFlightFigures(r);
}

TEST(Mission, ReferenceFlightAsTheImageBoots) {
  // The airframe file and the arm modules, as `make sitl` flies it.
  const MissionResult r = fly_reference_mission("param set SIM_SEED 1", kImageStack);
  printFigures("as the image boots", r);
  expectReferenceFlightFigures(r);
}

TEST(Mission, HoldsWithinTenCentimetresInFiveMetrePerSecondGusts) {
  // Gust of 5 m/s from the side during the hold, on top of 1 m/s turbulence.
  const MissionResult r = fly_reference_mission(
      "param set SIM_SEED 3; param set SIM_WIND_TURB 1.0; param set SIM_GUST_T 13; param set SIM_GUST_DUR 5; "
      "param set SIM_GUST_E 5");
  std::printf("5 m/s gust: hold RMSE %.4f m over the whole hold\n", r.hold_rmse);
  EXPECT_LT(r.hold_rmse, 0.10);
  EXPECT_TRUE(r.landed_disarmed);
}

TEST(Mission, SameSeedTwiceGivesTheSameDigest) {
  const MissionResult a = fly_reference_mission("param set SIM_SEED 5; param set SIM_WIND_TURB 0.5");
  const MissionResult b = fly_reference_mission("param set SIM_SEED 5; param set SIM_WIND_TURB 0.5");
  EXPECT_EQ(a.digest, b.digest) << "topics that differ: " << a.topics.differing_topics(b.topics);
  EXPECT_EQ(a.hold_rmse, b.hold_rmse);
}

namespace {
// Take off and hold at 1.5 m with the full stack; returns after `settle` seconds of hold.
void takeoff_and_hold(test::SitlHarness &sitl) {
  sitl.run(kStack);
  sitl.run("rc_sim play ROMFS/scenarios/takeoff_hold.scenario");
  sitl.advance(8.0);  // armed at 2 s, takeoff at 3 s, holding by 6 s
}
double truth_distance_from(uORB::Subscription &truth, const Eigen::Vector3d &p) {
  vehicle_odometry_s o{};
  truth.copy(&o);
  return (Eigen::Vector3d(o.position[0], o.position[1], o.position[2]) - p).norm();
}
}  // namespace

TEST(MissionBadInput, EstimatorResetFromAVisionJumpDoesNotMoveTheVehicle) {
  test::SitlHarness sitl;
  takeoff_and_hold(sitl);
  uORB::Subscription truth{ORB_ID(vehicle_ground_truth_odometry)};
  vehicle_odometry_s o{};
  ASSERT_TRUE(truth.copy(&o));
  const Eigen::Vector3d before(o.position[0], o.position[1], o.position[2]);
  sitl.run("simulator vision_jump 1.0 -0.5 0.0");
  double worst = 0;
  for (int i = 0; i < 300; ++i) {  // 3 s
    sitl.advance(0.01);
    worst = std::max(worst, truth_distance_from(truth, before));
  }
  std::printf("1.1 m vision jump with reset: vehicle moved at most %.3f m\n", worst);
  EXPECT_LT(worst, 0.10);
}

TEST(MissionBadInput, NanAttitudeSetpointIsIgnored) {
  test::SitlHarness sitl;
  takeoff_and_hold(sitl);
  uORB::Subscription truth{ORB_ID(vehicle_ground_truth_odometry)};
  vehicle_odometry_s o{};
  ASSERT_TRUE(truth.copy(&o));
  const Eigen::Vector3d before(o.position[0], o.position[1], o.position[2]);
  uORB::Publication<vehicle_attitude_setpoint_s> pub{ORB_ID(vehicle_attitude_setpoint)};
  double worst = 0;
  for (int i = 0; i < 200; ++i) {
    vehicle_attitude_setpoint_s a{};
    a.timestamp = hrt_absolute_time();
    a.q_d[0] = NAN;
    pub.publish(a);
    sitl.advance(0.01);
    worst = std::max(worst, truth_distance_from(truth, before));
  }
  EXPECT_LT(worst, 0.05);
}

TEST(MissionBadInput, RcDropoutHoldsThenLands) {
  test::SitlHarness sitl;
  sitl.run(kStack);
  sitl.run("rc_sim play ROMFS/scenarios/rc_dropout.scenario");
  uORB::Subscription status{ORB_ID(vehicle_status)};
  bool saw_hold_failsafe = false, saw_land = false;
  for (int i = 0; i < 4000; ++i) {
    sitl.advance(0.01);
    vehicle_status_s s{};
    if (status.copy(&s)) {
      saw_hold_failsafe |= s.failsafe && s.rc_signal_lost && s.nav_state == vehicle_status_s::NAVIGATION_STATE_AUTO_LOITER;
      saw_land |= s.rc_signal_lost && s.nav_state == vehicle_status_s::NAVIGATION_STATE_AUTO_LAND;
    }
  }
  vehicle_status_s s{};
  ASSERT_TRUE(status.copy(&s));
  EXPECT_TRUE(saw_hold_failsafe);
  EXPECT_TRUE(saw_land);
  EXPECT_TRUE(s.landed);
  EXPECT_EQ(s.arming_state, vehicle_status_s::ARMING_STATE_DISARMED);
}
