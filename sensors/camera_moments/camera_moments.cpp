// camera_moments: image moments of a planar target (chapter section 6.2.4.3),
// in normalized coordinates:
//  - a `polygon` target: the exact moments of the region bounded by the image
//    of its vertices (the image of a planar polygon is the polygon of the
//    projected vertices), L [6.34], [6.36], [6.38], [6.40];
//  - a `points` target: discrete moments m_ij = sum_k x_k^i y_k^j (a = N is
//    constant, so `a` is refused), L from the points' [6.16]
//    (image_moments.hpp).
// s = the selected ones of (a, xg, yg, alpha) (param `features`), then the
// moments of param `moments`, each m_ij [6.33] or mu_ij [6.37] written
// "m20", "mu11" (single digits i, j, 1 <= i + j <= 7; mu00 = a, mu10 = mu01 = 0
// and m00 = a are refused). alpha [6.39] has period pi; of its representatives
// alpha + k pi, s reports the one in (alpha* - pi/2, alpha* + pi/2], alpha* that
// of the desired image, so s - s* has no jump.
//
// Depth. Every L needs the target plane 1/Z = A x + B y + C [6.25], from the
// target's plane n . X = d (fitted once, in the body frame): `depth`
//   current:  the plane at the measured configuration (true);
//   desired:  the plane at the desired pose (with the current moments);
//   constant: the fronto-parallel plane Z = depth_value.
//
// Model errors. The image is the world's true camera read back through the
// controller's intrinsics: x_m = kx x + bx, y_m = ky y + by. s and L-hat use
// the moments of the measured image and the plane mapped into measured
// coordinates ((A, B, C) K^-1: each image point keeps its true depth).
// L_true, the exact derivative of the measured s, is the chain rule of that
// affine map over the true moments: a_m = kx ky a, mu_ij,m = kx^(i+1) ky^(j+1)
// mu_ij (region; kx^i ky^j discrete), m_ij,m = sum of binomial terms of m_kl.
//
// Loss: a vertex (or point) behind the camera or outside the image, a
// degenerate image (zero area), an undefined orientation (mu20 == mu02 and
// mu11 == 0, e.g. a square seen face-on) throw SERVOSIM_FEATURE_LOST.
#include <Eigen/SVD>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "angles.hpp"
#include "ideal_camera.hpp"
#include "sensor_params.hpp"
#include "servosim/vs/image_moments.hpp"

