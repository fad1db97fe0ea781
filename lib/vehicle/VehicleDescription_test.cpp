#include "vehicle/VehicleDescription.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace omnindt;

TEST(VehicleDescription, DefaultsAreTheReferenceOcta) {
  const auto d = vehicle::describe(vehicle::DescriptionValues{});
  ASSERT_TRUE(d) << d.error();
  const allocation::AirframeGeometry ref = allocation::makeReferenceCoaxialOcta();
  const allocation::AirframeGeometry &g = d.value().geometry;
  ASSERT_EQ(g.rotor_count, 8);
  ASSERT_EQ(g.unit_count, 4);
  for (int i = 0; i < 8; ++i) {
    EXPECT_LT((g.rotors[i].position_m - ref.rotors[i].position_m).norm(), 1e-9) << "rotor " << i;
    EXPECT_EQ(g.rotors[i].spin_direction, ref.rotors[i].spin_direction);
    EXPECT_EQ(g.rotors[i].tilt_unit, ref.rotors[i].tilt_unit);
  }
  // Rotors at (+-0.35, +-0.35, -+0.05): DESIGN.md section 1.
  EXPECT_NEAR(std::abs(g.rotors[0].position_m.x()), 0.35, 1e-3);
  EXPECT_NEAR(std::abs(g.rotors[0].position_m.y()), 0.35, 1e-3);
  EXPECT_NEAR(std::abs(g.rotors[0].position_m.z()), 0.05, 1e-12);
}

TEST(VehicleDescription, ValuesReachTheGeometry) {
  vehicle::DescriptionValues v;
  v.arm_length_m = 0.6;
  v.coax_half_gap_m = 0.07;
  v.thrust_coefficient = 1.2e-5;
  v.servo_rate_rad_s = 2.0;
  v.servo_min_rad = -1.5;
  const auto d = vehicle::describe(v);
  ASSERT_TRUE(d) << d.error();
  const auto &g = d.value().geometry;
  EXPECT_NEAR(std::hypot(g.rotors[3].position_m.x(), g.rotors[3].position_m.y()), 0.6, 1e-9);
  EXPECT_NEAR(std::abs(g.rotors[3].position_m.z()), 0.07, 1e-12);
  EXPECT_EQ(g.rotors[5].thrust_coefficient, 1.2e-5);
  EXPECT_EQ(g.units[2].rate_limit_rad_s, 2.0);
  EXPECT_EQ(g.units[2].angle_min_rad, -1.5);
  EXPECT_EQ(g.units[2].servo_min_rad, -1.5);
}

TEST(VehicleDescription, MountPoseIsRollPitchYawZyx) {
  const Eigen::Isometry3d p = vehicle::mountPose({0.1, 0.2, 0.3}, {0.0, 0.0, M_PI / 2});
  // Yaw +90 deg: the arm's x axis points along body y.
  EXPECT_LT((p.linear() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-12);
  const Eigen::Isometry3d q = vehicle::mountPose({0, 0, 0}, {0.3, -0.2, 0.7});
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX())).toRotationMatrix();
  EXPECT_LT((q.linear() - expected).norm(), 1e-12);
  EXPECT_LT((p.translation() - Eigen::Vector3d(0.1, 0.2, 0.3)).norm(), 1e-15);
}

TEST(VehicleDescription, BadValuesAreRefusedWithAReason) {
  auto refused = [](auto change) {
    vehicle::DescriptionValues v;
    change(v);
    const auto d = vehicle::describe(v);
    EXPECT_FALSE(d);
    return d ? std::string() : d.error();
  };
  EXPECT_NE(refused([](auto &v) { v.mass_kg = NAN; }).find("mass"), std::string::npos);
  EXPECT_NE(refused([](auto &v) { v.inertia_kg_m2 = {0.1, 0.1, 0.5}; }).find("triangle"), std::string::npos);
  EXPECT_NE(refused([](auto &v) { v.frame = 7; }).find("frame"), std::string::npos);
  EXPECT_NE(refused([](auto &v) { v.servo_min_rad = 1.0; v.servo_max_rad = 0.5; }).find("servo"), std::string::npos);
  EXPECT_NE(refused([](auto &v) { v.battery_x0_m = 0.3; }).find("carriage"), std::string::npos);
  EXPECT_NE(refused([](auto &v) { v.motor_mapping = 2; }).find("motor map"), std::string::npos);
  EXPECT_NE(refused([](auto &v) { v.battery_mass_kg = 7.0; }).find("battery"), std::string::npos);
}
