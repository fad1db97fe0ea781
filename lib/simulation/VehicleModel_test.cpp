#include "simulation/VehicleModel.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace omnindt::sim {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

VehicleParams airborneParams() {
  VehicleParams p = makeReferenceOcta();
  p.ground.enabled = false;
  return p;
}

double hoverSpeed(const VehicleParams& p) {
  return std::sqrt(p.mass_kg * p.gravity_m_s2 / (kRotorCount * p.rotors[0].thrust_coefficient));
}

ActuatorCommand uniformMotors(double u) {
  ActuatorCommand c;
  c.motors.fill(u);
  return c;
}

bool stateFinite(const VehicleTruth& t) {
  return t.body.position_m.allFinite() && t.body.velocity_m_s.allFinite() && t.body.attitude.coeffs().allFinite() &&
         t.body.angular_velocity_rad_s.allFinite() && t.acceleration_ned_m_s2.allFinite();
}

double lowestFootZ(const VehicleModel& sim) {
  double z = -1e9;
  const GroundParams& g = sim.params().ground;
  for (int i = 0; i < g.gear_count; ++i) {
    z = std::max(z, (sim.truth().body.position_m + sim.truth().body.attitude * g.gear_points_m[i]).z());
  }
  return z;
}

TEST(VehicleModel, ReferenceParamsValidateAndMatchDesign) {
  const VehicleParams p = makeReferenceOcta();
  EXPECT_TRUE(validate(p).ok());
  EXPECT_NEAR(p.rotors[0].position_m.x(), 0.35, 1e-12);
  EXPECT_NEAR(p.rotors[0].position_m.y(), 0.35, 1e-12);
  EXPECT_NEAR(p.rotors[0].position_m.z(), -0.05, 1e-12);
  EXPECT_NEAR(p.rotors[1].position_m.z(), 0.05, 1e-12);
  int spin_sum = 0;
  for (const RotorParams& r : p.rotors) spin_sum += r.spin_direction;
  EXPECT_EQ(spin_sum, 0);
  VehicleParams bad = p;
  bad.mass_kg = kNaN;
  EXPECT_EQ(validate(bad).error(), "mass_kg must be finite and > 0");
  EXPECT_THROW(VehicleModel{bad}, std::invalid_argument);
}

TEST(VehicleModel, HoverEquilibriumDriftsLessThanOneMillimetrePerSecond) {
  const VehicleParams p = airborneParams();
  VehicleModel sim(p);
  RigidBodyState s0;
  s0.position_m = {1.0, 2.0, -10.0};
  sim.reset(s0);
  const double w = hoverSpeed(p);
  std::array<double, kRotorCount> speeds;
  speeds.fill(w);
  sim.setRotorSpeeds(speeds);
  const ActuatorCommand cmd = uniformMotors(w / p.rotors[0].max_speed_rad_s);
  for (int k = 0; k < 1000; ++k) sim.step(cmd);
  EXPECT_EQ(sim.timeUs(), 1'000'000u);
  EXPECT_LT((sim.truth().body.position_m - s0.position_m).norm(), 1e-3);
  EXPECT_LT(sim.truth().body.attitude.angularDistance(Eigen::Quaterniond::Identity()), 1e-6);
  EXPECT_NEAR(sim.truth().specific_force_body_m_s2.z(), -p.gravity_m_s2, 1e-6);
  // 10 % less thrust must visibly sink, so the check above is not vacuous.
  sim.reset(s0);
  speeds.fill(w * std::sqrt(0.9));
  sim.setRotorSpeeds(speeds);
  const ActuatorCommand low = uniformMotors(w * std::sqrt(0.9) / p.rotors[0].max_speed_rad_s);
  for (int k = 0; k < 1000; ++k) sim.step(low);
  EXPECT_GT(sim.truth().body.position_m.z() - s0.position_m.z(), 0.3);
}