namespace servosim::sensors {
namespace {

double binomial(int n, int k) {
  double c = 1.0;
  for (int i = 1; i <= k; ++i) c = c * (n - k + i) / i;
  return c;
}

enum class RowKind { Area, Xg, Yg, Alpha, Raw, Centred };

struct Row {
  RowKind kind;
  int i = 0, j = 0;
  std::string name;
  int order() const {  // order of the moments its L needs
    switch (kind) {
      case RowKind::Area:
      case RowKind::Xg:
      case RowKind::Yg: return 2;
      case RowKind::Alpha: return 3;
      default: return i + j + 1;
    }
  }
};

Row parse_feature(const std::string& text) {
  if (text == "a") return {RowKind::Area, 0, 0, text};
  if (text == "xg") return {RowKind::Xg, 0, 0, text};
  if (text == "yg") return {RowKind::Yg, 0, 0, text};
  if (text == "alpha") return {RowKind::Alpha, 0, 0, text};
  throw std::invalid_argument("camera_moments: parameter 'features': expected a list of a, xg, yg, alpha, got '" +
                              text + "'");
}

Row parse_moment(const std::string& text) {
  const bool centred = text.rfind("mu", 0) == 0;
  const std::string digits = text.empty() ? std::string() : text.substr(centred ? 2 : 1);
  const auto bad = [&](const std::string& why) {
    return std::invalid_argument("camera_moments: parameter 'moments': '" + text + "' " + why);
  };
  if (text.empty() || text[0] != 'm' || digits.size() != 2 || !std::isdigit(static_cast<unsigned char>(digits[0])) ||
      !std::isdigit(static_cast<unsigned char>(digits[1])))
    throw bad("is not a moment: expected m<i><j> or mu<i><j> with digits i, j (e.g. m20, mu11)");
  const int i = digits[0] - '0', j = digits[1] - '0';
  if (i + j > Moments::kMaxOrder - 1)
    throw bad("has order " + std::to_string(i + j) + "; its interaction matrix needs moments of order i + j + 1 <= " +
              std::to_string(Moments::kMaxOrder) + ", so i + j <= " + std::to_string(Moments::kMaxOrder - 1));
  if (i + j == 0) throw bad("is the area: use 'a' in parameter 'features'");
  if (centred && i + j == 1) throw bad("is identically 0 (a centred moment of order 1)");
  return {centred ? RowKind::Centred : RowKind::Raw, i, j, text};
}

class CameraMoments : public sdk::Sensor {
 public:
  explicit CameraMoments(const sdk::Context& ctx)
      : camera_(ctx),
        map_(camera_.model_map()),
        target_(ctx.string("target")),
        geometry_(read_target_geometry(ctx, "camera_moments", target_)),
        depth_(depth_choice(ctx)),
        depth_value_(ctx.number("depth_value")) {
    const std::string who = "camera_moments: target '" + target_ + "'";
    if (geometry_.kind != sdk::GeometryKind::Polygon && geometry_.kind != sdk::GeometryKind::Points)
      throw std::invalid_argument(who + " is a " + geometry_kind_name(geometry_.kind) +
                                  " target; expected polygon (a planar region) or points (discrete moments)");
    region_ = geometry_.kind == sdk::GeometryKind::Polygon;
    if (geometry_.points.size() < 3)
      throw std::invalid_argument(who + " has " + std::to_string(geometry_.points.size()) +
                                  " vertices or points; expected at least 3");
    fit_plane(who);

    std::set<std::string> seen;
    const auto add = [&](Row row, const char* param) {
      if (!seen.insert(row.name).second)
        throw std::invalid_argument("camera_moments: parameter '" + std::string(param) + "': '" + row.name +
                                    "' is given twice");
      order_ = std::max(order_, row.order());
      rows_.push_back(std::move(row));
    };
    for (const std::string& f : ctx.strings("features")) add(parse_feature(f), "features");
    for (const std::string& m : ctx.strings("moments")) add(parse_moment(m), "moments");
    if (rows_.empty())
      throw std::invalid_argument("camera_moments: parameters 'features' and 'moments' are both empty: nothing to "
                                  "measure");
    if (!region_ && seen.count("a"))
      throw std::invalid_argument(who + " is a points target: its area a = N is constant (L = 0); leave 'a' out of "
                                        "parameter 'features'");
  }

  int dimension() const override { return static_cast<int>(rows_.size()); }
  std::string feature_name(int row) const override { return rows_[static_cast<std::size_t>(row)].name; }
  double feature_period(int row) const override {
    return rows_[static_cast<std::size_t>(row)].kind == RowKind::Alpha ? kPi : 0.0;
  }

  void measure(const sdk::Request& request, sdk::SensorOutput& out) override {
    const sdk::At at = request.at;
    try {
      measure_rows(at, out);
    } catch (const std::invalid_argument& e) {
      throw sdk::Error(SERVOSIM_FEATURE_LOST, "camera_moments: target '" + target_ + "': " + e.what());
    }
  }

 private:
  // The plane of best fit of the vertices (or points), body frame; refuses
  // collinear or non-coplanar geometry (L assumes one plane).
  void fit_plane(const std::string& who) {
    const Eigen::Index n = static_cast<Eigen::Index>(geometry_.points.size());
    centre_ = Vector3::Zero();
    for (const Vector3& p : geometry_.points) centre_ += p;
    centre_ /= static_cast<double>(n);
    Eigen::MatrixXd centred(n, 3);
    double extent = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      centred.row(i) = (geometry_.points[static_cast<std::size_t>(i)] - centre_).transpose();
      extent = std::max(extent, centred.row(i).norm());
    }
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred, Eigen::ComputeFullV);
    if (!(svd.singularValues()[1] > 1e-9 * svd.singularValues()[0]))
      throw std::invalid_argument(who + ": its vertices or points are all on one line; expected a planar figure");
    normal_ = svd.matrixV().col(2);
    for (Eigen::Index i = 0; i < n; ++i) {
      const double off = std::abs(centred.row(i).dot(normal_.transpose()));
      if (off > 1e-6 * extent)
        throw std::invalid_argument(who + ": vertex or point " + std::to_string(i) + " is " + std::to_string(off) +
                                    " m off the plane of the others; expected a planar figure");
    }
  }

