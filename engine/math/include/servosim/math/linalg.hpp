// Pseudo-inverses, rank, kernel and conditioning through the SVD.
//
// All functions take fixed-size or dynamic Eigen matrices; with fixed sizes
// (e.g. the 8x6 interaction matrix of 4 points) nothing is allocated.
// A singular value sigma_i counts as non-zero when sigma_i > rel_tol * sigma_max.
#pragma once

#include <Eigen/SVD>

#include <algorithm>
#include <limits>

#include "servosim/math/types.hpp"

namespace servosim {

inline constexpr double kDefaultRankTolerance = 1e-9;

namespace detail {

template <typename Derived>
using PlainOf = Eigen::Matrix<double, Derived::RowsAtCompileTime, Derived::ColsAtCompileTime, 0,
                              Derived::MaxRowsAtCompileTime, Derived::MaxColsAtCompileTime>;
template <typename Derived>
using TransposedPlainOf = Eigen::Matrix<double, Derived::ColsAtCompileTime, Derived::RowsAtCompileTime, 0,
                                        Derived::MaxColsAtCompileTime, Derived::MaxRowsAtCompileTime>;

template <typename Derived>
Eigen::JacobiSVD<PlainOf<Derived>> svd_of(const Eigen::MatrixBase<Derived>& A, bool with_vectors) {
  // Thin factors exist only for a dynamic number of columns (Eigen's rule).
  constexpr bool dynamic = Derived::ColsAtCompileTime == Eigen::Dynamic;
  const unsigned vectors = dynamic ? (Eigen::ComputeThinU | Eigen::ComputeThinV)
                                   : (Eigen::ComputeFullU | Eigen::ComputeFullV);
  return Eigen::JacobiSVD<PlainOf<Derived>>(A, with_vectors ? vectors : 0u);
}

// Shared body of the plain and damped pseudo-inverses: V diag(f(sigma)) U^T.
template <typename Derived, typename Gain>
TransposedPlainOf<Derived> svd_inverse(const Eigen::MatrixBase<Derived>& A, Gain gain) {
  const auto svd = svd_of(A, true);
  const auto& sigma = svd.singularValues();
  TransposedPlainOf<Derived> out(A.cols(), A.rows());
  out.setZero();
  for (Eigen::Index i = 0; i < sigma.size(); ++i) {
    const double g = gain(sigma(i), sigma(0));
    if (g != 0.0) out.noalias() += (g * svd.matrixV().col(i)) * svd.matrixU().col(i).transpose();
  }
  return out;
}

}  // namespace detail

// Moore-Penrose pseudo-inverse A+ (cols x rows), singular values below
// rel_tol * sigma_max treated as zero.
template <typename Derived>
detail::TransposedPlainOf<Derived> pseudo_inverse(const Eigen::MatrixBase<Derived>& A,
                                                  double rel_tol = kDefaultRankTolerance) {
  return detail::svd_inverse(A, [rel_tol](double s, double s_max) {
    return (s_max > 0.0 && s > rel_tol * s_max) ? 1.0 / s : 0.0;
  });
}

// Damped least squares inverse A^T (A A^T + mu^2 I)^-1 = V diag(s / (s^2 + mu^2)) U^T:
// bounded gain near singularities, equal to A+ as mu -> 0 on full-rank A.
template <typename Derived>
detail::TransposedPlainOf<Derived> damped_pseudo_inverse(const Eigen::MatrixBase<Derived>& A, double mu) {
  return detail::svd_inverse(A, [mu](double s, double) {
    const double d = s * s + mu * mu;
    return d > 0.0 ? s / d : 0.0;
  });
}

// Number of singular values above rel_tol * sigma_max.
template <typename Derived>
int rank(const Eigen::MatrixBase<Derived>& A, double rel_tol = kDefaultRankTolerance) {
  const auto svd = detail::svd_of(A, false);
  const auto& sigma = svd.singularValues();
  if (sigma.size() == 0 || sigma(0) <= 0.0) return 0;
  int r = 0;
  for (Eigen::Index i = 0; i < sigma.size(); ++i) r += sigma(i) > rel_tol * sigma(0) ? 1 : 0;
  return r;
}

// sigma_max / sigma_min over the min(rows, cols) singular values; +inf when
// the smallest is zero.
template <typename Derived>
double condition_number(const Eigen::MatrixBase<Derived>& A) {
  const auto svd = detail::svd_of(A, false);
  const auto& sigma = svd.singularValues();
  if (sigma.size() == 0) return std::numeric_limits<double>::infinity();
  const double s_min = sigma(sigma.size() - 1);
  return s_min > 0.0 ? sigma(0) / s_min : std::numeric_limits<double>::infinity();
}

// Orthonormal basis of Ker A (cols x (cols - rank)), e.g. the set S* of
// motions that leave the features unchanged [6.87].
MatrixX kernel_basis(const MatrixX& A, double rel_tol = kDefaultRankTolerance);

// True when span(B1) == span(B2) (both column bases of the same space R^n),
// measured by the projector difference |P1 - P2| < tol.
bool same_subspace(const MatrixX& B1, const MatrixX& B2, double tol = 1e-9);

}  // namespace servosim
