#include "servosim/vs/hybrid_task.hpp"

#include <Eigen/SVD>

#include <string>

#include "servosim/math/check.hpp"

namespace servosim {

namespace {

void require_rows(Eigen::Index rows, Eigen::Index expected, const char* who, const std::string& name) {
  require(rows == expected, who,
          name + " must have " + std::to_string(expected) + " rows, its row count", static_cast<double>(rows));
}

}  // namespace

HybridTask hybrid_task(const MatrixX& L_hat, double rel_tol) {
  constexpr const char* who = "hybrid_task";
  require(L_hat.rows() > 0, who, "L_hat must have k > 0 rows");
  require(L_hat.cols() == 6, who, "L_hat must have 6 columns, its column count", static_cast<double>(L_hat.cols()));
  require_finite(L_hat, who, "L_hat");

  HybridTask t;
  t.k = static_cast<int>(L_hat.rows());
  const RankAndCondition rc = task_rank_and_condition(L_hat, rel_tol);
  t.m = rc.rank;
  t.cond = rc.cond;
  require(t.m > 0, who, "L_hat has rank 0: there is no visual task to combine with a secondary one");
  const Eigen::JacobiSVD<MatrixX> svd(L_hat, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& sigma = svd.singularValues();

  if (t.m == t.k) {
    t.W = L_hat;
    // W+ = L-hat+ from the same SVD (full row rank: every singular value is kept).
    t.W_pinv = svd.matrixV() * sigma.cwiseInverse().asDiagonal() * svd.matrixU().transpose();
  } else if (t.m == 6) {
    t.W = MatrixX::Identity(6, 6);
    t.W_pinv = MatrixX::Identity(6, 6);
  } else {
    // Orthonormal rows spanning the row space of L-hat: Ker W = Ker L-hat and W+ = W^T.
    t.W = svd.matrixV().leftCols(t.m).transpose();
    t.W_pinv = t.W.transpose();
  }
  // [6.93]; exactly zero when W = I6 rather than a rounding residue.
  t.P = t.m == 6 ? Matrix6::Zero() : Matrix6(Matrix6::Identity() - t.W_pinv * t.W);
  return t;
}

MatrixX hybrid_combination(const HybridTask& task, const MatrixX& L_for_C) {
  constexpr const char* who = "hybrid_combination";
  require_rows(L_for_C.rows(), task.k, who, "the L of C = W L+");
  require(L_for_C.cols() == 6, who, "the L of C = W L+ must have 6 columns, its column count",
          static_cast<double>(L_for_C.cols()));
  require_finite(L_for_C, who, "L");
  if (task.k == task.m) return MatrixX::Identity(task.m, task.k);
  return task.W * pseudo_inverse(L_for_C);  // [6.98]
}

SecondaryTask constant_velocity_secondary(const Vector6& v2) {
  require_finite(v2, "constant_velocity_secondary", "v2");
  SecondaryTask t;
  t.de2_dt = -v2;
  return t;
}

SecondaryTask centring_secondary(const VectorX& s2, const MatrixX& L2, double beta) {
  constexpr const char* who = "centring_secondary";
  require(s2.size() > 0, who, "needs secondary features s2 (k2 > 0)");
  require_rows(L2.rows(), s2.size(), who, "L2");
  require(L2.cols() == 6, who, "L2 must have 6 columns, its column count", static_cast<double>(L2.cols()));
  require(beta >= 0.0 && std::isfinite(beta), who, "beta must be finite and >= 0", beta);
  require_finite(s2, who, "s2");
  require_finite(L2, who, "L2");
  SecondaryTask t;
  t.e2 = beta * L2.transpose() * s2;  // gradient of beta/2 |s2|^2: ds2/dr = L2
  return t;
}

Vector6 hybrid_task_function(const HybridTask& task, const VectorX& e1, const Vector6& e2) {
  require_rows(e1.size(), task.m, "hybrid_task_function", "e1");
  return task.W_pinv * e1 + task.P * e2;  // [6.92]
}

Vector6 hybrid_velocity(const HybridTask& task, const VectorX& e1, const SecondaryTask& secondary, double lambda,
                        const VectorX& de1_dt) {
  constexpr const char* who = "hybrid_velocity";
  require(lambda >= 0.0 && std::isfinite(lambda), who, "lambda must be finite and >= 0", lambda);
  require_finite(e1, who, "e1");
  Vector6 de_dt = task.P * secondary.de2_dt;  // [6.100]
  if (de1_dt.size() > 0) {
    require_rows(de1_dt.size(), task.m, who, "de1/dt");
    require_finite(de1_dt, who, "de1/dt");
    de_dt += task.W_pinv * de1_dt;
  }
  return -lambda * hybrid_task_function(task, e1, secondary.e2) - de_dt;  // [6.97]
}

}  // namespace servosim