  // 1/Z = A x + B y + C of the target plane seen from cMo, true coordinates.
  InverseDepthPlane true_plane(const Pose& cMo) const {
    const Vector3 n = cMo.linear() * normal_;
    const double d = n.dot(cMo * centre_);
    if (!(std::abs(d) > 1e-12))
      throw std::invalid_argument("the camera is in the target's plane (seen edge-on)");
    return InverseDepthPlane::from_plane(n, d);
  }

  Moments moments_of(const std::vector<Eigen::Vector2d>& image) const {
    return region_ ? Moments::of_polygon(image, order_) : Moments::of_points(image, order_);
  }

  // alpha of the desired image (measured coordinates), when it is defined.
  std::optional<double> desired_orientation() const {
    const Pose cdMo = camera_.cMf(geometry_.body, sdk::At::Desired);
    std::vector<Eigen::Vector2d> image;
    for (const Vector3& p : geometry_.points) {
      Eigen::Vector2d x_true, x;
      const Vector3 cX = cdMo * p;
      if (!(cX.z() > 0.0)) return std::nullopt;
      camera_.project(cX, x_true, x);
      image.push_back(x);
    }
    try {
      return moments_of(image).orientation();
    } catch (const std::invalid_argument&) {
      return std::nullopt;
    }
  }

  void measure_rows(sdk::At at, sdk::SensorOutput& out) const {
    const Pose cMo = camera_.cMf(geometry_.body, at);
    std::vector<Eigen::Vector2d> image, image_true;
    for (std::size_t k = 0; k < geometry_.points.size(); ++k) {
      Eigen::Vector2d x_true, x;
      if (!camera_.project(cMo * geometry_.points[k], x_true, x))
        throw sdk::Error(SERVOSIM_FEATURE_LOST, "camera_moments: target '" + target_ + "': " +
                                                    (region_ ? "vertex " : "point ") + std::to_string(k) +
                                                    " is behind the camera or outside the image");
      image.push_back(x);
      image_true.push_back(x_true);
    }
    const Moments M = moments_of(image);
    const InverseDepthPlane plane_true = true_plane(cMo);
    InverseDepthPlane plane = InverseDepthPlane::fronto_parallel(depth_value_);  // constant
    if (depth_ == DepthChoice::Current) plane = map_.plane(plane_true);
    if (depth_ == DepthChoice::Desired) plane = map_.plane(true_plane(camera_.cMf(geometry_.body, sdk::At::Desired)));
    const bool want_true = out.wants_L_true();
    const std::optional<Moments> Mt = want_true ? std::optional<Moments>(moments_of(image_true)) : std::nullopt;

    for (std::size_t r = 0; r < rows_.size(); ++r) {
      const Row& row = rows_[r];
      const int ri = static_cast<int>(r);
      switch (row.kind) {
        case RowKind::Area:
        case RowKind::Xg:
        case RowKind::Yg: {
          const int k = row.kind == RowKind::Area ? 0 : row.kind == RowKind::Xg ? 1 : 2;
          const Feature<3> f = M.area_centroid_feature(plane);  // [6.34]
          out.s(ri) = f.s(k);
          out.L_hat.row(ri) = f.L.row(k);
          if (want_true) {
            const double scale = k == 0 ? map_.kx * map_.ky : k == 1 ? map_.kx : map_.ky;
            out.L_true().row(ri) = scale * Mt->interaction_area_centroid(plane_true).row(k);
          }
          break;
        }
        case RowKind::Alpha: {
          double alpha = M.orientation();  // [6.39]
          if (at == sdk::At::Current)
            if (const std::optional<double> ref = desired_orientation()) alpha = near_angle(alpha, *ref, kPi);
          out.s(ri) = alpha;
          out.L_hat.row(ri) = M.interaction_orientation(plane);  // [6.40]
          if (want_true) out.L_true().row(ri) = orientation_true(*Mt, plane_true);
          break;
        }
        case RowKind::Raw: {
          out.s(ri) = M.m(row.i, row.j);
          out.L_hat.row(ri) = M.interaction_m(row.i, row.j, plane);  // [6.36]
          if (want_true) out.L_true().row(ri) = raw_true(*Mt, row.i, row.j, plane_true);
          break;
        }
        case RowKind::Centred: {
          out.s(ri) = M.mu(row.i, row.j);
          out.L_hat.row(ri) = M.interaction_mu(row.i, row.j, plane);  // [6.38]
          if (want_true) {
            const int w = region_ ? 1 : 0;
            out.L_true().row(ri) = std::pow(map_.kx, row.i + w) * std::pow(map_.ky, row.j + w) *
                                 Mt->interaction_mu(row.i, row.j, plane_true);
          }
          break;
        }
      }
    }
  }

