#include "servosim/vs/image_moments.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <string>
#include <vector>

#include "finite_difference.hpp"

namespace servosim {
namespace {

// ------------------------------------------------------------------------
// Exact geometry and independent moment computations, written here without
// the code under test.

using Polygon = std::vector<Eigen::Vector2d>;

Eigen::Vector2d project(const Vector3& cX) {
  EXPECT_GT(cX.z(), 0.0);
  return {cX.x() / cX.z(), cX.y() / cX.z()};
}

// Image of the object-frame points oX seen from cMo.
Polygon project_all(const Pose& cMo, const std::vector<Vector3>& oX) {
  Polygon out;
  for (const Vector3& p : oX) out.push_back(project(cMo * p));
  return out;
}

// The plane z = 0 of the object frame, in the camera frame, as 1/Z = Ax+By+C.
InverseDepthPlane object_plane(const Pose& cMo) {
  const Vector3 n = cMo.linear().col(2);
  return InverseDepthPlane::from_plane(n, n.dot(cMo.translation()));
}

// 5-point Gauss-Legendre on [0, 1]: exact for polynomials of degree <= 9.
constexpr int kGl = 5;
const double kGlNodes[kGl] = {0.0469100770306680, 0.2307653449471585, 0.5, 0.7692346550528415,
                              0.9530899229693320};
const double kGlWeights[kGl] = {0.1184634425280945, 0.2393143352496832, 0.2844444444444444, 0.2393143352496832,
                                0.1184634425280945};

// Moments by a DIFFERENT route than the code: the boundary integral
// m_ij = loop integral of (x - cx)^(i+1) (y - cy)^j / (i+1) dy (Green's
// theorem), by Gauss-Legendre on each edge (exact for i + j <= 8), about the
// point (cx, cy); sign fixed so that the area is positive.
double green_moment(const Polygon& P, int i, int j, double cx = 0.0, double cy = 0.0) {
  auto raw = [&](int ii, int jj) {
    double sum = 0.0;
    for (size_t k = 0; k < P.size(); ++k) {
      const Eigen::Vector2d p = P[k], q = P[(k + 1) % P.size()];
      for (int g = 0; g < kGl; ++g) {
        const Eigen::Vector2d r = p + kGlNodes[g] * (q - p);
        sum += kGlWeights[g] * std::pow(r.x() - cx, ii + 1) * std::pow(r.y() - cy, jj) / (ii + 1) * (q.y() - p.y());
      }
    }
    return sum;
  };
  const double sign = raw(0, 0) >= 0.0 ? 1.0 : -1.0;
  return sign * raw(i, j);
}

struct Geo {  // area, centroid, centred moments, from green_moment only
  double a, xg, yg;
  double mu(const Polygon& P, int i, int j) const { return green_moment(P, i, j, xg, yg); }
};
Geo geo_of(const Polygon& P) {
  const double a = green_moment(P, 0, 0);
  return {a, green_moment(P, 1, 0) / a, green_moment(P, 0, 1) / a};
}

// Area integral over a triangle by the Duffy map X = V0 + u (V1-V0) + u v (V2-V1),
// dA = u |det| du dv, with 5 x 5 Gauss-Legendre: exact for degree <= 8.
double triangle_integral(const Eigen::Vector2d& v0, const Eigen::Vector2d& v1, const Eigen::Vector2d& v2, int i,
                         int j) {
  const Eigen::Vector2d e1 = v1 - v0, e2 = v2 - v1;
  const double det = std::abs(e1.x() * e2.y() - e1.y() * e2.x());
  double sum = 0.0;
  for (int a = 0; a < kGl; ++a)
    for (int b = 0; b < kGl; ++b) {
      const double u = kGlNodes[a], v = kGlNodes[b];
      const Eigen::Vector2d X = v0 + u * e1 + u * v * e2;
      sum += kGlWeights[a] * kGlWeights[b] * u * det * std::pow(X.x(), i) * std::pow(X.y(), j);
    }
  return sum;
}

// A star-shaped (generally non-convex) simple polygon around c: n vertices
// at increasing angles, radii in [r0, r1].
Polygon random_star(std::mt19937& rng, int n, const Eigen::Vector2d& c, double r0, double r1) {
  std::uniform_real_distribution<double> r(r0, r1), jitter(-0.3, 0.3);
  Polygon P;
  for (int k = 0; k < n; ++k) {
    const double t = 2.0 * EIGEN_PI * (k + 0.5 + jitter(rng)) / n;
    const double rk = r(rng);
    P.push_back(c + rk * Eigen::Vector2d(std::cos(t), std::sin(t)));
  }
  return P;
}

// A planar object: a star-shaped polygon of the object plane z = 0.
std::vector<Vector3> random_planar_polygon(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> o(-0.05, 0.05);
  std::vector<Vector3> out;
  for (const Eigen::Vector2d& p : random_star(rng, n, Eigen::Vector2d(o(rng), o(rng)), 0.08, 0.2))
    out.emplace_back(p.x(), p.y(), 0.0);
  return out;
}

std::vector<Vector3> random_planar_points(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  std::vector<Vector3> out;
  for (int k = 0; k < n; ++k) out.emplace_back(u(rng), u(rng), 0.0);
  return out;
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

// Row-scaled comparison: row r must agree within rel * max|numeric row r| + abs.
::testing::AssertionResult rows_near(const MatrixX& analytic, const MatrixX& numeric, double rel, double abs) {
  for (Eigen::Index r = 0; r < numeric.rows(); ++r) {
    const double tol = rel * numeric.row(r).cwiseAbs().maxCoeff() + abs;
    auto res = test::matrices_near(analytic.row(r), numeric.row(r), tol);
    if (!res) return ::testing::AssertionFailure() << "row " << r << ": " << res.message();
  }
  return ::testing::AssertionSuccess();
}

double factorial(int n) { return n <= 1 ? 1.0 : n * factorial(n - 1); }

// ------------------------------------------------------------------------
// Exact moments.

// Axis-aligned rectangle [x0,x1] x [y0,y1]:
// m_ij = (x1^(i+1) - x0^(i+1)) (y1^(j+1) - y0^(j+1)) / ((i+1)(j+1)).
// Orders <= 6, relative tolerance 1e-12.
TEST(ImageMoments, RectangleMatchesAnalyticIntegral) {
  const double x0 = -0.31, x1 = 0.52, y0 = 0.07, y1 = 0.45;
  const Polygon ccw = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  const Polygon cw = {{x0, y0}, {x0, y1}, {x1, y1}, {x1, y0}};
  const Moments M = Moments::of_polygon(ccw, 6);
  const Moments Mcw = Moments::of_polygon(cw, 6);
  EXPECT_EQ(M.kind(), MomentKind::Region);
  for (int d = 0; d <= 6; ++d)
    for (int j = 0; j <= d; ++j) {
      const int i = d - j;
      const double exact = (std::pow(x1, i + 1) - std::pow(x0, i + 1)) * (std::pow(y1, j + 1) - std::pow(y0, j + 1)) /
                           ((i + 1) * (j + 1));
      EXPECT_NEAR(M.m(i, j), exact, 1e-12 * std::max(1e-3, std::abs(exact))) << i << "," << j;
      EXPECT_NEAR(Mcw.m(i, j), exact, 1e-12 * std::max(1e-3, std::abs(exact))) << "clockwise " << i << "," << j;
    }
  EXPECT_GT(Mcw.area(), 0.0);
  // Centred moments of a rectangle: mu20 = a w^2/12, mu02 = a h^2/12, mu11 = 0,
  // odd orders 0.
  const double a = (x1 - x0) * (y1 - y0);
  EXPECT_NEAR(M.area(), a, 1e-14);
  EXPECT_NEAR(M.xg(), 0.5 * (x0 + x1), 1e-14);
  EXPECT_NEAR(M.yg(), 0.5 * (y0 + y1), 1e-14);
  EXPECT_NEAR(M.mu(2, 0), a * (x1 - x0) * (x1 - x0) / 12.0, 1e-14);
  EXPECT_NEAR(M.mu(0, 2), a * (y1 - y0) * (y1 - y0) / 12.0, 1e-14);
  EXPECT_NEAR(M.n(2, 0), (x1 - x0) * (x1 - x0) / 12.0, 1e-13);
  EXPECT_NEAR(M.mu(1, 1), 0.0, 1e-14);
  EXPECT_NEAR(M.mu(3, 0), 0.0, 1e-14);
  EXPECT_NEAR(M.mu(2, 1), 0.0, 1e-14);
  EXPECT_NEAR(M.mu(4, 0), a * std::pow(x1 - x0, 4) / 80.0, 1e-14);
  EXPECT_NEAR(M.mu(2, 2), a * std::pow(x1 - x0, 2) * std::pow(y1 - y0, 2) / 144.0, 1e-14);
  EXPECT_NEAR(M.orientation(), 0.0, 1e-12);  // wider than tall: main axis along x
}

// Right triangle (x0,y0), (x0+p,y0), (x0,y0+q): about its right-angle vertex
// the Dirichlet integral gives p^(i+1) q^(j+1) i! j! / (i+j+2)!; the raw
// moments follow by expanding x = x0 + u, y = y0 + v. Orders <= 6, relative
// tolerance 1e-12.
TEST(ImageMoments, TriangleMatchesDirichletIntegral) {
  const double x0 = 0.13, y0 = -0.21, p = 0.37, q = 0.29;
  const Moments M = Moments::of_polygon(Polygon{{x0, y0}, {x0 + p, y0}, {x0, y0 + q}}, 6);
  auto local = [&](int k, int l) {
    return std::pow(p, k + 1) * std::pow(q, l + 1) * factorial(k) * factorial(l) / factorial(k + l + 2);
  };
  auto binom = [](int n, int k) { return factorial(n) / (factorial(k) * factorial(n - k)); };
  for (int d = 0; d <= 6; ++d)
    for (int j = 0; j <= d; ++j) {
      const int i = d - j;
      double exact = 0.0;
      for (int k = 0; k <= i; ++k)
        for (int l = 0; l <= j; ++l) exact += binom(i, k) * binom(j, l) * std::pow(x0, i - k) * std::pow(y0, j - l) * local(k, l);
      EXPECT_NEAR(M.m(i, j), exact, 1e-12 * std::max(1e-3, std::abs(exact))) << i << "," << j;
    }
  EXPECT_NEAR(M.xg(), x0 + p / 3.0, 1e-14);
  EXPECT_NEAR(M.yg(), y0 + q / 3.0, 1e-14);
}

// Random star-shaped (non-convex) polygons vs a triangulation quadrature: the
// fan of triangles from the star's centre, each integrated by a Duffy-mapped
// 5 x 5 Gauss rule (exact for the polynomial degrees used, so only rounding
// differs). Orders <= 6, both vertex orders, relative tolerance 1e-11. The
// centred moments are checked against the boundary integral about (xg, yg)
// (no binomial expansion), tolerance 1e-11 relative to the order's scale.
TEST(ImageMoments, RandomPolygonMatchesTriangulationQuadrature) {
  auto rng = test::seeded_rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector2d c(0.2 * (trial % 5) - 0.4, 0.1 * (trial % 3) - 0.1);
    Polygon P = random_star(rng, 5 + trial % 6, c, 0.05, 0.3);
    if (trial % 2) std::reverse(P.begin(), P.end());
    const Moments M = Moments::of_polygon(P, 6);
    const double scale = 0.5;  // |x|, |y| < 0.5 + 0.3
    for (int d = 0; d <= 6; ++d)
      for (int j = 0; j <= d; ++j) {
        const int i = d - j;
        double quad = 0.0;
        for (size_t k = 0; k < P.size(); ++k) quad += triangle_integral(c, P[k], P[(k + 1) % P.size()], i, j);
        EXPECT_NEAR(M.m(i, j), quad, 1e-11 * std::pow(scale, d)) << "trial " << trial << " m" << i << j;
      }
    const Geo g = geo_of(P);
    for (int d = 2; d <= 6; ++d)
      for (int j = 0; j <= d; ++j)
        EXPECT_NEAR(M.mu(d - j, j), g.mu(P, d - j, j), 1e-11 * std::pow(0.3, d)) << "trial " << trial;
  }
}

// Discrete moments are plain sums (tolerance 1e-14 relative).
TEST(ImageMoments, DiscreteMomentsAreSums) {
  const Polygon pts = {{0.1, 0.2}, {-0.3, 0.05}, {0.25, -0.15}, {0.0, 0.4}};
  const Moments M = Moments::of_points(pts, 4);
  EXPECT_EQ(M.kind(), MomentKind::Discrete);
  EXPECT_DOUBLE_EQ(M.m(0, 0), 4.0);  // N
  double spread = 0.0;               // the area feature mu20 + mu02
  for (const auto& p : pts) spread += (p - Eigen::Vector2d(0.0125, 0.125)).squaredNorm();
  EXPECT_NEAR(M.area(), spread, 1e-14);
  for (int d = 0; d <= 4; ++d)
    for (int j = 0; j <= d; ++j) {
      const int i = d - j;
      double s = 0.0, c = 0.0;
      for (const auto& p : pts) {
        s += std::pow(p.x(), i) * std::pow(p.y(), j);
        c += std::pow(p.x() - 0.0125, i) * std::pow(p.y() - 0.125, j);
      }
      EXPECT_NEAR(M.m(i, j), s, 1e-14 * std::max(1.0, std::abs(s)));
      EXPECT_NEAR(M.mu(i, j), c, 1e-14 * std::max(1.0, std::abs(c)));
    }
}

// ------------------------------------------------------------------------
// Interaction matrices vs finite differences.
//
// s(cMo) projects the object's vertices and recomputes the features with the
// boundary-integral moments above (not the code under test). h = 1e-6; each
// row must agree within 1e-6 * max|row of the numerical matrix| + 1e-12
// (central differences are accurate to ~1e-10 relative here).

constexpr double kH = 1e-6;
constexpr double kRel = 1e-6;
constexpr double kAbs = 1e-12;

TEST(ImageMoments, RegionInteractionMatchesFiniteDifferences) {
  auto rng = test::seeded_rng(2);
  for (int trial = 0; trial < 25; ++trial) {
    const std::vector<Vector3> oP = random_planar_polygon(rng, 4 + trial % 3);
    const Pose cMo = test::random_viewing_pose(rng);
    const Moments M = Moments::of_polygon(project_all(cMo, oP), 4);
    const InverseDepthPlane plane = object_plane(cMo);

    // m_ij, i + j <= 3 ([6.36]).
    const auto m_of_pose = [&](const Pose& pose) {
      const Polygon P = project_all(pose, oP);
      VectorX s(10);
      int r = 0;
      for (int d = 0; d <= 3; ++d)
        for (int j = 0; j <= d; ++j) s(r++) = green_moment(P, d - j, j);
      return s;
    };
    MatrixX L_m(10, 6);
    int r = 0;
    for (int d = 0; d <= 3; ++d)
      for (int j = 0; j <= d; ++j) L_m.row(r++) = M.interaction_m(d - j, j, plane);
    EXPECT_TRUE(rows_near(L_m, test::numerical_interaction(m_of_pose, cMo, kH), kRel, kAbs)) << "m, trial " << trial;

    // mu_ij, 2 <= i + j <= 3 ([6.38]).
    const auto mu_of_pose = [&](const Pose& pose) {
      const Polygon P = project_all(pose, oP);
      const Geo g = geo_of(P);
      VectorX s(7);
      int k = 0;
      for (int d = 2; d <= 3; ++d)
        for (int j = 0; j <= d; ++j) s(k++) = g.mu(P, d - j, j);
      return s;
    };
    MatrixX L_mu(7, 6);
    r = 0;
    for (int d = 2; d <= 3; ++d)
      for (int j = 0; j <= d; ++j) L_mu.row(r++) = M.interaction_mu(d - j, j, plane);
    EXPECT_TRUE(rows_near(L_mu, test::numerical_interaction(mu_of_pose, cMo, kH), kRel, kAbs))
        << "mu, trial " << trial;

    // (a, xg, yg) [6.34] and alpha [6.39]-[6.40].
    const auto acg_of_pose = [&](const Pose& pose) {
      const Polygon P = project_all(pose, oP);
      const Geo g = geo_of(P);
      VectorX s(4);
      s << g.a, g.xg, g.yg, 0.5 * std::atan2(2.0 * g.mu(P, 1, 1), g.mu(P, 2, 0) - g.mu(P, 0, 2));
      return s;
    };
    MatrixX L(4, 6);
    L.topRows<3>() = M.interaction_area_centroid(plane);
    L.row(3) = M.interaction_orientation(plane);
    EXPECT_TRUE(rows_near(L, test::numerical_interaction(acg_of_pose, cMo, kH), kRel, kAbs))
        << "a, xg, yg, alpha, trial " << trial;

    // The Feature wrappers carry the same values.
    const Feature<3> f = M.area_centroid_feature(plane);
    const VectorX s0 = acg_of_pose(cMo);
    EXPECT_NEAR(f.s(0), s0(0), 1e-13);
    EXPECT_NEAR(f.s(1), s0(1), 1e-13);
    EXPECT_NEAR(f.s(2), s0(2), 1e-13);
    EXPECT_NEAR(M.orientation_feature(plane).s(0), s0(3), 1e-10);
  }
}

// Orders 4 to 6 of m_ij and mu_ij with a container of order 7 (same tolerance).
TEST(ImageMoments, HigherOrderRegionInteractionMatchesFiniteDifferences) {
  auto rng = test::seeded_rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<Vector3> oP = random_planar_polygon(rng, 5);
    const Pose cMo = test::random_viewing_pose(rng);
    const Moments M = Moments::of_polygon(project_all(cMo, oP), 7);
    const InverseDepthPlane plane = object_plane(cMo);
    const auto s_of_pose = [&](const Pose& pose) {
      const Polygon P = project_all(pose, oP);
      const Geo g = geo_of(P);
      VectorX s(36);
      int k = 0;
      for (int d = 4; d <= 6; ++d)
        for (int j = 0; j <= d; ++j) {
          s(k++) = green_moment(P, d - j, j);
          s(k++) = g.mu(P, d - j, j);
        }
      return s;
    };
    MatrixX L(36, 6);
    int r = 0;
    for (int d = 4; d <= 6; ++d)
      for (int j = 0; j <= d; ++j) {
        L.row(r++) = M.interaction_m(d - j, j, plane);
        L.row(r++) = M.interaction_mu(d - j, j, plane);
      }
    EXPECT_TRUE(rows_near(L, test::numerical_interaction(s_of_pose, cMo, kH), kRel, kAbs)) << "trial " << trial;
  }
}

// Discrete moments of coplanar 3-D points: s recomputed as plain sums over the
// projected points; same tolerance.
TEST(ImageMoments, DiscreteInteractionMatchesFiniteDifferences) {
  auto rng = test::seeded_rng(4);
  for (int trial = 0; trial < 25; ++trial) {
    const std::vector<Vector3> oX = random_planar_points(rng, 5 + trial % 4);
    const Pose cMo = test::random_viewing_pose(rng);
    const Moments M = Moments::of_points(project_all(cMo, oX), 4);
    const InverseDepthPlane plane = object_plane(cMo);
    const auto s_of_pose = [&](const Pose& pose) {
      const Polygon P = project_all(pose, oX);
      const double N = static_cast<double>(P.size());
      double xg = 0.0, yg = 0.0;
      for (const auto& p : P) {
        xg += p.x() / N;
        yg += p.y() / N;
      }
      auto raw = [&](int i, int j) {
        double s = 0.0;
        for (const auto& p : P) s += std::pow(p.x(), i) * std::pow(p.y(), j);
        return s;
      };
      auto cen = [&](int i, int j) {
        double s = 0.0;
        for (const auto& p : P) s += std::pow(p.x() - xg, i) * std::pow(p.y() - yg, j);
        return s;
      };
      VectorX s(21);
      int k = 0;
      for (int d = 0; d <= 3; ++d)
        for (int j = 0; j <= d; ++j) s(k++) = raw(d - j, j);
      for (int d = 2; d <= 3; ++d)
        for (int j = 0; j <= d; ++j) s(k++) = cen(d - j, j);
      s(k++) = cen(2, 0) + cen(0, 2);  // the area of discrete moments (Tahri & Chaumette 2005)
      s(k++) = xg;
      s(k++) = yg;
      s(k++) = 0.5 * std::atan2(2.0 * cen(1, 1), cen(2, 0) - cen(0, 2));
      return s;
    };
    MatrixX L(21, 6);
    int r = 0;
    for (int d = 0; d <= 3; ++d)
      for (int j = 0; j <= d; ++j) L.row(r++) = M.interaction_m(d - j, j, plane);
    for (int d = 2; d <= 3; ++d)
      for (int j = 0; j <= d; ++j) L.row(r++) = M.interaction_mu(d - j, j, plane);
    L.middleRows<3>(r) = M.interaction_area_centroid(plane);
    L.row(r + 3) = M.interaction_orientation(plane);
    EXPECT_TRUE(rows_near(L, test::numerical_interaction(s_of_pose, cMo, kH), kRel, kAbs)) << "trial " << trial;
  }
}

// ------------------------------------------------------------------------
// Consistency and the text's decoupling statements.

// [6.16], written here.
InteractionMatrix<2> point_L(double x, double y, double Z) {
  InteractionMatrix<2> L;
  L << -1 / Z, 0, x / Z, x * y, -(1 + x * x), y, 0, -1 / Z, y / Z, 1 + y * y, -x * y, -x;
  return L;
}

// For a point-like region (n_ij = 0, A = B = 0) the centroid rows of [6.34]
// are exactly [6.16] (tolerance 1e-15). For a tiny polygon on a tilted plane
// they tend to [6.16] at Z = Zg as its size s -> 0 (n_ij = O(s^2): tolerance
// 1e-6 for s = 1e-4).
TEST(ImageMoments, CentroidOfPointLikeRegionIsPointInteraction) {
  auto rng = test::seeded_rng(5);
  std::uniform_real_distribution<double> u(-0.5, 0.5), z(0.4, 3.0);
  for (int trial = 0; trial < 20; ++trial) {
    const double x = u(rng), y = u(rng), Z = z(rng);
    const InteractionMatrix<3> L =
        area_centroid_interaction(1e-8, x, y, 0.0, 0.0, 0.0, InverseDepthPlane::fronto_parallel(Z));
    EXPECT_TRUE(test::matrices_near(L.bottomRows<2>(), point_L(x, y, Z), 1e-15));

    const InverseDepthPlane plane{0.3 * u(rng), 0.3 * u(rng), 1.0 / Z};
    const Polygon tiny = random_star(rng, 5, Eigen::Vector2d(x, y), 0.5e-4, 1e-4);
    const Moments M = Moments::of_polygon(tiny, 2);
    EXPECT_TRUE(test::matrices_near(M.interaction_area_centroid(plane).bottomRows<2>(),
                                    point_L(M.xg(), M.yg(), 1.0 / plane.inverse_depth(M.xg(), M.yg())), 1e-6));
  }
}

// "a_dot = 0 for any motion other than v_z if the object is centred and
// parallel to the image plane (A = B = xg = yg = 0)": from the formula and from
// finite differences of the exact geometry (fronto-parallel object whose
// centroid is on the optical axis). Tolerance 1e-15 * a for the formula,
// 1e-9 * a for the differences.
TEST(ImageMoments, AreaIsDecoupledForCentredParallelRegion) {
  auto rng = test::seeded_rng(6);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Vector3> oP = random_planar_polygon(rng, 6);
    // Shift the object so that its area centroid is the object origin.
    Polygon flat;
    for (const auto& p : oP) flat.emplace_back(p.x(), p.y());
    const Geo g0 = geo_of(flat);
    for (auto& p : oP) p -= Vector3(g0.xg, g0.yg, 0.0);
    const double Z = 0.5 + 0.1 * trial;
    Pose cMo = Pose::Identity();
    cMo.linear() = Eigen::AngleAxisd(0.3 * trial, Vector3::UnitZ()).toRotationMatrix();
    cMo.translation() = Vector3(0.0, 0.0, Z);
    const Moments M = Moments::of_polygon(project_all(cMo, oP), 2);
    EXPECT_NEAR(M.xg(), 0.0, 1e-14);
    EXPECT_NEAR(M.yg(), 0.0, 1e-14);
    const RowVector6 L_a = M.interaction_area_centroid(object_plane(cMo)).row(0);
    const double a = M.area();
    for (int k : {0, 1, 3, 4, 5}) EXPECT_NEAR(L_a(k), 0.0, 1e-15 * a) << k;
    EXPECT_NEAR(L_a(2), 2.0 * a / Z, 1e-12 * a);  // a (3/Zg - C) with 1/Zg = C = 1/Z

    const auto a_of_pose = [&](const Pose& pose) {
      const Geo g = geo_of(project_all(pose, oP));
      VectorX s(3);
      s << g.a, g.xg, g.yg;
      return s;
    };
    const MatrixX L_fd = test::numerical_interaction(a_of_pose, cMo, kH);
    for (int k : {0, 1, 3, 4, 5}) EXPECT_NEAR(L_fd(0, k), 0.0, 1e-9 * a) << k;
    EXPECT_NEAR(L_fd(0, 2), L_a(2), 1e-9 * a);
  }
}

