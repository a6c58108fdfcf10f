// The stability products of [6.66], [6.68], [6.81], [6.83] on matrices whose
// answers are known by hand: an exact model (the products are I), a model
// twice too large (I / 2), a product with positive eigenvalues whose
// symmetric part is not positive definite, and the cases without an answer.
#include "servosim/vs/stability_conditions.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <random>

#include "finite_difference.hpp"

namespace servosim {
namespace {

MatrixX random_matrix(std::mt19937& rng, int rows, int cols) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MatrixX M(rows, cols);
  for (Eigen::Index i = 0; i < M.size(); ++i) M.data()[i] = u(rng);
  return M;
}

TEST(StabilityConditions, MinSymmetricEigenvalueIsThatOfTheSymmetricPart) {
  MatrixX M(2, 2);
  M << 1, 4, 0, 1;  // eigenvalues 1, 1; (M + M^T) / 2 = [1 2; 2 1]: -1 and 3
  EXPECT_NEAR(min_symmetric_eigenvalue(M), -1.0, 1e-12);
}

TEST(StabilityConditions, ExactAndScaledModelsOfEightRows) {
  auto rng = test::seeded_rng(66);
  const MatrixX L = random_matrix(rng, 8, 6);
  StabilityInputs in;
  in.L_true = L;
  in.L_hat = L;
  in.L_hat_star = L;
  in.C = pseudo_inverse(L);
  auto c = stability_conditions(in);
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c[0].equation, "[6.66]");
  EXPECT_TRUE(c[0].applicable);
  EXPECT_NEAR(c[0].min_eigenvalue, 1.0, 1e-9);
  EXPECT_TRUE(c[0].holds);
  EXPECT_FALSE(c[1].applicable) << "k = 8";
  EXPECT_NE(c[1].reason.find("k = 8"), std::string::npos) << c[1].reason;
  EXPECT_NEAR(c[2].min_eigenvalue, 1.0, 1e-9);
  EXPECT_NEAR(c[3].min_eigenvalue, 1.0, 1e-9);

  // The model twice the truth: C = (2L)+, every product is I / 2.
  in.L_hat = 2.0 * L;
  in.L_hat_star = 2.0 * L;
  in.C = pseudo_inverse(in.L_hat);
  c = stability_conditions(in);
  for (int i : {0, 2, 3}) EXPECT_NEAR(c[i].min_eigenvalue, 0.5, 1e-9) << c[i].equation;

  // No exact L: nothing applies.
  in.L_true.resize(0, 0);
  for (const auto& x : stability_conditions(in)) {
    EXPECT_FALSE(x.applicable) << x.equation;
    const char* why = x.equation == "[6.68]" ? "k = 8" : "L_true";
    EXPECT_NE(x.reason.find(why), std::string::npos) << x.reason;
  }
}

TEST(StabilityConditions, SixRowsAgainstAProductComputedHere) {
  auto rng = test::seeded_rng(68);
  const MatrixX L = random_matrix(rng, 6, 6) + 3.0 * MatrixX::Identity(6, 6);
  const MatrixX L_hat = L + 0.3 * random_matrix(rng, 6, 6);
  StabilityInputs in;
  in.L_true = L;
  in.L_hat = L_hat;
  in.L_hat_star = L;
  in.C = MatrixX::Identity(6, 6);  // [6.67]: C = I
  const auto c = stability_conditions(in);
  const MatrixX M68 = L * Eigen::FullPivLU<MatrixX>(L_hat).inverse();
  const MatrixX S = 0.5 * (M68 + M68.transpose());
  const double expected = Eigen::SelfAdjointEigenSolver<MatrixX>(S).eigenvalues()(0);
  ASSERT_TRUE(c[1].applicable);
  EXPECT_NEAR(c[1].min_eigenvalue, expected, 1e-10);
  EXPECT_NEAR(c[0].min_eigenvalue, expected, 1e-10) << "[6.66] with C = I is [6.68]";
  EXPECT_LT((c[1].M - M68).norm(), 1e-10);
}

TEST(StabilityConditions, RankDeficientModelsAreNotApplicable) {
  auto rng = test::seeded_rng(104);
  const MatrixX L = random_matrix(rng, 4, 6);  // four rangefinders: k = 4 < 6
  StabilityInputs in;
  in.L_true = L;
  in.L_hat = L;
  in.L_hat_star = L;
  in.C = MatrixX::Zero(6, 4);
  in.C.topRows(4) = MatrixX::Identity(4, 4);
  for (const auto& x : stability_conditions(in)) {
    EXPECT_FALSE(x.applicable) << x.equation;
    const char* why = x.equation == "[6.68]" ? "k = 4" : "rank";
    EXPECT_NE(x.reason.find(why), std::string::npos) << x.equation << ": " << x.reason;
  }
}

}  // namespace
}  // namespace servosim
