// Fig. 6.20's links recognised from constructed kernels: for each link, its
// free twists written in the link's own frame (axis z, centre at the origin),
// moved to a random frame and point by the twist transform [6.6] (written
// out here), and L built as rows orthogonal to them (mixed and scaled at
// random): virtual_link(L) must name the link and find its T, R and centre.
// Then the chapter's two worked examples, [6.88]-[6.89] and [6.105]-[6.106].
#include "servosim/vs/virtual_link.hpp"

#include <gtest/gtest.h>

#include <Eigen/SVD>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "finite_difference.hpp"

namespace servosim {
namespace {

Matrix3 skew(const Vector3& w) {
  Matrix3 S;
  S << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return S;
}

// aVb of [6.6], independently of engine/math.
Matrix6 V_of(const Matrix3& R, const Vector3& t) {
  Matrix6 V = Matrix6::Zero();
  V.topLeftCorner<3, 3>() = R;
  V.topRightCorner<3, 3>() = skew(t) * R;
  V.bottomRightCorner<3, 3>() = R;
  return V;
}

Vector6 tw(double vx, double vy, double vz, double wx, double wy, double wz) {
  Vector6 x;
  x << vx, vy, vz, wx, wy, wz;
  return x;
}

// Rows spanning the orthogonal complement of span(B), mixed by a random
// invertible matrix and scaled: a matrix whose kernel is exactly span(B).
MatrixX constraints_for(const MatrixX& B, std::mt19937& rng) {
  const int N = static_cast<int>(B.cols());
  MatrixX C;
  if (N == 0) {
    C = MatrixX::Identity(6, 6);
  } else {
    const Eigen::JacobiSVD<MatrixX> svd(B.transpose(), Eigen::ComputeFullV);
    C = svd.matrixV().rightCols(6 - N).transpose();
  }
  std::uniform_real_distribution<double> u(-1.0, 1.0), scale(0.1, 10.0);
  MatrixX mix = MatrixX::Identity(C.rows(), C.rows());
  for (Eigen::Index i = 0; i < mix.size(); ++i) mix.data()[i] += 0.3 * u(rng);
  MatrixX L = mix * C;
  for (Eigen::Index r = 0; r < L.rows(); ++r) L.row(r) *= scale(rng);
  return L;
}

struct Case {
  std::string what;
  std::vector<Vector6> twists;  // in the link frame, at its origin (the rotations' centre)
  int N, T, R;
  LinkName name;
};

std::vector<Case> cases() {
  const Vector6 tx = tw(1, 0, 0, 0, 0, 0), ty = tw(0, 1, 0, 0, 0, 0), tz = tw(0, 0, 1, 0, 0, 0);
  const Vector6 rx = tw(0, 0, 0, 1, 0, 0), ry = tw(0, 0, 0, 0, 1, 0), rz = tw(0, 0, 0, 0, 0, 1);
  return {
      {"rigid", {}, 0, 0, 0, LinkName::Rigid},
      {"prismatic", {tz}, 1, 1, 0, LinkName::Prismatic},
      {"rotoid", {rz}, 1, 0, 1, LinkName::Rotoid},
      {"sliding pivot", {tz, rz}, 2, 1, 1, LinkName::SlidingPivot},
      {"planar rest", {tx, ty, rz}, 3, 2, 1, LinkName::PlanarRest},
      {"pivot ball", {rx, ry, rz}, 3, 0, 3, LinkName::PivotBall},
      {"rectilinear", {tx, ty, rz, rx}, 4, 2, 2, LinkName::Rectilinear},
      {"annulate linear", {tz, rx, ry, rz}, 4, 1, 3, LinkName::AnnulateLinear},
      {"punctual", {tx, ty, rx, ry, rz}, 5, 2, 3, LinkName::Punctual},
      // Not links of Fig. 6.20:
      {"helical screw, pitch 0.1 m/rad", {tw(0, 0, 0.1, 0, 0, 1)}, 1, 0, 1, LinkName::None},
      {"T = 2, R = 1, the axis in the translations' plane", {tx, ty, rx}, 3, 2, 1, LinkName::None},
      {"sliding pivot with the translation across the axis", {tx, rz}, 2, 1, 1, LinkName::None},
      {"three translations", {tx, ty, tz}, 3, 3, 0, LinkName::None},
      {"rectilinear with no axis normal to the plane", {tx, ty, rx, ry}, 4, 2, 2, LinkName::None},
      {"punctual whose wrench has a pitch", {tx, ty, rx, ry, tw(0, 0, 0.2, 0, 0, 1)}, 5, 2, 3, LinkName::None},
      {"free", {tx, ty, tz, rx, ry, rz}, 6, 3, 3, LinkName::None},
  };
}

TEST(VirtualLink, EveryLinkOfFigure620FromAConstructedKernelAtARandomPointAndFrame) {
  auto rng = test::seeded_rng(620);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (const Case& c : cases()) {
    for (int trial = 0; trial < 5; ++trial) {
      // The link frame seen from the frame F of the twists: F M link = (R, t);
      // the rotations' centre is at t in F, the axis along R z.
      const Matrix3 R = test::random_rotation(rng);
      const Vector3 t(u(rng), u(rng), u(rng));
      const Matrix6 FVl = V_of(R, t);
      MatrixX B(6, static_cast<Eigen::Index>(c.twists.size()));
      for (std::size_t j = 0; j < c.twists.size(); ++j) B.col(static_cast<Eigen::Index>(j)) = FVl * c.twists[j];
      const MatrixX L = constraints_for(B, rng);
      const VirtualLink link = virtual_link(L);
      SCOPED_TRACE(c.what + ", trial " + std::to_string(trial));
      EXPECT_EQ(link.N, c.N);
      EXPECT_EQ(link.T, c.T);
      EXPECT_EQ(link.R, c.R);
      EXPECT_EQ(link.name, c.name) << link_name(link.name) << ": " << link.reason;
      EXPECT_EQ(link.reason.empty(), c.name != LinkName::None) << link.reason;
      EXPECT_STREQ(link_name(link.name), c.name == LinkName::None ? "none of these" : c.what.c_str());
      // The kernel found is span(B); its translations have omega = 0, its rotations at P v = 0.
      EXPECT_TRUE(same_subspace(link.kernel, B, 1e-8));
      EXPECT_LT(link.translations.bottomRows(3).norm(), 1e-8);
      EXPECT_LT(link.rotations.topRows(3).norm(), 1e-8);
      EXPECT_EQ(link.translations.cols(), c.T);
      if (c.name == LinkName::None || c.R == 0) continue;
      // The common point: Q - P, with P the origin of F. For a single axis
      // (along R z through t) Q may be anywhere on it; for R = 3, modulo the
      // free translations, anywhere along them; else Q = t.
      ASSERT_TRUE(link.has_centre);
      const Vector3 d = link.centre - t;
      if (c.name == LinkName::PlanarRest) {
        // Modulo the plane's translations, every axis normal to it is the same rotation: any Q.
      } else if (c.R == 1) {
        EXPECT_LT((d - d.dot(R.col(2)) * R.col(2)).norm(), 1e-8) << "Q is on the rotation axis";
      } else if (c.name == LinkName::PivotBall) {
        EXPECT_LT(d.norm(), 1e-8);
      } else {
        // Modulo the free translations, the centre may move: for the
        // rectilinear link along the line (x) and the plane's normal (z)
        // (a rotation about x at another height differs by a translation
        // along y); for the punctual one along the normal (z) through the
        // contact point; the annulate linear's is the point itself.
        MatrixX free(3, 0);
        if (c.name == LinkName::Rectilinear) {
          free.resize(3, 2);
          free << R.col(0), R.col(2);
        }
        if (c.name == LinkName::Punctual) free = R.col(2);
        EXPECT_LT((d - free * (free.transpose() * d)).norm(), 1e-8);
      }
    }
  }
}

TEST(VirtualLink, PivotBallOfACentredSphereExpressedAtItsCentreIsEquation689) {
  // [6.88] with Z0 = 0.5 m, R = 0.05 m: 1/Zg = Z0 / (Z0^2 - R^2), r^2 = R^2 / (Z0^2 - R^2), a = pi r^2.
  const double Z0 = 0.5, Rs = 0.05;
  const double inv_Zg = Z0 / (Z0 * Z0 - Rs * Rs), r2 = Rs * Rs / (Z0 * Z0 - Rs * Rs), a = M_PI * r2;
  MatrixX L(3, 6);
  L << 0, 0, 2 * a * inv_Zg, 0, 0, 0,  //
      -inv_Zg, 0, 0, 0, -(1 + r2), 0,  //
      0, -inv_Zg, 0, 1 + r2, 0, 0;
  // At the camera's origin: pivot ball about (0, 0, Z0), not [6.89]'s form.
  const VirtualLink at_camera = virtual_link(L);
  EXPECT_EQ(at_camera.name, LinkName::PivotBall) << at_camera.reason;
  EXPECT_LT((at_camera.centre - Vector3(0, 0, Z0)).norm(), 1e-9);
  EXPECT_GT(at_camera.kernel.topRows(3).norm(), 0.1);
  // L [I3 [X0]x; 0 I3]: the chapter's L at the centre, whose kernel is [6.89].
  const MatrixX L_centre = L * V_of(Matrix3::Identity(), Vector3(0, 0, Z0));
  MatrixX expected_centre(3, 6);
  expected_centre << 0, 0, 2 * a * inv_Zg, 0, 0, 0, -inv_Zg, 0, 0, 0, 0, 0, 0, -inv_Zg, 0, 0, 0, 0;
  EXPECT_LT((L_centre - expected_centre).norm(), 1e-12);
  const VirtualLink link = virtual_link(L_centre);
  MatrixX S689 = MatrixX::Zero(6, 3);
  S689.bottomRows(3) = Matrix3::Identity();
  EXPECT_EQ(link.name, LinkName::PivotBall);
  EXPECT_LT((echelon_basis(link.kernel) - S689).norm(), 1e-9);
  EXPECT_LT(link.centre.norm(), 1e-9);
  EXPECT_EQ(link.rotations.cols(), 3);
}

TEST(VirtualLink, FourRangefindersOnAPlaneArePlanarRestWithTheKernelOfEquation6106) {
  // [6.105]: L_Zi = (0 0 -1 -Yi Xi 0) for sensors at (Xi, Yi, 0) in R_O.
  const double X[4] = {0.04, -0.04, -0.04, 0.04}, Y[4] = {0.04, 0.04, -0.04, -0.04};
  MatrixX L(4, 6);
  for (int i = 0; i < 4; ++i) L.row(i) << 0, 0, -1, -Y[i], X[i], 0;
  const VirtualLink link = virtual_link(L);
  EXPECT_EQ(link.N, 3);
  EXPECT_EQ(link.name, LinkName::PlanarRest) << link.reason;
  MatrixX S6106 = MatrixX::Zero(6, 3);
  S6106(0, 0) = S6106(1, 1) = S6106(5, 2) = 1.0;
  EXPECT_LT((echelon_basis(link.kernel) - S6106).norm(), 1e-9);
  // One rangefinder: a single constraint with f . m = 0, punctual.
  const VirtualLink one = virtual_link(L.topRows(1));
  EXPECT_EQ(one.name, LinkName::Punctual) << one.reason;
  EXPECT_EQ(one.T, 2);
}

TEST(VirtualLink, EchelonBasisSpansTheSameSpaceWithLeadingOnes) {
  auto rng = test::seeded_rng(6891);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MatrixX K(6, 3);
  for (Eigen::Index i = 0; i < K.size(); ++i) K.data()[i] = u(rng);
  const MatrixX E = echelon_basis(K);
  EXPECT_TRUE(same_subspace(E, K, 1e-9));
  // Generic: leading ones in rows 0, 1, 2, the identity there.
  EXPECT_LT((E.topRows(3) - Matrix3::Identity()).norm(), 1e-12);
}

}  // namespace
}  // namespace servosim
