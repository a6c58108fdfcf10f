// The 3-D plane feature s = (n, d) (chapter section 6.2.5.4, [6.58]).
//
// A plane of the scene in the camera frame, with the project's one plane
// convention (servosim/math/plane.hpp, docs/notation.md "Planes"):
//
//   n . X = d   for every point X of the plane,   n a unit normal,
//
// d the signed distance from the optical centre to the plane along n.
//
// The printed [6.58] is written for s = (u, D) with u . X + D = 0: u = n,
// D = -d. Its [u]x rows hold unchanged; its last row, D_dot = u . v, changes
// sign here: d_dot = -n . v (checked by finite differences in
// tests/vs/plane_feature_test.cpp).
#pragma once

#include "servosim/math/plane.hpp"
#include "servosim/math/types.hpp"
#include "servosim/vs/feature.hpp"

namespace servosim {

// Interaction matrix of s = (n, d), 4 x 6, for the camera twist (v, omega)
// ([6.58] with the sign of its last row for n . X = d, see above):
//
//   L_(n,d) = [ 0_3    [n]x ]     n_dot = [n]x omega = n x omega
//             [ -n^T   0    ]     d_dot = -n . v
//
// It depends on n only; it takes the Plane so that the convention comes with
// it. Allocation-free. Throws std::invalid_argument unless the plane's n is a
// finite unit vector (|n| = 1 within 1e-9) and d is finite.
InteractionMatrix<4> plane_interaction(const Plane& plane);

// The feature s = (n, d) of the plane n . X = d (camera frame) and its
// interaction matrix (see plane_interaction). Same checks.
Feature<4> plane_feature(const Plane& plane);

}  // namespace servosim
