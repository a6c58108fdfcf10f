#include "servosim/vs/rangefinder_feature.hpp"

#include <cmath>
#include <sstream>
#include <string>

#include "servosim/math/check.hpp"
#include "servosim/math/se3.hpp"
#include "servosim/math/twist_transform.hpp"

namespace servosim {

namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

// Angle between z_s and the normal line of sn (unit), in [0, pi/2]; atan2 keeps
// it accurate at both ends.
double incidence_of(const Vector3& sn) { return std::atan2(std::hypot(sn.x(), sn.y()), std::abs(sn.z())); }

std::string max_incidence_deg() {
  std::ostringstream os;
  os << kRangefinderMaxIncidence * kRadToDeg;
  return os.str();
}

// The one test of the incidence limit.
bool grazing(double incidence) { return incidence > kRangefinderMaxIncidence; }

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

RowVector6 row(const Vector3& sn, double Z, RangefinderModel model) {
  return model == RangefinderModel::kExact ? exact_row(sn, Z) : perpendicular_row();
}

RangefinderReading no_echo(RangefinderEcho why, double incidence) {
  RangefinderReading r;
  r.echo = why;
  r.incidence = incidence;
  return r;
}

// A beam within the incidence limit, the plane at Z along z_s: an echo when
// it lies ahead.
RangefinderReading within_limit(const Vector3& sn, double incidence, double Z, RangefinderModel model) {
  if (!(Z > 0.0)) return no_echo(RangefinderEcho::kBehind, incidence);
  RangefinderReading r;
  r.echo = RangefinderEcho::kEcho;
  r.incidence = incidence;
  r.feature.s(0) = Z;
  r.feature.L = row(sn, Z, model);
  return r;
}

// The reading on a checked plane (sensor frame); grazing wins over behind.
RangefinderReading reading_on(const Plane& s_plane, RangefinderModel model) {
  const double incidence = incidence_of(s_plane.n);
  if (grazing(incidence)) return no_echo(RangefinderEcho::kGrazing, incidence);
  return within_limit(s_plane.n, incidence, s_plane.d / s_plane.n.z(), model);  // |n_z| >= cos 80 deg
}

}  // namespace

std::string describe(RangefinderEcho echo) {
  switch (echo) {
    case RangefinderEcho::kEcho:
      return "echo";
    case RangefinderEcho::kGrazing:
      return "no echo: grazing incidence (more than " + max_incidence_deg() + " deg from the plane's normal)";
    case RangefinderEcho::kBehind:
      return "no echo: the plane is behind the sensor";
  }
  return "unknown rangefinder echo";
}

RowVector6 rangefinder_interaction(const Vector3& sn, double Z, RangefinderModel model) {
  const char* who = "rangefinder_interaction";
  require_unit(sn, who, "plane normal sn");
  require(std::isfinite(Z) && Z > 0.0, who, "distance Z must be finite and > 0", Z);
  const double incidence = incidence_of(sn);
  require(!grazing(incidence), who,
          "no echo past the maximum incidence of " + max_incidence_deg() +
              " deg, so no measured Z (classify a hit with rangefinder_hit); incidence in deg",
          incidence * kRadToDeg);
  return row(sn, Z, model);
}

RangefinderReading rangefinder_hit(const Vector3& sn, double Z, RangefinderModel model) {
  const char* who = "rangefinder_hit";
  require_unit(sn, who, "surface normal sn");
  require(std::isfinite(Z) && Z > 0.0, who, "hit distance Z must be finite and > 0", Z);
  const double incidence = incidence_of(sn);
  if (grazing(incidence)) return no_echo(RangefinderEcho::kGrazing, incidence);
  return within_limit(sn, incidence, Z, model);
}

RangefinderReading rangefinder_feature(const Plane& s_plane, RangefinderModel model) {
  require_plane(s_plane, "rangefinder_feature", "plane");
  return reading_on(s_plane, model);
}

RowVector6 rangefinder_interaction_parallel(const Vector3& oX_i) {
  require_finite(oX_i, "rangefinder_interaction_parallel", "sensor position oX_i");
  RowVector6 L;
  L << 0.0, 0.0, -1.0, -oX_i.y(), oX_i.x(), 0.0;  // [6.105]
  return L;
}

bool RangefinderArrayReading::all_echo() const { return first_without_echo() < 0; }

int RangefinderArrayReading::first_without_echo() const {
  for (std::size_t i = 0; i < sensors.size(); ++i)
    if (!sensors[i].has_echo()) return static_cast<int>(i);
  return -1;
}

RangefinderArrayReading rangefinder_array_feature(const std::vector<Pose>& oMs, const Plane& o_plane,
                                                  RangefinderModel model) {
  const char* who = "rangefinder_array_feature";
  require(!oMs.empty(), who, "needs at least one sensor");
  require_plane(o_plane, who, "plane");
  const Eigen::Index n = static_cast<Eigen::Index>(oMs.size());
  RangefinderArrayReading out;
  out.sensors.reserve(oMs.size());
  out.feature.s = VectorX::Zero(n);
  out.feature.L = InteractionMatrixX::Zero(n, 6);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Pose& oMsi = oMs[static_cast<std::size_t>(i)];
    require_finite(oMsi.matrix(), who, "sensor " + std::to_string(i) + ": pose oMs");
    const Pose sMo = inverse(oMsi);
    out.sensors.push_back(reading_on(transform_plane(sMo, o_plane), model));
    const RangefinderReading& r = out.sensors.back();
    if (!r.has_echo()) continue;
    out.feature.s(i) = r.feature.s(0);
    out.feature.L.row(i) = change_frame(r.feature.L, sMo);  // [6.104]: L_o = L_s sVo
  }
  return out;
}

}  // namespace servosim
