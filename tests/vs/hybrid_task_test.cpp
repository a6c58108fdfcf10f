#include "servosim/vs/hybrid_task.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "finite_difference.hpp"
#include "servosim/math/linalg.hpp"
#include "servosim/math/se3.hpp"
#include "servosim/math/theta_u.hpp"
#include "servosim/vs/point_feature.hpp"
#include "servosim/vs/sphere_feature.hpp"

namespace servosim {
namespace {

// --- features from exact geometry ---------------------------------------------

// s = (a, xg, yg) of a sphere of radius R centred at cX0 (camera frame).
VectorX sphere_s(const Vector3& cX0, double R) {
  const SphereImage im = sphere_image(cX0, R);
  return Eigen::Vector3d(im.a, im.xg, im.yg);
}

// s = (x1, y1, ...) of camera-frame points, x = X/Z, y = Y/Z [6.12].
VectorX points_s(const std::vector<Vector3>& cX) {
  VectorX s(2 * cX.size());
  for (std::size_t i = 0; i < cX.size(); ++i) s.segment<2>(2 * i) << cX[i].x() / cX[i].z(), cX[i].y() / cX[i].z();
  return s;
}

MatrixX points_L(const std::vector<Vector3>& cX) {
  MatrixX L(2 * cX.size(), 6);
  for (std::size_t i = 0; i < cX.size(); ++i) L.middleRows<2>(2 * i) = point_feature(cX[i]).L;
  return L;
}

std::vector<Vector3> transformed(const Pose& cMo, const std::vector<Vector3>& oX) {
  std::vector<Vector3> cX;
  for (const Vector3& p : oX) cX.push_back(cMo * p);
  return cX;
}

// A sphere centre in front of the camera, up to ~0.3 off-axis in the image.
Vector3 random_sphere_centre(std::mt19937& rng) {
  std::uniform_real_distribution<double> z(0.5, 1.2), o(-0.3, 0.3);
  const double Z = z(rng);
  return Vector3(o(rng) * Z, o(rng) * Z, Z);
}

const std::vector<Vector3> kTwoPoints = {Vector3(-0.1, 0.05, 0.0), Vector3(0.12, -0.08, 0.03)};
const std::vector<Vector3> kFourPoints = {Vector3(-0.1, -0.1, 0.0), Vector3(0.1, -0.1, 0.0),
                                          Vector3(0.1, 0.1, 0.0), Vector3(-0.1, 0.1, 0.0)};

Vector6 random_twist(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vector6 v;
  for (int i = 0; i < 6; ++i) v(i) = n(rng);
  return v;
}

// Checks P against an independent kernel basis K of L: P = K K^T, and the
// projector properties P^2 = P = P^T, L P = 0.
void expect_kernel_projector(const MatrixX& L, const HybridTask& task, double tol) {
  const MatrixX K = kernel_basis(L);
  const Matrix6 P = task.P;
  EXPECT_EQ(task.m, 6 - K.cols());
  EXPECT_LT((P * P - P).cwiseAbs().maxCoeff(), tol) << "P^2 != P";
  EXPECT_LT((P - P.transpose()).cwiseAbs().maxCoeff(), tol) << "P not symmetric";
  EXPECT_LT((L * P).cwiseAbs().maxCoeff(), tol * L.norm()) << "L P != 0";
  EXPECT_LT((P - K * K.transpose()).cwiseAbs().maxCoeff(), tol) << "P != K K^T, K = kernel_basis(L)";
}

// --- W and P -------------------------------------------------------------------

TEST(HybridTask, FullRowRankGivesWEqualToLAndTheKernelProjector) {
  auto rng = test::seeded_rng(1);
  for (int trial = 0; trial < 10; ++trial) {
    const Feature<3> f = sphere_feature(random_sphere_centre(rng), 0.05);  // k = m = 3 [6.88]
    const MatrixX L = f.L;
    const HybridTask task = hybrid_task(L);
    EXPECT_EQ(task.k, 3);
    EXPECT_EQ(task.m, 3);
    EXPECT_EQ((task.W - L).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_LT((task.W * task.W_pinv - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-10);
    expect_kernel_projector(L, task, 1e-10);
    EXPECT_TRUE(hybrid_combination(task, L).isIdentity(0.0));
  }
  // Two points: k = m = 4, a 2-D kernel.
  for (int trial = 0; trial < 10; ++trial) {
    const MatrixX L = points_L(transformed(test::random_viewing_pose(rng), kTwoPoints));
    const HybridTask task = hybrid_task(L);
    EXPECT_EQ(task.m, 4);
    expect_kernel_projector(L, task, 1e-10);
  }
}

TEST(HybridTask, RankDeficientLGivesOrthonormalRowsSpanningItsRowSpace) {
  auto rng = test::seeded_rng(2);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    // Redundant features: (a, xg, yg) and two fixed combinations of them; k = 5, rank 3.
    const MatrixX L3 = sphere_feature(random_sphere_centre(rng), 0.05).L;
    MatrixX M(2, 3);
    for (int i = 0; i < 6; ++i) M(i / 3, i % 3) = n(rng);
    MatrixX L(5, 6);
    L << L3, M * L3;
    const HybridTask task = hybrid_task(L);
    EXPECT_EQ(task.k, 5);
    ASSERT_EQ(task.m, 3);
    ASSERT_EQ(task.W.rows(), 3);
    EXPECT_LT((task.W * task.W.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_TRUE(same_subspace(kernel_basis(task.W), kernel_basis(L3), 1e-9));
    EXPECT_LT((task.W_pinv - pseudo_inverse(task.W)).cwiseAbs().maxCoeff(), 1e-12);
    expect_kernel_projector(L, task, 1e-10);

    // C = W L+ [6.98] is m x k of rank m, and C L = W: e1 = C (s - s*) moves as W v.
    const MatrixX C = hybrid_combination(task, L);
    ASSERT_EQ(C.rows(), 3);
    ASSERT_EQ(C.cols(), 5);
    EXPECT_EQ(rank(C), 3);
    EXPECT_LT((C * L - task.W).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(HybridTask, RankSixGivesAZeroProjector) {
  auto rng = test::seeded_rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    const Pose cMo = test::random_viewing_pose(rng);
    // Four points: k = 8 > m = 6, W = I6, C = L+ and e = L+ (s - s*) as in [6.77].
    const MatrixX L = points_L(transformed(cMo, kFourPoints));
    const HybridTask task = hybrid_task(L);
    EXPECT_EQ(task.m, 6);
    EXPECT_TRUE(task.W.isIdentity(0.0));
    EXPECT_EQ(task.P.cwiseAbs().maxCoeff(), 0.0);
    const MatrixX C = hybrid_combination(task, L);
    EXPECT_LT((C - pseudo_inverse(L)).cwiseAbs().maxCoeff(), 1e-12);
    const VectorX e = VectorX::Constant(8, 0.01);
    const Vector6 v = hybrid_velocity(task, C * e, constant_velocity_secondary(random_twist(rng)), 0.7);
    EXPECT_LT((v - (-0.7 * pseudo_inverse(L) * e)).norm(), 1e-12) << "the secondary task must have no effect";

    // Three points: k = m = 6, W = L.
    const std::vector<Vector3> three(kFourPoints.begin(), kFourPoints.begin() + 3);
    const MatrixX L6 = points_L(transformed(cMo, three));
    const HybridTask t6 = hybrid_task(L6);
    EXPECT_EQ(t6.m, 6);
    EXPECT_LT(t6.P.cwiseAbs().maxCoeff(), 1e-10);
  }
}

TEST(HybridTask, ProjectionOfARotationOntoThePivotBallKernelMatchesTheClosedForm) {
  // Centred sphere, X0 = (0, 0, Z0): Ker L = {(X0 x w, w)} = range B, B = [[X0]x; I3]
  // (the camera rotates about the sphere's centre), so the orthogonal projection
  // of v2 = (0, w) is B (B^T B)^-1 w with B^T B = I3 + [X0]x^T [X0]x.
  const double Z0 = 0.6;
  const Vector3 X0(0.0, 0.0, Z0);
  const HybridTask task = hybrid_task(sphere_feature(X0, 0.1).L);
  Eigen::Matrix<double, 6, 3> B;
  B << skew(X0), Matrix3::Identity();
  const Matrix3 BtB = Matrix3::Identity() + skew(X0).transpose() * skew(X0);
  const Vector3 w(0.2, -0.3, 0.5);
  Vector6 v2;
  v2 << Vector3::Zero(), w;
  const Vector6 expected = B * BtB.inverse() * w;
  EXPECT_LT((task.P * v2 - expected).norm(), 1e-9) << (task.P * v2).transpose() << "\n" << expected.transpose();
  // The rotation about the optical axis passes unchanged; wx, wy bring translations vy, vx (Fig. 6.21f).
  EXPECT_NEAR((task.P * v2)(5), w.z(), 1e-9);
  EXPECT_NEAR((task.P * v2)(0), -Z0 * w.y() / (1.0 + Z0 * Z0), 1e-9);
  EXPECT_NEAR((task.P * v2)(1), Z0 * w.x() / (1.0 + Z0 * Z0), 1e-9);
}

// --- the secondary motion and the primary features -----------------------------------

// |s(camera moved by h u) - s| for the true features, at h and h/2.
template <typename S>
std::pair<double, double> feature_change(S&& s_of_pose, const Pose& cMo, const Vector6& u, double h) {
  const VectorX s0 = s_of_pose(cMo);
  return {(s_of_pose(test::move_camera(cMo, u, h)) - s0).norm(),
          (s_of_pose(test::move_camera(cMo, u, h / 2)) - s0).norm()};
}

TEST(HybridTask, SecondaryMotionLeavesThePrimaryFeaturesUnchangedToFirstOrder) {
  auto rng = test::seeded_rng(4);
  const double h = 1e-3;
  for (int trial = 0; trial < 10; ++trial) {
    const Vector3 oX0(0.02, -0.03, 0.0);
    const double R = 0.05;
    const Pose cMo = test::random_viewing_pose(rng, 0.6, 1.2, 0.3, 0.1);
    auto sphere_of_pose = [&](const Pose& c) { return sphere_s(c * oX0, R); };
    auto points_of_pose = [&](const Pose& c) { return points_s(transformed(c, kTwoPoints)); };

    const struct {
      const char* name;
      std::function<VectorX(const Pose&)> s;
      MatrixX L;
      bool exact;
    } cases[] = {{"sphere", sphere_of_pose, MatrixX(sphere_feature(cMo * oX0, R).L), true},
                 {"two points", points_of_pose, points_L(transformed(cMo, kTwoPoints)), false}};
    for (const auto& c : cases) {
      const HybridTask task = hybrid_task(c.L);
      const Vector6 v2 = random_twist(rng);
      const Vector6 u = task.P * v2;
      ASSERT_GT(u.norm(), 0.1 * v2.norm()) << c.name;
      EXPECT_LT((c.L * u).norm(), 1e-12 * c.L.norm() * u.norm()) << c.name << ": L_s P v2 != 0";

      // Along v2 the true features change as h (halving h halves the change); along
      // P v2 as h^2 (halving h quarters it) for the points. For the sphere Ker L_s is
      // the rotations about its centre, a subgroup: its image does not change at all.
      const auto [dp, dp_half] = feature_change(c.s, cMo, u, h);
      const auto [dv, dv_half] = feature_change(c.s, cMo, v2, h);
      EXPECT_NEAR(dv / dv_half, 2.0, 0.05) << c.name << ": |ds| along v2 = " << dv;
      if (c.exact) {
        EXPECT_LT(dp, 1e-12 * dv) << c.name << ": |ds| along P v2 = " << dp;
      } else {
        EXPECT_NEAR(dp / dp_half, 4.0, 0.2) << c.name << ": |ds| along P v2 = " << dp;
      }
      EXPECT_LT(dp, 1e-2 * dv) << c.name;
    }
  }
}

// --- closed loops --------------------------------------------------------------------

struct LoopResult {
  std::vector<double> t, e1_norm, s_err_norm;  // per iteration
  Vector6 v_last = Vector6::Zero();
  Matrix6 P_last = Matrix6::Zero();
  MatrixX L_last;
  Vector3 cX0_last = Vector3::Zero();
  double rotation_after_convergence = 0.0;  // rad turned while |e1| < 1e-6
  std::vector<double> secondary_cost;       // h_s = 1/2 |s2|^2 per iteration
};

enum class Redundancy { None, Stacked };

// Camera wMc <- wMc se3_exp(v dt) around a static sphere of radius R at
// wX0 (and an optional secondary point wX2). s* = the sphere centred at depth Z_star.
LoopResult run_sphere_loop(const Pose& wMc0, const Vector3& wX0, double R, double Z_star, double lambda,
                           double dt, int iterations, const std::function<SecondaryTask(const Pose&)>& secondary,
                           Redundancy redundancy = Redundancy::None, bool desired_C = false,
                           const Vector3* wX2 = nullptr) {
  Eigen::Matrix<double, 2, 3> M;
  M << 0.7, -0.2, 1.1, 0.3, 0.5, -0.4;
  auto stack = [&](const VectorX& s3, const MatrixX& L3, VectorX& s, MatrixX& L) {
    if (redundancy == Redundancy::None) {
      s = s3;
      L = L3;
      return;
    }
    s.resize(5);
    s << s3, M * s3;
    L.resize(5, 6);
    L << L3, M * L3;
  };
  VectorX s_star;
  MatrixX L_star;
  const Feature<3> f_star = sphere_feature(Vector3(0, 0, Z_star), R);
  stack(f_star.s, f_star.L, s_star, L_star);

  LoopResult out;
  Pose wMc = wMc0;
  for (int it = 0; it < iterations; ++it) {
    const Vector3 cX0 = wMc.inverse() * wX0;
    const Feature<3> f = sphere_feature(cX0, R);
    VectorX s;
    MatrixX L;
    stack(f.s, f.L, s, L);
    const HybridTask task = hybrid_task(L);
    const MatrixX C = hybrid_combination(task, desired_C ? L_star : L);
    const VectorX e1 = C * (s - s_star);  // [6.90]
    const Vector6 v = hybrid_velocity(task, e1, secondary(wMc), lambda);
    out.t.push_back(it * dt);
    out.e1_norm.push_back(e1.norm());
    out.s_err_norm.push_back((s - s_star).norm());
    if (wX2) {
      const Vector3 cX2 = wMc.inverse() * *wX2;
      out.secondary_cost.push_back(0.5 * (cX2.head<2>() / cX2.z()).squaredNorm());
    }
    out.v_last = v;
    out.P_last = task.P;
    out.L_last = L;
    out.cX0_last = cX0;
    if (e1.norm() < 1e-6) out.rotation_after_convergence += v.tail<3>().norm() * dt;
    wMc = wMc * se3_exp(v * dt);
  }
  return out;
}

Pose initial_camera() {
  // The sphere (at the world origin) is seen off-centre, 0.9 m away, with a tilted camera.
  Pose wMc = Pose::Identity();
  wMc.linear() = rotation_from_theta_u(Vector3(0.15, -0.2, 0.1));
  wMc.translation() = wMc.linear() * Vector3(-0.12, 0.08, -0.9);
  return wMc;
}

TEST(HybridTask, ClosedLoopRegulatesE1ThenMovesAtTheProjectedSecondaryVelocity) {
  // Fig. 6.21: positioning with respect to a sphere, then a motion at constant
  // rotation speeds around it. W and C are recomputed at each iteration.
  const double lambda = 1.0, R = 0.05, Z_star = 0.5, duration = 24.0;
  Vector6 v2;
  v2 << 0.0, 0.0, 0.0, 0.1, -0.15, 0.2;
  const Vector3 wX0 = Vector3::Zero();
  for (const double dt : {0.04, 0.01}) {
    const int iterations = static_cast<int>(std::lround(duration / dt));
    for (const Redundancy redundancy : {Redundancy::None, Redundancy::Stacked}) {
      for (const bool desired_C : {false, true}) {
        if (redundancy == Redundancy::None && desired_C) continue;  // C = I_m when k = m
        SCOPED_TRACE(std::string(redundancy == Redundancy::None ? "k = m = 3, C = I"
                                 : desired_C                    ? "k = 5, C = W L*+"
                                                                : "k = 5, C = W L+") +
                     ", dt = " + std::to_string(dt));
        const LoopResult r = run_sphere_loop(initial_camera(), wX0, R, Z_star, lambda, dt, iterations,
                                             [&](const Pose&) { return constant_velocity_secondary(v2); },
                                             redundancy, desired_C);
        const double e0 = r.e1_norm.front();
        ASSERT_GT(e0, 0.05);
        if (!desired_C) {
          // Exact L-hat, C and W from the current L: s_dot = L v = -lambda (s - s*),
          // the secondary motion notwithstanding (Fig. 6.21e). The loop's explicit
          // step adds an O(lambda dt) relative drift to (1 - lambda dt)^k ~ exp(-lambda t)
          // (3.5 % at dt = 0.04, 0.9 % at 0.01 over 5 s).
          const double s0 = r.s_err_norm.front();
          const std::size_t stride = static_cast<std::size_t>(std::lround(1.0 / dt));
          for (std::size_t i = 0; i < r.t.size() && r.t[i] <= 5.0; i += stride) {
            const double expected = s0 * std::pow(1.0 - lambda * dt, static_cast<double>(i));
            EXPECT_NEAR(r.s_err_norm[i] / expected, 1.0, lambda * dt) << "t = " << r.t[i];
          }
        }
        EXPECT_LT(r.e1_norm.back(), 1e-8 * e0);
        // After convergence the sphere's image stays centred at s* while the camera turns about it.
        EXPECT_GT(r.rotation_after_convergence, 0.5);
        EXPECT_LT(r.cX0_last.head<2>().norm(), 1e-8);
        EXPECT_NEAR(r.cX0_last.z(), Z_star, 1e-8);
        // ... at the secondary velocity projected onto Ker L_s (Fig. 6.21f).
        const Vector6 projected = r.P_last * v2;
        EXPECT_LT((r.v_last - projected).norm(), 1e-8 * v2.norm());
        EXPECT_LT((r.L_last * r.v_last).norm(), 1e-8);
        EXPECT_NEAR(r.v_last(5), v2(5), 1e-8);       // w_z is not involved in the convergence
        EXPECT_GT(r.v_last.head<2>().norm(), 0.02);  // v_x, v_y compensate w_y, w_x
      }
    }
  }
}

TEST(HybridTask, CentringSecondaryIsTheGradientOfTheCost) {
  // e2 = beta L2^T s2 against the numerical gradient of h_s = beta/2 |s2|^2
  // under camera twists.
  auto rng = test::seeded_rng(5);
  const double beta = 0.8;
  for (int trial = 0; trial < 10; ++trial) {
    const Pose cMo = test::random_viewing_pose(rng);
    const Vector3 oX(0.07, -0.04, 0.02);
    auto h_s = [&](const Pose& c) { return 0.5 * beta * points_s({c * oX}).squaredNorm(); };
    Vector6 grad;  // central differences along each twist generator
    const double h = 1e-6;
    for (int k = 0; k < 6; ++k)
      grad(k) = (h_s(test::move_camera(cMo, Vector6::Unit(k), h)) - h_s(test::move_camera(cMo, Vector6::Unit(k), -h))) /
                (2.0 * h);
    const Feature<2> f = point_feature(cMo * oX);
    const SecondaryTask sec = centring_secondary(f.s, f.L, beta);
    EXPECT_TRUE(test::matrices_near(sec.e2, grad, 1e-7));
    EXPECT_EQ(sec.de2_dt.norm(), 0.0);
  }
}

TEST(HybridTask, CentringSecondaryBringsAPointToTheImageCentreWithoutDisturbingTheSphere) {
  const double lambda = 1.0, dt = 0.04, R = 0.05, Z_star = 0.5;
  const int iterations = 1500;
  const Vector3 wX0 = Vector3::Zero();
  const Vector3 wX2 = Vector3(0.15, 0.1, 0.4);  // behind the sphere as seen from the start, off its axis
  auto centring = [&](double beta) {
    return [&wX2, beta](const Pose& wMc) {
      const Feature<2> f = point_feature(wMc.inverse() * wX2);
      return centring_secondary(f.s, f.L, beta);
    };
  };
  const LoopResult with = run_sphere_loop(initial_camera(), wX0, R, Z_star, lambda, dt, iterations, centring(2.0),
                                          Redundancy::None, false, &wX2);
  const LoopResult without = run_sphere_loop(initial_camera(), wX0, R, Z_star, lambda, dt, iterations,
                                             centring(0.0), Redundancy::None, false, &wX2);
  EXPECT_LT(with.e1_norm.back(), 1e-8);
  EXPECT_LT(without.e1_norm.back(), 1e-8);
  const double h0 = with.secondary_cost.front();
  ASSERT_GT(h0, 1e-3);
  // Without the secondary task the point stays where the primary convergence left it.
  EXPECT_GT(without.secondary_cost.back(), 0.1 * h0);
  EXPECT_LT(with.secondary_cost.back(), 1e-8);
  // After the primary task converged, the projected gradient step decreases h_s monotonically.
  int checked = 0;
  for (std::size_t i = 1; i < with.secondary_cost.size(); ++i) {
    if (with.e1_norm[i - 1] >= 1e-6) continue;
    EXPECT_LE(with.secondary_cost[i], with.secondary_cost[i - 1] + 1e-15) << i;
    ++checked;
  }
  EXPECT_GT(checked, 500);
}

// --- bad input -------------------------------------------------------------------------

TEST(HybridTask, BadInputThrowsWithAMessage) {
  EXPECT_THROW(hybrid_task(MatrixX::Zero(3, 6)), std::invalid_argument);
  EXPECT_THROW(hybrid_task(MatrixX::Zero(0, 6)), std::invalid_argument);
  EXPECT_THROW(hybrid_task(MatrixX::Ones(3, 5)), std::invalid_argument);
  MatrixX L = sphere_feature(Vector3(0.1, 0.0, 0.8), 0.05).L;
  const HybridTask task = hybrid_task(L);
  EXPECT_THROW(hybrid_combination(task, MatrixX::Ones(4, 6)), std::invalid_argument);
  EXPECT_THROW(hybrid_task_function(task, VectorX::Zero(2), Vector6::Zero()), std::invalid_argument);
  EXPECT_THROW(hybrid_velocity(task, VectorX::Zero(3), SecondaryTask{}, -1.0), std::invalid_argument);
  EXPECT_THROW(centring_secondary(VectorX(), MatrixX(0, 6), 1.0), std::invalid_argument);
  EXPECT_THROW(centring_secondary(VectorX::Zero(2), MatrixX::Zero(3, 6), 1.0), std::invalid_argument);
  EXPECT_THROW(centring_secondary(VectorX::Zero(2), MatrixX::Zero(2, 6), -1.0), std::invalid_argument);
  L(1, 2) = std::nan("");
  try {
    hybrid_task(L);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("L_hat(1,2)"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace servosim
