#include "allocation/TiltRotorAllocator.hpp"

#include "allocation/DualActiveSetQp.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace omnindt::allocation {
namespace {

constexpr double kExactTolerance = 1e-9;
constexpr double kTiltMotionSoftening = 0.05;  // of unit max thrust, see reduceTiltMotion()
constexpr double kTiltMotionNegligible = 1e-14;  // (chord)², below this the null-space goal is met
// Weight of the thrust deviation from the min-norm solution in the null-space goal, per
// (mean unit max thrust)²: 1 N more squeeze on each of four 23.8 N units costs as much as
// ~25 mrad of tilt motion. Without it a mode whose effect on the angles vanishes as sin(alpha)
// (the alternating V "squeeze" of the octa at hover) gets a near-singular Gauss-Newton step
// that drives rotors into their thrust limits to save micro-radians of tilt motion. It is also
// what pulls the null space back to min-norm: at 1e-2 a unit held at its thrust limit (a failed
// rotor) let the others' angles creep for seconds; at 1e-1 they settle within ~0.1 s.
constexpr double kThrustDeviationWeight = 1e-1;

// Torque-first solve: small penalties on the deviation from the min-norm answer, per mean squared
// column norm of A, that pick one solution among those with the same weighted residual. The
// thrust part keeps the rotors from a squeeze (alternating thrusts on tilted units) that buys a
// little force with large thrust swings: at 1e-2, 1 N of force error is worth 10 N of thrust.
constexpr double kTorqueFirstTiltPenalty = 1e-2;
constexpr double kTorqueFirstThrustPenalty = 1e-2;

// The limits are linear in the Voliro variables u_j = F_j (cos alpha_j, sin alpha_j) except the
// thrust circle |u_j| <= F_max, which a solve replaces by its tangent at a linearisation angle and
// later solves move to where the unit ended up (a few rounds reach 1e-12 relative).
constexpr int kLinearisationRounds = 8;
constexpr double kThrustOvershoot = 1e-12;  // relative: |u_j| above F_max that asks for another round
constexpr double kLinearisationConverged = 1e-10;  // rad: angle change that no longer needs one
// An angle window wider than this is narrowed around the linearisation angle for one solve, so
// that "alpha in the window" stays a convex wedge (two half-planes); later rounds move it on.
constexpr double kWidestWedge = 2.0 * std::numbers::pi / 3.0;
constexpr double kEdgeTolerance = 1e-9;  // rad: an angle this close to its window edge is at it

/// |(x, y)|; the values are forces in newtons, so no overflow care (std::hypot) is needed.
double magnitude(double x, double y) { return std::sqrt(x * x + y * y); }

double wrapPi(double angle) {
  // Differences of two angles in [-pi, pi] mostly need no wrap: skip the (slow) remainder.
  if (angle >= -std::numbers::pi && angle <= std::numbers::pi) return angle;
  return std::remainder(angle, 2.0 * std::numbers::pi);
}

/// atan2 on the branch closest to the previous angle (no ±pi jump).
double angleNear(double vertical, double lateral, double previous) {
  return previous + wrapPi(std::atan2(lateral, vertical) - previous);
}

Eigen::Vector2d direction(double angle) { return {std::cos(angle), std::sin(angle)}; }

}  // namespace

const char* toString(AllocationError error) {
  switch (error) {
    case AllocationError::kOk: return "ok";
    case AllocationError::kNotConfigured: return "allocator not configured";
    case AllocationError::kNonFiniteSetpoint: return "non-finite wrench setpoint";
    case AllocationError::kInvalidTimeStep: return "invalid time step";
    case AllocationError::kInvalidState: return "non-finite or negative value in the allocator state";
  }
  return "unknown";
}

// What each unit may do in this cycle.
struct TiltRotorAllocator::CycleLimits {
  int unit_count{0};
  std::array<bool, kMaxTiltUnits> active{};
  std::array<bool, kMaxTiltUnits> held{};        // low thrust: angle kept at `previous`
  std::array<double, kMaxTiltUnits> previous{};  // last angle, within the range
  std::array<double, kMaxTiltUnits> low{};       // angle window: range ∩ previous ± rate·dt
  std::array<double, kMaxTiltUnits> high{};
  std::array<double, kMaxTiltUnits> range_min{};
  std::array<double, kMaxTiltUnits> range_max{};
  std::array<double, kMaxTiltUnits> thrust_min{};
  std::array<double, kMaxTiltUnits> thrust_max{};
  // (cos, sin) of previous, low and high: by addDirections(), for the constrained solves only.
  std::array<Eigen::Vector2d, kMaxTiltUnits> previous_direction{};
  std::array<Eigen::Vector2d, kMaxTiltUnits> low_direction{};
  std::array<Eigen::Vector2d, kMaxTiltUnits> high_direction{};