// "Translations leave alpha unchanged when the object's plane is parallel to
// the image plane (A = B = 0)", for any centroid: formula (exact zeros) and
// finite differences at fronto-parallel poses (tolerance 1e-8: rounding of
// alpha through the moments, ~1e-15, divided by h = 1e-6 and amplified by
// 1/Delta; a wrong translation term would be O(0.1)).
TEST(ImageMoments, OrientationTranslationPartVanishesForParallelPlane) {
  auto rng = test::seeded_rng(7);
  std::uniform_real_distribution<double> o(-0.3, 0.3);
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<Vector3> oP = random_planar_polygon(rng, 5);
    Pose cMo = Pose::Identity();
    cMo.linear() = Eigen::AngleAxisd(0.4 * trial, Vector3::UnitZ()).toRotationMatrix();
    cMo.translation() = Vector3(o(rng), o(rng), 0.6 + 0.05 * trial);
    const Moments M = Moments::of_polygon(project_all(cMo, oP), 3);
    const InverseDepthPlane plane = object_plane(cMo);
    EXPECT_NEAR(plane.A, 0.0, 1e-15);
    EXPECT_NEAR(plane.B, 0.0, 1e-15);
    const RowVector6 L = M.interaction_orientation(plane);
    EXPECT_EQ(L(0), 0.0);
    EXPECT_EQ(L(1), 0.0);
    EXPECT_EQ(L(2), 0.0);
    EXPECT_EQ(L(5), -1.0);
    const auto alpha_of_pose = [&](const Pose& pose) {
      const Polygon P = project_all(pose, oP);
      const Geo g = geo_of(P);
      VectorX s(3);  // alpha; (xg, yg) ride along (a size-1 VectorX trips a GCC 12 -Warray-bounds false positive)
      s << 0.5 * std::atan2(2.0 * g.mu(P, 1, 1), g.mu(P, 2, 0) - g.mu(P, 0, 2)), g.xg, g.yg;
      return s;
    };
    const MatrixX L_fd = test::numerical_interaction(alpha_of_pose, cMo, kH);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(L_fd(0, k), 0.0, 1e-8) << k;
  }
}

