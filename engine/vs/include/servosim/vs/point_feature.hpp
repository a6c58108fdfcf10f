// 2-D image point features (chapter section 6.2.4.1, [6.12]-[6.20]).
//
// A camera-frame point X = (X, Y, Z) projects to normalized coordinates
// x = X/Z, y = Y/Z [6.12]; pixels are xp = cx + fx x, yp = cy + fy y [6.18].
// The interaction matrices map the camera twist v = (v, omega), camera frame,
// to the image velocity of the point of a static scene.
#pragma once

#include <cmath>

#include "servosim/math/check.hpp"
#include "servosim/math/types.hpp"
#include "servosim/vs/feature.hpp"

namespace servosim {

// Interaction matrix of a normalized image point (x, y) of depth Z > 0 [6.16]:
//
//   L_x = [ -1/Z    0   x/Z    x*y   -(1+x^2)   y ]
//         [   0   -1/Z  y/Z  1+y^2    -x*y     -x ]
//
// Inline and allocation-free (it sits in the control loop). Throws
// std::invalid_argument when Z <= 0 or a value is not finite.
inline InteractionMatrix<2> point_interaction(double x, double y, double Z) {
  require(Z > 0.0 && std::isfinite(Z), "point_interaction", "depth Z must be finite and > 0", Z);
  require_finite(x, "point_interaction", "x");
  require_finite(y, "point_interaction", "y");
  const double iz = 1.0 / Z;
  InteractionMatrix<2> L;
  // [6.16]
  L << -iz, 0.0, x * iz, x * y, -(1.0 + x * x), y,
       0.0, -iz, y * iz, 1.0 + y * y, -x * y, -x;
  return L;
}

// Stacked interaction matrix of N points, s = (x1, y1, ..., xN, yN), depths
// Z = (Z1, ..., ZN): rows 2i, 2i+1 are point_interaction(x_i, y_i, Z_i).
// Fixed-size, no allocation.
template <int N>
InteractionMatrix<2 * N> points_interaction(const Eigen::Matrix<double, 2 * N, 1>& s,
                                            const Eigen::Matrix<double, N, 1>& Z) {
  static_assert(N > 0, "points_interaction: N must be > 0");
  InteractionMatrix<2 * N> L;
  for (int i = 0; i < N; ++i) L.template middleRows<2>(2 * i) = point_interaction(s(2 * i), s(2 * i + 1), Z(i));
  return L;
}

// The point feature of a camera-frame 3-D point cX: s = (X/Z, Y/Z) [6.12] and
// L_x [6.16] at its true depth Z. Throws when cX is not finite or Z <= 0
// (the point is behind the camera or on its focal plane).
Feature<2> point_feature(const Vector3& cX);

// Pixel <-> normalized coordinates: x = (xp - cx)/fx, y = (yp - cy)/fy [6.17]
// and xp = cx + fx x, yp = cy + fy y [6.18]. Throw unless fx, fy > 0 and all
// values are finite.
Eigen::Vector2d pixel_to_normalized(double xp, double yp, const Intrinsics& K);
Eigen::Vector2d normalized_to_pixel(double x, double y, const Intrinsics& K);

// Interaction matrix of a point in pixels (xp, yp), depth Z [6.19]:
//
//   L_xp = diag(fx, fy) L_x(x, y, Z),  (x, y) from (xp, yp) by [6.17].
InteractionMatrix<2> point_interaction_px(double xp, double yp, double Z, const Intrinsics& K);

// The point feature in pixels of a camera-frame point cX: s = (xp, yp) [6.18]
// and L_xp [6.19] at its true depth.
Feature<2> point_feature_px(const Vector3& cX, const Intrinsics& K);

// Zoom column [6.20]: d(xp, yp)/df for a camera whose focal length f drives
// both fx = f/lx and fy = f/ly (fixed pixel sizes lx, ly), at the current f:
//
//   d(xp, yp)/df = ( (xp - cx)/f , (yp - cy)/f ),
//
// so that (xp, yp)_dot = L_xp v + point_zoom_column_px(...) f_dot.
// Only cx, cy of K are used. Throws unless f > 0 and values are finite.
Eigen::Vector2d point_zoom_column_px(double xp, double yp, double f, const Intrinsics& K);

}  // namespace servosim
