#include "servosim/math/twist_transform.hpp"

#include <gtest/gtest.h>

#include "finite_difference.hpp"

namespace servosim {
namespace {

// aVb maps a twist of frame b (expressed in b) to the same rigid motion
// expressed in a: moving b by exp(h v_b) in its own frame moves a (rigidly
// attached, aMb fixed) by exp(h v_a). Check by finite differences of poses.
TEST(TwistTransform, MapsTheSameRigidMotion) {
  auto rng = test::seeded_rng(20);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 20; ++i) {
    const Pose wMa = test::random_viewing_pose(rng);
    const Pose aMb = test::random_viewing_pose(rng, 0.1, 1.0, 2.0, 0.5);
    Vector6 v_b;
    for (int k = 0; k < 6; ++k) v_b(k) = n(rng);
    const double h = 1e-6;
    // Frame b moves: wMb' = wMb exp(h v_b); the attached a follows: wMa' = wMb' bMa.
    const Pose wMb = wMa * aMb;
    auto a_after = [&](double s) { return wMb * se3_exp(s * h * v_b) * inverse(aMb); };
    const Vector6 v_a_numeric = (se3_log(inverse(wMa) * a_after(1.0)) - se3_log(inverse(wMa) * a_after(-1.0))) / (2 * h);
    const Vector6 v_a = twist_transform(aMb) * v_b;
    EXPECT_LT((v_a - v_a_numeric).norm(), 1e-6 * (1.0 + v_a.norm()));
  }
}

TEST(TwistTransform, InverseIsClosedForm) {
  auto rng = test::seeded_rng(21);
  for (int i = 0; i < 20; ++i) {
    const Pose aMb = test::random_viewing_pose(rng, 0.1, 2.0, 3.0, 1.0);
    EXPECT_LT((twist_transform_inverse(aMb) * twist_transform(aMb) - Matrix6::Identity()).norm(), 1e-12);
    EXPECT_LT((twist_transform_inverse(aMb) - twist_transform(inverse(aMb))).norm(), 1e-12);
  }
}

TEST(TwistTransform, ChangeFrameOfAnInteractionMatrix) {
  // L_b = L_a aVb gives the same feature rate for the same motion.
  auto rng = test::seeded_rng(22);
  std::normal_distribution<double> n(0.0, 1.0);
  const Pose aMb = test::random_viewing_pose(rng);
  InteractionMatrix<2> L_a;
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 6; ++c) L_a(r, c) = n(rng);
  Vector6 v_b;
  for (int k = 0; k < 6; ++k) v_b(k) = n(rng);
  const auto L_b = change_frame(L_a, aMb);
  EXPECT_LT((L_b * v_b - L_a * (twist_transform(aMb) * v_b)).norm(), 1e-12);
}

}  // namespace
}  // namespace servosim