// ------------------------------------------------------------------------
// Normalised area and centroid (Tahri & Chaumette, "Point-based and
// region-based image moments for visual servoing of planar objects", IEEE
// T-RO 2005): x_n = a_n xg, y_n = a_n yg, a_n = Z* sqrt(a*/a), a = m00 of a
// region, mu20 + mu02 of points.

// The area feature, centroid and normalised features of an image, computed
// here: region moments by the boundary integral, discrete ones as sums.
struct Normalised {
  double a, xg, yg;
  Eigen::Vector3d s(double Z_star, double a_star) const {
    const double an = Z_star * std::sqrt(a_star / a);
    return {an * xg, an * yg, an};
  }
};
Normalised normalised_of(const Polygon& P, bool region) {
  if (region) {
    const Geo g = geo_of(P);
    return {g.a, g.xg, g.yg};
  }
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& p : P) c += p / static_cast<double>(P.size());
  double a = 0.0;
  for (const auto& p : P) a += (p - c).squaredNorm();  // mu20 + mu02
  return {a, c.x(), c.y()};
}

// Z* of the plugin's choice, computed here: the depth of the object plane
// z = 0 along the ray through the image centroid (xg*, yg*) of the desired
// view cdMo, Z = d / (n . (xg, yg, 1)) for the plane n . X = d.
double depth_along_ray(const Pose& cdMo, double xg, double yg) {
  const Vector3 n = cdMo.linear().col(2);
  return n.dot(cdMo.translation()) / n.dot(Vector3(xg, yg, 1.0));
}

