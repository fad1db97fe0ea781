#pragma once

// Damped least-squares pseudo-inverse of the 6x5 arm Jacobian: J⁺ = (JᵀJ + ρ²I)⁻¹Jᵀ, with ρ²
// raised smoothly from 0 (smallest singular value ≥ threshold) to maxDamping² (singular), as in
// Maciejewski & Klein. Allocation-free (fixed-size eigen-solver and LDLT).

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "arm/ArmModel.hpp"

namespace omnindt::arm {

struct PseudoInverseResult {
  JacobianPinv pinv;
  double smallest_singular_value;
  double damping;  // ρ actually used
};

// σ_min of J from the eigenvalues of JᵀJ (5x5, fixed size).
inline double smallestSingularValueOfGram(const Eigen::Matrix<double, kJoints, kJoints> &jtj) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, kJoints, kJoints>> eig(jtj, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(eig.eigenvalues().minCoeff(), 0.0));
}

inline PseudoInverseResult dampedPseudoInverse(const Jacobian &j, double threshold, double max_damping) {
  using Matrix5 = Eigen::Matrix<double, kJoints, kJoints>;
  const Matrix5 jtj = j.transpose() * j;
  const double sigma_min = smallestSingularValueOfGram(jtj);
  double rho2 = 0.0;
  if (sigma_min < threshold) {
    const double ratio = sigma_min / threshold;
    rho2 = (1.0 - ratio * ratio) * max_damping * max_damping;
  }
  PseudoInverseResult r;
  r.pinv = (jtj + rho2 * Matrix5::Identity()).ldlt().solve(j.transpose());
  r.smallest_singular_value = sigma_min;
  r.damping = std::sqrt(rho2);
  return r;
}

}  // namespace omnindt::arm
