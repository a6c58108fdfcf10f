// Stage 4 of a control iteration (docs/design.md): what the log reports about
// the task besides s and v. The controller decides singularity (it owns the
// matrix its law uses); these are for reading the run.
#pragma once

#include <Eigen/Core>

#include "servosim/host/sensor_stack.hpp"

namespace servosim::host {

using RowMajorD = Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor>;

// The smallest eigenvalue of the symmetric part of the stability product of
// the law as applied, v = -lambda D (s - s*): ds/dt = -lambda L_s D (s - s*),
// and the error decreases when the product is positive definite.
//   k >= 6: D L_s (6 x 6), [6.79] / [6.81] (for C = I, D = L-hat^-1 and
//           D L_s is similar to the L_s L-hat^-1 of [6.66]);
//   k < 6:  L_s D (k x k) [6.68].
// D is 6 x k, L_true (the exact L_s, control frame) k x 6.
double stability_min_eig(const RowMajorD& D, const RowMajorL& L_true);

}  // namespace servosim::host
