// SE(3): skew matrices, the exponential and logarithm of twists, poses.
//
// Convention: a twist xi = (v, omega) is expressed in the moving frame, so a
// frame moving with constant xi for dt ends at  wMc(t+dt) = wMc(t) * se3_exp(xi dt).
#pragma once

#include "servosim/math/types.hpp"

namespace servosim {

// [w]x, the matrix of the cross product: skew(w) * x = w.cross(x).
Matrix3 skew(const Vector3& w);
// Inverse of skew() on the antisymmetric part: vee(S) = (S32, S13, S21) of (S - S^T)/2.
Vector3 vee(const Matrix3& S);

// Exponential of a twist (v, omega): the pose reached from identity after
// a unit time at that constant twist.
Pose se3_exp(const Vector6& xi);
// Logarithm: the twist xi with se3_exp(xi) == M, rotation angle in [0, pi].
Vector6 se3_log(const Pose& M);

// aMb * bMc = aMc.
inline Pose compose(const Pose& aMb, const Pose& bMc) { return aMb * bMc; }
// (aMb)^-1 = bMa.
Pose inverse(const Pose& aMb);

// Builds a pose from a translation and a rotation vector theta*u (radians).
Pose pose_from_translation_theta_u(const Vector3& t, const Vector3& theta_u);

}  // namespace servosim
