// Arm interaction scenarios in SITL (lockstep): the vehicle hovers on ground-truth control
// (OC_GT_FEED) at (0, 0, -1.5) facing north while the real arm modules (ft_sensor,
// arm_controller, battery_balancer) run against arm_sim: a wall ahead of the probe, the F/T
// sensor with noise/bias/drift, servos with lag. Metrics use the simulator's contact truth.
// Exploration hooks: ARM_TEST_EXTRA="param set ...; " adds commands before the modules start,
// ARM_TEST_ZETA sets the contact damping ratio, ARM_TEST_TRACE=1 prints the force step.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "Pilot.hpp"
#include "SitlHarness.hpp"
#include "arm/ArmModel.hpp"
#include "simulation/Simulator.hpp"
#include "uorb/Publication.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/topics/arm_joint_setpoint.hpp"
#include "uorb/topics/arm_setpoint.hpp"
#include "uorb/topics/arm_status.hpp"
#include "uorb/topics/battery_carriage.hpp"
#include "uorb/topics/external_wrench_feedforward.hpp"
#include "uorb/topics/ft_sensor_wrench.hpp"
#include "uorb/topics/sim_arm_body_load.hpp"
#include "uorb/topics/trajectory_setpoint.hpp"
#include "uorb/topics/vehicle_control_mode.hpp"
#include "uorb/topics/vehicle_odometry.hpp"

using namespace omnindt;

namespace {

constexpr double kFd = 3.5;

// Contact damping for a damping ratio against the vehicle's mass (the stiff servos put the whole
// vehicle behind the probe): probe, gel and structure dissipate; the spring alone would let the
// vehicle bounce at sqrt(k/m) (125 rad/s at 1e5 N/m).
double contactDamping(double stiffness) {
  const char *z = std::getenv("ARM_TEST_ZETA");
  const double zeta = z ? std::atof(z) : 0.3;
  return 2.0 * zeta * std::sqrt(stiffness * 6.4);
}

const arm::ArmModel &model() {
  static const arm::ArmModel m = arm::ArmModel::fromFile(OMNINDT_ARM_URDF).value();
  return m;
}

arm::JointVector homeQ() {
  arm::JointVector q;
  q << 0.0, 0.6, -1.2, 0.6, 0.0;  // ARM_HOME_Q* defaults: the working pose, probe level and forward
  return q;
}

Eigen::Vector3d v3(const float *f) { return Eigen::Vector3f(f[0], f[1], f[2]).cast<double>(); }

// The vehicle hovering plus the arm stack; step() advances 1 ms and streams the pilot setpoint.
class ArmScenario {
 public:
  explicit ArmScenario(std::string extra = "") {
    if (const char *e = std::getenv("ARM_TEST_EXTRA")) extra += e;
    sitl.run("param set OC_GT_FEED 1; param set SIM_GT_RATE 1000; param set SIM_MASS 3.15; "
             "param set FTS_GT_ATT 1; param set ARM_GT_ATT 1; param set BAL_GT_ATT 1; " + extra +
             "simulator start; arm_sim start; tilt_allocator start; omni_control start; "
             "ft_sensor start; arm_controller start; battery_balancer start");
  }

  void step(double seconds = 0.001) {
    const int n = std::max(1, static_cast<int>(std::lround(seconds / 0.001)));
    for (int i = 0; i < n; ++i) {
      if (ticks_ % 100 == 0) pilot_.goto_position(0.0, 0.0, -1.5);
      ++ticks_;
      sitl.advance(0.001);
    }
  }

  // Take off to 1.5 m and hover, tare the F/T sensor at the home pose.
  void hoverAndTare() {
    pilot_.arm();
    step(8.0);
    sitl.run("ft_sensor tare");
    step(0.3);
    ft_sensor_wrench_s w{};
    ASSERT_TRUE(wrench_sub.copy(&w));
    ASSERT_TRUE(w.tared) << sitl.output();
    ASSERT_TRUE(w.valid);
  }

  void command(uint8_t mode, const arm::Pose &pose, double force = kFd) {
    arm_setpoint_s s{};
    s.timestamp = hrt_absolute_time();
    s.mode = mode;
    for (int k = 0; k < 3; ++k) s.position[k] = static_cast<float>(pose.translation()(k));
    const Eigen::Quaterniond q(pose.linear());
    s.q[0] = static_cast<float>(q.w());
    s.q[1] = static_cast<float>(q.x());
    s.q[2] = static_cast<float>(q.y());
    s.q[3] = static_cast<float>(q.z());
    s.force = static_cast<float>(force);
    setpoint_pub.publish(s);
  }

