// Planes: the one plane convention of the project (docs/notation.md, "Planes").
//
//   n . X = d   for every point X of the plane,
//
// with n a unit normal and d the signed offset: the plane passes at signed
// distance d from the frame's origin along n, so the origin lies on the side
// -n when d > 0. (n, d) and (-n, -d) are the same plane. The scene's plane
// shape (normal, offset), Bullet's btStaticPlaneShape, the plane feature,
// the rangefinders and InverseDepthPlane::from_plane all use it.
#pragma once

#include <string_view>

#include "servosim/math/types.hpp"

namespace servosim {

struct Plane {
  Vector3 n = Vector3::UnitZ();  // unit normal
  double d = 0.0;                // n . X = d on the plane
};

// Throws std::invalid_argument, "who: name normal must be a unit vector ...",
// unless n is a finite unit vector (|n| = 1 within 1e-9) and d is finite.
void require_plane(const Plane& plane, std::string_view who, std::string_view name);

// The plane given in frame b, expressed in frame a:
//   n_a = aRb n_b,   d_a = d_b + n_a . atb.
Plane transform_plane(const Pose& aMb, const Plane& plane_b);

// n . X - d: positive on the side n points to; its magnitude is the distance
// from X to the plane.
double signed_distance(const Plane& plane, const Vector3& X);

}  // namespace servosim
