// Tests of the 3-D features from a pose [6.44]-[6.57], [6.70]-[6.71].
//
// Every interaction matrix is checked against central differences of s
// recomputed from exact poses (compositions and inverses of cMo, c*Mo, bMo,
// thetaU through engine/math's theta_u_from_rotation), never from the code
// under test. Every L multiplies the observer's own twist relative to the
// object (docs/notation.md): camera-frame matrices use
// test::numerical_interaction (the camera moves: cMo <- exp(-h xi_k) cMo); the
// scene-camera forms [6.56]-[6.57], whose twist is expressed at the object's
// origin, are checked with the observer perturbations written here
// (camera_twist_in_object_numerical_interaction,
// base_twist_at_object_numerical_interaction), and their relation to the
// object's twist (the sign of [6.9]) with the object perturbations.
//
// Tolerance of every finite-difference check: 1e-6 absolute with h = 1e-6
// (central differences: truncation ~h^2, round-off ~1e-16/h; |s| and |L| are O(1)).
#include "servosim/vs/pose_features.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "finite_difference.hpp"
#include "servosim/math/linalg.hpp"
#include "servosim/math/se3.hpp"
#include "servosim/math/theta_u.hpp"
#include "servosim/math/twist_transform.hpp"

namespace servosim {
namespace {

constexpr double kH = 1e-6;
constexpr double kFdTol = 1e-6;
constexpr int kPoses = 25;

// Central differences of s(M) under M <- move(M, xi_k, +-h), for the
// perturbations that test::numerical_interaction does not cover.
template <typename S, typename Move>
MatrixX numerical_jacobian(S&& s_of_pose, Move&& move, const Pose& M, double h = kH) {
  const VectorX s0 = s_of_pose(M);
  MatrixX L(s0.size(), 6);
  for (int k = 0; k < 6; ++k) {
    const Vector6 xi = Vector6::Unit(k);
    L.col(k) = (s_of_pose(move(M, xi, h)) - s_of_pose(move(M, xi, -h))) / (2.0 * h);
  }
  return L;
}

// The camera moves relative to the object with the twist xi expressed in R_o
// at its origin: oMc <- exp(h xi) oMc, i.e. cMo <- cMo exp(-h xi).
template <typename S>
MatrixX camera_twist_in_object_numerical_interaction(S&& s_of_pose, const Pose& cMo, double h = kH) {
  return numerical_jacobian(
      s_of_pose, [](const Pose& M, const Vector6& xi, double t) { return Pose(M * se3_exp(-t * xi)); }, cMo, h);
}

// The object moves relative to the camera with the twist oV_o expressed in R_o
// at its origin: cMo <- cMo exp(h xi).
template <typename S>
MatrixX object_numerical_interaction(S&& s_of_pose, const Pose& cMo, double h = kH) {
  return numerical_jacobian(
      s_of_pose, [](const Pose& M, const Vector6& xi, double t) { return Pose(M * se3_exp(t * xi)); }, cMo, h);
}

// With a = (axes of the base frame b, origin of o): the object moves relative
// to b with the twist xi expressed in a, aMo <- exp(h xi) aMo, i.e.
// bMo <- T(b_t_o) exp(h xi) T(-b_t_o) bMo; sign -1 moves the base (and its
// scene camera) relative to the object with the twist xi instead.
template <typename S>
MatrixX base_numerical_interaction(S&& s_of_pose, const Pose& bMo, double sign, double h = kH) {
  return numerical_jacobian(
      s_of_pose,
      [sign](const Pose& M, const Vector6& xi, double t) {
        Pose bMa = Pose::Identity();
        bMa.translation() = M.translation();
        return Pose(bMa * se3_exp(sign * t * xi) * inverse(bMa) * M);
      },
      bMo, h);
}
template <typename S>
MatrixX base_twist_at_object_numerical_interaction(S&& s_of_pose, const Pose& bMo) {
  return base_numerical_interaction(s_of_pose, bMo, -1.0);
}
template <typename S>
MatrixX object_twist_in_base_axes_numerical_interaction(S&& s_of_pose, const Pose& bMo) {
  return base_numerical_interaction(s_of_pose, bMo, +1.0);
}

// A pair (cMo, c*Mo): c*Mo a viewing pose, cMo = cMc* c*Mo with cMc* a
// rotation of angle |angle| <= max_angle < pi and a translation of <= 0.3 per axis.
struct PosePair {
  Pose cMo;
  Pose cdMo;
  Pose cdMc() const { return cdMo * inverse(cMo); }
};

PosePair random_pose_pair(std::mt19937& rng, double max_angle = 3.0) {
  std::uniform_real_distribution<double> t(-0.3, 0.3);
  PosePair p;
  p.cdMo = test::random_viewing_pose(rng);
  Pose cMcd = Pose::Identity();
  cMcd.linear() = test::random_small_rotation(rng, max_angle);
  cMcd.translation() = Vector3(t(rng), t(rng), t(rng));
  p.cMo = cMcd * p.cdMo;
  return p;
}

// Rotation of angle theta about a random axis.
Matrix3 rotation_of_angle(std::mt19937& rng, double theta) {
  std::normal_distribution<double> n(0.0, 1.0);
  return rotation_from_theta_u(theta * Vector3(n(rng), n(rng), n(rng)).normalized());
}

// Pose pairs with c*Rc of the given angles (small ones included).
std::vector<PosePair> pose_pairs(unsigned stream) {
  auto rng = test::seeded_rng(stream);
  std::vector<PosePair> pairs;
  for (int i = 0; i < kPoses; ++i) pairs.push_back(random_pose_pair(rng));
  for (double theta : {0.0, 1e-9, 1e-5, 5e-3, 1.5e-2, 3.1}) {
    PosePair p;
    p.cdMo = test::random_viewing_pose(rng);
    Pose cdMc = Pose::Identity();
    cdMc.linear() = rotation_of_angle(rng, theta);
    cdMc.translation() = Vector3(0.1, -0.2, 0.05);
    p.cMo = inverse(cdMc) * p.cdMo;
    pairs.push_back(p);
  }
  return pairs;
}

Vector3 theta_u_cdRc_of(const Pose& cMo, const Pose& cdMo) {
  return theta_u_from_rotation((cdMo * inverse(cMo)).linear());
}

std::vector<double> test_angles() {
  return {0.0, 1e-12, 1e-8, 1e-4, 1e-2 * (1 - 1e-9), 1e-2 * (1 + 1e-9), 0.3, 1.0, 2.0, 3.0, M_PI - 1e-6, M_PI};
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

// ------------------------------------------------------------ thetaU [6.45] --

TEST(ThetaU, CdRcInteractionMatchesFiniteDifferences) {
  for (const PosePair& p : pose_pairs(1)) {
    const auto s_of = [&](const Pose& cMo) -> VectorX { return theta_u_cdRc_of(cMo, p.cdMo); };
    const Feature<3> f = theta_u_cdRc_feature(p.cdMc().linear());
    EXPECT_TRUE(test::matrices_near(f.s, s_of(p.cMo), 1e-12));
    EXPECT_TRUE(test::matrices_near(f.L, test::numerical_interaction(s_of, p.cMo, kH), kFdTol));
  }
}

TEST(ThetaU, PrintedSignOfTheSkewTermIsRejectedByFiniteDifferences) {
  // The printed [6.46] has -theta/2 [u]x: at a generic pose it is off by
  // theta |[u]x| >> tolerance, which is why the code uses +theta/2.
  auto rng = test::seeded_rng(2);
  for (int i = 0; i < kPoses; ++i) {
    PosePair p = random_pose_pair(rng);
    const Vector3 tu = theta_u_cdRc_of(p.cMo, p.cdMo);
    if (tu.norm() < 0.3) continue;
    const Matrix3 W = skew(tu);
    const double theta = tu.norm();
    const double c2 = (1.0 - sinc(theta) / std::pow(sinc(theta / 2), 2)) / (theta * theta);
    const Matrix3 printed = Matrix3::Identity() - 0.5 * W + c2 * W * W;
    const auto s_of = [&](const Pose& cMo) -> VectorX { return theta_u_cdRc_of(cMo, p.cdMo); };
    const MatrixX numeric = test::numerical_interaction(s_of, p.cMo, kH);
    EXPECT_GT((numeric.rightCols<3>() - printed).cwiseAbs().maxCoeff(), 0.1);
    // The printed matrix is L_omega(-thetaU) = L_omega^T.
    EXPECT_TRUE(test::matrices_near(printed, theta_u_L_omega(-tu), 1e-12));
    EXPECT_TRUE(test::matrices_near(printed, theta_u_L_omega(tu).transpose(), 1e-12));
  }
}

TEST(ThetaU, CRcdInteractionMatchesFiniteDifferences) {
  for (const PosePair& p : pose_pairs(3)) {
    const auto s_of = [&](const Pose& cMo) -> VectorX {
      return theta_u_from_rotation((cMo * inverse(p.cdMo)).linear());  // cRc* = cRo oRc*
    };
    const Feature<3> f = theta_u_cRcd_feature(inverse(p.cdMc()).linear());
    EXPECT_TRUE(test::matrices_near(f.s, s_of(p.cMo), 1e-12));
    EXPECT_TRUE(test::matrices_near(f.L, test::numerical_interaction(s_of, p.cMo, kH), kFdTol));
    // [6.49] read as "-L_omega of [6.45]'s thetaU" and as "minus the printed
    // [6.46] at thetaU of cRc*" are the same matrix.
    const Vector3 tu_cdRc = theta_u_cdRc_of(p.cMo, p.cdMo);
    EXPECT_TRUE(test::matrices_near(f.L.rightCols<3>(), -theta_u_L_omega(tu_cdRc), 1e-9));
  }
}

TEST(ThetaU, InverseIsTheInverseAndFixesThetaU) {  // [6.47], [6.48]
  auto rng = test::seeded_rng(4);
  for (double theta : test_angles()) {
    for (int i = 0; i < 5; ++i) {
      const Vector3 tu = theta_u_from_rotation(rotation_of_angle(rng, theta));
      const Matrix3 L = theta_u_L_omega(tu);
      const Matrix3 Linv = theta_u_L_omega_inverse(tu);
      ASSERT_TRUE(L.allFinite() && Linv.allFinite()) << "theta " << theta;
      EXPECT_TRUE(test::matrices_near(L * Linv, Matrix3::Identity(), 1e-12)) << "theta " << theta;
      EXPECT_TRUE(test::matrices_near(Linv * L, Matrix3::Identity(), 1e-12)) << "theta " << theta;
      EXPECT_TRUE(test::matrices_near(Linv * tu, tu, 1e-12)) << "theta " << theta;  // [6.48]
      EXPECT_TRUE(test::matrices_near(L * tu, tu, 1e-12)) << "theta " << theta;
      EXPECT_EQ(rank(L), 3) << "theta " << theta;  // full rank on [0, pi]
      EXPECT_LT(condition_number(L), 10.0) << "theta " << theta;
    }
  }
  for (int i = 0; i < kPoses; ++i) {
    const Vector3 tu = theta_u_from_rotation(test::random_rotation(rng));
    const Matrix3 Linv = theta_u_L_omega_inverse(tu);
    EXPECT_TRUE(test::matrices_near(Linv, theta_u_L_omega(tu).inverse(), 1e-12));
    EXPECT_TRUE(test::matrices_near(Linv * tu, tu, 1e-12));  // [6.48]
  }
}

TEST(ThetaU, CRcdRotationBlockInverseNegatesThetaU) {  // [6.50]
  auto rng = test::seeded_rng(5);
  for (int i = 0; i < kPoses; ++i) {
    const Vector3 tu = theta_u_from_rotation(test::random_rotation(rng));  // thetaU of cRc*
    const Matrix3 M = theta_u_cRcd_interaction(tu).rightCols<3>();
    EXPECT_TRUE(test::matrices_near(M.inverse() * tu, -tu, 1e-12));
  }
  for (double theta : test_angles()) {
    const Vector3 tu = theta_u_from_rotation(rotation_of_angle(rng, theta));
    const Matrix3 M = theta_u_cRcd_interaction(tu).rightCols<3>();
    EXPECT_TRUE(test::matrices_near(M.inverse() * tu, -tu, 1e-12)) << "theta " << theta;
  }
}

TEST(ThetaU, SmoothAtZeroAndAcrossTheSeriesSwitch) {
  EXPECT_EQ(theta_u_L_omega(Vector3::Zero()), Matrix3::Identity());
  EXPECT_EQ(theta_u_L_omega_inverse(Vector3::Zero()), Matrix3::Identity());
  const Vector3 axis = Vector3(0.3, -0.5, 0.8).normalized();
  // Continuity where the coefficients switch from their series (theta = 1e-2):
  // the arguments differ by 2e-15, so a jump > 1e-14 is the series' error
  // (a wrong coefficient c of [thetaU]x^2 shows as ~|dc| 1e-4).
  {
    const double theta = 1e-2;
    const Vector3 below = theta * (1 - 1e-13) * axis, above = theta * (1 + 1e-13) * axis;
    EXPECT_TRUE(test::matrices_near(theta_u_L_omega(below), theta_u_L_omega(above), 1e-14));
    EXPECT_TRUE(test::matrices_near(theta_u_L_omega_inverse(below), theta_u_L_omega_inverse(above), 1e-14));
  }
  // First-order behaviour near 0: L_omega = I + [thetaU]x / 2 + O(theta^2).
  for (double theta : {1e-12, 1e-8, 1e-5}) {
    const Vector3 tu = theta * axis;
    EXPECT_TRUE(test::matrices_near(theta_u_L_omega(tu), Matrix3::Identity() + 0.5 * skew(tu), theta * theta));
    EXPECT_TRUE(
        test::matrices_near(theta_u_L_omega_inverse(tu), Matrix3::Identity() - 0.5 * skew(tu), theta * theta));
  }
}

TEST(ThetaU, SingularOnlyTowardTwoPi) {
  const Vector3 axis = Vector3(1.0, 2.0, -2.0).normalized();
  EXPECT_GT(condition_number(theta_u_L_omega((2 * M_PI - 1e-4) * axis)), 1e4);
  EXPECT_EQ(rank(theta_u_L_omega((2 * M_PI - 1e-1) * axis)), 3);
  expect_throw_naming([&] { theta_u_L_omega(2 * M_PI * (1 + 1e-12) * axis); }, "theta_u_L_omega");
  expect_throw_naming([&] { theta_u_L_omega_inverse(7.0 * axis); }, "theta_u_L_omega_inverse");
}

// -------------------------------------------------------- 3-D points [6.51] --

TEST(Point3d, InteractionMatchesFiniteDifferences) {
  auto rng = test::seeded_rng(6);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int i = 0; i < kPoses; ++i) {
    const Pose cMo = random_pose_pair(rng).cMo;
    const Vector3 oP(u(rng), u(rng), u(rng));
    const auto s_of = [&](const Pose& M) -> VectorX { return M * oP; };
    const Feature<3> f = point_3d_feature(cMo * oP);
    EXPECT_TRUE(test::matrices_near(f.L, test::numerical_interaction(s_of, cMo, kH), kFdTol));
  }
}

TEST(Point3d, ObjectOriginMatchesFiniteDifferences) {
  auto rng = test::seeded_rng(7);
  for (int i = 0; i < kPoses; ++i) {
    const Pose cMo = random_pose_pair(rng).cMo;
    const auto s_of = [](const Pose& M) -> VectorX { return M.translation(); };
    const Feature<3> f = object_origin_feature(cMo);
    EXPECT_TRUE(test::matrices_near(f.s, cMo.translation(), 0.0));
    EXPECT_TRUE(test::matrices_near(f.L, test::numerical_interaction(s_of, cMo, kH), kFdTol));
  }
}

TEST(Point3d, CameraOriginInObjectMatchesFiniteDifferences) {  // [6.52]-[6.53]
  auto rng = test::seeded_rng(8);
  for (int i = 0; i < kPoses; ++i) {
    const Pose cMo = random_pose_pair(rng).cMo;
    const auto s_of = [](const Pose& M) -> VectorX { return inverse(M).translation(); };  // o_t_c of oMc
    const Feature<3> f = camera_origin_in_object_feature(cMo);
    EXPECT_TRUE(test::matrices_near(f.s, s_of(cMo), 1e-12));
    EXPECT_TRUE(test::matrices_near(f.L, test::numerical_interaction(s_of, cMo, kH), kFdTol));
  }
}

TEST(Point3d, CameraOriginInDesiredMatchesFiniteDifferences) {  // [6.54]
  for (const PosePair& p : pose_pairs(9)) {
    const auto s_of = [&](const Pose& cMo) -> VectorX { return (p.cdMo * inverse(cMo)).translation(); };
    const Feature<3> f = camera_origin_in_desired_feature(p.cdMc());
    EXPECT_TRUE(test::matrices_near(f.s, s_of(p.cMo), 1e-12));
    EXPECT_TRUE(test::matrices_near(f.L, test::numerical_interaction(s_of, p.cMo, kH), kFdTol));
  }
}

// [6.55]-[6.56]: L multiplies the camera's own twist relative to the object,
// expressed in R_o; the object's twist sees -L (the sign of [6.9]).
TEST(Point3d, SceneCameraObjectOriginMatchesCameraTwistInObjectFrame) {
  auto rng = test::seeded_rng(10);
  for (int i = 0; i < kPoses; ++i) {
    const Pose cMo = random_pose_pair(rng).cMo;
    const auto s_of = [](const Pose& M) -> VectorX { return M.translation(); };
    const Feature<3> f = scene_camera_object_origin_feature(cMo);
    EXPECT_TRUE(test::matrices_near(f.s, cMo.translation(), 0.0));
    EXPECT_TRUE(test::matrices_near(f.L, camera_twist_in_object_numerical_interaction(s_of, cMo, kH), kFdTol));
    // [6.55]: the camera-frame [6.51] moved to R_o by [6.6]; [6.56]: [-cRo 0].
    const InteractionMatrix<3> printed = point_3d_interaction(cMo.translation()) * twist_transform(cMo);
    EXPECT_TRUE(test::matrices_near(f.L, printed, 1e-12));
    EXPECT_TRUE(test::matrices_near(f.L.leftCols<3>(), -cMo.linear(), 0.0));
    // The same motion as the camera-frame twist v, oV_c = oVc v: L oVc is the
    // camera-frame matrix, judged by the shared helper too.
    const MatrixX L_camera = f.L * twist_transform_inverse(cMo);
    EXPECT_TRUE(test::matrices_near(L_camera, test::numerical_interaction(s_of, cMo, kH), kFdTol));
    EXPECT_TRUE(test::matrices_near(L_camera, object_origin_feature(cMo).L, 1e-12));
    // The object's own twist: -L.
    EXPECT_TRUE(test::matrices_near(-f.L, object_numerical_interaction(s_of, cMo, kH), kFdTol));
  }
}

// [6.57]: L multiplies the twist of the base frame (and the scene camera fixed
// in it) relative to the object, with the axes of R_0 at the origin of R_o;
// the printed [I 0] is the object's twist, -L.
TEST(Point3d, BaseObjectOriginMatchesBaseTwistAtTheObjectOrigin) {
  auto rng = test::seeded_rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix<double, 3, 6> printed_6_57 = Eigen::Matrix<double, 3, 6>::Zero();
  printed_6_57.leftCols<3>().setIdentity();
  for (int i = 0; i < kPoses; ++i) {
    Pose bMo = Pose::Identity();
    bMo.linear() = test::random_rotation(rng);
    bMo.translation() = Vector3(u(rng), u(rng), u(rng));
    const auto s_of = [](const Pose& M) -> VectorX { return M.translation(); };
    const Feature<3> f = base_object_origin_feature(bMo);
    EXPECT_TRUE(test::matrices_near(f.s, bMo.translation(), 0.0));
    EXPECT_TRUE(test::matrices_near(f.L, base_twist_at_object_numerical_interaction(s_of, bMo), kFdTol));
    EXPECT_TRUE(test::matrices_near(-f.L, printed_6_57, 0.0));
    EXPECT_TRUE(test::matrices_near(printed_6_57, object_twist_in_base_axes_numerical_interaction(s_of, bMo), kFdTol));
  }
}

// ------------------------------------------------- k = 6 sets [6.70]-[6.71] --

TEST(PoseSets, PointThetaUMatchesFiniteDifferences) {  // [6.70]
  for (const PosePair& p : pose_pairs(12)) {
    const auto s_of = [&](const Pose& cMo) -> VectorX {
      Vector6 s;
      s << cMo.translation(), theta_u_cdRc_of(cMo, p.cdMo);
      return s;
    };
    const Feature<6> f = point_theta_u_feature(p.cMo.translation(), p.cdMc().linear());
    EXPECT_TRUE(test::matrices_near(f.s, s_of(p.cMo), 1e-12));
    const MatrixX numeric = test::numerical_interaction(s_of, p.cMo, kH);
    EXPECT_TRUE(test::matrices_near(f.L, numeric, kFdTol));
    EXPECT_EQ(rank(f.L), 6);
    EXPECT_TRUE(test::matrices_near(f.L.bottomLeftCorner<3, 3>(), Matrix3::Zero(), 0.0));  // block-triangular
  }
}

TEST(PoseSets, DesiredTranslationThetaUMatchesFiniteDifferences) {  // [6.71]
  for (const PosePair& p : pose_pairs(13)) {
    const auto s_of = [&](const Pose& cMo) -> VectorX {
      const Pose cdMc = p.cdMo * inverse(cMo);
      Vector6 s;
      s << cdMc.translation(), theta_u_from_rotation(cdMc.linear());
      return s;
    };
    const Feature<6> f = desired_translation_theta_u_feature(p.cdMc());
    EXPECT_TRUE(test::matrices_near(f.s, s_of(p.cMo), 1e-12));
    EXPECT_TRUE(test::matrices_near(f.L, test::numerical_interaction(s_of, p.cMo, kH), kFdTol));
    EXPECT_EQ(rank(f.L), 6);
    EXPECT_TRUE(test::matrices_near(f.L.topRightCorner<3, 3>(), Matrix3::Zero(), 0.0));  // block-diagonal
    EXPECT_TRUE(test::matrices_near(f.L.bottomLeftCorner<3, 3>(), Matrix3::Zero(), 0.0));
  }
}

// ---------------------------------------------------------------- bad input --

TEST(PoseFeaturesBadInput, NonRotationsThrowNamingTheFeature) {
  const Matrix3 scaled = 1.01 * Matrix3::Identity();
  Matrix3 reflection = Matrix3::Identity();
  reflection(2, 2) = -1.0;
  expect_throw_naming([&] { theta_u_cdRc_feature(scaled); }, "theta_u_cdRc_feature");
  expect_throw_naming([&] { theta_u_cRcd_feature(reflection); }, "theta_u_cRcd_feature");
  expect_throw_naming([&] { point_theta_u_feature(Vector3(0, 0, 1), reflection); }, "point_theta_u_feature");
  Pose bad = Pose::Identity();
  bad.linear() = scaled;
  expect_throw_naming([&] { object_origin_feature(bad); }, "object_origin_feature");
  expect_throw_naming([&] { camera_origin_in_object_feature(bad); }, "camera_origin_in_object_feature");
  expect_throw_naming([&] { camera_origin_in_desired_feature(bad); }, "camera_origin_in_desired_feature");
  expect_throw_naming([&] { scene_camera_object_origin_feature(bad); }, "scene_camera_object_origin_feature");
  expect_throw_naming([&] { base_object_origin_feature(bad); }, "base_object_origin_feature");
  expect_throw_naming([&] { desired_translation_theta_u_feature(bad); }, "desired_translation_theta_u_feature");
}

TEST(PoseFeaturesBadInput, NonFiniteValuesThrowNamingTheFeature) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  expect_throw_naming([&] { point_3d_feature(Vector3(0, nan, 1)); }, "point_3d_feature");
  expect_throw_naming([&] { point_theta_u_feature(Vector3(inf, 0, 1), Matrix3::Identity()); },
                      "point_theta_u_feature");
  expect_throw_naming([&] { theta_u_L_omega(Vector3(nan, 0, 0)); }, "theta_u_L_omega");
  expect_throw_naming([&] { theta_u_L_omega_inverse(Vector3(0, inf, 0)); }, "theta_u_L_omega_inverse");
  Matrix3 R = Matrix3::Identity();
  R(0, 1) = nan;
  expect_throw_naming([&] { theta_u_cdRc_feature(R); }, "theta_u_cdRc_feature");
  Pose bad = Pose::Identity();
  bad.translation() = Vector3(0, 0, nan);
  expect_throw_naming([&] { object_origin_feature(bad); }, "object_origin_feature");
  expect_throw_naming([&] { desired_translation_theta_u_feature(bad); }, "desired_translation_theta_u_feature");
  expect_throw_naming([&] { base_object_origin_feature(bad); }, "base_object_origin_feature");
}

}  // namespace
}  // namespace servosim
