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
#include <stdexcept>
#include <string>

#include "ideal_camera.hpp"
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
        rotation_(parse_rotation(ctx.string("rotation"))) {
    if (translation_ == Translation::None && rotation_ == Rotation::None)
      throw std::invalid_argument("pose3d: parameters 'translation' and 'rotation' are both 'none': nothing to measure");
    check_object_frame(ctx, "pose3d", object_);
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
    const Pose wMc = ctx_.frame_pose({}, at);
    const Pose cMo = inverse(wMc) * ctx_.frame_pose(object_, at);
    const Pose cdMc = cdMc_at(ctx_, at, wMc);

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
    if (out.wants_L_true()) out.L_true() = out.L_hat;
  }

 private:
  const sdk::Context& ctx_;
  std::string object_;
  Translation translation_;
  Rotation rotation_;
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
                                             "(thetaU of cRc* [6.49]) or none"));
