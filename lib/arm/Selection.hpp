#pragma once

// Selection matrices of the parallel force-impedance law in the task frame
// (axes x, y, z, rx, ry, rz; x = approach direction): S_f selects the force-controlled approach
// axis, S_v the five impedance-controlled directions. Both have orthonormal columns, so their
// pseudo-inverses are their transposes.

#include <Eigen/Core>

namespace omnindt::arm {

using ForceSelection = Eigen::Matrix<double, 6, 1>;
using ImpedanceSelection = Eigen::Matrix<double, 6, 5>;

inline ForceSelection forceSelection() { return ForceSelection::Unit(0); }

inline ImpedanceSelection impedanceSelection() {
  ImpedanceSelection s = ImpedanceSelection::Zero();
  s.bottomRows<5>().setIdentity();
  return s;
}

// Moore-Penrose pseudo-inverse of a full-column-rank selection: (SᵀS)⁻¹Sᵀ.
template <int Cols>
Eigen::Matrix<double, Cols, 6> selectionPinv(const Eigen::Matrix<double, 6, Cols> &s) {
  return (s.transpose() * s).inverse() * s.transpose();
}

}  // namespace omnindt::arm