TEST(VehicleModel, FreeFallMatchesHalfGTSquared) {
  VehicleParams p = airborneParams();
  p.drag = DragParams{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  VehicleModel sim(p);
  RigidBodyState s0;
  s0.position_m = {0.0, 0.0, -100.0};
  sim.reset(s0);
  const ActuatorCommand off;  // NaN motors
  for (int k = 0; k < 2000; ++k) sim.step(off);
  const double t = 2.0;
  EXPECT_NEAR(sim.truth().body.position_m.z(), -100.0 + 0.5 * p.gravity_m_s2 * t * t, 1e-9);
  EXPECT_NEAR(sim.truth().body.velocity_m_s.z(), p.gravity_m_s2 * t, 1e-9);
  EXPECT_LT(sim.truth().specific_force_body_m_s2.norm(), 1e-9);  // weightless
}

TEST(VehicleModel, MotorLagReaches63PercentAtTauUpAndDecaysWithTauDown) {
  VehicleParams p = airborneParams();
  p.step_us = 500;  // τ_up = 25 steps, τ_down = 50 steps exactly
  VehicleModel sim(p);
  const double w_max = p.rotors[0].max_speed_rad_s;
  for (int k = 0; k < 25; ++k) sim.step(uniformMotors(1.0));
  EXPECT_NEAR(sim.truth().rotor_speed_rad_s[3] / w_max, 1.0 - std::exp(-1.0), 1e-9);
  std::array<double, kRotorCount> full;
  full.fill(w_max);
  sim.setRotorSpeeds(full);
  for (int k = 0; k < 25; ++k) sim.step(uniformMotors(0.0));
  // Spin-down uses τ_down: after τ_up of time only exp(-0.5) has decayed, not exp(-1).
  EXPECT_NEAR(sim.truth().rotor_speed_rad_s[3] / w_max, std::exp(-0.5), 1e-9);
  for (int k = 0; k < 25; ++k) sim.step(uniformMotors(0.0));
  EXPECT_NEAR(sim.truth().rotor_speed_rad_s[3] / w_max, std::exp(-1.0), 1e-9);
  // Commands beyond [0, 1] are clamped.
  for (int k = 0; k < 400; ++k) sim.step(uniformMotors(7.0));
  EXPECT_LE(sim.truth().rotor_speed_rad_s[0], w_max);
  EXPECT_NEAR(sim.truth().rotor_speed_rad_s[0], w_max, 1e-3);
}

TEST(VehicleModel, ThrustLinearMappingGivesThrustProportionalToCommand) {
  VehicleParams p = airborneParams();
  p.motor_mapping = MotorCommandMapping::kThrustLinear;
  VehicleModel sim(p);
  for (int k = 0; k < 500; ++k) sim.step(uniformMotors(0.25));
  EXPECT_NEAR(sim.truth().rotor_thrust_n[2], 0.25 * 9.84e-6 * 1100.0 * 1100.0, 1e-6);
  p.motor_mapping = MotorCommandMapping::kSpeedLinear;
  VehicleModel lin(p);
  for (int k = 0; k < 500; ++k) lin.step(uniformMotors(0.25));
  EXPECT_NEAR(lin.truth().rotor_speed_rad_s[2], 0.25 * 1100.0, 1e-6);
}

TEST(VehicleModel, FrictionHoldsBelowMuNAndSlidesAbove) {
  VehicleModel sim(makeReferenceOcta());
  sim.reset(sim.restingState());
  ExternalWrench push;
  push.force_n = {20.0, 0.0, 0.0};  // μ m g = 0.8 · 62.8 = 50 N: held (creeps)
  push.point_body_m = {0.0, 0.0, 0.25};  // at gear height: no tipping moment
  ASSERT_TRUE(sim.setExternalWrench(0, push));
  for (int k = 0; k < 2000; ++k) sim.step(ActuatorCommand{});
  // Regularised Coulomb: creep speed ≈ F / (4 · friction_damping) = 20 / 2400 m/s.
  EXPECT_NEAR(sim.truth().body.velocity_m_s.x(), 20.0 / 2400.0, 1e-3);
  push.force_n = {80.0, 0.0, 0.0};  // beyond μ m g: slides with a = (80 - μ m g - drag) / m
  ASSERT_TRUE(sim.setExternalWrench(0, push));
  for (int k = 0; k < 200; ++k) sim.step(ActuatorCommand{});
  const double v = sim.truth().body.velocity_m_s.x();
  const double drag = 0.25 * v + 0.15 * v * v;
  EXPECT_GT(v, 0.5);
  EXPECT_NEAR(sim.truth().acceleration_ned_m_s2.x(), (80.0 - 0.8 * 6.4 * 9.80665 - drag) / 6.4, 5e-3);
  EXPECT_EQ(sim.truth().gear_contacts, 4);
}

TEST(VehicleModel, ServoRateLimitAndRangeClamp) {
  VehicleParams p = airborneParams();
  p.units[1].servo_max_rad = 2.5;  // commands map beyond the mechanical range
  VehicleModel sim(p);
  ActuatorCommand cmd = uniformMotors(kNaN);
  cmd.servos = {1.0, 1.0, -1.0, 0.5};
  double prev = 0.0;
  double max_rate = 0.0;
  double max_angle_1 = 0.0;
  for (int k = 0; k < 3000; ++k) {
    sim.step(cmd);
    const double a = sim.truth().tilt_angle_rad[1];
    max_rate = std::max(max_rate, std::abs(a - prev) / 1e-3);
    max_angle_1 = std::max(max_angle_1, a);
    prev = a;
    if (k == 499) {
      // 0.5 s at π rad/s at most: π/2; the first-order part alone would be nearly there.
      EXPECT_LE(sim.truth().tilt_angle_rad[0], 0.5 * std::numbers::pi + 1e-9);
      EXPECT_GT(sim.truth().tilt_angle_rad[0], 0.5 * std::numbers::pi - 0.05);
    }
  }
  EXPECT_LE(max_rate, std::numbers::pi * (1.0 + 1e-9));
  EXPECT_GT(max_rate, 0.99 * std::numbers::pi);  // it is rate-limited, not merely slow
  EXPECT_NEAR(sim.truth().tilt_angle_rad[0], 2.0, 1e-6);
  EXPECT_NEAR(sim.truth().tilt_angle_rad[1], 2.0, 1e-6);  // clamped, command asked 2.5
  EXPECT_LE(max_angle_1, 2.0);
  EXPECT_NEAR(sim.truth().tilt_angle_rad[2], -2.0, 1e-6);
  EXPECT_NEAR(sim.truth().tilt_angle_rad[3], 1.0, 1e-6);  // 0.5 over [-2, 2]
  // Non-finite servo command: target held, counted.
  cmd.servos[3] = kNaN;
  for (int k = 0; k < 100; ++k) sim.step(cmd);
  EXPECT_NEAR(sim.truth().tilt_angle_rad[3], 1.0, 1e-6);
  EXPECT_EQ(sim.rejections().servo_command, 100u);
}

TEST(VehicleModel, TiltedUnitProducesLateralForceKfOmegaSquaredSinAlpha) {
  const VehicleParams p = airborneParams();
  const VehicleModel sim(p);
  const double w = 800.0;
  const double alpha = 0.4;
  std::array<double, kRotorCount> speeds{};
  speeds[0] = speeds[1] = w;  // arm 0 (front-right, 45°) only
  std::array<double, kTiltUnitCount> tilt{alpha, 0.0, 0.0, 0.0};
  const BodyWrench wr = sim.rotorWrench(speeds, tilt);
  // Hand computation: a = (1, 1, 0)/√2, a × (-Z) = (-1, 1, 0)/√2; two rotors.
  const double f = 2.0 * 9.84e-6 * w * w;
  const double s = std::sqrt(0.5);
  EXPECT_NEAR(wr.force_n.x(), -f * std::sin(alpha) * s, 1e-9);
  EXPECT_NEAR(wr.force_n.y(), f * std::sin(alpha) * s, 1e-9);
  EXPECT_NEAR(wr.force_n.z(), -f * std::cos(alpha), 1e-9);
  // Positive tilt on the front-right arm pushes tangentially in +yaw: yaw torque = r_arm · F_l.
  EXPECT_NEAR(wr.torque_nm.z(), 0.35 * std::sqrt(2.0) * f * std::sin(alpha), 1e-9);
}

TEST(VehicleModel, CoaxialPairDragTorquesCancel) {
  const VehicleParams p = airborneParams();
  const VehicleModel sim(p);
  const double w = 900.0;
  const double alpha = -0.7;
  const std::array<double, kTiltUnitCount> tilt{alpha, 0.0, 0.0, 0.0};
  const Eigen::Vector3d dir = Eigen::AngleAxisd(alpha, Eigen::Vector3d(1, 1, 0).normalized()) * Eigen::Vector3d(0, 0, -1);
  const double thrust = 9.84e-6 * w * w;
  std::array<double, kRotorCount> one{};
  one[0] = w;  // upper rotor alone: drag torque -spin k_m T along the thrust direction
  const BodyWrench single = sim.rotorWrench(one, tilt);
  EXPECT_NEAR(single.torque_nm.dot(dir), -p.rotors[0].spin_direction * 0.016 * thrust, 1e-9);
  std::array<double, kRotorCount> pair{};
  pair[0] = pair[1] = w;
  const BodyWrench both = sim.rotorWrench(pair, tilt);
  EXPECT_NEAR(both.torque_nm.dot(dir), 0.0, 1e-9);
  // At α = 0 the single upper rotor of arm 0 (spin +1) yaws the body positively (+Z FRD).
  one[0] = w;
  EXPECT_GT(sim.rotorWrench(one, {}).torque_nm.z(), 0.0);
}

TEST(VehicleModel, RestsOnGearWithoutDrift) {
  VehicleModel sim(makeReferenceOcta());
  const RigidBodyState rest = sim.restingState(0.0, 0.0, 0.3);
  sim.reset(rest);
  const ActuatorCommand off;
  double max_speed = 0.0;
  for (int k = 0; k < 5000; ++k) {
    sim.step(off);
    max_speed = std::max(max_speed, sim.truth().body.velocity_m_s.norm());
  }
  EXPECT_LT(max_speed, 1e-3);
  EXPECT_LT((sim.truth().body.position_m - rest.position_m).norm(), 1e-4);
  EXPECT_NEAR(sim.truth().body.position_m.z(), -0.25, 1e-3);  // gear height
  EXPECT_EQ(sim.truth().gear_contacts, 4);
  EXPECT_NEAR(sim.truth().ground_force_ned_n.z(), -6.4 * 9.80665, 1e-3);
  // The accelerometer at rest reads the ground reaction: (0, 0, -g) in FRD.
  EXPECT_LT((sim.truth().specific_force_body_m_s2 - Eigen::Vector3d(0, 0, -9.80665)).norm(), 1e-3);
}

TEST(VehicleModel, DropFromOneMetreDoesNotTunnelOrBounce) {
  VehicleModel sim(makeReferenceOcta());
  RigidBodyState s = sim.restingState();
  const double rest_z = s.position_m.z();
  s.position_m.z() -= 1.0;
  sim.reset(s);
  const ActuatorCommand off;
  double max_depth = 0.0;
  bool touched = false;
  double max_rebound = 0.0;
  for (int k = 0; k < 4000; ++k) {
    sim.step(off);
    const double foot = lowestFootZ(sim);
    max_depth = std::max(max_depth, foot);
    touched = touched || foot > 0.0;
    if (touched) max_rebound = std::max(max_rebound, -foot);
    ASSERT_TRUE(stateFinite(sim.truth()));
  }
  EXPECT_TRUE(touched);
  EXPECT_LT(max_depth, 0.03);     // 4.4 m/s impact: a couple of cm of gear compression at most
  EXPECT_LT(max_rebound, 1e-3);   // never leaves the ground again
  EXPECT_NEAR(sim.truth().body.position_m.z(), rest_z, 1e-4);
  EXPECT_LT(sim.truth().body.velocity_m_s.norm(), 1e-3);
}

TEST(VehicleModel, TouchdownAtOneMetrePerSecondSettles) {
  VehicleModel sim(makeReferenceOcta());
  RigidBodyState s = sim.restingState();
  const double rest_z = s.position_m.z();
  s.position_m.z() -= 0.01;
  s.velocity_m_s = {0.3, 0.0, 1.0};  // with some sideways speed: friction must stop it
  sim.reset(s);
  const ActuatorCommand off;
  double max_rebound = 0.0;
  bool touched = false;
  for (int k = 0; k < 1000; ++k) {
    sim.step(off);
    touched = touched || lowestFootZ(sim) > 0.0;
    if (touched) max_rebound = std::max(max_rebound, -lowestFootZ(sim));
  }
  EXPECT_LT(max_rebound, 1e-3);
  EXPECT_NEAR(sim.truth().body.position_m.z(), rest_z, 2e-4);
  EXPECT_LT(sim.truth().body.velocity_m_s.norm(), 1e-3);
  EXPECT_LT(sim.truth().body.angular_velocity_rad_s.norm(), 1e-2);
}

TEST(VehicleModel, TakesOffFromTheGround) {
  VehicleModel sim(makeReferenceOcta());
  const RigidBodyState rest = sim.restingState();
  sim.reset(rest);
  for (int k = 0; k < 2000; ++k) sim.step(uniformMotors(0.9));
  EXPECT_EQ(sim.truth().gear_contacts, 0);
  EXPECT_LT(sim.truth().body.position_m.z(), rest.position_m.z() - 1.0);
  EXPECT_LT(std::abs(sim.truth().body.position_m.x()) + std::abs(sim.truth().body.position_m.y()), 1e-6);
}

TEST(VehicleModel, NaNMotorCommandStopsRotorWithoutNaNState) {
  const VehicleParams p = airborneParams();
  VehicleModel sim(p);
  std::array<double, kRotorCount> speeds;
  speeds.fill(hoverSpeed(p));
  sim.setRotorSpeeds(speeds);
  ActuatorCommand cmd = uniformMotors(hoverSpeed(p) / 1100.0);
  cmd.motors[5] = kNaN;
  cmd.motors[6] = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 500; ++k) {
    sim.step(cmd);
    ASSERT_TRUE(stateFinite(sim.truth()));
  }
  EXPECT_LT(sim.truth().rotor_speed_rad_s[5], 1e-3 * hoverSpeed(p));
  EXPECT_LT(sim.truth().rotor_speed_rad_s[6], 1e-3 * hoverSpeed(p));
  EXPECT_GT(sim.truth().rotor_speed_rad_s[4], 0.99 * hoverSpeed(p));
  EXPECT_EQ(sim.rejections().motor_command, 500u);
}