// L of (x_n, y_n, a_n) against central differences of the features computed
// here, for a region (random star polygon) and for 5-8 points, each at 25
// seeded poses (random_viewing_pose: tilts up to 0.5 rad, so the object plane
// is tilted in the image), Z* and a* from a random desired view of the same
// object (itself tilted). h = 1e-6, each row within 1e-6 * max|row| + 1e-12;
// s within 1e-12 relative.
TEST(ImageMoments, NormalisedFeaturesMatchFiniteDifferences) {
  for (bool region : {true, false}) {
    auto rng = test::seeded_rng(region ? 8 : 9);
    double worst = 0.0;
    for (int trial = 0; trial < 25; ++trial) {
      SCOPED_TRACE(std::string(region ? "region" : "points") + ", trial " + std::to_string(trial));
      const std::vector<Vector3> oX =
          region ? random_planar_polygon(rng, 4 + trial % 4) : random_planar_points(rng, 5 + trial % 4);
      const Pose cdMo = test::random_viewing_pose(rng);
      const Pose cMo = test::random_viewing_pose(rng);
      const Normalised star = normalised_of(project_all(cdMo, oX), region);
      const double Z_star = depth_along_ray(cdMo, star.xg, star.yg), a_star = star.a;
      ASSERT_GT(Z_star, 0.0);

      const Polygon image = project_all(cMo, oX);
      const Moments M = region ? Moments::of_polygon(image, 2) : Moments::of_points(image, 3);
      const Feature<3> f = M.normalized_feature(Z_star, a_star, object_plane(cMo));
      const Eigen::Vector3d s0 = normalised_of(image, region).s(Z_star, a_star);
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(f.s(k), s0(k), 1e-12 * std::abs(s0(2))) << k;

      const auto s_of_pose = [&](const Pose& pose) -> VectorX {
        return normalised_of(project_all(pose, oX), region).s(Z_star, a_star);
      };
      const MatrixX L_fd = test::numerical_interaction(s_of_pose, cMo, kH);
      EXPECT_TRUE(rows_near(f.L, L_fd, kRel, kAbs));
      for (int r = 0; r < 3; ++r)
        worst = std::max(worst, (f.L.row(r) - L_fd.row(r)).cwiseAbs().maxCoeff() / L_fd.row(r).cwiseAbs().maxCoeff());
    }
    std::printf("[ info ] %s: worst |L - L_fd| / max|L_fd row| = %.2e\n", region ? "region" : "points", worst);
  }
}

