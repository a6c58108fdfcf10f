// 2-1/2-D visual servoing tasks, section 6.3.2.1.3: image coordinates of one
// characteristic point combined with 3-D data from a partial pose.
//
// Every L multiplies the camera twist v = (v, omega) relative to the scene,
// expressed in the camera frame (feature.hpp). thetaU is that of c*Rc, the
// rotation from the desired camera frame to the current one, and L_omega its
// matrix of pose_features.hpp ([6.46], sign of the [u]x term corrected).
// The depth Z used in L and in the control matrices is a parameter: the true
// depth, the desired one Z*, or an estimate (e.g. rho Z* with rho = Z/Z*
// from a homography), so that model errors can be studied.
#pragma once

#include "servosim/math/types.hpp"
#include "servosim/vs/feature.hpp"

namespace servosim {

// ------------------------------------------------ e = (x - x*, log(Z/Z*), thetaU) --

// The task e = (x - x*, y - y*, log(Z/Z*), thetaU) [6.73], and its
// interaction matrix evaluated at the depth Z, returned as {s = e, L}:
//   L = [ L_v  L_vw    ]   L_v = (1/Z) L_ev,  L_ev = [ -1  0  x ]   L_vw = [ xy     -(1 + x^2)   y ]
//       [ 0_3  L_omega ]                             [  0 -1  y ]          [ 1 + y^2  -xy        -x ]
//                                                    [  0  0 -1 ]          [ -y       x           0 ]
// (rows 1-2 from [6.16]; row 3 is d(log Z)/dt = Z_dot / Z with Z_dot from [6.51]).
// x = (x, y) the current normalized coordinates of the point, Z its depth
// (> 0), x_desired = (x*, y*), Z_desired = Z* (> 0), cdRc a rotation.
Feature<6> hybrid_2half_d_feature(const Eigen::Vector2d& x, double Z, const Eigen::Vector2d& x_desired,
                                  double Z_desired, const Matrix3& cdRc);

// The 6x6 L of [6.73] above, at (x, y), depth Z > 0 and thetaU of c*Rc (|thetaU| < 2 pi).
Matrix6 hybrid_2half_d_interaction(const Eigen::Vector2d& x, double Z, const Vector3& theta_u);

// The control matrix of [6.74], L^-1 in closed form (block-triangular):
//   L^-1 = [ Z L_ev^-1   -Z L_ev^-1 L_vw L_omega^-1 ]     L_ev^-1 = [ -1  0 -x ]
//          [ 0_3          L_omega^-1                ]               [  0 -1 -y ]
//                                                                   [  0  0 -1 ]
// so that v = -lambda L^-1 e. The printed [6.74] shows I_3 and no L_omega^-1
// in its right column: that matrix differs from L^-1 but gives the same
// product with e, since L_omega^-1 thetaU = thetaU [6.48].
Matrix6 hybrid_2half_d_control_matrix(const Eigen::Vector2d& x, double Z, const Vector3& theta_u);

// ------------------------------------------ e = (c*_t_c, x - x*, y - y*, thetaU_z) --

// The task e = (c*_t_c, x - x*, y - y*, theta u_z) [6.75], with u_z the third
// component of the axis of c*Rc, and its interaction matrix at depth Z,
// returned as {s = e, L}:
//   L = [ c*Rc          0_3  ]   L_ewv = [ -1  0  x ]   L_ew = [ xy        -(1 + x^2)  y ]
//       [ (1/Z) L_ewv   L_ew ]           [  0 -1  y ]          [ 1 + y^2   -xy        -x ]
//                                        [  0  0  0 ]          [ l1        l2          l3 ]
// with rows from [6.54], [6.16] and [l1 l2 l3] the third row of L_omega [6.46].
// cdMc the pose of the current camera in the desired one, x = (x, y), Z > 0,
// x_desired = (x*, y*).
Feature<6> hybrid_2half_d_translation_feature(const Pose& cdMc, const Eigen::Vector2d& x, double Z,
                                              const Eigen::Vector2d& x_desired);

// The 6x6 L of [6.75] above, at c*Rc, (x, y) and depth Z > 0.
Matrix6 hybrid_2half_d_translation_interaction(const Matrix3& cdRc, const Eigen::Vector2d& x, double Z);

// The control matrix of [6.76], L^-1 in closed form:
//   L^-1 = [ cRc*                          0_3      ]
//          [ -(1/Z) L_ew^-1 L_ewv cRc*    L_ew^-1  ]
// so that v = -lambda L^-1 e. Throws when L_ew is singular (|det L_ew| <= 1e-9).
Matrix6 hybrid_2half_d_translation_control_matrix(const Matrix3& cdRc, const Eigen::Vector2d& x, double Z);

}  // namespace servosim
