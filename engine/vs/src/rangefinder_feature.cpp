#include "servosim/vs/rangefinder_feature.hpp"

#include <cmath>
#include <string>

#include "servosim/math/check.hpp"
#include "servosim/math/se3.hpp"
#include "servosim/math/twist_transform.hpp"

namespace servosim {

namespace {

constexpr double kMinBeamCosine = 1e-9;

// Z = sd / sn_z, checked; `who` and `prefix` name the caller and the sensor.
double beam_distance(const Vector3& sn, double sd, const char* who, const std::string& prefix) {
  require(std::abs(sn.z()) > kMinBeamCosine, who,
          prefix + "beam parallel to the plane: |n . z_s| must be > 1e-9", sn.z());
  const double Z = sd / sn.z();
  require(std::isfinite(Z) && Z > 0.0, who,
          prefix + "plane must lie ahead of the sensor: distance Z along z_s must be finite and > 0", Z);
  return Z;
}

RowVector6 exact_row(const Vector3& sn, double Z) {
  const double inz = 1.0 / sn.z();
  RowVector6 L;
  // -1/nz [ n^T  (P x n)^T ], P = (0, 0, Z); the general form behind [6.103].
  L << -sn.x() * inz, -sn.y() * inz, -1.0, Z * sn.y() * inz, -Z * sn.x() * inz, 0.0;
  return L;
}

RowVector6 perpendicular_row() {
  RowVector6 L;
  L << 0.0, 0.0, -1.0, 0.0, 0.0, 0.0;  // [6.103]
  return L;
}

}  // namespace

RowVector6 rangefinder_interaction(const Vector3& sn, double Z, RangefinderModel model) {
  require_unit(sn, "rangefinder_interaction", "plane normal sn");
  require(std::isfinite(Z) && Z > 0.0, "rangefinder_interaction", "distance Z must be finite and > 0", Z);
  require(std::abs(sn.z()) > kMinBeamCosine, "rangefinder_interaction",
          "beam parallel to the plane: |n . z_s| must be > 1e-9", sn.z());
  return model == RangefinderModel::kExact ? exact_row(sn, Z) : perpendicular_row();
}

Feature<1> rangefinder_feature(const Vector3& sn, double sd, RangefinderModel model) {
  require_unit(sn, "rangefinder_feature", "plane normal sn");
  require_finite(sd, "rangefinder_feature", "plane offset sd");
  const double Z = beam_distance(sn, sd, "rangefinder_feature", "");
  Feature<1> f;
  f.s(0) = Z;
  f.L = model == RangefinderModel::kExact ? exact_row(sn, Z) : perpendicular_row();
  return f;
}

RowVector6 rangefinder_interaction_parallel(const Vector3& oX_i) {
  require_finite(oX_i, "rangefinder_interaction_parallel", "sensor position oX_i");
  RowVector6 L;
  L << 0.0, 0.0, -1.0, -oX_i.y(), oX_i.x(), 0.0;  // [6.105]
  return L;
}

FeatureX rangefinder_array_feature(const std::vector<Pose>& oMs, const Vector3& on, double od,
                                   RangefinderModel model) {
  const char* who = "rangefinder_array_feature";
  require(!oMs.empty(), who, "needs at least one sensor");
  require_unit(on, who, "plane normal on");
  require_finite(od, who, "plane offset od");
  const Eigen::Index n = static_cast<Eigen::Index>(oMs.size());
  FeatureX f;
  f.s.resize(n);
  f.L.resize(n, 6);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Pose& oMsi = oMs[static_cast<std::size_t>(i)];
    const std::string prefix = "sensor " + std::to_string(i) + ": ";
    require_finite(oMsi.matrix(), who, prefix + "pose oMs");
    // Plane in the sensor frame: on . (oRs X + ots) = od.
    const Vector3 sn = oMsi.linear().transpose() * on;
    const double sd = od - on.dot(oMsi.translation());
    const double Z = beam_distance(sn, sd, who, prefix);
    const RowVector6 L_s = model == RangefinderModel::kExact ? exact_row(sn, Z) : perpendicular_row();
    f.s(i) = Z;
    f.L.row(i) = change_frame(L_s, inverse(oMsi));  // [6.104]: L_o = L_s sVo
  }
  return f;
}

}  // namespace servosim
