#include "servosim/math/twist_transform.hpp"

#include "servosim/math/se3.hpp"

namespace servosim {

Matrix6 twist_transform(const Pose& aMb) {
  const Matrix3 R = aMb.linear();
  Matrix6 V;
  V << R, skew(aMb.translation()) * R,  // [6.6]
      Matrix3::Zero(), R;
  return V;
}

Matrix6 twist_transform_inverse(const Pose& aMb) {
  // bVa = [ aRb^T  -aRb^T [atb]x ; 0  aRb^T ]
  const Matrix3 Rt = aMb.linear().transpose();
  Matrix6 V;
  V << Rt, -Rt * skew(aMb.translation()),  //
      Matrix3::Zero(), Rt;
  return V;
}

}  // namespace servosim
