#include "control/SetpointHandler.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace omnindt::control;

namespace {

constexpr uint64_t kStart = 10'000'000;  // us, well after boot
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

EstimateInput estimateAt(const Eigen::Vector3d &p, uint64_t sample, uint8_t reset_counter = 0,
                         const Eigen::Vector3d &v = Eigen::Vector3d::Zero()) {
  EstimateInput e;
  e.timestamp_sample = sample;
  e.reset_counter = reset_counter;
  e.position = p;
  e.velocity = v;
  return e;
}

TrajectoryInput positionSetpoint(const Eigen::Vector3d &p, uint64_t stamp, double yaw = kNaN) {
  TrajectoryInput t;
  t.timestamp = stamp;
  t.position = p;
  t.yaw = yaw;
  return t;
}

// A handler and the inputs of one cycle, each replaceable by a test.
struct Cycle {
  SetpointHandler handler;
  FilteredRateInput rate;
  TrajectoryInput trajectory;
  AttitudeInput attitude;
  std::vector<WrenchFeedforwardInput> feedforward;
  AllocatorFeedbackInput allocator;
  CycleInputs run(uint64_t now, const EstimateInput &estimate) {
    return handler.prepare(now, estimate, rate, trajectory, attitude, feedforward, allocator);
  }
};

}  // namespace

TEST(SetpointHandler, WithoutATrajectoryHoldsWhereTheVehicleIsAtItsYaw) {
  Cycle c;
  EstimateInput e = estimateAt({1, 2, -3}, kStart);
  e.attitude = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()));
  const CycleInputs in = c.run(kStart, e);
  EXPECT_TRUE(in.setpoint.position.isApprox(Eigen::Vector3d(1, 2, -3)));
  EXPECT_TRUE(in.setpoint.velocity.array().isNaN().all());
  EXPECT_NEAR(c.handler.holdYaw(), 0.7, 1e-12);
  EXPECT_TRUE(in.setpoint.attitude.isApprox(e.attitude));
  // The hold point stays put when the vehicle drifts.
  const CycleInputs later = c.run(kStart + 4000, estimateAt({1.5, 2, -3}, kStart + 4000));
  EXPECT_TRUE(later.setpoint.position.isApprox(Eigen::Vector3d(1, 2, -3)));
}

TEST(SetpointHandler, AStaleTrajectoryFallsBackToHoldingItsLastPosition) {
  Cycle c;
  c.trajectory = positionSetpoint({5, 0, -2}, kStart, 1.0);
  EXPECT_TRUE(c.run(kStart, estimateAt({0, 0, -2}, kStart)).setpoint.position.isApprox(Eigen::Vector3d(5, 0, -2)));
  // Just inside the limit: still tracked. At the limit: absent, hold where it pointed.
  const uint64_t limit = kTrajectoryTimeoutUs;
  c.trajectory.position = Eigen::Vector3d(6, 0, -2);
  EXPECT_TRUE(c.run(kStart + limit - 1, estimateAt({1, 0, -2}, kStart + limit - 1))
                  .setpoint.position.isApprox(Eigen::Vector3d(6, 0, -2)));
  const CycleInputs stale = c.run(kStart + limit, estimateAt({1, 0, -2}, kStart + limit));
  EXPECT_TRUE(stale.setpoint.position.isApprox(Eigen::Vector3d(6, 0, -2)));
  EXPECT_TRUE(stale.setpoint.velocity.array().isNaN().all()) << "no velocity feed-forward from a stale setpoint";
  EXPECT_NEAR(c.handler.holdYaw(), 1.0, 1e-12);
}

TEST(SetpointHandler, TimeoutsAreConfigurable) {
  Cycle c;
  InputTimeouts t;
  t.trajectory_us = 50'000;
  c.handler.setTimeouts(t);
  c.run(kStart, estimateAt({0, 0, 0}, kStart));  // anchors the hold at the origin
  c.trajectory = positionSetpoint({5, 0, 0}, kStart);
  c.trajectory.velocity = Eigen::Vector3d(1, 0, 0);
  EXPECT_FALSE(c.run(kStart + 49'999, estimateAt({0, 0, 0}, kStart + 49'999)).setpoint.velocity.array().isNaN().any());
  EXPECT_TRUE(c.run(kStart + 50'000, estimateAt({0, 0, 0}, kStart + 50'000)).setpoint.velocity.array().isNaN().all());
}

