#include "servosim/vs/sphere_feature.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "finite_difference.hpp"
#include "servosim/math/linalg.hpp"
#include "servosim/math/se3.hpp"
#include "servosim/math/twist_transform.hpp"

namespace servosim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Exact geometry, independent of the code under test: the image of the
// sphere is the region where the viewing ray p = (x, y, 1) meets it,
// (p . X0)^2 - K |p|^2 >= 0, K = |X0|^2 - R^2, i.e. p^T M p >= 0 with the
// conic M = X0 X0^T - K I. Generic conic -> ellipse: with M2 the 2x2 block and
// m the linear part, the centre is c = -M2^-1 m, f0 = p(c)^T M p(c), and the
// region is (x - c)^T S (x - c) <= 1, S = -M2 / f0. Then area = pi / sqrt(det S)
// and the normalized centred moments are (n20 n11; n11 n02) = S^-1 / 4.
struct Ellipse {
  double a, xg, yg, n20, n11, n02;
  Eigen::Matrix2d S;
};

Ellipse ellipse_of_conic(const Vector3& X0, double R) {
  const double K = X0.squaredNorm() - R * R;
  const Matrix3 M = X0 * X0.transpose() - K * Matrix3::Identity();
  const Eigen::Matrix2d M2 = M.topLeftCorner<2, 2>();
  const Eigen::Vector2d m = M.topRightCorner<2, 1>();
  const Eigen::Vector2d c = -M2.inverse() * m;
  const double f0 = m.dot(c) + M(2, 2);
  const Eigen::Matrix2d S = -M2 / f0;
  const Eigen::Matrix2d N = S.inverse() / 4.0;
  return {kPi / std::sqrt(S.determinant()), c.x(), c.y(), N(0, 0), N(0, 1), N(1, 1), S};
}

// Relative-or-absolute closeness for O(1) or small values.
::testing::AssertionResult close(double got, double want, double rel) {
  if (std::abs(got - want) <= rel * std::max(1e-3, std::abs(want))) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "got " << got << ", want " << want << ", rel tol " << rel;
}

// A sphere centre oX0 in the object frame, radius R, viewed from cMo, with
// the sphere in front of the camera by a margin and images up to ~0.5 off-axis.
struct SphereCase {
  Pose cMo;
  Vector3 oX0;
  double R;
};

SphereCase random_sphere(std::mt19937& rng) {
  std::uniform_real_distribution<double> r(0.05, 0.4), o(-0.3, 0.3);
  for (;;) {
    SphereCase c{test::random_viewing_pose(rng, 0.8, 2.0, 0.5, 0.3), Vector3(o(rng), o(rng), o(rng)), r(rng)};
    if ((c.cMo * c.oX0).z() > c.R + 0.3) return c;
  }
}

VectorX sphere_s(const Pose& cMo, const SphereCase& c) {
  const Ellipse e = ellipse_of_conic(cMo * c.oX0, c.R);
  return Eigen::Vector3d(e.a, e.xg, e.yg);
}

// Closed-form ellipse of sphere_image == generic conic (1e-12 relative).
TEST(SphereFeature, ClosedFormEllipseMatchesTheConic) {
  auto rng = test::seeded_rng(800);
  for (int i = 0; i < 25; ++i) {
    const SphereCase c = random_sphere(rng);
    const Vector3 X0 = c.cMo * c.oX0;
    const SphereImage im = sphere_image(X0, c.R);
    const Ellipse e = ellipse_of_conic(X0, c.R);
    EXPECT_TRUE(close(im.a, e.a, 1e-12));
    EXPECT_TRUE(close(im.xg, e.xg, 1e-12));
    EXPECT_TRUE(close(im.yg, e.yg, 1e-12));
    EXPECT_TRUE(close(im.n20, e.n20, 1e-12));
    EXPECT_TRUE(close(im.n11, e.n11, 1e-12));
    EXPECT_TRUE(close(im.n02, e.n02, 1e-12));
  }
}