  sim_arm_body_load_s load() {
    sim_arm_body_load_s l{};
    load_sub.copy(&l);
    return l;
  }
  arm_status_s status() {
    arm_status_s s{};
    status_sub.copy(&s);
    return s;
  }
  Eigen::Vector3d vehiclePosition() {
    vehicle_odometry_s o{};
    truth_sub.copy(&o);
    return v3(o.position);
  }
  sim::VehicleModel &vehicle() {
    return static_cast<Simulator *>(sitl.modules().get("simulator"))->model();
  }

  // Wall ahead of the probe: the plane through the current tip (plus gap along the approach
  // axis), normal against the probe's approach direction.
  void placeWall(double stiffness, double gap = 0.0, double damping = -1.0) {
    if (damping < 0.0) damping = contactDamping(stiffness);
    const sim_arm_body_load_s l = load();
    vehicle_odometry_s o{};
    truth_sub.copy(&o);
    const Eigen::Quaterniond qb(o.q[0], o.q[1], o.q[2], o.q[3]);
    const Eigen::Vector3d approach = qb * (model().toolPose(homeQ()).linear().col(0));  // mount rotation is identity
    normal = -approach.normalized();
    wallPoint = v3(l.tip_position) + gap * approach;
    char cmd[512];
    std::snprintf(cmd, sizeof(cmd),
                  "param set ASIM_SURF_K %g; param set ASIM_SURF_C %g; param set ASIM_SURF_N %.6f; param set ASIM_SURF_E %.6f; "
                  "param set ASIM_SURF_D %.6f; param set ASIM_SURF_NX %.6f; param set ASIM_SURF_NY %.6f; "
                  "param set ASIM_SURF_NZ %.6f; arm_sim surface on",
                  stiffness, damping, wallPoint.x(), wallPoint.y(), wallPoint.z(), normal.x(), normal.y(), normal.z());
    sitl.run(cmd);
    step(0.002);
  }

  test::SitlHarness sitl;
  uORB::Publication<arm_setpoint_s> setpoint_pub{ORB_ID(arm_setpoint)};
  uORB::Subscription load_sub{ORB_ID(sim_arm_body_load)};
  uORB::Subscription status_sub{ORB_ID(arm_status)};
  uORB::Subscription wrench_sub{ORB_ID(ft_sensor_wrench)};
  uORB::Subscription joint_sp_sub{ORB_ID(arm_joint_setpoint)};
  uORB::Subscription carriage_sub{ORB_ID(battery_carriage)};
  uORB::Subscription truth_sub{ORB_ID(vehicle_ground_truth_odometry)};
  uORB::Subscription ff_sub{ORB_ID(external_wrench_feedforward), 0};
  Eigen::Vector3d wallPoint{Eigen::Vector3d::Zero()}, normal{-Eigen::Vector3d::UnitX()};

