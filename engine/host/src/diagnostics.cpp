#include "servosim/host/diagnostics.hpp"

#include <Eigen/Eigenvalues>

namespace servosim::host {

double stability_min_eig(const RowMajorD& D, const RowMajorL& L_true) {
  if (L_true.rows() >= 6) {
    const Matrix6 M = D * L_true;
    const Eigen::SelfAdjointEigenSolver<Matrix6> eig(0.5 * (M + M.transpose()), Eigen::EigenvaluesOnly);
    return eig.eigenvalues()(0);
  }
  const MatrixX M = L_true * D;
  const Eigen::SelfAdjointEigenSolver<MatrixX> eig(0.5 * (M + M.transpose()), Eigen::EigenvaluesOnly);
  return eig.eigenvalues()(0);
}

}  // namespace servosim::host