// The chain rule on its own: normalized_area_centroid of a given (a, xg, yg)
// and L against central differences of a_n = Z* sqrt(a*/a), x_n = a_n xg,
// y_n = a_n yg along each column of L (s moved to s + h L_k), tolerance 1e-8.
TEST(ImageMoments, NormalisationIsTheChainRule) {
  auto rng = test::seeded_rng(10);
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.01, 0.5);
  for (int trial = 0; trial < 20; ++trial) {
    Feature<3> acg;
    acg.s << pos(rng), 0.5 * u(rng), 0.5 * u(rng);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 6; ++c) acg.L(r, c) = u(rng);
    const double Z_star = 0.5 + pos(rng), a_star = pos(rng);
    const Feature<3> f = normalized_area_centroid(acg, Z_star, a_star);
    const auto nf = [&](const Eigen::Vector3d& s) {
      const double an = Z_star * std::sqrt(a_star / s(0));
      return Eigen::Vector3d(an * s(1), an * s(2), an);
    };
    EXPECT_TRUE(test::matrices_near(f.s, nf(acg.s), 1e-15));
    const double h = 1e-7 * acg.s(0);
    MatrixX L_fd(3, 6);
    for (int c = 0; c < 6; ++c) L_fd.col(c) = (nf(acg.s + h * acg.L.col(c)) - nf(acg.s - h * acg.L.col(c))) / (2 * h);
    EXPECT_TRUE(test::matrices_near(f.L, L_fd, 1e-8 * std::max(1.0, L_fd.cwiseAbs().maxCoeff()))) << trial;
  }
}

// The paper's decoupling: the object plane parallel to the image at depth Z,
// and parallel at the desired view too (depth Z*, any centroid, any roll):
// a_n = Z, and the translation block of L of (x_n, y_n, a_n) is -I3. From the
// formula (1e-12) and from finite differences of the geometry (1e-8: rounding
// of s ~1e-16 / h), for a region and for points, at 20 seeded configurations
// each, with Z from 0.4 m to 1.4 m and centroids up to 0.3 off the optical axis.
TEST(ImageMoments, NormalisedTranslationBlockIsMinusIdentityForParallelPlane) {
  for (bool region : {true, false}) {
    auto rng = test::seeded_rng(region ? 11 : 12);
    std::uniform_real_distribution<double> o(-0.3, 0.3), roll(-3.0, 3.0), depth(0.4, 1.4);
    double worst_formula = 0.0, worst_fd = 0.0;
    for (int trial = 0; trial < 20; ++trial) {
      SCOPED_TRACE(std::string(region ? "region" : "points") + ", trial " + std::to_string(trial));
      const std::vector<Vector3> oX = region ? random_planar_polygon(rng, 6) : random_planar_points(rng, 6);
      const auto parallel_view = [&](double Z) {
        Pose cMo = Pose::Identity();
        cMo.linear() = Eigen::AngleAxisd(roll(rng), Vector3::UnitZ()).toRotationMatrix();
        cMo.translation() = Vector3(o(rng) * Z, o(rng) * Z, Z);
        return cMo;
      };
      const double Z_star = depth(rng), Z = depth(rng);
      const Pose cdMo = parallel_view(Z_star), cMo = parallel_view(Z);
      const double a_star = normalised_of(project_all(cdMo, oX), region).a;
      const Polygon image = project_all(cMo, oX);
      const Moments M = region ? Moments::of_polygon(image, 2) : Moments::of_points(image, 3);
      const InverseDepthPlane plane = object_plane(cMo);
      const Feature<3> f = M.normalized_feature(Z_star, a_star, plane);
      EXPECT_NEAR(f.s(2), Z, 1e-12 * Z);
      EXPECT_TRUE(test::matrices_near(f.L.leftCols<3>(), -Matrix3::Identity(), 1e-12));
      const auto s_of_pose = [&](const Pose& pose) -> VectorX {
        return normalised_of(project_all(pose, oX), region).s(Z_star, a_star);
      };
      const MatrixX L_fd = test::numerical_interaction(s_of_pose, cMo, kH);
      EXPECT_TRUE(test::matrices_near(L_fd.leftCols<3>(), -Matrix3::Identity(), 1e-8));
      EXPECT_TRUE(rows_near(f.L, L_fd, kRel, kAbs));
      worst_formula = std::max(worst_formula, (f.L.leftCols<3>() + Matrix3::Identity()).cwiseAbs().maxCoeff());
      worst_fd = std::max(worst_fd, (L_fd.leftCols<3>() + Matrix3::Identity()).cwiseAbs().maxCoeff());
    }
    std::printf("[ info ] %s: worst |L_v + I3|: formula %.2e, finite differences %.2e\n",
                region ? "region" : "points", worst_formula, worst_fd);
  }
}

// The area of points, a = mu20 + mu02, for an object plane parallel to the
// image at depth Z (any centroid): d a = 2 sum_k ((x_k - xg) dx_k + (y_k -
// yg) dy_k) with [6.16] gives, in closed form,
//   L_a = (0, 0, 2a/Z, 2(mu21 + mu03 + xg mu11 + yg (mu20 + 2 mu02)),
//          -2(mu30 + mu12 + yg mu11 + xg (2 mu20 + mu02)), 0):
// the translations as a region's m00 ([6.34]: 2a/Z along vz only), the
// rotations wx, wy through the third-order moments, unlike [6.34]. Formula
// against the code, 1e-13 * a.
TEST(ImageMoments, DiscreteAreaForParallelPlaneInClosedForm) {
  auto rng = test::seeded_rng(13);
  std::uniform_real_distribution<double> o(-0.2, 0.2);
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<Vector3> oX = random_planar_points(rng, 4 + trial % 5);
    const double Z = 0.5 + 0.05 * trial;
    Pose cMo = Pose::Identity();
    cMo.linear() = Eigen::AngleAxisd(0.3 * trial, Vector3::UnitZ()).toRotationMatrix();
    cMo.translation() = Vector3(o(rng), o(rng), Z);
    const Polygon P = project_all(cMo, oX);
    const Normalised g = normalised_of(P, false);
    auto mu = [&](int i, int j) {
      double sum = 0.0;
      for (const auto& p : P) sum += std::pow(p.x() - g.xg, i) * std::pow(p.y() - g.yg, j);
      return sum;
    };
    RowVector6 expected;
    expected << 0.0, 0.0, 2.0 * g.a / Z,
        2.0 * (mu(2, 1) + mu(0, 3) + g.xg * mu(1, 1) + g.yg * (mu(2, 0) + 2.0 * mu(0, 2))),
        -2.0 * (mu(3, 0) + mu(1, 2) + g.yg * mu(1, 1) + g.xg * (2.0 * mu(2, 0) + mu(0, 2))), 0.0;
    const Moments M = Moments::of_points(P, 3);
    EXPECT_NEAR(M.area(), g.a, 1e-14 * g.a);
    EXPECT_TRUE(test::matrices_near(M.interaction_area(object_plane(cMo)), expected, 1e-13 * g.a)) << trial;
  }
}

