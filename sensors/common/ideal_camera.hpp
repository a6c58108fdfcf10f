// What the camera sensor plugins share in `ideal` measurement mode: exact
// projection of a target's tagged geometry through the world's true camera,
// measured back through the controller's (possibly wrong) camera model
// (model_map.hpp), and the camera's exact poses.
#pragma once

#include <string>

#include "model_map.hpp"
#include "sensor_params.hpp"
#include "servosim/math/se3.hpp"
#include "servosim/sdk.hpp"
#include "servosim/vs/feature.hpp"

namespace servosim::sensors {

inline Intrinsics to_intrinsics(const sdk::CameraModel& m) { return {m.fx, m.fy, m.cx, m.cy}; }

// c*Mc = inverse(wMc*) wMc, wMc* the desired pose of the sensor's camera, from
// wMc at `at`; exactly I at the desired configuration, so that the features
// that vanish there are exactly 0 in s*.
inline Pose cdMc_at(const sdk::Context& ctx, sdk::At at, const Pose& wMc) {
  return at == sdk::At::Desired ? Pose::Identity() : inverse(ctx.frame_pose({}, sdk::At::Desired)) * wMc;
}

class IdealCamera {
 public:
  // Throws std::invalid_argument (the scene's fault) when the sensor's frame
  // is not a camera.
  explicit IdealCamera(const sdk::Context& ctx) : ctx_(ctx), truth_(intrinsics(ctx, true)), model_(intrinsics(ctx, false)) {}

  // Pose of a frame in this camera, now or at the desired configuration.
  Pose cMf(const std::string& frame, sdk::At at) const {
    return inverse(ctx_.frame_pose({}, at)) * ctx_.frame_pose(frame, at);
  }

  // Projects a camera-frame point with the true camera. Returns false when it
  // is behind the camera or outside the image. x_true is its exact normalized
  // position; x_measured the same pixel read back through the model intrinsics.
  bool project(const Vector3& cX, Eigen::Vector2d& x_true, Eigen::Vector2d& x_measured) const {
    if (!(cX.z() > 0.0)) return false;
    x_true = cX.head<2>() / cX.z();
    const double u = truth_.cx + truth_.fx * x_true.x();
    const double v = truth_.cy + truth_.fy * x_true.y();
    x_measured = Eigen::Vector2d((u - model_.cx) / model_.fx, (v - model_.cy) / model_.fy);
    return u >= 0.0 && u < truth_.width && v >= 0.0 && v < truth_.height;
  }

  const Intrinsics truth() const { return to_intrinsics(truth_); }
  const Intrinsics model() const { return to_intrinsics(model_); }
  // x_measured as an affine map of x_true.
  ModelMap model_map() const { return ModelMap(truth(), model()); }
  // The true camera with its image size, for checks in pixels.
  const sdk::CameraModel& true_model() const { return truth_; }
  // The controller's model of it, with its distortion.
  const sdk::CameraModel& model_camera() const { return model_; }

 private:
  static sdk::CameraModel intrinsics(const sdk::Context& ctx, bool truth) {
    try {
      return truth ? ctx.true_camera_model() : ctx.camera_model();
    } catch (const sdk::Error& e) {
      if (e.status() != SERVOSIM_BAD_PARAMETER) throw;
      throw std::invalid_argument(ctx.plugin_name() + ": the frame '" + ctx.frame_name() + "' of sensor '" +
                                  ctx.instance_name() + "' is not a camera (it has no intrinsics): put the sensor on a "
                                  "camera");
    }
  }

  const sdk::Context& ctx_;
  sdk::CameraModel truth_;
  sdk::CameraModel model_;
};

}  // namespace servosim::sensors
