#include "servosim/render/projection.hpp"

#include <cmath>
#include <string>

#include "servosim/render/renderer.hpp"

namespace servosim::render {

Eigen::Matrix4d gl_projection(const PinholeCamera& c) {
  const double w = c.width, h = c.height, n = c.near, f = c.far;
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  // x_ndc = 2 x_window / width - 1 with x_window = cx + fx X/Z + 0.5; likewise y.
  P(0, 0) = 2.0 * c.fx / w;
  P(0, 2) = 2.0 * (c.cx + 0.5) / w - 1.0;
  P(1, 1) = 2.0 * c.fy / h;
  P(1, 2) = 2.0 * (c.cy + 0.5) / h - 1.0;
  P(2, 2) = (f + n) / (f - n);
  P(2, 3) = -2.0 * f * n / (f - n);
  P(3, 2) = 1.0;  // w_clip = Z: z forward
  return P;
}

double linear_depth(double d, double near, double far) {
  const double z_ndc = 2.0 * d - 1.0;
  return 2.0 * far * near / ((far + near) - z_ndc * (far - near));
}

void check_camera(const PinholeCamera& c) {
  const bool finite = std::isfinite(c.fx) && std::isfinite(c.fy) && std::isfinite(c.cx) && std::isfinite(c.cy) &&
                      std::isfinite(c.near) && std::isfinite(c.far) && c.wMc.matrix().allFinite();
  bool finite_distortion = true;
  for (const double k : c.distortion) finite_distortion &= std::isfinite(k);
  if (!finite || !finite_distortion) throw RenderError("camera: intrinsics, distortion, near, far and pose must be finite");
  if (!(c.fx > 0.0 && c.fy > 0.0)) throw RenderError("camera: fx and fy must be positive");
  if (c.width <= 0 || c.height <= 0)
    throw RenderError("camera: the image must be at least 1 x 1, not " + std::to_string(c.width) + " x " +
                      std::to_string(c.height));
  if (!(c.near > 0.0 && c.near < c.far)) throw RenderError("camera: need 0 < near < far");
}

}  // namespace servosim::render
