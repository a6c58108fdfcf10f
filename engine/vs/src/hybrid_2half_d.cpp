#include "servosim/vs/hybrid_2half_d.hpp"

#include <cmath>

#include "servosim/math/check.hpp"
#include "servosim/math/theta_u.hpp"
#include "servosim/vs/pose_features.hpp"

namespace servosim {

namespace {

void require_rotation(const Matrix3& R, const char* who) {
  require_finite(R, who, "cdRc");
  const double orthonormality = (R.transpose() * R - Matrix3::Identity()).norm();
  require(orthonormality <= 1e-6, who, "cdRc must be orthonormal, |R^T R - I|", orthonormality);
  const double det = R.determinant();
  require(det > 0.0, who, "cdRc must have det +1, det", det);
}

void require_point(const Eigen::Vector2d& x, double Z, const char* who) {
  require_finite(x, who, "x");
  require(Z > 0.0 && std::isfinite(Z), who, "depth Z must be finite and > 0", Z);
}

// Rows 1-2 of [6.16] (L_x) at (x, y), depth Z.
Eigen::Matrix<double, 2, 6> point_rows(double x, double y, double Z) {
  Eigen::Matrix<double, 2, 6> L;
  L << -1.0 / Z, 0.0, x / Z, x * y, -(1.0 + x * x), y,  //
      0.0, -1.0 / Z, y / Z, 1.0 + y * y, -x * y, -x;
  return L;
}

}  // namespace

// ------------------------------------------------ e = (x - x*, log(Z/Z*), thetaU) --

Matrix6 hybrid_2half_d_interaction(const Eigen::Vector2d& xy, double Z, const Vector3& theta_u) {
  require_point(xy, Z, "hybrid_2half_d_interaction");
  require_finite(theta_u, "hybrid_2half_d_interaction", "theta_u");
  const double x = xy.x(), y = xy.y();
  Matrix6 L;
  L.topRows<2>() = point_rows(x, y, Z);                 // [6.16]
  L.row(2) << 0.0, 0.0, -1.0 / Z, -y, x, 0.0;           // d(log Z)/dt, Z_dot from [6.51]
  L.bottomLeftCorner<3, 3>().setZero();                 // [6.73]-[6.74]
  L.bottomRightCorner<3, 3>() = theta_u_L_omega(theta_u);  // [6.45]
  return L;
}

Matrix6 hybrid_2half_d_control_matrix(const Eigen::Vector2d& xy, double Z, const Vector3& theta_u) {
  require_point(xy, Z, "hybrid_2half_d_control_matrix");
  require_finite(theta_u, "hybrid_2half_d_control_matrix", "theta_u");
  const double x = xy.x(), y = xy.y();
  Matrix3 L_ev_inv;
  L_ev_inv << -1.0, 0.0, -x,  //
      0.0, -1.0, -y,          //
      0.0, 0.0, -1.0;
  Matrix3 L_vw;
  L_vw << x * y, -(1.0 + x * x), y,  //
      1.0 + y * y, -x * y, -x,       //
      -y, x, 0.0;
  const Matrix3 L_omega_inv = theta_u_L_omega_inverse(theta_u);
  Matrix6 C;
  // [6.74] with L_omega^-1 kept (the print's I_3 only holds for the product with e, [6.48]).
  C.topLeftCorner<3, 3>() = Z * L_ev_inv;
  C.topRightCorner<3, 3>().noalias() = -Z * L_ev_inv * L_vw * L_omega_inv;
  C.bottomLeftCorner<3, 3>().setZero();
  C.bottomRightCorner<3, 3>() = L_omega_inv;
  return C;
}

Feature<6> hybrid_2half_d_feature(const Eigen::Vector2d& x, double Z, const Eigen::Vector2d& x_desired,
                                  double Z_desired, const Matrix3& cdRc) {
  require_point(x, Z, "hybrid_2half_d_feature");
  require_finite(x_desired, "hybrid_2half_d_feature", "x_desired");
  require(Z_desired > 0.0 && std::isfinite(Z_desired), "hybrid_2half_d_feature",
          "desired depth Z* must be finite and > 0", Z_desired);
  require_rotation(cdRc, "hybrid_2half_d_feature");
  const Vector3 theta_u = theta_u_from_rotation(cdRc);
  Feature<6> f;
  f.s << x - x_desired, std::log(Z / Z_desired), theta_u;  // [6.73]
  f.L = hybrid_2half_d_interaction(x, Z, theta_u);
  return f;
}

// ------------------------------------------ e = (c*_t_c, x - x*, y - y*, thetaU_z) --

Matrix6 hybrid_2half_d_translation_interaction(const Matrix3& cdRc, const Eigen::Vector2d& xy, double Z) {
  require_rotation(cdRc, "hybrid_2half_d_translation_interaction");
  require_point(xy, Z, "hybrid_2half_d_translation_interaction");
  const Vector3 theta_u = theta_u_from_rotation(cdRc);
  Matrix6 L;
  L.topLeftCorner<3, 3>() = cdRc;  // [6.54]
  L.topRightCorner<3, 3>().setZero();
  L.block<2, 6>(3, 0) = point_rows(xy.x(), xy.y(), Z);  // [6.16]
  L.block<1, 3>(5, 0).setZero();
  L.block<1, 3>(5, 3) = theta_u_L_omega(theta_u).row(2);  // third row of [6.46]
  return L;
}

Matrix6 hybrid_2half_d_translation_control_matrix(const Matrix3& cdRc, const Eigen::Vector2d& xy, double Z) {
  const char* who = "hybrid_2half_d_translation_control_matrix";
  require_rotation(cdRc, who);
  require_point(xy, Z, who);
  const double x = xy.x(), y = xy.y();
  const Vector3 theta_u = theta_u_from_rotation(cdRc);
  Matrix3 L_ewv;
  L_ewv << -1.0, 0.0, x,  //
      0.0, -1.0, y,       //
      0.0, 0.0, 0.0;
  Matrix3 L_ew;
  L_ew.row(0) << x * y, -(1.0 + x * x), y;
  L_ew.row(1) << 1.0 + y * y, -x * y, -x;
  L_ew.row(2) = theta_u_L_omega(theta_u).row(2);
  const double det = L_ew.determinant();
  require(std::abs(det) > 1e-9, who, "L_ew must be invertible, det", det);
  const Matrix3 L_ew_inv = L_ew.inverse();  // 3x3: cofactors, no allocation
  const Matrix3 cRcd = cdRc.transpose();
  Matrix6 C;
  // [6.76]
  C.topLeftCorner<3, 3>() = cRcd;
  C.topRightCorner<3, 3>().setZero();
  C.bottomLeftCorner<3, 3>().noalias() = -(1.0 / Z) * L_ew_inv * L_ewv * cRcd;
  C.bottomRightCorner<3, 3>() = L_ew_inv;
  return C;
}

Feature<6> hybrid_2half_d_translation_feature(const Pose& cdMc, const Eigen::Vector2d& x, double Z,
                                              const Eigen::Vector2d& x_desired) {
  const char* who = "hybrid_2half_d_translation_feature";
  require_rotation(cdMc.linear(), who);
  require_finite(cdMc.translation(), who, "cdMc translation");
  require_point(x, Z, who);
  require_finite(x_desired, who, "x_desired");
  const Vector3 theta_u = theta_u_from_rotation(cdMc.linear());
  Feature<6> f;
  f.s << cdMc.translation(), x - x_desired, theta_u.z();  // [6.75]
  f.L = hybrid_2half_d_translation_interaction(cdMc.linear(), x, Z);
  return f;
}

}  // namespace servosim
