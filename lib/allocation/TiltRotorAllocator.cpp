#include "allocation/TiltRotorAllocator.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace omnindt::allocation {
namespace {

constexpr double kExactTolerance = 1e-9;
constexpr double kAngleConvergence = 1e-6;  // rad; curvature error of the last step ~ F·1e-12
constexpr double kTiltMotionSoftening = 0.05;  // of unit max thrust, see reduceTiltMotion()

constexpr double kSaturatedTiltPenalty = 1e-4;  // relative to the force rows, see solveReduced
constexpr double kSaturatedThrustPenalty = 1e-4;  // likewise
constexpr double kTiltMotionNegligible = 1e-14;  // (chord)², below this the null-space goal is met
// Weight of the thrust deviation from the min-norm solution in the null-space goal, per
// (mean unit max thrust)²: 1 N more squeeze on each of four 23.8 N units costs as much as
// ~8 mrad of tilt motion. Without it a mode whose effect on the angles vanishes as sin(alpha)
// (the alternating V "squeeze" of the octa at hover) gets a near-singular Gauss-Newton step
// that drives rotors into their thrust limits to save micro-radians of tilt motion.
constexpr double kThrustDeviationWeight = 1e-2;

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
Eigen::Vector2d tangent(double angle) { return {-std::sin(angle), std::cos(angle)}; }

}  // namespace

const char* toString(AllocationError error) {
  switch (error) {
    case AllocationError::kOk: return "ok";
    case AllocationError::kNotConfigured: return "allocator not configured";
    case AllocationError::kNonFiniteSetpoint: return "non-finite wrench setpoint";
    case AllocationError::kInvalidTimeStep: return "invalid time step";
    case AllocationError::kInvalidState: return "non-finite angle in the allocator state";
  }
  return "unknown";
}

// How each unit takes part in one constrained solve (the active set).
struct TiltRotorAllocator::Plan {
  enum class Mode : std::uint8_t {
    kFree,       // V and L free
    kDirection,  // angle pinned (window edge or hold), thrust free along it
    kOnCircle,   // thrust pinned at a bound, angle free (linearised about `angle`)
    kFixed,      // thrust and angle pinned
    kInactive,   // no working rotor
  };
  static constexpr std::uint8_t kAngleBound = 1;
  static constexpr std::uint8_t kRateBound = 2;

  int unit_count{0};
  std::array<Mode, kMaxTiltUnits> mode{};
  std::array<double, kMaxTiltUnits> angle{};   // pinned / linearisation angle
  std::array<double, kMaxTiltUnits> thrust{};  // pinned thrust (kOnCircle, kFixed)
  std::array<double, kMaxTiltUnits> low{};     // angle window
  std::array<double, kMaxTiltUnits> high{};
  std::array<double, kMaxTiltUnits> range_min{};
  std::array<double, kMaxTiltUnits> range_max{};
  std::array<double, kMaxTiltUnits> previous{};
  std::array<double, kMaxTiltUnits> thrust_min{};
  std::array<double, kMaxTiltUnits> thrust_max{};
  std::array<bool, kMaxTiltUnits> held{};
  std::array<std::uint8_t, kMaxTiltUnits> flags{};
  Columns u{Columns::Zero()};
  int iterations{0};

  // Final per-unit result.
  std::array<double, kMaxTiltUnits> result_thrust{};
  std::array<double, kMaxTiltUnits> result_angle{};
  std::array<bool, kMaxTiltUnits> result_cached{};  // result_* computed from the final u
  Vector6d achieved{Vector6d::Zero()};