// ------------------------------------------------------------------------
// Third-order invariants q = c30 conj(c21)^3 / |c21|^4, s = (Re q, Im q).

// q from centred moments computed here (boundary integral or sums), with
// std::complex written out independently of the code: c21 = sum (x~ + i y~)^2
// (x~ - i y~), c30 = sum (x~ + i y~)^3 over the points, or the same integrals.
Eigen::Vector2d invariants_of(const Polygon& P, bool region) {
  std::complex<double> c21, c30;
  if (region) {
    const Geo g = geo_of(P);
    const double m30 = g.mu(P, 3, 0), m21 = g.mu(P, 2, 1), m12 = g.mu(P, 1, 2), m03 = g.mu(P, 0, 3);
    // (x + iy)^2 (x - iy) = (x + iy)(x^2 + y^2); (x + iy)^3 = x^3 - 3xy^2 + i(3x^2 y - y^3)
    c21 = {m30 + m12, m21 + m03};
    c30 = {m30 - 3.0 * m12, 3.0 * m21 - m03};
  } else {
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (const auto& p : P) c += p / static_cast<double>(P.size());
    for (const auto& p : P) {
      const std::complex<double> z(p.x() - c.x(), p.y() - c.y());
      c21 += z * z * std::conj(z);
      c30 += z * z * z;
    }
  }
  const std::complex<double> q = c30 * std::pow(std::conj(c21), 3) / std::pow(std::abs(c21), 4);
  return {q.real(), q.imag()};
}

// L of (qx, qy) against central differences, region and points, 25 seeded
// tilted poses each (as NormalisedFeaturesMatchFiniteDifferences); s within
// 1e-10 relative to |q|; each row of L within 1e-6 * max|row| + 1e-12.
TEST(ImageMoments, ThirdOrderInvariantsMatchFiniteDifferences) {
  for (bool region : {true, false}) {
    auto rng = test::seeded_rng(region ? 14 : 15);
    double worst = 0.0;
    for (int trial = 0; trial < 25; ++trial) {
      SCOPED_TRACE(std::string(region ? "region" : "points") + ", trial " + std::to_string(trial));
      const std::vector<Vector3> oX =
          region ? random_planar_polygon(rng, 4 + trial % 4) : random_planar_points(rng, 5 + trial % 4);
      const Pose cMo = test::random_viewing_pose(rng);
      const Polygon image = project_all(cMo, oX);
      const Moments M = region ? Moments::of_polygon(image, 4) : Moments::of_points(image, 4);
      const Feature<2> f = M.third_order_invariants(object_plane(cMo));
      const Eigen::Vector2d s0 = invariants_of(image, region);
      EXPECT_TRUE(test::matrices_near(f.s, s0, 1e-10 * s0.norm()));
      const auto s_of_pose = [&](const Pose& pose) -> VectorX { return invariants_of(project_all(pose, oX), region); };
      const MatrixX L_fd = test::numerical_interaction(s_of_pose, cMo, kH);
      EXPECT_TRUE(rows_near(f.L, L_fd, kRel, kAbs));
      for (int r = 0; r < 2; ++r)
        worst = std::max(worst, (f.L.row(r) - L_fd.row(r)).cwiseAbs().maxCoeff() / L_fd.row(r).cwiseAbs().maxCoeff());
    }
    std::printf("[ info ] %s: worst |L - L_fd| / max|L_fd row| = %.2e\n", region ? "region" : "points", worst);
  }
}

// q does not change under a similarity of the image (translation, rotation,
// scaling: relative 1e-9, the rounding of centred moments of order 3 formed
// from raw ones off the optical axis, amplified where |c21| is small), so for an object plane parallel to the image
// (A = B = 0) L = (0, 0, 0, *, *, 0): formula within 1e-10 * max|L|,
// central differences with h = 1e-4 within 1e-6 * max|L| (q is a ratio of
// small third-order moments: its rounding, ~1e-12 |q|, over h = 1e-6 would
// be ~1e-6; truncation at h = 1e-4 is ~1e-8). A wrong translation or wz
// term is O(max|L|) for a tilted plane. Region and points, 20 each.
TEST(ImageMoments, ThirdOrderInvariantsMoveOnlyWithWxWyForParallelPlane) {
  for (bool region : {true, false}) {
    auto rng = test::seeded_rng(region ? 16 : 17);
    std::uniform_real_distribution<double> o(-0.3, 0.3), roll(-3.0, 3.0), depth(0.4, 1.4), scale(0.5, 2.0);
    double worst_value = 0.0, worst_formula = 0.0, worst_fd = 0.0;
    for (int trial = 0; trial < 20; ++trial) {
      SCOPED_TRACE(std::string(region ? "region" : "points") + ", trial " + std::to_string(trial));
      const std::vector<Vector3> oX = region ? random_planar_polygon(rng, 6) : random_planar_points(rng, 6);
      const double Z = depth(rng);
      Pose cMo = Pose::Identity();
      cMo.linear() = Eigen::AngleAxisd(roll(rng), Vector3::UnitZ()).toRotationMatrix();
      cMo.translation() = Vector3(o(rng) * Z, o(rng) * Z, Z);
      const Polygon image = project_all(cMo, oX);
      const Eigen::Vector2d q = invariants_of(image, region);
      const double phi = roll(rng), k = scale(rng);
      const Eigen::Vector2d t(o(rng), o(rng));
      Polygon moved;
      for (const auto& p : image) moved.push_back(k * Eigen::Rotation2Dd(phi).toRotationMatrix() * p + t);
      const Moments M = region ? Moments::of_polygon(image, 4) : Moments::of_points(image, 4);
      const Moments Mm = region ? Moments::of_polygon(moved, 4) : Moments::of_points(moved, 4);
      const InverseDepthPlane plane = object_plane(cMo);
      EXPECT_TRUE(test::matrices_near(Mm.third_order_invariants(plane).s, q, 1e-9 * q.norm()));
      worst_value = std::max(worst_value, (Mm.third_order_invariants(plane).s - q).norm() / q.norm());
      const Feature<2> f = M.third_order_invariants(plane);
      const double size = f.L.cwiseAbs().maxCoeff();
      for (int c : {0, 1, 2, 5})
        for (int r = 0; r < 2; ++r) EXPECT_NEAR(f.L(r, c), 0.0, 1e-10 * size) << r << "," << c;
      const auto s_of_pose = [&](const Pose& pose) -> VectorX { return invariants_of(project_all(pose, oX), region); };
      const MatrixX L_fd = test::numerical_interaction(s_of_pose, cMo, 1e-4);
      for (int c : {0, 1, 2, 5})
        for (int r = 0; r < 2; ++r) EXPECT_NEAR(L_fd(r, c), 0.0, 1e-6 * size) << r << "," << c;
      for (int c : {0, 1, 2, 5}) {
        worst_formula = std::max(worst_formula, f.L.col(c).cwiseAbs().maxCoeff() / size);
        worst_fd = std::max(worst_fd, L_fd.col(c).cwiseAbs().maxCoeff() / size);
      }
    }
    std::printf("[ info ] %s: worst |q(similar image) - q| / |q| = %.2e; |L(v, wz)| / max|L|: formula %.2e, "
                "finite differences %.2e\n",
                region ? "region" : "points", worst_value, worst_formula, worst_fd);
  }
}

