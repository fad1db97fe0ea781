#pragma once
// A small dense strictly convex QP for the allocator's limits:
//   minimise 1/2 x' G x + g' x  subject to  c_i' x = d_i (equalities),  c_i' x >= d_i (the rest)
// with G positive definite, solved by the dual active-set method of Goldfarb and Idnani (Math.
// Programming 27, 1983): start at the unconstrained minimiser, add the most violated constraint,
// and on the way drop an active one whose multiplier would turn negative. Every iterate stays
// dual feasible, so the method ends at the unique optimum or proves the constraints inconsistent
// (which is how the allocator learns that a wrench cannot be met within the limits).
// Sizes are small (at most kMaxColumns variables and kMaxQpConstraints constraints): G is factored
// once, the active set's Schur complement is extended row by row and refactored after a drop.
// Fixed-capacity storage, no heap.

#include "allocation/AirframeGeometry.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

namespace omnindt::allocation {

inline constexpr int kMaxQpConstraints = 4 * kMaxTiltUnits;

// N variables known at compile time (the allocator's 2-D null space, the octa's 8 columns) lets
// Eigen unroll and vectorise the small products that dominate the solve; Eigen::Dynamic takes any
// size up to kMaxColumns.
template <int N>
inline constexpr int kQpCapacity = N == Eigen::Dynamic ? kMaxColumns : N;
template <int N>
using QpVectorOf = Eigen::Matrix<double, N, 1, 0, kQpCapacity<N>, 1>;
template <int N>
using QpMatrixOf = Eigen::Matrix<double, N, N, 0, kQpCapacity<N>, kQpCapacity<N>>;
using QpVector = QpVectorOf<Eigen::Dynamic>;
using QpMatrix = QpMatrixOf<Eigen::Dynamic>;

enum class QpStatus : std::uint8_t {
  kOptimal,
  kInfeasible,  ///< the constraints have no common point
  kStalled,     ///< step limit reached (degenerate data); x is dual feasible but may violate some
};

template <int N>
struct QpConstraintsOf {
  int count{0};
  std::array<QpVectorOf<N>, kMaxQpConstraints> normal{};  ///< c_i, one entry per variable
  std::array<double, kMaxQpConstraints> bound{};     ///< d_i
  std::array<bool, kMaxQpConstraints> equality{};

  /// Appends a constraint and returns its index (the caller keeps at most kMaxQpConstraints).
  int add(const QpVectorOf<N>& c, double d, bool is_equality = false) {
    normal[count] = c;
    bound[count] = d;
    equality[count] = is_equality;
    return count++;
  }
};
using QpConstraints = QpConstraintsOf<Eigen::Dynamic>;

struct QpActiveSet {
  int size{0};
  std::array<int, kMaxColumns> index{};
  std::array<double, kMaxColumns> multiplier{};
  int steps{0};  ///< primal or dual steps the solve took
  [[nodiscard]] bool contains(int constraint) const {
    for (int i = 0; i < size; ++i) {
      if (index[i] == constraint) return true;
    }
    return false;
  }
};

/// G^-1 by Cholesky, in plain loops (Eigen's blocked kernels cost more than they save at these
/// sizes); false if G is not (numerically) positive definite.
template <int N>
bool invertPositiveDefinite(const QpMatrixOf<N>& g, QpMatrixOf<N>& g_inverse) {
  const int n = static_cast<int>(g.rows());
  Eigen::Matrix<double, kQpCapacity<N>, kQpCapacity<N>> l;      // G = L L'
  Eigen::Matrix<double, kQpCapacity<N>, kQpCapacity<N>> l_inv;  // L^-1, lower
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k <= i; ++k) {
      double sum = g(i, k);
      for (int m = 0; m < k; ++m) sum -= l(i, m) * l(k, m);
      if (k < i) {
        l(i, k) = sum / l(k, k);
      } else {
        if (!(sum > 0.0)) return false;
        l(i, i) = std::sqrt(sum);
      }
    }
  }
  for (int i = 0; i < n; ++i) {
    l_inv(i, i) = 1.0 / l(i, i);
    for (int k = 0; k < i; ++k) {
      double sum = 0.0;
      for (int m = k; m < i; ++m) sum -= l(i, m) * l_inv(m, k);
      l_inv(i, k) = sum / l(i, i);
    }
  }
  g_inverse.resize(n, n);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k <= i; ++k) {
      double sum = 0.0;
      for (int m = i; m < n; ++m) sum += l_inv(m, i) * l_inv(m, k);
      g_inverse(i, k) = g_inverse(k, i) = sum;
    }
  }
  return g_inverse.allFinite();
}

