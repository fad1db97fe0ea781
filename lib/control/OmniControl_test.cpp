#include "control/OmniControl.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace omnindt::control;

namespace {

// A rigid body with ideal actuators, integrated in the test: enough to show the cascade's
// closed-loop behaviour without the rest of the stack.
struct Body {
  VehicleProperties v{};
  Eigen::Vector3d p{Eigen::Vector3d::Zero()}, vel{Eigen::Vector3d::Zero()}, w{Eigen::Vector3d::Zero()};
  Eigen::Quaterniond q{Eigen::Quaterniond::Identity()};
  Eigen::Vector3d acc{Eigen::Vector3d::Zero()}, wdot{Eigen::Vector3d::Zero()};
  void step(const Output &o, const Eigen::Vector3d &disturbance_world, double dt) {
    const Eigen::Matrix3d R = q.toRotationMatrix();
    acc = (R * o.force_body + disturbance_world) / v.mass_kg + Eigen::Vector3d(0, 0, v.gravity);
    vel += acc * dt;
    p += vel * dt;
    const Eigen::Vector3d J = v.inertia_kg_m2;
    wdot = (o.torque_body - w.cross(J.cwiseProduct(w))).cwiseQuotient(J);
    w += wdot * dt;
    const Eigen::Vector3d dtheta = w * dt;
    if (dtheta.norm() > 0) q = q * Eigen::Quaterniond(Eigen::AngleAxisd(dtheta.norm(), dtheta.normalized()));
    q.normalize();
  }
  VehicleEstimate estimate() const {
    VehicleEstimate e;
    e.position = p;
    e.velocity = vel;
    e.angular_acceleration = wdot;  // an ideal sensor pipeline
    e.attitude = q;
    e.angular_velocity = w;
    return e;
  }
};

Setpoint holdAt(const Eigen::Vector3d &p, const Eigen::Quaterniond &q = Eigen::Quaterniond::Identity()) {
  Setpoint sp;
  sp.position = p;
  sp.attitude = q;
  return sp;
}

const Eigen::Matrix<double, 6, 1> kNoUnallocated = Eigen::Matrix<double, 6, 1>::Zero();
constexpr double kDt = 0.002;

}  // namespace

TEST(OmniControl, HoverForceIsWeightAndTorqueZeroAtEquilibrium) {
  OmniController c;
  Output o;
  Body b;
  ASSERT_TRUE(c.update(b.estimate(), holdAt(Eigen::Vector3d::Zero()), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                       kNoUnallocated, kDt, o));
  EXPECT_NEAR(o.force_body.z(), -6.4 * 9.81, 1e-9);
  EXPECT_NEAR(o.force_body.head<2>().norm(), 0.0, 1e-12);
  EXPECT_NEAR(o.torque_body.norm(), 0.0, 1e-12);
}

TEST(OmniControl, StepInPositionConvergesWithoutLargeOvershoot) {
  OmniController c;
  Body b;
  Output o;
  const Eigen::Vector3d target(3.0, -1.0, -1.5);
  double max_x = 0;
  for (int i = 0; i < 5000; ++i) {  // 10 s
    ASSERT_TRUE(c.update(b.estimate(), holdAt(target), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), kNoUnallocated, kDt, o));
    b.step(o, Eigen::Vector3d::Zero(), kDt);
    max_x = std::max(max_x, b.p.x());
  }
  EXPECT_NEAR((b.p - target).norm(), 0.0, 0.01);
  EXPECT_LT(max_x, 3.0 * 1.1);  // <= 10 % overshoot
}

TEST(OmniControl, HoldsPositionWhilePitchedTwentyDegrees) {
  OmniController c;
  Body b;
  Output o;
  const Eigen::Quaterniond pitched(Eigen::AngleAxisd(20.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()));
  for (int i = 0; i < 5000; ++i) {
    ASSERT_TRUE(c.update(b.estimate(), holdAt(Eigen::Vector3d::Zero(), pitched), Eigen::Vector3d::Zero(),
                         Eigen::Vector3d::Zero(), kNoUnallocated, kDt, o));
    b.step(o, Eigen::Vector3d::Zero(), kDt);
  }
  EXPECT_LT(b.p.norm(), 0.005);
  EXPECT_LT(b.q.angularDistance(pitched), 1e-3);
  // Nose up, the body x axis points partly up: the weight is carried partly along +x body, so
  // the thrust stays vertical in the world while the body is pitched.
  EXPECT_NEAR(o.force_body.x(), 6.4 * 9.81 * std::sin(20.0 * M_PI / 180.0), 0.05);
  EXPECT_NEAR(o.force_body.z(), -6.4 * 9.81 * std::cos(20.0 * M_PI / 180.0), 0.05);
}

