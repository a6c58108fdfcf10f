// Image moments of a planar region, and of a cloud of image points
// (chapter section 6.2.4.3, [6.33]-[6.40]).
//
// Raw moments m_ij = integral over the region D of x^i y^j dx dy [6.33] (order
// i + j), centred moments mu_ij = integral of (x - xg)^i (y - yg)^j [6.37],
// area a = m00 (of points: mu20 + mu02, below), centre of gravity
// xg = m10/m00, yg = m01/m00, normalized centred moments n_ij = mu_ij / m00
// [6.35], orientation
// alpha = 1/2 atan2(2 mu11, mu20 - mu02) [6.39]. Coordinates are normalized.
//
// Two kinds of moments live in the same container:
//  - MomentKind::Region: the exact moments of a simple polygon (a segmented
//    region, or the image of a planar polygon: the image of a planar polygon
//    is the polygon of the projected vertices). Their interaction matrices
//    [6.34], [6.36], [6.38], [6.40] hold for a region lying on the plane
//    1/Z = A x + B y + C [6.25].
//  - MomentKind::Discrete: m_ij = sum_k x_k^i y_k^j over N image points
//    (m00 = N). The region formulas do not hold for them (there is no area
//    element whose change must be counted); their interaction matrices are
//    derived below from the point's [6.16] with 1/Z_k = A x_k + B y_k + C.
//    Their area feature is a = mu20 + mu02 (Tahri & Chaumette, "Point-based
//    and region-based image moments for visual servoing of planar objects",
//    IEEE T-RO 2005; ViSP's vpMomentArea for discrete objects): N is
//    constant, a = mu20 + mu02 scales as 1/Z^2 like a region's m00.
//
// The normalised features of the same paper, x_n = a_n xg, y_n = a_n yg,
// a_n = Z* sqrt(a*/a), decouple the translations: for an object plane
// parallel to the image at depth Z, with Z* and a* those of a desired view
// in which it is parallel too, a_n = Z and their L has the translation block
// -I3 (normalized_area_centroid).
//
// The translation columns of the interaction matrix of a moment of order
// i + j need moments of order i + j + 1: a container built with order N gives
// interaction matrices of moments of order <= N - 1 (checked, throws).
#pragma once

#include <array>
#include <vector>

#include "servosim/math/types.hpp"
#include "servosim/vs/feature.hpp"

namespace servosim {

// Interaction matrix of s = (a, xg, yg): area and centre of gravity of a
// region lying on the plane 1/Z = A x + B y + C [6.34]:
//
//   L_a  = [ -aA  -aB  a(3/Zg - C)  3a yg  -3a xg  0 ]
//   L_xg = [ -1/Zg  0  xg/Zg + e1  xg yg + 4n11  -(1 + xg^2 + 4n20)  yg ]
//   L_yg = [ 0  -1/Zg  yg/Zg + e2  1 + yg^2 + 4n02  -xg yg - 4n11  -xg ]
//
// with 1/Zg = A xg + B yg + C, e1 = 4(A n20 + B n11), e2 = 4(A n11 + B n02),
// n_ij = mu_ij / a [6.35]. For a point (n_ij = 0, A = B = 0) the last two rows
// are [6.16]. Usable without a Moments object (e.g. with an ellipse's
// moments). Allocation-free. Throws unless a > 0, 1/Zg > 0 and all values are
// finite.
InteractionMatrix<3> area_centroid_interaction(double a, double xg, double yg, double n20, double n11, double n02,
                                               const InverseDepthPlane& plane);

// The normalised area and centroid of Tahri & Chaumette, "Point-based and
// region-based image moments for visual servoing of planar objects", IEEE
// T-RO 2005, from the area feature a (m00 of a region, mu20 + mu02 of points)
// and the centroid, with their L (rows of `area_centroid`: a, xg, yg):
//
//   a_n = Z* sqrt(a*/a),  x_n = a_n xg,  y_n = a_n yg,
//   L_an = -a_n / (2a) L_a                 (d a_n / d a = -a_n / (2a))
//   L_xn = a_n L_xg + xg L_an,  L_yn = a_n L_yg + yg L_an
//
// s = (x_n, y_n, a_n). Z* and a* are constants: the desired depth of the
// object and the desired area. Where the object plane is parallel to the
// image (A = B = 0 [6.25]) at depth Z, a Z^2 is constant (a region's area
// and mu20 + mu02 of points both scale as 1/Z^2), so a_n = Z when Z* and a*
// come from a parallel desired view; then L_an = (0, 0, -1, ...) and
// L_xn = (-1, 0, 0, ...), L_yn = (0, -1, 0, ...) by [6.34] with
// e1 = e2 = 0: the translation block is -I3. Allocation-free. Throws unless
// a, a* and Z* are finite and > 0 and the rest finite.
Feature<3> normalized_area_centroid(const Feature<3>& area_centroid, double Z_star, double a_star);

// q = c30 conj(c21)^3 / |c21|^4 of Moments::third_order_invariants, s =
// (Re q, Im q), from the third-order centred moments mu3 = (mu30, mu21,
// mu12, mu03) and their L (rows in the same order), by the chain rule
// written there. For moments of an image mapped by x' = kx x + bx,
// y' = ky y + by, pass the mapped moments and their L. Throws unless all
// are finite and c21 != 0.
Feature<2> third_order_invariants(const Eigen::Vector4d& mu3, const Eigen::Matrix<double, 4, 6>& L_mu3);

enum class MomentKind { Region, Discrete };

// Moments m_ij, mu_ij of every order i + j <= order(), with their interaction
// matrices. Fixed-size storage: building one and asking for its features
// allocates nothing.
class Moments {
 public:
  static constexpr int kMaxOrder = 8;