  void addDirections() {
    for (int j = 0; j < unit_count; ++j) {
      previous_direction[j] = direction(previous[j]);
      // Usually previous ∓ the same step: one rotation each instead of two more sincos.
      const double down = previous[j] - low[j];
      const double up = high[j] - previous[j];
      const Eigen::Vector2d& e = previous_direction[j];
      const Eigen::Vector2d turn_down = direction(down);
      const Eigen::Vector2d turn_up = up == down ? turn_down : direction(up);
      low_direction[j] = {e(0) * turn_down(0) + e(1) * turn_down(1), e(1) * turn_down(0) - e(0) * turn_down(1)};
      high_direction[j] = {e(0) * turn_up(0) - e(1) * turn_up(1), e(1) * turn_up(0) + e(0) * turn_up(1)};
    }
  }
};

// A QP over u = offset + map x: exact solve x = null-space coordinates, torque-first x = the
// working units' columns.
struct TiltRotorAllocator::QpSpace {
  Eigen::Matrix<double, kMaxColumns, Eigen::Dynamic, 0, kMaxColumns, kMaxColumns> map;
  Eigen::Matrix<double, kMaxColumns, 1> offset{Eigen::Matrix<double, kMaxColumns, 1>::Zero()};
  QpMatrix hessian;
  QpVector gradient;
};

// One constraint of one unit, in that unit's (V, L): c' u_j >= d (or = d).
struct TiltRotorAllocator::UnitConstraint {
  int unit{0};
  bool thrust_max{false};  // the tangent of the thrust circle
  Eigen::Vector2d normal{Eigen::Vector2d::Zero()};
  double bound{0.0};
  bool equality{false};
};