TEST(VehicleModel, ExternalWrenchAtBodyPointAndNonFiniteRejected) {
  VehicleParams p = airborneParams();
  p.gravity_m_s2 = 0.0;
  p.drag = DragParams{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  VehicleModel sim(p);
  RigidBodyState s0;
  s0.attitude = Eigen::AngleAxisd(0.5 * std::numbers::pi, Eigen::Vector3d::UnitZ());  // yawed 90°
  sim.reset(s0);
  ExternalWrench w;
  w.force_n = {0.0, 6.4, 0.0};       // world east
  w.point_body_m = {0.5, 0.0, 0.0};  // front of the body, which points east
  w.frame = WrenchFrame::kWorld;
  ASSERT_TRUE(sim.setExternalWrench(0, w));
  sim.step(ActuatorCommand{});
  // Force along the lever: no torque, 1 m/s² east.
  EXPECT_NEAR(sim.truth().acceleration_ned_m_s2.y(), 1.0, 1e-9);
  EXPECT_LT(sim.truth().angular_acceleration_rad_s2.norm(), 1e-9);
  // Body-frame force to the right at the nose: yaw torque 0.5 · 2.9 = 1.45 N·m -> 5 rad/s².
  ExternalWrench b;
  b.force_n = {0.0, 2.9, 0.0};
  b.point_body_m = {0.5, 0.0, 0.0};
  b.frame = WrenchFrame::kBody;
  ASSERT_TRUE(sim.setExternalWrench(0, b));
  sim.step(ActuatorCommand{});
  EXPECT_NEAR(sim.truth().angular_acceleration_rad_s2.z(), 0.5 * 2.9 / 0.35, 1e-6);
  const Eigen::Vector3d acc_before = sim.truth().angular_acceleration_rad_s2;
  ExternalWrench bad = b;
  bad.force_n.x() = kNaN;
  EXPECT_FALSE(sim.setExternalWrench(0, bad));
  bad = b;
  bad.torque_nm.z() = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(sim.setExternalWrench(1, bad));
  EXPECT_FALSE(sim.setExternalWrench(kMaxExternalWrenches, b));
  EXPECT_EQ(sim.rejections().external_wrench, 3u);
  sim.step(ActuatorCommand{});
  EXPECT_TRUE(stateFinite(sim.truth()));
  EXPECT_LT((sim.truth().angular_acceleration_rad_s2 - acc_before).norm(), 1e-3);  // previous kept
  sim.clearExternalWrench(0);
  sim.step(ActuatorCommand{});
  EXPECT_LT(sim.truth().angular_acceleration_rad_s2.norm(), 1e-9);
}

TEST(VehicleModel, AttachedMassMovesCentreOfMassAndAddsGravityTorque) {
  VehicleParams p = airborneParams();
  p.drag = DragParams{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  VehicleModel sim(p);
  RigidBodyState s0;
  s0.position_m.z() = -50.0;
  sim.reset(s0);
  const double m_arm = 1.5;
  const double cx = 0.4;
  ASSERT_TRUE(sim.setAttachedBody(0, AttachedBody{m_arm, {cx, 0.0, 0.0}, Eigen::Matrix3d::Zero()}));
  // Free fall: a uniform field exerts no torque about the CoM, whatever the offset.
  sim.step(ActuatorCommand{});
  EXPECT_NEAR(sim.truth().mass.mass_kg, 7.9, 1e-12);
  EXPECT_NEAR(sim.truth().mass.com_m.x(), m_arm * cx / 7.9, 1e-12);
  EXPECT_LT(sim.truth().angular_acceleration_rad_s2.norm(), 1e-9);
  EXPECT_NEAR(sim.truth().acceleration_ned_m_s2.z(), 9.80665, 1e-9);
  // Thrust = total weight through O: the weight at the CoM ahead of O pitches the nose down
  // with ω̇_y = -c_x M g / I_c,yy (torque about the CoM, parallel-axis inertia).
  sim.reset(s0);
  const double mass = 7.9;
  const double w = std::sqrt(mass * 9.80665 / (8 * 9.84e-6));
  std::array<double, kRotorCount> speeds;
  speeds.fill(w);
  sim.setRotorSpeeds(speeds);
  const double c = m_arm * cx / mass;
  const double i_o_yy = 0.29 + m_arm * cx * cx;
  const double i_c_yy = i_o_yy - mass * c * c;
  EXPECT_NEAR(sim.truth().angular_acceleration_rad_s2.y(), -c * mass * 9.80665 / i_c_yy, 1e-9);
  EXPECT_NEAR(sim.truth().angular_acceleration_rad_s2.x(), 0.0, 1e-12);
  EXPECT_FALSE(sim.setAttachedBody(1, AttachedBody{-1.0, {0, 0, 0}, Eigen::Matrix3d::Zero()}));
  EXPECT_FALSE(sim.setAttachedBody(1, AttachedBody{1.0, {kNaN, 0, 0}, Eigen::Matrix3d::Zero()}));
  EXPECT_EQ(sim.rejections().attached_body, 2u);
  sim.clearAttachedBody(0);
  sim.step(ActuatorCommand{});
  EXPECT_NEAR(sim.truth().mass.mass_kg, 6.4, 1e-12);
}

}  // namespace
}  // namespace omnindt::sim