  void pinAngle(int j, double desired) {
    const double pinned = std::clamp(desired, low[j], high[j]);
    flags[j] |= (pinned == range_min[j] || pinned == range_max[j]) ? kAngleBound : kRateBound;
    angle[j] = pinned;
  }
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

void TiltRotorAllocator::solveWithLimits(const Vector6d& wrench, const Columns& candidate,
                                         double row_weight_torque, Plan& plan) const {
  using Mode = Plan::Mode;
  const int n = plan.unit_count;
  const auto& a = effectiveness_.matrix;
  // (cos, sin) of the last angle asked for per unit: the same pinned angles are used by the
  // solve, the checks and the multipliers, so most calls need no new sincos.
  std::array<double, kMaxTiltUnits> trig_angle;
  trig_angle.fill(std::numeric_limits<double>::quiet_NaN());
  std::array<Eigen::Vector2d, kMaxTiltUnits> trig{};
  auto dir = [&](int j, double angle) -> Eigen::Vector2d {
    if (!(trig_angle[j] == angle)) {
      trig_angle[j] = angle;
      trig[j] = direction(angle);
    }
    return trig[j];
  };
  auto tan_of = [&](int j, double angle) -> Eigen::Vector2d {
    const Eigen::Vector2d e = dir(j, angle);
    return {-e(1), e(0)};
  };
  auto unitColumn = [&](int j, double angle) -> Vector6d {
    const Eigen::Vector2d e = dir(j, angle);
    return e(0) * a.col(2 * j) + e(1) * a.col(2 * j + 1);
  };
  auto unitTangentColumn = [&](int j, double angle) -> Vector6d {
    const Eigen::Vector2d e = dir(j, angle);
    return -e(1) * a.col(2 * j) + e(0) * a.col(2 * j + 1);
  };

  Vector6d row_weight;
  row_weight << 1.0, 1.0, 1.0, row_weight_torque, row_weight_torque, row_weight_torque;

  // Solve for the free part of the plan given the pinned contributions (feasible: dual
  // min-norm; infeasible: primal weighted least squares, see below).
  auto solveReduced = [&]() {
    Eigen::Matrix<double, 6, kMaxColumns> b = Eigen::Matrix<double, 6, kMaxColumns>::Zero();
    Vector6d remaining = wrench;
    for (int j = 0; j < n; ++j) {
      switch (plan.mode[j]) {
        case Mode::kFree:
          b.col(2 * j) = a.col(2 * j);
          b.col(2 * j + 1) = a.col(2 * j + 1);
          break;
        case Mode::kDirection: b.col(2 * j) = unitColumn(j, plan.angle[j]); break;
        case Mode::kOnCircle:
          remaining -= plan.thrust[j] * unitColumn(j, plan.angle[j]);
          b.col(2 * j) = unitTangentColumn(j, plan.angle[j]);
          break;
        case Mode::kFixed: remaining -= plan.thrust[j] * unitColumn(j, plan.angle[j]); break;
        case Mode::kInactive: break;
      }
    }
    Columns x = Columns::Zero();
    if (row_weight_torque == 1.0) {
      // Consistent (feasible) case: dual min-norm form, exact to ~1e-12 relative.
      const auto used_b = b.leftCols(2 * n);
      Eigen::Matrix<double, 6, 6> normal = used_b.lazyProduct(used_b.transpose());
      const double mu = std::max(1e-12 * normal.trace() / 6.0, 1e-15);
      normal.diagonal().array() += mu;
      x.head(2 * n) = used_b.transpose() * normal.ldlt().solve(remaining);
    } else {
      // Infeasible case: the dual form would amplify the unreachable part of the wrench by
      // 1/mu, so solve the primal weighted least squares over the used columns only. Its
      // minimiser is not unique; a small tilt-motion penalty picks the one nearest the previous
      // angles (instead of min-norm), which keeps saturated servos from chattering.
      std::array<int, kMaxColumns> used{};
      std::array<int, kMaxColumns> compressed{};
      compressed.fill(-1);
      int m = 0;
      for (int c = 0; c < 2 * n; ++c) {
        if (b.col(c).squaredNorm() > 0.0) {
          compressed[c] = m;
          used[m++] = c;
        }
      }
      if (m > 0) {
        Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxColumns> weighted(6, m);
        for (int c = 0; c < m; ++c) weighted.col(c) = row_weight.cwiseProduct(b.col(used[c]));
        // Small dynamic sizes: coefficient-based products (the default would call the blocked
        // GEMM kernel above ~20 rows + columns + depth, several times slower here).
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxColumns, kMaxColumns> normal =
            weighted.transpose().lazyProduct(weighted);
        Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxColumns, 1> rhs =
            weighted.transpose().lazyProduct(row_weight.cwiseProduct(remaining));
        const double unweighted_trace = b.squaredNorm();
        normal.diagonal().array() += std::max(1e-10 * unweighted_trace / m, 1e-15);
        const double tilt_penalty = kSaturatedTiltPenalty * unweighted_trace / m;
        // The same small weight on the thrust's deviation from the exact candidate's: otherwise
        // a squeeze (alternating thrusts on units pinned near level) buys a few mN of lateral
        // force with rotors driven to their limits (sin(alpha) ~ 1e-3 leverage).
        const double thrust_penalty = kSaturatedThrustPenalty * unweighted_trace / m;
        for (int j = 0; j < n; ++j) {
          const int c = compressed[2 * j];
          if (c < 0) continue;
          const double reference = candidate.segment<2>(2 * j).norm();
          if (plan.mode[j] == Mode::kFree && compressed[2 * j + 1] == c + 1) {
            // Tangential component relative to the previous direction: n_prev' u_j; radial
            // e_prev' u_j relative to the candidate's thrust.
            const Eigen::Vector2d t = tangent(plan.previous[j]);
            const Eigen::Vector2d e = direction(plan.previous[j]);
            normal.block<2, 2>(c, c) += tilt_penalty * t * t.transpose() + thrust_penalty * e * e.transpose();
            rhs.segment<2>(c) += thrust_penalty * reference * e;
          } else if (plan.mode[j] == Mode::kDirection) {
            normal(c, c) += thrust_penalty;
            rhs(c) += thrust_penalty * reference;
          } else if (plan.mode[j] == Mode::kOnCircle) {
            // Tangential displacement from the previous angle: F (alpha_lin - alpha_prev) + delta.
            normal(c, c) += tilt_penalty;
            rhs(c) -= tilt_penalty * plan.thrust[j] * (plan.angle[j] - plan.previous[j]);
          }
        }
        const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxColumns, 1> solution = normal.ldlt().solve(rhs);
        for (int c = 0; c < m; ++c) x(used[c]) = solution(c);
      }
    }
    if (!x.allFinite()) x.setZero();
    for (int j = 0; j < n; ++j) {
      const Eigen::Vector2d e = dir(j, plan.angle[j]);
      const Eigen::Vector2d t(-e(1), e(0));
      Eigen::Vector2d uj = Eigen::Vector2d::Zero();
      switch (plan.mode[j]) {
        case Mode::kFree: uj = x.segment<2>(2 * j); break;
        case Mode::kDirection: uj = x(2 * j) * e; break;
        case Mode::kOnCircle: uj = plan.thrust[j] * e + x(2 * j) * t; break;
        case Mode::kFixed: uj = plan.thrust[j] * e; break;
        case Mode::kInactive: break;
      }
      plan.u.segment<2>(2 * j) = uj;
    }
    ++plan.iterations;
  };

  plan.u = candidate;
  bool need_solve = false;
  for (int j = 0; j < n; ++j) need_solve = need_solve || plan.mode[j] == Mode::kDirection;
  // The exact candidate says nothing about an infeasible request: start from the weighted one.
  need_solve = need_solve || row_weight_torque != 1.0;

  std::array<bool, kMaxTiltUnits> released_thrust{};
  std::array<bool, kMaxTiltUnits> released_angle{};
  const int max_iterations = 4 * n + 8;
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    if (need_solve) solveReduced();
    need_solve = true;
    bool refined = false;
    int worst = -1;
    double worst_violation = 0.0;
    Mode worst_mode = Mode::kFree;
    double worst_angle = 0.0;
    double worst_thrust = 0.0;
    auto consider = [&](int j, double violation, Mode mode, double angle, double thrust) {
      if (violation > worst_violation) {
        worst = j;
        worst_violation = violation;
        worst_mode = mode;
        worst_angle = angle;
        worst_thrust = thrust;
      }
    };
    plan.result_cached.fill(false);
    for (int j = 0; j < n; ++j) {
      const Eigen::Vector2d uj = plan.u.segment<2>(2 * j);
      switch (plan.mode[j]) {
        case Mode::kFree: {
          const double thrust = uj.norm();
          const double angle = angleNear(uj(0), uj(1), plan.previous[j]);
          // u only changes in solveReduced(), so this is also the read-back value if j stays free.
          plan.result_thrust[j] = thrust;
          plan.result_angle[j] = angle;
          plan.result_cached[j] = true;
          if (angle < plan.low[j] || angle > plan.high[j]) {
            // Tangential distance to the window edge, comparable with a thrust excess.
            const double excess = std::max(plan.low[j] - angle, angle - plan.high[j]);
            consider(j, thrust * std::min(excess, std::numbers::pi / 2.0) + 1e-300, Mode::kDirection,
                     angle, 0.0);
          } else if (thrust > plan.thrust_max[j]) {
            consider(j, thrust - plan.thrust_max[j], Mode::kOnCircle, angle, plan.thrust_max[j]);
          } else if (thrust < plan.thrust_min[j]) {
            consider(j, plan.thrust_min[j] - thrust, Mode::kOnCircle, angle, plan.thrust_min[j]);
          }
          break;
        }
        case Mode::kDirection: {
          const double thrust = uj.dot(dir(j, plan.angle[j]));
          if (thrust > plan.thrust_max[j]) {
            consider(j, thrust - plan.thrust_max[j], Mode::kFixed, plan.angle[j], plan.thrust_max[j]);
          } else if (thrust < plan.thrust_min[j]) {
            consider(j, plan.thrust_min[j] - thrust, Mode::kFixed, plan.angle[j], plan.thrust_min[j]);
          }
          break;
        }
        case Mode::kOnCircle: {
          const double offset = uj.dot(tan_of(j, plan.angle[j]));
          const double angle = plan.angle[j] + std::atan2(offset, plan.thrust[j]);
          if (angle < plan.low[j] || angle > plan.high[j]) {
            plan.mode[j] = Mode::kFixed;
            plan.pinAngle(j, angle);
            refined = true;
          } else if (std::abs(angle - plan.angle[j]) > kAngleConvergence) {
            plan.angle[j] = angle;
            refined = true;
          }
          break;
        }
        case Mode::kFixed:
        case Mode::kInactive: break;
      }
    }
    if (worst < 0 && !refined) {
      // Nothing pinned: no multiplier to check, the candidate (or this solve) is the answer.
      bool any_pinned = false;
      for (int j = 0; j < n; ++j) any_pinned = any_pinned || (plan.mode[j] != Mode::kFree && plan.mode[j] != Mode::kInactive);
      if (!any_pinned) break;
    }
    if (worst >= 0) {
      plan.mode[worst] = worst_mode;
      if (worst_mode == Mode::kDirection) {
        plan.pinAngle(worst, worst_angle);
      } else {
        plan.angle[worst] = std::clamp(worst_angle, plan.low[worst], plan.high[worst]);
        plan.thrust[worst] = worst_thrust;
      }
    } else if (!refined) {
      // Converged for this active set. Release the bound with the largest multiplier (each
      // bound once per unit, so the loop cannot cycle): a thrust pinned at max while moving
      // inward would lower the weighted cost (or at min, outward), or an angle pinned at its
      // window edge while moving back inside would.
      Vector6d residual = wrench - a * plan.u;
      residual = row_weight.cwiseAbs2().cwiseProduct(residual);
      const double threshold = 1e-9 * (1.0 + residual.norm());
      int release = -1;
      bool release_angle = false;
      double best_multiplier = threshold;
      for (int j = 0; j < n; ++j) {
        const Mode mode = plan.mode[j];
        const bool thrust_pinned = mode == Mode::kOnCircle || mode == Mode::kFixed;
        const bool angle_pinned = (mode == Mode::kDirection || mode == Mode::kFixed) && !plan.held[j];
        if (thrust_pinned && !released_thrust[j]) {
          const double gradient = unitColumn(j, plan.angle[j]).dot(residual);
          const double multiplier = plan.thrust[j] >= plan.thrust_max[j] ? -gradient : gradient;
          if (multiplier > best_multiplier) {
            best_multiplier = multiplier;
            release = j;
            release_angle = false;
          }
        }
        if (angle_pinned && !released_angle[j]) {
          // Cost decreases along +alpha when the tangent column points along the residual.
          const double thrust = plan.u.segment<2>(2 * j).norm();
          const double gradient = thrust * unitTangentColumn(j, plan.angle[j]).dot(residual);
          const double multiplier = plan.angle[j] >= plan.high[j] ? -gradient : gradient;
          if (multiplier > best_multiplier) {
            best_multiplier = multiplier;
            release = j;
            release_angle = true;
          }
        }
      }
      if (release >= 0 && release_angle) {
        released_angle[release] = true;
        plan.mode[release] = plan.mode[release] == Mode::kDirection ? Mode::kFree : Mode::kOnCircle;
        plan.flags[release] = 0;
        continue;
      }
      if (release < 0) break;
      released_thrust[release] = true;
      plan.mode[release] = plan.mode[release] == Mode::kOnCircle ? Mode::kFree : Mode::kDirection;
    }
  }

