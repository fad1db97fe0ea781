// The structure's primitives: distances, normals and extents with non-trivial orientations.
#include <gtest/gtest.h>

#include "sortie/Structure.hpp"

using namespace omnindt::sortie;
using Eigen::Vector3d;

namespace {
Surface wall(const std::string &id, Vector3d center, Vector3d normal, double width, double height) {
  Surface s;
  s.id = id;
  s.kind = Surface::Kind::kWall;
  s.wall.center = center;
  s.wall.normal = normal.normalized();
  s.wall.width_m = width;
  s.wall.height_m = height;
  return s;
}
Surface tank() {
  Surface s;
  s.id = "tank";
  s.kind = Surface::Kind::kCylinder;
  s.cylinder.axis = {10, 0};
  s.cylinder.radius_m = 3;
  s.cylinder.top_m = -6;
  s.cylinder.bottom_m = 0;
  return s;
}
}  // namespace

TEST(SortieStructure, WallDistancesAndExtentAtAnAngle) {
  // A wall facing south-west (normal (-1, -1)/√2), 4 m wide, 2 m high, centred at (5, 5, -2).
  const Surface w = wall("w", {5, 5, -2}, {-1, -1, 0}, 4, 2);
  const Vector3d n = Vector3d(-1, -1, 0).normalized();
  EXPECT_NEAR(w.signedDistance(Vector3d(5, 5, -2) + 0.7 * n), 0.7, 1e-12);
  EXPECT_NEAR(w.signedDistance(Vector3d(5, 5, -2) - 0.3 * n), -0.3, 1e-12);
  EXPECT_NEAR(w.wall.along().dot(n), 0.0, 1e-12);
  EXPECT_NEAR(w.wall.along().z(), 0.0, 1e-12);
  const Vector3d edge = Vector3d(5, 5, -2) + 2.5 * w.wall.along();  // 0.5 m beyond the edge
  EXPECT_NEAR(w.outsideExtent(edge), 0.5, 1e-12);
  EXPECT_NEAR(w.distance(edge + 0.4 * n), std::hypot(0.5, 0.4), 1e-12);
  EXPECT_NEAR(w.outsideExtent(Vector3d(5, 5, -3.5)), 0.5, 1e-12);  // above the top (-3)
  EXPECT_EQ(w.normalAt(Vector3d(0, 0, 0)), w.wall.normal);
}

TEST(SortieStructure, CylinderDistancesAndNormals) {
  const Surface t = tank();
  EXPECT_NEAR(t.signedDistance({10, -4, -1}), 1.0, 1e-12);
  EXPECT_NEAR(t.signedDistance({10, -2, -1}), -1.0, 1e-12);
  EXPECT_TRUE(t.normalAt({10, -4, -1}).isApprox(Vector3d(0, -1, 0)));
  EXPECT_TRUE(t.normalAt({13, 4, -1}).isApprox(Vector3d(3, 4, 0).normalized()));
  EXPECT_NEAR(t.distance({10, 0, -3}), 0.0, 1e-12);  // inside the shell counts as the solid
  EXPECT_NEAR(t.distance({10, -4, -7}), std::hypot(1.0, 1.0), 1e-12);
  EXPECT_TRUE(t.closestPoint({10, -5, -1}).isApprox(Vector3d(10, -3, -1)));
}

TEST(SortieStructure, ThePlaneUnderTheTipNeverActsBeyondAWallsEdge) {
  // Two walls of a building corner: south face at N 4 (east -1..4), west face at E -1 (north 4..9).
  const std::vector<Surface> s = {wall("south", {4, 1.5, -2}, {-1, 0, 0}, 5, 4), wall("west", {6.5, -1, -2}, {0, -1, 0}, 5, 4)};
  const LocalPlane a = planeUnder(s, {3.9, 2.0, -1.5}, 0.02);
  ASSERT_TRUE(a.valid);
  EXPECT_EQ(a.surface->id, "south");
  const LocalPlane b = planeUnder(s, {6.0, -1.2, -1.5}, 0.02);
  ASSERT_TRUE(b.valid);
  EXPECT_EQ(b.surface->id, "west");
  EXPECT_TRUE(b.normal.isApprox(Vector3d(0, -1, 0)));
  // Outside the corner, in front of neither face: no plane (the west face's plane extended
  // would otherwise push a tip at E > -1 hard).
  EXPECT_FALSE(planeUnder(s, {3.5, -1.5, -1.5}, 0.02).valid);
  const LocalPlane c = planeUnder({tank()}, {10, -3.05, -1}, 0.02);
  ASSERT_TRUE(c.valid);
  EXPECT_TRUE(c.point.isApprox(Vector3d(10, -3, -1)));
}
