#include "arm/InteractionController.hpp"

#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "arm/FtProcessor.hpp"
#include "arm/AllocationCounter_test.hpp"
#include "arm/DampedPseudoInverse.hpp"
#include "arm/Selection.hpp"

namespace omnindt::arm {
namespace {

const ArmModel &model() {
  static const ArmModel m = ArmModel::fromFile(OMNINDT_ARM_URDF).value();
  return m;
}

// Working pose: elbow bent, probe horizontal and pointing forward (task x = base x).
JointVector workingPose() {
  JointVector q;
  q << 0.0, 0.6, -1.2, 0.6, 0.0;
  return q;
}

// The arm's closed loop with ideal position servos (they reach the last command: one sample of
// delay), a spring surface of stiffness k along the approach direction and an optional push.
struct ContactSim {
  explicit ContactSim(double k, InteractionConfig config = {}) : stiffness(k), controller(model(), config) {
    q = workingPose();
    controller.reset(q);
    const Pose tool = model().toolPose(q);
    setpoint.desired_tool = tool;
    setpoint.requested = InteractionPhase::Contact;
    setpoint.desired_force_n = 3.5;
    surface_point = tool.translation();
    normal = tool.linear().col(0);
  }

  // Environment on tool at the tip, base frame.
  Eigen::Vector3d contactForce() const {
    const Eigen::Vector3d tip = model().toolPose(q).translation();
    const double penetration = (tip - surface_point).dot(normal);
    Eigen::Vector3d f = push;
    if (surface_present && penetration > 0.0) {
      f -= stiffness * penetration * normal;
    }
    return f;
  }
  double normalForce() const { return -contactForce().dot(normal); }

  Vector6 ftWrench() {
    const Pose ft = model().ftPose(q);
    const Eigen::Vector3d tip = model().toolPose(q).translation();
    const Eigen::Vector3d f = contactForce();
    Vector6 w;
    w << ft.linear().transpose() * f, ft.linear().transpose() * (tip - ft.translation()).cross(f);
    if (force_noise > 0.0) {
      std::normal_distribution<double> force(0.0, force_noise), torque(0.0, 0.05 * force_noise);
      for (int i = 0; i < 6; ++i) w[i] += i < 3 ? force(rng) : torque(rng);
    }
    for (int i = 0; i < 3; ++i) w[i] = deadband(w[i], force_deadband);  // as FtProcessor does
    return w;
  }

  const InteractionOutput &step() {
    InteractionInput in;
    in.ft_wrench = ftWrench();
    in.ft_valid = true;
    in.ft_force_deadband_n = told_deadband ? force_deadband : 0.0;
    const InteractionOutput &out = controller.update(setpoint, in);
    q = out.position;
    return out;
  }