TEST(OmniControl, LateralDisturbanceIsRejectedWithTheBodyLevel) {
  OmniController c;
  Body b;
  Output o;
  const Eigen::Vector3d push(0.0, 10.0, 0.0);  // 10 N sideways, world
  for (int i = 0; i < 10000; ++i) {
    ASSERT_TRUE(c.update(b.estimate(), holdAt(Eigen::Vector3d::Zero()), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                         kNoUnallocated, kDt, o));
    b.step(o, push, kDt);
  }
  EXPECT_LT(b.p.norm(), 0.01);                    // integrator takes the steady push
  EXPECT_NEAR(o.force_body.y(), -10.0, 0.2);      // by pushing back sideways...
  EXPECT_LT(b.q.angularDistance(Eigen::Quaterniond::Identity()), 1e-3);  // ...not by tilting
}

TEST(OmniControl, FeedForwardCancelsAKnownExternalForceWithoutIntegrator) {
  OmniController c;
  Body b;
  Output o;
  const Eigen::Vector3d push_body(-3.5, 0.0, 0.0);  // the arm's reaction while it pushes forward
  for (int i = 0; i < 2000; ++i) {
    ASSERT_TRUE(c.update(b.estimate(), holdAt(Eigen::Vector3d::Zero()), push_body, Eigen::Vector3d::Zero(),
                         kNoUnallocated, kDt, o));
    b.step(o, b.q * push_body, kDt);
  }
  EXPECT_LT(b.p.norm(), 1e-6);
  EXPECT_LT(c.velocityIntegral().norm(), 1e-6);
}

TEST(OmniControl, IntegratorFreezesWhileTheAllocatorCannotDeliver) {
  OmniController c;
  Body b;
  Output o;
  Eigen::Matrix<double, 6, 1> unallocated = Eigen::Matrix<double, 6, 1>::Zero();
  unallocated(0) = 5.0;  // the allocator left +x force unproduced
  Setpoint sp = holdAt(Eigen::Vector3d(1.0, 0.0, 0.0));
  for (int i = 0; i < 1000; ++i) {
    ASSERT_TRUE(c.update(b.estimate(), sp, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), unallocated, kDt, o));
  }
  EXPECT_EQ(c.velocityIntegral().x(), 0.0);
  for (int i = 0; i < 1000; ++i) {
    ASSERT_TRUE(c.update(b.estimate(), sp, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), kNoUnallocated, kDt, o));
  }
  EXPECT_GT(c.velocityIntegral().x(), 0.0);
}

TEST(OmniControl, NonFiniteInputIsRefusedAndChangesNothing) {
  OmniController c;
  Body b;
  Output o;
  o.force_body = Eigen::Vector3d(1, 2, 3);
  VehicleEstimate e = b.estimate();
  e.position.x() = NAN;
  EXPECT_FALSE(c.update(e, holdAt(Eigen::Vector3d::Zero()), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), kNoUnallocated, kDt, o));
  Setpoint sp = holdAt(Eigen::Vector3d::Zero());
  sp.attitude.coeffs()(0) = NAN;
  EXPECT_FALSE(c.update(b.estimate(), sp, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), kNoUnallocated, kDt, o));
  EXPECT_FALSE(c.update(b.estimate(), holdAt(Eigen::Vector3d::Zero()), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), kNoUnallocated, 0.0, o));
  EXPECT_EQ(o.force_body, Eigen::Vector3d(1, 2, 3));
}

TEST(OmniControl, NanSetpointComponentsAreUnused) {
  OmniController c;
  Body b;
  b.vel = Eigen::Vector3d(1.0, 0, 0);
  Output o;
  Setpoint sp;  // no position, no velocity: hold velocity zero
  ASSERT_TRUE(c.update(b.estimate(), sp, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), kNoUnallocated, kDt, o));
  EXPECT_EQ(o.velocity_setpoint, Eigen::Vector3d::Zero());
  EXPECT_LT(o.force_body.x(), 0.0);  // braking
}

