// The dual active-set QP against the optimality conditions (KKT) on random problems, and its
// infeasibility proof on constraints with no common point.
#include "allocation/DualActiveSetQp.hpp"

#include <gtest/gtest.h>

#include <random>

namespace omnindt::allocation {
namespace {

struct Problem {
  QpMatrix hessian;
  QpVector gradient;
  QpConstraints constraints;
};

Problem randomProblem(std::mt19937& rng, int n, int inequalities, int equalities) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Problem p;
  QpMatrix root(n, n);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < n; ++k) root(i, k) = normal(rng);
  }
  p.hessian = root * root.transpose() + 0.1 * QpMatrix::Identity(n, n);
  p.gradient = QpVector(n);
  for (int i = 0; i < n; ++i) p.gradient(i) = 3.0 * normal(rng);
  // Constraints through a common interior point x0, so the problem is feasible.
  QpVector x0(n);
  for (int i = 0; i < n; ++i) x0(i) = normal(rng);
  for (int c = 0; c < equalities + inequalities; ++c) {
    QpVector row(n);
    for (int i = 0; i < n; ++i) row(i) = normal(rng);
    const bool equality = c < equalities;
    p.constraints.add(row, row.dot(x0) - (equality ? 0.0 : std::abs(normal(rng))), equality);
  }
  return p;
}

TEST(DualActiveSetQp, MeetsTheOptimalityConditionsOnRandomProblems) {
  std::mt19937 rng(17);
  for (int trial = 0; trial < 500; ++trial) {
    const int n = 2 + trial % 7;
    const Problem p = randomProblem(rng, n, 3 + trial % 11, trial % 3 == 0 ? 1 : 0);
    QpMatrix inverse;
    ASSERT_TRUE(invertPositiveDefinite(p.hessian, inverse));
    EXPECT_LT((inverse * p.hessian - QpMatrix::Identity(n, n)).norm(), 1e-9);
    QpVector x = -(inverse * p.gradient);
    QpActiveSet active;
    ASSERT_EQ(solveDualActiveSetQp(inverse, p.constraints, 1e-10, x, active), QpStatus::kOptimal) << trial;
    // Primal feasibility; stationarity G x + g = sum of multipliers times active normals; dual
    // feasibility and complementary slackness.
    QpVector residual = p.hessian * x + p.gradient;
    for (int i = 0; i < active.size; ++i) {
      const int c = active.index[i];
      residual -= active.multiplier[i] * p.constraints.normal[c];
      if (!p.constraints.equality[c]) {
        EXPECT_GE(active.multiplier[i], -1e-9) << trial;
      }
      EXPECT_NEAR(p.constraints.normal[c].dot(x), p.constraints.bound[c], 1e-8) << trial;
    }
    for (int c = 0; c < p.constraints.count; ++c) {
      const double slack = p.constraints.normal[c].dot(x) - p.constraints.bound[c];
      if (p.constraints.equality[c]) {
        EXPECT_NEAR(slack, 0.0, 1e-8) << trial;
      } else {
        EXPECT_GE(slack, -1e-8) << trial;
      }
    }
    EXPECT_LT(residual.norm(), 1e-7 * (1.0 + p.gradient.norm())) << trial;
  }
}

TEST(DualActiveSetQp, ProvesInconsistentConstraintsInfeasible) {
  // x1 >= 1 and -x1 >= 0 (x1 <= 0), in 2-D.
  QpMatrix hessian = QpMatrix::Identity(2, 2);
  QpMatrix inverse;
  ASSERT_TRUE(invertPositiveDefinite(hessian, inverse));
  QpConstraints constraints;
  QpVector c(2);
  c << 1.0, 0.0;
  constraints.add(c, 1.0);
  constraints.add(-c, 0.0);
  QpVector x = QpVector::Zero(2);
  QpActiveSet active;
  EXPECT_EQ(solveDualActiveSetQp(inverse, constraints, 1e-12, x, active), QpStatus::kInfeasible);
  // An equality that contradicts an inequality, and a consistent duplicate equality.
  QpConstraints mixed;
  mixed.add(c, 2.0, true);
  mixed.add(c, 2.0, true);
  QpVector x2 = QpVector::Zero(2);
  EXPECT_EQ(solveDualActiveSetQp(inverse, mixed, 1e-12, x2, active), QpStatus::kOptimal);
  EXPECT_NEAR(x2(0), 2.0, 1e-12);
  mixed.add(-c, -1.0);  // x1 <= 1
  QpVector x3 = QpVector::Zero(2);
  EXPECT_EQ(solveDualActiveSetQp(inverse, mixed, 1e-12, x3, active), QpStatus::kInfeasible);
}

TEST(DualActiveSetQp, RefusesAnIndefiniteHessian) {
  QpMatrix hessian(2, 2);
  hessian << 1.0, 2.0, 2.0, 1.0;
  QpMatrix inverse;
  EXPECT_FALSE(invertPositiveDefinite(hessian, inverse));
}

}  // namespace
}  // namespace omnindt::allocation