 private:
  test::Pilot pilot_;
  uint64_t ticks_{0};
};

struct ForceMetrics {
  double steadyError{0}, meanError{0}, overshoot{0}, settling{0}, peak{0};
};

// Contact request with the wall touching the tip; force truth sampled every 1 ms for `seconds`.
ForceMetrics contactStep(ArmScenario &s, double stiffness, double seconds = 6.0) {
  const arm::Pose home = model().toolPose(homeQ());
  s.command(arm_setpoint_s::MODE_APPROACH, home);
  s.step(1.0);
  s.placeWall(stiffness);
  s.command(arm_setpoint_s::MODE_CONTACT, home, kFd);
  ForceMetrics m;
  double lastOutside = 0, tailAbs = 0, tailSum = 0;
  int tailN = 0;
  const int n = static_cast<int>(seconds * 1000);
  for (int i = 0; i < n; ++i) {
    s.step();
    const double f = static_cast<double>(s.load().contact_normal_force);
    const double t = (i + 1) * 1e-3;
    m.peak = std::max(m.peak, f);
    if (std::abs(f - kFd) > 0.02 * kFd) lastOutside = t;
    if (std::getenv("ARM_TEST_TRACE") && (i % 50 == 0 || (i < 400 && i % 10 == 0))) {
      const arm_status_s st = s.status();
      const sim_arm_body_load_s l = s.load();
      external_wrench_feedforward_s ff{};
      s.ff_sub.copy(&ff);
      std::printf("  ff %.3f %.3f %.3f | %.3f %.3f %.3f v%d load %.3f %.3f %.3f\n", double(ff.force[0]), double(ff.force[1]), double(ff.force[2]), double(ff.torque[0]), double(ff.torque[1]), double(ff.torque[2]), ff.valid, double(l.force[0]), double(l.force[1]), double(l.force[2]));
      std::printf("  t %.3f F %.3f lam %.3f Fd %.2f pen %.3f mm veh x %.3f mm tip x %.3f mm ee_x %.2f mm k %.3g ph %d hold %d\n", t, f,
                  double(st.contact_force), double(st.force_setpoint), 1e3 * double(l.penetration), 1e3 * s.vehiclePosition().x(),
                  1e3 * double(l.tip_position[0]), 1e3 * double(st.ee_position[0]), double(st.stiffness_estimate), st.phase, st.hold);
    }
    if (t > seconds - 1.0) {
      tailAbs += std::abs(f - kFd);
      tailSum += f;
      ++tailN;
    }
  }
  m.meanError = tailAbs / tailN;
  m.steadyError = std::abs(tailSum / tailN - kFd);
  m.overshoot = std::max(0.0, m.peak - kFd) / kFd;
  m.settling = lastOutside;
  return m;
}

}  // namespace

class ArmContactStiffness : public ::testing::TestWithParam<double> {};

TEST_P(ArmContactStiffness, ForceStepWhileHovering) {
  ArmScenario s;
  s.hoverAndTare();
  const Eigen::Vector3d before = s.vehiclePosition();
  const ForceMetrics m = contactStep(s, GetParam());
  const arm_status_s st = s.status();
  std::printf("SITL k_e %.0e N/m: steady |mean F - 3.5| %.4f N (mean |F - 3.5| %.4f N), overshoot %.1f %% (peak %.3f N), "
              "2%% settling %.2f s, k_hat %.3g, vehicle moved %.1f mm\n",
              GetParam(), m.steadyError, m.meanError, 100 * m.overshoot, m.peak, m.settling,
              static_cast<double>(st.stiffness_estimate), 1e3 * (s.vehiclePosition() - before).norm());
  EXPECT_TRUE(st.contact);
  EXPECT_FALSE(st.hold);
  EXPECT_LE(m.steadyError, 0.05);
  EXPECT_LE(m.overshoot, 0.20);
  // The vehicle is in series with the wall: its reaction feed-forward reaches the rotors ~35 ms
  // late (F/T low-pass, control chain, motor lag) and the hover position loop is a soft spring,
  // so without a lead it recedes ~3 mm while the force rises and comes back over seconds,
  // dragging the force through the +-0.07 N band (2 % settling 1.8/3.2/3.5/4.6 s at 1e2..1e5).
  // arm_controller now leads the contact part of the feed-forward by ARM_FF_PRED (0.02 s) on the
  // force rate predicted from its own commanded motion (k_hat times the approach velocity:
  // smooth, no differentiation of the measured force): measured 1.78/1.45/1.30/1.27 s, overshoot
  // 1.0/0.7/1.1/1.4 %, steady 0.009/0.008/0.001/0.002 N (ARM_TEST_ZETA=1: 1.82/1.46/1.30/1.27 s).
  EXPECT_LE(m.settling, 2.0);
}
INSTANTIATE_TEST_SUITE_P(Range, ArmContactStiffness, ::testing::Values(1e2, 1e3, 1e4, 1e5));

namespace {
// Contact at 1e4 N/m held for `settle` seconds (the force loop at its setpoint).
void settleInContact(ArmScenario &s, double settle = 5.0) {
  const ForceMetrics m = contactStep(s, 1e4, settle);
  ASSERT_LE(m.steadyError, 0.05);
  ASSERT_TRUE(s.status().contact);
}
Eigen::Vector3d tip(ArmScenario &s) { return v3(s.load().tip_position); }
}  // namespace