  // d alpha_m, alpha_m = 1/2 atan2(Q, P), P = kx^2 mu20 - ky^2 mu02, Q = 2 kx ky mu11 (true mu_ij).
  RowVector6 orientation_true(const Moments& Mt, const InverseDepthPlane& plane) const {
    const double kx = map_.kx, ky = map_.ky;
    const double P = kx * kx * Mt.mu(2, 0) - ky * ky * Mt.mu(0, 2), Q = 2.0 * kx * ky * Mt.mu(1, 1);
    const RowVector6 dP = kx * kx * Mt.interaction_mu(2, 0, plane) - ky * ky * Mt.interaction_mu(0, 2, plane);
    const RowVector6 dQ = 2.0 * kx * ky * Mt.interaction_mu(1, 1, plane);
    return 0.5 * (P * dQ - Q * dP) / (P * P + Q * Q);
  }

  // m_ij,m = w sum_{k<=i, l<=j} C(i,k) C(j,l) kx^k bx^(i-k) ky^l by^(j-l) m_kl, w = kx ky (region) or 1.
  RowVector6 raw_true(const Moments& Mt, int i, int j, const InverseDepthPlane& plane) const {
    const double w = region_ ? map_.kx * map_.ky : 1.0;
    RowVector6 L = RowVector6::Zero();
    for (int k = 0; k <= i; ++k)
      for (int l = 0; l <= j; ++l) {
        const double c = binomial(i, k) * binomial(j, l) * std::pow(map_.kx, k) * std::pow(map_.bx, i - k) *
                         std::pow(map_.ky, l) * std::pow(map_.by, j - l);
        if (c != 0.0) L += c * Mt.interaction_m(k, l, plane);
      }
    return w * L;
  }

  IdealCamera camera_;
  ModelMap map_;
  std::string target_;
  sdk::TargetGeometry geometry_;
  DepthChoice depth_;
  double depth_value_;
  bool region_ = true;
  Vector3 centre_ = Vector3::Zero();  // the target plane, body frame: normal_ . (X - centre_) = 0
  Vector3 normal_ = Vector3::UnitZ();
  std::vector<Row> rows_;
  int order_ = 1;
};

}  // namespace
}  // namespace servosim::sensors

SERVOSIM_SENSOR_PLUGIN(servosim::sensors::CameraMoments, "camera_moments", "1.0",
                       "Image moments of a planar polygon (or discrete moments of points) with L [6.34]-[6.40]",
                       SERVOSIM_PARAM_STRING("target", SERVOSIM_REQUIRED, "polygon or points target"),
                       SERVOSIM_PARAM_CHOICE("depth", "current", "current|desired|constant",
                                             "target plane in L-hat: current (true), desired (at the desired pose), "
                                             "constant (fronto-parallel at depth_value)"),
                       SERVOSIM_PARAM_NUMBER("depth_value", "1.0", "depth used when depth = constant, m").above(0.0),
                       SERVOSIM_PARAM_STRING_LIST("features", "[a, xg, yg, alpha]",
                                                  "which of a, xg, yg, alpha (s keeps the order given)"),
                       SERVOSIM_PARAM_STRING_LIST("moments", "[]",
                                                  "more moments after the features: m_ij as m20, mu_ij as mu11"));
