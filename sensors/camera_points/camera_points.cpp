// camera_points: the image points of a target, s = (x1, y1, ..., xn, yn) in
// normalized coordinates [6.12] (or pixels [6.18]), with L-hat [6.16] / [6.19]
// at the depth the scene chooses. s* may come from another target
// (`desired_target`): a desired image taught on a different object, which the
// camera may be unable to reach (then the task has a local minimum [6.85]);
// computed at the desired pose or learned there, it is that target's image.
// Under model error (model_intrinsics != intrinsics) s is the true image read
// through the model (model_map.hpp), and L_true the exact derivative of that
// s: the true [6.16] with its rows scaled by kx, ky.
//
// mode: rendered (rendered_points.hpp) measures each point as the centroid
// of its dot in the camera's rendered image, read through the model
// intrinsics; depth `current` is then the depth image's Z at the dot (as an
// RGB-D camera gives it), `desired` the one at the dot in the desired image.
// L_true is not given: the exact derivative of a measured centroid is not
// known.
#include <cmath>

#include "ideal_camera.hpp"
#include "rendered_points.hpp"
#include "sensor_params.hpp"
#include "servosim/vs/point_feature.hpp"

namespace servosim::sensors {
namespace {

class CameraPoints : public sdk::Sensor {
 public:
  explicit CameraPoints(const sdk::Context& ctx)
      : camera_(ctx),
        target_(ctx.string("target")),
        geometry_(read_target_geometry(ctx, "camera_points", target_)),
        desired_geometry_(desired_geometry(ctx, target_, geometry_)),
        depth_(depth_choice(ctx)),
        depth_value_(ctx.number("depth_value")),
        pixels_(parse_units(ctx.string("units"))),
        options_(ctx),
        tracker_(ctx, camera_, options_) {
    if (geometry_.kind != sdk::GeometryKind::Points && geometry_.kind != sdk::GeometryKind::Polygon)
      throw std::invalid_argument("camera_points: target '" + target_ + "' has no points");
    if (geometry_.points.empty()) throw std::invalid_argument("camera_points: target '" + target_ + "' is empty");
    if (desired_geometry_.points.size() != geometry_.points.size())
      throw std::invalid_argument("camera_points: desired_target has " +
                                  std::to_string(desired_geometry_.points.size()) + " points, target '" + target_ +
                                  "' has " + std::to_string(geometry_.points.size()));
  }

  int dimension() const override { return 2 * static_cast<int>(geometry_.points.size()); }

  std::string feature_name(int row) const override {
    return std::string(pixels_ ? (row % 2 ? "yp" : "xp") : (row % 2 ? "y" : "x")) + std::to_string(row / 2);
  }

  // Rows 2i, 2i+1 are image point i.
  sdk::FeatureInfo feature_info(int row) const override {
    const auto units = pixels_ ? sdk::ImageUnits::Pixels : sdk::ImageUnits::Normalized;
    return row % 2 ? sdk::image_y(feature_name(row), row / 2, units) : sdk::image_x(feature_name(row), row / 2, units);
  }

  void measure(const sdk::Request& request, sdk::SensorOutput& out) override {
    if (options_.rendered) return measure_rendered(request, out);
    const sdk::At at = request.at;
    // s* (computed at the desired pose, or learned there) is the image of the
    // desired target; s the image of the target.
    const sdk::TargetGeometry& geometry = request.for_s_star ? desired_geometry_ : geometry_;
    const Pose cMo = camera_.cMf(geometry.body, at);
    // Z* [6.77]: the depths of the desired image's points at the desired pose.
    const Pose cdMo = depth_ == DepthChoice::Desired ? camera_.cMf(desired_geometry_.body, sdk::At::Desired) : cMo;
    const Intrinsics model = camera_.model();
    const Intrinsics truth = camera_.truth();
    const ModelMap map = camera_.model_map();
    for (std::size_t i = 0; i < geometry.points.size(); ++i) {
      const int r = 2 * static_cast<int>(i);
      const Vector3 cX = cMo * geometry.points[i];
      Eigen::Vector2d x_true, x;
      if (!camera_.project(cX, x_true, x)) {
        out.set_valid(r, false);
        out.set_valid(r + 1, false);
        continue;
      }
      const double Z = depth_ == DepthChoice::Current   ? cX.z()
                       : depth_ == DepthChoice::Desired ? (cdMo * desired_geometry_.points[i]).z()
                                                        : depth_value_;
      if (pixels_) {
        // The measured pixel is the true one (the model maps it back the same way).
        const Eigen::Vector2d xp = normalized_to_pixel(x.x(), x.y(), model);
        out.s.segment<2>(r) = xp;
        out.L_hat.middleRows<2>(r) = point_interaction_px(xp.x(), xp.y(), Z, model);  // [6.19]
        if (out.wants_L_true()) {
          const Eigen::Vector2d xp_true = normalized_to_pixel(x_true.x(), x_true.y(), truth);
          out.L_true().middleRows<2>(r) = point_interaction_px(xp_true.x(), xp_true.y(), cX.z(), truth);
        }
      } else {
        out.s.segment<2>(r) = x;
        out.L_hat.middleRows<2>(r) = point_interaction(x.x(), x.y(), Z);  // [6.16]
        // x = kx x_true + bx (model_map.hpp): the measured s moves kx (ky) times as fast as the true one.
        if (out.wants_L_true())
          out.L_true().middleRows<2>(r) =
              Eigen::Vector2d(map.kx, map.ky).asDiagonal() * point_interaction(x_true.x(), x_true.y(), cX.z());
      }
    }
  }

