#include "sortie/PathPlanner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

namespace omnindt::sortie {

namespace {

constexpr double kEps = 1e-3;  // m: touching an inflated boundary is not entering it
constexpr int kCylinderSides = 16;

Eigen::Vector2d h(const Eigen::Vector3d &v) { return {v.x(), v.y()}; }

double cross(const Eigen::Vector2d &a, const Eigen::Vector2d &b) { return a.x() * b.y() - a.y() * b.x(); }

// Orders a convex polygon's vertices counter-clockwise (in the (north, east) plane).
void orient(std::vector<Eigen::Vector2d> &poly) {
  double area = 0;
  for (size_t i = 0; i < poly.size(); ++i) area += cross(poly[i], poly[(i + 1) % poly.size()]);
  if (area < 0) std::reverse(poly.begin(), poly.end());
}

// Projection interval of points on an axis.
template <class It>
void project(It begin, It end, const Eigen::Vector2d &axis, double &lo, double &hi) {
  lo = std::numeric_limits<double>::infinity();
  hi = -lo;
  for (It it = begin; it != end; ++it) {
    const double d = it->dot(axis);
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
}

// Does segment ab enter the convex polygon's interior by more than kEps? (separating axes)
bool enters(const std::vector<Eigen::Vector2d> &poly, const Eigen::Vector2d &a, const Eigen::Vector2d &b) {
  std::vector<Eigen::Vector2d> axes;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d e = poly[(i + 1) % poly.size()] - poly[i];
    axes.emplace_back(-e.y(), e.x());
  }
  const Eigen::Vector2d s = b - a;
  if (s.norm() > 1e-12) axes.emplace_back(-s.y(), s.x());
  const Eigen::Vector2d seg[2] = {a, b};
  for (Eigen::Vector2d axis : axes) {
    if (axis.norm() < 1e-12) continue;
    axis.normalize();
    double plo, phi, slo, shi;
    project(poly.begin(), poly.end(), axis, plo, phi);
    project(std::begin(seg), std::end(seg), axis, slo, shi);
    if (shi <= plo + kEps || slo >= phi - kEps) return false;  // separated (or only touching)
  }
  return true;
}

bool inside(const std::vector<Eigen::Vector2d> &poly, const Eigen::Vector2d &p) {
  for (size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d e = poly[(i + 1) % poly.size()] - poly[i];
    if (cross(e, p - poly[i]) / e.norm() <= kEps) return false;
  }
  return true;
}

}  // namespace

PathPlanner::PathPlanner(const std::vector<Surface> &structure, double clearance) {
  for (const Surface &s : structure) {
    std::vector<Eigen::Vector2d> poly;
    if (s.kind == Surface::Kind::kWall) {
      const Eigen::Vector2d c = h(s.wall.center), u = h(s.wall.along()).normalized(), n = h(s.wall.normal).normalized();
      const double half = 0.5 * s.wall.width_m + clearance;
      for (const double su : {-1.0, 1.0}) {
        for (const double sn : {-1.0, 1.0}) poly.push_back(c + su * half * u + sn * clearance * n);
      }
      std::swap(poly[2], poly[3]);  // a loop: (-,-) (-,+) (+,+) (+,-)
    } else {
      const double r = (s.cylinder.radius_m + clearance) / std::cos(M_PI / kCylinderSides);
      for (int k = 0; k < kCylinderSides; ++k) {
        const double a = 2.0 * M_PI * k / kCylinderSides;
        poly.push_back(s.cylinder.axis + r * Eigen::Vector2d(std::cos(a), std::sin(a)));
      }
    }
    orient(poly);
    polygons_.push_back(std::move(poly));
  }
}

bool PathPlanner::blocked(const Eigen::Vector2d &p) const {
  return std::any_of(polygons_.begin(), polygons_.end(), [&](const auto &poly) { return inside(poly, p); });
}

bool PathPlanner::visible(const Eigen::Vector2d &a, const Eigen::Vector2d &b) const {
  return std::none_of(polygons_.begin(), polygons_.end(), [&](const auto &poly) { return enters(poly, a, b); });
}

Expected<std::vector<Eigen::Vector2d>> PathPlanner::plan(const Eigen::Vector2d &start, const Eigen::Vector2d &goal) const {
  using Path = std::vector<Eigen::Vector2d>;
  if (blocked(start)) return Expected<Path>::failure("the start is within the clearance of the structure");
  if (blocked(goal)) return Expected<Path>::failure("the goal is within the clearance of the structure");
  std::vector<Eigen::Vector2d> nodes = {start, goal};
  // Corners pushed out by a millimetre more, so that they lie outside their own polygon.
  for (const auto &poly : polygons_) {
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    for (const auto &v : poly) centre += v / static_cast<double>(poly.size());
    for (const auto &v : poly) {
      const Eigen::Vector2d out = v + 2.0 * kEps * (v - centre).normalized();
      if (!blocked(out)) nodes.push_back(out);
    }
  }
  const size_t n = nodes.size();
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  std::vector<size_t> prev(n, n);
  using Item = std::pair<double, size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  dist[0] = 0;
  queue.push({0.0, 0});
  while (!queue.empty()) {
    const auto [d, i] = queue.top();
    queue.pop();
    if (d > dist[i]) continue;
    if (i == 1) break;
    for (size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      const double nd = d + (nodes[j] - nodes[i]).norm();
      if (nd < dist[j] && visible(nodes[i], nodes[j])) {
        dist[j] = nd;
        prev[j] = i;
        queue.push({nd, j});
      }
    }
  }
  if (!std::isfinite(dist[1])) return Expected<Path>::failure("no path keeps the clearance from the structure");
  Path path;
  for (size_t i = 1; i != n; i = prev[i]) {
    path.push_back(nodes[i]);
    if (i == 0) break;
  }
  std::reverse(path.begin(), path.end());
  return path;
}

double pathLength(const std::vector<Eigen::Vector2d> &path) {
  double l = 0;
  for (size_t i = 1; i < path.size(); ++i) l += (path[i] - path[i - 1]).norm();
  return l;
}

}  // namespace omnindt::sortie
