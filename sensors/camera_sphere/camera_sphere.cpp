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
//
// mode: rendered (rendered_points.hpp). The sphere's image is the region of
// the sphere's mark in the camera's segmentation image (its pixels carry the
// target's segmentation_id): its moments up to order 2 by
// vision::region_moments over those ids (each pixel whole, sampled at its
// centre), in the model's normalized coordinates (the model's fx, fy, cx, cy;
// its distortion is not undone, the moments of a distorted region being no
// ellipse's), give a = m00, xg = m10 / m00, yg = m01 / m00 and n_ij =
// mu_ij / m00 [6.35] for L. Not the colour image: the mark is shaded (grey
// 4 to 20 on a background of 160), and the colour moments' coverage weights,
// which take the region's median grey for a fully covered pixel, count its
// lit half as partly covered (a 0.65 % smaller area). So the image noise
// parameters (pixel_noise, blur), which act on the colour image, are refused
// in rendered mode; centroid_noise is not used either. The limb plane is not measured by the image; it
// comes from the sphere's centre recovered from the measured (a, xg, yg) and
// the sphere's known radius R, by inverting the closed form of
// sphere_feature.hpp: with r = Z0^2 / (Z0^2 - R^2) and g^2 = xg^2 + yg^2,
//   a / pi = (r - 1) sqrt(1 + g^2 / r)   (increasing in r > 1: bisection),
//   Z0 = R sqrt(r / (r - 1)),  (X0, Y0) = Z0 (xg, yg) / r,
// then (A, B, C) = X0 / (|X0|^2 - R^2) (`current`); `desired`: the same from
// the image of s*. Invalid rows (never guessed) when the region touches the
// border, has too few pixels, or is not found; no L_true.
#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "angles.hpp"
#include "ideal_camera.hpp"
#include "rendered_points.hpp"
#include "sensor_params.hpp"
#include "servosim/vs/image_moments.hpp"
#include "servosim/vs/sphere_feature.hpp"