TEST(ArmSitl, TangentialDriftUnderALateralPushOnTheProbe) {
  // Frictionless wall (ASIM_SURF_MU 0, the worst case): only the impedance holds the probe. The
  // deflection is ~3 mm, not 0.5/K_Pa: the 5-DoF arm cannot move the tip sideways without yawing
  // the tool, which the stiff rotational impedance resists (weighted least squares in the law).
  ArmScenario s;
  s.hoverAndTare();
  settleInContact(s);
  const Eigen::Vector3d start = tip(s);
  s.sitl.run("arm_sim push 0 0.5 0 0");  // 0.5 N east on the probe tip, tangential to the wall
  for (int i = 0; i < 20 && std::getenv("ARM_TEST_TRACE"); ++i) {
    s.step(0.1);
    ft_sensor_wrench_s w{};
    s.wrench_sub.copy(&w);
    std::printf("  push t %.1f veh y %.2f mm tip y %.2f mm ee y %.2f mm ft (%.3f %.3f %.3f)\n", 0.1 * (i + 1), 1e3 * s.vehiclePosition().y(),
                1e3 * (tip(s).y() - start.y()), 1e3 * double(s.status().ee_position[1]), double(w.force[0]), double(w.force[1]), double(w.force[2]));
  }
  s.step(2.0);
  const Eigen::Vector3d settled = tip(s);
  double worstForce = 0;
  for (int i = 0; i < 8000; ++i) {
    s.step();
    worstForce = std::max(worstForce, std::abs(static_cast<double>(s.load().contact_normal_force) - kFd));
  }
  const Eigen::Vector3d end = tip(s);
  const double drift = (end - settled).norm();
  const double deflection = (end - start).y();
  std::printf("SITL lateral 0.5 N on the probe: deflection %.2f mm (0.5/K_Pa = %.2f mm), drift 2-10 s %.3f mm, "
              "max |F-3.5| %.3f N\n", 1e3 * deflection, 1e3 * 0.5 / 30.0, 1e3 * drift, worstForce);
  EXPECT_LE(drift, 0.005);
  EXPECT_GT(deflection, 0.0);  // the impedance yields along the push
  EXPECT_TRUE(s.status().contact);
}

TEST(ArmSitl, ContactLossForceToZeroSmallExcursionFlagCleared) {
  ArmScenario s;
  s.hoverAndTare();
  settleInContact(s);
  const Eigen::Vector3d atLoss = tip(s);
  const Eigen::Vector3d eeAtLoss = v3(s.status().ee_position);
  s.sitl.run("arm_sim surface off");
  double excursion = 0, eeExcursion = 0;
  for (int i = 0; i < 3000; ++i) {
    s.step();
    excursion = std::max(excursion, (tip(s) - atLoss).norm());
    eeExcursion = std::max(eeExcursion, (v3(s.status().ee_position) - eeAtLoss).norm());
  }
  const arm_status_s st = s.status();
  std::printf("SITL contact loss: tip excursion %.2f mm in the world (%.2f mm relative to the arm base), "
              "lambda %.4f N, contact %d, lost %d, phase %d\n",
              1e3 * excursion, 1e3 * eeExcursion, static_cast<double>(st.contact_force), st.contact, st.contact_lost, st.phase);
  EXPECT_EQ(static_cast<double>(s.load().contact_normal_force), 0.0);
  EXPECT_LT(std::abs(static_cast<double>(st.contact_force)), 0.05);  // measured force back to ~0 (noise, drift)
  EXPECT_FALSE(st.contact);
  EXPECT_TRUE(st.contact_lost);
  EXPECT_EQ(st.phase, arm_status_s::PHASE_APPROACH);
  EXPECT_LE(excursion, 0.02);
}

TEST(ArmSitl, TareAtPoseAThenPoseBCompensatedWrenchStaysNearZero) {
  ArmScenario s("param set FTS_DB_F 0; param set FTS_DB_T 0; ");  // no deadband: see the compensation itself
  s.hoverAndTare();  // pose A: home, probe level
  arm::JointVector qb = homeQ();
  qb += (arm::JointVector() << 0.3, 0.25, -0.35, 0.6, 0.9).finished();  // pose B: probe pitched down and rolled
  const arm::Pose b = model().toolPose(qb);
  s.command(arm_setpoint_s::MODE_APPROACH, b);
  s.step(4.0);
  // Average over 0.5 s (the deadband and filter leave the noise small; the payload weight is 2.45 N).
  Eigen::Vector3d f = Eigen::Vector3d::Zero(), m = Eigen::Vector3d::Zero();
  for (int i = 0; i < 500; ++i) {
    s.step();
    ft_sensor_wrench_s w{};
    s.wrench_sub.copy(&w);
    ASSERT_TRUE(w.valid);
    f += v3(w.force) / 500.0;
    m += v3(w.torque) / 500.0;
  }
  const arm::Pose ftA = model().ftPose(homeQ()), ftB = model().ftPose(qb);
  const double leak = model().ftPayload().mass * 9.80665 *
                      (ftB.linear().transpose() * Eigen::Vector3d::UnitZ() - ftA.linear().transpose() * Eigen::Vector3d::UnitZ()).norm();
  std::printf("SITL tare at A, pose B: compensated |F| %.4f N, |M| %.5f N m (without the stored tare gravity wrench "
              "the weight change would read %.3f N), pose B reached within %.1f mm\n",
              f.norm(), m.norm(), leak, 1e3 * (v3(s.status().ee_position) - b.translation()).norm());
  EXPECT_GT(leak, 1.0);  // the poses differ enough for the test to mean something
  EXPECT_LT(f.norm(), 0.05);
  EXPECT_LT(m.norm(), 0.005);
}