TEST(SetpointHandler, EstimatorResetShiftsOldSetpointsByTheJumpUntilTheSourceCatchesUp) {
  Cycle c;
  c.trajectory = positionSetpoint({10, 0, -5}, kStart);
  // Moving at 1 m/s north: 4 ms later the estimate should be 4 mm further.
  c.run(kStart, estimateAt({0, 0, -5}, kStart, 0, {1, 0, 0}));
  // The estimator resets: 2 m east of where the estimate was heading.
  const CycleInputs at_reset = c.run(kStart + 4000, estimateAt({0.004, 2, -5}, kStart + 4000, 1, {1, 0, 0}));
  EXPECT_EQ(c.handler.resetsSeen(), 1u);
  EXPECT_TRUE(c.handler.resetShift().isApprox(Eigen::Vector3d(0, 2, 0), 1e-9));
  EXPECT_TRUE(at_reset.setpoint.position.isApprox(Eigen::Vector3d(10, 2, -5), 1e-9))
      << "the position error is what it was before the jump";
  // Still the old setpoint: still shifted.
  EXPECT_TRUE(c.run(kStart + 8000, estimateAt({0.008, 2, -5}, kStart + 8000, 1, {1, 0, 0}))
                  .setpoint.position.isApprox(Eigen::Vector3d(10, 2, -5), 1e-9));
  // A setpoint made after the reset is in the new frame: used as it is.
  c.trajectory = positionSetpoint({10, 2, -5}, kStart + 10'000);
  EXPECT_TRUE(c.run(kStart + 12'000, estimateAt({0.012, 2, -5}, kStart + 12'000, 1, {1, 0, 0}))
                  .setpoint.position.isApprox(Eigen::Vector3d(10, 2, -5), 1e-9));
  EXPECT_TRUE(c.handler.resetShift().isZero());
}

TEST(SetpointHandler, EstimatorResetMovesTheHoldPointWithTheEstimate) {
  Cycle c;
  c.run(kStart, estimateAt({1, 1, -1}, kStart));
  const CycleInputs in = c.run(kStart + 4000, estimateAt({1, 1, -4}, kStart + 4000, 7));
  EXPECT_TRUE(in.setpoint.position.isApprox(Eigen::Vector3d(1, 1, -4)));
}

TEST(SetpointHandler, InfInTheTrajectoryIsRejectedAndTheVehicleHolds) {
  Cycle c;
  c.trajectory = positionSetpoint({3, 0, -1}, kStart);
  c.run(kStart, estimateAt({0, 0, -1}, kStart));
  c.trajectory.timestamp = kStart + 4000;
  c.trajectory.velocity = Eigen::Vector3d(INFINITY, 0, 0);
  const CycleInputs in = c.run(kStart + 4000, estimateAt({0, 0, -1}, kStart + 4000));
  EXPECT_EQ(c.handler.rejected(), 1u);
  EXPECT_TRUE(in.setpoint.position.isApprox(Eigen::Vector3d(3, 0, -1))) << "holds at the last good setpoint";
  EXPECT_TRUE(in.setpoint.velocity.array().isNaN().all());
  EXPECT_TRUE(in.setpoint.acceleration.array().isNaN().all());
}

TEST(SetpointHandler, NanComponentsAreUnusedNotRejected) {
  Cycle c;
  TrajectoryInput t;
  t.timestamp = kStart;
  t.velocity = Eigen::Vector3d(0.5, kNaN, kNaN);
  c.trajectory = t;
  const CycleInputs in = c.run(kStart, estimateAt({0, 0, -1}, kStart));
  EXPECT_EQ(c.handler.rejected(), 0u);
  EXPECT_TRUE(in.setpoint.position.array().isNaN().all());
  EXPECT_EQ(in.setpoint.velocity.x(), 0.5);
}

