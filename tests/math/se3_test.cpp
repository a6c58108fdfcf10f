#include "servosim/math/se3.hpp"

#include <gtest/gtest.h>

#include "finite_difference.hpp"

namespace servosim {
namespace {

TEST(Skew, IsTheCrossProduct) {
  auto rng = test::seeded_rng(1);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 20; ++i) {
    const Vector3 a(n(rng), n(rng), n(rng)), b(n(rng), n(rng), n(rng));
    EXPECT_LT((skew(a) * b - a.cross(b)).norm(), 1e-14);
    EXPECT_LT((vee(skew(a)) - a).norm(), 1e-15);
  }
}

TEST(Se3, ExpLogRoundTrip) {
  auto rng = test::seeded_rng(2);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 50; ++i) {
    Vector6 xi;
    for (int k = 0; k < 6; ++k) xi(k) = n(rng);
    if (xi.tail<3>().norm() >= M_PI) xi.tail<3>() *= 3.0 / xi.tail<3>().norm();
    const Vector6 back = se3_log(se3_exp(xi));
    EXPECT_LT((back - xi).norm(), 1e-10) << xi.transpose();
  }
}

TEST(Se3, ExpIsTheFlowOfAConstantTwist) {
  // d/dt exp(t xi) at t = 0 is the twist in the moving frame: integrate
  // many small steps M <- M * (I + dt xi^) and compare with exp.
  Vector6 xi;
  xi << 0.3, -0.2, 0.5, 0.4, -0.7, 0.9;
  Pose M = Pose::Identity();
  const int steps = 100000;
  const double dt = 1.0 / steps;
  for (int i = 0; i < steps; ++i) {
    Pose step = Pose::Identity();
    step.linear() = Matrix3::Identity() + dt * skew(xi.tail<3>());
    step.translation() = dt * xi.head<3>();
    M = M * step;
    // Re-orthonormalize to keep the first-order steps on SO(3).
    Eigen::JacobiSVD<Matrix3> svd(M.linear(), Eigen::ComputeFullU | Eigen::ComputeFullV);
    M.linear() = svd.matrixU() * svd.matrixV().transpose();
  }
  const Pose E = se3_exp(xi);
  EXPECT_LT((M.linear() - E.linear()).norm(), 1e-4);
  EXPECT_LT((M.translation() - E.translation()).norm(), 1e-4);
}

TEST(Se3, SmallAnglesAreContinuous) {
  Vector6 xi;
  xi << 1.0, 2.0, 3.0, 1e-9, -2e-9, 3e-9;
  const Pose E = se3_exp(xi);
  EXPECT_LT((E.translation() - xi.head<3>()).norm(), 1e-8);
  EXPECT_LT((se3_log(E) - xi).norm(), 1e-12);
}

TEST(Se3, InverseAndCompose) {
  auto rng = test::seeded_rng(3);
  for (int i = 0; i < 20; ++i) {
    const Pose aMb = test::random_viewing_pose(rng);
    const Pose bMc = test::random_viewing_pose(rng);
    EXPECT_LT((compose(aMb, inverse(aMb)).matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-14);
    EXPECT_LT((compose(aMb, bMc).matrix() - aMb.matrix() * bMc.matrix()).norm(), 1e-14);
    EXPECT_LT((inverse(aMb).matrix() - aMb.matrix().inverse()).norm(), 1e-12);
  }
}

TEST(Se3, RejectsNonFiniteTwist) {
  Vector6 xi = Vector6::Zero();
  xi(4) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(se3_exp(xi), std::invalid_argument);
}

}  // namespace
}  // namespace servosim
