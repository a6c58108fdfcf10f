#include "servosim/vs/image_moments.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <type_traits>

#include "servosim/math/check.hpp"

namespace servosim {

namespace {

constexpr const char* kWho = "image_moments";
constexpr int kN = Moments::kMaxOrder;

// Binomial coefficients C(n, k), n, k <= kN.
struct Binomials {
  double c[kN + 1][kN + 1] = {};
  constexpr Binomials() {
    for (int n = 0; n <= kN; ++n) {
      c[n][0] = 1.0;
      for (int k = 1; k <= n; ++k) c[n][k] = c[n - 1][k - 1] + (k <= n - 1 ? c[n - 1][k] : 0.0);
    }
  }
};
constexpr Binomials kBinom;

// Simplex weights w[d][k] = k! (d - k)! / (d + 2)! = integral over the unit
// triangle {s, t >= 0, s + t <= 1} of s^(d-k) t^k.
struct SimplexWeights {
  double w[kN + 1][kN + 1] = {};
  constexpr SimplexWeights() {
    double f[kN + 3] = {};
    f[0] = 1.0;
    for (int i = 1; i < kN + 3; ++i) f[i] = f[i - 1] * i;
    for (int d = 0; d <= kN; ++d)
      for (int k = 0; k <= d; ++k) w[d][k] = f[k] * f[d - k] / f[d + 2];
  }
};
constexpr SimplexWeights kSimplex;

void require_order(int order) {
  require(order >= 1 && order <= kN, kWho, "moment order must be in [1, Moments::kMaxOrder = 8]", order);
}

// Cross product of (b - a) and (c - a).
double orient(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

// True when two non-adjacent edges of the polygon cross properly (each edge's
// endpoints strictly on both sides of the other). O(n^2).
bool has_proper_crossing(const Eigen::Ref<const Eigen::Matrix2Xd>& v) {
  const Eigen::Index n = v.cols();
  for (Eigen::Index e = 0; e < n; ++e) {
    const Eigen::Vector2d p = v.col(e), q = v.col((e + 1) % n);
    // Edges e and f are adjacent when f == e +- 1 (mod n).
    for (Eigen::Index f = e + 2; f < n; ++f) {
      if (e == 0 && f == n - 1) continue;
      const Eigen::Vector2d r = v.col(f), s = v.col((f + 1) % n);
      const double o1 = orient(p, q, r), o2 = orient(p, q, s);
      const double o3 = orient(r, s, p), o4 = orient(r, s, q);
      if (((o1 > 0.0 && o2 < 0.0) || (o1 < 0.0 && o2 > 0.0)) && ((o3 > 0.0 && o4 < 0.0) || (o3 < 0.0 && o4 > 0.0)))
        return true;
    }
  }
  return false;
}

// powers p[0..order] of x.
void powers(double x, int order, double* p) {
  p[0] = 1.0;
  for (int k = 1; k <= order; ++k) p[k] = p[k - 1] * x;
}

constexpr int moment_index(int i, int j) { return (i + j) * (i + j + 1) / 2 + j; }

// Calls f(std::integral_constant<int, order>{}), order in 1..kN: the loops
// below then have compile-time bounds (about 25 % fewer instructions for a
// 4-vertex polygon at order 3 than runtime bounds).
template <typename F>
void dispatch_order(int order, F&& f) {
  static_assert(kN == 8, "dispatch_order covers orders 1..8");
  switch (order) {
    case 1: f(std::integral_constant<int, 1>{}); break;
    case 2: f(std::integral_constant<int, 2>{}); break;
    case 3: f(std::integral_constant<int, 3>{}); break;
    case 4: f(std::integral_constant<int, 4>{}); break;
    case 5: f(std::integral_constant<int, 5>{}); break;
    case 6: f(std::integral_constant<int, 6>{}); break;
    case 7: f(std::integral_constant<int, 7>{}); break;
    case 8: f(std::integral_constant<int, 8>{}); break;
    default: require_order(order);
  }
}

// Raw moments [6.33] of a polygon up to order N, accumulated into m (signed:
// negative area for a clockwise polygon). m_ij = sum over the edges (P, Q) of
// the integral over the triangle (0, P, Q), signed by det(P, Q) (Green's
// theorem): with X = s P + t Q over the unit triangle,
//   integral = det(P,Q) sum_{p,q} C(i,p) C(j,q) xP^(i-p) xQ^p yP^(j-q) yQ^q w[i+j][p+q].
template <int N>
void polygon_raw_moments(const Eigen::Ref<const Eigen::Matrix2Xd>& v, double* m) {
  const Eigen::Index n = v.cols();
  double xp[N + 1], xq[N + 1], yp[N + 1], yq[N + 1];
  double bx[N + 1][N + 1], by[N + 1][N + 1];  // bx[i][p] = C(i,p) xP^(i-p) xQ^p
  for (Eigen::Index e = 0; e < n; ++e) {
    const Eigen::Index f = e + 1 < n ? e + 1 : 0;
    const double x0 = v(0, e), y0 = v(1, e), x1 = v(0, f), y1 = v(1, f);
    const double det = x0 * y1 - x1 * y0;
    if (det == 0.0) continue;
    powers(x0, N, xp);
    powers(x1, N, xq);
    powers(y0, N, yp);
    powers(y1, N, yq);
    for (int i = 0; i <= N; ++i)
      for (int p = 0; p <= i; ++p) {
        bx[i][p] = kBinom.c[i][p] * xp[i - p] * xq[p];
        by[i][p] = kBinom.c[i][p] * yp[i - p] * yq[p];
      }
    for (int d = 0; d <= N; ++d)
      for (int j = 0; j <= d; ++j) {
        const int i = d - j;
        double sum = 0.0;
        for (int p = 0; p <= i; ++p) {
          double inner = 0.0;
          for (int q = 0; q <= j; ++q) inner += by[j][q] * kSimplex.w[d][p + q];
          sum += bx[i][p] * inner;
        }
        m[moment_index(i, j)] += det * sum;
      }
  }
}

// Centred moments [6.37] up to order N from the raw ones by the binomial
// expansion of (x - xg)^i (y - yg)^j.
template <int N>
void centred_from_raw(const double* m, double xg, double yg, double* mu) {
  double px[N + 1], py[N + 1];
  powers(-xg, N, px);
  powers(-yg, N, py);
  for (int d = 0; d <= N; ++d)
    for (int j = 0; j <= d; ++j) {
      const int i = d - j;
      double sum = 0.0;
      for (int k = 0; k <= i; ++k)
        for (int l = 0; l <= j; ++l)
          sum += kBinom.c[i][k] * kBinom.c[j][l] * px[i - k] * py[j - l] * m[moment_index(k, l)];
      mu[moment_index(i, j)] = sum;
    }
}

}  // namespace

InteractionMatrix<3> area_centroid_interaction(double a, double xg, double yg, double n20, double n11, double n02,
                                               const InverseDepthPlane& plane) {
  constexpr const char* who = "area_centroid_interaction";
  require(a > 0.0 && std::isfinite(a), who, "area a must be finite and > 0", a);
  require_finite(xg, who, "xg");
  require_finite(yg, who, "yg");
  require_finite(n20, who, "n20");
  require_finite(n11, who, "n11");
  require_finite(n02, who, "n02");
  require_finite(plane.A, who, "plane A");
  require_finite(plane.B, who, "plane B");
  require_finite(plane.C, who, "plane C");
  const double A = plane.A, B = plane.B, C = plane.C;
  const double izg = plane.inverse_depth(xg, yg);  // 1/Zg
  require(izg > 0.0, who, "inverse depth of the centroid 1/Zg = A xg + B yg + C must be > 0", izg);
  const double e1 = 4.0 * (A * n20 + B * n11);
  const double e2 = 4.0 * (A * n11 + B * n02);
  InteractionMatrix<3> L;
  // [6.34]
  L << -a * A, -a * B, a * (3.0 * izg - C), 3.0 * a * yg, -3.0 * a * xg, 0.0,
       -izg, 0.0, xg * izg + e1, xg * yg + 4.0 * n11, -(1.0 + xg * xg + 4.0 * n20), yg,
       0.0, -izg, yg * izg + e2, 1.0 + yg * yg + 4.0 * n02, -xg * yg - 4.0 * n11, -xg;
  return L;
}

Feature<3> normalized_area_centroid(const Feature<3>& area_centroid, double Z_star, double a_star) {
  constexpr const char* who = "normalized_area_centroid";
  const double a = area_centroid.s(0), xg = area_centroid.s(1), yg = area_centroid.s(2);
  require(a > 0.0 && std::isfinite(a), who, "area a must be finite and > 0", a);
  require(Z_star > 0.0 && std::isfinite(Z_star), who, "desired depth Z* must be finite and > 0", Z_star);
  require(a_star > 0.0 && std::isfinite(a_star), who, "desired area a* must be finite and > 0", a_star);
  require_finite(xg, who, "xg");
  require_finite(yg, who, "yg");
  require_finite(area_centroid.L, who, "L of (a, xg, yg)");
  // Tahri & Chaumette 2005: a_n = Z* sqrt(a*/a), x_n = a_n xg, y_n = a_n yg;
  // their L by the chain rule.
  const double an = Z_star * std::sqrt(a_star / a);
  Feature<3> f;
  f.s << an * xg, an * yg, an;
  f.L.row(2) = (-0.5 * an / a) * area_centroid.L.row(0);
  f.L.row(0) = an * area_centroid.L.row(1) + xg * f.L.row(2);
  f.L.row(1) = an * area_centroid.L.row(2) + yg * f.L.row(2);
  return f;
}

Feature<2> third_order_invariants(const Eigen::Vector4d& mu3, const Eigen::Matrix<double, 4, 6>& L_mu3) {
  constexpr const char* who = "third_order_invariants";
  require_finite(mu3, who, "third-order centred moment");
  require_finite(L_mu3, who, "L of a third-order centred moment");
  using Complex = std::complex<double>;
  const double mu30 = mu3(0), mu21 = mu3(1), mu12 = mu3(2), mu03 = mu3(3);
  const Complex c21(mu30 + mu12, mu21 + mu03), c30(mu30 - 3.0 * mu12, 3.0 * mu21 - mu03);
  const double n21 = std::norm(c21);  // |c21|^2
  require(n21 > 0.0, who, "c21 = (mu30 + mu12) + i (mu21 + mu03) must not be 0; |c21|", std::sqrt(n21));
  // q = c30 w, w = conj(c21)^3 / |c21|^4, and dq by the chain rule.
  const Complex cc = std::conj(c21);
  const Complex w = cc * cc * cc / (n21 * n21);
  const Complex q = c30 * w;
  Feature<2> f;
  f.s << q.real(), q.imag();
  for (int k = 0; k < 6; ++k) {
    const Complex dc21(L_mu3(0, k) + L_mu3(2, k), L_mu3(1, k) + L_mu3(3, k));
    const Complex dc30(L_mu3(0, k) - 3.0 * L_mu3(2, k), 3.0 * L_mu3(1, k) - L_mu3(3, k));
    const double dn21 = 2.0 * (cc * dc21).real();  // d |c21|^2
    const Complex dw = 3.0 * cc * cc * std::conj(dc21) / (n21 * n21) - 2.0 * w * dn21 / n21;
    const Complex dq = w * dc30 + c30 * dw;
    f.L(0, k) = dq.real();
    f.L(1, k) = dq.imag();
  }
  return f;
}

// ---------------------------------------------------------------- building

Moments Moments::of_polygon(const Eigen::Ref<const Eigen::Matrix2Xd>& vertices, int order) {
  require_order(order);
  const Eigen::Index n = vertices.cols();
  require(n >= 3, kWho, "a polygon needs at least 3 vertices", static_cast<double>(n));
  require_finite(vertices, kWho, "polygon vertex");

  Moments M(MomentKind::Region, order);
  dispatch_order(order, [&](auto N) { polygon_raw_moments<decltype(N)::value>(vertices, M.m_.data()); });
  // A clockwise polygon gives the opposite signs: orientation-independent.
  if (M.m_[0] < 0.0)
    for (int k = 0; k < index(0, order) + 1; ++k) M.m_[k] = -M.m_[k];

  const double w = vertices.row(0).maxCoeff() - vertices.row(0).minCoeff();
  const double h = vertices.row(1).maxCoeff() - vertices.row(1).minCoeff();
  const double extent = std::max(w, h);
  require(M.m_[0] > 1e-12 * extent * extent, kWho, "polygon area must be > 0 (zero-area or degenerate polygon)",
          M.m_[0]);
  require(!has_proper_crossing(vertices), kWho, "polygon must be simple: two of its edges cross; its signed area",
          M.m_[0]);
  M.finish();
  return M;
}

Moments Moments::of_polygon(const std::vector<Eigen::Vector2d>& vertices, int order) {
  require(vertices.size() >= 3, kWho, "a polygon needs at least 3 vertices", static_cast<double>(vertices.size()));
  return of_polygon(Eigen::Map<const Eigen::Matrix2Xd>(vertices.front().data(), 2,
                                                       static_cast<Eigen::Index>(vertices.size())),
                    order);
}

Moments Moments::of_points(const Eigen::Ref<const Eigen::Matrix2Xd>& points, int order) {
  require_order(order);
  const Eigen::Index n = points.cols();
  require(n >= 1, kWho, "discrete moments need at least 1 point", static_cast<double>(n));
  require_finite(points, kWho, "point");
  Moments M(MomentKind::Discrete, order);
  double xp[kN + 1], yp[kN + 1];
  for (Eigen::Index k = 0; k < n; ++k) {
    powers(points(0, k), order, xp);
    powers(points(1, k), order, yp);
    for (int d = 0; d <= order; ++d)
      for (int j = 0; j <= d; ++j) M.m_[index(d - j, j)] += xp[d - j] * yp[j];
  }
  M.finish();
  return M;
}

Moments Moments::of_points(const std::vector<Eigen::Vector2d>& points, int order) {
  require(!points.empty(), kWho, "discrete moments need at least 1 point", 0.0);
  return of_points(
      Eigen::Map<const Eigen::Matrix2Xd>(points.front().data(), 2, static_cast<Eigen::Index>(points.size())), order);
}

Moments Moments::of_region(const std::vector<double>& raw, int order) {
  require_order(order);
  const auto count = static_cast<std::size_t>((order + 1) * (order + 2) / 2);
  require(raw.size() == count, kWho, "raw moments: expected (order + 1)(order + 2) / 2 values, got",
          static_cast<double>(raw.size()));
  for (const double m : raw) require(std::isfinite(m), kWho, "raw moments must be finite, got", m);
  require(raw.front() > 0.0, kWho, "a region needs an area m00 > 0, got", raw.front());
  Moments M(MomentKind::Region, order);
  for (std::size_t k = 0; k < count; ++k) M.m_[k] = raw[k];
  M.finish();
  return M;
}

void Moments::finish() {
  xg_ = m_[index(1, 0)] / m_[0];
  yg_ = m_[index(0, 1)] / m_[0];
  dispatch_order(order_, [&](auto N) { centred_from_raw<decltype(N)::value>(m_.data(), xg_, yg_, mu_.data()); });
  mu_[index(1, 0)] = 0.0;  // exactly, by definition of the centroid
  mu_[index(0, 1)] = 0.0;
}

// ---------------------------------------------------------------- access

void Moments::require_index(int i, int j, const char* what) const {
  require(i >= 0, kWho, what, i);
  require(j >= 0, kWho, what, j);
  require(i + j <= order_, kWho, "moment order i + j exceeds the container's order, i + j", i + j);
}

double Moments::m_at(int i, int j) const {
  return (i < 0 || j < 0 || i + j > order_) ? 0.0 : m_[index(i, j)];
}
double Moments::mu_at(int i, int j) const {
  return (i < 0 || j < 0 || i + j > order_) ? 0.0 : mu_[index(i, j)];
}

double Moments::m(int i, int j) const {
  require_index(i, j, "moment indices i, j must be >= 0");
  return m_[index(i, j)];
}
double Moments::mu(int i, int j) const {
  require_index(i, j, "moment indices i, j must be >= 0");
  return mu_[index(i, j)];
}
double Moments::n(int i, int j) const {
  require_index(i, j, "moment indices i, j must be >= 0");
  return mu_[index(i, j)] / m_[0];  // [6.35]
}

double Moments::area() const {
  if (kind_ == MomentKind::Region) return m_[0];
  // Tahri & Chaumette 2005: the area of a discrete object is mu20 + mu02.
  require(order_ >= 2, kWho, "the area mu20 + mu02 of discrete moments needs order 2, the container's order", order_);
  const double a = mu_[index(2, 0)] + mu_[index(0, 2)];
  require(a > 0.0, kWho, "the area mu20 + mu02 of discrete moments must be > 0 (all points at one image position)",
          a);
  return a;
}

double Moments::orientation_delta() const {
  require(order_ >= 2, kWho, "orientation alpha needs moments of order 2, the container's order", order_);
  const double mu20 = mu_[index(2, 0)], mu11 = mu_[index(1, 1)], mu02 = mu_[index(0, 2)];
  const double delta = (mu20 - mu02) * (mu20 - mu02) + 4.0 * mu11 * mu11;
  const double ratio = std::sqrt(delta) / (mu20 + mu02);
  require(mu20 + mu02 > 0.0 && ratio > 1e-9, kWho,
          "orientation alpha undefined (mu20 == mu02 and mu11 == 0): sqrt((mu20-mu02)^2 + 4 mu11^2)/(mu20+mu02) "
          "must be > 1e-9",
          mu20 + mu02 > 0.0 ? ratio : 0.0);
  return delta;
}

double Moments::orientation() const {
  orientation_delta();
  // [6.39], with atan2 for the quadrant.
  return 0.5 * std::atan2(2.0 * mu_[index(1, 1)], mu_[index(2, 0)] - mu_[index(0, 2)]);
}

// ---------------------------------------------------------------- interaction

void Moments::require_interaction(int feature_order, const InverseDepthPlane& plane, const char* what) const {
  require(order_ >= feature_order + 1, kWho, what, order_);
  require_finite(plane.A, kWho, "plane A");
  require_finite(plane.B, kWho, "plane B");
  require_finite(plane.C, kWho, "plane C");
  const double izg = plane.inverse_depth(xg_, yg_);
  require(izg > 0.0, kWho, "inverse depth of the centroid 1/Zg = A xg + B yg + C must be > 0", izg);
}

// Region [6.36], derived from d/dt of the integral over the moving region:
// m_ij_dot = integral of (grad(x^i y^j) . x_dot + x^i y^j div(x_dot)), x_dot
// of [6.16] with 1/Z = Ax + By + C. Discrete moments keep the first term only
// (a sum over points has no area element): they are the region ones without
// the divergence terms (-A m_ij, -B m_ij, 3A m_{i+1,j} + 3B m_{i,j+1} + 2C m_ij,
// 3 m_{i,j+1}, -3 m_{i+1,j}, 0).
RowVector6 Moments::interaction_m_unchecked(int i, int j, const InverseDepthPlane& plane) const {
  const double A = plane.A, B = plane.B, C = plane.C;
  const double mij = m_at(i, j);
  const double k = i + j;
  RowVector6 L;
  L(0) = -i * (A * mij + B * m_at(i - 1, j + 1) + C * m_at(i - 1, j));
  L(1) = -j * (A * m_at(i + 1, j - 1) + B * mij + C * m_at(i, j - 1));
  L(2) = k * (A * m_at(i + 1, j) + B * m_at(i, j + 1) + C * mij);
  L(3) = k * m_at(i, j + 1) + j * m_at(i, j - 1);
  L(4) = -k * m_at(i + 1, j) - i * m_at(i - 1, j);
  L(5) = i * m_at(i - 1, j + 1) - j * m_at(i + 1, j - 1);
  if (kind_ == MomentKind::Region) {
    // [6.36]: the divergence terms.
    L(0) -= A * mij;
    L(1) -= B * mij;
    L(2) += 3.0 * (A * m_at(i + 1, j) + B * m_at(i, j + 1)) + 2.0 * C * mij;
    L(3) += 3.0 * m_at(i, j + 1);
    L(4) -= 3.0 * m_at(i + 1, j);
  }
  return L;
}

RowVector6 Moments::interaction_m(int i, int j, const InverseDepthPlane& plane) const {
  require_index(i, j, "moment indices i, j must be >= 0");
  require_interaction(i + j, plane,
                      "the interaction matrix of m_ij needs moments of order i + j + 1; the container's order");
  return interaction_m_unchecked(i, j, plane);
}

RowVector6 Moments::interaction_mu_unchecked(int i, int j, const InverseDepthPlane& plane) const {
  const double A = plane.A, B = plane.B, C = plane.C;
  RowVector6 L;
  if (kind_ == MomentKind::Region) {
    const double a = m_[0];
    const double n20 = mu_at(2, 0) / a, n11 = mu_at(1, 1) / a, n02 = mu_at(0, 2) / a;
    const double muij = mu_at(i, j);
    const double k = i + j;
    // [6.38]
    L(3) = (k + 3) * mu_at(i, j + 1) + i * xg_ * mu_at(i - 1, j + 1) + (i + 2 * j + 3) * yg_ * muij -
           4.0 * i * n11 * mu_at(i - 1, j) - 4.0 * j * n02 * mu_at(i, j - 1);
    L(4) = -(k + 3) * mu_at(i + 1, j) - (2 * i + j + 3) * xg_ * muij - j * yg_ * mu_at(i + 1, j - 1) +
           4.0 * i * n20 * mu_at(i - 1, j) + 4.0 * j * n11 * mu_at(i, j - 1);
    L(5) = i * mu_at(i - 1, j + 1) - j * mu_at(i + 1, j - 1);
    L(0) = -(i + 1) * A * muij - i * B * mu_at(i - 1, j + 1);
    L(1) = -j * A * mu_at(i + 1, j - 1) - (j + 1) * B * muij;
    L(2) = -A * L(4) + B * L(3) + (k + 2) * C * muij;
    return L;
  }
  // Discrete: chain rule of mu_ij = sum_{k,l} C(i,k) C(j,l) (-xg)^(i-k) (-yg)^(j-l) m_kl,
  // with d mu_ij / d xg = -i mu_{i-1,j}, d mu_ij / d yg = -j mu_{i,j-1}, and
  // L_xg = (L_m10 - xg L_m00) / m00.
  double px[kN + 1], py[kN + 1];
  powers(-xg_, i, px);
  powers(-yg_, j, py);
  L.setZero();
  for (int k = 0; k <= i; ++k)
    for (int l = 0; l <= j; ++l)
      L += (kBinom.c[i][k] * kBinom.c[j][l] * px[i - k] * py[j - l]) * interaction_m_unchecked(k, l, plane);
  const RowVector6 L_m00 = interaction_m_unchecked(0, 0, plane);
  const RowVector6 L_xg = (interaction_m_unchecked(1, 0, plane) - xg_ * L_m00) / m_[0];
  const RowVector6 L_yg = (interaction_m_unchecked(0, 1, plane) - yg_ * L_m00) / m_[0];
  L -= i * mu_at(i - 1, j) * L_xg + j * mu_at(i, j - 1) * L_yg;
  return L;
}

RowVector6 Moments::interaction_mu(int i, int j, const InverseDepthPlane& plane) const {
  require_index(i, j, "moment indices i, j must be >= 0");
  require_interaction(i + j, plane,
                      "the interaction matrix of mu_ij needs moments of order i + j + 1; the container's order");
  return interaction_mu_unchecked(i, j, plane);
}

RowVector6 Moments::interaction_area(const InverseDepthPlane& plane) const {
  if (kind_ == MomentKind::Region) {
    require_interaction(1, plane, "the interaction matrix of a needs moments of order 2; the container's order");
    return area_centroid_interaction(m_[0], xg_, yg_, mu_[index(2, 0)] / m_[0], mu_[index(1, 1)] / m_[0],
                                     mu_[index(0, 2)] / m_[0], plane)
        .row(0);  // [6.34]
  }
  require_interaction(2, plane,
                      "the interaction matrix of the discrete area mu20 + mu02 needs moments of order 3; the "
                      "container's order");
  area();  // > 0
  // Tahri & Chaumette 2005: a = mu20 + mu02, L by the chain rule of [6.37].
  return interaction_mu_unchecked(2, 0, plane) + interaction_mu_unchecked(0, 2, plane);
}

InteractionMatrix<2> Moments::interaction_centroid(const InverseDepthPlane& plane) const {
  require_interaction(1, plane, "the interaction matrix of (xg, yg) needs moments of order 2; the container's order");
  const double a = m_[0];
  if (kind_ == MomentKind::Region)
    return area_centroid_interaction(a, xg_, yg_, mu_[index(2, 0)] / a, mu_[index(1, 1)] / a,
                                     mu_[index(0, 2)] / a, plane)
        .bottomRows<2>();  // [6.34]
  InteractionMatrix<2> L;
  L.row(0) = interaction_m_unchecked(1, 0, plane) / a;  // xg = m10 / N, N constant
  L.row(1) = interaction_m_unchecked(0, 1, plane) / a;
  return L;
}

InteractionMatrix<3> Moments::interaction_area_centroid(const InverseDepthPlane& plane) const {
  if (kind_ == MomentKind::Region) {
    require_interaction(1, plane,
                        "the interaction matrix of (a, xg, yg) needs moments of order 2; the container's order");
    const double a = m_[0];
    return area_centroid_interaction(a, xg_, yg_, mu_[index(2, 0)] / a, mu_[index(1, 1)] / a,
                                     mu_[index(0, 2)] / a, plane);  // [6.34]
  }
  InteractionMatrix<3> L;
  L.row(0) = interaction_area(plane);
  L.bottomRows<2>() = interaction_centroid(plane);
  return L;
}

RowVector6 Moments::interaction_orientation(const InverseDepthPlane& plane) const {
  require_interaction(2, plane,
                      "the interaction matrix of alpha needs moments of order 3; the container's order");
  const double delta = orientation_delta();
  const double mu20 = mu_[index(2, 0)], mu11 = mu_[index(1, 1)], mu02 = mu_[index(0, 2)];
  RowVector6 L;
  if (kind_ == MomentKind::Region) {
    const double mu30 = mu_[index(3, 0)], mu21 = mu_[index(2, 1)], mu12 = mu_[index(1, 2)],
                 mu03 = mu_[index(0, 3)];
    const double A = plane.A, B = plane.B;
    // [6.40]
    const double ca = mu11 * (mu20 + mu02) / delta;
    const double cb = (2.0 * mu11 * mu11 + mu02 * (mu02 - mu20)) / delta;
    const double cc = (2.0 * mu11 * mu11 + mu20 * (mu20 - mu02)) / delta;
    const double cd = 5.0 * (mu12 * (mu20 - mu02) + mu11 * (mu03 - mu21)) / delta;
    const double ce = 5.0 * (mu21 * (mu02 - mu20) + mu11 * (mu30 - mu12)) / delta;
    L(0) = ca * A + cb * B;
    L(1) = -cc * A - ca * B;
    L(3) = -cb * xg_ + ca * yg_ + cd;
    L(4) = ca * xg_ - cc * yg_ + ce;
    L(2) = -A * L(4) + B * L(3);
    L(5) = -1.0;
    return L;
  }
  // Discrete: d alpha = ((mu20 - mu02) d mu11 - mu11 (d mu20 - d mu02)) / Delta, from [6.39].
  L = ((mu20 - mu02) * interaction_mu_unchecked(1, 1, plane) -
       mu11 * (interaction_mu_unchecked(2, 0, plane) - interaction_mu_unchecked(0, 2, plane))) /
      delta;
  return L;
}

Feature<3> Moments::area_centroid_feature(const InverseDepthPlane& plane) const {
  Feature<3> f;
  f.L = interaction_area_centroid(plane);
  f.s << area(), xg_, yg_;
  return f;
}

Feature<2> Moments::third_order_invariants(const InverseDepthPlane& plane) const {
  require_interaction(3, plane,
                      "the interaction matrix of the third-order invariants needs moments of order 4; the container's "
                      "order");
  const Eigen::Vector4d mu3(mu_[index(3, 0)], mu_[index(2, 1)], mu_[index(1, 2)], mu_[index(0, 3)]);
  const double c21 = std::hypot(mu3(0) + mu3(2), mu3(1) + mu3(3));
  const double c11 = mu_[index(2, 0)] + mu_[index(0, 2)];
  const double scale = c11 * std::sqrt(c11 / m_[0]);  // of a third-order moment
  require(c21 > 1e-9 * scale, kWho,
          "third-order invariants undefined (c21 = 0, e.g. a centrally symmetric object): |c21| / ((mu20 + "
          "mu02)^(3/2) / sqrt(m00)) must be > 1e-9",
          scale > 0.0 ? c21 / scale : 0.0);
  Eigen::Matrix<double, 4, 6> L_mu3;
  L_mu3.row(0) = interaction_mu_unchecked(3, 0, plane);
  L_mu3.row(1) = interaction_mu_unchecked(2, 1, plane);
  L_mu3.row(2) = interaction_mu_unchecked(1, 2, plane);
  L_mu3.row(3) = interaction_mu_unchecked(0, 3, plane);
  return servosim::third_order_invariants(mu3, L_mu3);
}

Feature<3> Moments::normalized_feature(double Z_star, double a_star, const InverseDepthPlane& plane) const {
  return normalized_area_centroid(area_centroid_feature(plane), Z_star, a_star);  // Tahri & Chaumette 2005
}

Feature<1> Moments::orientation_feature(const InverseDepthPlane& plane) const {
  Feature<1> f;
  f.L = interaction_orientation(plane);
  f.s(0) = orientation();
  return f;
}

}  // namespace servosim
