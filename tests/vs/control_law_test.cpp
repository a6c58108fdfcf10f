// The regulator of section 6.3.2 ([6.59]-[6.86]): each choice of C against an
// independent computation (Eigen's JacobiSVD least-squares solve, LU, or the
// formula itself), the QR fast path against the SVD, singular tasks flagged,
// closed loops of the standard 4-point task, and the
// feed-forward estimate [6.102] against the true partial derivative.
#include "servosim/vs/control_law.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <Eigen/SVD>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "finite_difference.hpp"
#include "servosim/math/linalg.hpp"
#include "servosim/math/se3.hpp"
#include "servosim/math/theta_u.hpp"
#include "servosim/vs/point_feature.hpp"
#include "servosim/vs/pose_features.hpp"

namespace servosim {
namespace {

using test::matrices_near;
using test::move_camera;
using test::seeded_rng;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kLambda = 0.5;
constexpr double kDt = 0.04;

using Vector8 = Eigen::Matrix<double, 8, 1>;

const Combination kAll[] = {Combination::Current, Combination::Desired, Combination::Mean, Combination::Identity,
                            Combination::Transpose};

// The square of side 0.2 m of the standard task, in the object frame.
std::vector<Vector3> square() {
  return {Vector3(-0.1, -0.1, 0), Vector3(0.1, -0.1, 0), Vector3(0.1, 0.1, 0), Vector3(-0.1, 0.1, 0)};
}

Pose standard_start() {
  return pose_from_translation_theta_u(Vector3(0.15, -0.1, 1.0), Vector3(10, -10, 50) * kDeg);
}

Pose standard_desired() { return pose_from_translation_theta_u(Vector3(0, 0, 0.75), Vector3::Zero()); }

// s = (x1, y1, ..., xn, yn) by exact projection [6.12], L at the true depths [6.16].
FeatureX project(const std::vector<Vector3>& oX, const Pose& cMo) {
  FeatureX f;
  const int k = 2 * static_cast<int>(oX.size());
  f.s.resize(k);
  f.L.resize(k, 6);
  for (std::size_t i = 0; i < oX.size(); ++i) {
    const Feature<2> p = point_feature(cMo * oX[i]);
    f.s.segment<2>(2 * i) = p.s;
    f.L.middleRows<2>(2 * i) = p.L;
  }
  return f;
}

// The pseudo-inverse as the minimum-norm least-squares solution of A X = I,
// by Eigen's JacobiSVD solve: independent of servosim::pseudo_inverse*.
MatrixX reference_pinv(const MatrixX& A) {
  Eigen::JacobiSVD<MatrixX> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  return svd.solve(MatrixX::Identity(A.rows(), A.rows()));
}

std::vector<Vector3> random_points(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  std::vector<Vector3> pts;
  for (int i = 0; i < n; ++i) pts.emplace_back(u(rng), u(rng), u(rng));
  return pts;
}

double relative_difference(const MatrixX& a, const MatrixX& b) { return (a - b).norm() / b.norm(); }

// ---------------------------------------------------------------- parsing --

TEST(ControlLawParse, AcceptsTheFiveNamesAndRoundTrips) {
  EXPECT_EQ(parse_combination("current"), Combination::Current);
  EXPECT_EQ(parse_combination("desired"), Combination::Desired);
  EXPECT_EQ(parse_combination("mean"), Combination::Mean);
  EXPECT_EQ(parse_combination("identity"), Combination::Identity);
  EXPECT_EQ(parse_combination("transpose"), Combination::Transpose);
  for (Combination c : kAll) EXPECT_EQ(parse_combination(combination_name(c)), c);
}

TEST(ControlLawParse, RejectsOtherTextNamingIt) {
  for (const char* bad : {"Mean", "", "pinv", "mean ", "inverse"}) {
    try {
      parse_combination(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("'" + std::string(bad) + "'"), std::string::npos) << what;
      EXPECT_NE(what.find("current, desired, mean, identity or transpose"), std::string::npos) << what;
    }
  }
}

// ------------------------------------------------------------ each choice --

TEST(ControlLaw, EachChoiceMatchesAnIndependentComputation) {
  auto rng = seeded_rng(1);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    const std::vector<Vector3> pts = random_points(rng, 4);
    const MatrixX L = project(pts, test::random_viewing_pose(rng)).L;
    const MatrixX Ls = project(pts, test::random_viewing_pose(rng)).L;
    Vector8 err, rate;
    for (int i = 0; i < 8; ++i) err(i) = 0.1 * n(rng), rate(i) = 0.1 * n(rng);

    const MatrixX expected_current = reference_pinv(L);                 // [6.82]
    const MatrixX expected_desired = reference_pinv(Ls);                // [6.77]
    const MatrixX expected_mean = reference_pinv(0.5 * (L + Ls));       // [6.86]
    const MatrixX expected_transpose = L.transpose();
    const std::pair<Combination, MatrixX> cases[] = {{Combination::Current, expected_current},
                                                     {Combination::Desired, expected_desired},
                                                     {Combination::Mean, expected_mean},
                                                     {Combination::Transpose, expected_transpose}};
    for (const auto& [c, expected] : cases) {
      SCOPED_TRACE(combination_name(c));
      Regulator<8> reg(c);
      ASSERT_TRUE(reg.update(L, Ls));
      EXPECT_EQ(reg.rank(), 6);
      EXPECT_LT(relative_difference(reg.C(), expected), 1e-10);
      EXPECT_TRUE(matrices_near(reg.control_matrix(), reg.C(), 0.0));  // D = C except Identity
      // v = -lambda C e - C de/dt_hat [6.64], against the reference C.
      const Vector6 v_expected = -kLambda * expected * err - expected * rate;
      EXPECT_LT((reg.velocity(kLambda, err, rate) - v_expected).norm(), 1e-10 * v_expected.norm());
      EXPECT_LT((reg.velocity(kLambda, err) + kLambda * expected * err).norm(), 1e-10 * v_expected.norm());
      // The dynamic entry point builds the same C.
      int rank = -1;
      EXPECT_LT(relative_difference(combination_matrix(c, L, Ls, &rank), expected), 1e-10);
      EXPECT_EQ(rank, 6);
    }
    // Current: C L = I_6, a Moore-Penrose property of a full-column-rank L.
    Regulator<8> current(Combination::Current);
    current.update(L, Ls);
    EXPECT_TRUE(matrices_near(current.C() * L, Matrix6::Identity(), 1e-10));
  }
}

TEST(ControlLaw, IdentityIsCEqualsIAndTheInverseOfLhatInTheLaw) {
  auto rng = seeded_rng(2);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    // k = 6 from three points in general position, or a pose feature [6.71].
    const MatrixX L = trial % 2 ? MatrixX(project(random_points(rng, 3), test::random_viewing_pose(rng)).L)
                                : MatrixX(desired_translation_theta_u_feature(test::random_viewing_pose(rng)).L);
    Vector6 err, rate;
    for (int i = 0; i < 6; ++i) err(i) = n(rng), rate(i) = n(rng);
    Regulator<6> reg(Combination::Identity);
    ASSERT_TRUE(reg.update(L, MatrixX::Zero(6, 6)));  // L* is not read
    EXPECT_TRUE(matrices_near(reg.C(), Matrix6::Identity(), 0.0));
    const Matrix6 L_inv = Eigen::FullPivLU<Matrix6>(Matrix6(L)).inverse();
    EXPECT_LT(relative_difference(reg.control_matrix(), L_inv), 1e-10);
    // [6.67]: v = -lambda L^-1 e (- L^-1 de/dt_hat).
    const Vector6 v_expected = -kLambda * L_inv * err - L_inv * rate;
    EXPECT_LT((reg.velocity(kLambda, err, rate) - v_expected).norm(), 1e-10 * v_expected.norm());
  }
}