namespace servosim::sensors {
namespace {

class CameraSphere : public sdk::Sensor {
 public:
  explicit CameraSphere(const sdk::Context& ctx)
      : ctx_(ctx),
        camera_(ctx),
        map_(camera_.model_map()),
        target_(ctx.string("target")),
        geometry_(read_target_geometry(ctx, "camera_sphere", target_)),
        depth_(depth_choice(ctx)),
        depth_value_(ctx.number("depth_value")),
        options_(ctx) {
    if (geometry_.kind != sdk::GeometryKind::Sphere)
      throw std::invalid_argument("camera_sphere: target '" + target_ + "' is a " + geometry_kind_name(geometry_.kind) +
                                  " target; expected sphere (centre and radius)");
    if (options_.rendered && options_.noisy())
      throw std::invalid_argument("camera_sphere: parameters 'pixel_noise' and 'blur': the rendered sphere is "
                                  "measured on the segmentation image, which they do not change; expected 0");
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

  // (xg, yg) is an image point, the ellipse's centre of gravity: drawn in
  // the image trajectories and the run's frames.
  sdk::FeatureInfo feature_info(int row) const override {
    if (row == 1) return sdk::image_x(feature_name(row), 0);
    if (row == 2) return sdk::image_y(feature_name(row), 0);
    return sdk::Sensor::feature_info(row);
  }

  void measure(const sdk::Request& request, sdk::SensorOutput& out) override {
    if (options_.rendered) return measure_rendered(request, out);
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
  void measure_rendered(const sdk::Request& request, sdk::SensorOutput& out) {
    const auto invalid = [&] {
      for (int r = 0; r < 3; ++r) out.set_valid(r, false);
    };
    if (request.for_s_star) limb_star_.reset();
    const sdk::CameraImage image = ctx_.camera_image({}, request.at);
    if (image.segmentation == nullptr || geometry_.segmentation_id == 0)
      throw sdk::Error(SERVOSIM_ERROR, "camera_sphere: rendered mode needs the segmentation image and the target's "
                                       "segmentation id (ABI 2.3)");
    const vision::IdView ids{image.width, image.height, image.segmentation_stride, image.segmentation};
    const sdk::CameraModel& model = camera_.model_camera();
    const std::optional<std::vector<double>> m =
        vision::region_moments(ids, {geometry_.segmentation_id}, 2, model.fx, model.fy, model.cx, model.cy);
    if (!m) return invalid();  // not seen, too small, or touching the border
    using vision::moment_index;
    const double a = (*m)[moment_index(0, 0)];
    if (!(a > 0.0)) return invalid();
    const double xg = (*m)[moment_index(1, 0)] / a, yg = (*m)[moment_index(0, 1)] / a;
    const double n20 = (*m)[moment_index(2, 0)] / a - xg * xg;  // [6.35], [6.37]
    const double n11 = (*m)[moment_index(1, 1)] / a - xg * yg;
    const double n02 = (*m)[moment_index(0, 2)] / a - yg * yg;
    const std::optional<InverseDepthPlane> limb = limb_from_image(a, xg, yg);
    if (request.for_s_star) limb_star_ = limb;
    std::optional<InverseDepthPlane> plane = InverseDepthPlane::fronto_parallel(depth_value_);
    if (depth_ == DepthChoice::Current) plane = limb;
    if (depth_ == DepthChoice::Desired) plane = limb_star_;
    if (!plane) return invalid();
    out.s << a, xg, yg;
    try {
      out.L_hat = area_centroid_interaction(a, xg, yg, n20, n11, n02, *plane);  // [6.34] on the limb plane
    } catch (const std::invalid_argument&) {
      invalid();
    }
  }

  // The limb plane of the sphere of radius R whose image has area a and
  // centre of gravity (xg, yg): the inverse of sphere_feature.hpp's closed form
  // (see the header). Nothing when no sphere in front of the camera has it.
  std::optional<InverseDepthPlane> limb_from_image(double a, double xg, double yg) const {
    const double R = geometry_.radius, c = a / kPi, g2 = xg * xg + yg * yg;
    if (!(c > 0.0) || !std::isfinite(c) || !std::isfinite(g2)) return std::nullopt;
    const auto f = [&](double r) { return (r - 1.0) * std::sqrt(1.0 + g2 / r); };
    // (r - 1) <= f(r) <= (r - 1) sqrt(1 + g2) for r >= 1: the root is in [1 + c / sqrt(1 + g2), 1 + c].
    double lo = 1.0 + c / std::sqrt(1.0 + g2), hi = 1.0 + c;
    for (int k = 0; k < 200 && hi - lo > 1e-15 * hi; ++k) {
      const double mid = 0.5 * (lo + hi);
      (f(mid) < c ? lo : hi) = mid;
    }
    const double r = 0.5 * (lo + hi);
    if (!(r > 1.0)) return std::nullopt;
    const double Z0 = R * std::sqrt(r / (r - 1.0));
    const Vector3 X0(Z0 * xg / r, Z0 * yg / r, Z0);
    const double K = X0.squaredNorm() - R * R;
    if (!(K > 0.0) || !X0.allFinite()) return std::nullopt;
    return InverseDepthPlane{X0.x() / K, X0.y() / K, X0.z() / K};
  }

  // The true image ellipse at `at`; FEATURE_LOST when the sphere has none.
  SphereImage image_at(sdk::At at, const char* where) const {
    const Vector3 cX0 = camera_.cMf(geometry_.body, at) * geometry_.points[0];
    try {
      return sphere_image(cX0, geometry_.radius);
    } catch (const std::invalid_argument& e) {
      throw sdk::Error(SERVOSIM_FEATURE_LOST, "camera_sphere: target '" + target_ + "'" + where + ": " + e.what());
    }
  }

  const sdk::Context& ctx_;
  IdealCamera camera_;
  ModelMap map_;
  std::string target_;
  sdk::TargetGeometry geometry_;
  DepthChoice depth_;
  double depth_value_;
  RenderedOptions options_;
  std::optional<InverseDepthPlane> limb_star_;  // rendered: the limb plane of the image of s*
};

}  // namespace
}  // namespace servosim::sensors

SERVOSIM_SENSOR_PLUGIN(servosim::sensors::CameraSphere, "camera_sphere", "1.0",
                       "Area and centre of gravity (a, xg, yg) of a sphere's image with L [6.34]/[6.88]",
                       SERVOSIM_PARAM_STRING("target", SERVOSIM_REQUIRED, "sphere target"),
                       SERVOSIM_PARAM_CHOICE("depth", "current", "current|desired|constant",
                                             "limb plane in L-hat: current (true), desired (at the desired pose), "
                                             "constant (fronto-parallel at depth_value)"),
                       SERVOSIM_PARAM_NUMBER("depth_value", "1.0", "depth used when depth = constant, m").above(0.0),
                       SERVOSIM_RENDERED_MODE_PARAMS);