  // Exact moments, up to `order` (1..kMaxOrder), of the simple polygon whose
  // vertices are the columns of `vertices` (2 x n, n >= 3, normalized image
  // coordinates, the closing edge from the last vertex to the first is
  // implied). Closed form by Green's theorem (a sum over the triangles from
  // the origin to each edge). Orientation-independent: clockwise and
  // counter-clockwise vertex orders give the same moments and a positive area.
  // Throws (naming "image_moments" and the value) on fewer than 3 vertices,
  // a non-finite vertex, zero area (|a| <= 1e-12 * bounding-box extent^2), or
  // two non-adjacent edges that cross properly (an O(n^2) check; touching
  // edges and a vertex on another edge are not detected).
  static Moments of_polygon(const Eigen::Ref<const Eigen::Matrix2Xd>& vertices, int order);
  static Moments of_polygon(const std::vector<Eigen::Vector2d>& vertices, int order);

  // Discrete moments m_ij = sum_k x_k^i y_k^j of the points (columns, n >= 1),
  // up to `order` (1..kMaxOrder). Throws on no point or a non-finite one.
  static Moments of_points(const Eigen::Ref<const Eigen::Matrix2Xd>& points, int order);
  static Moments of_points(const std::vector<Eigen::Vector2d>& points, int order);

  // A region's moments from its raw moments m_ij, i + j <= order (1..kMaxOrder),
  // stored by order, j rising within one: m00, m10, m01, m20, m11, m02, m30, ...
  // (measured, e.g. from a rendered image's pixels). Throws unless `raw` has
  // (order + 1)(order + 2) / 2 finite values and m00 > 0.
  static Moments of_region(const std::vector<double>& raw, int order);

  MomentKind kind() const { return kind_; }
  int order() const { return order_; }

  // Raw moment m_ij [6.33] (or its discrete sum). Throws unless i, j >= 0 and
  // i + j <= order().
  double m(int i, int j) const;
  // Centred moment mu_ij [6.37], from the raw ones by the binomial expansion
  // mu_ij = sum_{k<=i, l<=j} C(i,k) C(j,l) (-xg)^(i-k) (-yg)^(j-l) m_kl.
  double mu(int i, int j) const;
  // n_ij = mu_ij / m00 [6.35] (m00 = a for a Region, N for Discrete moments).
  double n(int i, int j) const;
  // The area feature a: m00 for a Region; mu20 + mu02 for Discrete moments
  // (Tahri & Chaumette 2005; m(0, 0) stays N), which needs order() >= 2
  // (throws otherwise). Throws unless a > 0 (discrete: not all points at
  // one image position).
  double area() const;
  double xg() const { return xg_; }      // m10 / m00
  double yg() const { return yg_; }      // m01 / m00
  // alpha = 1/2 atan2(2 mu11, mu20 - mu02) [6.39], in (-pi/2, pi/2]. Needs
  // order() >= 2; throws when it is undefined: mu20 == mu02 and mu11 == 0,
  // tested as sqrt((mu20 - mu02)^2 + 4 mu11^2) <= 1e-9 (mu20 + mu02).
  double orientation() const;

  // The interaction matrices on the plane 1/Z = A x + B y + C [6.25]. Each
  // throws unless the plane is finite and 1/Zg = A xg + B yg + C > 0 (the
  // centroid of a visible region, or of visible points, is in front of the
  // camera), and unless order() is at least the feature's order + 1.

