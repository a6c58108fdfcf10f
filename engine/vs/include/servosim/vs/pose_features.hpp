// 3-D features computed from a pose: thetaU of a rotation [6.44]-[6.50], the
// coordinates of a 3-D point and the translations between frames
// [6.51]-[6.57], and the two k = 6 sets of section 6.3.2.1.2 [6.70]-[6.71].
//
// Every L here multiplies the twist of the observer (the camera, or the frame
// the measurement is expressed in) relative to the observed object, never the
// object's twist (docs/notation.md, "Whose twist an interaction matrix
// multiplies"). Unless a comment says otherwise that twist v = (v, omega) is
// expressed in the camera frame R_c (feature.hpp): the camera moves by
// wMc <- wMc exp(dt v). The minus sign of [6.9] (a scene camera observing a
// moving end effector) belongs to the host's task Jacobian, not to these
// matrices. Frames: c the current camera, c* (written cd) the desired camera,
// o the object, b the robot base frame R_0 of the chapter.
//
// Sign of [6.46]: for thetaU of c*Rc, under the motion above c*Rc <- c*Rc exp(dt [omega]x),
// so d(thetaU)/dt = J_r^-1(thetaU) omega with the right Jacobian of SO(3):
//   L_omega = I + theta/2 [u]x + (1 - sinc(theta) / sinc^2(theta/2)) [u]x^2.
// The printed [6.46] has -theta/2 [u]x (and the printed [6.47] +theta/2 sinc^2(theta/2) [u]x):
// the finite-difference test rejects those signs in this convention. The
// printed formula is L_omega(-thetaU) = L_omega(thetaU)^T, which is what the
// printed [6.49] needs when its L_omega is evaluated at thetaU of cRc* itself.
#pragma once

#include "servosim/math/types.hpp"
#include "servosim/vs/feature.hpp"

namespace servosim {

// ---------------------------------------------------------------- thetaU --

// L_omega of thetaU = theta u of c*Rc [6.46] (sign of the [u]x term corrected, see above):
//   L_omega = I + theta/2 [u]x + (1 - sinc(theta) / sinc^2(theta/2)) [u]x^2
//           = I + 1/2 [thetaU]x + c2(theta) [thetaU]x^2,  c2 = (1 - (theta/2) cot(theta/2)) / theta^2,
// smooth at theta = 0 (c2 -> 1/12 by its series). Singular only at theta = 2 pi.
// Requires finite theta_u with |theta_u| < 2 pi.
Matrix3 theta_u_L_omega(const Vector3& theta_u);

// L_omega^-1 in closed form [6.47] (sign of the [u]x term corrected, see above):
//   L_omega^-1 = I - theta/2 sinc^2(theta/2) [u]x + (1 - sinc(theta)) [u]x^2
//              = I - (1 - cos theta)/theta^2 [thetaU]x + (theta - sin theta)/theta^3 [thetaU]x^2,
// so that L_omega^-1 thetaU = thetaU [6.48]. Requires |theta_u| < 2 pi.
Matrix3 theta_u_L_omega_inverse(const Vector3& theta_u);

// Interaction matrix of s = thetaU of c*Rc [6.45]:
//   L = [ 0_3  L_omega(thetaU) ]
InteractionMatrix<3> theta_u_cdRc_interaction(const Vector3& theta_u_cdRc);

// Interaction matrix of s = thetaU' = thetaU of cRc* = -thetaU of c*Rc [6.49]:
//   L = [ 0_3  -L_omega(-thetaU') ]      (L_omega of thetaU of c*Rc, as in [6.45])
// whose rotation block M satisfies M^-1 thetaU' = -thetaU' [6.50].
InteractionMatrix<3> theta_u_cRcd_interaction(const Vector3& theta_u_cRcd);

// s = thetaU of the rotation cdRc = c*Rc [6.44], L of [6.45]. Throws unless cdRc is a rotation.
Feature<3> theta_u_cdRc_feature(const Matrix3& cdRc);
// s = thetaU of the rotation cRcd = cRc* [6.44], L of [6.49]. Throws unless cRcd is a rotation.
Feature<3> theta_u_cRcd_feature(const Matrix3& cRcd);

// -------------------------------------------------------------- 3-D points --

// Interaction matrix of the camera-frame coordinates X of a point attached to
// the scene [6.51]:
//   L_X = [ -I_3  [X]x ]
InteractionMatrix<3> point_3d_interaction(const Vector3& cX);

// s = X (camera frame), L = [-I_3 [X]x] [6.51]. Any finite X.
Feature<3> point_3d_feature(const Vector3& cX);

// s = c_t_o, the origin of R_o in R_c, L = [-I_3 [c_t_o]x] ([6.51] with X = c_t_o).
Feature<3> object_origin_feature(const Pose& cMo);

// s = o_t_c = -oRc c_t_o [6.52], the camera origin in the object frame:
//   L = [ oRc  0_3 ]   [6.53]
Feature<3> camera_origin_in_object_feature(const Pose& cMo);

// s = c*_t_c, the camera origin in the desired camera frame (c*_t_c* = 0):
//   L = [ c*Rc  0_3 ]   [6.54]
Feature<3> camera_origin_in_desired_feature(const Pose& cdMc);

// Scene camera observing the object (e.g. the end effector) [6.55]-[6.56]:
// s = c_t_o, and L multiplies the camera's own twist relative to the object
// expressed in R_o at its origin, oV_c = oVc v (v the camera twist of [6.51]):
//   s_dot = L oV_c,  L = L_cto cVo = [ -cRo  0_3 ]   [6.56]
// (the camera-frame [6.51] moved to R_o by [6.6], [6.55]). Expressing the twist
// at the object's origin decouples translation from rotation. When the object
// moves and the camera is fixed, oV_c = -oV_o: that is the minus sign of
// [6.9], which the host's task Jacobian carries.
Feature<3> scene_camera_object_origin_feature(const Pose& cMo);

// s = b_t_o, the object origin in the robot base frame R_0 (written b), as a
// scene camera fixed in R_0 measures it [6.57]:
//   s_dot = L bV_b,  L = [ -I_3  0_3 ] = -[6.57],
// where bV_b is the twist of R_0 (with its camera) relative to the object,
// expressed with the axes of R_0 at the origin of R_o: the observer's twist, as
// everywhere in engine/vs. The printed [6.57], [I_3 0_3], multiplies the
// object's own twist bV_o = -bV_b relative to R_0 (same axes, same point); the
// sign between the two is that of [6.9], and belongs to the host's task
// Jacobian. (With v_b = -v_o, the regulator v = -lambda L+ (s - s*) gives the
// object's velocity bv_o = -lambda (b_t_o - b_t_o*) of [6.72].)
Feature<3> base_object_origin_feature(const Pose& bMo);

// ---------------------------------------------------- k = 6 sets [6.70]-[6.71] --

// s = (X, thetaU of c*Rc), X the camera-frame coordinates of a point of the
// object (e.g. X = c_t_o) [6.70]:
//   L = [ -I_3  [X]x     ]
//       [  0_3  L_omega  ]
Feature<6> point_theta_u_feature(const Vector3& cX, const Matrix3& cdRc);

// s = (c*_t_c, thetaU of c*Rc), block-diagonal [6.71]:
//   L = [ c*Rc  0_3     ]
//       [ 0_3   L_omega ]
Feature<6> desired_translation_theta_u_feature(const Pose& cdMc);

}  // namespace servosim