  static const ArmModel &model() { return arm::model(); }
  double stiffness;
  InteractionController controller;
  InteractionSetpoint setpoint;
  JointVector q;
  Eigen::Vector3d surface_point, normal;
  Eigen::Vector3d push{Eigen::Vector3d::Zero()};
  bool surface_present{true};
  double force_noise{0.0};  // standard deviation of the F/T force noise [N]
  double force_deadband{0.0};  // continuous deadband on the force channels [N]
  bool told_deadband{true};    // the controller is given it (arm_controller reads FTS_DB_F)
  std::mt19937 rng{42};
};

struct ForceResponse {
  double steady_error{0}, overshoot{0}, settling_time{0};
};

ForceResponse runForceStep(double k, double duration = 6.0) {
  ContactSim sim(k);
  const double dt = sim.controller.config().dt;
  const int steps = static_cast<int>(duration / dt);
  ForceResponse r;
  double peak = 0, last_outside = 0, tail = 0;
  int tail_count = 0;
  for (int i = 0; i < steps; ++i) {
    const auto &out = sim.step();
    EXPECT_FALSE(out.hold);
    const double f = sim.normalForce();
    const double t = (i + 1) * dt;
    peak = std::max(peak, f);
    if (std::abs(f - 3.5) > 0.02 * 3.5) last_outside = t;
    if (t > duration - 1.0) {
      tail += std::abs(f - 3.5);
      ++tail_count;
    }
  }
  r.steady_error = tail / tail_count;
  r.overshoot = std::max(0.0, peak - 3.5) / 3.5;
  r.settling_time = last_outside;
  return r;
}

// --- selection algebra ---

TEST(Selection, ParallelLawAlgebra) {
  const ForceSelection sf = forceSelection();
  const ImpedanceSelection sv = impedanceSelection();
  const Eigen::Matrix<double, 5, 6> sv_pinv = selectionPinv<5>(sv);
  const Matrix6 pv = sv * sv_pinv;
  EXPECT_TRUE((sf.transpose() * sv).isZero(0.0));
  EXPECT_TRUE((pv * pv - pv).isZero(1e-15));                          // idempotent
  EXPECT_TRUE(((Matrix6::Identity() - pv) * sf - sf).isZero(1e-15));  // force axis untouched
  EXPECT_TRUE((sv_pinv * sf).isZero(0.0));
  EXPECT_TRUE((selectionPinv<1>(sf) * sf - Eigen::Matrix<double, 1, 1>::Identity()).isZero(1e-15));
  EXPECT_EQ(sf, Vector6::Unit(0));  // x of the task frame is the force axis
}

TEST(DampedPseudoInverse, ExactAwayFromSingularitiesBoundedAtThem) {
  const Jacobian j = model().jacobian(workingPose());
  const PseudoInverseResult r = dampedPseudoInverse(j, 0.02, 0.05);
  EXPECT_EQ(r.damping, 0.0);
  EXPECT_TRUE((r.pinv * j).isIdentity(1e-9));
  // Stretched arm: the three pitch axes are collinear, rank drops to 4.
  const Jacobian js = model().jacobian(JointVector::Zero());
  const PseudoInverseResult rs = dampedPseudoInverse(js, 0.02, 0.05);
  EXPECT_LT(rs.smallest_singular_value, 1e-6);
  EXPECT_NEAR(rs.damping, 0.05, 1e-9);
  EXPECT_TRUE(rs.pinv.allFinite());
  EXPECT_LT(rs.pinv.norm(), 1.0 / 0.05 * 3.0);
}

// --- force loop over the stiffness range ---

class ContactStiffness : public ::testing::TestWithParam<double> {};

TEST_P(ContactStiffness, ForceStepMeetsTheSpecification) {
  const ForceResponse r = runForceStep(GetParam());
  std::printf("k_e %.0e N/m: steady |F-3.5| %.4f N, overshoot %.1f %%, 2%% settling %.2f s\n", GetParam(),
              r.steady_error, 100 * r.overshoot, r.settling_time);
  EXPECT_LE(r.steady_error, 0.05);
  EXPECT_LE(r.overshoot, 0.20);
  EXPECT_LE(r.settling_time, 2.0);
}

INSTANTIATE_TEST_SUITE_P(Range, ContactStiffness, ::testing::Values(1e2, 1e3, 1e4, 1e5));

TEST(ContactStiffness, RobustToSensorNoise) {
  // 0.02 N force noise (a filtered, deadbanded F/T sensor does better): the force stays put and
  // the stiffness estimate (from noise-free commanded motion) stays usable.
  for (double k : {1e3, 1e4, 1e5}) {
    ContactSim sim(k);
    sim.force_noise = 0.02;
    double tail = 0;
    int n = 0;
    for (int i = 0; i < 1500; ++i) {
      const auto &out = sim.step();
      ASSERT_FALSE(out.hold);
      if (i >= 1250) {
        tail += sim.normalForce() - 3.5;
        ++n;
      }
    }
    const auto &out = sim.controller.output();
    std::printf("noisy k_e %.0e: mean F error %.4f N, k_hat %.3g\n", k, tail / n, out.stiffness_estimate_n_m);
    EXPECT_LT(std::abs(tail / n), 0.05);
    EXPECT_GT(out.stiffness_estimate_n_m, 0.3 * k);
    EXPECT_LT(out.stiffness_estimate_n_m, 3.0 * k);
  }
}

// The mission touches at a low force (NDT_F_TOUCH 0.6 N) from the stiffest estimate (the
// airframe's ARM_K_INIT 1e5) and arrives at a few mm/s, so the force passes the freeze threshold
// (0.8 of 0.6 N) within the touch's first samples. The wall must still be identified: frozen at
// the initial 1e5 N/m the force loop ran 10x slow on a 1e4 N/m wall and lost contact in calm air.
TEST(ContactStiffness, AQuickTouchAtALowForceStillIdentifiesTheWall) {
  InteractionConfig config;  // the airframe's force loop (4100_omnindt_octa)
  config.stiffness_initial_n_m = 1e5;
  config.force_loop_gain = 900.0;
  config.force_gain_d = 0.0333;
  ContactSim sim(1e4, config);
  sim.setpoint.desired_force_n = 0.6;
  // 5 cm ahead: the force loop's creep arrives at ~1 cm/s, 0.5 N per sample on this wall, so
  // the touch (two samples above 0.05 N) is already past the freeze threshold.
  sim.surface_point += 0.05 * sim.normal;
  const double dt = sim.controller.config().dt;
  double touch_speed = 0.0, previous_tip = sim.model().toolPose(sim.q).translation().dot(sim.normal);
  bool touched = false;
  for (int i = 0; i < static_cast<int>(20.0 / dt) && !touched; ++i) {
    sim.step();
    const double tip = sim.model().toolPose(sim.q).translation().dot(sim.normal);
    touched = sim.normalForce() > 0.05;
    if (touched) touch_speed = (tip - previous_tip) / dt;
    previous_tip = tip;
  }
  ASSERT_TRUE(touched);
  for (int i = 0; i < static_cast<int>(1.0 / dt); ++i) sim.step();
  const double k_hat = sim.controller.output().stiffness_estimate_n_m;
  std::printf("touch at %.1f mm/s on 1e4 N/m from k_hat 1e5: k_hat %.3g N/m\n", 1e3 * touch_speed, k_hat);
  EXPECT_GT(touch_speed, 8e-3);
  EXPECT_GT(k_hat, 0.3e4);
  EXPECT_LT(k_hat, 3e4);
}

// The mission's approach: Contact at 0.6 N from the airframe's k̂ 1e5 with the wall 2.5 cm ahead.
// The force loop alone creeps from rest (1.35 mm/s²) and arrives at 8 mm/s; at a touch speed of
// 8 mm/s the probe arrives in about half the time, as fast, so the first contact is no harder.
struct Approach {
  double time_to_touch{NAN}, touch_speed{NAN}, peak_force{0.0};
};
Approach approachTheWall(double touch_speed) {
  InteractionConfig config;  // the airframe's force loop (4100_omnindt_octa)
  config.stiffness_initial_n_m = 1e5;
  config.force_loop_gain = 900.0;
  config.force_gain_d = 0.0333;
  config.touch_speed_m_s = touch_speed;
  ContactSim sim(1e4, config);
  sim.setpoint.desired_force_n = 0.6;
  sim.surface_point += 0.025 * sim.normal;
  const double dt = sim.controller.config().dt;
  Approach a;
  double previous_tip = sim.model().toolPose(sim.q).translation().dot(sim.normal);
  for (int i = 0; i < static_cast<int>(15.0 / dt); ++i) {
    sim.step();
    const double tip = sim.model().toolPose(sim.q).translation().dot(sim.normal);
    if (std::isnan(a.time_to_touch) && sim.normalForce() > 0.05) {
      a.time_to_touch = (i + 1) * dt;
      a.touch_speed = (tip - previous_tip) / dt;
    }
    previous_tip = tip;
    if (!std::isnan(a.time_to_touch)) a.peak_force = std::max(a.peak_force, sim.normalForce());
    if (!std::isnan(a.time_to_touch) && (i + 1) * dt > a.time_to_touch + 2.0) break;
  }
  std::printf("approach 2.5 cm at touch speed %.3f m/s: touch after %.2f s at %.1f mm/s, peak %.2f N\n", touch_speed,
              a.time_to_touch, 1e3 * a.touch_speed, a.peak_force);
  return a;
}

TEST(ContactStiffness, TheTouchSpeedShortensTheApproachNotTheFirstContact) {
  const Approach creep = approachTheWall(0.0);
  const Approach floor = approachTheWall(0.008);  // ARM_V_TOUCH
  ASSERT_FALSE(std::isnan(creep.time_to_touch));
  ASSERT_FALSE(std::isnan(floor.time_to_touch));
  EXPECT_LT(floor.time_to_touch, 0.6 * creep.time_to_touch);
  EXPECT_LT(floor.touch_speed, 0.0085);
  EXPECT_LT(floor.peak_force, 1.1 * creep.peak_force);
}

TEST(ContactStiffnessAnalysis, AFixedComplianceCannotCoverTheRange) {
  // Why C is scheduled: with C fixed for the middle of the range, the soft end is far too slow
  // and the stiff end loses its damping/stability (a = C·k_e spans 1000x).
  InteractionConfig fixed;
  for (auto [tuned_for, k] : {std::pair{1e4, 1e2}, std::pair{1e2, 1e5}}) {
    fixed.stiffness_min_n_m = fixed.stiffness_max_n_m = fixed.stiffness_initial_n_m = tuned_for;
    ContactSim sim(k, fixed);
    double peak = 0, last = 0;
    for (int i = 0; i < 1500; ++i) {
      sim.step();
      peak = std::max(peak, sim.normalForce());
      last = sim.normalForce();
    }
    const bool meets_spec = std::abs(last - 3.5) <= 0.05 && peak <= 1.2 * 3.5;
    EXPECT_FALSE(meets_spec) << "C for " << tuned_for << ", k_e " << k << ": final " << last << " N, peak " << peak << " N";
  }
}

double maxStep(const std::vector<JointVector> &series) {
  double m = 0;
  for (size_t i = 1; i < series.size(); ++i) m = std::max(m, (series[i] - series[i - 1]).cwiseAbs().maxCoeff());
  return m;
}

// --- discretisation ---

// Free-space rotational impedance step about the probe axis (wrist roll) at a given rate.
double rotationalErrorGrowth(double dt, bool implicit) {
  InteractionConfig config;
  config.dt = dt;
  config.implicit_impedance = implicit;
  ContactSim sim(0.0, config);
  sim.surface_present = false;
  sim.setpoint.requested = InteractionPhase::Approach;
  sim.setpoint.desired_tool.linear() = sim.setpoint.desired_tool.linear() * Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()).toRotationMatrix();
  double worst = 0, final = 0;
  for (int i = 0; i < static_cast<int>(10.0 / dt); ++i) {
    const auto &out = sim.step();
    final = out.task_error.tail<3>().norm();
    worst = std::max(worst, final);
  }
  return std::max(worst, final) / 0.05 * (final / 0.05 < 1e-2 ? 1.0 : 100.0);
}

TEST(Discretisation, RotationalImpedanceStableAtTheConfiguredRateAndAt100Hz) {
  // Pole near -200 rad/s: semi-implicit Euler is unstable at 100 Hz (spectral radius 1.005),
  // the implicit evaluation is not. The returned figure is < 1 + small when the error decays
  // monotonically to < 1 % in 10 s, and >= 100 otherwise.
  EXPECT_LT(rotationalErrorGrowth(InteractionConfig{}.dt, true), 1.01);
  EXPECT_LT(rotationalErrorGrowth(0.01, true), 1.01);
  EXPECT_LT(rotationalErrorGrowth(0.0125, true), 1.01);
  // The test can fail: the explicit scheme diverges at 100 Hz but is fine at 500 Hz.
  EXPECT_GE(rotationalErrorGrowth(0.01, false), 100.0);
  EXPECT_LT(rotationalErrorGrowth(0.002, false), 1.01);
}

// --- phases ---

struct SwitchRun {
  double at_switch{0};             // max |Δu| per step in the 40 ms after the switch request
  double max_acceleration_step{0};  // over the whole run
  double max_position_step{0};
};

SwitchRun approachThenContact(double blend_time) {
  InteractionConfig config;
  config.blend_time_s = blend_time;
  ContactSim sim(1e3, config);
  // Start 1 cm short of the surface, approaching it under the impedance, then switch.
  sim.surface_point += 0.01 * sim.normal;
  sim.setpoint.desired_tool.translation() = sim.surface_point;
  sim.setpoint.requested = InteractionPhase::Approach;
  std::vector<JointVector> u, q, around;
  for (int i = 0; i < 500; ++i) {
    if (i == 50) sim.setpoint.requested = InteractionPhase::Contact;
    const auto &out = sim.step();
    if (i >= 40) {
      u.push_back(out.acceleration);
      q.push_back(out.position);
    }
    if (i >= 49 && i < 60) around.push_back(out.acceleration);
  }
  EXPECT_NEAR(sim.normalForce(), 3.5, 0.3);
  return {maxStep(around), maxStep(u), maxStep(q)};
}

TEST(Phases, BlendedSwitchToContactHasNoStep) {
  const SwitchRun blended = approachThenContact(0.4);
  const SwitchRun instant = approachThenContact(0.0);
  std::printf("max |du| per step at the switch: blended %.4f, instant %.4f rad/s^2; whole run blended %.4f\n",
              blended.at_switch, instant.at_switch, blended.max_acceleration_step);
  EXPECT_LT(blended.at_switch, 0.1 * instant.at_switch);
  // The rest is the motion's own jerk (approach impedance, impact on the 1e3 N/m surface).
  EXPECT_LT(blended.max_acceleration_step, 0.1);
  EXPECT_LT(blended.max_position_step, 1e-3);
}

TEST(Phases, RetractRampsTheForceDownThenReleases) {
  ContactSim sim(1e4);
  for (int i = 0; i < 750; ++i) sim.step();
  ASSERT_NEAR(sim.normalForce(), 3.5, 0.05);
  // Steady contact: the airframe carries the arm's weight plus the contact force on the tool.
  const Eigen::Vector3d expected_reaction = model().mass() * Eigen::Vector3d(0, 0, 9.81) + sim.contactForce();
  EXPECT_LT((sim.controller.output().base_reaction.head<3>() - expected_reaction).norm(), 1e-3);
  sim.setpoint.requested = InteractionPhase::Retract;
  // Retract pose: 2 cm back along the approach axis.
  sim.setpoint.desired_tool.translation() -= 0.02 * sim.normal;
  std::vector<JointVector> u;
  double previous_setpoint = 3.5;
  const double dt = sim.controller.config().dt;
  bool released = false;
  for (int i = 0; i < 1500; ++i) {
    const auto &out = sim.step();
    u.push_back(out.acceleration);
    EXPECT_LE(previous_setpoint - out.force_setpoint_n, 2.0 * dt + 1e-12);  // ramps at the release rate
    previous_setpoint = out.force_setpoint_n;
    if (out.force_setpoint_n > 0.0) {
      EXPECT_GT(out.blend, 0.999) << "force control released before F_D reached zero";
    }
    released = released || out.phase == InteractionPhase::Approach;
  }
  EXPECT_TRUE(released);
  EXPECT_EQ(sim.controller.output().phase, InteractionPhase::Approach);
  EXPECT_NEAR(sim.normalForce(), 0.0, 1e-9);
  EXPECT_LT(maxStep(u), 0.05);
  std::printf("retract: max |du| per step %.4f rad/s^2\n", maxStep(u));
  const double back = (sim.model().toolPose(sim.q).translation() - sim.surface_point).dot(sim.normal);
  EXPECT_NEAR(back, -0.02, 2e-3);
}

class ContactLoss : public ::testing::TestWithParam<double> {};

TEST_P(ContactLoss, SurfaceRemovedForceToZeroSmallExcursion) {
  ContactSim sim(GetParam());
  for (int i = 0; i < 1000; ++i) sim.step();
  ASSERT_NEAR(sim.normalForce(), 3.5, 0.05);
  ASSERT_TRUE(sim.controller.output().contact);
  const Eigen::Vector3d at_loss = sim.model().toolPose(sim.q).translation();
  sim.surface_present = false;
  double excursion = 0;
  for (int i = 0; i < 1000; ++i) {
    sim.step();
    excursion = std::max(excursion, (sim.model().toolPose(sim.q).translation() - at_loss).norm());
  }
  const auto &out = sim.controller.output();
  std::printf("k_e %.0e: excursion after contact loss %.2f mm\n", GetParam(), 1e3 * excursion);
  EXPECT_EQ(sim.normalForce(), 0.0);
  EXPECT_NEAR(out.contact_force_n, 0.0, 1e-9);
  EXPECT_FALSE(out.contact);
  EXPECT_TRUE(out.contact_lost);
  EXPECT_EQ(out.phase, InteractionPhase::Approach);
  EXPECT_LE(excursion, 0.02);
  EXPECT_LT(sim.controller.output().velocity.norm(), 1e-3);  // came to rest
}

INSTANTIATE_TEST_SUITE_P(Range, ContactLoss, ::testing::Values(1e2, 1e3, 1e4, 1e5));

// A continuous deadband reads a push t light on its channel: told the deadband, the law restores λ
// above it and presses F_D; not told, it presses F_D + t (SITL: 0.016 N of true − measured, 0.010 of
// it the deadband, before arm_controller passed FTS_DB_F).
TEST(Deadband, TheForceAxisIsRestoredAboveTheDeadband) {
  for (bool told : {true, false}) {
    ContactSim sim(1e4);
    sim.force_deadband = 0.01;
    sim.told_deadband = told;
    for (int i = 0; i < 1500; ++i) sim.step();
    std::printf("deadband 0.01 N, %s: true force %.4f N, lambda %.4f N\n", told ? "told" : "not told", sim.normalForce(),
                sim.controller.output().contact_force_n);
    EXPECT_NEAR(sim.normalForce(), told ? 3.5 : 3.51, 0.002);
  }
}

// A bounce at the first touch (the wall throws the probe back for longer than the 20 ms loss time)
// is touched again within the same Contact request instead of latching a loss: the SITL's 5 m/s
// gust scenario bounced 34 ms at its first touch and then held the whole gust.
struct Bounce {
  int retouches{0};
  bool lost{false};
  InteractionPhase phase{InteractionPhase::Approach};
  double final_force{0.0};
  double travel_after_bounce{0.0};  // largest advance along the approach axis past the bounce [m]
};
Bounce bounceAtTheFirstTouch(double touch_speed, int max_retouches, bool surface_returns) {
  InteractionConfig config;
  config.touch_speed_m_s = touch_speed;
  config.max_retouches = max_retouches;
  ContactSim sim(1e4, config);
  sim.surface_point += 0.001 * sim.normal;  // 1 mm ahead
  int i = 0;
  for (; i < 2000 && sim.controller.output().contact_force_n < 1.0; ++i) sim.step();
  EXPECT_LT(i, 2000) << "never touched";
  sim.surface_present = false;  // thrown back for 40 ms
  for (int k = 0; k < 10; ++k) sim.step();
  const Eigen::Vector3d at_bounce = sim.model().toolPose(sim.q).translation();
  sim.surface_present = surface_returns;
  Bounce b;
  for (int k = 0; k < 1500; ++k) {
    sim.step();
    b.travel_after_bounce = std::max(b.travel_after_bounce, (sim.model().toolPose(sim.q).translation() - at_bounce).dot(sim.normal));
  }
  const InteractionOutput &out = sim.controller.output();
  b.retouches = out.retouches;
  b.lost = out.contact_lost;
  b.phase = out.phase;
  b.final_force = sim.normalForce();
  return b;
}

TEST(Bounce, ABounceAtTheFirstTouchIsTouchedAgain) {
  for (double speed : {0.0, 0.008}) {
    const Bounce b = bounceAtTheFirstTouch(speed, 2, true);
    std::printf("touch speed %.3f m/s: %d re-touch, lost %d, force after 6 s %.3f N\n", speed, b.retouches, b.lost, b.final_force);
    EXPECT_EQ(b.retouches, 1);
    EXPECT_FALSE(b.lost);
    EXPECT_EQ(b.phase, InteractionPhase::Contact);
    EXPECT_NEAR(b.final_force, 3.5, 0.05);
  }
}

TEST(Bounce, WithoutRetouchesTheBounceLatchesTheLoss) {
  const Bounce b = bounceAtTheFirstTouch(0.008, 0, true);
  EXPECT_EQ(b.retouches, 0);
  EXPECT_TRUE(b.lost);
  EXPECT_EQ(b.phase, InteractionPhase::Approach);
}

TEST(Bounce, ASurfaceThatDoesNotComeBackLatchesTheLossWithinTheRetouchTravel) {
  const Bounce b = bounceAtTheFirstTouch(0.008, 2, false);
  std::printf("surface gone at the bounce: advanced %.2f mm past it, lost %d\n", 1e3 * b.travel_after_bounce, b.lost);
  EXPECT_TRUE(b.lost);
  EXPECT_EQ(b.phase, InteractionPhase::Approach);
  EXPECT_LE(b.travel_after_bounce, 0.012);  // retouch_travel_m 1 cm, then the loss holds it
}

// A tool setpoint out of reach (in SITL: a bouncing contact chased while a gust pushed the base
// 6.6 cm away) pulls the arm towards its stretched, singular configuration, where the damped
// pseudo-inverse still gains ~1/(2ρ): the joint commands alternated between their velocity limits
// every cycle and a 900 N reaction estimate flipped the vehicle. The law must stop the arm short
// of it, flag it, come to rest, and leave the bound freely when the setpoint comes back.
TEST(Reach, ASetpointOutOfReachStopsTheArmShortOfTheStretchSingularity) {
  ContactSim sim(1e4);
  sim.surface_present = false;
  sim.setpoint.requested = InteractionPhase::Approach;
  const Pose reachable = sim.setpoint.desired_tool;
  sim.setpoint.desired_tool.translation() += 0.25 * sim.normal;  // the arm reaches about 8 cm further
  const double dt = sim.controller.config().dt;
  const double barrier = sim.controller.config().reach_singular_value;
  double smallest = 1e9;
  int reversals = 0;  // joint velocity sign changes of more than 0.5 rad/s in one step
  JointVector previous = sim.controller.output().velocity;
  bool limited = false;
  for (int i = 0; i < static_cast<int>(6.0 / dt); ++i) {
    const auto &out = sim.step();
    ASSERT_TRUE(out.position.allFinite());
    ASSERT_FALSE(out.hold);
    smallest = std::min(smallest, out.smallest_singular_value);
    for (int j = 0; j < kJoints; ++j) {
      if (out.velocity[j] * previous[j] < 0.0 && std::abs(out.velocity[j] - previous[j]) > 0.5) ++reversals;
    }
    previous = out.velocity;
    limited = limited || out.reach_limited;
  }
  const auto &out = sim.controller.output();
  std::printf("setpoint out of reach: tip %.3f m out, smallest sigma %.4f (barrier %.2f), %d velocity reversals\n",
              (out.tool_pose.translation() - reachable.translation()).dot(sim.normal), smallest, barrier, reversals);
  EXPECT_GE(smallest, 0.8 * barrier);
  EXPECT_EQ(reversals, 0);
  EXPECT_TRUE(limited);
  EXPECT_LT(out.velocity.norm(), 0.05);  // at rest against the bound
  // The setpoint comes back: the arm leaves the bound.
  sim.setpoint.desired_tool = reachable;
  for (int i = 0; i < static_cast<int>(3.0 / dt); ++i) sim.step();
  EXPECT_FALSE(sim.controller.output().reach_limited);
  EXPECT_LT((sim.controller.output().tool_pose.translation() - reachable.translation()).norm(), 0.005);
}

TEST(Contact, TangentialDriftUnderALateralPush) {
  ContactSim sim(1e4);
  for (int i = 0; i < 750; ++i) sim.step();
  const Eigen::Vector3d lateral = sim.setpoint.desired_tool.linear().col(1);
  const Eigen::Vector3d start = sim.model().toolPose(sim.q).translation();
  sim.push = 0.5 * lateral;
  const double dt = sim.controller.config().dt;
  Eigen::Vector3d settled = start;
  double worst_force_error = 0;
  for (int i = 0; i < static_cast<int>(10.0 / dt); ++i) {
    sim.step();
    if (i == static_cast<int>(2.0 / dt)) settled = sim.model().toolPose(sim.q).translation();
    worst_force_error = std::max(worst_force_error, std::abs(sim.normalForce() - 3.5));
  }
  const Eigen::Vector3d end = sim.model().toolPose(sim.q).translation();
  const double deflection = (end - start).dot(lateral);
  const double drift = (end - settled).norm();
  std::printf("lateral 0.5 N: static deflection %.2f mm (impedance 0.5/K_Pa = %.2f mm), drift 2-10 s %.3f mm, "
              "max |F-3.5| %.3f N\n", 1e3 * deflection, 1e3 * 0.5 / 30.0, 1e3 * drift, worst_force_error);
  EXPECT_LE(drift, 0.005);
  EXPECT_GT(deflection, 0.0);  // the impedance yields in the direction of the push
  EXPECT_LT(worst_force_error, 0.1);
}

TEST(Contact, OverForceLatchesAnAbortThatBacksOff) {
  ContactSim sim(1e4);
  for (int i = 0; i < 750; ++i) sim.step();
  ASSERT_FALSE(sim.controller.output().aborted);
  sim.surface_point -= 0.002 * sim.normal;  // the surface jumps 2 mm towards the tool: 20 N more
  sim.step();
  EXPECT_TRUE(sim.controller.output().aborted);
  sim.surface_point += 0.002 * sim.normal;
  for (int i = 0; i < 1500; ++i) sim.step();
  const auto &out = sim.controller.output();
  EXPECT_TRUE(out.aborted);  // latched although the force is back to normal
  EXPECT_EQ(out.phase, InteractionPhase::Approach);
  EXPECT_LT(sim.normalForce(), 0.05);
  sim.controller.clearAbort();
  sim.setpoint.requested = InteractionPhase::Approach;
  sim.step();
  sim.setpoint.requested = InteractionPhase::Contact;  // a new request re-engages
  for (int i = 0; i < 1500; ++i) sim.step();
  EXPECT_NEAR(sim.normalForce(), 3.5, 0.05);
}

// --- inputs, gains, signs ---

// Backing off (the home pose, a retract) with an F/T bias: yielding to the whole measured wrench,
// the soft approach impedance (30 N/m) follows a phantom pull centimetres off the pose, into the
// wall (a +5 N bias jump had the arm hammer it at up to 94 N after the abort). Backing off it
// ignores the pull and still gives way to the wall pushing the probe back.
TEST(Inputs, BackingOffNeverYieldsToAPull) {
  auto excursion = [](bool back_off_only, const Eigen::Vector3d &phantom_in_axes) {
    ContactSim sim(1e4);
    sim.surface_present = false;
    sim.setpoint.requested = InteractionPhase::Approach;
    sim.setpoint.back_off_only = back_off_only;
    const Eigen::Matrix3d axes = model().toolPose(sim.q).linear();  // x = probe axis, towards the wall
    sim.push = axes * phantom_in_axes;                            // environment on tool
    const Eigen::Vector3d start = model().toolPose(sim.q).translation();
    Eigen::Vector3d worst = Eigen::Vector3d::Zero();
    for (int i = 0; i < 2000; ++i) {  // 8 s at 250 Hz
      sim.step();
      const Eigen::Vector3d d = axes.transpose() * (model().toolPose(sim.q).translation() - start);
      for (int k = 0; k < 3; ++k) worst[k] = std::abs(d[k]) > std::abs(worst[k]) ? d[k] : worst[k];
    }
    return worst;
  };
  const Eigen::Vector3d pull(5.0, 0.0, 0.0), side(0.0, 5.0, 0.0), push_back(-5.0, 0.0, 0.0);
  EXPECT_GT(excursion(false, pull).x(), 0.05) << "the contact impedance follows what it measures";
  EXPECT_LT(excursion(true, pull).norm(), 1e-3) << "a pull must not draw the probe forward";
  EXPECT_LT(std::abs(excursion(true, side).x()), 0.01) << "a side force is yielded to, sideways";
  EXPECT_LT(excursion(true, push_back).x(), -0.05) << "the wall pushing the probe back is given way to";
}

TEST(Inputs, NonFiniteOrInvalidWrenchHoldsTheCommand) {
  ContactSim sim(1e4);
  for (int i = 0; i < 300; ++i) sim.step();
  const JointVector before = sim.controller.output().position;
  InteractionInput in;
  in.ft_valid = true;
  in.ft_wrench = sim.ftWrench();
  in.ft_wrench[2] = std::numeric_limits<double>::quiet_NaN();
  const InteractionOutput &out = sim.controller.update(sim.setpoint, in);
  EXPECT_TRUE(out.hold);
  EXPECT_EQ(out.position, before);
  EXPECT_TRUE(out.velocity.isZero(0.0));
  in.ft_wrench = sim.ftWrench();
  in.ft_valid = false;  // stale / saturated from the F/T processing
  EXPECT_TRUE(sim.controller.update(sim.setpoint, in).hold);
  EXPECT_EQ(sim.controller.output().position, before);
  InteractionSetpoint bad = sim.setpoint;
  bad.desired_tool.translation().x() = std::numeric_limits<double>::infinity();
  in.ft_valid = true;
  EXPECT_TRUE(sim.controller.update(bad, in).hold);
  bad = sim.setpoint;
  bad.desired_force_n = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(sim.controller.update(bad, in).hold);
  // Recovers without a jump.
  const auto &resumed = sim.step();
  EXPECT_FALSE(resumed.hold);
  EXPECT_LT((resumed.position - before).cwiseAbs().maxCoeff(), 1e-3);
  InteractionController fresh(model(), InteractionConfig{});
  EXPECT_TRUE(fresh.update(sim.setpoint, in).hold);  // never reset: never moves
}

TEST(Inputs, InvalidConfigIsRefusedLoudly) {
  InteractionController controller(model(), InteractionConfig{});
  InteractionConfig bad;
  bad.impedance_mass[3] = 0.0;
  EXPECT_FALSE(controller.setConfig(bad).ok());
  bad = InteractionConfig{};
  bad.force_rate_cutoff_hz = 1000.0;  // above Nyquist at 250 Hz
  EXPECT_FALSE(controller.setConfig(bad).ok());
  bad = InteractionConfig{};
  bad.stiffness_initial_n_m = 1e9;
  EXPECT_FALSE(controller.setConfig(bad).ok());
  EXPECT_EQ(controller.config().impedance_mass[3], 0.001);
  EXPECT_TRUE(validate(InteractionConfig{}).ok());
}

double lateralGainChangeStep(double filter_time) {
  InteractionConfig config;
  config.gain_filter_time_s = filter_time;
  ContactSim sim(1e4, config);
  const Eigen::Vector3d lateral = sim.setpoint.desired_tool.linear().col(1);
  sim.push = 0.5 * lateral;
  for (int i = 0; i < 1000; ++i) sim.step();
  const double deflection_before = (sim.model().toolPose(sim.q).translation() - sim.surface_point).dot(lateral);
  InteractionConfig stiffer = config;
  stiffer.impedance_stiffness << 30, 60, 60, 0.2, 0.2, 0.2;
  stiffer.force_gain_p = 0.3;
  EXPECT_TRUE(sim.controller.setConfig(stiffer).ok());
  std::vector<JointVector> u;
  for (int i = 0; i < 1000; ++i) u.push_back(sim.step().acceleration);
  const Eigen::Vector3d tip = sim.model().toolPose(sim.q).translation();
  EXPECT_LT((tip - sim.surface_point).dot(lateral), 0.75 * deflection_before);  // new stiffness in effect
  EXPECT_NEAR(sim.normalForce(), 3.5, 0.05);
  return maxStep(u);
}

TEST(Gains, LiveGainChangeCausesNoStep) {
  const double filtered = lateralGainChangeStep(0.2);
  const double immediate = lateralGainChangeStep(0.0);
  std::printf("max |du| per step after a gain change: filtered %.4f, immediate %.4f rad/s^2\n", filtered, immediate);
  EXPECT_LT(filtered, 0.1 * immediate);
}

TEST(Signs, PressingTheProbeIsAPositiveContactForce) {
  // The environment pushes the tool back along -x of the probe: F/T reads F_x < 0, the
  // controller's contact force λ is +3 N, its F_ext (tool on environment) +3 N along task x.
  InteractionController controller(model(), InteractionConfig{});
  controller.reset(workingPose());
  InteractionSetpoint sp;
  sp.desired_tool = model().toolPose(workingPose());
  InteractionInput in;
  in.ft_valid = true;
  in.ft_wrench << -3.0, 0, 0, 0, 0, 0;
  const auto &out = controller.update(sp, in);
  EXPECT_NEAR(out.contact_force_n, 3.0, 1e-9);
  EXPECT_NEAR(out.contact_wrench_task[0], 3.0, 1e-9);
  // Approach impedance yields: the tool is pushed back (accelerates along -x).
  const Vector6 a = model().jacobian(workingPose()) * out.acceleration;
  EXPECT_LT(sp.desired_tool.linear().col(0).dot(a.head<3>()), 0.0);
}

TEST(Limits, JointPositionAndVelocityLimitsHold) {
  ContactSim sim(0.0);
  sim.surface_present = false;
  sim.setpoint.requested = InteractionPhase::Approach;
  sim.setpoint.desired_tool.translation() += Eigen::Vector3d(-0.2, 0.5, -0.4);  // out of reach
  const JointLimits &l = model().limits();
  for (int i = 0; i < 2500; ++i) {
    const auto &out = sim.step();
    for (int j = 0; j < kJoints; ++j) {
      ASSERT_LE(out.position[j], l.upper[j] - 0.02 + 1e-12);
      ASSERT_GE(out.position[j], l.lower[j] + 0.02 - 1e-12);
      ASSERT_LE(std::abs(out.velocity[j]), l.velocity[j] + 1e-12);
    }
    ASSERT_TRUE(out.position.allFinite());
  }
}

TEST(Allocation, ControllerStepDoesNotAllocate) {
  ContactSim sim(1e4);
  sim.step();
  const std::size_t before = test::allocations();
  for (int i = 0; i < 100; ++i) sim.step();
  EXPECT_EQ(test::allocations(), before);
}

}  // namespace
}  // namespace omnindt::arm
