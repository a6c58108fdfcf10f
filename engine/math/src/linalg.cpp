#include "servosim/math/linalg.hpp"

namespace servosim {

MatrixX kernel_basis(const MatrixX& A, double rel_tol) {
  const Eigen::Index n = A.cols();
  if (A.rows() == 0) return MatrixX::Identity(n, n);
  Eigen::JacobiSVD<MatrixX> svd(A, Eigen::ComputeFullV);
  const auto& sigma = svd.singularValues();
  int r = 0;
  if (sigma.size() > 0 && sigma(0) > 0.0)
    for (Eigen::Index i = 0; i < sigma.size(); ++i) r += sigma(i) > rel_tol * sigma(0) ? 1 : 0;
  return svd.matrixV().rightCols(n - r);
}

bool same_subspace(const MatrixX& B1, const MatrixX& B2, double tol) {
  if (B1.rows() != B2.rows()) return false;
  auto projector = [](const MatrixX& B) -> MatrixX {
    if (B.cols() == 0) return MatrixX::Zero(B.rows(), B.rows());
    return B * pseudo_inverse(B);
  };
  return (projector(B1) - projector(B2)).norm() < tol;
}

}  // namespace servosim