// The free function is the chain rule: central differences of q along each
// column of a given L of (mu30, mu21, mu12, mu03), tolerance 1e-7 * max|L|.
TEST(ImageMoments, ThirdOrderInvariantsAreTheChainRule) {
  auto rng = test::seeded_rng(18);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector4d mu3(u(rng), u(rng), u(rng), u(rng));
    Eigen::Matrix<double, 4, 6> L;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 6; ++c) L(r, c) = u(rng);
    const auto q_of = [](const Eigen::Vector4d& m) {
      const std::complex<double> c21(m(0) + m(2), m(1) + m(3)), c30(m(0) - 3.0 * m(2), 3.0 * m(1) - m(3));
      const std::complex<double> q = c30 * std::pow(std::conj(c21), 3) / std::pow(std::abs(c21), 4);
      return Eigen::Vector2d(q.real(), q.imag());
    };
    const Feature<2> f = third_order_invariants(mu3, L);
    EXPECT_TRUE(test::matrices_near(f.s, q_of(mu3), 1e-12 * q_of(mu3).norm()));
    const double h = 1e-6;
    MatrixX L_fd(2, 6);
    for (int c = 0; c < 6; ++c) L_fd.col(c) = (q_of(mu3 + h * L.col(c)) - q_of(mu3 - h * L.col(c))) / (2 * h);
    EXPECT_TRUE(test::matrices_near(f.L, L_fd, 1e-7 * std::max(1.0, L_fd.cwiseAbs().maxCoeff()))) << trial;
  }
}

// Undefined for a centrally symmetric object (c21 = 0) and with too low an order.
TEST(ImageMoments, ThirdOrderInvariantsNeedAnAsymmetricObjectAndOrder4) {
  const InverseDepthPlane plane = InverseDepthPlane::fronto_parallel(1.0);
  const Polygon rectangle = {{0.1, 0.1}, {0.4, 0.1}, {0.4, 0.3}, {0.1, 0.3}};
  std::string m = invalid_argument_message([&] { Moments::of_polygon(rectangle, 4).third_order_invariants(plane); });
  EXPECT_NE(m.find("third-order invariants undefined"), std::string::npos) << m;
  m = invalid_argument_message([&] { Moments::of_points(rectangle, 4).third_order_invariants(plane); });
  EXPECT_NE(m.find("third-order invariants undefined"), std::string::npos) << m;
  const Polygon P = {{0.0, 0.0}, {0.4, 0.1}, {0.3, 0.35}, {-0.1, 0.2}};
  m = invalid_argument_message([&] { Moments::of_polygon(P, 3).third_order_invariants(plane); });
  EXPECT_NE(m.find("needs moments of order 4"), std::string::npos) << m;
  EXPECT_NO_THROW(Moments::of_polygon(P, 4).third_order_invariants(plane));
  m = invalid_argument_message(
      [] { third_order_invariants(Eigen::Vector4d(1.0, 1.0, -1.0, -1.0), Eigen::Matrix<double, 4, 6>::Zero()); });
  EXPECT_NE(m.find("third_order_invariants"), std::string::npos) << m;
  EXPECT_NE(m.find("must not be 0"), std::string::npos) << m;
}

// ------------------------------------------------------------------------
// Bad input.

TEST(ImageMoments, DegeneratePolygonsThrow) {
  const auto msg_of = [](const Polygon& P) {
    return invalid_argument_message([&] { Moments::of_polygon(P, 3); });
  };
  std::string m = msg_of({{0.0, 0.0}, {1.0, 0.0}});
  EXPECT_NE(m.find("image_moments"), std::string::npos) << m;
  EXPECT_NE(m.find("at least 3 vertices"), std::string::npos) << m;
  EXPECT_NE(m.find("(got 2)"), std::string::npos) << m;

  m = msg_of({{0.0, 0.0}, {0.5, 0.5}, {1.0, 1.0}, {0.2, 0.2}});  // collinear: zero area
  EXPECT_NE(m.find("image_moments"), std::string::npos) << m;
  EXPECT_NE(m.find("area"), std::string::npos) << m;

  m = msg_of({{0.0, 0.0}, {1.0, 1.0}, {1.0, 0.0}, {0.0, 1.2}});  // bow-tie, non-zero signed area
  EXPECT_NE(m.find("image_moments"), std::string::npos) << m;
  EXPECT_NE(m.find("simple"), std::string::npos) << m;

  m = msg_of({{0.0, 0.0}, {1.0, NAN}, {0.0, 1.0}});
  EXPECT_NE(m.find("image_moments"), std::string::npos) << m;
  EXPECT_NE(m.find("finite"), std::string::npos) << m;

  EXPECT_THROW(Moments::of_polygon(Polygon{{0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}}, 0), std::invalid_argument);
  EXPECT_THROW(Moments::of_polygon(Polygon{{0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}}, 9), std::invalid_argument);
  EXPECT_THROW(Moments::of_points(Polygon{}, 3), std::invalid_argument);
  EXPECT_THROW(Moments::of_points(Polygon{{INFINITY, 0.0}}, 3), std::invalid_argument);
}

TEST(ImageMoments, UndefinedOrientationThrows) {
  // A square centred anywhere: mu20 == mu02, mu11 == 0.
  const Moments M = Moments::of_polygon(Polygon{{0.1, 0.1}, {0.3, 0.1}, {0.3, 0.3}, {0.1, 0.3}}, 3);
  const InverseDepthPlane plane = InverseDepthPlane::fronto_parallel(1.0);
  std::string m = invalid_argument_message([&] { M.interaction_orientation(plane); });
  EXPECT_NE(m.find("image_moments"), std::string::npos) << m;
  EXPECT_NE(m.find("orientation alpha undefined"), std::string::npos) << m;
  EXPECT_THROW(M.orientation(), std::invalid_argument);
  // Area and centroid are fine.
  EXPECT_NO_THROW(M.interaction_area_centroid(plane));
  // One point: no orientation either.
  EXPECT_THROW(Moments::of_points(Polygon{{0.1, 0.2}}, 3).orientation(), std::invalid_argument);
}