TEST(ControlLaw, WideTaskUsesTheMinimumNormPseudoInverse) {
  // k = 4 < 6 (two points): C = L+ with L C = I_4; required rank 4.
  auto rng = seeded_rng(3);
  const std::vector<Vector3> pts = random_points(rng, 2);
  const MatrixX L = project(pts, test::random_viewing_pose(rng)).L;
  Regulator<Eigen::Dynamic, 32> reg(Combination::Current, 4);
  ASSERT_TRUE(reg.update(L, L));
  EXPECT_EQ(reg.rank(), 4);
  EXPECT_EQ(reg.required_rank(), 4);
  EXPECT_LT(relative_difference(reg.C(), reference_pinv(L)), 1e-10);
  EXPECT_TRUE(matrices_near(L * reg.C(), MatrixX::Identity(4, 4), 1e-10));
}

// -------------------------------------------------------------- fast path --

// The fixed-size regulator (QR path of pseudo_inverse_tall) equals the SVD
// pseudo-inverse, and the bounded and dynamic variants agree with it.
template <int K>
void expect_fast_path_matches_svd(unsigned stream) {
  auto rng = seeded_rng(stream);
  std::normal_distribution<double> n(0.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    MatrixX L(K, 6);
    if (trial % 2) {
      for (int i = 0; i < K; ++i)
        for (int j = 0; j < 6; ++j) L(i, j) = n(rng);
    } else {
      L = project(random_points(rng, K / 2), test::random_viewing_pose(rng)).L;
    }
    const MatrixX svd_pinv = pseudo_inverse(L);
    Regulator<K> fixed(Combination::Current);
    Regulator<Eigen::Dynamic, 32> bounded(Combination::Current, K);
    Regulator<Eigen::Dynamic> dynamic(Combination::Current, K);
    ASSERT_TRUE(fixed.update(L, L));
    ASSERT_TRUE(bounded.update(L, L));
    ASSERT_TRUE(dynamic.update(L, L));
    const double d = relative_difference(fixed.C(), svd_pinv);
    worst = std::max(worst, d);
    EXPECT_LT(d, 1e-10) << "trial " << trial << ", condition number " << condition_number(L);
    EXPECT_LT(relative_difference(bounded.C(), svd_pinv), 1e-10);
    EXPECT_LT(relative_difference(dynamic.C(), svd_pinv), 1e-10);
    EXPECT_LT(relative_difference(fixed.C(), reference_pinv(L)), 1e-10);
  }
  ::testing::Test::RecordProperty("worst_relative_difference_" + std::to_string(K), std::to_string(worst));
}

