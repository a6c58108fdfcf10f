#include "servosim/vs/feature.hpp"

#include "servosim/math/check.hpp"

namespace servosim {

InverseDepthPlane InverseDepthPlane::from_plane(const Vector3& n, double d) {
  require_finite(n, "inverse_depth_plane", "normal");
  require_finite(d, "inverse_depth_plane", "distance d");
  require(d != 0.0, "inverse_depth_plane", "plane must not contain the optical centre: d != 0", d);
  return {n.x() / d, n.y() / d, n.z() / d};
}

InverseDepthPlane InverseDepthPlane::from_plane(const Plane& plane) { return from_plane(plane.n, plane.d); }

InverseDepthPlane InverseDepthPlane::fronto_parallel(double depth) {
  require(depth > 0.0 && std::isfinite(depth), "inverse_depth_plane", "depth must be finite and > 0", depth);
  return {0.0, 0.0, 1.0 / depth};
}

}  // namespace servosim