TEST(ArmSitl, TareIsRefusedWhenTheArmMovesDuringIt) {
  ArmScenario s;
  s.hoverAndTare();
  arm::Pose away = model().toolPose(homeQ());
  away.translation() += Eigen::Vector3d(-0.05, 0.05, 0.0);
  s.sitl.run("ft_sensor tare");  // accepted: the arm is still at this instant
  s.command(arm_setpoint_s::MODE_APPROACH, away);  // ... and starts moving during the 100 samples
  s.step(0.3);
  ft_sensor_wrench_s w{};
  ASSERT_TRUE(s.wrench_sub.copy(&w));
  std::printf("SITL tare while moving: tare state %d (3 = refused, moving), still tared from before %d, valid %d\n",
              w.tare_state, w.tared, w.valid);
  EXPECT_EQ(w.tare_state, ft_sensor_wrench_s::TARE_REFUSED_MOVING);
  EXPECT_TRUE(w.tared);  // the previous tare stays in use
  EXPECT_TRUE(w.valid);
}

namespace {
// Largest cycle-to-cycle change of the commanded joint acceleration (from the velocity
// setpoints) over `seconds`, sampled at the controller's rate.
double worstJerkStep(ArmScenario &s, double seconds, const char *change = nullptr) {
  arm_joint_setpoint_s js{};
  std::vector<arm::JointVector> v;
  uint64_t last = 0;
  if (change) s.sitl.run(change);
  for (int i = 0; i < static_cast<int>(seconds * 1000); ++i) {
    s.step();
    if (s.joint_sp_sub.copy(&js) && js.timestamp != last) {
      last = js.timestamp;
      arm::JointVector q;
      for (int k = 0; k < arm::kJoints; ++k) q[k] = static_cast<double>(js.velocity[k]);
      v.push_back(q);
    }
  }
  double worst = 0;
  for (size_t i = 2; i < v.size(); ++i) {
    const arm::JointVector a1 = (v[i] - v[i - 1]) / 0.002, a0 = (v[i - 1] - v[i - 2]) / 0.002;
    worst = std::max(worst, (a1 - a0).cwiseAbs().maxCoeff());
  }
  return worst;
}

// Gain step in the middle of an approach motion (3 cm sideways), where the impedance has a large
// error for the stiffness change to act on.
double gainChangeJump(double filterTime) {
  ArmScenario s("param set ARM_GAIN_TAU " + std::to_string(filterTime) + "; ");
  s.hoverAndTare();
  arm::Pose target = model().toolPose(homeQ());
  target.translation() += Eigen::Vector3d(0.0, 0.03, 0.02);
  s.command(arm_setpoint_s::MODE_APPROACH, target);
  s.step(0.3);  // past the start of the motion
  const double before = worstJerkStep(s, 0.2);
  const double after = worstJerkStep(s, 0.3, "param set ARM_KPA_T 90; param set ARM_KDA_T 12; param set ARM_KPF 0.35");
  std::printf("SITL live gain change (filter %.2f s): max |d(q_dd_cmd)| per cycle %.3f rad/s^2 before, %.3f after\n",
              filterTime, before, after);
  return after;
}
}  // namespace

TEST(ArmSitl, LiveGainChangeCausesNoStepInTheJointSetpoints) {
  const double filtered = gainChangeJump(0.2);
  const double unfiltered = gainChangeJump(0.0);  // the contrast: an unfiltered change does step
  std::printf("SITL live gain change: largest jump %.3f rad/s^2 filtered vs %.3f unfiltered\n", filtered, unfiltered);
  EXPECT_LT(filtered, 0.05);  // the motion's own smooth variation
  EXPECT_GT(unfiltered, 5.0 * filtered);
}

