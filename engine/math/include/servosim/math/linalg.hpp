// Pseudo-inverses, rank, kernel and conditioning through the SVD.
//
// All functions take fixed-size or dynamic Eigen matrices. The fast paths of
// the control loop, pseudo_inverse_tall()'s QR and rank_and_condition()'s
// normal-matrix eigenvalues, allocate nothing with fixed sizes (e.g. the 8x6
// interaction matrix of 4 points). The SVD (pseudo_inverse, rank, the rare
// fallbacks) runs on a dynamic copy, compiled once in linalg.cpp: Eigen's SVD
// instantiated for every matrix type made the control-law code take minutes
// and gigabytes to compile.
// A singular value sigma_i counts as non-zero when sigma_i > rel_tol * sigma_max.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>

#include "servosim/math/types.hpp"

namespace servosim {

// A singular value counts as zero when it is at most kDefaultRankTolerance
// times the largest: the threshold ViSP's vpServo uses for its control laws.
// The control laws apply it through task_rank_and_condition() (below), the
// project's one answer to "is this task singular?".
inline constexpr double kDefaultRankTolerance = 1e-6;

namespace detail {

template <typename Derived>
using PlainOf = Eigen::Matrix<double, Derived::RowsAtCompileTime, Derived::ColsAtCompileTime, 0,
                              Derived::MaxRowsAtCompileTime, Derived::MaxColsAtCompileTime>;
template <typename Derived>
using TransposedPlainOf = Eigen::Matrix<double, Derived::ColsAtCompileTime, Derived::RowsAtCompileTime, 0,
                                        Derived::MaxColsAtCompileTime, Derived::MaxRowsAtCompileTime>;

// linalg.cpp: the SVD-based functions, on dynamic matrices.
Eigen::VectorXd svd_singular_values(const MatrixX& A);
// V diag(1/sigma or 0 below rel_tol sigma_max) U^T.
MatrixX svd_pseudo_inverse(const MatrixX& A, double rel_tol);
// V diag(sigma / (sigma^2 + mu^2)) U^T.
MatrixX svd_damped_pseudo_inverse(const MatrixX& A, double mu);
// The eigenvalues of a symmetric 6 x 6 matrix, ascending.
Vector6 symmetric_eigenvalues(const Matrix6& S);

}  // namespace detail

// Moore-Penrose pseudo-inverse A+ (cols x rows), singular values below
// rel_tol * sigma_max treated as zero.
template <typename Derived>
detail::TransposedPlainOf<Derived> pseudo_inverse(const Eigen::MatrixBase<Derived>& A,
                                                  double rel_tol = kDefaultRankTolerance) {
  return detail::svd_pseudo_inverse(MatrixX(A), rel_tol);
}

// Damped least squares inverse A^T (A A^T + mu^2 I)^-1 = V diag(s / (s^2 + mu^2)) U^T:
// bounded gain near singularities, equal to A+ as mu -> 0 on full-rank A.
template <typename Derived>
detail::TransposedPlainOf<Derived> damped_pseudo_inverse(const Eigen::MatrixBase<Derived>& A, double mu) {
  return detail::svd_damped_pseudo_inverse(MatrixX(A), mu);
}

// The min(rows, cols) singular values of A, largest first.
template <typename Derived>
Eigen::VectorXd singular_values(const Eigen::MatrixBase<Derived>& A) {
  return detail::svd_singular_values(MatrixX(A));
}

// Number of singular values above rel_tol * sigma_max.
template <typename Derived>
int rank(const Eigen::MatrixBase<Derived>& A, double rel_tol = kDefaultRankTolerance) {
  const Eigen::VectorXd sigma = singular_values(A);
  if (sigma.size() == 0 || sigma(0) <= 0.0) return 0;
  int r = 0;
  for (Eigen::Index i = 0; i < sigma.size(); ++i) r += sigma(i) > rel_tol * sigma(0) ? 1 : 0;
  return r;
}

// Rank (by rel_tol) and 2-norm condition number of A together, for the
// control loop: from the eigenvalues of the small normal matrix A^T A when A
// is well conditioned (about 4x cheaper than the SVD for 8 x 6), from the SVD
// where those eigenvalues are too inaccurate (sigma_min below ~1e-5 sigma_max:
// their absolute error is ~eps sigma_max^2). A must have at most 6 columns.
struct RankAndCondition {
  int rank = 0;
  double cond = std::numeric_limits<double>::infinity();  // sigma_max / sigma_min over min(rows, cols); +inf if singular
  double sigma_max = 0.0;
};

template <typename Derived>
RankAndCondition rank_and_condition(const Eigen::MatrixBase<Derived>& A, double rel_tol = kDefaultRankTolerance) {
  static_assert(Derived::ColsAtCompileTime == Eigen::Dynamic || Derived::ColsAtCompileTime <= 6,
                "rank_and_condition: at most 6 columns");
  RankAndCondition out;
  const int cols = static_cast<int>(A.cols());
  const int n = static_cast<int>(std::min<Eigen::Index>(A.rows(), A.cols()));
  if (n == 0) return out;
  if (cols == 6) {
    const Matrix6 AtA = A.transpose() * A;
    const Vector6 lambda = detail::symmetric_eigenvalues(AtA);  // ascending; the n largest are the sigma^2
    const double lmin = lambda(6 - n), lmax = lambda(5);
    // Trusted when lambda_min is far above the eigensolver's absolute error
    // (~eps lambda_max); then sigma_min > 1e-5 sigma_max > rel_tol sigma_max
    // for the tolerances used here, and the rank is full.
    constexpr double kTrustedRatio = 1e-10;
    if (lmax > 0.0 && lmin > kTrustedRatio * lmax && std::sqrt(lmin / lmax) > rel_tol) {
      out.rank = n;
      out.cond = std::sqrt(lmax / lmin);
      out.sigma_max = std::sqrt(lmax);
      return out;
    }
  }
  const Eigen::VectorXd sigma = singular_values(A);
  out.sigma_max = sigma(0);
  if (!(sigma(0) > 0.0)) return out;
  for (Eigen::Index i = 0; i < sigma.size(); ++i) out.rank += sigma(i) > rel_tol * sigma(0) ? 1 : 0;
  const double s_min = sigma(sigma.size() - 1);
  out.cond = s_min > 0.0 ? sigma(0) / s_min : std::numeric_limits<double>::infinity();
  return out;
}

// The project's singularity test of a task matrix (an interaction matrix or
// the combination a control law is built on, k x 6): rank_and_condition() of
// the matrix with each row scaled to unit norm (a zero row stays zero and
// loses rank). The scaling makes the answer independent of the features'
// units: a feature in pixels or normalized coordinates, an area in m^2 beside
// a centroid, give the same rank and condition number, where the raw
// singular values would differ by those units (the chapter's 5-moment task
// of a pentagon has a raw condition number of ~4e6 yet is far from singular).
// The control laws refuse a matrix that is rank deficient by it
// (SERVOSIM_SINGULAR), the hybrid task counts its rank m with it, and the
// run's log reports its rank and condition number ("cond"). Row scaling does
// not change the rank in exact arithmetic, nor the kernel.
template <typename Derived>
RankAndCondition task_rank_and_condition(const Eigen::MatrixBase<Derived>& A,
                                         double rel_tol = kDefaultRankTolerance) {
  detail::PlainOf<Derived> scaled = A;
  for (Eigen::Index r = 0; r < scaled.rows(); ++r) {
    const double n = scaled.row(r).norm();
    if (n > 0.0) scaled.row(r) /= n;
  }
  return rank_and_condition(scaled, rel_tol);
}

// sigma_max / sigma_min over the min(rows, cols) singular values; +inf when
// the smallest is zero.
template <typename Derived>
double condition_number(const Eigen::MatrixBase<Derived>& A) {
  const Eigen::VectorXd sigma = singular_values(A);
  if (sigma.size() == 0) return std::numeric_limits<double>::infinity();
  const double s_min = sigma(sigma.size() - 1);
  return s_min > 0.0 ? sigma(0) / s_min : std::numeric_limits<double>::infinity();
}

// Fast exact pseudo-inverse of a tall matrix (rows >= cols) of full column
// rank, for the control loop (e.g. the 8x6 matrix of 4 points: ~10x faster
// than the SVD; no allocation with fixed sizes).
//
// A = Q R by modified Gram-Schmidt, A+ = R^-1 Q^T. Its error is ~ eps kappa(A),
// like the SVD's (the normal matrix (A^T A)^-1 A^T would give eps kappa^2).
// It is trusted only when the factorization succeeds and the condition
// estimate kappa_F = |A|_F |A+|_F (kappa_2 <= kappa_F <= cols * kappa_2) is at
// most min(kMaxTallConditionEstimate, 1 / rel_tol): then sigma_min > rel_tol
// sigma_max, the rank is cols and the result equals pseudo_inverse(A, rel_tol)
// to ~1e-10 relative. Otherwise (ill-conditioned, rank-deficient, wide, or not
// finite) it returns pseudo_inverse(A, rel_tol), the SVD one. `rank_out`, if
// given, receives the rank (cols on the fast path, the SVD's rank otherwise).
inline constexpr double kMaxTallConditionEstimate = 1e6;

template <typename Derived>
detail::TransposedPlainOf<Derived> pseudo_inverse_tall(const Eigen::MatrixBase<Derived>& A,
                                                       double rel_tol = kDefaultRankTolerance,
                                                       int* rank_out = nullptr) {
  constexpr int kCols = Derived::ColsAtCompileTime;
  constexpr int kMaxCols = Derived::MaxColsAtCompileTime;
  const Eigen::Index rows = A.rows(), cols = A.cols();
  auto fallback = [&]() {
    if (rank_out) *rank_out = rank(A, rel_tol);
    return pseudo_inverse(A, rel_tol);
  };
  if (rows < cols || cols == 0) return fallback();

  detail::PlainOf<Derived> Q = A;
  Eigen::Matrix<double, kCols, kCols, 0, kMaxCols, kMaxCols> R(cols, cols);
  R.setZero();
  for (Eigen::Index j = 0; j < cols; ++j) {
    const double norm = Q.col(j).norm();
    if (!(norm > 0.0) || !std::isfinite(norm)) return fallback();
    R(j, j) = norm;
    Q.col(j) /= norm;
    for (Eigen::Index c = j + 1; c < cols; ++c) {
      const double r = Q.col(j).dot(Q.col(c));
      R(j, c) = r;
      Q.col(c) -= r * Q.col(j);
    }
  }
  // A+ = R^-1 Q^T by back substitution on the rows of Q^T.
  detail::TransposedPlainOf<Derived> out = Q.transpose();
  for (Eigen::Index i = cols - 1; i >= 0; --i) {
    for (Eigen::Index c = i + 1; c < cols; ++c) out.row(i) -= R(i, c) * out.row(c);
    out.row(i) /= R(i, i);
  }
  const double kappa_f = A.norm() * out.norm();
  const double max_kappa = rel_tol > 0.0 ? std::min(kMaxTallConditionEstimate, 1.0 / rel_tol)
                                         : kMaxTallConditionEstimate;
  if (!(kappa_f <= max_kappa)) return fallback();
  if (rank_out) *rank_out = static_cast<int>(cols);
  return out;
}

// Orthonormal basis of Ker A (cols x (cols - rank)), e.g. the set S* of
// motions that leave the features unchanged [6.87].
MatrixX kernel_basis(const MatrixX& A, double rel_tol = kDefaultRankTolerance);

// The SVD A = U diag(sigma) V^T of a dynamic matrix, compiled once here:
// sigma descending, U thin (rows x min), V full (cols x cols).
struct SvdFactors {
  Eigen::VectorXd sigma;
  MatrixX U, V;
};
SvdFactors svd_factors(const MatrixX& A);

// The eigenvalues of the symmetric matrix S, ascending (compiled once here).
Eigen::VectorXd symmetric_eigenvalues(const MatrixX& S);

// True when span(B1) == span(B2) (both column bases of the same space R^n),
// measured by the projector difference |P1 - P2| < tol.
bool same_subspace(const MatrixX& B1, const MatrixX& B2, double tol = 1e-9);

}  // namespace servosim
