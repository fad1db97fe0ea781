#pragma once
// A horizontal path that keeps a clearance from the structure: the shortest polyline around the
// surfaces inflated by the clearance (walls as rectangles around their segment, cylinders as a
// circumscribed 16-gon), through the corners of those shapes (a visibility graph, Dijkstra).
// Heights are not planned: the surfaces are taken as reaching from the ground up (conservative
// for walls and tanks standing on the ground); the caller interpolates z along the path.
// Start and goal must lie outside every inflated surface (the sortie leaves and reaches a
// point along its normal, outside this planner).

#include <vector>

#include <Eigen/Core>

#include "sortie/Structure.hpp"
#include "util/Expected.hpp"

namespace omnindt::sortie {

class PathPlanner {
 public:
  PathPlanner(const std::vector<Surface> &structure, double clearance);
  // The polyline from start to goal (both included), or why there is none.
  Expected<std::vector<Eigen::Vector2d>> plan(const Eigen::Vector2d &start, const Eigen::Vector2d &goal) const;
  // p inside an inflated surface (by more than a millimetre)?
  bool blocked(const Eigen::Vector2d &p) const;
  bool visible(const Eigen::Vector2d &a, const Eigen::Vector2d &b) const;
  const std::vector<std::vector<Eigen::Vector2d>> &obstacles() const { return polygons_; }

 private:
  std::vector<std::vector<Eigen::Vector2d>> polygons_;  // convex, counter-clockwise in (north, east)
};

double pathLength(const std::vector<Eigen::Vector2d> &path);

}  // namespace omnindt::sortie
