#include "servosim/math/theta_u.hpp"

#include <gtest/gtest.h>

#include "finite_difference.hpp"

namespace servosim {
namespace {

// Independent construction: R from an axis and angle with Eigen's AngleAxis.
Matrix3 rotation(double theta, const Vector3& u) { return Eigen::AngleAxisd(theta, u.normalized()).toRotationMatrix(); }

TEST(ThetaU, RoundTripOnRandomRotations) {
  auto rng = test::seeded_rng(10);
  for (int i = 0; i < 200; ++i) {
    const Matrix3 R = test::random_rotation(rng);
    const Vector3 tu = theta_u_from_rotation(R);
    EXPECT_LE(tu.norm(), M_PI + 1e-12);
    EXPECT_LT((rotation_from_theta_u(tu) - R).norm(), 1e-12) << "R=\n" << R;
  }
}

TEST(ThetaU, MatchesAxisAngle) {
  auto rng = test::seeded_rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> a(0.0, M_PI - 1e-3);
  for (int i = 0; i < 100; ++i) {
    const Vector3 u = Vector3(n(rng), n(rng), n(rng)).normalized();
    const double theta = a(rng);
    EXPECT_LT((theta_u_from_rotation(rotation(theta, u)) - theta * u).norm(), 1e-11);
  }
}

TEST(ThetaU, NearZeroHasNoDivisionByZero) {
  EXPECT_EQ(theta_u_from_rotation(Matrix3::Identity()), Vector3::Zero());
  for (double theta : {1e-15, 1e-12, 1e-9, 1e-6, 1e-4, 1e-3}) {
    const Vector3 u = Vector3(1.0, -2.0, 0.5).normalized();
    const Vector3 tu = theta_u_from_rotation(rotation(theta, u));
    ASSERT_TRUE(tu.allFinite());
    EXPECT_LT((tu - theta * u).norm(), 1e-15 + 1e-9 * theta) << theta;
  }
}

TEST(ThetaU, AtPiTheAxisIsTheEigenvectorOfEigenvalueOne) {
  auto rng = test::seeded_rng(12);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 50; ++i) {
    const Vector3 u = Vector3(n(rng), n(rng), n(rng)).normalized();
    for (double theta : {M_PI, M_PI - 1e-9, M_PI - 1e-5, M_PI - 5e-3, M_PI - 2e-2}) {
      const Matrix3 R = rotation(theta, u);
      const Vector3 tu = theta_u_from_rotation(R);
      ASSERT_TRUE(tu.allFinite());
      EXPECT_NEAR(tu.norm(), theta, 1e-9);
      // R u = u, and R is recovered (at pi, u and -u give the same R).
      EXPECT_LT((R * tu.normalized() - tu.normalized()).norm(), 1e-8);
      EXPECT_LT((rotation_from_theta_u(tu) - R).norm(), 1e-8) << theta;
      if (theta < M_PI - 1e-6) {
        EXPECT_GT(tu.dot(u), 0.0) << "sign lost at theta=" << theta;
      }
    }
  }
}

TEST(ThetaU, RejectsNonRotations) {
  Matrix3 M = Matrix3::Identity();
  M(0, 0) = 2.0;
  EXPECT_THROW(theta_u_from_rotation(M), std::invalid_argument);
  EXPECT_THROW(theta_u_from_rotation(-Matrix3::Identity()), std::invalid_argument);
  M = Matrix3::Identity();
  M(1, 2) = std::nan("");
  EXPECT_THROW(theta_u_from_rotation(M), std::invalid_argument);
}

TEST(Sinc, IsSmoothAtZero) {
  EXPECT_EQ(sinc(0.0), 1.0);
  for (double x : {1e-6, 1e-4, 1e-3, 0.5, 2.0}) EXPECT_NEAR(sinc(x), std::sin(x) / x, 1e-15);
  EXPECT_NEAR(sinc(M_PI), 0.0, 1e-15);
}

}  // namespace
}  // namespace servosim