TEST(OmniControl, AttitudeErrorTakesTheShortWay) {
  const Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  const Eigen::Quaterniond sp(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  Eigen::Quaterniond sp_neg = sp;
  sp_neg.coeffs() *= -1.0;  // same rotation, other hemisphere
  const Eigen::Vector3d gain(1, 1, 1), max(10, 10, 10);
  EXPECT_NEAR(attitudeRateSetpoint(q, sp, gain, max).z(), 2.0 * std::sin(0.15), 1e-12);
  EXPECT_NEAR(attitudeRateSetpoint(q, sp_neg, gain, max).z(), 2.0 * std::sin(0.15), 1e-12);
}

TEST(OmniControl, FeedbackYieldsAlongTheContactAxisOnly) {
  // The same position error along x and y: with a compliant x axis at scale 0.2 both the
  // position loop and the velocity loop yield by 0.2 along x, so a position error's force drops
  // to 0.2² of it; y is untouched; a malformed axis (not unit length) changes nothing.
  auto force = [](const Eigen::Vector3d &axis, double scale) {
    OmniController c;
    Output o;
    Body b;
    Setpoint sp = holdAt(Eigen::Vector3d(0.01, 0.01, 0.0));
    sp.compliant_axis = axis;
    sp.compliant_scale = scale;
    EXPECT_TRUE(c.update(b.estimate(), sp, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), kNoUnallocated, kDt, o));
    return o.force_body;
  };
  const Eigen::Vector3d stiff = force(Eigen::Vector3d::Zero(), 1.0);
  const Eigen::Vector3d soft = force(Eigen::Vector3d::UnitX(), 0.2);
  EXPECT_NEAR(soft.x(), 0.04 * stiff.x(), 1e-9);
  EXPECT_NEAR(soft.y(), stiff.y(), 1e-12);
  EXPECT_GT(std::abs(stiff.x()), 0.1);
  const Eigen::Vector3d malformed = force(Eigen::Vector3d(3.0, 0.0, 0.0), 0.2);
  EXPECT_NEAR(malformed.x(), stiff.x(), 1e-12);
}

TEST(OmniControl, AlongAMeasuredContactAxisTheArmsOffsetReplacesTheEstimate) {
  // The estimate is 1 cm short of the setpoint and moving at 2 cm/s on x and y. Along a measured
  // x axis the arm says: 1 cm behind the reference, still. The x force is then the force of an
  // estimate with that error and no velocity, at full gain (no yield while measured, though
  // compliant_scale is 0.2); y is untouched. A non-finite offset falls back to the estimate.
  auto force = [](const Eigen::Vector3d &velocity, const Setpoint &sp) {
    OmniController c;
    Output o;
    Body b;
    b.vel = velocity;
    EXPECT_TRUE(c.update(b.estimate(), sp, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), kNoUnallocated, kDt, o));
    return o.force_body;
  };
  Setpoint measured = holdAt(Eigen::Vector3d(0.01, 0.01, 0.0));
  measured.compliant_axis = Eigen::Vector3d::UnitX();
  measured.compliant_scale = 0.2;
  measured.contact_measured = true;
  measured.contact_offset_m = -0.01;
  measured.contact_rate_m_s = 0.0;
  const Eigen::Vector3d with_arm = force(Eigen::Vector3d(0.02, 0.02, 0.0), measured);
  const Eigen::Vector3d still_x = force(Eigen::Vector3d(0.0, 0.02, 0.0), holdAt(Eigen::Vector3d(0.01, 0.01, 0.0)));
  EXPECT_NEAR(with_arm.x(), still_x.x(), 1e-9);
  EXPECT_NEAR(with_arm.y(), still_x.y(), 1e-12);
  EXPECT_GT(std::abs(with_arm.x()), 0.1);

  Setpoint broken = measured;
  broken.contact_offset_m = std::numeric_limits<double>::quiet_NaN();
  Setpoint yield_only = measured;
  yield_only.contact_measured = false;
  const Eigen::Vector3d fallback = force(Eigen::Vector3d(0.02, 0.02, 0.0), broken);
  EXPECT_TRUE(fallback.allFinite());
  EXPECT_NEAR(fallback.x(), force(Eigen::Vector3d(0.02, 0.02, 0.0), yield_only).x(), 1e-12);
}