// The conic model itself, checked once against a rasterisation of the ray /
// sphere intersection test: midpoint rule on a 2000 x 2000 grid over the
// ellipse's bounding box (+25%). Tolerance: 2e-4 relative on the area,
// 1e-4 * extent on the centroid, 2e-3 relative on the n_ij (pixel-edge error).
TEST(SphereFeature, ConicMatchesRasterisedImage) {
  const Vector3 centres[] = {{0.0, 0.0, 1.0}, {0.3, -0.2, 1.2}, {-0.5, 0.4, 0.9}};
  const double radii[] = {0.3, 0.25, 0.4};
  for (int k = 0; k < 3; ++k) {
    const Vector3 X0 = centres[k];
    const double R = radii[k];
    const Ellipse e = ellipse_of_conic(X0, R);
    const Eigen::Matrix2d Sinv = e.S.inverse();
    const double hx = 1.25 * std::sqrt(Sinv(0, 0)), hy = 1.25 * std::sqrt(Sinv(1, 1));
    const int n = 2000;
    const double dx = 2.0 * hx / n, dy = 2.0 * hy / n;
    const double K = X0.squaredNorm() - R * R;
    double m00 = 0, m10 = 0, m01 = 0, m20 = 0, m11 = 0, m02 = 0;
    for (int i = 0; i < n; ++i) {
      const double x = e.xg - hx + (i + 0.5) * dx;
      for (int j = 0; j < n; ++j) {
        const double y = e.yg - hy + (j + 0.5) * dy;
        // Ray t (x, y, 1) meets the sphere: t^2 |p|^2 - 2 t p.X0 + K = 0 has a real root t > 0.
        const Vector3 p(x, y, 1.0);
        const double b = p.dot(X0);
        if (b > 0.0 && b * b - p.squaredNorm() * K >= 0.0) {
          m00 += 1;
          m10 += x;
          m01 += y;
          m20 += x * x;
          m11 += x * y;
          m02 += y * y;
        }
      }
    }
    const double a = m00 * dx * dy, xg = m10 / m00, yg = m01 / m00;
    EXPECT_TRUE(close(a, e.a, 2e-4)) << "sphere " << k;
    EXPECT_NEAR(xg, e.xg, 1e-4 * hx) << "sphere " << k;
    EXPECT_NEAR(yg, e.yg, 1e-4 * hy) << "sphere " << k;
    EXPECT_TRUE(close(m20 / m00 - xg * xg, e.n20, 2e-3)) << "sphere " << k;
    EXPECT_NEAR(m11 / m00 - xg * yg, e.n11, 2e-3 * std::max(e.n20, e.n02)) << "sphere " << k;
    EXPECT_TRUE(close(m02 / m00 - yg * yg, e.n02, 2e-3)) << "sphere " << k;
  }
}

// The limb plane: the point where a boundary ray touches the sphere has
// 1/Z = A x + B y + C with (A, B, C) = X0 / K.
TEST(SphereFeature, LimbPlaneHoldsOnTheContactCircle) {
  auto rng = test::seeded_rng(801);
  std::uniform_real_distribution<double> ang(0.0, 2.0 * kPi);
  for (int i = 0; i < 20; ++i) {
    const SphereCase c = random_sphere(rng);
    const Vector3 X0 = c.cMo * c.oX0;
    const SphereImage im = sphere_image(X0, c.R);
    const Ellipse e = ellipse_of_conic(X0, c.R);
    // A boundary point: c + w with w^T S w = 1.
    const double t = ang(rng);
    Eigen::Vector2d w(std::cos(t), std::sin(t));
    w /= std::sqrt(w.dot(e.S * w));
    const Vector3 p(e.xg + w.x(), e.yg + w.y(), 1.0);
    // Tangent ray: the double root t = p.X0 / |p|^2 of |t p - X0|^2 = R^2.
    const Vector3 T = p * (p.dot(X0) / p.squaredNorm());
    EXPECT_NEAR((T - X0).norm(), c.R, 1e-9);
    EXPECT_NEAR(1.0 / T.z(), im.limb.inverse_depth(p.x(), p.y()), 1e-9);
  }
}

// Tolerance: |s| < 1, |L| < ~10, h = 1e-6: central differences ~1e-9.
constexpr double kH = 1e-6;
constexpr double kTol = 1e-7;

TEST(SphereFeature, MatchesFiniteDifferencesAtAnyPosition) {
  auto rng = test::seeded_rng(802);
  for (int i = 0; i < 25; ++i) {
    const SphereCase c = random_sphere(rng);
    const Feature<3> f = sphere_feature(c.cMo * c.oX0, c.R);
    EXPECT_TRUE(test::matrices_near(f.s, sphere_s(c.cMo, c), 1e-12));
    const MatrixX L_num = test::numerical_interaction([&](const Pose& M) { return sphere_s(M, c); }, c.cMo, kH);
    EXPECT_TRUE(test::matrices_near(f.L, L_num, kTol)) << "case " << i;
  }
}

// [6.88], written from the text.
InteractionMatrix<3> printed_6_88(double Z0, double R) {
  const double iZg = Z0 / (Z0 * Z0 - R * R);
  const double r2 = R * R / (Z0 * Z0 - R * R);
  const double a = kPi * r2;
  InteractionMatrix<3> L;
  L << 0, 0, 2 * a * iZg, 0, 0, 0,
       -iZg, 0, 0, 0, -(1 + r2), 0,
       0, -iZg, 0, 1 + r2, 0, 0;
  return L;
}

