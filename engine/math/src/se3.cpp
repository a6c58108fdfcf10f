#include "servosim/math/se3.hpp"

#include <cmath>

#include "servosim/math/check.hpp"
#include "servosim/math/theta_u.hpp"

namespace servosim {

Matrix3 skew(const Vector3& w) {
  Matrix3 S;
  S << 0.0, -w.z(), w.y(),  //
      w.z(), 0.0, -w.x(),   //
      -w.y(), w.x(), 0.0;
  return S;
}

Vector3 vee(const Matrix3& S) {
  return 0.5 * Vector3(S(2, 1) - S(1, 2), S(0, 2) - S(2, 0), S(1, 0) - S(0, 1));
}

namespace {

// (1 - cos t) / t^2 and (t - sin t) / t^3, with their series below 1e-4.
double one_minus_cos_over_sq(double t) {
  return t < 1e-4 ? 0.5 - t * t / 24.0 : (1.0 - std::cos(t)) / (t * t);
}
double t_minus_sin_over_cube(double t) {
  return t < 1e-4 ? 1.0 / 6.0 - t * t / 120.0 : (t - std::sin(t)) / (t * t * t);
}

}  // namespace

Pose se3_exp(const Vector6& xi) {
  require_finite(xi, "se3_exp", "twist");
  const Vector3 v = xi.head<3>();
  const Vector3 w = xi.tail<3>();
  const double theta = w.norm();
  const Matrix3 W = skew(w);
  const Matrix3 W2 = W * W;
  // V maps the translational part of the twist to the translation reached.
  const Matrix3 V = Matrix3::Identity() + one_minus_cos_over_sq(theta) * W + t_minus_sin_over_cube(theta) * W2;
  Pose M = Pose::Identity();
  M.linear() = rotation_from_theta_u(w);
  M.translation() = V * v;
  return M;
}

Vector6 se3_log(const Pose& M) {
  const Vector3 w = theta_u_from_rotation(M.linear());
  const double theta = w.norm();
  const Matrix3 W = skew(w);
  // V^-1 = I - W/2 + c W^2, c = (1 - theta sin(theta) / (2 (1 - cos theta))) / theta^2.
  double c;
  if (theta < 1e-4) {
    c = 1.0 / 12.0 + theta * theta / 720.0;
  } else {
    c = (1.0 - theta * std::sin(theta) / (2.0 * (1.0 - std::cos(theta)))) / (theta * theta);
  }
  const Matrix3 V_inv = Matrix3::Identity() - 0.5 * W + c * W * W;
  Vector6 xi;
  xi.head<3>() = V_inv * M.translation();
  xi.tail<3>() = w;
  return xi;
}

Pose inverse(const Pose& aMb) {
  Pose bMa = Pose::Identity();
  bMa.linear() = aMb.linear().transpose();
  bMa.translation() = -(bMa.linear() * aMb.translation());
  return bMa;
}

Pose pose_from_translation_theta_u(const Vector3& t, const Vector3& theta_u) {
  require_finite(t, "pose", "translation");
  Pose M = Pose::Identity();
  M.linear() = rotation_from_theta_u(theta_u);
  M.translation() = t;
  return M;
}

}  // namespace servosim
