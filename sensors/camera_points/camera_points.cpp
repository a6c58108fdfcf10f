// camera_points: the image points of a target, s = (x1, y1, ..., xn, yn) in
// normalized coordinates [6.12] (or pixels [6.18]), with L-hat [6.16] / [6.19]
// at the depth the scene chooses. s* may come from another target
// (`desired_target`): a desired image taught on a different object, which the
// camera may be unable to reach (then the task has a local minimum [6.85]).
#include <cmath>

#include "ideal_camera.hpp"
#include "sensor_params.hpp"
#include "servosim/vs/point_feature.hpp"

namespace servosim::sensors {
namespace {

class CameraPoints : public sdk::Sensor {
 public:
  explicit CameraPoints(const sdk::Context& ctx)
      : ctx_(ctx),
        camera_(ctx),
        target_(ctx.string("target")),
        geometry_(ctx.target_geometry(target_)),
        desired_geometry_(desired_geometry(ctx, target_, geometry_)),
        depth_(parse_depth_choice(ctx.string("depth"))),
        depth_value_(ctx.number("depth_value")),
        pixels_(parse_units(ctx.string("units"))) {
    if (geometry_.kind != sdk::GeometryKind::Points && geometry_.kind != sdk::GeometryKind::Polygon)
      throw std::invalid_argument("camera_points: target '" + target_ + "' has no points");
    if (geometry_.points.empty()) throw std::invalid_argument("camera_points: target '" + target_ + "' is empty");
    if (desired_geometry_.points.size() != geometry_.points.size())
      throw std::invalid_argument("camera_points: desired_target has " +
                                  std::to_string(desired_geometry_.points.size()) + " points, target '" + target_ +
                                  "' has " + std::to_string(geometry_.points.size()));
    check_depth_value("camera_points", depth_, depth_value_);
  }

  int dimension() const override { return 2 * static_cast<int>(geometry_.points.size()); }

  std::string feature_name(int row) const override {
    return std::string(pixels_ ? (row % 2 ? "yp" : "xp") : (row % 2 ? "y" : "x")) + std::to_string(row / 2);
  }

  void measure(sdk::At at, sdk::SensorOutput& out) override {
    const sdk::TargetGeometry& geometry = at == sdk::At::Desired ? desired_geometry_ : geometry_;
    const Pose cMo = camera_.cMf(geometry.body, at);
    const Pose cdMo = depth_ == DepthChoice::Desired ? camera_.cMf(desired_geometry_.body, sdk::At::Desired) : cMo;
    const Intrinsics model = camera_.model();
    const Intrinsics truth = camera_.truth();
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
                       : depth_ == DepthChoice::Desired ? (cdMo * geometry_.points[i]).z()
                                                        : depth_value_;
      if (pixels_) {
        const Eigen::Vector2d xp = normalized_to_pixel(x.x(), x.y(), model);
        out.s.segment<2>(r) = xp;
        out.L_hat.middleRows<2>(r) = point_interaction_px(xp.x(), xp.y(), Z, model);
        if (out.wants_L_true()) {
          const Eigen::Vector2d xp_true = normalized_to_pixel(x_true.x(), x_true.y(), truth);
          out.L_true.middleRows<2>(r) = point_interaction_px(xp_true.x(), xp_true.y(), cX.z(), truth);
        }
      } else {
        out.s.segment<2>(r) = x;
        out.L_hat.middleRows<2>(r) = point_interaction(x.x(), x.y(), Z);  // [6.16]
        if (out.wants_L_true()) out.L_true.middleRows<2>(r) = point_interaction(x_true.x(), x_true.y(), cX.z());
      }
    }
  }

 private:
  static sdk::TargetGeometry desired_geometry(const sdk::Context& ctx, const std::string& target,
                                             const sdk::TargetGeometry& own) {
    const std::string name = ctx.string("desired_target");
    return name.empty() || name == target ? own : ctx.target_geometry(name);
  }

  static bool parse_units(const std::string& units) {
    if (units == "normalized") return false;
    if (units == "pixels") return true;
    throw std::invalid_argument("parameter 'units': expected normalized or pixels, got '" + units + "'");
  }

  const sdk::Context& ctx_;
  IdealCamera camera_;
  std::string target_;
  sdk::TargetGeometry geometry_;
  sdk::TargetGeometry desired_geometry_;
  DepthChoice depth_;
  double depth_value_;
  bool pixels_;
};

}  // namespace
}  // namespace servosim::sensors

SERVOSIM_SENSOR_PLUGIN(servosim::sensors::CameraPoints, "camera_points", "1.0",
                       "Image points of a target (normalized or pixels) with L [6.16]/[6.19]",
                       SERVOSIM_PARAM_STRING("target", SERVOSIM_REQUIRED, "target whose points are observed"),
                       SERVOSIM_PARAM_STRING("depth", "current",
                                             "depth in L-hat: current (true Z), desired (Z*), constant"),
                       SERVOSIM_PARAM_NUMBER("depth_value", "1.0", "depth used when depth = constant, m"),
                       SERVOSIM_PARAM_STRING("units", "normalized", "normalized or pixels"),
                       SERVOSIM_PARAM_STRING("desired_target", "",
                                             "target whose image at the desired pose gives s* (default: target)"));
