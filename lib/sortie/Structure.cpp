#include "sortie/Structure.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace omnindt::sortie {

Eigen::Vector3d Wall::along() const { return Eigen::Vector3d::UnitZ().cross(normal).normalized(); }

namespace {

Eigen::Vector2d horizontal(const Eigen::Vector3d &p) { return {p.x(), p.y()}; }

// Radial unit vector of the cylinder at p (east if p is on the axis).
Eigen::Vector3d radial(const Cylinder &c, const Eigen::Vector3d &p) {
  const Eigen::Vector2d r = horizontal(p) - c.axis;
  if (r.norm() < 1e-9) return Eigen::Vector3d::UnitY();
  const Eigen::Vector2d u = r.normalized();
  return {u.x(), u.y(), 0.0};
}

double outsideInterval(double x, double lo, double hi) { return x < lo ? lo - x : (x > hi ? x - hi : 0.0); }

}  // namespace

double Surface::signedDistance(const Eigen::Vector3d &p) const {
  if (kind == Kind::kWall) return (p - wall.center).dot(wall.normal);
  return (horizontal(p) - cylinder.axis).norm() - cylinder.radius_m;
}

Eigen::Vector3d Surface::normalAt(const Eigen::Vector3d &p) const {
  return kind == Kind::kWall ? wall.normal : radial(cylinder, p);
}

double Surface::outsideExtent(const Eigen::Vector3d &p) const {
  if (kind == Kind::kWall) {
    const Eigen::Vector3d d = p - wall.center;
    const double u = outsideInterval(d.dot(wall.along()), -0.5 * wall.width_m, 0.5 * wall.width_m);
    const double v = outsideInterval(d.z(), -0.5 * wall.height_m, 0.5 * wall.height_m);
    return std::hypot(u, v);
  }
  return outsideInterval(p.z(), cylinder.top_m, cylinder.bottom_m);
}

Eigen::Vector3d Surface::closestPoint(const Eigen::Vector3d &p) const {
  if (kind == Kind::kWall) {
    const Eigen::Vector3d d = p - wall.center;
    const double u = std::clamp(d.dot(wall.along()), -0.5 * wall.width_m, 0.5 * wall.width_m);
    const double v = std::clamp(d.z(), -0.5 * wall.height_m, 0.5 * wall.height_m);
    return wall.center + u * wall.along() + v * Eigen::Vector3d::UnitZ();
  }
  const Eigen::Vector3d r = radial(cylinder, p);
  return {cylinder.axis.x() + cylinder.radius_m * r.x(), cylinder.axis.y() + cylinder.radius_m * r.y(),
          std::clamp(p.z(), cylinder.top_m, cylinder.bottom_m)};
}

double Surface::distance(const Eigen::Vector3d &p) const {
  if (kind == Kind::kWall) return (p - closestPoint(p)).norm();
  const double radial_out = std::max((horizontal(p) - cylinder.axis).norm() - cylinder.radius_m, 0.0);
  return std::hypot(radial_out, outsideInterval(p.z(), cylinder.top_m, cylinder.bottom_m));
}

const Surface *nearest(const std::vector<Surface> &structure, const Eigen::Vector3d &p) {
  const Surface *best = nullptr;
  double best_distance = std::numeric_limits<double>::infinity();
  for (const Surface &s : structure) {
    const double d = s.distance(p);
    if (d < best_distance) {
      best_distance = d;
      best = &s;
    }
  }
  return best;
}

LocalPlane planeUnder(const std::vector<Surface> &structure, const Eigen::Vector3d &tip, double extent_margin) {
  LocalPlane plane;
  plane.surface = nearest(structure, tip);
  if (plane.surface == nullptr || !tip.allFinite()) return plane;
  plane.valid = plane.surface->outsideExtent(tip) <= extent_margin;
  plane.normal = plane.surface->normalAt(tip);
  plane.point = plane.surface->kind == Surface::Kind::kWall ? plane.surface->wall.center : plane.surface->closestPoint(tip);
  return plane;
}

}  // namespace omnindt::sortie
