// Private to engine/world: servosim's Eigen types to Bullet's (float64 build)
// and back.
#pragma once

#include <LinearMath/btQuaternion.h>
#include <LinearMath/btTransform.h>
#include <LinearMath/btVector3.h>

#include <Eigen/Geometry>

#include "servosim/math/types.hpp"

namespace servosim::world::detail {

inline btVector3 to_bullet(const Vector3& v) { return btVector3(v.x(), v.y(), v.z()); }

inline btTransform to_bullet(const Pose& M) {
  const Matrix3& R = M.linear();
  btMatrix3x3 basis(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2));
  return btTransform(basis, to_bullet(Vector3(M.translation())));
}

inline btQuaternion to_bullet_quaternion(const Matrix3& R) {
  const Eigen::Quaterniond q(R);
  return btQuaternion(q.x(), q.y(), q.z(), q.w());
}

inline Vector3 from_bullet(const btVector3& v) { return Vector3(v.x(), v.y(), v.z()); }

inline Pose from_bullet(const btTransform& T) {
  Pose M = Pose::Identity();
  const btMatrix3x3& B = T.getBasis();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) M.linear()(r, c) = B[r][c];
  M.translation() = from_bullet(T.getOrigin());
  return M;
}

}  // namespace servosim::world::detail
