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
  Plane plane() const { return {on, on.dot(oP)}; }  // n . X = d
};

ObjectPlane random_object_plane(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> o(-0.2, 0.2);
  return {Vector3(n(rng), n(rng), n(rng)).normalized(), Vector3(o(rng), o(rng), o(rng))};
}

// Exact geometry, independent of the code under test: the normal and a point
// of the plane moved into the camera frame, s = (n, d) with n . X = d, i.e.
// d = n . cP.
VectorX plane_in_camera(const Pose& cMo, const ObjectPlane& p) {
  const Vector3 n = cMo.linear() * p.on;
  const Vector3 cP = cMo * p.oP;
  VectorX s(4);
  s << n, n.dot(cP);
  return s;
}

Plane as_plane(const VectorX& s) { return {s.head<3>(), s(3)}; }

// Tolerance: |s| <= ~2, h = 1e-6: central differences are good to ~1e-9.
constexpr double kH = 1e-6;
constexpr double kTol = 1e-7;
constexpr int kPoses = 25;

// The judge: central differences under camera motions pose * exp(h xi_k).
TEST(PlaneFeature, MatchesFiniteDifferencesConventionNXEqualsD) {
  auto rng = test::seeded_rng(600);
  for (int i = 0; i < kPoses; ++i) {
    const Pose cMo = test::random_viewing_pose(rng, 0.5, 2.0, 0.8, 0.3);
    const ObjectPlane p = random_object_plane(rng);
    const VectorX s = plane_in_camera(cMo, p);
    // Same plane as transform_plane gives (the one owner of moving planes).
    const Plane c_plane = transform_plane(cMo, p.plane());
    EXPECT_TRUE(test::matrices_near(c_plane.n, s.head<3>(), 1e-15));
    EXPECT_NEAR(c_plane.d, s(3), 1e-14);
    const Feature<4> f = plane_feature(as_plane(s));
    EXPECT_TRUE(test::matrices_near(f.s, s, 0.0));
    const MatrixX L_num = test::numerical_interaction([&](const Pose& M) { return plane_in_camera(M, p); }, cMo, kH);
    EXPECT_TRUE(test::matrices_near(f.L, L_num, kTol)) << "pose " << i;
    EXPECT_TRUE(test::matrices_near(plane_interaction(as_plane(s)), f.L, 0.0));
  }
}

// The printed [6.58] is written for (u, D) with u . X + D = 0, i.e. u = n,
// D = -d: with that D the finite differences give the printed last row +u^T,
// ours is its negative. This pins down how the two conventions relate.
TEST(PlaneFeature, PrintedConventionUXPlusDZeroFlipsTheDistanceRow) {
  auto rng = test::seeded_rng(601);
  for (int i = 0; i < 20; ++i) {
    const Pose cMo = test::random_viewing_pose(rng, 0.5, 2.0, 0.8, 0.3);
    const ObjectPlane p = random_object_plane(rng);
    auto s_printed = [&](const Pose& M) {
      VectorX s = plane_in_camera(M, p);
      s(3) = -s(3);  // D = -d
      return s;
    };
    const VectorX s = plane_in_camera(cMo, p);
    const MatrixX L_num = test::numerical_interaction(s_printed, cMo, kH);
    const InteractionMatrix<4> L = plane_interaction(as_plane(s));
    EXPECT_TRUE(test::matrices_near(L.topRows<3>(), L_num.topRows(3), kTol));
    EXPECT_TRUE(test::matrices_near(-L.row(3), L_num.row(3), kTol));
    EXPECT_TRUE(test::matrices_near(L_num.block(3, 0, 1, 3), s.head<3>().transpose(), kTol));  // printed +u^T
    EXPECT_GT((L.row(3) - L_num.row(3)).cwiseAbs().maxCoeff(), 0.1);
  }
}

TEST(PlaneFeature, PrintedFormWithTheLastRowForNXEqualsD) {
  const Plane p{Vector3(0.3, -0.4, 0.5).normalized(), 0.8};
  const InteractionMatrix<4> L = plane_interaction(p);
  EXPECT_TRUE(test::matrices_near(L.block<3, 3>(0, 0), Matrix3::Zero(), 0.0));
  EXPECT_TRUE(test::matrices_near(L.block<3, 3>(0, 3), skew(p.n), 0.0));
  EXPECT_TRUE(test::matrices_near(L.block<1, 3>(3, 0), -p.n.transpose(), 0.0));
  EXPECT_TRUE(test::matrices_near(L.block<1, 3>(3, 3), Eigen::RowVector3d::Zero(), 0.0));
  // (n, d) and (-n, -d) are the same plane; the feature is the one given.
  const Feature<4> f = plane_feature(Plane{-p.n, -p.d});
  EXPECT_TRUE(test::matrices_near(f.s.head<3>(), -p.n, 0.0));
  EXPECT_EQ(f.s(3), -p.d);
}

// The Plane overload of InverseDepthPlane::from_plane is the (n, d) one.
TEST(PlaneFeature, InverseDepthOfThePlaneUsesTheSameConvention) {
  const Plane p{Vector3(0.2, -0.1, 0.9).normalized(), 1.5};
  const InverseDepthPlane a = InverseDepthPlane::from_plane(p);
  const InverseDepthPlane b = InverseDepthPlane::from_plane(p.n, p.d);
  EXPECT_EQ(a.A, b.A);
  EXPECT_EQ(a.B, b.B);
  EXPECT_EQ(a.C, b.C);
  // A point of the plane seen at (x, y) = (X/Z, Y/Z) has 1/Z = A x + B y + C.
  const Vector3 X = p.d * p.n + 0.3 * p.n.unitOrthogonal();
  EXPECT_NEAR(a.inverse_depth(X.x() / X.z(), X.y() / X.z()), 1.0 / X.z(), 1e-14);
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
  expect_throw_naming([] { plane_feature(Plane{Vector3(0.0, 0.0, 2.0), 1.0}); }, "plane_feature");
  expect_throw_naming([] { plane_feature(Plane{Vector3::Zero(), 1.0}); }, "plane_feature");
  expect_throw_naming([&] { plane_feature(Plane{Vector3(nan, 0.0, 1.0), 1.0}); }, "plane_feature");
  expect_throw_naming([&] { plane_feature(Plane{Vector3::UnitZ(), nan}); }, "plane_feature");
  expect_throw_naming([] { plane_feature(Plane{Vector3::UnitZ(), std::numeric_limits<double>::infinity()}); },
                      "plane_feature");
  expect_throw_naming([] { plane_interaction(Plane{Vector3(1.0, 1.0, 0.0), 1.0}); }, "plane_interaction");
  EXPECT_THROW(plane_feature(Plane{Vector3(0.0, 0.0, 0.9), 1.0}), std::invalid_argument);
}

}  // namespace
}  // namespace servosim
