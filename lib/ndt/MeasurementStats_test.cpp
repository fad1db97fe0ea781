#include "ndt/MeasurementStats.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace omnindt::ndt;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(MeasurementStats, ThicknessStatisticsOfAKnownSet) {
  const std::vector<GaugeReading> r{{1, 19.0, 3, 5920.0}, {2, 19.1, 2, 5920.0}, {3, 18.9, 3, 5900.0}, {4, 19.0, 3, 5940.0}};
  const ThicknessStats s = thicknessStats(r);
  EXPECT_EQ(s.count, 4);
  EXPECT_NEAR(s.mean, 19.0, 1e-12);
  EXPECT_NEAR(s.std, std::sqrt((0.01 + 0.01) / 4.0), 1e-12);  // population std
  EXPECT_DOUBLE_EQ(s.min, 18.9);
  EXPECT_DOUBLE_EQ(s.max, 19.1);
  EXPECT_EQ(s.min_echo_count, 2);
  EXPECT_NEAR(s.velocity, 5920.0, 1e-9);
}

TEST(MeasurementStats, EmptySetsGiveNaNNotZero) {
  EXPECT_TRUE(std::isnan(thicknessStats({}).mean));
  const ForceStats f = forceStats({}, 0, 100, 3.5);
  EXPECT_EQ(f.count, 0);
  EXPECT_TRUE(std::isnan(f.mean) && std::isnan(f.rmse));
}

TEST(MeasurementStats, ForceRmseSquaredIsStdSquaredPlusBiasSquared) {
  std::vector<ForceSample> f;
  for (int i = 0; i < 10; ++i) f.push_back({static_cast<uint64_t>(i), 3.4 + 0.02 * (i % 3), Eigen::Vector3d(-3.4, 0, 0)});
  f.push_back({100, 50.0, Eigen::Vector3d::Zero()});  // outside the window
  const ForceStats s = forceStats(f, 0, 9, 3.5);
  EXPECT_EQ(s.count, 10);
  EXPECT_NEAR(s.rmse * s.rmse, s.std * s.std + (s.mean - 3.5) * (s.mean - 3.5), 1e-12);
  EXPECT_LT(s.mean, 3.5);
  EXPECT_NEAR(s.mean_ft_force_n.x(), -3.4, 1e-12);
}

TEST(MeasurementStats, AlignmentErrorFromTheForceDirection) {
  EXPECT_NEAR(alignmentErrorDeg(Eigen::Vector3d(-3.5, 0, 0)), 0.0, 1e-12);
  const double t = std::tan(3.0 * M_PI / 180.0);
  EXPECT_NEAR(alignmentErrorDeg(Eigen::Vector3d(-3.5, 3.5 * t, 0)), 3.0, 1e-9);
  EXPECT_NEAR(alignmentErrorDeg(Eigen::Vector3d(-1.0, 0.6 * t, 0.8 * t)), 3.0, 1e-9);
  EXPECT_NEAR(alignmentErrorDeg(Eigen::Vector3d(0, -2.0, 0)), 90.0, 1e-9);
  EXPECT_TRUE(std::isnan(alignmentErrorDeg(Eigen::Vector3d(0.01, 0, 0))));
  EXPECT_TRUE(std::isnan(alignmentErrorDeg(Eigen::Vector3d(kNaN, 0, 0))));
}
