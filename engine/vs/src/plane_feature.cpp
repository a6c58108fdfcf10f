#include "servosim/vs/plane_feature.hpp"

namespace servosim {

namespace {

InteractionMatrix<4> interaction_unchecked(const Vector3& n) {
  InteractionMatrix<4> L = InteractionMatrix<4>::Zero();
  // [6.58]: [n]x in the omega columns.
  L(0, 4) = -n.z();
  L(0, 5) = n.y();
  L(1, 3) = n.z();
  L(1, 5) = -n.x();
  L(2, 3) = -n.y();
  L(2, 4) = n.x();
  // [6.58]'s u^T row with the sign for n . X = d (d = -D): d_dot = -n . v.
  L.block<1, 3>(3, 0) = -n.transpose();
  return L;
}

}  // namespace

InteractionMatrix<4> plane_interaction(const Plane& plane) {
  require_plane(plane, "plane_interaction", "plane");
  return interaction_unchecked(plane.n);
}

Feature<4> plane_feature(const Plane& plane) {
  require_plane(plane, "plane_feature", "plane");
  Feature<4> f;
  f.s << plane.n, plane.d;
  f.L = interaction_unchecked(plane.n);
  return f;
}

}  // namespace servosim
