// The 3-D plane feature s = (u, D) (chapter section 6.2.5.4, [6.58]).
//
// A plane of the scene, expressed in the camera frame by its unit normal u and
// its signed distance D with the convention
//
//   u . X + D = 0   for every point X of the plane,   i.e.  D = -u . X,
//
// so D > 0 when u points from the plane towards the optical centre, and |D| is
// the distance from the origin to the plane. This is the convention under which
// the printed [6.58] is exact (checked by finite differences in
// tests/vs/plane_feature_test.cpp); with u . X = D the last row changes sign.
// InverseDepthPlane::from_plane(u, -D) gives the plane's 1/Z = Ax + By + C.
#pragma once

#include "servosim/math/types.hpp"
#include "servosim/vs/feature.hpp"

namespace servosim {

// Interaction matrix of (u, D), 4 x 6 [6.58]:
//
//   L_(u,D) = [ 0_3   [u]x ]     u_dot = [u]x omega = u x omega
//             [ u^T   0    ]     D_dot = u . v
//
// for the convention u . X + D = 0 (see above). Allocation-free. Throws
// std::invalid_argument unless u is a finite unit vector (|u| = 1 within 1e-9).
InteractionMatrix<4> plane_interaction(const Vector3& u);

// The feature s = (u, D) of the plane u . X + D = 0 (camera frame) and its
// interaction matrix [6.58]. Throws unless u is a finite unit vector and D is
// finite.
Feature<4> plane_feature(const Vector3& u, double D);

}  // namespace servosim
