// The controller's reading of an ideal image: a true camera's pixel read back
// through the model intrinsics [6.17] is an affine map of the true normalized
// coordinates, x_m = kx x + bx, y_m = ky y + by (IdealCamera::project), with
// kx = fx / fx_model, bx = (cx - cx_model) / fx_model, and ky, by alike.
// Features built from image points map with it; a plane keeps each image
// point's true depth when mapped by plane().
#pragma once

#include "servosim/vs/feature.hpp"

namespace servosim::sensors {

struct ModelMap {
  double kx = 1.0, ky = 1.0, bx = 0.0, by = 0.0;

  ModelMap(const Intrinsics& truth, const Intrinsics& model)
      : kx(truth.fx / model.fx),
        ky(truth.fy / model.fy),
        bx((truth.cx - model.cx) / model.fx),
        by((truth.cy - model.cy) / model.fy) {}

  // 1/Z = A x + B y + C [6.25] in measured coordinates: (A, B, C) K^-1.
  InverseDepthPlane plane(const InverseDepthPlane& p) const {
    return {p.A / kx, p.B / ky, p.C - p.A * bx / kx - p.B * by / ky};
  }
};

}  // namespace servosim::sensors
