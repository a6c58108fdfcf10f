// hybrid_2half_d: 2-1/2-D visual servoing (section 6.3.2.1.3) with one
// characteristic point P of the object (`point`, in the object frame) and the
// rotation c*Rc, c*Mc = inverse(wMc*) wMc with wMc* the desired camera pose.
//
// The chapter writes the task as an error e. Here s and s* are chosen so that
// the host's e = s - s* is exactly the chapter's e, and L_hat = L_e:
//   variant xy_logz_thetau [6.73]:
//     s = (x, y, log Z, thetaU of c*Rc),   s* = (x*, y*, log Z*, 0)
//     e = (x - x*, y - y*, log(Z/Z*), thetaU),  L = hybrid_2half_d_interaction
//   variant cstar_t_c_xy_thetauz [6.75]:
//     s = (c*_t_c, x, y, theta u_z),       s* = (0, x*, y*, 0)
//     e = (c*_t_c, x - x*, y - y*, theta u_z),  L = hybrid_2half_d_translation_interaction
// (log Z of a depth in metres: only log Z - log Z* = log(Z/Z*) has a meaning.)
// x, y: P's pixel in the true camera read back through the model intrinsics
// (IdealCamera::project), so calibration errors show in s and L_hat; Z, Z*,
// c*_t_c and thetaU are exact (ideal mode). The depth in L_hat is `depth`:
// current (Z at the measured configuration), desired (Z*) or constant.
// L_true is the exact derivative of this s: L at the true (x, y) and Z, its
// x and y rows scaled by fx/fx_model and fy/fy_model (x = fx/fx_model x_true + const).
// Invalid rows: x, y when P is outside the image; x, y (and log Z) when P is
// behind the camera or the depth chosen for L_hat is not > 0.
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "ideal_camera.hpp"
#include "sensor_params.hpp"
#include "servosim/math/theta_u.hpp"
#include "servosim/vs/hybrid_2half_d.hpp"

namespace servosim::sensors {
namespace {

enum class Variant { XyLogzThetaU, CstarTcXyThetaUz };

Variant parse_variant(const std::string& text) {
  if (text == "xy_logz_thetau") return Variant::XyLogzThetaU;
  if (text == "cstar_t_c_xy_thetauz") return Variant::CstarTcXyThetaUz;
  throw std::invalid_argument(
      "hybrid_2half_d: parameter 'variant': expected xy_logz_thetau or cstar_t_c_xy_thetauz, got '" + text + "'");
}

// A declared list of 3 finite numbers (checked by the host and the SDK).
Vector3 parse_point(const std::vector<double>& p) { return Vector3(p[0], p[1], p[2]); }

class Hybrid2HalfD : public sdk::Sensor {
 public:
  explicit Hybrid2HalfD(const sdk::Context& ctx)
      : ctx_(ctx),
        camera_(ctx),
        map_(camera_.model_map()),
        object_(ctx.string("object")),
        variant_(parse_variant(ctx.string("variant"))),
        oP_(parse_point(ctx.numbers("point"))),
        depth_(depth_choice(ctx)),
        depth_value_(ctx.number("depth_value")) {
    check_object_frame(ctx, "hybrid_2half_d", object_);
  }

  int dimension() const override { return 6; }

  std::string feature_name(int row) const override {
    static const char* const xy_logz_thetau[6] = {"x", "y", "logZ", "tux", "tuy", "tuz"};
    static const char* const cstar_t_c_xy_thetauz[6] = {"tx", "ty", "tz", "x", "y", "tuz"};
    return (variant_ == Variant::XyLogzThetaU ? xy_logz_thetau : cstar_t_c_xy_thetauz)[row];
  }

  // The point's (x, y) rows are an image point (normalized coordinates).
  sdk::FeatureInfo feature_info(int row) const override {
    const int x_row = variant_ == Variant::XyLogzThetaU ? 0 : 3;
    if (row == x_row) return sdk::image_x(feature_name(row), 0);
    if (row == x_row + 1) return sdk::image_y(feature_name(row), 0);
    return sdk::Sensor::feature_info(row);
  }