  // Read the result back into (F, alpha), always within limits whatever the loop reached.
  plan.achieved.setZero();
  for (int j = 0; j < n; ++j) {
    const Eigen::Vector2d uj = plan.u.segment<2>(2 * j);
    double thrust = 0.0;
    double angle = plan.previous[j];
    switch (plan.mode[j]) {
      case Mode::kFree:
        thrust = plan.result_cached[j] ? plan.result_thrust[j] : uj.norm();
        angle = plan.result_cached[j] ? plan.result_angle[j] : angleNear(uj(0), uj(1), plan.previous[j]);
        break;
      case Mode::kDirection:
        thrust = uj.dot(dir(j, plan.angle[j]));
        angle = plan.angle[j];
        break;
      case Mode::kOnCircle:
        thrust = plan.thrust[j];
        angle = plan.angle[j] + std::atan2(uj.dot(tan_of(j, plan.angle[j])), plan.thrust[j]);
        break;
      case Mode::kFixed:
        thrust = plan.thrust[j];
        angle = plan.angle[j];
        break;
      case Mode::kInactive: break;
    }
    bool unchanged = plan.mode[j] == Mode::kFree;
    if (plan.mode[j] != Mode::kInactive) {
      const double clamped_thrust = std::clamp(thrust, plan.thrust_min[j], plan.thrust_max[j]);
      const double clamped_angle = std::clamp(angle, plan.low[j], plan.high[j]);
      unchanged = unchanged && clamped_thrust == thrust && clamped_angle == angle;
      thrust = clamped_thrust;
      angle = clamped_angle;
    }
    plan.result_thrust[j] = thrust;
    plan.result_angle[j] = angle;
    // A free unit within its limits delivers u_j itself (F (cos, sin) of its own atan2).
    plan.achieved += unchanged ? Vector6d(uj(0) * a.col(2 * j) + uj(1) * a.col(2 * j + 1))
                               : Vector6d(thrust * unitColumn(j, angle));
  }
}