  // L of m_ij: [6.36] for a Region; for Discrete moments (see the .cpp):
  //   [ -i(A m_ij + B m_{i-1,j+1} + C m_{i-1,j})
  //     -j(A m_{i+1,j-1} + B m_ij + C m_{i,j-1})
  //     (i+j)(A m_{i+1,j} + B m_{i,j+1} + C m_ij)
  //     (i+j) m_{i,j+1} + j m_{i,j-1}
  //     -(i+j) m_{i+1,j} - i m_{i-1,j}
  //     i m_{i-1,j+1} - j m_{i+1,j-1} ]
  RowVector6 interaction_m(int i, int j, const InverseDepthPlane& plane) const;
  // L of mu_ij: [6.38] for a Region; the chain rule of the binomial expansion
  // for Discrete moments.
  RowVector6 interaction_mu(int i, int j, const InverseDepthPlane& plane) const;
  // L of the area a: the first row of [6.34] for a Region (order >= 2); for
  // Discrete moments L_a = L_mu20 + L_mu02 (order >= 3, a being of order 2).
  RowVector6 interaction_area(const InverseDepthPlane& plane) const;
  // L of (xg, yg): the last two rows of [6.34] for a Region; for Discrete
  // moments L_xg = L_m10 / N, L_yg = L_m01 / N. Order >= 2.
  InteractionMatrix<2> interaction_centroid(const InverseDepthPlane& plane) const;
  // L of (a, xg, yg): the two above stacked (Region: [6.34]).
  InteractionMatrix<3> interaction_area_centroid(const InverseDepthPlane& plane) const;
  // L of alpha: [6.40] for a Region; for Discrete moments
  //   L_alpha = ((mu20 - mu02) L_mu11 - mu11 (L_mu20 - L_mu02)) / Delta,
  //   Delta = (mu20 - mu02)^2 + 4 mu11^2.
  RowVector6 interaction_orientation(const InverseDepthPlane& plane) const;

  // The features with their interaction matrices.
  Feature<3> area_centroid_feature(const InverseDepthPlane& plane) const;
  Feature<1> orientation_feature(const InverseDepthPlane& plane) const;
  // Two invariants of third order for the rotations wx, wy, after Tahri &
  // Chaumette 2005 (combinations of moments that do not change under the
  // image's translations, rotation about the origin and scaling, i.e. under
  // vx, vy, vz, wz when the object plane is parallel to the image; this pair
  // is this project's, written with complex moments). With the centred
  // complex moments c_pq = sum or integral of (x~ + i y~)^p (x~ - i y~)^q,
  // x~ = x - xg, y~ = y - yg,
  //   c21 = (mu30 + mu12) + i (mu21 + mu03),
  //   c30 = (mu30 - 3 mu12) + i (3 mu21 - mu03),
  //   q = c30 conj(c21)^3 / |c21|^4,  s = (Re q, Im q) ("qx", "qy").
  // An image rotation by phi multiplies c_pq by e^(i (p - q) phi) and a
  // scaling by k multiplies it by k^(p + q + 2) (region) or k^(p + q)
  // (points): q keeps its value. L by the chain rule of L_mu30 ... L_mu03
  // ([6.38]; the discrete chain rule for points): with w = conj(c21)^3 / |c21|^4,
  //   dq = w dc30 + c30 (3 conj(c21)^2 conj(dc21) / |c21|^4
  //                      - 4 conj(c21)^3 Re(conj(c21) dc21) / |c21|^6).
  // Parallel plane (A = B = 0): L = (0, 0, 0, *, *, 0). Needs order() >= 4;
  // throws when q is undefined: |c21| <= 1e-9 (mu20 + mu02)^(3/2) / sqrt(m00)
  // (e.g. a centrally symmetric object: every odd moment is 0).
  Feature<2> third_order_invariants(const InverseDepthPlane& plane) const;

  // s = (x_n, y_n, a_n) of Tahri & Chaumette 2005 with Z* the desired depth
  // and a* the desired area (area() of the desired image):
  // normalized_area_centroid(area_centroid_feature(plane), Z_star, a_star).
  // Same order requirements as interaction_area_centroid.
  Feature<3> normalized_feature(double Z_star, double a_star, const InverseDepthPlane& plane) const;

 private:
  static constexpr int kSize = (kMaxOrder + 1) * (kMaxOrder + 2) / 2;
  static constexpr int index(int i, int j) { return (i + j) * (i + j + 1) / 2 + j; }

  Moments(MomentKind kind, int order) : kind_(kind), order_(order) {}
  void finish();  // centroid and centred moments from the raw ones
  void require_index(int i, int j, const char* what) const;
  void require_interaction(int feature_order, const InverseDepthPlane& plane, const char* what) const;
  // Unchecked accessors: 0 outside 0 <= i, j and i + j <= order().
  double m_at(int i, int j) const;
  double mu_at(int i, int j) const;
  RowVector6 interaction_m_unchecked(int i, int j, const InverseDepthPlane& plane) const;
  RowVector6 interaction_mu_unchecked(int i, int j, const InverseDepthPlane& plane) const;
  double orientation_delta() const;  // Delta, after checking alpha is defined

  MomentKind kind_;
  int order_;
  double xg_ = 0.0;
  double yg_ = 0.0;
  std::array<double, kSize> m_{};
  std::array<double, kSize> mu_{};
};

}  // namespace servosim