TEST(ImageMoments, InteractionNeedsOneMoreOrder) {
  const Polygon P = {{0.0, 0.0}, {0.4, 0.1}, {0.3, 0.35}, {-0.1, 0.2}};
  const Moments M2 = Moments::of_polygon(P, 2);
  const InverseDepthPlane plane = InverseDepthPlane::fronto_parallel(1.0);
  EXPECT_NO_THROW(M2.interaction_m(1, 0, plane));
  EXPECT_NO_THROW(M2.interaction_area_centroid(plane));
  std::string m = invalid_argument_message([&] { M2.interaction_m(2, 0, plane); });
  EXPECT_NE(m.find("order i + j + 1"), std::string::npos) << m;
  EXPECT_NE(m.find("(got 2)"), std::string::npos) << m;
  EXPECT_THROW(M2.interaction_mu(1, 1, plane), std::invalid_argument);
  m = invalid_argument_message([&] { M2.interaction_orientation(plane); });
  EXPECT_NE(m.find("alpha needs moments of order 3"), std::string::npos) << m;
  EXPECT_THROW(M2.m(3, 0), std::invalid_argument);
  EXPECT_THROW(M2.mu(-1, 1), std::invalid_argument);
  EXPECT_THROW(Moments::of_polygon(P, 1).interaction_area_centroid(plane), std::invalid_argument);
  EXPECT_THROW(Moments::of_points(P, 1).interaction_area_centroid(plane), std::invalid_argument);
  // The area of discrete moments, mu20 + mu02, is of order 2: its value needs
  // order 2, its L order 3; the centroid's L needs order 2 only.
  const Moments D2 = Moments::of_points(P, 2);
  EXPECT_NO_THROW(D2.area());
  EXPECT_NO_THROW(D2.interaction_centroid(plane));
  m = invalid_argument_message([&] { D2.interaction_area(plane); });
  EXPECT_NE(m.find("mu20 + mu02 needs moments of order 3"), std::string::npos) << m;
  EXPECT_THROW(D2.interaction_area_centroid(plane), std::invalid_argument);
  EXPECT_THROW(D2.normalized_feature(1.0, 0.1, plane), std::invalid_argument);
  EXPECT_NO_THROW(Moments::of_points(P, 3).normalized_feature(1.0, 0.1, plane));
  m = invalid_argument_message([&] { Moments::of_points(P, 1).area(); });
  EXPECT_NE(m.find("needs order 2"), std::string::npos) << m;
  EXPECT_NO_THROW(M2.normalized_feature(1.0, 0.1, plane));
  EXPECT_THROW(Moments::of_polygon(P, 1).normalized_feature(1.0, 0.1, plane), std::invalid_argument);
}

TEST(ImageMoments, BadPlaneOrAreaThrows) {
  const Moments M = Moments::of_polygon(Polygon{{0.0, 0.0}, {0.4, 0.1}, {0.3, 0.35}}, 3);
  std::string m = invalid_argument_message([&] { M.interaction_m(1, 1, InverseDepthPlane{0.0, 0.0, -1.0}); });
  EXPECT_NE(m.find("image_moments"), std::string::npos) << m;
  EXPECT_NE(m.find("1/Zg"), std::string::npos) << m;
  EXPECT_THROW(M.interaction_mu(2, 0, InverseDepthPlane{NAN, 0.0, 1.0}), std::invalid_argument);

  m = invalid_argument_message(
      [] { area_centroid_interaction(0.0, 0.1, 0.1, 0.01, 0.0, 0.01, InverseDepthPlane::fronto_parallel(1.0)); });
  EXPECT_NE(m.find("area_centroid_interaction"), std::string::npos) << m;
  EXPECT_NE(m.find("(got 0)"), std::string::npos) << m;
  EXPECT_THROW(area_centroid_interaction(0.1, 0.1, 0.1, NAN, 0.0, 0.01, InverseDepthPlane::fronto_parallel(1.0)),
               std::invalid_argument);
  EXPECT_THROW(area_centroid_interaction(0.1, 0.1, 0.1, 0.01, 0.0, 0.01, InverseDepthPlane{0.0, 0.0, 0.0}),
               std::invalid_argument);

  // Normalised features: a, Z*, a* must be > 0.
  Feature<3> acg = M.area_centroid_feature(InverseDepthPlane::fronto_parallel(1.0));
  m = invalid_argument_message([&] { normalized_area_centroid(acg, 0.0, 0.1); });
  EXPECT_NE(m.find("normalized_area_centroid"), std::string::npos) << m;
  EXPECT_NE(m.find("desired depth Z*"), std::string::npos) << m;
  m = invalid_argument_message([&] { normalized_area_centroid(acg, 1.0, -0.1); });
  EXPECT_NE(m.find("desired area a*"), std::string::npos) << m;
  acg.s(0) = 0.0;
  m = invalid_argument_message([&] { normalized_area_centroid(acg, 1.0, 0.1); });
  EXPECT_NE(m.find("area a must be finite and > 0"), std::string::npos) << m;
  // Points all at one image position have no area.
  m = invalid_argument_message([] { Moments::of_points(Polygon{{0.1, 0.2}, {0.1, 0.2}, {0.1, 0.2}}, 3).area(); });
  EXPECT_NE(m.find("mu20 + mu02 of discrete moments must be > 0"), std::string::npos) << m;
}

// A fixed-size 2 x 4 vertex matrix binds without copying.
TEST(ImageMoments, FixedSizeVerticesAccepted) {
  Eigen::Matrix<double, 2, 4> V;
  V << 0.0, 0.4, 0.3, -0.1, 0.0, 0.1, 0.35, 0.2;
  const Moments M = Moments::of_polygon(V, 3);
  const Moments Mv = Moments::of_polygon(Polygon{{0.0, 0.0}, {0.4, 0.1}, {0.3, 0.35}, {-0.1, 0.2}}, 3);
  EXPECT_EQ(M.m(2, 1), Mv.m(2, 1));
  EXPECT_EQ(M.orientation(), Mv.orientation());
}

// A region built from its raw moments (as measured from pixels) is the
// region: the pentagon's raw moments through of_region give the same
// centred moments, features and interaction matrices as of_polygon.
TEST(ImageMoments, RegionFromRawMomentsIsThePolygonsRegion) {
  Eigen::Matrix2Xd v(2, 5);
  v << -0.12, 0.1, 0.15, 0.02, -0.1, -0.08, -0.11, 0.05, 0.14, 0.09;
  const int order = 5;
  const Moments P = Moments::of_polygon(v, order);
  std::vector<double> raw;
  for (int d = 0; d <= order; ++d)
    for (int j = 0; j <= d; ++j) raw.push_back(P.m(d - j, j));
  const Moments R = Moments::of_region(raw, order);
  EXPECT_EQ(R.kind(), MomentKind::Region);
  const InverseDepthPlane plane{0.1, -0.2, 1.3};
  for (int d = 0; d <= order - 1; ++d)
    for (int j = 0; j <= d; ++j) {
      EXPECT_NEAR(R.mu(d - j, j), P.mu(d - j, j), 1e-15) << d - j << j;
      EXPECT_LT((R.interaction_m(d - j, j, plane) - P.interaction_m(d - j, j, plane)).cwiseAbs().maxCoeff(), 1e-15);
    }
  EXPECT_EQ(R.area(), P.area());
  EXPECT_NEAR(R.orientation(), P.orientation(), 1e-14);
  EXPECT_LT((R.area_centroid_feature(plane).L - P.area_centroid_feature(plane).L).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((R.orientation_feature(plane).L - P.orientation_feature(plane).L).cwiseAbs().maxCoeff(), 1e-12);
  // Refused: a wrong count, a non-finite value, no area.
  EXPECT_THROW(Moments::of_region(std::vector<double>(raw.begin(), raw.end() - 1), order), std::invalid_argument);
  std::vector<double> bad = raw;
  bad[3] = std::nan("");
  EXPECT_THROW(Moments::of_region(bad, order), std::invalid_argument);
  bad = raw;
  bad[0] = 0.0;
  EXPECT_THROW(Moments::of_region(bad, order), std::invalid_argument);
}

}  // namespace
}  // namespace servosim
