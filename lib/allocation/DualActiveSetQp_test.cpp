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

// The allocator passes the last cycle's active set as `preferred`. A right guess must never take
// more steps than the cold start, and mostly one per active constraint (adding the optimal set in
// the wrong order can still turn a multiplier negative on the way: 7 of these 300 problems); a
// wrong guess (random bits) must still reach the same answer.
TEST(DualActiveSetQp, PreferredConstraintsChangeTheStepsNotTheAnswer) {
  std::mt19937 rng(23);
  std::uniform_int_distribution<std::uint32_t> bits;
  int fewer = 0;
  int direct = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 2 + trial % 7;
    const Problem p = randomProblem(rng, n, 3 + trial % 11, 0);
    QpMatrix inverse;
    ASSERT_TRUE(invertPositiveDefinite(p.hessian, inverse));
    const QpVector start = -(inverse * p.gradient);
    QpVector cold = start;
    QpActiveSet cold_active;
    ASSERT_EQ(solveDualActiveSetQp(inverse, p.constraints, 1e-10, cold, cold_active), QpStatus::kOptimal);
    std::uint32_t optimal = 0;
    for (int i = 0; i < cold_active.size; ++i) optimal |= std::uint32_t{1} << cold_active.index[i];
    QpVector warm = start;
    QpActiveSet warm_active;
    ASSERT_EQ(solveDualActiveSetQp(inverse, p.constraints, 1e-10, warm, warm_active, optimal), QpStatus::kOptimal);
    EXPECT_LT((warm - cold).norm(), 1e-8 * (1.0 + cold.norm())) << trial;
    direct += warm_active.steps == warm_active.size;
    EXPECT_LE(warm_active.steps, cold_active.steps) << trial;
    fewer += warm_active.steps < cold_active.steps;
    QpVector guessed = start;
    QpActiveSet guessed_active;
    ASSERT_EQ(solveDualActiveSetQp(inverse, p.constraints, 1e-10, guessed, guessed_active, bits(rng)),
              QpStatus::kOptimal);
    EXPECT_LT((guessed - cold).norm(), 1e-8 * (1.0 + cold.norm())) << trial;
  }
  EXPECT_GE(direct, 285);
  EXPECT_GT(fewer, 30);  // the cold start does drop constraints on these problems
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
