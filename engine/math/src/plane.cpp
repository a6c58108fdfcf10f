#include "servosim/math/plane.hpp"

#include <string>

#include "servosim/math/check.hpp"

namespace servosim {

void require_plane(const Plane& plane, std::string_view who, std::string_view name) {
  require_unit(plane.n, who, std::string(name) + " normal n");
  require_finite(plane.d, who, std::string(name) + " offset d");
}

Plane transform_plane(const Pose& aMb, const Plane& plane_b) {
  // X_b = aRb^T (X_a - atb) on n_b . X_b = d_b gives (aRb n_b) . X_a = d_b + (aRb n_b) . atb.
  const Vector3 n_a = aMb.linear() * plane_b.n;
  return {n_a, plane_b.d + n_a.dot(aMb.translation())};
}

double signed_distance(const Plane& plane, const Vector3& X) { return plane.n.dot(X) - plane.d; }

}  // namespace servosim
