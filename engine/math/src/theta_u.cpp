#include "servosim/math/theta_u.hpp"

#include <algorithm>
#include <cmath>

#include "servosim/math/check.hpp"
#include "servosim/math/se3.hpp"

namespace servosim {

double sinc(double x) {
  return std::abs(x) < 1e-4 ? 1.0 - x * x / 6.0 : std::sin(x) / x;
}

Vector3 theta_u_from_rotation(const Matrix3& R) {
  require_finite(R, "theta_u_from_rotation", "R");
  const double orthonormality = (R.transpose() * R - Matrix3::Identity()).norm();
  require(orthonormality <= 1e-6, "theta_u_from_rotation", "R must be orthonormal, |R^T R - I|", orthonormality);
  require(R.determinant() > 0.0, "theta_u_from_rotation", "R must have det +1, det", R.determinant());

  // vee(R - R^T)/2 = sin(theta) u and (tr R - 1)/2 = cos(theta): atan2 keeps
  // theta accurate at both ends, where acos alone loses half the digits.
  const Vector3 s = vee(R);  // = sin(theta) u
  const double c = std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0);
  const double theta = std::atan2(s.norm(), c);

  if (theta < M_PI - 1e-2) {
    return s / sinc(theta);  // [6.44]: theta u = vee(R - R^T) / (2 sinc theta)
  }
  // Near pi, sin(theta) vanishes: take u from the symmetric part,
  // (R + R^T)/2 = cos(theta) I + (1 - cos(theta)) u u^T, whose column of largest
  // diagonal is u up to sign; at theta = pi this is the eigenvector of R for the
  // eigenvalue 1.
  const Matrix3 uuT = (0.5 * (R + R.transpose()) - c * Matrix3::Identity()) / (1.0 - c);
  Eigen::Index k;
  uuT.diagonal().maxCoeff(&k);
  Vector3 u = uuT.col(k) / std::sqrt(std::max(uuT(k, k), 1e-300));
  u.normalize();
  if (u.dot(s) < 0.0) u = -u;  // sign from sin(theta) u while it is measurable
  return theta * u;
}

Matrix3 rotation_from_theta_u(const Vector3& theta_u) {
  require_finite(theta_u, "rotation_from_theta_u", "theta_u");
  const double theta = theta_u.norm();
  const Matrix3 W = skew(theta_u);
  const double b = theta < 1e-4 ? 0.5 - theta * theta / 24.0 : (1.0 - std::cos(theta)) / (theta * theta);
  return Matrix3::Identity() + sinc(theta) * W + b * W * W;
}

}  // namespace servosim
