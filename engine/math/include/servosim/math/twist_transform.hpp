// Twist (kinematic screw) transforms between frames [6.6].
#pragma once

#include "servosim/math/types.hpp"

namespace servosim {

// aVb [6.6]: maps a twist expressed in frame b (at its origin) to the same
// motion expressed in frame a:  v_a = aVb * v_b,
//   aVb = [ aRb  [atb]x aRb ]
//         [ 0        aRb    ]
Matrix6 twist_transform(const Pose& aMb);

// (aVb)^-1 = bVa, computed in closed form.
Matrix6 twist_transform_inverse(const Pose& aMb);

// An interaction matrix L_a, written for twists expressed in frame a, rewritten
// for twists expressed in frame b: s_dot = L_a v_a = L_a aVb v_b, so L_b = L_a aVb.
template <typename Derived>
Eigen::Matrix<double, Derived::RowsAtCompileTime, 6> change_frame(const Eigen::MatrixBase<Derived>& L_a,
                                                                   const Pose& aMb) {
  return L_a * twist_transform(aMb);
}

}  // namespace servosim
