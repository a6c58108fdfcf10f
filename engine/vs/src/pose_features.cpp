#include "servosim/vs/pose_features.hpp"

#include <cmath>

#include "servosim/math/check.hpp"
#include "servosim/math/se3.hpp"
#include "servosim/math/theta_u.hpp"

namespace servosim {

namespace {

constexpr double kTwoPi = 2.0 * M_PI;
// Below this angle the coefficients are taken from their Taylor series (the
// first omitted term is below 1e-17 there).
constexpr double kSeriesAngle = 1e-2;

// Same test as theta_u_from_rotation, but the message names the feature.
void require_rotation(const Matrix3& R, const char* who, const char* name) {
  require_finite(R, who, name);
  const double orthonormality = (R.transpose() * R - Matrix3::Identity()).norm();
  require(orthonormality <= 1e-6, who, "rotation must be orthonormal, |R^T R - I|", orthonormality);
  const double det = R.determinant();
  require(det > 0.0, who, "rotation must have det +1, det", det);
}

void require_pose(const Pose& aMb, const char* who, const char* name) {
  require_rotation(aMb.linear(), who, name);
  require_finite(aMb.translation(), who, name);
}

void require_theta_u(const Vector3& theta_u, const char* who) {
  require_finite(theta_u, who, "theta_u");
  const double theta = theta_u.norm();
  require(theta < kTwoPi, who, "theta must be < 2 pi (L_omega is singular at 2 pi), theta", theta);
}

}  // namespace

// ---------------------------------------------------------------- thetaU --

Matrix3 theta_u_L_omega(const Vector3& theta_u) {
  require_theta_u(theta_u, "theta_u_L_omega");
  const double theta = theta_u.norm();
  // c2 = (1 - sinc(theta) / sinc^2(theta/2)) / theta^2 = (1 - (theta/2) cot(theta/2)) / theta^2.
  double c2;
  if (theta < kSeriesAngle) {
    const double t2 = theta * theta;
    c2 = 1.0 / 12.0 + t2 * (1.0 / 720.0 + t2 / 30240.0);
  } else {
    const double half = 0.5 * theta;
    c2 = (1.0 - half * std::cos(half) / std::sin(half)) / (theta * theta);
  }
  const Matrix3 W = skew(theta_u);
  // [6.46] with +theta/2 [u]x: the printed minus fails the finite-difference test.
  return Matrix3::Identity() + 0.5 * W + c2 * W * W;
}

Matrix3 theta_u_L_omega_inverse(const Vector3& theta_u) {
  require_theta_u(theta_u, "theta_u_L_omega_inverse");
  const double theta = theta_u.norm();
  // a = theta/2 sinc^2(theta/2) / theta = (1 - cos theta) / theta^2, b = (1 - sinc theta) / theta^2.
  const double s = sinc(0.5 * theta);
  const double a = 0.5 * s * s;
  double b;
  if (theta < kSeriesAngle) {
    const double t2 = theta * theta;
    b = 1.0 / 6.0 - t2 * (1.0 / 120.0 - t2 / 5040.0);
  } else {
    b = (1.0 - std::sin(theta) / theta) / (theta * theta);
  }
  const Matrix3 W = skew(theta_u);
  // [6.47] with -theta/2 sinc^2(theta/2) [u]x: the inverse of the corrected [6.46].
  return Matrix3::Identity() - a * W + b * W * W;
}

InteractionMatrix<3> theta_u_cdRc_interaction(const Vector3& theta_u_cdRc) {
  InteractionMatrix<3> L;
  L.leftCols<3>().setZero();
  L.rightCols<3>() = theta_u_L_omega(theta_u_cdRc);  // [6.45]
  return L;
}

InteractionMatrix<3> theta_u_cRcd_interaction(const Vector3& theta_u_cRcd) {
  InteractionMatrix<3> L;
  L.leftCols<3>().setZero();
  // [6.49]: L_omega of thetaU of c*Rc = -thetaU of cRc* (the printed L_omega of [6.46]
  // evaluated at thetaU of cRc* itself gives the same matrix).
  L.rightCols<3>() = -theta_u_L_omega(-theta_u_cRcd);
  return L;
}

Feature<3> theta_u_cdRc_feature(const Matrix3& cdRc) {
  require_rotation(cdRc, "theta_u_cdRc_feature", "cdRc");
  Feature<3> f;
  f.s = theta_u_from_rotation(cdRc);  // [6.44]
  f.L = theta_u_cdRc_interaction(f.s);
  return f;
}

Feature<3> theta_u_cRcd_feature(const Matrix3& cRcd) {
  require_rotation(cRcd, "theta_u_cRcd_feature", "cRcd");
  Feature<3> f;
  f.s = theta_u_from_rotation(cRcd);  // [6.44]
  f.L = theta_u_cRcd_interaction(f.s);
  return f;
}

// -------------------------------------------------------------- 3-D points --

InteractionMatrix<3> point_3d_interaction(const Vector3& cX) {
  InteractionMatrix<3> L;
  L.leftCols<3>() = -Matrix3::Identity();  // [6.51]
  L.rightCols<3>() = skew(cX);
  return L;
}

Feature<3> point_3d_feature(const Vector3& cX) {
  require_finite(cX, "point_3d_feature", "X");
  return {cX, point_3d_interaction(cX)};
}

Feature<3> object_origin_feature(const Pose& cMo) {
  require_pose(cMo, "object_origin_feature", "cMo");
  const Vector3 cto = cMo.translation();
  return {cto, point_3d_interaction(cto)};  // [6.51] with X = c_t_o
}

Feature<3> camera_origin_in_object_feature(const Pose& cMo) {
  require_pose(cMo, "camera_origin_in_object_feature", "cMo");
  const Matrix3 oRc = cMo.linear().transpose();
  Feature<3> f;
  f.s = -oRc * cMo.translation();  // [6.52]
  f.L.leftCols<3>() = oRc;         // [6.53]
  f.L.rightCols<3>().setZero();
  return f;
}

Feature<3> camera_origin_in_desired_feature(const Pose& cdMc) {
  require_pose(cdMc, "camera_origin_in_desired_feature", "cdMc");
  Feature<3> f;
  f.s = cdMc.translation();
  f.L.leftCols<3>() = cdMc.linear();  // [6.54]
  f.L.rightCols<3>().setZero();
  return f;
}

Feature<3> scene_camera_object_origin_feature(const Pose& cMo) {
  require_pose(cMo, "scene_camera_object_origin_feature", "cMo");
  Feature<3> f;
  f.s = cMo.translation();
  // [6.56]: L_cto cVo for the camera's own twist expressed in R_o (no [6.9] minus here).
  f.L.leftCols<3>() = -cMo.linear();
  f.L.rightCols<3>().setZero();
  return f;
}

Feature<3> base_object_origin_feature(const Pose& bMo) {
  require_pose(bMo, "base_object_origin_feature", "bMo");
  Feature<3> f;
  f.s = bMo.translation();
  // -[6.57]: for the twist of R_0 relative to the object (the printed sign is the object's twist).
  f.L.leftCols<3>() = -Matrix3::Identity();
  f.L.rightCols<3>().setZero();
  return f;
}

// ---------------------------------------------------- k = 6 sets [6.70]-[6.71] --

Feature<6> point_theta_u_feature(const Vector3& cX, const Matrix3& cdRc) {
  require_finite(cX, "point_theta_u_feature", "X");
  require_rotation(cdRc, "point_theta_u_feature", "cdRc");
  Feature<6> f;
  const Vector3 theta_u = theta_u_from_rotation(cdRc);
  f.s << cX, theta_u;
  // [6.70]
  f.L.topLeftCorner<3, 3>() = -Matrix3::Identity();
  f.L.topRightCorner<3, 3>() = skew(cX);
  f.L.bottomLeftCorner<3, 3>().setZero();
  f.L.bottomRightCorner<3, 3>() = theta_u_L_omega(theta_u);
  return f;
}

Feature<6> desired_translation_theta_u_feature(const Pose& cdMc) {
  require_pose(cdMc, "desired_translation_theta_u_feature", "cdMc");
  Feature<6> f;
  const Vector3 theta_u = theta_u_from_rotation(cdMc.linear());
  f.s << cdMc.translation(), theta_u;
  // [6.71]
  f.L.topLeftCorner<3, 3>() = cdMc.linear();
  f.L.topRightCorner<3, 3>().setZero();
  f.L.bottomLeftCorner<3, 3>().setZero();
  f.L.bottomRightCorner<3, 3>() = theta_u_L_omega(theta_u);
  return f;
}

}  // namespace servosim