TEST(SetpointHandler, AttitudeSetpointIsUsedOnlyWhenFreshAndUnit) {
  Cycle c;
  c.trajectory = positionSetpoint({0, 0, -1}, kStart, 0.3);
  const Eigen::Quaterniond pitched(Eigen::AngleAxisd(0.35, Eigen::Vector3d::UnitY()));
  const Eigen::Quaterniond level_at_held_yaw(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  c.attitude = {kStart, pitched};
  EXPECT_TRUE(c.run(kStart, estimateAt({0, 0, -1}, kStart)).setpoint.attitude.isApprox(pitched));
  // Not unit (beyond float rounding): ignored, counted once for this sample.
  c.attitude = {kStart + 4000, Eigen::Quaterniond(2.0, 0, 0, 0)};
  c.trajectory.timestamp = kStart + 4000;
  EXPECT_TRUE(c.run(kStart + 4000, estimateAt({0, 0, -1}, kStart + 4000)).setpoint.attitude.isApprox(level_at_held_yaw));
  c.run(kStart + 8000, estimateAt({0, 0, -1}, kStart + 8000));
  EXPECT_EQ(c.handler.rejected(), 1u);
  c.attitude = {kStart + 9000, Eigen::Quaterniond(NAN, 0, 0, 0)};
  c.run(kStart + 9000, estimateAt({0, 0, -1}, kStart + 9000));
  EXPECT_EQ(c.handler.rejected(), 2u);
  // Stale: level at the held yaw.
  c.attitude = {kStart + 10'000, pitched};
  c.trajectory.timestamp = kStart + 10'000 + kAttitudeTimeoutUs;
  EXPECT_TRUE(c.run(kStart + 10'000 + kAttitudeTimeoutUs, estimateAt({0, 0, -1}, kStart + 10'000 + kAttitudeTimeoutUs))
                  .setpoint.attitude.isApprox(level_at_held_yaw));
}

TEST(SetpointHandler, RateLoopFliesOnTheFilteredRateWhileItIsFresh) {
  Cycle c;
  EstimateInput e = estimateAt({0, 0, 0}, kStart);
  e.angular_velocity = Eigen::Vector3d(9, 9, 9);
  c.rate.timestamp = kStart;
  c.rate.angular_velocity = Eigen::Vector3d(0.1, 0.2, 0.3);
  c.rate.angular_acceleration = Eigen::Vector3d(1, 2, 3);
  CycleInputs in = c.run(kStart + kFilteredRateTimeoutUs - 1, e);
  EXPECT_TRUE(in.estimate.angular_velocity.isApprox(Eigen::Vector3d(0.1, 0.2, 0.3)));
  EXPECT_TRUE(in.estimate.angular_acceleration.isApprox(Eigen::Vector3d(1, 2, 3)));
  in = c.run(kStart + kFilteredRateTimeoutUs, e);
  EXPECT_TRUE(in.estimate.angular_velocity.isApprox(Eigen::Vector3d(9, 9, 9))) << "the estimate's own rate";
  EXPECT_TRUE(in.estimate.angular_acceleration.isZero()) << "no D term from a stale acceleration";
}

TEST(SetpointHandler, FeedforwardSumsFreshFiniteSourcesAndTakesTheContactAxis) {
  Cycle c;
  c.handler.setContactScale(0.4);
  WrenchFeedforwardInput arm{kStart, true, {1, 0, 0}, {0, 0.1, 0}, {1, 0, 0}};
  WrenchFeedforwardInput balancer{kStart, true, {0, 0, 0}, {0, 0.05, 0}, {0, 0, 0}};
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  WrenchFeedforwardInput stale{kStart - kWrenchFeedforwardTimeoutUs, true, {100, 0, 0}, zero, zero};
  WrenchFeedforwardInput invalid{kStart, false, {100, 0, 0}, zero, zero};
  WrenchFeedforwardInput non_finite{kStart, true, {NAN, 0, 0}, zero, zero};
  c.feedforward = {arm, balancer, stale, invalid, non_finite};
  EstimateInput e = estimateAt({0, 0, 0}, kStart);
  e.attitude = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));  // facing east
  const CycleInputs in = c.run(kStart, e);
  EXPECT_TRUE(in.feedforward_force.isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE(in.feedforward_torque.isApprox(Eigen::Vector3d(0, 0.15, 0)));
  EXPECT_TRUE(in.setpoint.compliant_axis.isApprox(Eigen::Vector3d(0, 1, 0))) << "the body x axis in NED";
  EXPECT_EQ(in.setpoint.compliant_scale, 0.4);
}

TEST(SetpointHandler, AWildFeedforwardIsCutToTheLimitsAlongItsDirectionAndCounted) {
  // An arm law driven into a singularity once sent +-900 N / +-560 N m alternating every 2 ms:
  // fed through, the vehicle flipped. The sum is cut to the limits, its direction kept.
  Cycle c;
  c.handler.setFeedforwardLimits(20.0, 5.0);
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  c.feedforward = {WrenchFeedforwardInput{kStart, true, {-240, 0, 930}, {0, -560, 0}, zero}};
  CycleInputs in = c.run(kStart, estimateAt({0, 0, 0}, kStart));
  EXPECT_NEAR(in.feedforward_force.norm(), 20.0, 1e-9);
  EXPECT_TRUE(in.feedforward_force.normalized().isApprox(Eigen::Vector3d(-240, 0, 930).normalized()));
  EXPECT_TRUE(in.feedforward_torque.isApprox(Eigen::Vector3d(0, -5, 0)));
  EXPECT_EQ(c.handler.feedforwardLimited(), 1u);
  // An honest reaction passes unchanged and is not counted.
  c.feedforward = {WrenchFeedforwardInput{kStart + 2000, true, {-3.5, 0, 1}, {0, 0.6, 0}, zero}};
  in = c.run(kStart + 2000, estimateAt({0, 0, 0}, kStart + 2000));
  EXPECT_TRUE(in.feedforward_force.isApprox(Eigen::Vector3d(-3.5, 0, 1)));
  EXPECT_TRUE(in.feedforward_torque.isApprox(Eigen::Vector3d(0, 0.6, 0)));
  EXPECT_EQ(c.handler.feedforwardLimited(), 1u);
}

