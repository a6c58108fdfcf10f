#include "servosim/vs/point_feature.hpp"

#include <gtest/gtest.h>

#include <string>

#include "finite_difference.hpp"
#include "servosim/math/linalg.hpp"

namespace servosim {
namespace {

// Exact geometry, written here independently of the code under test.
Eigen::Vector2d project(const Vector3& cX) { return {cX.x() / cX.z(), cX.y() / cX.z()}; }

Vector3 random_object_point(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-0.3, 0.3), w(-0.2, 0.2);
  return {u(rng), u(rng), w(rng)};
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

const Intrinsics kK{800.0, 780.0, 320.0, 240.0};

// [6.16] against central differences of the exact projection, 25 random poses.
// Tolerance 1e-6 absolute, h = 1e-6 (entries of L are O(1)).
TEST(PointFeature, InteractionMatchesFiniteDifferences) {
  auto rng = test::seeded_rng(101);
  for (int i = 0; i < 25; ++i) {
    const Pose cMo = test::random_viewing_pose(rng);
    const Vector3 oX = random_object_point(rng);
    const Vector3 cX = cMo * oX;
    ASSERT_GT(cX.z(), 0.1);
    const auto s_of_pose = [&](const Pose& M) -> VectorX { return project(M * oX); };
    const MatrixX L_num = test::numerical_interaction(s_of_pose, cMo, 1e-6);

    const Eigen::Vector2d x = project(cX);
    EXPECT_TRUE(test::matrices_near(point_interaction(x.x(), x.y(), cX.z()), L_num, 1e-6)) << "pose " << i;

    const Feature<2> f = point_feature(cX);
    EXPECT_LT((f.s - x).norm(), 1e-14);
    EXPECT_TRUE(test::matrices_near(f.L, L_num, 1e-6)) << "pose " << i;
  }
}

// [6.17]/[6.18] written out here, and the round trip.
TEST(PointFeature, PixelNormalizedConversions) {
  auto rng = test::seeded_rng(102);
  std::uniform_real_distribution<double> px(0.0, 640.0), py(0.0, 480.0);
  for (int i = 0; i < 20; ++i) {
    const double xp = px(rng), yp = py(rng);
    const Eigen::Vector2d x = pixel_to_normalized(xp, yp, kK);
    EXPECT_NEAR(x.x(), (xp - 320.0) / 800.0, 1e-15);
    EXPECT_NEAR(x.y(), (yp - 240.0) / 780.0, 1e-15);
    const Eigen::Vector2d p = normalized_to_pixel(x.x(), x.y(), kK);
    EXPECT_NEAR(p.x(), xp, 1e-12);
    EXPECT_NEAR(p.y(), yp, 1e-12);
  }
}

// [6.19]: L_xp == diag(fx, fy) L_x at the normalized point converted from the
// pixel one (1e-12 relative), and L_xp against central differences of the
// exact pixel projection, 25 random poses. Tolerance 1e-6 * max(fx, fy)
// (entries are O(fx)), h = 1e-6.
TEST(PointFeature, PixelInteraction) {
  auto rng = test::seeded_rng(103);
  const double tol = 1e-6 * std::max(kK.fx, kK.fy);
  for (int i = 0; i < 25; ++i) {
    const Pose cMo = test::random_viewing_pose(rng);
    const Vector3 oX = random_object_point(rng);
    const Vector3 cX = cMo * oX;
    const auto s_of_pose = [&](const Pose& M) -> VectorX {
      const Vector3 X = M * oX;
      return Eigen::Vector2d(kK.cx + kK.fx * X.x() / X.z(), kK.cy + kK.fy * X.y() / X.z());
    };
    const VectorX p = s_of_pose(cMo);
    const InteractionMatrix<2> L_px = point_interaction_px(p(0), p(1), cX.z(), kK);

    const Eigen::Vector2d x = pixel_to_normalized(p(0), p(1), kK);
    const InteractionMatrix<2> L_x = point_interaction(x.x(), x.y(), cX.z());
    const InteractionMatrix<2> expected = Eigen::Vector2d(kK.fx, kK.fy).asDiagonal() * L_x;
    EXPECT_TRUE(test::matrices_near(L_px, expected, 1e-12 * kK.fx)) << "pose " << i;

    EXPECT_TRUE(test::matrices_near(L_px, test::numerical_interaction(s_of_pose, cMo, 1e-6), tol)) << "pose " << i;

    const Feature<2> f = point_feature_px(cX, kK);
    EXPECT_LT((f.s - p).norm(), 1e-10);
    EXPECT_TRUE(test::matrices_near(f.L, L_px, 1e-12 * kK.fx));
  }
}

// [6.20]: d(xp, yp)/df by central differences of xp = cx + (f/lx) X/Z,
// yp = cy + (f/ly) Y/Z in f (pixel sizes fixed). xp is linear in f, so only
// rounding remains: tolerance 1e-6 relative to the column, h_f = 1e-6 f.
TEST(PointFeature, ZoomColumnMatchesFiniteDifferences) {
  auto rng = test::seeded_rng(104);
  const double f = 0.008, lx = 1.0e-5, ly = 1.02e-5;
  const Intrinsics K{f / lx, f / ly, 321.0, 243.0};
  for (int i = 0; i < 25; ++i) {
    const Pose cMo = test::random_viewing_pose(rng);
    const Vector3 cX = cMo * random_object_point(rng);
    const auto pixel_at = [&](double focal) {
      return Eigen::Vector2d(K.cx + focal / lx * cX.x() / cX.z(), K.cy + focal / ly * cX.y() / cX.z());
    };
    const Eigen::Vector2d p = pixel_at(f);
    const double h = 1e-6 * f;
    const Eigen::Vector2d numeric = (pixel_at(f + h) - pixel_at(f - h)) / (2.0 * h);
    const Eigen::Vector2d column = point_zoom_column_px(p.x(), p.y(), f, K);
    EXPECT_LT((column - numeric).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + numeric.cwiseAbs().maxCoeff()))
        << "pose " << i << ": " << column.transpose() << " vs " << numeric.transpose();
  }
}

TEST(PointFeature, StackingHelper) {
  auto rng = test::seeded_rng(105);
  const Pose cMo = test::random_viewing_pose(rng);
  Eigen::Matrix<double, 8, 1> s;
  Eigen::Vector4d Z;
  for (int i = 0; i < 4; ++i) {
    const Vector3 cX = cMo * random_object_point(rng);
    s.segment<2>(2 * i) = project(cX);
    Z(i) = cX.z();
  }
  const InteractionMatrix<8> L = points_interaction<4>(s, Z);
  for (int i = 0; i < 4; ++i)
    EXPECT_TRUE(test::matrices_near(L.middleRows<2>(2 * i), point_interaction(s(2 * i), s(2 * i + 1), Z(i)), 0.0));
  // Deduced from the depth vector.
  EXPECT_TRUE(test::matrices_near(points_interaction(s, Z), L, 0.0));
}

// Stacked 6x6 matrix of three camera-frame points.
Matrix6 three_points_interaction(const Vector3& X1, const Vector3& X2, const Vector3& X3) {
  Eigen::Matrix<double, 6, 1> s;
  s << project(X1), project(X2), project(X3);
  return points_interaction(s, Eigen::Vector3d(X1.z(), X2.z(), X3.z()));
}

// Section 6.3.2.1.1: three points give a full-rank 6x6 L in a generic pose.
TEST(PointFeature, ThreePointsGenericPoseHasFullRank) {
  auto rng = test::seeded_rng(106);
  for (int i = 0; i < 20; ++i) {
    const Pose cMo = test::random_viewing_pose(rng);
    const Matrix6 L = three_points_interaction(cMo * random_object_point(rng), cMo * random_object_point(rng),
                                               cMo * random_object_point(rng));
    EXPECT_EQ(rank(L), 6) << "pose " << i;
  }
}

// Three collinear 3-D points are aligned in the image: L loses rank, and its
// kernel is the rotation of the camera about the 3-D line, the twist
// (P x u, u) for the line {P + t u} in the camera frame (every point of the
// line is fixed in the camera frame under it: X_dot = -(P x u) - u x X = 0).
TEST(PointFeature, ThreeAlignedPointsLoseRank) {
  auto rng = test::seeded_rng(107);
  std::uniform_real_distribution<double> t(-0.3, 0.3);
  for (int i = 0; i < 20; ++i) {
    const Pose cMo = test::random_viewing_pose(rng);
    const Vector3 oP = random_object_point(rng);
    const Vector3 oU = (random_object_point(rng) - oP).normalized();
    const Vector3 cP = cMo * oP, cU = cMo.linear() * oU;
    const Matrix6 L = three_points_interaction(cP + t(rng) * cU, cP + t(rng) * cU, cP + t(rng) * cU);
    EXPECT_EQ(rank(L), 5) << "pose " << i;
    Vector6 rotation_about_line;
    rotation_about_line << cP.cross(cU), cU;
    EXPECT_LT((L * rotation_about_line).norm(), 1e-12);
    EXPECT_TRUE(same_subspace(kernel_basis(L), rotation_about_line.normalized(), 1e-6)) << "pose " << i;
  }
}

// A rotation whose third column (the optical axis, in o) points from the
// optical centre oC towards the target oT.
Matrix3 look_at(const Vector3& oC, const Vector3& oT, const Vector3& up) {
  const Vector3 z = (oT - oC).normalized();
  const Vector3 x = up.cross(z).normalized();
  Matrix3 oRc;
  oRc << x, z.cross(x), z;
  return oRc;
}

// Section 6.3.2.1.1, Figure 6.9: L of three points is singular when the
// optical centre lies on the cylinder through the circumcircle of the three
// points, with its axis orthogonal to their plane. Built exactly: points on
// the circle of radius R in the plane z = 0 of o, optical centre at
// (R cos phi, R sin phi, H), any orientation that sees the points (the rank
// depends on the optical centre only). Off the cylinder (radius 0.6 R or
// 1.5 R, same direction and height) the rank is 6 again.
TEST(PointFeature, ThreePointsSingularityCylinder) {
  auto rng = test::seeded_rng(108);
  std::uniform_real_distribution<double> angle(-3.14159, 3.14159), radius(0.1, 0.3), height(0.4, 1.0);
  int used = 0;
  for (int i = 0; i < 25; ++i) {
    const double R = radius(rng), H = height(rng), phi = angle(rng);
    Vector3 oX[3];
    for (auto& X : oX) {
      const double a = angle(rng);
      X = Vector3(R * std::cos(a), R * std::sin(a), 0.0);
    }
    // Skip nearly aligned triples (their own singularity).
    if (((oX[1] - oX[0]).cross(oX[2] - oX[0])).norm() < 0.05 * R * R) continue;
    ++used;
    const Matrix3 tilt = test::random_small_rotation(rng, 0.2);
    const auto L_at = [&](double r) {
      const Vector3 oC(r * std::cos(phi), r * std::sin(phi), H);
      const Matrix3 oRc = look_at(oC, Vector3::Zero(), Vector3::UnitX()) * tilt;
      Vector3 cX[3];
      for (int k = 0; k < 3; ++k) {
        cX[k] = oRc.transpose() * (oX[k] - oC);
        EXPECT_GT(cX[k].z(), 0.1);
      }
      return three_points_interaction(cX[0], cX[1], cX[2]);
    };
    EXPECT_EQ(rank(L_at(R)), 5) << "configuration " << i;
    EXPECT_EQ(rank(L_at(0.6 * R)), 6) << "configuration " << i;
    EXPECT_EQ(rank(L_at(1.5 * R)), 6) << "configuration " << i;
  }
  EXPECT_GE(used, 20);
}

TEST(PointFeature, BadInputThrows) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_THROW(point_interaction(0.1, 0.2, 0.0), std::invalid_argument);
  EXPECT_THROW(point_interaction(0.1, 0.2, -1.0), std::invalid_argument);
  EXPECT_THROW(point_interaction(0.1, 0.2, nan), std::invalid_argument);
  EXPECT_THROW(point_interaction(0.1, 0.2, inf), std::invalid_argument);
  EXPECT_THROW(point_interaction(nan, 0.2, 1.0), std::invalid_argument);
  EXPECT_THROW(point_interaction(0.1, inf, 1.0), std::invalid_argument);
  EXPECT_NE(invalid_argument_message([] { point_interaction(0.1, 0.2, -0.5); }).find("point_interaction"),
            std::string::npos);
  EXPECT_NE(invalid_argument_message([] { point_interaction(0.1, 0.2, -0.5); }).find("-0.5"), std::string::npos);