  void measure(const sdk::Request& request, sdk::SensorOutput& out) override {
    const sdk::At at = request.at;
    const Pose wMc = ctx_.frame_pose({}, at);
    const Pose cMo = inverse(wMc) * ctx_.frame_pose(object_, at);
    const Pose cdMc = cdMc_at(ctx_, at, wMc);
    const Vector3 theta_u = theta_u_from_rotation(cdMc.linear());  // [6.44]

    const Vector3 cP = cMo * oP_;
    Eigen::Vector2d x_true = Eigen::Vector2d::Zero(), x = Eigen::Vector2d::Zero();
    const bool in_image = camera_.project(cP, x_true, x);
    const bool in_front = cP.z() > 0.0;
    const double Z_hat = depth_ == DepthChoice::Current   ? cP.z()
                         : depth_ == DepthChoice::Desired ? (camera_.cMf(object_, sdk::At::Desired) * oP_).z()
                                                          : depth_value_;
    const bool point_ok = in_image && Z_hat > 0.0;
    // The matrices are formed with harmless stand-ins (x = 0, Z = 1) for a
    // point that cannot be measured; its rows are then zeroed and invalidated.
    const Eigen::Vector2d x_L = point_ok ? x : Eigen::Vector2d::Zero();
    const double Z_L = point_ok ? Z_hat : 1.0;
    const double Z_true = in_front ? cP.z() : 1.0;

    int xy = 0;  // first row of (x, y)
    if (variant_ == Variant::XyLogzThetaU) {
      out.s << x, (in_front ? std::log(cP.z()) : 0.0), theta_u;  // s - s* = e of [6.73]
      out.L_hat = hybrid_2half_d_interaction(x_L, Z_L, theta_u);  // [6.73]
      if (out.wants_L_true()) out.L_true() = hybrid_2half_d_interaction(x_true, Z_true, theta_u);
      if (!in_front) invalidate(out, 2);
    } else {
      xy = 3;
      out.s << cdMc.translation(), x, theta_u.z();  // s - s* = e of [6.75]
      out.L_hat = hybrid_2half_d_translation_interaction(cdMc.linear(), x_L, Z_L);  // [6.75]
      if (out.wants_L_true()) out.L_true() = hybrid_2half_d_translation_interaction(cdMc.linear(), x_true, Z_true);
    }
    if (out.wants_L_true()) {
      out.L_true().row(xy) *= map_.kx;  // dx/dx_true
      out.L_true().row(xy + 1) *= map_.ky;
    }
    if (!point_ok) {
      invalidate(out, xy);
      invalidate(out, xy + 1);
    }
  }

 private:
  static void invalidate(sdk::SensorOutput& out, int row) {
    out.set_valid(row, false);
    out.s(row) = 0.0;
    out.L_hat.row(row).setZero();
    if (out.wants_L_true()) out.L_true().row(row).setZero();
  }

  const sdk::Context& ctx_;
  IdealCamera camera_;
  ModelMap map_;
  std::string object_;
  Variant variant_;
  Vector3 oP_;  // the characteristic point, object frame
  DepthChoice depth_;
  double depth_value_;
};

}  // namespace
}  // namespace servosim::sensors

SERVOSIM_SENSOR_PLUGIN(servosim::sensors::Hybrid2HalfD, "hybrid_2half_d", "1.0",
                       "2-1/2-D features of one point and c*Rc, L [6.73] / [6.75]",
                       SERVOSIM_PARAM_STRING("object", SERVOSIM_REQUIRED, "frame (body) of the object"),
                       SERVOSIM_PARAM_CHOICE("variant", "xy_logz_thetau", "xy_logz_thetau|cstar_t_c_xy_thetauz",
                                             "xy_logz_thetau (x, y, log Z, thetaU) [6.73] or "
                                             "cstar_t_c_xy_thetauz (c*_t_c, x, y, theta u_z) [6.75]"),
                       SERVOSIM_PARAM_NUMBER_LIST("point", "[0, 0, 0]",
                                                  "the characteristic point in the object frame, m")
                           .items(3),
                       SERVOSIM_PARAM_CHOICE("depth", "current", "current|desired|constant",
                                             "depth in L-hat: current (true Z), desired (Z*), constant"),
                       SERVOSIM_PARAM_NUMBER("depth_value", "1.0", "depth used when depth = constant, m").above(0.0));