AllocationError TiltRotorAllocator::allocate(const Vector6d& wrench_setpoint, double dt_s,
                                             AllocatorState& state, AllocatorOutput& out) const {
  if (!configured_) return AllocationError::kNotConfigured;
  if (!wrench_setpoint.allFinite()) return AllocationError::kNonFiniteSetpoint;
  if (!std::isfinite(dt_s) || dt_s <= 0.0) return AllocationError::kInvalidTimeStep;

  const int n = effectiveness_.unit_count;
  for (int j = 0; j < n; ++j) {
    if (!std::isfinite(state.angle_rad[j])) return AllocationError::kInvalidState;
  }
  Columns candidate = pinv_ * wrench_setpoint;
  if (parameters_.least_tilt_motion && null_dimension_ > 0) reduceTiltMotion(candidate, state);

  Plan initial;
  initial.unit_count = n;
  for (int j = 0; j < n; ++j) {
    const TiltUnitGeometry& unit = geometry_.units[j];
    const TiltUnitModel& model = effectiveness_.units[j];
    const double previous = std::clamp(state.angle_rad[j], unit.angle_min_rad, unit.angle_max_rad);
    const double step = unit.rate_limit_rad_s * dt_s;
    initial.previous[j] = previous;
    initial.range_min[j] = unit.angle_min_rad;
    initial.range_max[j] = unit.angle_max_rad;
    initial.low[j] = std::max(unit.angle_min_rad, previous - step);
    initial.high[j] = std::min(unit.angle_max_rad, previous + step);
    initial.thrust_min[j] = model.thrust_min_n;
    initial.thrust_max[j] = model.thrust_max_n;
    initial.angle[j] = previous;
    if (!model.active) {
      initial.mode[j] = Plan::Mode::kInactive;
      continue;
    }
    const double demanded = candidate.segment<2>(2 * j).norm();
    const double threshold =
        (state.angle_held[j] ? parameters_.hold_exit_ratio : parameters_.hold_enter_ratio) * model.thrust_max_n;
    initial.held[j] = demanded < threshold;
    initial.mode[j] = initial.held[j] ? Plan::Mode::kDirection : Plan::Mode::kFree;
  }

  const double tolerance = kExactTolerance * (1.0 + wrench_setpoint.norm());
  Plan plan = initial;
  solveWithLimits(wrench_setpoint, candidate, 1.0, plan);
  bool torque_priority = false;
  if ((wrench_setpoint - plan.achieved).norm() > tolerance) {
    // Two starts of the heuristic active set, the better one wins: from the weighted
    // solution, and from "every angle kept" (freed only where the multiplier says it pays),
    // which avoids servo chatter in steady saturation when it is as good.
    const double weight = parameters_.torque_priority_weight;
    Vector6d row_weight;
    row_weight << 1.0, 1.0, 1.0, weight, weight, weight;
    plan = initial;
    solveWithLimits(wrench_setpoint, candidate, weight, plan);
    Plan kept = initial;
    for (int j = 0; j < n; ++j) {
      if (kept.mode[j] == Plan::Mode::kFree) kept.mode[j] = Plan::Mode::kDirection;
    }
    solveWithLimits(wrench_setpoint, candidate, weight, kept);
    const double cost = row_weight.cwiseProduct(wrench_setpoint - plan.achieved).squaredNorm();
    const double cost_kept = row_weight.cwiseProduct(wrench_setpoint - kept.achieved).squaredNorm();
    if (cost_kept <= cost * (1.0 + 1e-6) + 1e-18) plan = kept;
    torque_priority = true;
  }

  AllocatorOutput result;
  result.torque_priority = torque_priority;
  result.iterations = plan.iterations;
  result.achieved_wrench = plan.achieved;
  result.unallocated_wrench = wrench_setpoint - plan.achieved;
  result.exact = result.unallocated_wrench.norm() <= tolerance;
  for (int j = 0; j < n; ++j) {
    const TiltUnitGeometry& unit = geometry_.units[j];
    result.unit_thrust_n[j] = plan.result_thrust[j];
    result.unit_angle_rad[j] = plan.result_angle[j];
    const double servo = 2.0 * (plan.result_angle[j] - unit.servo_min_rad) /
                             (unit.servo_max_rad - unit.servo_min_rad) - 1.0;
    result.servo_command[j] = std::clamp(servo, -1.0, 1.0);
    const auto bit = static_cast<std::uint16_t>(1U << j);
    if ((plan.flags[j] & Plan::kAngleBound) != 0) result.servo_saturated_angle |= bit;
    if ((plan.flags[j] & Plan::kRateBound) != 0) result.servo_saturated_rate |= bit;
    if (plan.held[j]) result.angle_held |= bit;
  }
  for (int i = 0; i < effectiveness_.rotor_count; ++i) {
    const RotorGeometry& rotor = geometry_.rotors[i];
    if (effectiveness_.rotor_failed[i]) {
      result.motor_command[i] = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    const double thrust_max = effectiveness_.rotor_thrust_max_n[i];
    const double thrust = std::clamp(effectiveness_.rotor_share[i] * plan.result_thrust[rotor.tilt_unit],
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

  for (int j = 0; j < n; ++j) {
    state.angle_rad[j] = plan.result_angle[j];
    state.angle_held[j] = plan.held[j];
  }
  out = result;
  return AllocationError::kOk;
}

}  // namespace omnindt::allocation
