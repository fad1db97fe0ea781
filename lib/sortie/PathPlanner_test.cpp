// The path around the structure keeps its clearance everywhere and is the short way round.
#include <gtest/gtest.h>

#include "sortie/PathPlanner.hpp"

using namespace omnindt::sortie;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {
Surface wall(Vector3d center, Vector3d normal, double width) {
  Surface s;
  s.kind = Surface::Kind::kWall;
  s.wall.center = center;
  s.wall.normal = normal.normalized();
  s.wall.width_m = width;
  s.wall.height_m = 4;
  return s;
}
// Smallest horizontal distance from the path (sampled every centimetre) to the structure.
double closest(const std::vector<Surface> &structure, const std::vector<Vector2d> &path) {
  double best = 1e9;
  for (size_t i = 1; i < path.size(); ++i) {
    const double l = (path[i] - path[i - 1]).norm();
    for (double s = 0; s <= l; s += 0.01) {
      const Vector2d p = path[i - 1] + (path[i] - path[i - 1]) * (l > 0 ? s / l : 0.0);
      for (const Surface &f : structure) best = std::min(best, f.distance(Vector3d(p.x(), p.y(), -2.0)));
    }
  }
  return best;
}
}  // namespace

TEST(SortiePath, AroundTheCornerOfTwoWallsWithTheClearance) {
  const std::vector<Surface> s = {wall({4, 1.5, -2}, {-1, 0, 0}, 5), wall({6.5, -1, -2}, {0, -1, 0}, 5)};
  const PathPlanner planner(s, 1.0);
  const Vector2d start(2.5, 2.0), goal(6.0, -2.5);  // in front of the south face, then of the west face
  EXPECT_FALSE(planner.visible(start, goal));       // straight across would cut the corner
  const auto path = planner.plan(start, goal);
  ASSERT_TRUE(path) << path.error();
  EXPECT_GE(path.value().size(), 3u);
  EXPECT_GE(closest(s, path.value()), 1.0 - 1e-6);
  // Around the corner at (4, -1): via (3, -2); not around the far ends.
  const double shortest = (Vector2d(3, -2) - start).norm() + (goal - Vector2d(3, -2)).norm();
  EXPECT_NEAR(pathLength(path.value()), shortest, 0.02);
}

TEST(SortiePath, StraightWhenNothingIsInTheWayAndRefusedInsideTheClearance) {
  const std::vector<Surface> s = {wall({4, 1.5, -2}, {-1, 0, 0}, 5)};
  const PathPlanner planner(s, 1.0);
  const auto path = planner.plan({0, 0}, {2.5, 3.0});
  ASSERT_TRUE(path);
  EXPECT_EQ(path.value().size(), 2u);
  EXPECT_FALSE(planner.plan({3.5, 0}, {0, 0}));  // start 0.5 m from the wall
  EXPECT_TRUE(planner.blocked({3.5, 0}));
  EXPECT_FALSE(planner.blocked({2.9, 0}));
}

TEST(SortiePath, AroundATank) {
  Surface tank;
  tank.kind = Surface::Kind::kCylinder;
  tank.cylinder.axis = {5, 0};
  tank.cylinder.radius_m = 2;
  tank.cylinder.top_m = -6;
  tank.cylinder.bottom_m = 0;
  const PathPlanner planner({tank}, 0.8);
  const auto path = planner.plan({0, 0}, {10, 0.5});
  ASSERT_TRUE(path) << path.error();
  EXPECT_GE(closest({tank}, path.value()), 0.8 - 1e-6);
  EXPECT_LT(pathLength(path.value()), 10.0 + 2.0 * 2.8);  // well under going round the far side
}
