#include "servosim/vs/plane_feature.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <string>

#include "finite_difference.hpp"
#include "servosim/math/se3.hpp"

namespace servosim {
namespace {

// A plane fixed in the object frame: unit normal on through the point oP.
struct ObjectPlane {
  Vector3 on;
  Vector3 oP;
};

ObjectPlane random_object_plane(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> o(-0.2, 0.2);
  return {Vector3(n(rng), n(rng), n(rng)).normalized(), Vector3(o(rng), o(rng), o(rng))};
}

// Exact geometry: the plane moved into the camera frame, s = (u, D) with
// u . X + D = 0, i.e. D = -u . cP.
VectorX plane_in_camera(const Pose& cMo, const ObjectPlane& p) {
  const Vector3 u = cMo.linear() * p.on;
  const Vector3 cP = cMo * p.oP;
  VectorX s(4);
  s << u, -u.dot(cP);
  return s;
}

// Tolerance: |s| <= ~2, h = 1e-6: central differences are good to ~1e-9.
constexpr double kH = 1e-6;
constexpr double kTol = 1e-7;

TEST(PlaneFeature, MatchesFiniteDifferencesConventionUXPlusDZero) {
  auto rng = test::seeded_rng(600);
  for (int i = 0; i < 25; ++i) {
    const Pose cMo = test::random_viewing_pose(rng, 0.5, 2.0, 0.8, 0.3);
    const ObjectPlane p = random_object_plane(rng);
    const VectorX s = plane_in_camera(cMo, p);
    const Feature<4> f = plane_feature(s.head<3>(), s(3));
    EXPECT_TRUE(test::matrices_near(f.s, s, 1e-15));
    const MatrixX L_num = test::numerical_interaction([&](const Pose& M) { return plane_in_camera(M, p); }, cMo, kH);
    EXPECT_TRUE(test::matrices_near(f.L, L_num, kTol)) << "pose " << i;
  }
}

// The other sign convention, u . X = D, flips the D row: the printed [6.58]
// is wrong for it. This pins down which convention the code documents.
TEST(PlaneFeature, ConventionUXEqualsDFlipsTheDistanceRow) {
  auto rng = test::seeded_rng(601);
  for (int i = 0; i < 20; ++i) {
    const Pose cMo = test::random_viewing_pose(rng, 0.5, 2.0, 0.8, 0.3);
    const ObjectPlane p = random_object_plane(rng);
    auto s_other = [&](const Pose& M) {
      VectorX s = plane_in_camera(M, p);
      s(3) = -s(3);  // D' = u . X
      return s;
    };
    const VectorX s = s_other(cMo);
    const MatrixX L_num = test::numerical_interaction(s_other, cMo, kH);
    const InteractionMatrix<4> L = plane_interaction(s.head<3>());
    EXPECT_TRUE(test::matrices_near(L.topRows<3>(), L_num.topRows(3), kTol));
    EXPECT_TRUE(test::matrices_near(-L.row(3), L_num.row(3), kTol));
    EXPECT_GT((L.row(3) - L_num.row(3)).cwiseAbs().maxCoeff(), 0.1);
  }
}

TEST(PlaneFeature, PrintedForm) {
  const Vector3 u = Vector3(0.3, -0.4, 0.5).normalized();
  const InteractionMatrix<4> L = plane_interaction(u);
  EXPECT_TRUE(test::matrices_near(L.block<3, 3>(0, 0), Matrix3::Zero(), 0.0));
  EXPECT_TRUE(test::matrices_near(L.block<3, 3>(0, 3), skew(u), 0.0));
  EXPECT_TRUE(test::matrices_near(L.block<1, 3>(3, 0), u.transpose(), 0.0));
  EXPECT_TRUE(test::matrices_near(L.block<1, 3>(3, 3), Eigen::RowVector3d::Zero(), 0.0));
}

template <typename F>
void expect_throw_naming(F&& f, const std::string& name) {
  try {
    f();
    ADD_FAILURE() << "expected std::invalid_argument naming " << name;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
  }
}

TEST(PlaneFeature, RejectsBadInput) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  expect_throw_naming([] { plane_feature(Vector3(0.0, 0.0, 2.0), 1.0); }, "plane_feature");
  expect_throw_naming([] { plane_feature(Vector3::Zero(), 1.0); }, "plane_feature");
  expect_throw_naming([&] { plane_feature(Vector3(nan, 0.0, 1.0), 1.0); }, "plane_feature");
  expect_throw_naming([&] { plane_feature(Vector3::UnitZ(), nan); }, "plane_feature");
  expect_throw_naming([] { plane_feature(Vector3::UnitZ(), std::numeric_limits<double>::infinity()); },
                      "plane_feature");
  expect_throw_naming([] { plane_interaction(Vector3(1.0, 1.0, 0.0)); }, "plane_interaction");
  EXPECT_THROW(plane_feature(Vector3(0.0, 0.0, 0.9), 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace servosim