TEST(ControlLawFastPath, EqualsSvdOn50Random8x6) { expect_fast_path_matches_svd<8>(4); }
TEST(ControlLawFastPath, EqualsSvdOn50Random12x6) { expect_fast_path_matches_svd<12>(5); }

// ------------------------------------------------------------- singular --

TEST(ControlLawSingular, ThreeAlignedPointsAreFlaggedForEveryChoice) {
  // Points on one 3-D line: the rotation about that line moves none of them,
  // so L has rank <= 5 (the points are aligned in the image, section 6.3.2.1.1).
  const Pose cMo = Pose::Identity();
  const std::vector<Vector3> aligned = {Vector3(-0.1, 0.05, 1.0), Vector3(0.0, 0.05, 1.1), Vector3(0.1, 0.05, 1.2)};
  const MatrixX L = project(aligned, cMo).L;
  ASSERT_LT(rank(L), 6);
  for (Combination c : kAll) {
    SCOPED_TRACE(combination_name(c));
    Regulator<6> reg(c);
    EXPECT_FALSE(reg.update(L, L));
    EXPECT_TRUE(reg.singular());
    EXPECT_EQ(reg.rank(), rank(L));
    const std::string msg = reg.singularity_message();
    EXPECT_NE(msg.find("rank " + std::to_string(reg.rank()) + " < 6"), std::string::npos) << msg;
    EXPECT_NE(msg.find(combination_name(c)), std::string::npos) << msg;
  }
  // Four aligned points (k = 8): still rank 5 < 6.
  std::vector<Vector3> four = aligned;
  four.emplace_back(0.2, 0.05, 1.3);
  Regulator<8> reg8(Combination::Current);
  EXPECT_FALSE(reg8.update(project(four, cMo).L, project(four, cMo).L));
  EXPECT_LT(reg8.rank(), 6);
}

