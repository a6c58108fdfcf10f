#include "servosim/vs/line_feature.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "finite_difference.hpp"

namespace servosim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// ---- Exact geometry, written here independently of the code under test. ----

Eigen::Vector2d project(const Vector3& cX) { return {cX.x() / cX.z(), cX.y() / cX.z()}; }

// (rho, theta) of the image line through the projections of two camera-frame
// points: the unit normal of m2 - m1, rho = normal . m1 [6.27]. Orientation
// arbitrary but continuous in the points.
Eigen::Vector2d image_line_through(const Vector3& X1, const Vector3& X2) {
  const Eigen::Vector2d m1 = project(X1), m2 = project(X2);
  const Eigen::Vector2d d = (m2 - m1).normalized();
  const Eigen::Vector2d normal(-d.y(), d.x());
  return {normal.dot(m1), std::atan2(normal.y(), normal.x())};
}

// The representative (+-rho, theta + k pi) of the same line with theta within
// pi/2 of theta_ref: makes the finite differences immune to the 2 pi wrap of
// theta and to the (rho, theta) ~ (-rho, theta + pi) ambiguity.
Eigen::Vector2d unwrap_near(Eigen::Vector2d s, double theta_ref) {
  while (s(1) - theta_ref > kPi / 2) s = Eigen::Vector2d(-s(0), s(1) - kPi);
  while (s(1) - theta_ref <= -kPi / 2) s = Eigen::Vector2d(-s(0), s(1) + kPi);
  return s;
}

