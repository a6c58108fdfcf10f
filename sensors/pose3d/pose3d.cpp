// pose3d: 3-D features from the exact pose of an object, as in `ideal` mode
// (sections 6.2.5, 6.3.2.1.2). s = (translation part, rotation part), either
// part may be left out:
//   translation c_t_o:     s = c_t_o,  s* = c*_t_o,  L = [ -I_3  [c_t_o]x ]        [6.51]
//               o_t_c:     s = o_t_c = -oRc c_t_o,  s* = o_t_c*,  L = [ oRc  0_3 ]  [6.52]-[6.53]
//               cstar_t_c: s = c*_t_c,  s* = 0,  L = [ c*Rc  0_3 ]                  [6.54]
//   rotation    cstar_R_c: s = thetaU of c*Rc,  s* = 0,  L = [ 0_3  L_omega ]       [6.45]-[6.46]
//               c_R_cstar: s = thetaU of cRc*,  s* = 0,  L = [ 0_3  -L_omega(-thetaU) ]  [6.49]
// with c*Mc = inverse(wMc*) wMc, wMc* the desired pose of the sensor's camera
// (so (c_t_o, cstar_R_c) is the set [6.70], (cstar_t_c, cstar_R_c) the set
// [6.71]). At the desired configuration c*Mc = I: the features that vanish
// there are exactly 0 in s*, whether computed or learned. The pose is exact,
// so L_true = L_hat.
//
// mode: rendered: the pose is estimated from the pixels, as a real PBVS does
// it: the dots of the points target `target` (rendered_points.hpp) read
// through the model intrinsics, then solvePnP (`pnp`: ippe for a planar
// target, or iterative, started from the last estimate) gives c^Mb of the
// target's body b, and c^Mo = c^Mb bMo with bMo known from the model. c*^Mo
// is estimated the same way from the desired image, and c*^Mc = c*^Mo c^Mo^-1
// (exactly I at the desired configuration). Rows are invalid while fewer
// than 4 dots are seen. No L_true (the estimate's derivative is unknown).
#include <optional>
#include <stdexcept>
#include <string>

#include "ideal_camera.hpp"
#include "rendered_points.hpp"
#include "sensor_params.hpp"
#include "servosim/math/se3.hpp"
#include "servosim/sdk.hpp"
#include "servosim/vs/pose_features.hpp"

namespace servosim::sensors {
namespace {

enum class Translation { None, CtO, CstarTC, OtC };
enum class Rotation { None, CstarRC, CRCstar };

Translation parse_translation(const std::string& text) {
  if (text == "c_t_o") return Translation::CtO;
  if (text == "cstar_t_c") return Translation::CstarTC;
  if (text == "o_t_c") return Translation::OtC;
  if (text == "none") return Translation::None;
  throw std::invalid_argument("pose3d: parameter 'translation': expected c_t_o, cstar_t_c, o_t_c or none, got '" +
                              text + "'");
}

Rotation parse_rotation(const std::string& text) {
  if (text == "cstar_R_c") return Rotation::CstarRC;
  if (text == "c_R_cstar") return Rotation::CRCstar;
  if (text == "none") return Rotation::None;
  throw std::invalid_argument("pose3d: parameter 'rotation': expected cstar_R_c, c_R_cstar or none, got '" + text +
                              "'");
}

class Pose3d : public sdk::Sensor {
 public:
  explicit Pose3d(const sdk::Context& ctx)
      : ctx_(ctx),
        object_(ctx.string("object")),
        translation_(parse_translation(ctx.string("translation"))),
        rotation_(parse_rotation(ctx.string("rotation"))),
        options_(ctx),
        ippe_(ctx.string("pnp") == "ippe") {
    if (translation_ == Translation::None && rotation_ == Rotation::None)
      throw std::invalid_argument("pose3d: parameters 'translation' and 'rotation' are both 'none': nothing to measure");
    check_object_frame(ctx, "pose3d", object_);
    if (options_.rendered) {
      if (ctx.string("target").empty())
        throw std::invalid_argument("pose3d: mode 'rendered' needs parameter 'target': the points whose dots give the pose");
      geometry_ = read_target_geometry(ctx, "pose3d", ctx.string("target"));
      if (geometry_.kind != sdk::GeometryKind::Points || geometry_.points.size() < 4)
        throw std::invalid_argument("pose3d: parameter 'target': '" + ctx.string("target") +
                                    "' must be a points target of at least 4 points (for solvePnP)");
      camera_.emplace(ctx);
      tracker_.emplace(ctx, *camera_, options_);
    }
  }

  int dimension() const override {
    return (translation_ != Translation::None ? 3 : 0) + (rotation_ != Rotation::None ? 3 : 0);
  }

  std::string feature_name(int row) const override {
    static const char* const axes[3] = {"x", "y", "z"};
    const bool translation_row = translation_ != Translation::None && row < 3;
    return std::string(translation_row ? "t" : "tu") + axes[row % 3];
  }

