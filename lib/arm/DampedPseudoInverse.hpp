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

inline PseudoInverseResult dampedPseudoInverse(const Jacobian &j, double threshold, double maxDamping) {
  using Matrix5 = Eigen::Matrix<double, kJoints, kJoints>;
  const Matrix5 jtj = j.transpose() * j;
  const Eigen::SelfAdjointEigenSolver<Matrix5> eig(jtj, Eigen::EigenvaluesOnly);
  const double sigmaMin = std::sqrt(std::max(eig.eigenvalues().minCoeff(), 0.0));
  double rho2 = 0.0;
  if (sigmaMin < threshold) {
    const double ratio = sigmaMin / threshold;
    rho2 = (1.0 - ratio * ratio) * maxDamping * maxDamping;
  }
  PseudoInverseResult r;
  r.pinv = (jtj + rho2 * Matrix5::Identity()).ldlt().solve(j.transpose());
  r.smallest_singular_value = sigmaMin;
  r.damping = std::sqrt(rho2);
  return r;
}

}  // namespace omnindt::arm
