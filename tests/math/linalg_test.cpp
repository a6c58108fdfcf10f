#include "servosim/math/linalg.hpp"

#include <gtest/gtest.h>

#include "finite_difference.hpp"

namespace servosim {
namespace {

MatrixX random_matrix(std::mt19937& rng, int rows, int cols) {
  std::normal_distribution<double> n(0.0, 1.0);
  MatrixX A(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) A(r, c) = n(rng);
  return A;
}

// The four Penrose conditions define A+ uniquely.
void expect_penrose(const MatrixX& A, const MatrixX& P, double tol) {
  EXPECT_LT((A * P * A - A).norm(), tol);
  EXPECT_LT((P * A * P - P).norm(), tol);
  EXPECT_LT(((A * P).transpose() - A * P).norm(), tol);
  EXPECT_LT(((P * A).transpose() - P * A).norm(), tol);
}

TEST(PseudoInverse, PenroseConditionsFullAndDeficientRank) {
  auto rng = test::seeded_rng(30);
  for (int i = 0; i < 20; ++i) {
    const MatrixX tall = random_matrix(rng, 8, 6);
    expect_penrose(tall, pseudo_inverse(tall), 1e-10);
    const MatrixX wide = random_matrix(rng, 3, 6);
    expect_penrose(wide, pseudo_inverse(wide), 1e-10);
    // Rank 4 of an 8x6 matrix: product of 8x4 and 4x6.
    const MatrixX deficient = random_matrix(rng, 8, 4) * random_matrix(rng, 4, 6);
    EXPECT_EQ(rank(deficient), 4);
    expect_penrose(deficient, pseudo_inverse(deficient), 1e-9);
  }
}

TEST(PseudoInverse, FixedSizeMatchesDynamic) {
  auto rng = test::seeded_rng(31);
  const MatrixX A = random_matrix(rng, 8, 6);
  const Eigen::Matrix<double, 8, 6> Af = A;
  const Eigen::Matrix<double, 6, 8> Pf = pseudo_inverse(Af);
  EXPECT_LT((Pf - pseudo_inverse(A)).norm(), 1e-12);
  // Full column rank: A+ = (A^T A)^-1 A^T, computed independently.
  EXPECT_LT((Pf - (A.transpose() * A).inverse() * A.transpose()).norm(), 1e-10);
}

TEST(PseudoInverse, ZeroMatrix) {
  EXPECT_EQ(pseudo_inverse(MatrixX::Zero(3, 2)), MatrixX::Zero(2, 3));
  EXPECT_EQ(rank(MatrixX::Zero(3, 2)), 0);
}

TEST(DampedPseudoInverse, EqualsNormalEquationsForm) {
  auto rng = test::seeded_rng(32);
  const MatrixX A = random_matrix(rng, 4, 6);
  const double mu = 0.3;
  const MatrixX expected = A.transpose() * (A * A.transpose() + mu * mu * MatrixX::Identity(4, 4)).inverse();
  EXPECT_LT((damped_pseudo_inverse(A, mu) - expected).norm(), 1e-12);
  EXPECT_LT((damped_pseudo_inverse(A, 1e-9) - pseudo_inverse(A)).norm(), 1e-6);
}

TEST(Kernel, BasisIsOrthonormalAndAnnihilated) {
  auto rng = test::seeded_rng(33);
  const MatrixX A = random_matrix(rng, 5, 3) * random_matrix(rng, 3, 6);
  const MatrixX K = kernel_basis(A);
  ASSERT_EQ(K.cols(), 3);
  EXPECT_LT((A * K).norm(), 1e-10);
  EXPECT_LT((K.transpose() * K - MatrixX::Identity(3, 3)).norm(), 1e-12);
  EXPECT_TRUE(same_subspace(K, kernel_basis(2.0 * A)));
  EXPECT_FALSE(same_subspace(K, MatrixX::Identity(6, 6).leftCols(3)));
}

TEST(ConditionNumber, RatioOfExtremeSingularValues) {
  Eigen::Matrix<double, 3, 2> A;
  A << 3, 0, 0, 0.5, 0, 0;
  EXPECT_NEAR(condition_number(A), 6.0, 1e-12);
  A(1, 1) = 0.0;
  EXPECT_TRUE(std::isinf(condition_number(A)));
}

}  // namespace
}  // namespace servosim
