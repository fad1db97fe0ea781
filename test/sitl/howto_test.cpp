// The README's example of a scenario test ("How to add a scenario test"): fly a scenario file
// in the image as it boots and assert a figure read back from the flight's ULog.
#include <gtest/gtest.h>

#include <cmath>

#include "Scenario.hpp"

using omnindt::test::FlightLog;
using omnindt::test::Series;

TEST(SitlHowto, TurnsInPlaceWithoutDrifting) {
  omnindt::test::SitlHarness sitl;
  const double t0 = sitl.now();  // log times are since boot; scenario times since t0
  const FlightLog log = omnindt::test::flyScenario(sitl, "hover_turn.scenario", 40.0);
  ASSERT_TRUE(log.ok());
  // Truth from the simulator: where the vehicle is, not where it thinks it is.
  const Series x = log.series("vehicle_ground_truth_odometry", "position[0]").window(t0 + 12.0, t0 + 20.0);
  const Series y = log.series("vehicle_ground_truth_odometry", "position[1]").window(t0 + 12.0, t0 + 20.0);
  ASSERT_FALSE(x.empty());
  double drift = 0.0;
  for (size_t i = 0; i < x.size(); ++i) drift = std::max(drift, std::hypot(x.v[i] - x.v[0], y.v[i] - y.v[0]));
  EXPECT_LT(drift, 0.02) << "m of horizontal drift while turning";
  // It did turn: the heading changed by more than a radian.
  const Series heading = log.series("vehicle_local_position", "heading");
  EXPECT_GT(std::abs(std::remainder(heading.at(t0 + 20.0) - heading.at(t0 + 12.0), 2 * M_PI)), 1.0);
  // And it came down and disarmed by itself.
  EXPECT_EQ(log.series("vehicle_status", "arming_state").at(t0 + 39.0), 1.0);
}
