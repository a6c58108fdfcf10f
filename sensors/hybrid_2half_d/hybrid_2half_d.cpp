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
//
// mode: rendered: from the dots of the points target `target`
// (rendered_points.hpp), read through the model intrinsics, by `estimation`:
//   pnp:        c^Mo by solvePnP (IPPE) as pose3d does, and c*^Mo from the
//               desired image: x, y, Z of P and c*Rc from those estimates;
//   homography: no 3-D model [6.73]: the homography between the desired and
//               the current dots gives c*Rc, c*t_c / d* and Z/Z* of P, which
//               must then be one of the target's points (its dot gives x, y);
//               s's log Z row is log(Z/Z*) and s*'s is 0 (e is unchanged).
//               Z* (of P, for L-hat and for d* = Z* n*^T x*) is the desired
//               image's depth at P's dot, or depth_value with depth: constant.
//               The plane's normal in the desired frame, which picks one of
//               the decomposition's solutions, is taken from the model.
// Rows are invalid while fewer than 4 dots are seen. No L_true.
#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "ideal_camera.hpp"
#include "rendered_points.hpp"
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
        depth_value_(ctx.number("depth_value")),
        options_(ctx),
        homography_(ctx.string("estimation") == "homography") {
    check_object_frame(ctx, "hybrid_2half_d", object_);
    if (!options_.rendered) return;
    const std::string target = ctx.string("target");
    if (target.empty())
      throw std::invalid_argument("hybrid_2half_d: mode 'rendered' needs parameter 'target': the points whose dots are measured");
    geometry_ = read_target_geometry(ctx, "hybrid_2half_d", target);
    if (geometry_.kind != sdk::GeometryKind::Points || geometry_.points.size() < 4)
      throw std::invalid_argument("hybrid_2half_d: parameter 'target': '" + target +
                                  "' must be a points target of at least 4 points");
    tracker_.emplace(ctx, camera_, options_);
    if (homography_) {
      // P among the target's points (in the target's body frame).
      const Pose bMo = inverse(ctx.frame_pose(geometry_.body)) * ctx.frame_pose(object_);
      for (std::size_t i = 0; i < geometry_.points.size(); ++i)
        if ((geometry_.points[i] - bMo * oP_).norm() < 1e-9) p_index_ = static_cast<int>(i);
      if (p_index_ < 0)
        throw std::invalid_argument("hybrid_2half_d: estimation 'homography': parameter 'point' must be one of the points "
                                    "of target '" + target + "' (its dot gives x, y)");
    }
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
    if (options_.rendered) return measure_rendered(request, out);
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
  // s and L-hat from the estimated (x, y) of P, its log Z (or log Z/Z*), Z for L-hat, c*Rc and c*t_c.
  void write(sdk::SensorOutput& out, const Eigen::Vector2d& x, double log_z, double Z_hat, const Matrix3& cdRc,
             const Vector3& cdtc) {
    const Vector3 theta_u = theta_u_from_rotation(cdRc);  // [6.44]
    if (variant_ == Variant::XyLogzThetaU) {
      out.s << x, log_z, theta_u;
      out.L_hat = hybrid_2half_d_interaction(x, Z_hat, theta_u);  // [6.73]
    } else {
      out.s << cdtc, x, theta_u.z();
      out.L_hat = hybrid_2half_d_translation_interaction(cdRc, x, Z_hat);  // [6.75]
    }
  }

  void measure_rendered(const sdk::Request& request, sdk::SensorOutput& out) {
    const DotTracker::Measurement m = tracker_->measure(request, geometry_);
    std::vector<Eigen::Vector3d> object_points;
    std::vector<Eigen::Vector2d> image_points;
    bool all = true;
    for (std::size_t i = 0; i < geometry_.points.size(); ++i) {
      if (!m.pixels[i]) {
        all = false;
        continue;
      }
      object_points.push_back(geometry_.points[i]);
      image_points.push_back(pixel_to_model(*m.pixels[i], camera_.model_camera()));
    }
    const auto lost = [&] {
      for (int r = 0; r < out.k; ++r) out.set_valid(r, false);
    };
    if (object_points.size() < 4) return lost();
    if (!homography_) {
      std::optional<Pose>& last = request.for_s_star ? last_desired_ : last_current_;
      const std::optional<Pose> cMb =
          vision::pose_from_points(object_points, image_points, vision::PnpMethod::Ippe, last ? &*last : nullptr);
      if (!cMb) return lost();
      last = cMb;
      const Pose bMo = inverse(ctx_.frame_pose(geometry_.body, request.at)) * ctx_.frame_pose(object_, request.at);
      const Pose cMo = *cMb * bMo;
      if (request.for_s_star) cdMo_ = cMo;
      const Pose cdMc = request.for_s_star ? Pose::Identity() : cdMo_ * inverse(cMo);
      const Vector3 cP = cMo * oP_;
      if (!(cP.z() > 0.0)) return lost();
      const double Z_star = (cdMo_ * oP_).z();
      const double Z_hat = depth_ == DepthChoice::Current ? cP.z() : depth_ == DepthChoice::Desired ? Z_star : depth_value_;
      write(out, cP.head<2>() / cP.z(), std::log(cP.z()), Z_hat, cdMc.linear(), cdMc.translation());
      return;
    }
    // Homography: every dot is needed, in the same order in both images.
    if (!all) return lost();
    const std::size_t p = static_cast<std::size_t>(p_index_);
    if (request.for_s_star) {
      desired_points_ = image_points;
      z_star_ = depth_ == DepthChoice::Constant ? depth_value_ : m.depth[p];
      if (!(z_star_ > 0.0)) return lost();
      write(out, image_points[p], 0.0, z_star_, Matrix3::Identity(), Vector3::Zero());
      return;
    }
    // P first: homography_motion gives Z/Z* of its first point.
    std::vector<Eigen::Vector2d> current = image_points, desired = desired_points_;
    std::swap(current[0], current[p]);
    std::swap(desired[0], desired[p]);
    const Pose cdMb = inverse(ctx_.frame_pose({}, sdk::At::Desired)) * ctx_.frame_pose(geometry_.body, sdk::At::Desired);
    const Vector3 normal = cdMb.linear().col(2) * (cdMb.linear().col(2).dot(cdMb.translation()) > 0.0 ? 1.0 : -1.0);
    const std::optional<vision::HomographyMotion> h = vision::homography_motion(current, desired, normal);
    if (!h || !(h->Z_over_Zstar_of_point0 > 0.0)) return lost();
    const double r = h->Z_over_Zstar_of_point0;
    const double d_star = z_star_ * h->normal.dot(Vector3(desired[0].x(), desired[0].y(), 1.0));
    const double Z_hat = depth_ == DepthChoice::Current ? r * z_star_ : depth_ == DepthChoice::Desired ? z_star_ : depth_value_;
    write(out, image_points[p], std::log(r), Z_hat, h->cdRc, h->t_over_d * d_star);
  }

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
  RenderedOptions options_;
  bool homography_;
  // rendered mode
  sdk::TargetGeometry geometry_;
  std::optional<DotTracker> tracker_;
  int p_index_ = -1;                                 // homography: P's index among the target's points
  std::optional<Pose> last_current_, last_desired_;  // pnp: the last estimates of c^Mb
  Pose cdMo_ = Pose::Identity();                     // pnp: c*^Mo from the desired image
  std::vector<Eigen::Vector2d> desired_points_;      // homography: the desired image's dots, normalized
  double z_star_ = 1.0;                              // homography: Z* of P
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
                       SERVOSIM_PARAM_NUMBER("depth_value", "1.0", "depth used when depth = constant, m").above(0.0),
                       SERVOSIM_PARAM_STRING("target", "", "rendered: the points target whose dots are measured"),
                       SERVOSIM_PARAM_CHOICE("estimation", "pnp", "pnp|homography",
                                             "rendered: the pose by solvePnP, or the homography with no 3-D model"),
                       SERVOSIM_RENDERED_MODE_PARAMS);
