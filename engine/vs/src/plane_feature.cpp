#include "servosim/vs/plane_feature.hpp"

#include "servosim/math/check.hpp"

namespace servosim {

InteractionMatrix<4> plane_interaction(const Vector3& u) {
  require_unit(u, "plane_interaction", "normal u");
  InteractionMatrix<4> L = InteractionMatrix<4>::Zero();
  // [6.58], exact for u . X + D = 0 (with u . X = D the D row would be -u^T).
  L(0, 4) = -u.z();  // [u]x in the omega columns
  L(0, 5) = u.y();
  L(1, 3) = u.z();
  L(1, 5) = -u.x();
  L(2, 3) = -u.y();
  L(2, 4) = u.x();
  L.block<1, 3>(3, 0) = u.transpose();
  return L;
}

Feature<4> plane_feature(const Vector3& u, double D) {
  require_unit(u, "plane_feature", "normal u");
  require_finite(D, "plane_feature", "distance D");
  Feature<4> f;
  f.s << u, D;
  f.L = plane_interaction(u);
  return f;
}

}  // namespace servosim
