// example_centroid: the centroid (xg, yg) of a target's points, in
// normalized image coordinates, as a sensor plugin.
//
// s = (xg, yg) = (1/n) sum_i (X_i/Z_i, Y_i/Z_i)  [6.12]
// L_hat = L_x(xg, yg, Z_mean): the point matrix [6.16] at the centroid and
//         the points' mean depth (the usual approximation);
// L_true = (1/n) sum_i L_x(x_i, y_i, Z_i): exact, since s is a mean of points.
#include <string>

#include <servosim/sdk.hpp>
#include <servosim/vs/point_feature.hpp>

namespace {

using servosim::Pose;
using servosim::Vector3;
namespace sdk = servosim::sdk;

class Centroid : public sdk::Sensor {
 public:
  explicit Centroid(const sdk::Context& ctx) : ctx_(ctx), target_(ctx.string("target")) {
    if (ctx.target_geometry(target_).points.empty())
      throw sdk::Error(SERVOSIM_BAD_PARAMETER, "example_centroid: target '" + target_ + "' has no points");
  }

  int dimension() const override { return 2; }
  std::string feature_name(int row) const override { return row == 0 ? "xg" : "yg"; }

  void measure(const sdk::Request& request, sdk::SensorOutput& out) override {
    const sdk::At at = request.at;
    const sdk::TargetGeometry target = ctx_.target_geometry(target_);
    // cMb = (wMc)^-1 wMb: the target's body seen from this sensor's camera.
    const Pose cMb = ctx_.frame_pose("", at).inverse() * ctx_.frame_pose(target.body, at);
    double xg = 0.0, yg = 0.0, Z_mean = 0.0;
    servosim::InteractionMatrix<2> L_true = servosim::InteractionMatrix<2>::Zero();
    for (const Vector3& bX : target.points) {
      const Vector3 cX = cMb * bX;
      if (cX.z() <= 0.0) throw sdk::Error(SERVOSIM_FEATURE_LOST, "example_centroid: a point is behind the camera");
      const double x = cX.x() / cX.z(), y = cX.y() / cX.z();  // [6.12]
      xg += x;
      yg += y;
      Z_mean += cX.z();
      L_true += servosim::point_interaction(x, y, cX.z());
    }
    const double n = static_cast<double>(target.points.size());
    xg /= n;
    yg /= n;
    Z_mean /= n;
    out.s << xg, yg;
    out.L_hat = servosim::point_interaction(xg, yg, Z_mean);  // [6.16]
    if (out.wants_L_true()) out.L_true() = L_true / n;
  }

 private:
  const sdk::Context& ctx_;
  std::string target_;
};

}  // namespace

SERVOSIM_SENSOR_PLUGIN(Centroid, "example_centroid", "1.0",
                       "centroid (xg, yg) of a target's points, normalized coordinates, L [6.16] at the mean depth",
                       SERVOSIM_PARAM_STRING("target", SERVOSIM_REQUIRED, "the target whose points are averaged"));