 private:
  void measure_rendered(const sdk::Request& request, sdk::SensorOutput& out) {
    const sdk::TargetGeometry& geometry = request.for_s_star ? desired_geometry_ : geometry_;
    const DotTracker::Measurement m = tracker_.measure(request, geometry);
    const sdk::CameraModel& model = camera_.model_camera();
    if (request.for_s_star) z_star_ = m.depth;
    for (std::size_t i = 0; i < geometry.points.size(); ++i) {
      const int r = 2 * static_cast<int>(i);
      const double Z = depth_ == DepthChoice::Current   ? m.depth[i]
                       : depth_ == DepthChoice::Desired ? (i < z_star_.size() ? z_star_[i] : NAN)
                                                        : depth_value_;
      if (!m.pixels[i] || !(Z > 0.0)) {
        out.set_valid(r, false);
        out.set_valid(r + 1, false);
        continue;
      }
      const Eigen::Vector2d x = pixel_to_model(*m.pixels[i], model);
      if (pixels_) {
        // The undistorted pixel of the model camera [6.17].
        const Eigen::Vector2d xp = normalized_to_pixel(x.x(), x.y(), camera_.model());
        out.s.segment<2>(r) = xp;
        out.L_hat.middleRows<2>(r) = point_interaction_px(xp.x(), xp.y(), Z, camera_.model());  // [6.19]
      } else {
        out.s.segment<2>(r) = x;
        out.L_hat.middleRows<2>(r) = point_interaction(x.x(), x.y(), Z);  // [6.16]
      }
    }
  }

  static sdk::TargetGeometry desired_geometry(const sdk::Context& ctx, const std::string& target,
                                             const sdk::TargetGeometry& own) {
    const std::string name = ctx.string("desired_target");
    if (name.empty() || name == target) return own;
    try {
      return ctx.target_geometry(name);
    } catch (const sdk::Error& e) {
      throw std::invalid_argument("camera_points: parameter 'desired_target': no target '" + name + "' (" + e.what() +
                                  ")");
    }
  }

  static bool parse_units(const std::string& units) { return units == "pixels"; }  // a declared choice

  IdealCamera camera_;
  std::string target_;
  sdk::TargetGeometry geometry_;
  sdk::TargetGeometry desired_geometry_;
  DepthChoice depth_;
  double depth_value_;
  bool pixels_;
  RenderedOptions options_;
  DotTracker tracker_;
  std::vector<double> z_star_;  // rendered: the depth image's Z at the desired image's dots
};

}  // namespace
}  // namespace servosim::sensors

SERVOSIM_SENSOR_PLUGIN(servosim::sensors::CameraPoints, "camera_points", "1.0",
                       "Image points of a target (normalized or pixels) with L [6.16]/[6.19]",
                       SERVOSIM_PARAM_STRING("target", SERVOSIM_REQUIRED, "target whose points are observed"),
                       SERVOSIM_PARAM_CHOICE("depth", "current", "current|desired|constant",
                                             "depth in L-hat: current (true Z), desired (Z*), constant"),
                       SERVOSIM_PARAM_NUMBER("depth_value", "1.0", "depth used when depth = constant, m").above(0.0),
                       SERVOSIM_PARAM_CHOICE("units", "normalized", "normalized|pixels", "image coordinates: normalized [6.12] or pixels [6.17]"),
                       SERVOSIM_PARAM_STRING("desired_target", "",
                                             "target whose image at the desired pose gives s* (default: target)"),
                       SERVOSIM_RENDERED_MODE_PARAMS);
