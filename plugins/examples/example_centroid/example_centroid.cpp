// example_centroid: the centroid (xg, yg) of a target's points, in
// normalized image coordinates, as a sensor plugin.
//
// s = (xg, yg) = (1/n) sum_i (X_i/Z_i, Y_i/Z_i)  [6.12]
// L_hat = L_x(xg, yg, Z_mean): the point matrix [6.16] at the centroid and
//         the points' mean depth, the usual approximation: it leaves out the
//         spread of the image points (their second-order centred moments), so
//         it is exact only when every point projects to the same image point;
// L_true = (1/n) sum_i L_x(x_i, y_i, Z_i): exact, since s is a mean of points.
//
// test/example_centroid_test.cpp checks all three with the test kit.
#include <string>

#include <servosim/sdk.hpp>
#include <servosim/vs/point_feature.hpp>

namespace {

using servosim::Pose;
using servosim::Vector3;
namespace sdk = servosim::sdk;

class Centroid : public sdk::Sensor {
 public:
  // The target's geometry is fixed by the scene: read it once, here. An
  // unknown target makes the host service fail with SERVOSIM_BAD_PARAMETER,
  // which refuses the creation with the host's message.
  explicit Centroid(const sdk::Context& ctx) : ctx_(ctx), target_(ctx.target_geometry(ctx.string("target"))) {
    const bool has_points = target_.kind == sdk::GeometryKind::Points || target_.kind == sdk::GeometryKind::Polygon;
    if (!has_points || target_.points.empty())
      throw sdk::Error(SERVOSIM_BAD_PARAMETER,
                       "example_centroid: target '" + ctx.string("target") + "' has no points");
  }

  int dimension() const override { return 2; }
  std::string feature_name(int row) const override { return row == 0 ? "xg" : "yg"; }
  // The two rows are one image point: the host draws its trajectory.
  sdk::FeatureInfo feature_info(int row) const override {
    return row == 0 ? sdk::image_x(feature_name(0), 0) : sdk::image_y(feature_name(1), 0);
  }

  void measure(const sdk::Request& request, sdk::SensorOutput& out) override {
    // Poses change at every call: ask the host each time, at the configuration requested.
    // cMb = (wMc)^-1 wMb: the target's body seen from this sensor's camera.
    const Pose cMb = ctx_.frame_pose("", request.at).inverse() * ctx_.frame_pose(target_.body, request.at);
    double xg = 0.0, yg = 0.0, Z_mean = 0.0;
    servosim::InteractionMatrix<2> L_true = servosim::InteractionMatrix<2>::Zero();
    for (const Vector3& bX : target_.points) {
      const Vector3 cX = cMb * bX;
      if (cX.z() <= 0.0) throw sdk::Error(SERVOSIM_FEATURE_LOST, "example_centroid: a point is behind the camera");
      const double x = cX.x() / cX.z(), y = cX.y() / cX.z();  // [6.12]
      xg += x;
      yg += y;
      Z_mean += cX.z();
      L_true += servosim::point_interaction(x, y, cX.z());  // [6.16]
    }
    const double n = static_cast<double>(target_.points.size());
    xg /= n;
    yg /= n;
    Z_mean /= n;
    out.s << xg, yg;
    out.L_hat = servosim::point_interaction(xg, yg, Z_mean);  // [6.16]
    if (out.wants_L_true()) out.L_true() = L_true / n;       // declares L_true given
  }

 private:
  const sdk::Context& ctx_;     // alive as long as this instance
  sdk::TargetGeometry target_;  // points in the frame target_.body
};

}  // namespace

SERVOSIM_SENSOR_PLUGIN(Centroid, "example_centroid", "1.0",
                       "centroid (xg, yg) of a target's points, normalized coordinates, L [6.16] at the mean depth",
                       SERVOSIM_PARAM_STRING("target", SERVOSIM_REQUIRED, "the target whose points are averaged"));