ConfigureError TiltRotorAllocator::configure(const AirframeGeometry& geometry,
                                             const AllocatorParameters& parameters,
                                             RotorMask failed_rotors) {
  if (!(parameters.hold_enter_ratio >= 0.0 && parameters.hold_exit_ratio >= parameters.hold_enter_ratio &&
        parameters.hold_exit_ratio < 1.0 && parameters.torque_priority_weight >= 1.0 &&
        std::isfinite(parameters.torque_priority_weight) && parameters.least_tilt_iterations >= 0)) {
    return ConfigureError::kBadLimits;
  }
  Effectiveness effectiveness;
  if (const ConfigureError e = computeEffectiveness(geometry, failed_rotors, effectiveness);
      e != ConfigureError::kOk) {
    return e;
  }

  // A+ and the null space over the working units' columns only, so that neither ever
  // commands a unit without rotors.
  std::array<int, kMaxColumns> column_index{};
  int columns = 0;
  for (int j = 0; j < effectiveness.unit_count; ++j) {
    if (!effectiveness.units[j].active) continue;
    column_index[columns++] = 2 * j;
    column_index[columns++] = 2 * j + 1;
  }
  pinv_.setZero();
  null_basis_.setZero();
  null_dimension_ = 0;
  if (columns > 0) {
    Eigen::MatrixXd reduced(6, columns);
    for (int c = 0; c < columns; ++c) reduced.col(c) = effectiveness.matrix.col(column_index[c]);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(reduced, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::VectorXd& sigma = svd.singularValues();
    const double threshold = 1e-9 * sigma(0);
    int rank = 0;
    while (rank < sigma.size() && sigma(rank) > threshold) ++rank;
    const Eigen::MatrixXd reduced_pinv = svd.matrixV().leftCols(rank) *
                                         sigma.head(rank).cwiseInverse().asDiagonal() *
                                         svd.matrixU().leftCols(rank).transpose();
    const Eigen::MatrixXd reduced_null = svd.matrixV().rightCols(columns - rank);
    null_dimension_ = columns - rank;
    for (int c = 0; c < columns; ++c) {
      pinv_.row(column_index[c]) = reduced_pinv.row(c);
      null_basis_.row(column_index[c]).head(null_dimension_) = reduced_null.row(c);
    }
  }
  double thrust_scale = 0.0;
  int active_units = 0;
  for (int j = 0; j < effectiveness.unit_count; ++j) {
    if (!effectiveness.units[j].active) continue;
    thrust_scale += effectiveness.units[j].thrust_max_n;
    ++active_units;
  }
  thrust_scale = active_units > 0 ? thrust_scale / active_units : 1.0;
  null_prior_weight_ = kThrustDeviationWeight / (thrust_scale * thrust_scale);
  double column_norms = 0.0;
  for (int c = 0; c < columns; ++c) column_norms += effectiveness.matrix.col(column_index[c]).squaredNorm();
  column_scale_ = columns > 0 ? column_norms / columns : 1.0;
  geometry_ = geometry;
  parameters_ = parameters;
  effectiveness_ = effectiveness;
  configured_ = true;
  return ConfigureError::kOk;
}

namespace {


// The null-space goal for a null space of dimension K (Eigen::Dynamic: any, at most
// kMaxColumns), see TiltRotorAllocator::reduceTiltMotion().
template <int K>
void reduceTiltMotionIn(const Effectiveness& effectiveness, const Eigen::Matrix<double, kMaxColumns, kMaxColumns>& basis,
                        int k, int iterations, double prior_weight, Eigen::Matrix<double, kMaxColumns, 1>& u,
                        const AllocatorState& state) {
  using Columns = Eigen::Matrix<double, kMaxColumns, 1>;
  using Square = Eigen::Matrix<double, K, K, 0, (K == Eigen::Dynamic ? kMaxColumns : K),
                               (K == Eigen::Dynamic ? kMaxColumns : K)>;
  using Step = Eigen::Matrix<double, K, 1, 0, (K == Eigen::Dynamic ? kMaxColumns : K), 1>;
  const int n = effectiveness.unit_count;

  std::array<Eigen::Vector2d, kMaxTiltUnits> previous{};
  std::array<double, kMaxTiltUnits> softening{};
  for (int j = 0; j < n; ++j) {
    previous[j] = direction(state.angle_rad[j]);
    softening[j] = kTiltMotionSoftening * effectiveness.units[j].thrust_max_n;
  }
  // Tilt-motion cost of x = u0 + N z plus the thrust-deviation prior prior_weight |z|².
  auto evaluate = [&](const Columns& x, const Step& z) {
    double cost = prior_weight * z.squaredNorm();
    for (int j = 0; j < n; ++j) {
      const double thrust = magnitude(x(2 * j), x(2 * j + 1));
      if (!effectiveness.units[j].active || thrust <= 0.0) continue;
      const Eigen::Vector2d r = (x.segment<2>(2 * j) / thrust - previous[j]) * (thrust / (thrust + softening[j]));
      cost += r.squaredNorm();
    }
    return cost;
  };

  Step z = Step::Zero(k);  // u0 = A+ w is orthogonal to the null space
  double cost = evaluate(u, z);
  for (int iteration = 0; iteration < iterations && cost > kTiltMotionNegligible; ++iteration) {
    // J_j = n_j (n_j' B_j) / (F_j + c_j) with B_j the unit's two rows of the basis: the normal
    // matrix is a sum of rank-one terms g_j g_j', g_j = B_j' n_j / (F_j + c_j).
    Square normal = Square::Zero(k, k);
    Step gradient = prior_weight * z;
    for (int j = 0; j < n; ++j) {
      const double thrust = magnitude(u(2 * j), u(2 * j + 1));
      if (!effectiveness.units[j].active || thrust <= 0.0) continue;
      const Eigen::Vector2d e(u(2 * j) / thrust, u(2 * j + 1) / thrust);
      const Eigen::Vector2d normal_direction(-e(1), e(0));
      const double scale = 1.0 / (thrust + softening[j]);
      const Step g = scale * (basis.template block<2, K>(2 * j, 0, 2, k).transpose() * normal_direction);
      // n' r_j with r_j = s_j (e - e_prev), s_j = F_j scale.
      const double along = -thrust * scale * normal_direction.dot(previous[j]);
      normal.noalias() += g * g.transpose();
      gradient.noalias() += along * g;
    }
    normal.diagonal().array() += prior_weight + 1e-9 * (1.0 + normal.trace());
    const Step step = -normal.llt().solve(gradient);
    const Step trial_z = z + step;
    const Columns trial = u + basis.template block<kMaxColumns, K>(0, 0, kMaxColumns, k) * step;
    const double trial_cost = evaluate(trial, trial_z);
    if (!(trial_cost < cost)) break;
    u = trial;
    z = trial_z;
    cost = trial_cost;
  }
}

}  // namespace

void TiltRotorAllocator::reduceTiltMotion(Columns& u, const AllocatorState& state) const {
  // Residual per unit (2-vector): r_j = s_j (e(alpha_j) - e(alpha_prev,j)) with e(a) = (cos a,
  // sin a) = u_j / F_j and s_j = F_j / (F_j + c_j). |r_j| = 2 s_j |sin(d_alpha_j / 2)|, i.e. the
  // angle motion (chord for arc, same minimiser to second order, no atan2 needed), fading out
  // for nearly idle units whose angle is ill-defined and held anyway.
  // Jacobian with s_j frozen: d r_j / d u_j = s_j n_j n_j' / F_j = n_j n_j' / (F_j + c_j).
  // Plus prior_weight |z|² on the null-space coordinates z of u - A+ w (thrust deviation
  // from the min-norm solution), which keeps the step bounded in weakly observable modes.
  if (null_dimension_ == 2) {
    reduceTiltMotionIn<2>(effectiveness_, null_basis_, 2, parameters_.least_tilt_iterations, null_prior_weight_, u,
                          state);
  } else {
    reduceTiltMotionIn<Eigen::Dynamic>(effectiveness_, null_basis_, null_dimension_,
                                       parameters_.least_tilt_iterations, null_prior_weight_, u, state);
  }
}

TiltRotorAllocator::CycleLimits TiltRotorAllocator::cycleLimits(const Columns& candidate, double dt_s,
                                                                const AllocatorState& state) const {
  CycleLimits limits;
  limits.unit_count = effectiveness_.unit_count;
  for (int j = 0; j < limits.unit_count; ++j) {
    const TiltUnitGeometry& unit = geometry_.units[j];
    const TiltUnitModel& model = effectiveness_.units[j];
    const bool fixed = (state.fixed_units >> j) & 1u;
    const double previous =
        std::clamp(fixed ? state.fixed_angle_rad[j] : state.angle_rad[j], unit.angle_min_rad, unit.angle_max_rad);
    const double step = fixed ? 0.0 : unit.rate_limit_rad_s * dt_s;
    limits.active[j] = model.active;
    limits.previous[j] = previous;
    limits.range_min[j] = unit.angle_min_rad;
    limits.range_max[j] = unit.angle_max_rad;
    limits.low[j] = std::max(unit.angle_min_rad, previous - step);
    limits.high[j] = std::min(unit.angle_max_rad, previous + step);
    limits.thrust_min[j] = model.thrust_min_n;
    limits.thrust_max[j] = model.thrust_max_n;
    if (!model.active) continue;
    // Hold hysteresis on the candidate's thrust: the angle of a nearly idle unit is ill-defined.
    const double demanded = candidate.segment<2>(2 * j).norm();
    const double threshold =
        (state.angle_held[j] ? parameters_.hold_exit_ratio : parameters_.hold_enter_ratio) * model.thrust_max_n;
    limits.held[j] = fixed || demanded < threshold;
  }
  return limits;
}

bool TiltRotorAllocator::withinLimits(const Columns& u, const CycleLimits& limits) const {
  for (int j = 0; j < limits.unit_count; ++j) {
    if (!limits.active[j]) continue;
    if (limits.held[j]) return false;
    const double thrust = magnitude(u(2 * j), u(2 * j + 1));
    const double angle = angleNear(u(2 * j), u(2 * j + 1), limits.previous[j]);
    if (thrust > limits.thrust_max[j] || thrust < limits.thrust_min[j] || angle < limits.low[j] ||
        angle > limits.high[j]) {
      return false;
    }
  }
  return true;
}

std::array<double, kMaxTiltUnits> TiltRotorAllocator::initialLinearisation(const CycleLimits& limits) const {
  // Where the unit is now: in steady saturation the answer stays there (one round); a unit that
  // moves to its window edge at full thrust needs a second round.
  std::array<double, kMaxTiltUnits> angle{};
  for (int j = 0; j < limits.unit_count; ++j) angle[j] = limits.previous[j];
  return angle;
}

int TiltRotorAllocator::unitConstraints(const CycleLimits& limits, int j, double linearisation,
                                        std::array<UnitConstraint, 4>& out) const {
  int count = 0;
  auto add = [&](Eigen::Vector2d normal, double bound, bool equality, bool thrust_max = false) {
    out[count++] = UnitConstraint{j, thrust_max, normal, bound, equality};
  };
  const bool at_previous = linearisation == limits.previous[j];
  const Eigen::Vector2d e = at_previous ? limits.previous_direction[j] : direction(linearisation);
  if (limits.held[j]) {
    // Thrust along the previous direction only.
    const Eigen::Vector2d& along = limits.previous_direction[j];
    add({-along(1), along(0)}, 0.0, true);
    add(along, limits.thrust_min[j], false);
    add(-along, -limits.thrust_max[j], false);
    return count;
  }
  Eigen::Vector2d low = limits.low_direction[j];
  Eigen::Vector2d high = limits.high_direction[j];
  if (limits.high[j] - limits.low[j] > kWidestWedge) {
    low = direction(std::max(limits.low[j], linearisation - 0.5 * kWidestWedge));
    high = direction(std::min(limits.high[j], linearisation + 0.5 * kWidestWedge));
  }
  // alpha >= low: sin(alpha - low) >= 0; alpha <= high: sin(high - alpha) >= 0 (wedge narrower than pi).
  add({-low(1), low(0)}, 0.0, false);
  add({high(1), -high(0)}, 0.0, false);
  // Thrust circle by its tangent at the linearisation angle (outside the circle elsewhere, hence
  // the rounds), and the minimum thrust by the same line (inside |u| >= F_min, conservative).
  add(-e, -limits.thrust_max[j], false, true);
  if (limits.thrust_min[j] > 0.0) add(e, limits.thrust_min[j], false);
  return count;
}

bool TiltRotorAllocator::moveLinearisation(const Columns& u, const CycleLimits& limits,
                                           std::array<double, kMaxTiltUnits>& linearisation) const {
  bool moved = false;
  for (int j = 0; j < limits.unit_count; ++j) {
    if (!limits.active[j] || limits.held[j]) continue;
    const double thrust = magnitude(u(2 * j), u(2 * j + 1));
    const double angle = std::clamp(angleNear(u(2 * j), u(2 * j + 1), limits.previous[j]), limits.low[j],
                                    limits.high[j]);
    const bool over_circle = thrust > limits.thrust_max[j] * (1.0 + kThrustOvershoot);
    const bool wide = limits.high[j] - limits.low[j] > kWidestWedge;
    const bool at_narrowed_edge =
        wide && ((angle <= linearisation[j] - 0.5 * kWidestWedge + kEdgeTolerance && angle > limits.low[j]) ||
                 (angle >= linearisation[j] + 0.5 * kWidestWedge - kEdgeTolerance && angle < limits.high[j]));
    if ((over_circle || at_narrowed_edge) && std::abs(angle - linearisation[j]) > kLinearisationConverged) {
      linearisation[j] = angle;
      moved = true;
    }
  }
  return moved;
}

void TiltRotorAllocator::nullSpaceGoal(const Vector6d& wrench, const Columns& candidate, const CycleLimits& limits,
                                       QpMatrix& hessian, QpVector& gradient) const {
  // The null-space goal of reduceTiltMotion(), linearised at the previous angles: over
  // u = candidate + N z, sum_j (t_prev,j' u_j)² / (F_j + c_j)² (tangential motion, F_j the
  // candidate's thrust) + prior |u - A+ w|². Not centred on the candidate: a limit-bound unit
  // then settles where its own goal puts it instead of drifting along the null space.
  const int k = null_dimension_;
  const Columns min_norm = pinv_ * wrench;
  const QpVector offset = null_basis_.leftCols(k).transpose() * (candidate - min_norm);  // z of the candidate
  if (!parameters_.least_tilt_motion) {
    hessian = QpMatrix::Identity(k, k);  // plain A+: min-norm
    gradient = offset;
    return;
  }
  hessian = null_prior_weight_ * QpMatrix::Identity(k, k);
  gradient = null_prior_weight_ * offset;
  for (int j = 0; j < limits.unit_count; ++j) {
    if (!limits.active[j] || limits.held[j]) continue;
    const double thrust = magnitude(candidate(2 * j), candidate(2 * j + 1));
    const double weight = 1.0 / std::pow(thrust + kTiltMotionSoftening * limits.thrust_max[j], 2);
    const Eigen::Vector2d& e = limits.previous_direction[j];
    const Eigen::Vector2d t(-e(1), e(0));
    const QpVector g = null_basis_.block(2 * j, 0, 2, k).transpose() * t;
    hessian.noalias() += weight * g * g.transpose();
    gradient.noalias() += weight * t.dot(candidate.segment<2>(2 * j)) * g;
  }
  hessian.diagonal().array() += 1e-9 * (1.0 + hessian.trace());
}

QpStatus TiltRotorAllocator::solveInRounds(const QpSpace& space, const CycleLimits& limits, Columns& u,
                                           std::array<double, kMaxTiltUnits>& curvature, std::uint32_t& active_set,
                                           int& solves) const {
  // The sizes the reference octa solves (exact: its 2-D null space; torque first: 4 units' 8
  // columns) at compile time (the infeasible case 3.8 -> 2.4-3.4 us, before the warm start), any
  // other at run time.
  switch (space.hessian.rows()) {
    case 2: return solveInRoundsOf<2>(space, limits, u, curvature, active_set, solves);
    case 8: return solveInRoundsOf<8>(space, limits, u, curvature, active_set, solves);
    default: return solveInRoundsOf<Eigen::Dynamic>(space, limits, u, curvature, active_set, solves);
  }
}

template <int N>
QpStatus TiltRotorAllocator::solveInRoundsOf(const QpSpace& space, const CycleLimits& limits, Columns& u,
                                             std::array<double, kMaxTiltUnits>& curvature, std::uint32_t& active_set,
                                             int& solves) const {
  // Sequential QP over the thrust circles: each round replaces every unit's circle by its tangent
  // at the linearisation angle, adds the circle's curvature times the tangent's last multiplier to
  // the cost (without it a saturated unit hops between window edges from round to round and from
  // cycle to cycle), solves, and moves the linearisation to where the unit ended up. The last
  // solve's active set is tried first (steady saturation: no drops, a third of the steps).
  using Vector = QpVectorOf<N>;
  using Matrix = QpMatrixOf<N>;
  const int dim = static_cast<int>(space.hessian.rows());
  // Unit j's two rows of the map, as a block of compile-time width when N is known.
  auto unitRows = [&](int j) {
    if constexpr (N == Eigen::Dynamic) {
      return space.map.block(2 * j, 0, 2, dim);
    } else {
      return space.map.template block<2, N>(2 * j, 0);
    }
  };
  auto mapColumns = [&]() {
    if constexpr (N == Eigen::Dynamic) {
      return space.map.leftCols(dim);
    } else {
      return space.map.template leftCols<N>();
    }
  };
  std::array<double, kMaxTiltUnits> linearisation = initialLinearisation(limits);
  const double tolerance = qpTolerance();
  const Vector gradient = space.gradient;
  QpStatus status = QpStatus::kOptimal;
  for (int round = 0; round < kLinearisationRounds; ++round) {
    Matrix hessian = space.hessian;
    QpConstraintsOf<N> constraints;
    std::array<int, kMaxQpConstraints> circle_of{};  // unit whose thrust tangent a constraint is, or -1
    for (int j = 0; j < limits.unit_count; ++j) {
      if (!limits.active[j]) continue;
      const auto block = unitRows(j);
      if (curvature[j] > 0.0) {
        const Eigen::Vector2d e = direction(linearisation[j]);
        const Vector g = block.transpose() * Eigen::Vector2d(-e(1), e(0));
        hessian.noalias() += curvature[j] * g * g.transpose();
      }
      std::array<UnitConstraint, 4> rows;
      const int count = unitConstraints(limits, j, linearisation[j], rows);
      for (int r = 0; r < count; ++r) {
        const Vector normal = block.transpose() * rows[r].normal;
        const double bound = rows[r].bound - rows[r].normal.dot(space.offset.segment<2>(2 * j));
        circle_of[constraints.add(normal, bound, rows[r].equality)] = rows[r].thrust_max ? j : -1;
      }
    }
    Matrix hessian_inverse;
    if (!invertPositiveDefinite<N>(hessian, hessian_inverse)) return QpStatus::kInfeasible;
    Vector x = -(hessian_inverse * gradient);
    QpActiveSet active;
    ++solves;
    status = solveDualActiveSetQp<N>(hessian_inverse, constraints, tolerance, x, active, active_set);
    u = space.offset + mapColumns() * x;
    if (status != QpStatus::kOptimal) return status;
    curvature.fill(0.0);
    active_set = 0;
    for (int i = 0; i < active.size; ++i) {
      active_set |= std::uint32_t{1} << active.index[i];
      const int j = circle_of[active.index[i]];
      if (j >= 0) curvature[j] = active.multiplier[i] / limits.thrust_max[j];
    }
    if (!moveLinearisation(u, limits, linearisation)) break;
  }
  return status;
}

bool TiltRotorAllocator::solveExact(const Vector6d& wrench, const Columns& candidate, const CycleLimits& limits,
                                    Columns& u, int& solves) const {
  // u = candidate + N z meets the wrench for every z: the limits become a QP in the k null-space
  // coordinates with the null-space goal as its cost. Infeasible = no exact answer.
  const int k = null_dimension_;
  if (k == 0) return false;  // the candidate is the only exact answer, and it is out of limits
  // |sum_j u_j-force| <= sum_j F_max,j: a force beyond that has no exact answer (no QP needed).
  double thrust_capacity = 0.0;
  for (int j = 0; j < limits.unit_count; ++j) {
    if (limits.active[j]) thrust_capacity += limits.thrust_max[j];
  }
  if (wrench.head<3>().norm() > thrust_capacity) return false;
  QpSpace space;
  space.map = null_basis_.leftCols(k);
  space.offset = candidate;
  nullSpaceGoal(wrench, candidate, limits, space.hessian, space.gradient);
  Columns solution;
  std::array<double, kMaxTiltUnits> curvature{};
  std::uint32_t active_set = 0;
  if (solveInRounds(space, limits, solution, curvature, active_set, solves) != QpStatus::kOptimal) return false;
  u = solution;
  return true;
}

void TiltRotorAllocator::solveTorqueFirst(const Vector6d& wrench, const CycleLimits& limits, Columns& u,
                                          std::array<double, kMaxTiltUnits>& curvature, std::uint32_t& active_set,
                                          int& solves) const {
  // min |W (A u - w)|² + penalties, W = diag(1, 1, 1, k, k, k) (k: torque_priority_weight), over
  // the working units' columns, subject to the same limits. Strictly convex: one answer, which
  // moves continuously with the wrench (no switching between solutions under noise).
  std::array<int, kMaxTiltUnits> units{};
  int unit_count = 0;
  for (int j = 0; j < limits.unit_count; ++j) {
    if (limits.active[j]) units[unit_count++] = j;
  }
  u.setZero();
  if (unit_count == 0) return;
  const int m = 2 * unit_count;
  QpSpace space;
  space.map.setZero(kMaxColumns, m);
  space.offset.setZero();
  Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxColumns> columns(6, m);
  for (int i = 0; i < unit_count; ++i) {
    columns.middleCols<2>(2 * i) = effectiveness_.matrix.middleCols<2>(2 * units[i]);
    space.map.block<2, 2>(2 * units[i], 2 * i).setIdentity();
  }
  const double torque_weight = parameters_.torque_priority_weight * parameters_.torque_priority_weight;
  Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxColumns> weighted = columns;
  weighted.bottomRows<3>() *= torque_weight;
  // Small dynamic sizes: coefficient-based products (the blocked GEMM kernel is slower here).
  space.hessian = weighted.transpose().lazyProduct(columns);
  space.gradient = -(weighted.transpose() * wrench);
  const Columns min_norm = pinv_ * wrench;
  const double tilt_penalty = kTorqueFirstTiltPenalty * column_scale_;
  const double thrust_penalty = kTorqueFirstThrustPenalty * column_scale_;
  for (int i = 0; i < unit_count; ++i) {
    // Deviation from the min-norm answer A+ w, tangential (tilt) and radial (thrust clamped to
    // its range). Centred on neither the previous angles nor the least-tilt candidate (which
    // depends on them): a steady request then has one answer that the servos reach and keep,
    // instead of creeping toward it cycle after cycle.
    const int j = units[i];
    const Eigen::Vector2d uj = min_norm.segment<2>(2 * j);
    const double thrust = uj.norm();
    const bool defined = !limits.held[j] && thrust > 1e-9 * limits.thrust_max[j];
    const Eigen::Vector2d e = defined ? Eigen::Vector2d(uj / thrust) : limits.previous_direction[j];
    const Eigen::Vector2d t(-e(1), e(0));
    const double reference = std::clamp(thrust, limits.thrust_min[j], limits.thrust_max[j]);
    space.hessian.block<2, 2>(2 * i, 2 * i) += tilt_penalty * t * t.transpose() + thrust_penalty * e * e.transpose();
    space.gradient.segment<2>(2 * i) -= thrust_penalty * reference * e;
  }
  // The limits of different units are independent and u = 0 meets all but a positive minimum
  // thrust, so this QP is consistent; a degenerate stall still leaves a u the read-back clamps.
  (void)solveInRounds(space, limits, u, curvature, active_set, solves);
}

double TiltRotorAllocator::qpTolerance() const {
  double largest = 0.0;
  for (int j = 0; j < effectiveness_.unit_count; ++j) {
    if (effectiveness_.units[j].active) largest = std::max(largest, effectiveness_.units[j].thrust_max_n);
  }
  return 1e-12 * (1.0 + largest);
}

void TiltRotorAllocator::readBack(const Columns& u, const CycleLimits& limits, AllocatorOutput& out) const {
  // (F, alpha) of each unit, always within its limits whatever the solve reached; the achieved
  // wrench is that of the clamped values.
  const auto& a = effectiveness_.matrix;
  out.achieved_wrench.setZero();
  for (int j = 0; j < limits.unit_count; ++j) {
    const Eigen::Vector2d uj = u.segment<2>(2 * j);
    double thrust = 0.0;
    double angle = limits.previous[j];
    if (limits.active[j]) {
      thrust = limits.held[j] ? uj.dot(direction(limits.previous[j])) : uj.norm();
      if (!limits.held[j]) angle = angleNear(uj(0), uj(1), limits.previous[j]);
      const double clamped_thrust = std::clamp(thrust, limits.thrust_min[j], limits.thrust_max[j]);
      const double clamped_angle = std::clamp(angle, limits.low[j], limits.high[j]);
      const bool unchanged = !limits.held[j] && clamped_thrust == thrust && clamped_angle == angle;
      thrust = clamped_thrust;
      angle = clamped_angle;
      // A free unit within its limits delivers u_j itself (F (cos, sin) of its own atan2).
      out.achieved_wrench += unchanged ? Vector6d(uj(0) * a.col(2 * j) + uj(1) * a.col(2 * j + 1))
                                       : Vector6d(thrust * (std::cos(angle) * a.col(2 * j) +
                                                            std::sin(angle) * a.col(2 * j + 1)));
      const auto bit = static_cast<std::uint16_t>(1U << j);
      if (limits.held[j]) {
        out.angle_held |= bit;
      } else {
        const bool at_low = angle <= limits.low[j] + kEdgeTolerance;
        const bool at_high = angle >= limits.high[j] - kEdgeTolerance;
        const bool at_range = (at_low && limits.low[j] == limits.range_min[j]) ||
                              (at_high && limits.high[j] == limits.range_max[j]);
        if (at_range) out.servo_saturated_angle |= bit;
        else if (at_low || at_high) out.servo_saturated_rate |= bit;
      }
    }
    out.unit_thrust_n[j] = thrust;
    out.unit_angle_rad[j] = angle;
  }
}

AllocationError TiltRotorAllocator::allocate(const Vector6d& wrench_setpoint, double dt_s,
                                             AllocatorState& state, AllocatorOutput& out) const {
  if (!configured_) return AllocationError::kNotConfigured;
  if (!wrench_setpoint.allFinite()) return AllocationError::kNonFiniteSetpoint;
  if (!std::isfinite(dt_s) || dt_s <= 0.0) return AllocationError::kInvalidTimeStep;
  const int n = effectiveness_.unit_count;
  for (int j = 0; j < n; ++j) {
    const bool fixed_ok = !((state.fixed_units >> j) & 1u) || std::isfinite(state.fixed_angle_rad[j]);
    if (!std::isfinite(state.angle_rad[j]) || !(state.torque_first_curvature[j] >= 0.0) ||
        !std::isfinite(state.torque_first_curvature[j]) || !fixed_ok) {
      return AllocationError::kInvalidState;
    }
  }

  // 1. The exact candidate: min-norm, then least tilt motion in the null space.
  Columns candidate = pinv_ * wrench_setpoint;
  if (parameters_.least_tilt_motion && null_dimension_ > 0) reduceTiltMotion(candidate, state);

  // 2. Within this cycle's limits it is the answer; otherwise the closest exact answer within
  //    them, or, when there is none, the torque-first one.
  CycleLimits limits = cycleLimits(candidate, dt_s, state);
  Columns u = candidate;
  int solves = 0;
  bool torque_priority = false;
  // The thrust circles' curvature of the last torque-first solve starts this one: in steady
  // saturation its first round is then already the answer.
  std::array<double, kMaxTiltUnits> curvature = state.torque_first_curvature;
  std::uint32_t active_set = state.torque_first_active;
  const bool within = withinLimits(candidate, limits);
  if (!within) limits.addDirections();
  if (!within && !solveExact(wrench_setpoint, candidate, limits, u, solves)) {
    solveTorqueFirst(wrench_setpoint, limits, u, curvature, active_set, solves);
    torque_priority = true;
  } else {
    curvature.fill(0.0);
    active_set = 0;
  }

  // 3. Outputs.
  AllocatorOutput result;
  readBack(u, limits, result);
  const double tolerance = kExactTolerance * (1.0 + wrench_setpoint.norm());
  result.torque_priority = torque_priority;
  result.iterations = solves;
  result.unallocated_wrench = wrench_setpoint - result.achieved_wrench;
  result.exact = result.unallocated_wrench.norm() <= tolerance;
  for (int j = 0; j < n; ++j) {
    const TiltUnitGeometry& unit = geometry_.units[j];
    const double servo = 2.0 * (result.unit_angle_rad[j] - unit.servo_min_rad) /
                             (unit.servo_max_rad - unit.servo_min_rad) - 1.0;
    result.servo_command[j] = std::clamp(servo, -1.0, 1.0);
  }
  motorCommands(result);

  for (int j = 0; j < n; ++j) {
    state.angle_rad[j] = result.unit_angle_rad[j];
    state.angle_held[j] = limits.held[j];
  }
  state.torque_first_curvature = curvature;
  state.torque_first_active = active_set;
  out = result;
  return AllocationError::kOk;
}

void TiltRotorAllocator::motorCommands(AllocatorOutput& result) const {
  // Each unit's thrust split over its rotors, as PX4 ActuatorMotors commands.
  for (int i = 0; i < effectiveness_.rotor_count; ++i) {
    const RotorGeometry& rotor = geometry_.rotors[i];
    if (effectiveness_.rotor_failed[i]) {
      result.motor_command[i] = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    const double thrust_max = effectiveness_.rotor_thrust_max_n[i];
    const double thrust = std::clamp(effectiveness_.rotor_share[i] * result.unit_thrust_n[rotor.tilt_unit],
                                     rotor.min_thrust_n, thrust_max);
    const double speed = std::sqrt(thrust / (rotor.thrust_efficiency * rotor.thrust_coefficient));
    result.rotor_thrust_n[i] = thrust;
    result.rotor_speed_rad_s[i] = speed;
    const double command = parameters_.motor_normalisation == MotorNormalisation::kThrustLinear
                               ? thrust / thrust_max
                               : speed / rotor.max_speed_rad_s;
    result.motor_command[i] = std::clamp(command, 0.0, 1.0);
    const auto bit = RotorMask{1} << i;
    if (thrust >= thrust_max * (1.0 - 1e-9)) result.motor_saturated_upper |= bit;
    if (thrust <= rotor.min_thrust_n + 1e-9 * thrust_max) result.motor_saturated_lower |= bit;
  }
}

}  // namespace omnindt::allocation
