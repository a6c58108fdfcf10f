#include "servosim/vs/rangefinder_feature.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "finite_difference.hpp"
#include "servosim/math/linalg.hpp"
#include "servosim/math/se3.hpp"
#include "servosim/math/twist_transform.hpp"

namespace servosim {
namespace {

// Exact geometry: the plane is z_p = 0 of a frame p at pose sMp in the sensor
// frame. The beam t z_s meets it where t z_s = p0 + alpha x_p + beta y_p:
// solve that 3x3 system for (t, alpha, beta) and return t.
double ray_plane_distance(const Pose& sMp) {
  Matrix3 A;
  A.col(0) = Vector3::UnitZ();
  A.col(1) = -sMp.linear().col(0);
  A.col(2) = -sMp.linear().col(1);
  return A.partialPivLu().solve(sMp.translation())(0);
}

// The plane of frame p in the sensor frame as (sn, sd), sn . X = sd.
Plane plane_of(const Pose& sMp) {
  const Vector3 n = sMp.linear().col(2);
  return {n, n.dot(sMp.translation())};
}

// The feature of a beam that must have an echo.
Feature<1> echo_feature(const Plane& s_plane, RangefinderModel model = RangefinderModel::kExact) {
  const RangefinderReading r = rangefinder_feature(s_plane, model);
  EXPECT_TRUE(r.has_echo()) << describe(r.echo);
  return r.feature;
}

// A plane ahead of the sensor, tilted by at most max_tilt from perpendicular.
Pose random_plane_pose(std::mt19937& rng, double max_tilt) {
  return test::random_viewing_pose(rng, 0.3, 2.0, max_tilt, 0.3);
}

// Tolerance: Z and |L| are O(1..5), h = 1e-6: central differences ~1e-9.
constexpr double kPi = 3.14159265358979323846;
constexpr double kH = 1e-6;
constexpr double kTol = 1e-7;

RowVector6 printed_6_103() {
  RowVector6 L;
  L << 0.0, 0.0, -1.0, 0.0, 0.0, 0.0;
  return L;
}

TEST(RangefinderFeature, ExactMatchesFiniteDifferencesOfRayPlaneDistance) {
  auto rng = test::seeded_rng(700);
  for (int i = 0; i < 25; ++i) {
    const Pose sMp = random_plane_pose(rng, 1.0);
    const Plane pl = plane_of(sMp);
    const Feature<1> f = echo_feature(pl);
    const double Z = ray_plane_distance(sMp);
    EXPECT_NEAR(f.s(0), Z, 1e-12 * Z);
    const MatrixX L_num = test::numerical_interaction(
        [](const Pose& M) { return VectorX::Constant(1, ray_plane_distance(M)); }, sMp, kH);
    EXPECT_TRUE(test::matrices_near(f.L, L_num, kTol)) << "pose " << i;
    EXPECT_TRUE(test::matrices_near(rangefinder_interaction(pl.n, Z), f.L, 1e-14));
    // The same beam seen as a ray-cast hit (distance and normal) reads the same.
    const RangefinderReading hit = rangefinder_hit(pl.n, Z);
    ASSERT_TRUE(hit.has_echo());
    EXPECT_TRUE(test::matrices_near(hit.feature.L, f.L, 1e-14));
  }
}

// Perpendicular plane (either side, any rotation about the beam): the exact
// matrix is [6.103].
TEST(RangefinderFeature, PerpendicularPlaneReducesTo6_103) {
  auto rng = test::seeded_rng(701);
  std::uniform_real_distribution<double> ang(-3.0, 3.0), d(0.2, 3.0), o(-0.5, 0.5);
  for (int i = 0; i < 20; ++i) {
    Pose sMp = Pose::Identity();
    sMp.linear() = rotation_from_theta_u(Vector3(0.0, 0.0, ang(rng)));
    if (i % 2 == 1) sMp.linear() = sMp.linear() * rotation_from_theta_u(Vector3(kPi, 0.0, 0.0));  // normal -z
    sMp.translation() = Vector3(o(rng), o(rng), d(rng));
    const Feature<1> f = echo_feature(plane_of(sMp));
    EXPECT_TRUE(test::matrices_near(f.L, printed_6_103(), 1e-12));
    const MatrixX L_num = test::numerical_interaction(
        [](const Pose& M) { return VectorX::Constant(1, ray_plane_distance(M)); }, sMp, kH);
    EXPECT_TRUE(test::matrices_near(printed_6_103(), L_num, kTol));
  }
}

// The [6.103] choice is an approximation on a tilted plane: same Z, and a
// matrix that differs from the finite differences.
TEST(RangefinderFeature, PerpendicularModelIsAnApproximationOnTiltedPlanes) {
  const Pose sMp = pose_from_translation_theta_u(Vector3(0.1, -0.2, 1.0), Vector3(0.4, -0.3, 0.0));
  const Plane pl = plane_of(sMp);
  const Feature<1> exact = echo_feature(pl, RangefinderModel::kExact);
  const Feature<1> approx = echo_feature(pl, RangefinderModel::kPerpendicularPlane);
  EXPECT_DOUBLE_EQ(exact.s(0), approx.s(0));
  EXPECT_TRUE(test::matrices_near(approx.L, printed_6_103(), 0.0));
  EXPECT_TRUE(test::matrices_near(rangefinder_interaction(pl.n, exact.s(0), RangefinderModel::kPerpendicularPlane),
                                  printed_6_103(), 0.0));
  const MatrixX L_num = test::numerical_interaction(
      [](const Pose& M) { return VectorX::Constant(1, ray_plane_distance(M)); }, sMp, kH);
  EXPECT_TRUE(test::matrices_near(exact.L, L_num, kTol));
  EXPECT_GT((approx.L - L_num).cwiseAbs().maxCoeff(), 0.1);
}

// [6.104] = [6.105]: the closed form equals the twist-transform product, both
// through change_frame and through the matrix printed in [6.104].
TEST(RangefinderFeature, ParallelAxisFormIsTheTwistTransformProduct) {
  auto rng = test::seeded_rng(702);
  std::uniform_real_distribution<double> o(-1.0, 1.0);
  for (int i = 0; i < 20; ++i) {
    const Vector3 oX(o(rng), o(rng), i % 2 == 0 ? 0.0 : o(rng));
    Pose sMo = Pose::Identity();
    sMo.translation() = -oX;
    Matrix6 printed = Matrix6::Identity();
    printed.block<3, 3>(0, 3) = -skew(oX);
    const RowVector6 L = rangefinder_interaction_parallel(oX);
    EXPECT_TRUE(test::matrices_near(L, change_frame(printed_6_103(), sMo), 1e-15));
    EXPECT_TRUE(test::matrices_near(L, printed_6_103() * printed, 1e-15));
    EXPECT_TRUE(test::matrices_near(twist_transform(sMo), printed, 1e-15));
  }
}

// Sensors on R_O at oMs_i, plane of frame p at oMp (R_O frame). Exact
// geometry per sensor: ray-plane distance at s_iMp = (oMs_i)^-1 oMp.
VectorX array_distances(const std::vector<Pose>& oMs, const Pose& oMp) {
  VectorX s(static_cast<Eigen::Index>(oMs.size()));
  for (std::size_t i = 0; i < oMs.size(); ++i)
    s(static_cast<Eigen::Index>(i)) = ray_plane_distance(inverse(oMs[i]) * oMp);
  return s;
}

TEST(RangefinderFeature, ArrayMatchesFiniteDifferencesInControlFrame) {
  auto rng = test::seeded_rng(703);
  std::uniform_real_distribution<double> o(-0.3, 0.3);
  for (int i = 0; i < 20; ++i) {
    std::vector<Pose> oMs;
    for (int k = 0; k < 4; ++k) {
      Pose M = Pose::Identity();
      M.linear() = test::random_small_rotation(rng, 0.3);
      M.translation() = Vector3(o(rng), o(rng), 0.5 * o(rng));
      oMs.push_back(M);
    }
    const Pose oMp = test::random_viewing_pose(rng, 0.8, 2.0, 0.5, 0.2);
    const RangefinderArrayReading r = rangefinder_array_feature(oMs, plane_of(oMp));
    ASSERT_TRUE(r.all_echo());
    EXPECT_EQ(r.first_without_echo(), -1);
    const FeatureX& f = r.feature;
    EXPECT_TRUE(test::matrices_near(f.s, array_distances(oMs, oMp), 1e-12));
    const MatrixX L_num =
        test::numerical_interaction([&](const Pose& M) { return array_distances(oMs, M); }, oMp, kH);
    EXPECT_TRUE(test::matrices_near(f.L, L_num, kTol)) << "pose " << i;
  }
}

// Planar rest [6.105]-[6.106]: four sensors with axes along z_O, at
// non-aligned (X_i, Y_i, 0), on a plane perpendicular to z_O.
TEST(RangefinderFeature, FourPerpendicularSensorsMakeAPlanarRest) {
  const std::vector<Vector3> oX = {{0.1, 0.1, 0.0}, {-0.1, 0.12, 0.0}, {-0.08, -0.1, 0.0}, {0.15, -0.05, 0.0}};
  std::vector<Pose> oMs;
  for (const Vector3& X : oX) {
    Pose M = Pose::Identity();
    M.translation() = X;
    oMs.push_back(M);
  }
  const double od = 0.7;
  const Plane o_plane{Vector3::UnitZ(), od};  // the plane z_O = 0.7
  Eigen::Matrix<double, 4, 6> L_105;
  for (int i = 0; i < 4; ++i) L_105.row(i) = rangefinder_interaction_parallel(oX[static_cast<std::size_t>(i)]);

  for (RangefinderModel model : {RangefinderModel::kExact, RangefinderModel::kPerpendicularPlane}) {
    const FeatureX f = rangefinder_array_feature(oMs, o_plane, model).feature;
    EXPECT_TRUE(test::matrices_near(f.s, VectorX::Constant(4, od), 1e-15));
    EXPECT_TRUE(test::matrices_near(f.L, L_105, 1e-15));
  }
  Pose oMp = Pose::Identity();
  oMp.translation() = Vector3(0.0, 0.0, od);
  const MatrixX L_num = test::numerical_interaction([&](const Pose& M) { return array_distances(oMs, M); }, oMp, kH);
  EXPECT_TRUE(test::matrices_near(L_105, L_num, kTol));

  EXPECT_EQ(rank(L_105), 3);
  MatrixX S_star = MatrixX::Zero(6, 3);  // [6.106]: (vx, vy, omega_z)
  S_star(0, 0) = 1.0;
  S_star(1, 1) = 1.0;
  S_star(5, 2) = 1.0;
  EXPECT_TRUE(same_subspace(kernel_basis(L_105), S_star));

  // Aligned sensors lose a constraint: rotation about their common line.
  Eigen::Matrix<double, 3, 6> L_aligned;
  for (int i = 0; i < 3; ++i) L_aligned.row(i) = rangefinder_interaction_parallel(Vector3(0.1 * i, 0.05 * i, 0.0));
  EXPECT_EQ(rank(L_aligned), 2);
}

// ---------------------------------------------------------------- no echo --

constexpr double kDeg = kPi / 180.0;

// A plane whose normal makes the angle `incidence` with the beam z_s, turned
// by `spin` about the beam, meeting it at Z = 1.2 (its frame's origin off the
// beam); flipped puts its normal on the other side (same plane).
Pose plane_at_incidence(double incidence, double spin, bool flipped = false) {
  Pose sMp = Pose::Identity();
  sMp.linear() = rotation_from_theta_u(Vector3(0.0, 0.0, spin)) * rotation_from_theta_u(Vector3(incidence, 0.0, 0.0));
  if (flipped) sMp.linear() = sMp.linear() * rotation_from_theta_u(Vector3(kPi, 0.0, 0.0));
  sMp.translation() = Vector3(0.0, 0.0, 1.2) + sMp.linear() * Vector3(0.1, -0.2, 0.0);
  return sMp;
}

TEST(RangefinderFeature, MaxIncidenceIsEightyDegrees) {
  EXPECT_DOUBLE_EQ(kRangefinderMaxIncidence, 80.0 * kDeg);
  EXPECT_EQ(describe(RangefinderEcho::kEcho), "echo");
  EXPECT_EQ(describe(RangefinderEcho::kGrazing),
            "no echo: grazing incidence (more than 80 deg from the plane's normal)");
  EXPECT_EQ(describe(RangefinderEcho::kBehind), "no echo: the plane is behind the sensor");
}

// 79 deg: an echo, whose Z and L still match the exact geometry; 81 deg: no
// echo, and no huge Z. Both sides of the plane, several spins about the beam.
TEST(RangefinderFeature, GrazingBeamPastTheMaxIncidenceHasNoEcho) {
  for (bool flipped : {false, true}) {
    for (double spin : {0.0, 0.7, -2.0}) {
      SCOPED_TRACE("flipped " + std::to_string(flipped) + " spin " + std::to_string(spin));
      const Pose at79 = plane_at_incidence(79.0 * kDeg, spin, flipped);
      const RangefinderReading r79 = rangefinder_feature(plane_of(at79));
      ASSERT_TRUE(r79.has_echo()) << describe(r79.echo);
      EXPECT_NEAR(r79.incidence, 79.0 * kDeg, 1e-12);
      const double Z = ray_plane_distance(at79);
      EXPECT_NEAR(Z, 1.2, 1e-12);
      EXPECT_NEAR(r79.feature.s(0), Z, 1e-12 * Z);
      const MatrixX L_num = test::numerical_interaction(
          [](const Pose& M) { return VectorX::Constant(1, ray_plane_distance(M)); }, at79, kH);
      EXPECT_TRUE(test::matrices_near(r79.feature.L, L_num, kTol));
      EXPECT_TRUE(test::matrices_near(rangefinder_interaction(plane_of(at79).n, Z), L_num, kTol));
      EXPECT_TRUE(rangefinder_hit(plane_of(at79).n, Z).has_echo());

      const Pose at81 = plane_at_incidence(81.0 * kDeg, spin, flipped);
      const Plane p81 = plane_of(at81);
      for (RangefinderModel model : {RangefinderModel::kExact, RangefinderModel::kPerpendicularPlane}) {
        const RangefinderReading r81 = rangefinder_feature(p81, model);
        EXPECT_FALSE(r81.has_echo());
        EXPECT_EQ(r81.echo, RangefinderEcho::kGrazing);
        EXPECT_NEAR(r81.incidence, 81.0 * kDeg, 1e-12);
        EXPECT_EQ(r81.feature.s(0), 0.0);
        EXPECT_TRUE(test::matrices_near(r81.feature.L, RowVector6::Zero(), 0.0));
        // The plane is ahead (the ray meets it): only the angle loses the echo.
        const double Z81 = ray_plane_distance(at81);
        EXPECT_NEAR(Z81, 1.2, 1e-12);
        EXPECT_EQ(rangefinder_hit(p81.n, Z81, model).echo, RangefinderEcho::kGrazing);
      }
    }
  }
  // The beam parallel to the plane (90 deg), either side of it.
  EXPECT_EQ(rangefinder_feature(Plane{Vector3::UnitX(), 1.0}).echo, RangefinderEcho::kGrazing);
  EXPECT_EQ(rangefinder_feature(Plane{Vector3::UnitY(), -1.0}).echo, RangefinderEcho::kGrazing);
  EXPECT_NEAR(rangefinder_feature(Plane{Vector3::UnitX(), 1.0}).incidence, kPi / 2, 1e-15);
}

// A plane behind the sensor, or through its origin, returns no echo either;
// a grazing plane behind it reads as grazing.
TEST(RangefinderFeature, PlaneBehindTheSensorHasNoEcho) {
  for (const Plane& p : {Plane{Vector3::UnitZ(), -1.0}, Plane{-Vector3::UnitZ(), 1.0}, Plane{Vector3::UnitZ(), 0.0},
                         Plane{Vector3(0.0, 0.6, 0.8), -0.5}}) {
    const RangefinderReading r = rangefinder_feature(p);
    EXPECT_EQ(r.echo, RangefinderEcho::kBehind) << p.n.transpose() << " " << p.d;
    EXPECT_FALSE(r.has_echo());
    EXPECT_EQ(r.feature.s(0), 0.0);
    EXPECT_TRUE(test::matrices_near(r.feature.L, RowVector6::Zero(), 0.0));
  }
  EXPECT_NEAR(rangefinder_feature(Plane{Vector3(0.0, 0.6, 0.8), -0.5}).incidence, std::acos(0.8), 1e-15);
  Plane p = plane_of(plane_at_incidence(81.0 * kDeg, 0.3));
  ASSERT_GT(p.d / p.n.z(), 0.0);
  p.d = -p.d;  // mirrored through the origin: behind the sensor, and grazing
  EXPECT_EQ(rangefinder_feature(p).echo, RangefinderEcho::kGrazing);
}

// An array: the reading names which sensor has no echo and why, its row is
// zero, and the other rows are those of the sensors alone.
TEST(RangefinderFeature, ArrayNamesTheSensorWithoutEcho) {
  const Plane o_plane{Vector3::UnitZ(), 1.0};  // z_O = 1
  std::vector<Pose> oMs(4, Pose::Identity());
  oMs[0].translation() = Vector3(0.1, 0.05, 0.0);
  oMs[1].linear() = rotation_from_theta_u(Vector3(81.0 * kDeg, 0.0, 0.0));  // grazing
  oMs[2].translation() = Vector3(0.0, 0.0, 2.0);                            // beyond the plane
  oMs[3].linear() = rotation_from_theta_u(Vector3(0.0, 79.0 * kDeg, 0.0));  // still an echo
  oMs[3].translation() = Vector3(-0.1, 0.1, 0.2);
  const RangefinderArrayReading r = rangefinder_array_feature(oMs, o_plane);
  ASSERT_EQ(r.sensors.size(), 4u);
  EXPECT_FALSE(r.all_echo());
  EXPECT_EQ(r.first_without_echo(), 1);
  EXPECT_EQ(r.sensors[0].echo, RangefinderEcho::kEcho);
  EXPECT_EQ(r.sensors[1].echo, RangefinderEcho::kGrazing);
  EXPECT_NEAR(r.sensors[1].incidence, 81.0 * kDeg, 1e-12);
  EXPECT_EQ(r.sensors[2].echo, RangefinderEcho::kBehind);
  EXPECT_EQ(r.sensors[3].echo, RangefinderEcho::kEcho);
  EXPECT_NEAR(r.sensors[3].incidence, 79.0 * kDeg, 1e-12);
  for (int i : {1, 2}) {
    EXPECT_EQ(r.feature.s(i), 0.0) << "sensor " << i;
    EXPECT_TRUE(test::matrices_near(r.feature.L.row(i), RowVector6::Zero(), 0.0)) << "sensor " << i;
  }
  Pose oMp = Pose::Identity();
  oMp.translation() = Vector3(0.0, 0.0, 1.0);
  const VectorX Z = array_distances(oMs, oMp);
  const MatrixX L_num = test::numerical_interaction([&](const Pose& M) { return array_distances(oMs, M); }, oMp, kH);
  for (int i : {0, 3}) {
    EXPECT_NEAR(r.feature.s(i), Z(i), 1e-12) << "sensor " << i;
    EXPECT_NEAR(r.sensors[static_cast<std::size_t>(i)].feature.s(0), Z(i), 1e-12);
    EXPECT_TRUE(test::matrices_near(r.feature.L.row(i), L_num.row(i), kTol)) << "sensor " << i;
    // One sensor alone, on the plane in its own frame, gives the same row.
    const Pose sMo = inverse(oMs[static_cast<std::size_t>(i)]);
    const Feature<1> alone = echo_feature(transform_plane(sMo, o_plane));
    EXPECT_TRUE(test::matrices_near(r.feature.L.row(i), change_frame(alone.L, sMo), 1e-15));
  }
}

template <typename F>
void expect_throw_naming(F&& f, const std::string& name, const std::string& detail = "") {
  try {
    f();
    ADD_FAILURE() << "expected std::invalid_argument naming " << name;
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(name), std::string::npos) << msg;
    if (!detail.empty()) {
      EXPECT_NE(msg.find(detail), std::string::npos) << msg;
    }
  }
}

// Bad input throws; a beam without echo does not (tests above).
TEST(RangefinderFeature, RejectsBadInput) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::string rf = "rangefinder_feature";
  expect_throw_naming([] { rangefinder_feature(Plane{Vector3(0.0, 0.0, 2.0), 1.0}); }, rf, "unit");
  expect_throw_naming([&] { rangefinder_feature(Plane{Vector3(nan, 0.0, 1.0), 1.0}); }, rf);
  expect_throw_naming([&] { rangefinder_feature(Plane{Vector3::UnitZ(), inf}); }, rf, "finite");
  expect_throw_naming([&] { rangefinder_feature(Plane{Vector3::UnitZ(), nan}); }, rf, "finite");
  const std::string ri = "rangefinder_interaction";
  expect_throw_naming([] { rangefinder_interaction(Vector3::UnitZ(), -0.1); }, ri);
  expect_throw_naming([&] { rangefinder_interaction(Vector3::UnitZ(), nan); }, ri);
  expect_throw_naming([] { rangefinder_interaction(Vector3(0.0, 0.0, 1.1), 1.0); }, ri, "unit");
  // No measured Z exists without an echo: asking for its L is a caller's error.
  expect_throw_naming([] { rangefinder_interaction(Vector3::UnitY(), 1.0); }, ri, "incidence");
  const Vector3 n81(0.0, std::sin(81.0 * kDeg), std::cos(81.0 * kDeg));
  expect_throw_naming([&] { rangefinder_interaction(n81, 1.0); }, ri, "incidence in deg");
  const std::string rh = "rangefinder_hit";
  expect_throw_naming([] { rangefinder_hit(Vector3::UnitZ(), 0.0); }, rh, "> 0");
  expect_throw_naming([&] { rangefinder_hit(Vector3::UnitZ(), inf); }, rh);
  expect_throw_naming([] { rangefinder_hit(Vector3(0.5, 0.0, 0.5), 1.0); }, rh, "unit");
  expect_throw_naming([&] { rangefinder_interaction_parallel(Vector3(0.0, nan, 0.0)); },
                      "rangefinder_interaction_parallel");
  const std::string ra = "rangefinder_array_feature";
  std::vector<Pose> oMs(2, Pose::Identity());
  oMs[1].translation() = Vector3(0.0, nan, 0.0);
  expect_throw_naming([&] { rangefinder_array_feature(oMs, Plane{Vector3::UnitZ(), 1.0}); }, ra, "sensor 1");
  oMs[1] = Pose::Identity();
  expect_throw_naming([&] { rangefinder_array_feature({}, Plane{Vector3::UnitZ(), 1.0}); }, ra, "sensor");
  expect_throw_naming([&] { rangefinder_array_feature(oMs, Plane{Vector3(0.0, 0.0, 0.5), 1.0}); }, ra, "unit");
  expect_throw_naming([&] { rangefinder_array_feature(oMs, Plane{Vector3::UnitZ(), nan}); }, ra, "offset");
}

}  // namespace
}  // namespace servosim
