#pragma once
// A route for the offboard setpoint: a 3D polyline with a yaw at every vertex, flown leg by leg,
// stopping at each vertex. Each leg follows one trapezoidal profile of its progress σ ∈ [0, 1]
// whose speed and acceleration limits keep both the translation (speed, accel) and the yaw
// (yaw_rate_rad_s, yaw_accel_rad_s2) within bounds, so position, velocity, acceleration, yaw and
// yaw rate are consistent (the position controller gets the velocity and acceleration as feed-forward).
// Pure: the setpoint is a function of the time since the route started.

#include <limits>
#include <vector>

#include <Eigen/Core>

namespace omnindt::sortie {

struct Waypoint {
  Eigen::Vector3d position{Eigen::Vector3d::Zero()};  // NED [m]
  double yaw_rad{0.0};
  double speed_m_s{std::numeric_limits<double>::infinity()};  // cap on the speed of the leg that ends here
};

struct RouteLimits {
  double speed_m_s{1.0};
  double accel_m_s2{0.5};
  double yaw_rate_rad_s{0.5};
  double yaw_accel_rad_s2{0.5};
};

struct RouteSetpoint {
  Eigen::Vector3d position{Eigen::Vector3d::Zero()};
  Eigen::Vector3d velocity{Eigen::Vector3d::Zero()};
  Eigen::Vector3d acceleration{Eigen::Vector3d::Zero()};
  double yaw_rad{0.0}, yawspeed_rad_s{0.0};
  bool done{false};  // at the last vertex
};

// Wraps an angle to (-π, π].
double wrapPi(double a);

class Route {
 public:
  Route() = default;
  // At least one waypoint; limits finite and > 0 (else the route is the first waypoint, held).
  Route(std::vector<Waypoint> waypoints, const RouteLimits &limits);
  RouteSetpoint at(double t) const;  // t: seconds since the start (clamped to [0, duration])
  double duration() const { return duration_; }
  double length() const;             // translation [m]
  const std::vector<Waypoint> &waypoints() const { return waypoints_; }
  bool empty() const { return waypoints_.empty(); }

 private:
  struct Leg {
    double start{0}, duration{0};
    double vmax{0}, amax{0};  // of σ
    double accel_time_s{0};   // ramp duration (= duration / 2 for a triangle)
  };
  std::vector<Waypoint> waypoints_;
  std::vector<Leg> legs_;
  double duration_{0};
};

}  // namespace omnindt::sortie