TEST(ControlLawSingular, OnlyTheMatrixTheLawUsesCounts) {
  const std::vector<Vector3> aligned = {Vector3(-0.1, 0.05, 1.0), Vector3(0.0, 0.05, 1.1), Vector3(0.1, 0.05, 1.2)};
  const std::vector<Vector3> triangle = {Vector3(-0.1, -0.1, 1.0), Vector3(0.1, -0.05, 1.1), Vector3(0.0, 0.1, 0.9)};
  const MatrixX L_bad = project(aligned, Pose::Identity()).L;
  const MatrixX L_good = project(triangle, Pose::Identity()).L;
  ASSERT_EQ(rank(L_good), 6);
  Regulator<6> desired(Combination::Desired), current(Combination::Current);
  EXPECT_TRUE(desired.update(L_bad, L_good));   // [6.77] reads L* only
  EXPECT_FALSE(desired.update(L_good, L_bad));
  EXPECT_TRUE(current.update(L_good, L_bad));
  EXPECT_FALSE(current.update(L_bad, L_good));
  for (Combination c : kAll) {
    Regulator<6> reg(c);
    EXPECT_TRUE(reg.update(L_good, L_good)) << combination_name(c);
  }
}

// ---------------------------------------------------------- input checks --

TEST(ControlLawChecks, IdentityIsRefusedUnlessKIs6) {
  for (int k : {2, 4, 8, 12}) {
    try {
      Regulator<Eigen::Dynamic> reg(Combination::Identity, k);
      ADD_FAILURE() << "accepted k = " << k;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("k = " + std::to_string(k)), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(Regulator<8>(Combination::Identity), std::invalid_argument);
  EXPECT_THROW(combination_matrix(Combination::Identity, MatrixX::Ones(8, 6), MatrixX::Ones(8, 6)),
               std::invalid_argument);
  EXPECT_NO_THROW(Regulator<Eigen::Dynamic>(Combination::Identity, 6));
}

TEST(ControlLawChecks, BadSizesValuesAndOrderAreRefused) {
  const MatrixX L = project(square(), standard_start()).L;
  EXPECT_THROW(Regulator<Eigen::Dynamic>(Combination::Mean, 0), std::invalid_argument);
  EXPECT_THROW((Regulator<Eigen::Dynamic, 32>(Combination::Mean, 33)), std::invalid_argument);
  Regulator<Eigen::Dynamic> reg(Combination::Mean, 8);
  EXPECT_THROW(reg.velocity(kLambda, VectorX::Zero(8)), std::logic_error);  // before update()
  EXPECT_THROW(reg.update(L.topRows(6), L), std::invalid_argument);
  EXPECT_THROW(reg.update(L, L.topRows(6)), std::invalid_argument);
  MatrixX L_nan = L;
  L_nan(3, 2) = std::nan("");
  EXPECT_THROW(reg.update(L, L_nan), std::invalid_argument);
  ASSERT_TRUE(reg.update(L, L));
  EXPECT_THROW(reg.velocity(kLambda, VectorX::Zero(6)), std::invalid_argument);
  EXPECT_THROW(reg.velocity(-0.1, VectorX::Zero(8)), std::invalid_argument);
  EXPECT_THROW(reg.velocity(kLambda, VectorX::Zero(8), VectorX::Zero(7)), std::invalid_argument);
  EXPECT_THROW(estimate_error_rate(VectorX::Zero(8), VectorX::Zero(8), 0.0, L, Vector6::Zero()),
               std::invalid_argument);
  EXPECT_THROW(estimate_error_rate(VectorX::Zero(8), VectorX::Zero(6), kDt, L, Vector6::Zero()),
               std::invalid_argument);
}

// ---------------------------------------------------------- closed loops --

struct Trajectory {
  std::vector<double> error_norm;  // |s - s*| at each iteration
  Pose cMo;                        // the last pose
};

// The 4-point IBVS of the chapter's figures with exact projection and L at
// the true depths. The camera moves by wMc <- wMc exp(v dt), so the object
// seen from it by cMo <- exp(v dt)^-1 cMo; the object itself by
// wMo <- wMo exp(oV dt) (constant twist in its own frame).
// Stops when |s - s*| < stop_norm (never for a negative one).
Trajectory run_ibvs(Combination c, int max_iterations, Pose cMo, const Vector6& oV = Vector6::Zero(),
                    bool feedforward = false, double stop_norm = 1e-6) {
  const std::vector<Vector3> pts = square();
  const FeatureX desired = project(pts, standard_desired());
  Regulator<8> reg(c);
  Trajectory out;
  Vector8 err_prev = Vector8::Zero();
  InteractionMatrix<8> L_prev = InteractionMatrix<8>::Zero();
  Vector6 v = Vector6::Zero();
  for (int it = 0; it < max_iterations; ++it) {
    const FeatureX f = project(pts, cMo);
    const Vector8 err = f.s - desired.s;
    out.error_norm.push_back(err.norm());
    if (err.norm() < stop_norm) break;
    EXPECT_TRUE(reg.update(f.L, desired.L)) << "iteration " << it;
    Vector8 rate = Vector8::Zero();
    if (feedforward && it > 0) rate = estimate_error_rate(err, err_prev, kDt, 0.5 * (L_prev + f.L), v);
    v = reg.velocity(kLambda, err, rate);
    err_prev = err;
    L_prev = f.L;
    cMo = se3_exp(-kDt * v) * cMo * se3_exp(kDt * oV);
  }
  out.cMo = cMo;
  return out;
}

double rotation_error_deg(const Pose& a, const Pose& b) {
  return theta_u_from_rotation(a.linear().transpose() * b.linear()).norm() / kDeg;
}

TEST(ControlLawClosedLoop, StandardSquareConvergesForCurrentDesiredAndMean) {
  for (Combination c : {Combination::Current, Combination::Desired, Combination::Mean}) {
    SCOPED_TRACE(combination_name(c));
    const Trajectory t = run_ibvs(c, 3000, standard_start());
    ASSERT_LT(t.error_norm.back(), 1e-6) << "after " << t.error_norm.size() << " iterations";
    // Near the goal e decays as (1 - lambda dt) per iteration [6.60]: a few
    // hundred iterations, not the cap.
    EXPECT_LT(t.error_norm.size(), 1500u);
    EXPECT_LT((t.cMo.translation() - standard_desired().translation()).norm(), 1e-5);
    EXPECT_LT(rotation_error_deg(t.cMo, standard_desired()), 1e-3);
    RecordProperty(std::string("iterations_") + combination_name(c), static_cast<int>(t.error_norm.size()));
    if (c == Combination::Current) {
      // d|e|^2/dt = -2 lambda e^T L L+ e <= 0 [6.84]: |e| never grows.
      for (std::size_t i = 1; i < t.error_norm.size(); ++i)
        ASSERT_LE(t.error_norm[i], t.error_norm[i - 1] * (1.0 + 1e-12)) << "iteration " << i;
    }
  }
}

TEST(ControlLawClosedLoop, TransposeLawDecreasesTheErrorMonotonically) {
  // The gradient law v = -lambda L^T e: d|e|^2/dt = -2 lambda |L^T e|^2 <= 0.
  const Trajectory t = run_ibvs(Combination::Transpose, 400, standard_start());
  for (std::size_t i = 1; i < t.error_norm.size(); ++i)
    ASSERT_LE(t.error_norm[i], t.error_norm[i - 1] * (1.0 + 1e-12)) << "iteration " << i;
  EXPECT_LT(t.error_norm.back(), 0.5 * t.error_norm.front());
}

TEST(ControlLawClosedLoop, IdentityOnPoseFeaturesDecaysExponentially) {
  // s = (c*_t_c, thetaU of c*Rc) [6.71], s* = 0, C = I: e_dot = L v = -lambda e
  // exactly, so e(t) = e(0) exp(-lambda t) along a straight line [6.67], [6.69].
  Pose cMo = standard_start();
  const Pose cdMo = standard_desired();
  Regulator<6> reg(Combination::Identity);
  Vector6 e0 = Vector6::Zero();
  for (int it = 0; it <= 300; ++it) {
    const Feature<6> f = desired_translation_theta_u_feature(cdMo * inverse(cMo));
    if (it == 0) e0 = f.s;
    // Each iteration is one Euler step of e_dot = -lambda e: |e_n| = (1 - lambda dt)^n |e_0|,
    // up to the second-order terms of the motion exp(v dt) (seen: 1.2e-6 relative,
    // direction within 1.9e-3).
    const double expected = e0.norm() * std::pow(1.0 - kLambda * kDt, it);
    EXPECT_NEAR(f.s.norm() / expected, 1.0, 1e-5) << "iteration " << it;
    EXPECT_LT((f.s.normalized() - e0.normalized()).norm(), 5e-3) << "iteration " << it;
    ASSERT_TRUE(reg.update(f.L, f.L));
    cMo = move_camera(cMo, reg.velocity(kLambda, f.s), kDt);
  }
}

// ----------------------------------------------------------- feed-forward --

TEST(ControlLawFeedForward, EstimateTendsToTheTruePartialDerivative) {
  // A target moving with a known constant twist oV (its own frame), a camera
  // moving with v: the estimate [6.102] from two successive measurements must
  // approach the true partial ds/dt (camera frozen) to first order in dt.
  const std::vector<Vector3> pts = square();
  const Pose cMo0 = standard_start();
  Vector6 oV, v;
  oV << 0.05, -0.03, 0.02, 0.1, -0.05, 0.2;
  v << -0.04, 0.06, 0.05, -0.2, 0.15, 0.3;
  const double h = 1e-6;
  const VectorX true_rate =
      (project(pts, cMo0 * se3_exp(h * oV)).s - project(pts, cMo0 * se3_exp(-h * oV)).s) / (2.0 * h);
  const FeatureX f0 = project(pts, cMo0);
  double previous = 0.0;
  for (double dt : {0.04, 0.02, 0.01, 0.005}) {
    const FeatureX f1 = project(pts, se3_exp(-dt * v) * cMo0 * se3_exp(dt * oV));
    const VectorX rate = estimate_error_rate(f1.s, f0.s, dt, f0.L, v);
    const double err = (rate - true_rate).norm();
    // Without the camera's part L v, the raw difference is far off.
    const double raw = ((f1.s - f0.s) / dt - true_rate).norm();
    EXPECT_GT(raw, 10.0 * err) << "dt " << dt;
    if (previous > 0.0) {
      EXPECT_NEAR(err / previous, 0.5, 0.1) << "dt " << dt;  // O(dt)
    }
    previous = err;
  }
  EXPECT_LT(previous, 0.01 * true_rate.norm());
}

TEST(ControlLawFeedForward, RemovesTheTrackingErrorOfAMovingTarget) {
  // Without the feed-forward, a target at constant velocity leaves a drag
  // error |e| ~ |ds/dt| / lambda [6.65]; with it the error goes to ~0.
  Vector6 oV;
  oV << 0.01, 0.005, 0.0, 0.0, 0.0, 0.02;
  const Trajectory plain = run_ibvs(Combination::Current, 400, standard_desired(), oV, false, -1.0);
  const Trajectory fed = run_ibvs(Combination::Current, 400, standard_desired(), oV, true, -1.0);
  ASSERT_EQ(plain.error_norm.size(), 400u);
  ASSERT_EQ(fed.error_norm.size(), 400u);
  // Drag error of the plain law: ds/dt at the desired pose over lambda.
  const std::vector<Vector3> pts = square();
  const double h = 1e-6;
  const VectorX rate = (project(pts, standard_desired() * se3_exp(h * oV)).s -
                        project(pts, standard_desired() * se3_exp(-h * oV)).s) /
                       (2.0 * h);
  EXPECT_NEAR(plain.error_norm.back(), rate.norm() / kLambda, 0.02 * rate.norm() / kLambda);
  EXPECT_LT(fed.error_norm.back(), 1e-4 * plain.error_norm.back());
}

}  // namespace
}  // namespace servosim