/// On entry x is the unconstrained minimiser -G^-1 g; on return the solution (kOptimal), with the
/// active constraints and their multipliers. `tolerance` is the accepted violation of c_i' x - d_i.
/// `preferred` (bit i: constraint i) is a guess of the optimal active set, e.g. the last cycle's:
/// violated preferred constraints are added before the others. Any violated constraint may be
/// added next without losing dual feasibility, so the guess changes only how many steps it takes
/// (a right one: mostly one per active constraint, no drops), never the answer.
template <int N>
QpStatus solveDualActiveSetQp(const QpMatrixOf<N>& g_inverse, const QpConstraintsOf<N>& constraints, double tolerance,
                              QpVectorOf<N>& x, QpActiveSet& active, std::uint32_t preferred = 0) {
  static_assert(kMaxQpConstraints <= 32, "`preferred` holds one bit per constraint");
  const int n = static_cast<int>(x.size());
  active.size = 0;
  active.steps = 0;
  std::array<bool, kMaxQpConstraints> settled{};  // active
  std::array<bool, kMaxQpConstraints> implied{};  // an equality implied by the active set (until a drop)
  // Per active constraint i: G^-1 c_i, and the Cholesky factor R of S = N' G^-1 N (N: the active
  // normals), extended row by row as constraints are added and rebuilt when one is dropped.
  std::array<QpVectorOf<N>, kMaxColumns> g_inverse_normal{};
  Eigen::Matrix<double, kMaxColumns, kMaxColumns> factor;
  const int max_steps = 4 * (constraints.count + n) + 8;

  auto violation = [&](int i) {
    const double slack = constraints.normal[i].dot(x) - constraints.bound[i];
    return constraints.equality[i] ? std::abs(slack) : -slack;
  };
  // Equalities first (GI adds them before any inequality, so none of them ever needs a partial
  // step), then the most violated preferred inequality, then the most violated of the rest.
  auto pickConstraint = [&]() {
    int pick = -1;
    double worst = tolerance;
    for (int pass = 0; pass < 3 && pick < 0; ++pass) {
      for (int i = 0; i < constraints.count; ++i) {
        if (settled[i] || implied[i] || constraints.equality[i] != (pass == 0)) continue;
        if (pass == 1 && ((preferred >> i) & 1U) == 0) continue;
        const double v = violation(i);
        if (v > worst) {
          worst = v;
          pick = i;
        }
      }
    }
    return pick;
  };
  // R y = s and R' r = y for the first m rows of the factor.
  auto forward = [&](int m, std::array<double, kMaxColumns>& v) {
    for (int i = 0; i < m; ++i) {
      double sum = v[i];
      for (int k = 0; k < i; ++k) sum -= factor(i, k) * v[k];
      v[i] = sum / factor(i, i);
    }
  };
  auto backward = [&](int m, std::array<double, kMaxColumns>& v) {
    for (int i = m - 1; i >= 0; --i) {
      double sum = v[i];
      for (int k = i + 1; k < m; ++k) sum -= factor(k, i) * v[k];
      v[i] = sum / factor(i, i);
    }
  };
  auto refactor = [&]() {
    for (int i = 0; i < active.size; ++i) {
      const QpVectorOf<N>& ci = constraints.normal[active.index[i]];
      for (int k = 0; k <= i; ++k) {
        double sum = ci.dot(g_inverse_normal[k]);
        for (int l = 0; l < k; ++l) sum -= factor(i, l) * factor(k, l);
        factor(i, k) = k < i ? sum / factor(k, k) : std::sqrt(std::max(sum, 1e-300));
      }
    }
  };
  auto remove = [&](int position) {
    settled[active.index[position]] = false;
    implied.fill(false);
    for (int i = position; i + 1 < active.size; ++i) {
      active.index[i] = active.index[i + 1];
      active.multiplier[i] = active.multiplier[i + 1];
      g_inverse_normal[i] = g_inverse_normal[i + 1];
    }
    --active.size;
    refactor();
  };

  while (true) {
    const int p = pickConstraint();
    if (p < 0) return QpStatus::kOptimal;
    const QpVectorOf<N>& c = constraints.normal[p];
    double added_multiplier = 0.0;
    while (true) {
      if (++active.steps > max_steps) return QpStatus::kStalled;
      // Primal step z = G^-1 (c - N r) with N' z = 0, dual step r = S^-1 N' G^-1 c.
      const QpVectorOf<N> a = g_inverse * c;
      const int m = active.size;
      std::array<double, kMaxColumns> y{};
      for (int i = 0; i < m; ++i) y[i] = constraints.normal[active.index[i]].dot(a);
      forward(m, y);  // y = R^-1 N' G^-1 c
      std::array<double, kMaxColumns> r = y;
      backward(m, r);
      QpVectorOf<N> z = a;
      for (int i = 0; i < m; ++i) z.noalias() -= r[i] * g_inverse_normal[i];
      // Largest dual step that keeps the active inequalities' multipliers non-negative.
      double partial = std::numeric_limits<double>::infinity();
      int drop = -1;
      for (int i = 0; i < m; ++i) {
        if (constraints.equality[active.index[i]] || !(r[i] > 0.0)) continue;
        const double t = active.multiplier[i] / r[i];
        if (t < partial) {
          partial = t;
          drop = i;
        }
      }
      const double own = a.dot(c);
      double curvature = own;  // z' c = c' G^-1 c - y' y
      for (int i = 0; i < m; ++i) curvature -= y[i] * y[i];
      const double slack = c.dot(x) - constraints.bound[p];
      if (!(curvature > 1e-10 * own)) {
        // c depends on the active normals: only a dual step is possible.
        if (constraints.equality[p] && std::abs(slack) <= tolerance) {
          implied[p] = true;
          break;
        }
        if (drop < 0) return QpStatus::kInfeasible;
        for (int i = 0; i < m; ++i) active.multiplier[i] -= partial * r[i];
        added_multiplier += partial;
        remove(drop);
        continue;
      }
      const double full = -slack / curvature;  // negative only for an equality, with no inequality active
      const bool take_full = constraints.equality[p] || full <= partial;
      const double t = take_full ? full : partial;
      x.noalias() += t * z;
      for (int i = 0; i < m; ++i) active.multiplier[i] -= t * r[i];
      added_multiplier += t;
      if (take_full) {
        active.index[m] = p;
        active.multiplier[m] = added_multiplier;
        g_inverse_normal[m] = a;
        for (int k = 0; k < m; ++k) factor(m, k) = y[k];
        factor(m, m) = std::sqrt(curvature);
        ++active.size;
        settled[p] = true;
        break;
      }
      remove(drop);
    }
  }
}

}  // namespace omnindt::allocation
