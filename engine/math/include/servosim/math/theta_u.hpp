// The theta*u (axis-angle, rotation-vector) representation of a rotation.
#pragma once

#include "servosim/math/types.hpp"

namespace servosim {

// sin(x)/x, continuous at 0 (= 1).
double sinc(double x);

// theta*u of a rotation matrix [6.44], theta in [0, pi]. Smooth near theta = 0
// (no division by zero); near theta = pi, u is the eigenvector of R for the
// eigenvalue 1, with the sign given by the antisymmetric part where it is
// still measurable. Throws if R is not a rotation (|R^T R - I| > 1e-6 or det < 0).
Vector3 theta_u_from_rotation(const Matrix3& R);

// The rotation of angle |theta_u| about theta_u / |theta_u| (Rodrigues).
Matrix3 rotation_from_theta_u(const Vector3& theta_u);

}  // namespace servosim