TEST(SphereFeature, CentredSphereReducesTo6_88) {
  const double cases[][2] = {{1.0, 0.2}, {0.5, 0.4}, {2.0, 0.05}, {0.8, 0.79}};
  for (const auto& zr : cases) {
    const double Z0 = zr[0], R = zr[1];
    const Feature<3> f = sphere_feature(Vector3(0.0, 0.0, Z0), R);
    EXPECT_NEAR(f.s(0), kPi * R * R / (Z0 * Z0 - R * R), 1e-12);  // a = pi r^2
    EXPECT_EQ(f.s(1), 0.0);
    EXPECT_EQ(f.s(2), 0.0);
    const double scale = std::max(1.0, f.L.cwiseAbs().maxCoeff());
    EXPECT_TRUE(test::matrices_near(f.L, printed_6_88(Z0, R), 1e-12 * scale)) << "Z0 " << Z0 << " R " << R;
  }
}

// [6.89]: expressed at the sphere's centre, i.e. multiplied by
// cVs = twist_transform(cMs) = [I [X0]x; 0 I] with cMs = (I, X0) the frame at
// the centre parallel to the camera, the matrix loses its rotation columns:
// its kernel is the three rotations about the centre (pivot ball).
TEST(SphereFeature, CentredSphereAtItsCentreHasThePivotBallKernel) {
  const double Z0 = 1.1, R = 0.3;
  const Vector3 X0(0.0, 0.0, Z0);
  const Feature<3> f = sphere_feature(X0, R);
  Pose cMs = Pose::Identity();
  cMs.translation() = X0;
  Matrix6 T = Matrix6::Identity();
  T.block<3, 3>(0, 3) = skew(X0);
  EXPECT_TRUE(test::matrices_near(twist_transform(cMs), T, 0.0));
  const InteractionMatrix<3> L_s = change_frame(f.L, cMs);
  EXPECT_TRUE(test::matrices_near(L_s, f.L * T, 1e-15));
  InteractionMatrix<3> expected = printed_6_88(Z0, R);
  expected.rightCols<3>().setZero();  // the right-hand side of [6.89]
  EXPECT_TRUE(test::matrices_near(L_s, expected, 1e-12));
  EXPECT_EQ(rank(L_s), 3);
  MatrixX S_star = MatrixX::Zero(6, 3);
  S_star.bottomRows<3>() = Matrix3::Identity();
  EXPECT_TRUE(same_subspace(kernel_basis(L_s), S_star));
}

// Beyond the text: for ANY sphere position X0 is invariant under rotations
// of the camera about the centre, so the kernel at the centre is still the
// three rotations.
TEST(SphereFeature, AnySphereAtItsCentreHasThePivotBallKernel) {
  auto rng = test::seeded_rng(803);
  MatrixX S_star = MatrixX::Zero(6, 3);
  S_star.bottomRows<3>() = Matrix3::Identity();
  for (int i = 0; i < 20; ++i) {
    const SphereCase c = random_sphere(rng);
    const Vector3 X0 = c.cMo * c.oX0;
    Pose cMs = Pose::Identity();
    cMs.translation() = X0;
    const InteractionMatrix<3> L_s = change_frame(sphere_feature(X0, c.R).L, cMs);
    EXPECT_EQ(rank(L_s), 3);
    EXPECT_TRUE(same_subspace(kernel_basis(L_s), S_star, 1e-8)) << "case " << i;
  }
}

template <typename F>
void expect_throw_naming(F&& f, const std::string& detail) {
  try {
    f();
    ADD_FAILURE() << "expected std::invalid_argument (" << detail << ")";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("sphere_feature"), std::string::npos) << msg;
    EXPECT_NE(msg.find(detail), std::string::npos) << msg;
  }
}

TEST(SphereFeature, RejectsBadInput) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  expect_throw_naming([] { sphere_feature(Vector3(0, 0, 1), 0.0); }, "radius");
  expect_throw_naming([] { sphere_feature(Vector3(0, 0, 1), -0.1); }, "radius");
  expect_throw_naming([&] { sphere_feature(Vector3(0, 0, 1), nan); }, "radius");
  expect_throw_naming([&] { sphere_feature(Vector3(0, 0, 1), inf); }, "radius");
  expect_throw_naming([&] { sphere_feature(Vector3(nan, 0, 1), 0.1); }, "cX0");
  expect_throw_naming([] { sphere_feature(Vector3(0.1, 0, 0.2), 0.5); }, "outside");    // camera inside
  expect_throw_naming([] { sphere_feature(Vector3(0, 0.3, 0.4), 0.5); }, "outside");    // camera on it
  expect_throw_naming([] { sphere_feature(Vector3(2.0, 0, 0.3), 0.5); }, "in front");   // straddles Z = 0
  expect_throw_naming([] { sphere_feature(Vector3(0, 0, -2.0), 0.5); }, "in front");    // behind
  expect_throw_naming([] { sphere_image(Vector3(0, 0, 0.5), 0.5); }, "outside");
}

}  // namespace
}  // namespace servosim