TEST(SetpointHandler, AllocatorFeedbackIsUsedOnlyWhileFresh) {
  Cycle c;
  c.allocator.timestamp = kStart;
  c.allocator.unallocated(0) = 3.0;
  EXPECT_EQ(c.run(kStart + kAllocatorFeedbackTimeoutUs - 1, estimateAt({0, 0, 0}, kStart)).unallocated(0), 3.0);
  EXPECT_TRUE(c.run(kStart + kAllocatorFeedbackTimeoutUs, estimateAt({0, 0, 0}, kStart)).unallocated.isZero());
}

TEST(SetpointHandler, DtComesFromAcceptedSamplesAndIsBounded) {
  Cycle c;
  EXPECT_EQ(c.run(kStart, estimateAt({0, 0, 0}, kStart)).dt, kFirstCycleDtS);
  c.handler.accepted(kStart);
  EXPECT_NEAR(c.run(kStart + 2500, estimateAt({0, 0, 0}, kStart + 2500)).dt, 0.0025, 1e-12);
  // Not accepted (the cascade refused it): the next dt still counts from the last accepted.
  EXPECT_NEAR(c.run(kStart + 5000, estimateAt({0, 0, 0}, kStart + 5000)).dt, 0.005, 1e-12);
  EXPECT_EQ(c.run(kStart + 1'000'000, estimateAt({0, 0, 0}, kStart + 1'000'000)).dt, kMaxCycleDtS);
  EXPECT_EQ(c.run(kStart - 10, estimateAt({0, 0, 0}, kStart - 10)).dt, kFirstCycleDtS) << "time went backwards";
}

TEST(SetpointHandler, ReleasedHoldReanchorsAtTheNextEstimate) {
  Cycle c;
  c.run(kStart, estimateAt({0, 0, 0}, kStart));
  c.handler.releaseHold();
  EXPECT_TRUE(c.run(kStart + 4000, estimateAt({2, 0, 0}, kStart + 4000)).setpoint.position.isApprox(Eigen::Vector3d(2, 0, 0)));
  // A non-finite estimate does not become the hold point.
  c.handler.releaseHold();
  c.run(kStart + 8000, estimateAt({NAN, 0, 0}, kStart + 8000));
  EXPECT_TRUE(c.handler.holdPosition().isApprox(Eigen::Vector3d(2, 0, 0)));
}

TEST(SetpointHandler, AFreshValidArmOffsetBecomesTheMeasuredContactAxis) {
  const ContactOffsetInput good{kStart, true, {1, 0, 0}, -0.004, 0.002};
  auto apply = [](bool enabled, const ContactOffsetInput &offset) {
    Cycle c;
    c.handler.setContactMeasurement(enabled);
    EstimateInput e = estimateAt({0, 0, 0}, kStart);
    e.attitude = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));  // facing east
    CycleInputs in = c.run(kStart, e);
    c.handler.addContactOffset(kStart, offset, in);
    return in.setpoint;
  };
  const Setpoint on = apply(true, good);
  EXPECT_TRUE(on.contact_measured);
  EXPECT_TRUE(on.compliant_axis.isApprox(Eigen::Vector3d(0, 1, 0))) << "the body x axis in NED";
  EXPECT_EQ(on.contact_offset_m, -0.004);
  EXPECT_EQ(on.contact_rate_m_s, 0.002);

  EXPECT_FALSE(apply(false, good).contact_measured) << "OC_CONT_ARM 0";
  ContactOffsetInput stale = good, invalid = good, nan_offset = good, nan_rate = good, bad_axis = good;
  stale.timestamp = kStart - kWrenchFeedforwardTimeoutUs;
  invalid.valid = false;
  nan_offset.offset_m = kNaN;
  nan_rate.rate_m_s = kNaN;
  bad_axis.axis = {3, 0, 0};
  for (const ContactOffsetInput &o : {stale, invalid, nan_offset, nan_rate, bad_axis}) {
    const Setpoint sp = apply(true, o);
    EXPECT_FALSE(sp.contact_measured);
    EXPECT_TRUE(sp.compliant_axis.isZero()) << "no axis from a rejected offset";
  }
}
