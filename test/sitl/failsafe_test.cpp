// Failsafes that end (issue 13), as the image boots: a module of the control chain stopped in
// flight, every rotor failed, vision lost for good. Each must end disarmed on the ground within
// a bounded time, with its reason on vehicle_status and in the console, and never with the
// motors running while the vehicle lies on the ground (the simulator's ESCs stop the motors
// when actuator_motors falls silent).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "FlightLog.hpp"
#include "SitlHarness.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/topics/vehicle_odometry.hpp"
#include "uorb/topics/vehicle_status.hpp"

using namespace omnindt;

namespace {

// Take off and hold at 1.5 m (the scenario's hold starts at ~6 s).
void takeoffAndHold(test::SitlHarness &sitl) {
  sitl.run("rc_sim play takeoff_hold.scenario");
  sitl.advance(8.0);
}

struct Outcome {
  double disarmed_after_s{NAN};  // since the fault
  uint8_t failure_bits{0};       // vehicle_status.failure_detector_status at the end
  bool landed{false};
  double height_m{NAN};          // truth, above the take-off point, at the end
  double speed_m_s{NAN};         // truth, at the end
  double tilt_deg{NAN};          // truth, body z against the vertical, at the end
};

// Runs `seconds` after a fault, sampling vehicle_status and the truth.
Outcome watch(test::SitlHarness &sitl, double ground_z, double seconds) {
  uORB::Subscription status{ORB_ID(vehicle_status)};
  uORB::Subscription truth{ORB_ID(vehicle_ground_truth_odometry)};
  Outcome o;
  const double start = sitl.now();
  vehicle_status_s s{};
  while (sitl.now() < start + seconds) {
    sitl.advance(0.01);
    if (status.copy(&s) && std::isnan(o.disarmed_after_s) && s.arming_state == vehicle_status_s::ARMING_STATE_DISARMED) {
      o.disarmed_after_s = sitl.now() - start;
    }
  }
  o.failure_bits = s.failure_detector_status;
  o.landed = s.landed;
  vehicle_odometry_s t{};
  if (truth.copy(&t)) {
    o.height_m = ground_z - static_cast<double>(t.position[2]);
    o.speed_m_s = Eigen::Vector3d(t.velocity[0], t.velocity[1], t.velocity[2]).norm();
    const Eigen::Quaterniond q(t.q[0], t.q[1], t.q[2], t.q[3]);
    o.tilt_deg = std::acos(std::clamp((q * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0)) * 180.0 / M_PI;
  }
  return o;
}

// Every text message of the flight (the ULog's 'L' messages), one a line.
std::string loggedText(test::SitlHarness &sitl) {
  sitl.run("logger stop");
  const test::FlightLog log = test::FlightLog::fromWorkdir(sitl.workdir());
  EXPECT_TRUE(log.ok()) << log.error();
  std::string all;
  for (const auto &m : log.reader().logged()) all += m.text + "\n";
  return all;
}

double truthZ() {
  uORB::Subscription truth{ORB_ID(vehicle_ground_truth_odometry)};
  vehicle_odometry_s t{};
  truth.copy(&t);
  return static_cast<double>(t.position[2]);
}

}  // namespace

// `<module> stop` in flight: the silent link is detected within COM_CHAIN_T (0.3 s) and the
// flight is terminated (disarmed: motors off) with the link named; before this, the simulator
// held the last motor command and the vehicle ended upside down at 61-69 % throttle, armed.
class ChainModuleStopped : public ::testing::TestWithParam<const char *> {};

TEST_P(ChainModuleStopped, IsDetectedAndTerminatesTheFlightWithTheLinkNamed) {
  test::SitlHarness sitl;
  sitl.advance(0.5);  // resting on its gear
  const double ground_z = truthZ();
  takeoffAndHold(sitl);
  uORB::Subscription status{ORB_ID(vehicle_status)};
  vehicle_status_s s{};
  ASSERT_TRUE(status.copy(&s));
  ASSERT_EQ(s.arming_state, vehicle_status_s::ARMING_STATE_ARMED);
  ASSERT_FALSE(s.landed);
  sitl.run(std::string(GetParam()) + " stop");
  const Outcome o = watch(sitl, ground_z, 8.0);
  std::printf("%s stop: disarmed after %.2f s, failures 0x%x, at the end %.2f m high, %.2f m/s, tilt %.0f deg\n",
              GetParam(), o.disarmed_after_s, o.failure_bits, o.height_m, o.speed_m_s, o.tilt_deg);
  EXPECT_LE(o.disarmed_after_s, 0.6) << "detected within COM_CHAIN_T plus a commander cycle";
  EXPECT_TRUE(o.failure_bits & vehicle_status_s::FAILURE_ACTUATOR);
  EXPECT_TRUE(o.landed);
  EXPECT_LT(std::fabs(o.height_m), 0.05) << "on the ground";
  EXPECT_LT(o.speed_m_s, 0.2) << "at rest, not pushed along by running motors";
  const std::string out = loggedText(sitl);
  const std::string expected = std::string(GetParam()) == "estimator" ? "estimator" :
                               std::string(GetParam()) == "omni_control" ? "controller" : "allocator";
  EXPECT_NE(out.find("flight termination: " + expected), std::string::npos) << out;
  EXPECT_EQ(out.find("commander: landed"), std::string::npos) << "a termination is not reported as a landing";
}

INSTANTIATE_TEST_SUITE_P(Sitl, ChainModuleStopped, ::testing::Values("estimator", "omni_control", "tilt_allocator"));

// Every rotor failed: reported and terminated, not logged as a normal landing.
TEST(SitlFailsafe, AllRotorsFailedIsReportedAndTerminates) {
  test::SitlHarness sitl;
  sitl.advance(0.5);  // resting on its gear
  const double ground_z = truthZ();
  takeoffAndHold(sitl);
  for (int i = 0; i < 8; ++i) sitl.run("simulator fail " + std::to_string(i));
  const Outcome o = watch(sitl, ground_z, 6.0);
  std::printf("all rotors failed: disarmed after %.2f s, failures 0x%x\n", o.disarmed_after_s, o.failure_bits);
  EXPECT_LE(o.disarmed_after_s, 0.2);
  EXPECT_TRUE(o.failure_bits & vehicle_status_s::FAILURE_ACTUATOR);
  const std::string out = loggedText(sitl);
  EXPECT_NE(out.find("rotor failure: mask 0xff"), std::string::npos) << out;
  EXPECT_NE(out.find("flight termination: all 8 rotors failed"), std::string::npos) << out;
  EXPECT_EQ(out.find("commander: landed"), std::string::npos) << out;
}

// Vision lost for good while hovering: the descend failsafe must end landed and disarmed (the
// land detector cannot use the drifting estimate), not armed and sliding along the ground.
TEST(SitlFailsafe, VisionLostForGoodWhileHoveringEndsLandedAndDisarmed) {
  test::SitlHarness sitl("param set SIM_VIO_DROP_T 9; param set SIM_VIO_DROP_D 100000");
  sitl.advance(0.5);
  const double ground_z = truthZ();
  takeoffAndHold(sitl);
  sitl.advance(1.0);  // vision gone since 9 s
  const Outcome o = watch(sitl, ground_z, 40.0);
  std::printf("vision lost for good: disarmed after %.2f s, failures 0x%x, at the end %.2f m high, %.2f m/s\n",
              o.disarmed_after_s, o.failure_bits, o.height_m, o.speed_m_s);
  EXPECT_LE(o.disarmed_after_s, 30.0);
  EXPECT_TRUE(o.landed);
  EXPECT_TRUE(o.failure_bits & vehicle_status_s::FAILURE_VISION_LOST);
  EXPECT_LT(std::fabs(o.height_m), 0.05);
  EXPECT_LT(o.speed_m_s, 0.2);
}