// The message of the std::invalid_argument thrown by f, or "" if none.
template <typename F>
std::string invalid_argument_message(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// A random 3-D line of the object frame {oP + t oU} with a random plane
// n . X = d through it (n orthogonal to oU), viewed from a random pose such
// that the line stays well away from the optical centre and the plane too.
struct LineCase {
  Pose cMo;
  Vector3 oP, oU;
  Vector3 on;  // normal of a plane through the line, object frame
};

bool acceptable(const LineCase& c) {
  const Vector3 cP = c.cMo * c.oP, cU = c.cMo.linear() * c.oU;
  const Vector3 cQ = c.cMo * (c.oP + 0.1 * c.oU);
  const Vector3 cn = c.cMo.linear() * c.on;
  const double distance_to_line = cP.cross(cU).norm();
  const double plane_distance = std::abs(cn.dot(cP));
  return cP.z() > 0.3 && cQ.z() > 0.3 && distance_to_line > 0.3 && plane_distance > 0.1 &&
         std::abs(image_line_through(cP, cQ)(0)) < 2.0;
}

LineCase random_line_case(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  std::normal_distribution<double> g(0.0, 1.0);
  for (;;) {
    LineCase c;
    c.cMo = test::random_viewing_pose(rng);
    c.oP = Vector3(u(rng), u(rng), u(rng));
    c.oU = Vector3(g(rng), g(rng), g(rng)).normalized();
    c.on = Vector3(g(rng), g(rng), g(rng)).cross(c.oU).normalized();
    if (acceptable(c)) return c;
  }
}

// s = (rho, theta) of the projected line at pose M, aligned with theta_ref.
Eigen::Vector2d s_exact(const LineCase& c, const Pose& M, double theta_ref) {
  return unwrap_near(image_line_through(M * c.oP, M * (c.oP + 0.1 * c.oU)), theta_ref);
}

// (A, B, C) = n / d of the plane n . X = d, camera frame [6.25].
InverseDepthPlane exact_plane(const LineCase& c) {
  const Vector3 cn = c.cMo.linear() * c.on;
  const double d = cn.dot(c.cMo * c.oP);
  return {cn.x() / d, cn.y() / d, cn.z() / d};
}

// ---- Tests ----

// [6.31] with an arbitrary plane through the line, against central
// differences of the exact image line, 25 random poses. h = 1e-6, tolerance
// 1e-6 absolute (entries of L are O(1)).
TEST(LineFeature, InteractionMatchesFiniteDifferences) {
  auto rng = test::seeded_rng(201);
  for (int i = 0; i < 25; ++i) {
    const LineCase c = random_line_case(rng);
    const Eigen::Vector2d s0 = image_line_through(c.cMo * c.oP, c.cMo * (c.oP + 0.1 * c.oU));
    const auto s_of_pose = [&](const Pose& M) -> VectorX { return s_exact(c, M, s0(1)); };
    const MatrixX L_num = test::numerical_interaction(s_of_pose, c.cMo, 1e-6);
    const Feature<2> f = line_feature(s0(0), s0(1), exact_plane(c));
    EXPECT_EQ(f.s, s0);
    EXPECT_TRUE(test::matrices_near(f.L, L_num, 1e-6)) << "pose " << i;
  }
}

// The geometric constructor: (rho, theta) equal the exact image line (after
// alignment), theta in (-pi, pi], its plane contains the line (1/Z = Ax+By+C
// at three points of it, 1e-12 relative) and L matches finite differences of
// the exact image line aligned with its theta (1e-6, h = 1e-6).
TEST(LineFeature, FromCameraFrameLine) {
  auto rng = test::seeded_rng(202);
  std::uniform_real_distribution<double> t(-0.5, 0.5);
  for (int i = 0; i < 25; ++i) {
    const LineCase c = random_line_case(rng);
    const Vector3 cP = c.cMo * c.oP, cU = c.cMo.linear() * c.oU;
    const ProjectedLine p = project_line(cP, 3.0 * cU);
    EXPECT_GT(p.theta, -kPi);
    EXPECT_LE(p.theta, kPi);
    const Eigen::Vector2d s = s_exact(c, c.cMo, p.theta);
    EXPECT_NEAR(p.rho, s(0), 1e-12);
    EXPECT_NEAR(p.theta, s(1), 1e-12);
    for (int k = 0; k < 3; ++k) {
      Vector3 X = cP + t(rng) * cU;
      if (X.z() <= 0.1) X = cP;
      const Eigen::Vector2d x = project(X);
      EXPECT_NEAR(p.plane.A * x.x() + p.plane.B * x.y() + p.plane.C, 1.0 / X.z(), 1e-12 / X.z());
    }
    const Feature<2> f = line_feature(cP, cU);
    EXPECT_NEAR(f.s(0), p.rho, 1e-14);  // the length of the direction does not matter
    EXPECT_NEAR(f.s(1), p.theta, 1e-14);
    const auto s_of_pose = [&](const Pose& M) -> VectorX { return s_exact(c, M, p.theta); };
    EXPECT_TRUE(test::matrices_near(f.L, test::numerical_interaction(s_of_pose, c.cMo, 1e-6), 1e-6)) << "pose " << i;
    // The same L as with the other plane through the line (l_rho, l_theta are
    // invariant), for the same representative.
    EXPECT_TRUE(test::matrices_near(f.L, line_feature(p.rho, p.theta, exact_plane(c)).L, 1e-9)) << "pose " << i;
  }
}

// Flipping the direction of the 3-D line gives the other representative.
TEST(LineFeature, DirectionGivesOrientation) {
  const ProjectedLine a = project_line(Vector3(0.1, -0.2, 1.0), Vector3(0.3, 1.0, 0.2));
  const ProjectedLine b = project_line(Vector3(0.1, -0.2, 1.0), Vector3(-0.3, -1.0, -0.2));
  EXPECT_NEAR(b.rho, -a.rho, 1e-15);
  EXPECT_NEAR(std::remainder(b.theta - a.theta - kPi, 2 * kPi), 0.0, 1e-15);
  EXPECT_NEAR(a.plane.A, b.plane.A, 1e-15);
  EXPECT_NEAR(a.plane.B, b.plane.B, 1e-15);
  EXPECT_NEAR(a.plane.C, b.plane.C, 1e-15);
}

// L is consistent with the ambiguity: theta + 2 pi changes nothing, and
// (-rho, theta + pi) flips the sign of the rho row only.
TEST(LineFeature, ConsistentWithRepresentativeAmbiguity) {
  auto rng = test::seeded_rng(203);
  for (int i = 0; i < 20; ++i) {
    const LineCase c = random_line_case(rng);
    const Eigen::Vector2d s0 = image_line_through(c.cMo * c.oP, c.cMo * (c.oP + 0.1 * c.oU));
    const InverseDepthPlane plane = exact_plane(c);
    const InteractionMatrix<2> L = line_feature(s0(0), s0(1), plane).L;
    EXPECT_TRUE(test::matrices_near(line_feature(s0(0), s0(1) + 2 * kPi, plane).L, L, 1e-12));
    const InteractionMatrix<2> expected = Eigen::Vector2d(-1.0, 1.0).asDiagonal() * L;
    EXPECT_TRUE(test::matrices_near(line_feature(-s0(0), s0(1) + kPi, plane).L, expected, 1e-12));
  }
}

// A line whose theta sits exactly at pi: the rotation about the optical axis
// moves theta across the +-pi wrap; with theta unwrapped near its current
// value the finite differences still match.
TEST(LineFeature, ThetaAtTheWrap) {
  LineCase c;
  c.cMo = Pose::Identity();
  c.oP = Vector3(0.2, 0.0, 1.0);
  c.oU = Vector3(0.0, 1.0, 0.0);  // n = P x u = (-1, 0, 0.2): theta = pi, rho = -0.2
  c.on = Vector3(1.0, 0.0, 0.3).normalized();
  const Feature<2> f = line_feature(c.oP, c.oU);
  EXPECT_NEAR(std::abs(f.s(1)), kPi, 1e-15);
  EXPECT_GT(f.s(1), -kPi);
  EXPECT_NEAR(f.s(0) * std::cos(f.s(1)), 0.2, 1e-15);  // the image line x = 0.2
  const auto s_of_pose = [&](const Pose& M) -> VectorX { return s_exact(c, M, f.s(1)); };
  EXPECT_TRUE(test::matrices_near(f.L, test::numerical_interaction(s_of_pose, c.cMo, 1e-6), 1e-6));
}

TEST(LineFeature, AlignPicksTheNearRepresentative) {
  auto rng = test::seeded_rng(204);
  std::uniform_real_distribution<double> r(-2.0, 2.0), th(-10.0, 10.0);
  for (int i = 0; i < 50; ++i) {
    const double rho = r(rng), theta = th(rng), ref = th(rng);
    const Eigen::Vector2d a = line_align(rho, theta, ref);
    EXPECT_GT(a(1) - ref, -kPi / 2 - 1e-12);
    EXPECT_LE(a(1) - ref, kPi / 2 + 1e-12);
    // Same image line: same points (x, y) = rho n + t n_perp.
    const Eigen::Vector2d n0(std::cos(theta), std::sin(theta)), n1(std::cos(a(1)), std::sin(a(1)));
    EXPECT_LT((rho * n0 - a(0) * n1).norm(), 1e-12);
    EXPECT_NEAR(std::abs(n0.dot(n1)), 1.0, 1e-12);
    const Eigen::Vector2d b = unwrap_near(Eigen::Vector2d(rho, theta), ref);
    EXPECT_NEAR(a(0), b(0), 1e-12);
    EXPECT_NEAR(a(1), b(1), 1e-9);
  }
}

TEST(LineFeature, BadInputThrows) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Through the optical centre: its image is a point.
  EXPECT_THROW(project_line(Vector3(0.05, 0.1, 0.5), Vector3(0.1, 0.2, 1.0)), std::invalid_argument);
  EXPECT_THROW(line_feature(Vector3(0.1, 0.2, 1.0), Vector3(0.1, 0.2, 1.0)), std::invalid_argument);
  EXPECT_THROW(project_line(Vector3::Zero(), Vector3::UnitX()), std::invalid_argument);
  EXPECT_NE(invalid_argument_message([] { line_feature(Vector3(0.1, 0.2, 1.0), Vector3(0.2, 0.4, 2.0)); })
                .find("optical centre"),
            std::string::npos);
  // In the focal plane, entirely behind the camera, zero direction, NaN.
  EXPECT_THROW(project_line(Vector3(1.0, 0.0, 0.0), Vector3::UnitY()), std::invalid_argument);
  EXPECT_THROW(project_line(Vector3(1.0, 0.0, -1.0), Vector3::UnitY()), std::invalid_argument);
  EXPECT_THROW(project_line(Vector3(1.0, 0.0, 1.0), Vector3::Zero()), std::invalid_argument);
  EXPECT_THROW(project_line(Vector3(nan, 0.0, 1.0), Vector3::UnitY()), std::invalid_argument);
  EXPECT_NE(invalid_argument_message([] { project_line(Vector3(1.0, 0.0, -1.0), Vector3::UnitY()); })
                .find("project_line"),
            std::string::npos);
  // Non-finite (rho, theta) or plane.
  EXPECT_THROW(line_feature(nan, 0.1, InverseDepthPlane{0.0, 0.0, 1.0}), std::invalid_argument);
  EXPECT_THROW(line_feature(0.1, std::numeric_limits<double>::infinity(), InverseDepthPlane{0.0, 0.0, 1.0}),
               std::invalid_argument);
  EXPECT_THROW(line_feature(0.1, 0.2, InverseDepthPlane{0.0, nan, 1.0}), std::invalid_argument);
  EXPECT_NE(invalid_argument_message([&] { line_feature(nan, 0.1, InverseDepthPlane{0.0, 0.0, 1.0}); })
                .find("line_feature"),
            std::string::npos);
  EXPECT_THROW(line_align(0.1, nan, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace servosim
