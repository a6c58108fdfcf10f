// Brown's radial-tangential lens distortion, in OpenCV's order and formula
// (k1, k2, p1, p2, k3), on normalized image coordinates x = (X/Z, Y/Z):
//   r2 = x^2 + y^2, radial = 1 + k1 r2 + k2 r2^2 + k3 r2^3,
//   x_d = x radial + 2 p1 x y + p2 (r2 + 2 x^2),
//   y_d = y radial + p1 (r2 + 2 y^2) + 2 p2 x y,
// and the pixel u = cx + fx x_d, v = cy + fy y_d. All zero: no distortion.
// Header-only, Eigen alone: the renderer and the sensors share one model.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>

#include <array>
#include <cmath>

namespace servosim::render {

using Distortion = std::array<double, 5>;  // k1, k2, p1, p2, k3

inline bool has_distortion(const Distortion& k) {
  for (const double c : k)
    if (c != 0.0) return true;
  return false;
}

// The forward model: undistorted normalized coordinates to distorted ones.
inline Eigen::Vector2d distort(const Eigen::Vector2d& x_undistorted, const Distortion& k) {
  const double x = x_undistorted.x(), y = x_undistorted.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k[0] + r2 * (k[1] + r2 * k[4]));
  return {x * radial + 2.0 * k[2] * x * y + k[3] * (r2 + 2.0 * x * x),
          y * radial + k[2] * (r2 + 2.0 * y * y) + 2.0 * k[3] * x * y};
}

// d x_d / d x_undistorted, 2 x 2.
inline Eigen::Matrix2d distortion_jacobian(const Eigen::Vector2d& x_undistorted, const Distortion& k) {
  const double x = x_undistorted.x(), y = x_undistorted.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k[0] + r2 * (k[1] + r2 * k[4]));
  const double d_radial = k[0] + r2 * (2.0 * k[1] + 3.0 * r2 * k[4]);  // d radial / d r2
  const double cross = 2.0 * x * y * d_radial + 2.0 * k[2] * x + 2.0 * k[3] * y;
  Eigen::Matrix2d J;
  J << radial + 2.0 * x * x * d_radial + 2.0 * k[2] * y + 6.0 * k[3] * x, cross,  //
      cross, radial + 2.0 * y * y * d_radial + 6.0 * k[2] * y + 2.0 * k[3] * x;
  return J;
}

// The inverse: the undistorted point whose distort() is x_distorted. A few
// fixed-point steps x <- (x_d - tangential(x)) / radial(x) (OpenCV's
// undistortPoints), then Newton's method on distort(x) = x_d to the
// doubles' precision. Where the model folds over (no inverse, far outside
// a real lens's field) the result is the last iterate: check it with
// distort() when that matters.
inline Eigen::Vector2d undistort(const Eigen::Vector2d& x_distorted, const Distortion& k) {
  if (!has_distortion(k)) return x_distorted;
  Eigen::Vector2d x = x_distorted;
  for (int i = 0; i < 5; ++i) {
    const double r2 = x.squaredNorm();
    const double radial = 1.0 + r2 * (k[0] + r2 * (k[1] + r2 * k[4]));
    const Eigen::Vector2d tangential(2.0 * k[2] * x.x() * x.y() + k[3] * (r2 + 2.0 * x.x() * x.x()),
                                     k[2] * (r2 + 2.0 * x.y() * x.y()) + 2.0 * k[3] * x.x() * x.y());
    if (!(std::abs(radial) > 1e-12)) break;
    x = (x_distorted - tangential) / radial;
  }
  double norm = (distort(x, k) - x_distorted).norm();
  for (int i = 0; i < 20 && norm > 0.0; ++i) {
    const Eigen::Matrix2d J = distortion_jacobian(x, k);
    if (!(std::abs(J.determinant()) > 1e-12)) break;
    const Eigen::Vector2d next = x - J.inverse() * (distort(x, k) - x_distorted);
    const double next_norm = (distort(next, k) - x_distorted).norm();
    if (!(next_norm < norm)) break;  // converged to rounding (or diverging): keep the best
    x = next;
    norm = next_norm;
  }
  return x;
}

}  // namespace servosim::render