  // Behind the camera, on the focal plane, non-finite.
  EXPECT_THROW(point_feature(Vector3(0.1, 0.2, -1.0)), std::invalid_argument);
  EXPECT_THROW(point_feature(Vector3(0.1, 0.2, 0.0)), std::invalid_argument);
  EXPECT_THROW(point_feature(Vector3(nan, 0.2, 1.0)), std::invalid_argument);
  EXPECT_NE(invalid_argument_message([] { point_feature(Vector3(0.1, 0.2, -1.0)); }).find("point_feature"),
            std::string::npos);
  EXPECT_THROW(point_feature_px(Vector3(0.1, 0.2, -1.0), kK), std::invalid_argument);

  const Intrinsics bad{0.0, 780.0, 320.0, 240.0};
  EXPECT_THROW(point_interaction_px(10.0, 20.0, 1.0, bad), std::invalid_argument);
  EXPECT_THROW(point_interaction_px(10.0, 20.0, -1.0, kK), std::invalid_argument);
  EXPECT_THROW(pixel_to_normalized(10.0, 20.0, bad), std::invalid_argument);
  EXPECT_THROW(normalized_to_pixel(nan, 0.0, kK), std::invalid_argument);
  EXPECT_NE(invalid_argument_message([&] { point_interaction_px(10.0, 20.0, 1.0, bad); }).find("point_interaction_px"),
            std::string::npos);
  EXPECT_THROW(point_zoom_column_px(10.0, 20.0, 0.0, kK), std::invalid_argument);
  EXPECT_THROW(point_zoom_column_px(10.0, 20.0, -0.008, kK), std::invalid_argument);
  EXPECT_NE(invalid_argument_message([] { point_zoom_column_px(10.0, 20.0, 0.0, kK); }).find("point_zoom_column_px"),
            std::string::npos);
}

}  // namespace
}  // namespace servosim
