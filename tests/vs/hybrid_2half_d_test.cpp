// Tests of the 2-1/2-D tasks [6.73]-[6.76].
//
// The task vectors are recomputed from exact geometry: a 3-D point oP of the
// object is projected in the current camera (cP = cMo oP, x = X/Z, y = Y/Z)
// and in the desired camera (c*P = c*Mo oP); thetaU comes from
// theta_u_from_rotation(c*Rc) with c*Mc = c*Mo inverse(cMo), and c*_t_c from
// the same pose. Interaction matrices are checked with
// test::numerical_interaction (camera moves, cMo <- exp(-h xi_k) cMo).
//
// Tolerances: finite differences 1e-6 absolute with h = 1e-6 (|e|, |L| are
// O(1): depths in [0.5, 2], |x| < 0.5); closed-form inverses against the
// numeric inverse 1e-9 relative to max(1, |L^-1|); products L C = I to 1e-9.
#include "servosim/vs/hybrid_2half_d.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "finite_difference.hpp"
#include "servosim/math/se3.hpp"
#include "servosim/math/theta_u.hpp"
#include "servosim/vs/pose_features.hpp"

namespace servosim {
namespace {

constexpr double kH = 1e-6;
constexpr double kFdTol = 1e-6;
constexpr int kPoses = 25;

using Vector2 = Eigen::Vector2d;

// A scene: the desired and current camera poses, and one object point.
struct Scene {
  Pose cMo;
  Pose cdMo;
  Vector3 oP;
};

// Rotation about the optical axis: keeps the viewed point in front of the camera.
Pose roll(double angle) {
  Pose M = Pose::Identity();
  M.linear() = Eigen::AngleAxisd(angle, Vector3::UnitZ()).toRotationMatrix();
  return M;
}

// Both cameras look at the object (tilts <= 0.5 rad), the current one rolled
// by up to 2 rad, so theta of c*Rc stays below 3 < pi; the point is within
// 0.1 of the object origin, so it is in front of both cameras.
std::vector<Scene> scenes(unsigned stream) {
  auto rng = test::seeded_rng(stream);
  std::uniform_real_distribution<double> p(-0.1, 0.1), a(-2.0, 2.0);
  std::vector<Scene> out;
  for (int i = 0; i < kPoses; ++i) {
    Scene s;
    s.cdMo = test::random_viewing_pose(rng);
    s.cMo = roll(a(rng)) * test::random_viewing_pose(rng);
    s.oP = Vector3(p(rng), p(rng), p(rng));
    out.push_back(s);
  }
  // Current camera at (or within a tiny rotation of) the desired one: theta -> 0.
  for (double theta : {0.0, 1e-9, 1e-5, 5e-3}) {
    Scene s;
    s.cdMo = test::random_viewing_pose(rng);
    Pose cdMc = Pose::Identity();
    cdMc.linear() = Eigen::AngleAxisd(theta, Vector3(0.2, -0.4, 0.9).normalized()).toRotationMatrix();
    cdMc.translation() = Vector3(0.02, -0.03, 0.05);
    s.cMo = inverse(cdMc) * s.cdMo;
    s.oP = Vector3(p(rng), p(rng), p(rng));
    out.push_back(s);
  }
  return out;
}

Vector2 project(const Vector3& P) { return Vector2(P.x() / P.z(), P.y() / P.z()); }
Matrix3 cdRc_of(const Pose& cMo, const Pose& cdMo) { return (cdMo * inverse(cMo)).linear(); }

// e of [6.73] from exact geometry.
VectorX e_log_depth(const Pose& cMo, const Scene& sc) {
  const Vector3 cP = cMo * sc.oP, cdP = sc.cdMo * sc.oP;
  Vector6 e;
  e << project(cP) - project(cdP), std::log(cP.z() / cdP.z()), theta_u_from_rotation(cdRc_of(cMo, sc.cdMo));
  return e;
}

// e of [6.75] from exact geometry.
VectorX e_translation(const Pose& cMo, const Scene& sc) {
  const Vector3 cP = cMo * sc.oP, cdP = sc.cdMo * sc.oP;
  const Pose cdMc = sc.cdMo * inverse(cMo);
  Vector6 e;
  e << cdMc.translation(), project(cP) - project(cdP), theta_u_from_rotation(cdMc.linear()).z();
  return e;
}

::testing::AssertionResult inverse_near(const Matrix6& closed_form, const Matrix6& L) {
  const Matrix6 numeric = L.fullPivLu().inverse();
  return test::matrices_near(closed_form, numeric, 1e-9 * std::max(1.0, numeric.cwiseAbs().maxCoeff()));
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

// ------------------------------------------------------------- [6.73]-[6.74] --

TEST(Hybrid2HalfD, InteractionMatchesFiniteDifferences) {
  for (const Scene& sc : scenes(1)) {
    const Vector3 cP = sc.cMo * sc.oP, cdP = sc.cdMo * sc.oP;
    const Feature<6> f =
        hybrid_2half_d_feature(project(cP), cP.z(), project(cdP), cdP.z(), cdRc_of(sc.cMo, sc.cdMo));
    const auto e_of = [&](const Pose& cMo) { return e_log_depth(cMo, sc); };
    EXPECT_TRUE(test::matrices_near(f.s, e_of(sc.cMo), 1e-12));
    EXPECT_TRUE(test::matrices_near(f.L, test::numerical_interaction(e_of, sc.cMo, kH), kFdTol));
    EXPECT_TRUE(test::matrices_near(f.L.bottomLeftCorner<3, 3>(), Matrix3::Zero(), 0.0));  // triangular
  }
}

TEST(Hybrid2HalfD, ControlMatrixIsTheClosedFormInverse) {
  auto rng = test::seeded_rng(2);
  std::uniform_real_distribution<double> depth(0.5, 2.0);
  for (const Scene& sc : scenes(3)) {
    const Vector3 cP = sc.cMo * sc.oP;
    const Vector3 tu = theta_u_from_rotation(cdRc_of(sc.cMo, sc.cdMo));
    // True depth, and an arbitrary model depth (estimated Z).
    for (double Z : {cP.z(), depth(rng)}) {
      const Matrix6 L = hybrid_2half_d_interaction(project(cP), Z, tu);
      const Matrix6 C = hybrid_2half_d_control_matrix(project(cP), Z, tu);
      EXPECT_TRUE(inverse_near(C, L));
      EXPECT_TRUE(test::matrices_near(L * C, Matrix6::Identity(), 1e-9));
      EXPECT_TRUE(test::matrices_near(C * L, Matrix6::Identity(), 1e-9));
    }
  }
}

TEST(Hybrid2HalfD, PrintedControlMatrixAgreesOnlyInItsProductWithE) {
  // The printed [6.74] has I_3 where L^-1 has L_omega^-1: equal products with e ([6.48]).
  for (const Scene& sc : scenes(4)) {
    const Vector3 cP = sc.cMo * sc.oP, cdP = sc.cdMo * sc.oP;
    const Vector2 x = project(cP);
    const double Z = cP.z();
    const Feature<6> f = hybrid_2half_d_feature(x, Z, project(cdP), cdP.z(), cdRc_of(sc.cMo, sc.cdMo));
    Matrix3 L_ev_inv, L_vw;
    L_ev_inv << -1, 0, -x.x(), 0, -1, -x.y(), 0, 0, -1;
    L_vw << x.x() * x.y(), -(1 + x.x() * x.x()), x.y(), 1 + x.y() * x.y(), -x.x() * x.y(), -x.x(), -x.y(), x.x(), 0;
    Matrix6 printed = Matrix6::Zero();
    printed.topLeftCorner<3, 3>() = Z * L_ev_inv;
    printed.topRightCorner<3, 3>() = -Z * L_ev_inv * L_vw;
    printed.bottomRightCorner<3, 3>().setIdentity();
    const Matrix6 C = hybrid_2half_d_control_matrix(x, Z, f.s.tail<3>());
    EXPECT_TRUE(test::matrices_near(printed * f.s, C * f.s, 1e-9));
    if (f.s.tail<3>().norm() > 0.3) {
      EXPECT_GT((printed - C).cwiseAbs().maxCoeff(), 1e-2);
    }
  }
}

// ------------------------------------------------------------- [6.75]-[6.76] --

TEST(Hybrid2HalfDTranslation, InteractionMatchesFiniteDifferences) {
  for (const Scene& sc : scenes(5)) {
    const Vector3 cP = sc.cMo * sc.oP, cdP = sc.cdMo * sc.oP;
    const Feature<6> f =
        hybrid_2half_d_translation_feature(sc.cdMo * inverse(sc.cMo), project(cP), cP.z(), project(cdP));
    const auto e_of = [&](const Pose& cMo) { return e_translation(cMo, sc); };
    EXPECT_TRUE(test::matrices_near(f.s, e_of(sc.cMo), 1e-12));
    EXPECT_TRUE(test::matrices_near(f.L, test::numerical_interaction(e_of, sc.cMo, kH), kFdTol));
  }
}

TEST(Hybrid2HalfDTranslation, ControlMatrixIsTheClosedFormInverse) {
  auto rng = test::seeded_rng(6);
  std::uniform_real_distribution<double> depth(0.5, 2.0);
  for (const Scene& sc : scenes(7)) {
    const Vector3 cP = sc.cMo * sc.oP;
    const Matrix3 cdRc = cdRc_of(sc.cMo, sc.cdMo);
    for (double Z : {cP.z(), depth(rng)}) {
      const Matrix6 L = hybrid_2half_d_translation_interaction(cdRc, project(cP), Z);
      const Matrix6 C = hybrid_2half_d_translation_control_matrix(cdRc, project(cP), Z);
      EXPECT_TRUE(inverse_near(C, L));
      EXPECT_TRUE(test::matrices_near(L * C, Matrix6::Identity(), 1e-9));
      EXPECT_TRUE(test::matrices_near(C * L, Matrix6::Identity(), 1e-9));
    }
  }
}

TEST(Hybrid2HalfDTranslation, SingularRotationBlockIsRefused) {
  // det L_ew = (1 + x^2 + y^2) (l . (x, y, 1)). With thetaU = (pi/2) e_x, the
  // third row of L_omega is l = (0, theta/2, (theta/2) cot(theta/2)) = (0, pi/4, pi/4),
  // so the point (0, -1) makes L_ew singular.
  const Matrix3 cdRc = rotation_from_theta_u(Vector3(M_PI / 2, 0.0, 0.0));
  const Matrix6 L = hybrid_2half_d_translation_interaction(cdRc, Vector2(0.0, -1.0), 1.0);
  EXPECT_LT(std::abs(L.determinant()), 1e-12);
  expect_throw_naming([&] { hybrid_2half_d_translation_control_matrix(cdRc, Vector2(0.0, -1.0), 1.0); },
                      "hybrid_2half_d_translation_control_matrix");
  EXPECT_NO_THROW(hybrid_2half_d_translation_control_matrix(cdRc, Vector2(0.0, 1.0), 1.0));
}

// ---------------------------------------------------------------- bad input --

TEST(Hybrid2HalfDBadInput, DepthsMustBePositiveAndFinite) {
  const Vector2 x(0.1, -0.2), xd(0.0, 0.0);
  const Matrix3 R = Matrix3::Identity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (double bad : {0.0, -0.5, nan, std::numeric_limits<double>::infinity()}) {
    expect_throw_naming([&] { hybrid_2half_d_feature(x, bad, xd, 1.0, R); }, "hybrid_2half_d_feature");
    expect_throw_naming([&] { hybrid_2half_d_feature(x, 1.0, xd, bad, R); }, "hybrid_2half_d_feature");
    expect_throw_naming([&] { hybrid_2half_d_interaction(x, bad, Vector3::Zero()); }, "hybrid_2half_d_interaction");
    expect_throw_naming([&] { hybrid_2half_d_control_matrix(x, bad, Vector3::Zero()); },
                        "hybrid_2half_d_control_matrix");
    expect_throw_naming([&] { hybrid_2half_d_translation_feature(Pose::Identity(), x, bad, xd); },
                        "hybrid_2half_d_translation_feature");
    expect_throw_naming([&] { hybrid_2half_d_translation_interaction(R, x, bad); },
                        "hybrid_2half_d_translation_interaction");
    expect_throw_naming([&] { hybrid_2half_d_translation_control_matrix(R, x, bad); },
                        "hybrid_2half_d_translation_control_matrix");
  }
  try {
    hybrid_2half_d_feature(x, 1.0, xd, -2.0, R);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("-2"), std::string::npos) << e.what();
  }
}

TEST(Hybrid2HalfDBadInput, NonFiniteAndNonRotationInputsThrow) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Vector2 x(0.1, -0.2), xd(0.0, 0.0);
  Matrix3 reflection = Matrix3::Identity();
  reflection(0, 0) = -1.0;
  const Matrix3 sheared = Matrix3::Identity() + 0.1 * Matrix3::Ones();
  expect_throw_naming([&] { hybrid_2half_d_feature(Vector2(nan, 0), 1.0, xd, 1.0, Matrix3::Identity()); },
                      "hybrid_2half_d_feature");
  expect_throw_naming([&] { hybrid_2half_d_feature(x, 1.0, Vector2(0, nan), 1.0, Matrix3::Identity()); },
                      "hybrid_2half_d_feature");
  expect_throw_naming([&] { hybrid_2half_d_feature(x, 1.0, xd, 1.0, reflection); }, "hybrid_2half_d_feature");
  expect_throw_naming([&] { hybrid_2half_d_interaction(x, 1.0, Vector3(nan, 0, 0)); }, "hybrid_2half_d_interaction");
  expect_throw_naming([&] { hybrid_2half_d_control_matrix(x, 1.0, Vector3(0, nan, 0)); },
                      "hybrid_2half_d_control_matrix");
  expect_throw_naming([&] { hybrid_2half_d_translation_interaction(sheared, x, 1.0); },
                      "hybrid_2half_d_translation_interaction");
  expect_throw_naming([&] { hybrid_2half_d_translation_control_matrix(reflection, x, 1.0); },
                      "hybrid_2half_d_translation_control_matrix");
  Pose bad = Pose::Identity();
  bad.translation() = Vector3(nan, 0, 0);
  expect_throw_naming([&] { hybrid_2half_d_translation_feature(bad, x, 1.0, xd); },
                      "hybrid_2half_d_translation_feature");
  bad = Pose::Identity();
  bad.linear() = sheared;
  expect_throw_naming([&] { hybrid_2half_d_translation_feature(bad, x, 1.0, xd); },
                      "hybrid_2half_d_translation_feature");
}

}  // namespace
}  // namespace servosim
