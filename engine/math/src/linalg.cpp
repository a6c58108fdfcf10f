#include "servosim/math/linalg.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

namespace servosim {

namespace detail {

namespace {

Eigen::JacobiSVD<MatrixX> svd_of(const MatrixX& A, bool with_vectors) {
  return Eigen::JacobiSVD<MatrixX>(A, with_vectors ? (Eigen::ComputeThinU | Eigen::ComputeThinV) : 0u);
}

// V diag(gain(sigma_i, sigma_max)) U^T.
template <typename Gain>
MatrixX svd_inverse(const MatrixX& A, Gain gain) {
  const auto svd = svd_of(A, true);
  const auto& sigma = svd.singularValues();
  MatrixX out = MatrixX::Zero(A.cols(), A.rows());
  for (Eigen::Index i = 0; i < sigma.size(); ++i) {
    const double g = gain(sigma(i), sigma(0));
    if (g != 0.0) out.noalias() += (g * svd.matrixV().col(i)) * svd.matrixU().col(i).transpose();
  }
  return out;
}

}  // namespace

Eigen::VectorXd svd_singular_values(const MatrixX& A) { return svd_of(A, false).singularValues(); }

MatrixX svd_pseudo_inverse(const MatrixX& A, double rel_tol) {
  return svd_inverse(A, [rel_tol](double s, double s_max) {
    return (s_max > 0.0 && s > rel_tol * s_max) ? 1.0 / s : 0.0;
  });
}

MatrixX svd_damped_pseudo_inverse(const MatrixX& A, double mu) {
  return svd_inverse(A, [mu](double s, double) {
    const double d = s * s + mu * mu;
    return d > 0.0 ? s / d : 0.0;
  });
}

Vector6 symmetric_eigenvalues(const Matrix6& S) {
  return Eigen::SelfAdjointEigenSolver<Matrix6>(S, Eigen::EigenvaluesOnly).eigenvalues();
}

}  // namespace detail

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

SvdFactors svd_factors(const MatrixX& A) {
  SvdFactors f;
  if (A.size() == 0) {
    f.U = MatrixX::Zero(A.rows(), 0);
    f.V = MatrixX::Identity(A.cols(), A.cols());
    return f;
  }
  const Eigen::JacobiSVD<MatrixX> svd(A, Eigen::ComputeThinU | Eigen::ComputeFullV);
  f.sigma = svd.singularValues();
  f.U = svd.matrixU();
  f.V = svd.matrixV();
  return f;
}

Eigen::VectorXd symmetric_eigenvalues(const MatrixX& S) {
  return Eigen::SelfAdjointEigenSolver<MatrixX>(S, Eigen::EigenvaluesOnly).eigenvalues();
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