class ArmFtFault : public ::testing::TestWithParam<const char *> {};

TEST_P(ArmFtFault, InvalidWrenchHoldsTheJointCommand) {
  ArmScenario s;
  s.hoverAndTare();
  settleInContact(s);
  s.sitl.run(std::string("arm_sim ft ") + GetParam());
  s.step(0.1);  // stale needs FTS_STALE_MS / ARM_FT_TMO to pass
  arm_joint_setpoint_s a{}, b{};
  ASSERT_TRUE(s.joint_sp_sub.copy(&a));
  const arm_status_s held = s.status();
  s.sitl.run("arm_sim push 0 0.5 0 0");  // would move the impedance if the loop still ran
  s.step(1.0);
  ASSERT_TRUE(s.joint_sp_sub.copy(&b));
  double moved = 0;
  for (int k = 0; k < arm::kJoints; ++k) moved = std::max(moved, std::abs(static_cast<double>(b.position[k] - a.position[k])));
  const arm_status_s st = s.status();
  ft_sensor_wrench_s w{};
  s.wrench_sub.copy(&w);
  external_wrench_feedforward_s ff{};
  s.ff_sub.copy(&ff);
  std::printf("SITL F/T %s: hold %d reason %d, joint command moved %.2e rad in 1 s, wrench valid %d stale %d nan %d, ff valid %d\n",
              GetParam(), st.hold, st.hold_reason, moved, w.valid, w.stale, w.not_finite, ff.valid);
  EXPECT_TRUE(held.hold);
  EXPECT_TRUE(st.hold);
  EXPECT_EQ(st.hold_reason, arm_status_s::HOLD_FT_INVALID);
  EXPECT_EQ(moved, 0.0);
  EXPECT_FALSE(w.valid);
  EXPECT_FALSE(ff.valid);
  EXPECT_TRUE(std::string(GetParam()) == "nan" ? w.not_finite : w.stale);
  // Recovery: good data again -> the loop runs again.
  s.sitl.run("arm_sim push 0 0 0 0; arm_sim ft ok");
  s.step(0.5);
  EXPECT_FALSE(s.status().hold);
}
INSTANTIATE_TEST_SUITE_P(Faults, ArmFtFault, ::testing::Values("nan", "stale"));

TEST(ArmSitl, BalancerCutsTheCentreOfMassOffsetWithTheArmExtended) {
  ArmScenario s;
  s.hoverAndTare();
  const sim::MassProperties homeMass = s.vehicle().truth().mass;
  // Fully extended (just off the q = 0 singularity): CoM far forward.
  arm::JointVector q;
  q << 0.0, 0.08, -0.16, 0.08, 0.0;
  s.command(arm_setpoint_s::MODE_APPROACH, model().toolPose(q));
  s.step(6.0);
  const sim_arm_body_load_s l = s.load();
  battery_carriage_s c{};
  ASSERT_TRUE(s.carriage_sub.copy(&c));
  const double total = s.vehicle().truth().mass.mass_kg;
  const double x0 = -0.314;  // BAL_X0 = ASIM_BAT_X0: the carriage at rest, balancing the home pose
  const double comWith = s.vehicle().truth().mass.com_m.x();
  // The same arm pose with the carriage left at x0.
  const double comWithout = comWith + static_cast<double>(l.carriage_mass) * (x0 - static_cast<double>(l.carriage_position)) / total;
  // Offset from the body origin (where omni_control assumes the CoM): the gravity torque's lever.
  const double reduction = 1.0 - std::abs(comWith) / std::abs(comWithout);
  std::printf("SITL balancer: arm CoM x %.3f m, carriage %.3f m (stroke limited %d), vehicle CoM x %.2f mm "
              "(%.2f mm with the carriage at x0; %.2f mm at home), mass %.2f kg: offset cut by %.1f %%\n",
              static_cast<double>(l.arm_com[0]), static_cast<double>(l.carriage_position), c.stroke_limited,
              1e3 * comWith, 1e3 * comWithout, 1e3 * homeMass.com_m.x(), total, 100 * reduction);
  EXPECT_FALSE(c.stroke_limited);
  EXPECT_GE(reduction, 0.80);
}
