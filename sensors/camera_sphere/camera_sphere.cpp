// camera_sphere: the image of a sphere target (centre in the body frame,
// radius), s = (a, xg, yg): area and centre of gravity of its image ellipse
// in normalized coordinates (sphere_feature.hpp, exact for any position of
// the sphere in front of the camera), with L = [6.34] on the limb plane
// (A, B, C) = X0 / (|X0|^2 - R^2): [6.88] generalised to an off-axis sphere.
// Rank 3: the rotations about the sphere's centre do not change s [6.89].
//
// Depth. L needs the limb plane 1/Z = A x + B y + C of the contact circle
// [6.25]; `depth`:
//   current:  the true limb plane at the measured configuration;
//   desired:  the limb plane at the desired pose (with the current s);
//   constant: the fronto-parallel plane Z = depth_value.
//
// Model errors. The image is the world's true camera read back through the
// controller's intrinsics, x_m = kx x + bx, y_m = ky y + by: a_m = kx ky a,
// (xg, yg)_m mapped, n20_m = kx^2 n20, n11_m = kx ky n11, n02_m = ky^2 n02;
// L-hat is [6.34] at these measured moments with the plane mapped into
// measured coordinates ((A, B, C) K^-1). L_true is the exact derivative of
// the measured s: the true L with its rows scaled by kx ky, kx, ky.
//
// Loss (SERVOSIM_FEATURE_LOST): the camera inside the sphere, the sphere not
// entirely in front of the camera (Z0 <= R), or its image ellipse not
// entirely inside the image (its bounding box xg +- 2 sqrt(n20),
// yg +- 2 sqrt(n02), in the true camera's pixels).
#include <cmath>
#include <stdexcept>
#include <string>

#include "ideal_camera.hpp"
#include "sensor_params.hpp"
#include "servosim/vs/image_moments.hpp"
#include "servosim/vs/sphere_feature.hpp"

namespace servosim::sensors {
namespace {

class CameraSphere : public sdk::Sensor {
 public:
  explicit CameraSphere(const sdk::Context& ctx)
      : camera_(ctx),
        map_(camera_.model_map()),
        target_(ctx.string("target")),
        geometry_(read_target_geometry(ctx, "camera_sphere", target_)),
        depth_(depth_choice(ctx)),
        depth_value_(ctx.number("depth_value")) {
    if (geometry_.kind != sdk::GeometryKind::Sphere)
      throw std::invalid_argument("camera_sphere: target '" + target_ + "' is a " + geometry_kind_name(geometry_.kind) +
                                  " target; expected sphere (centre and radius)");
    if (geometry_.points.size() != 1 || !(geometry_.radius > 0.0) || !std::isfinite(geometry_.radius))
      throw std::invalid_argument("camera_sphere: target '" + target_ +
                                  "': expected one centre and a radius > 0 (got " + std::to_string(geometry_.radius) +
                                  ")");
  }

  int dimension() const override { return 3; }

  std::string feature_name(int row) const override {
    static const char* const names[3] = {"a", "xg", "yg"};
    return names[row];
  }

  void measure(const sdk::Request& request, sdk::SensorOutput& out) override {
    const sdk::At at = request.at;
    const SphereImage im = image_at(at, "");
    const sdk::CameraModel& truth = camera_.true_model();
    const double xr = 2.0 * std::sqrt(im.n20), yr = 2.0 * std::sqrt(im.n02);  // half-extents of the ellipse
    const double u0 = truth.cx + truth.fx * (im.xg - xr), u1 = truth.cx + truth.fx * (im.xg + xr);
    const double v0 = truth.cy + truth.fy * (im.yg - yr), v1 = truth.cy + truth.fy * (im.yg + yr);
    if (!(u0 >= 0.0 && u1 < truth.width && v0 >= 0.0 && v1 < truth.height))
      throw sdk::Error(SERVOSIM_FEATURE_LOST,
                       "camera_sphere: target '" + target_ + "': its image (pixels u in [" + std::to_string(u0) + ", " +
                           std::to_string(u1) + "], v in [" + std::to_string(v0) + ", " + std::to_string(v1) +
                           "]) is not entirely inside the " + std::to_string(truth.width) + " x " +
                           std::to_string(truth.height) + " image");

    const double kx = map_.kx, ky = map_.ky;
    const double a = kx * ky * im.a, xg = kx * im.xg + map_.bx, yg = ky * im.yg + map_.by;
    const InverseDepthPlane plane = depth_ == DepthChoice::Current   ? map_.plane(im.limb)
                                    : depth_ == DepthChoice::Desired ? map_.plane(image_at(sdk::At::Desired,
                                                                                           " at the desired pose").limb)
                                                                     : InverseDepthPlane::fronto_parallel(depth_value_);
    out.s << a, xg, yg;
    try {
      // [6.34] at the measured moments, on the limb plane: [6.88] for any sphere position.
      out.L_hat = area_centroid_interaction(a, xg, yg, kx * kx * im.n20, kx * ky * im.n11, ky * ky * im.n02, plane);
    } catch (const std::invalid_argument& e) {
      throw sdk::Error(SERVOSIM_FEATURE_LOST, "camera_sphere: target '" + target_ + "': " + e.what());
    }
    if (out.wants_L_true())
      out.L_true() = Eigen::Vector3d(kx * ky, kx, ky).asDiagonal() * sphere_interaction(im);
  }

 private:
  // The true image ellipse at `at`; FEATURE_LOST when the sphere has none.
  SphereImage image_at(sdk::At at, const char* where) const {
    const Vector3 cX0 = camera_.cMf(geometry_.body, at) * geometry_.points[0];
    try {
      return sphere_image(cX0, geometry_.radius);
    } catch (const std::invalid_argument& e) {
      throw sdk::Error(SERVOSIM_FEATURE_LOST, "camera_sphere: target '" + target_ + "'" + where + ": " + e.what());
    }
  }

  IdealCamera camera_;
  ModelMap map_;
  std::string target_;
  sdk::TargetGeometry geometry_;
  DepthChoice depth_;
  double depth_value_;
};

}  // namespace
}  // namespace servosim::sensors

SERVOSIM_SENSOR_PLUGIN(servosim::sensors::CameraSphere, "camera_sphere", "1.0",
                       "Area and centre of gravity (a, xg, yg) of a sphere's image with L [6.34]/[6.88]",
                       SERVOSIM_PARAM_STRING("target", SERVOSIM_REQUIRED, "sphere target"),
                       SERVOSIM_PARAM_CHOICE("depth", "current", "current|desired|constant",
                                             "limb plane in L-hat: current (true), desired (at the desired pose), "
                                             "constant (fronto-parallel at depth_value)"),
                       SERVOSIM_PARAM_NUMBER("depth_value", "1.0", "depth used when depth = constant, m").above(0.0));
