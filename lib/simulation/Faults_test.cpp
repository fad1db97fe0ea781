// Fault injection in the plants (issue 13): each fault does what it says and nothing else, and
// refuses a value it cannot represent.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "arm/ArmModel.hpp"
#include "simulation/ArmPlant.hpp"
#include "simulation/SensorFaults.hpp"
#include "simulation/VehicleModel.hpp"
#include "simulation/VisualOdometry.hpp"
#include "simulation/Wind.hpp"

namespace omnindt::sim {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

VehicleModel airborne() {
  VehicleParams p = makeReferenceOcta();
  p.ground.enabled = false;
  return VehicleModel(p);
}

TEST(ServoFault, AStuckServoHoldsItsAngleWhileTheOthersFollowTheirCommand) {
  VehicleModel sim = airborne();
  ActuatorCommand c;
  c.servos.fill(0.0);
  for (int k = 0; k < 200; ++k) sim.step(c);
  const double held = sim.truth().tilt_angle_rad[1];
  ASSERT_TRUE(sim.setServoStuck(1, true));
  EXPECT_TRUE(sim.servoStuck(1));
  c.servos.fill(0.5);
  for (int k = 0; k < 1000; ++k) sim.step(c);
  EXPECT_EQ(sim.truth().tilt_angle_rad[1], held);
  EXPECT_GT(std::fabs(sim.truth().tilt_angle_rad[0] - held), 0.3) << "a free servo moved";
  ASSERT_TRUE(sim.setServoStuck(1, false));
  for (int k = 0; k < 1000; ++k) sim.step(c);
  EXPECT_NEAR(sim.truth().tilt_angle_rad[1], sim.truth().tilt_angle_rad[0], 1e-6) << "freed, it follows again";
  EXPECT_FALSE(sim.setServoStuck(4, true));
  EXPECT_FALSE(sim.setServoStuck(-1, true));
}

TEST(WindFault, AGustAddedAtRunTimeBlowsOnlyInItsWindow) {
  WindModel wind;
  Gust g;
  g.start_s = 2.0;
  g.duration_s = 1.0;
  g.ramp_s = 0.1;
  g.velocity_m_s = Eigen::Vector3d(0.0, 12.0, 0.0);
  ASSERT_TRUE(wind.addGust(g));
  EXPECT_EQ(wind.gustAt(1.9).norm(), 0.0);
  EXPECT_NEAR(wind.gustAt(2.5).y(), 12.0, 1e-12);
  EXPECT_EQ(wind.gustAt(3.1).norm(), 0.0);
  Gust bad = g;
  bad.velocity_m_s.x() = kNaN;
  EXPECT_FALSE(wind.addGust(bad));
  bad = g;
  bad.duration_s = 0.0;
  EXPECT_FALSE(wind.addGust(bad));
  bad = g;
  bad.start_s = kInf;
  EXPECT_FALSE(wind.addGust(bad));
  EXPECT_NEAR(wind.gustAt(2.5).y(), 12.0, 1e-12) << "refused gusts add nothing";
}

TEST(VisionFault, ADropoutAddedAtRunTimeLosesItsSamplesAndAnOpenOneNeverEnds) {
  VehicleModel sim = airborne();
  VisualOdometryModel odo;
  ASSERT_TRUE(odo.addDropout(DropoutWindow{0.5, 1.0}));
  ASSERT_TRUE(odo.addDropout(DropoutWindow{2.0, kInf}));
  EXPECT_FALSE(odo.addDropout(DropoutWindow{kNaN, 1.0}));
  EXPECT_FALSE(odo.addDropout(DropoutWindow{1.0, 0.5}));
  ActuatorCommand c;
  OdometrySample s;
  int before = 0, inside = 0, between = 0, after = 0;
  for (int k = 0; k < 4000; ++k) {
    sim.step(c);
    if (!odo.update(sim.truth(), s)) continue;
    const double t = 1e-6 * static_cast<double>(s.timestamp_sample_us);
    (t < 0.5 ? before : t < 1.0 ? inside : t < 2.0 ? between : after)++;
  }
  EXPECT_GT(before, 10);
  EXPECT_EQ(inside, 0);
  EXPECT_GT(between, 25);
  EXPECT_EQ(after, 0);
  odo.endDropoutsAt(4.0);  // now
  int resumed = 0;
  for (int k = 0; k < 2000; ++k) {
    sim.step(c);
    if (odo.update(sim.truth(), s)) ++resumed;
  }
  EXPECT_GT(resumed, 25) << "the link came back";
}

TEST(FtFault, EachKindReportsWhatABrokenSensorWould) {
  Wrench6 felt;
  felt << 1.0, -2.0, 0.0, 0.1, -0.2, 0.0;
  Wrench6 out;
  FtSensorFault f;
  EXPECT_FALSE(f.active());
  ASSERT_TRUE(f.apply(felt, 100.0, 5.0, out));
  EXPECT_EQ(out, felt);
  f.kind = FtSensorFault::Kind::kDropout;
  EXPECT_FALSE(f.apply(felt, 100.0, 5.0, out));
  f.kind = FtSensorFault::Kind::kNotFinite;
  ASSERT_TRUE(f.apply(felt, 100.0, 5.0, out));
  EXPECT_FALSE(out.allFinite());
  f.kind = FtSensorFault::Kind::kSaturated;
  ASSERT_TRUE(f.apply(felt, 100.0, 5.0, out));
  Wrench6 full;
  full << 100.0, -100.0, 100.0, 5.0, -5.0, 5.0;
  EXPECT_EQ(out, full);
  f.kind = FtSensorFault::Kind::kNone;
  f.bias_jump << 3.0, 0.0, 0.0, 0.0, 0.0, 0.05;
  EXPECT_TRUE(f.active());
  ASSERT_TRUE(f.apply(felt, 100.0, 5.0, out));
  EXPECT_EQ(out, felt + f.bias_jump);
}

TEST(CarriageFault, AStuckCarriageStaysWhereItIsAndMovesAgainWhenFreed) {
  const auto model = arm::ArmModel::fromFile(OMNINDT_ARM_URDF);
  ASSERT_TRUE(model) << model.error();
  ArmPlantParams params;
  ArmPlant plant(model.value(), params, arm::JointVector::Zero());
  BodyKinematics body;
  std::uint64_t t = 0;
  auto run = [&](double seconds) {
    for (int k = 0; k < static_cast<int>(seconds * 1000); ++k, t += 1000) plant.step(t, 1e-3, body);
  };
  run(0.5);
  const double x0 = plant.carriageX();
  plant.setCarriageStuck(true);
  EXPECT_TRUE(plant.carriageStuck());
  plant.commandCarriage(x0 + 0.2);
  run(2.0);
  EXPECT_EQ(plant.carriageX(), x0);
  plant.setCarriageStuck(false);
  run(2.0);
  EXPECT_NEAR(plant.carriageX(), x0 + 0.2, 1e-3);
}

}  // namespace
}  // namespace omnindt::sim