  void measure(const sdk::Request& request, sdk::SensorOutput& out) override {
    const sdk::At at = request.at;
    Pose cMo, cdMc;
    if (options_.rendered) {
      const std::optional<Pose> estimate = estimate_cMo(request);
      if (!estimate) {
        for (int r = 0; r < out.k; ++r) out.set_valid(r, false);
        return;
      }
      cMo = *estimate;
      if (request.for_s_star) cdMo_ = cMo;
      cdMc = request.for_s_star ? Pose::Identity() : cdMo_ * inverse(cMo);
    } else {
      const Pose wMc = ctx_.frame_pose({}, at);
      cMo = inverse(wMc) * ctx_.frame_pose(object_, at);
      cdMc = cdMc_at(ctx_, at, wMc);
    }

    int row = 0;
    if (translation_ != Translation::None) {
      const Feature<3> f = translation_ == Translation::CtO       ? object_origin_feature(cMo)             // [6.51]
                           : translation_ == Translation::OtC     ? camera_origin_in_object_feature(cMo)   // [6.53]
                                                                  : camera_origin_in_desired_feature(cdMc);  // [6.54]
      out.s.segment<3>(row) = f.s;
      out.L_hat.middleRows<3>(row) = f.L;
      row += 3;
    }
    if (rotation_ != Rotation::None) {
      const Feature<3> f = rotation_ == Rotation::CstarRC ? theta_u_cdRc_feature(cdMc.linear())               // [6.45]
                                                          : theta_u_cRcd_feature(cdMc.linear().transpose());  // [6.49]
      out.s.segment<3>(row) = f.s;
      out.L_hat.middleRows<3>(row) = f.L;
    }
    if (out.wants_L_true() && !options_.rendered) out.L_true() = out.L_hat;
  }

 private:
  // c^Mo from the dots of the image at request.at; nullopt when fewer than 4
  // are seen or solvePnP fails.
  std::optional<Pose> estimate_cMo(const sdk::Request& request) {
    const DotTracker::Measurement m = tracker_->measure(request, geometry_);
    std::vector<Eigen::Vector3d> object_points;
    std::vector<Eigen::Vector2d> image_points;
    for (std::size_t i = 0; i < geometry_.points.size(); ++i) {
      if (!m.pixels[i]) continue;
      object_points.push_back(geometry_.points[i]);
      image_points.push_back(pixel_to_model(*m.pixels[i], camera_->model_camera()));
    }
    if (object_points.size() < 4) return std::nullopt;
    std::optional<Pose>& last = request.for_s_star ? last_desired_ : last_current_;
    const std::optional<Pose> cMb = vision::pose_from_points(
        object_points, image_points, ippe_ ? vision::PnpMethod::Ippe : vision::PnpMethod::Iterative,
        last ? &*last : nullptr);
    if (!cMb) return std::nullopt;
    last = cMb;
    // bMo: the object in the target's body, from the model.
    const Pose bMo = inverse(ctx_.frame_pose(geometry_.body, request.at)) * ctx_.frame_pose(object_, request.at);
    return *cMb * bMo;
  }

  const sdk::Context& ctx_;
  std::string object_;
  Translation translation_;
  Rotation rotation_;
  RenderedOptions options_;
  bool ippe_;
  // rendered mode
  sdk::TargetGeometry geometry_;
  std::optional<IdealCamera> camera_;
  std::optional<DotTracker> tracker_;
  std::optional<Pose> last_current_, last_desired_;  // the last estimates of c^Mb, for the iterative PnP
  Pose cdMo_ = Pose::Identity();                     // c*^Mo estimated from the desired image
};

}  // namespace
}  // namespace servosim::sensors

SERVOSIM_SENSOR_PLUGIN(servosim::sensors::Pose3d, "pose3d", "1.0",
                       "3-D pose features (translation, thetaU) from the exact pose, L [6.45]-[6.54]",
                       SERVOSIM_PARAM_STRING("object", SERVOSIM_REQUIRED, "frame (body) of the object"),
                       SERVOSIM_PARAM_CHOICE("translation", "c_t_o", "c_t_o|cstar_t_c|o_t_c|none",
                                             "translation part: c_t_o [6.51], cstar_t_c [6.54], o_t_c [6.53] "
                                             "or none"),
                       SERVOSIM_PARAM_CHOICE("rotation", "cstar_R_c", "cstar_R_c|c_R_cstar|none",
                                             "rotation part: cstar_R_c (thetaU of c*Rc [6.45]), c_R_cstar "
                                             "(thetaU of cRc* [6.49]) or none"),
                       SERVOSIM_PARAM_STRING("target", "", "rendered: the points target whose dots give the pose"),
                       SERVOSIM_PARAM_CHOICE("pnp", "ippe", "ippe|iterative",
                                             "rendered: solvePnP's method: ippe (planar targets) or iterative"),
                       SERVOSIM_RENDERED_MODE_PARAMS);
