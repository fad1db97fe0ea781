#pragma once
// The inspected structure as simple primitives, in world NED: vertical wall rectangles and
// vertical cylinders (a tank shell). One description serves the plan's validation (is a point on
// its surface, does its normal agree), the sortie's path (clearance from the structure) and the
// SITL world (the contact surface under the probe).
// Limits: walls and cylinder axes are vertical (the sortie faces horizontal normals); a wall is
// a thin plate (both faces are surface, the normal names the inspected one).

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace omnindt::sortie {

struct Wall {
  Eigen::Vector3d center{Eigen::Vector3d::Zero()};  // NED [m]
  Eigen::Vector3d normal{-Eigen::Vector3d::UnitX()};  // outward (towards the inspector), horizontal, unit
  double width_m{1.0};   // along the wall, horizontal
  double height_m{1.0};  // vertical
  // The wall's horizontal in-plane axis: down x normal (so that (along, up, normal) is right-handed).
  Eigen::Vector3d along() const;
};

struct Cylinder {
  Eigen::Vector2d axis{Eigen::Vector2d::Zero()};  // north, east of the vertical axis [m]
  double radius_m{1.0};
  double top_m{-2.0};    // down coordinate of the top (NED: above = more negative)
  double bottom_m{0.0};  // down coordinate of the bottom
};

struct Surface {
  enum class Kind { kWall, kCylinder };
  std::string id;
  Kind kind{Kind::kWall};
  Wall wall;
  Cylinder cylinder;

  // Signed distance of p from the surface along its outward normal (> 0 in front, < 0 behind).
  double signedDistance(const Eigen::Vector3d &p) const;
  // The outward normal at the surface point nearest p (horizontal, unit).
  Eigen::Vector3d normalAt(const Eigen::Vector3d &p) const;
  // How far p lies outside the surface's extent, measured in the surface (0 within it) [m].
  double outsideExtent(const Eigen::Vector3d &p) const;
  // Distance from p to the surface as a solid (a wall's rectangle, the cylinder's shell and
  // inside) [m]: what clearance is measured against.
  double distance(const Eigen::Vector3d &p) const;
  // The surface point nearest p (projected into the extent).
  Eigen::Vector3d closestPoint(const Eigen::Vector3d &p) const;
};

// The surface nearest p (by distance), or nullptr for an empty structure.
const Surface *nearest(const std::vector<Surface> &structure, const Eigen::Vector3d &p);

// The plane a probe tip at `tip` would touch: the nearest surface's tangent plane at the point
// nearest the tip, valid when the tip lies within that surface's extent (+ margin), so that a
// wall's infinite plane never acts beyond the wall's edge (e.g. near a corner of two walls).
struct LocalPlane {
  bool valid{false};
  const Surface *surface{nullptr};
  Eigen::Vector3d point{Eigen::Vector3d::Zero()};
  Eigen::Vector3d normal{-Eigen::Vector3d::UnitX()};
};
LocalPlane planeUnder(const std::vector<Surface> &structure, const Eigen::Vector3d &tip, double extent_margin);

}  // namespace omnindt::sortie
