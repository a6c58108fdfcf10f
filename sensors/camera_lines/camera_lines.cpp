// camera_lines: the image lines of a target's 3-D segments (each the two end
// points of a 3-D line, in the target's body frame),
// s = (rho_1, theta_1, ..., rho_n, theta_n), x cos(theta) + y sin(theta) = rho
// [6.27] in normalized coordinates, with L-hat [6.31] (line_feature.hpp).
//
// Orientation. The image line is directed by its segment (first end point to
// second): theta is that of the normal n = P x u of the interpretation plane
// [6.24], [6.26] (project_line). This sign is continuous under any motion that
// does not make the line pass through the optical centre, and it is the same
// at the desired pose, so rho never changes sign between s and s*. Of the
// representatives theta + 2 pi k, s reports the one in (theta* - pi, theta* + pi]
// (theta* of the same line at the desired pose): s - s* has no 2 pi jump, and
// theta rows have period 2 pi. line_align (the +-rho, theta + k pi choice
// within pi/2) is not used: it treats lines as undirected and would flip rho
// against s* for a line turned by more than pi/2 from its desired image, which
// pairs the edges of a square with the wrong sides.
//
// Depth. [6.31] needs the depth of the points of the 3-D line, as the inverse
// depth 1/Z = A x + B y + C [6.25] of a plane through it (h1 of [6.24]; any
// such plane other than the interpretation plane gives the same L). `depth`:
//   current:  the true line at the measured configuration (project_line's plane);
//   desired:  the same line at the desired pose, with the current (rho, theta);
//   constant: the fronto-parallel plane Z = depth_value, as if every line lay
//             at that depth parallel to the image plane.
//
// Model errors. The image is that of the world's true camera, read back
// through the controller's intrinsics: x_m = kx x + bx, y_m = ky y + by
// (IdealCamera::project). The line and the plane are mapped the same way
// (homogeneous line l_m = K^-T l, plane (A, B, C)_m = (A, B, C) K^-1), so the
// depth of each image point is its true depth. L_true is the exact
// derivative of the measured s: J [6.31] at the true line, J = d(rho_m,
// theta_m) / d(rho, theta).
//
// Validity, per line: both end points in front of the camera and inside the
// image; the line not through the optical centre. Otherwise its two rows are
// invalid.
//
// mode: rendered (rendered_points.hpp). Each segment is painted as a strip
// (engine/host's scene view); its line is the centre line of the strip in the
// camera's rendered colour image, vision::fit_line in a band of `gate` pixels
// either side of a predicted line:
//  - the predicted LINE: the exact projection of the segment the first time
//    and for s* (the operator's click), then the line last measured in s;
//  - the band's EXTENT [a, b] along it: the exact projection of the segment's
//    end points at every measurement (the simplest choice: a tracker would
//    carry the end points along; here only the line itself is measured). A
//    segment whose projected end points are not both inside the image gives
//    invalid rows, as in ideal mode (a strip cut by the border is not fitted).
// The pixel line is read through the model: its two points nearest the
// projected end points go through pixel_to_model, and (rho, theta) is the
// line through them, directed from the first end point's to the second's as
// in ideal mode (n = (x1, 1) x (x2, 1), of the sign of cP1 x cU); of the
// representatives theta + 2 pi k, s* takes the one nearest the exact desired
// line's, s the one nearest the measured s*'s. With a distorted model the
// line through two undistorted points is an approximation (the image of a
// straight line is then a curve, and fit_line fits a straight one).
// Depth `current`: the plane 1/Z = A x + B y + C [6.25] fitted (least
// squares, in the model's normalized coordinates) to the depth image over the
// fitted band's pixels that carry the strip's segmentation id (those of the
// painted strip, on the body's face, as an RGB-D camera measures it; any
// plane through the 3-D line gives the same L [6.31]); `desired`: the plane
// fitted so in the image of s*; `constant` as in ideal mode. A fit that fails
// (too few strip pixels, a degenerate spread) gives invalid rows. No L_true:
// the exact derivative of a fitted line is not known.
//
// The strip lies on the body's face, not on the segment itself when the
// segment is inside a plate (both faces painted): the measured line is the
// image of the segment moved to the face (0.5 mm for the 1 mm plate of the
// square scenes: rho differs from the ideal one by about rho * 0.5e-3 / Z).
#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "angles.hpp"
#include "ideal_camera.hpp"
#include "rendered_points.hpp"
#include "sensor_params.hpp"
#include "servosim/vs/line_feature.hpp"

namespace servosim::sensors {
namespace {

// A line in measured coordinates and the Jacobian of (rho, theta) -> (rho_m, theta_m).
struct MappedLine {
  double rho = 0.0, theta = 0.0;
  Eigen::Matrix2d J = Eigen::Matrix2d::Identity();
};

// l = (cos t, sin t, -rho) maps to K^-T l = (p, q, -r); rho_m = r / |(p, q)|, theta_m = atan2(q, p).
MappedLine map_line(const ModelMap& m, double rho, double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  const double p = c / m.kx, q = s / m.ky;
  const double r = rho + m.bx * c / m.kx + m.by * s / m.ky;
  const double n2 = p * p + q * q, n = std::sqrt(n2);
  const double dp = -s / m.kx, dq = c / m.ky, dr = -m.bx * s / m.kx + m.by * c / m.ky;  // d/dtheta
  MappedLine out;
  out.rho = r / n;
  out.theta = std::atan2(q, p);
  out.J << 1.0 / n, dr / n - r * (p * dp + q * dq) / (n2 * n),
           0.0, (p * dq - q * dp) / n2;
  return out;
}

// The pixel line through two points, directed from a to b: u cos(t) + v sin(t) = rho.
vision::ImageLine pixel_line(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double theta = std::atan2(d.x(), -d.y());  // the normal (cos t, sin t) = (-d_v, d_u) / |d|, turned from d
  return {a.x() * std::cos(theta) + a.y() * std::sin(theta), theta};
}

class CameraLines : public sdk::Sensor {
 public:
  explicit CameraLines(const sdk::Context& ctx)
      : ctx_(ctx),
        camera_(ctx),
        map_(camera_.model_map()),
        target_(ctx.string("target")),
        geometry_(read_target_geometry(ctx, "camera_lines", target_)),
        depth_(depth_choice(ctx)),
        depth_value_(ctx.number("depth_value")),
        options_(ctx),
        rng_(ctx.seed() ^ 0x9e3779b97f4a7c15ull) {
    if (geometry_.kind != sdk::GeometryKind::Segments)
      throw std::invalid_argument("camera_lines: target '" + target_ + "' is a " + geometry_kind_name(geometry_.kind) +
                                  " target; expected segments (3-D lines, 2 end points each)");
    if (geometry_.points.empty() || geometry_.points.size() % 2 != 0)
      throw std::invalid_argument("camera_lines: target '" + target_ + "' has no segment");
    for (std::size_t i = 0; i < lines(); ++i)
      if (!((geometry_.points[2 * i + 1] - geometry_.points[2 * i]).norm() > 0.0))
        throw std::invalid_argument("camera_lines: target '" + target_ + "': segment " + std::to_string(i) +
                                    " has two equal end points (no line)");
  }

  int dimension() const override { return 2 * static_cast<int>(lines()); }

  std::string feature_name(int row) const override {
    return std::string(row % 2 ? "theta" : "rho") + std::to_string(row / 2);
  }

  double feature_period(int row) const override { return row % 2 ? 2.0 * kPi : 0.0; }

  // Each line's rows declared as one image line (ABI 2.4), in the model's
  // normalized coordinates, so that frames and plots draw it.
  sdk::FeatureInfo feature_info(int row) const override {
    return row % 2 ? sdk::line_theta(feature_name(row), row / 2, feature_period(row))
                   : sdk::line_rho(feature_name(row), row / 2);
  }

  void measure(const sdk::Request& request, sdk::SensorOutput& out) override {
    if (options_.rendered) return measure_rendered(request, out);
    const sdk::At at = request.at;
    const Pose cMo = camera_.cMf(geometry_.body, at);
    const Pose cdMo = at == sdk::At::Desired ? cMo : camera_.cMf(geometry_.body, sdk::At::Desired);
    for (std::size_t i = 0; i < lines(); ++i) {
      const int r = 2 * static_cast<int>(i);
      const std::optional<ProjectedLine> line = visible_line(cMo, i);
      if (!line) {
        out.set_valid(r, false);
        out.set_valid(r + 1, false);
        continue;
      }
      const MappedLine measured = map_line(map_, line->rho, line->theta);
      double theta = measured.theta;
      const std::optional<ProjectedLine> desired = at == sdk::At::Desired ? line : true_line(cdMo, i);
      if (desired) theta = near_angle(theta, map_line(map_, desired->rho, desired->theta).theta, 2.0 * kPi);

      InverseDepthPlane plane;
      if (depth_ == DepthChoice::Current) {
        plane = map_.plane(line->plane);
      } else if (depth_ == DepthChoice::Desired) {
        if (!desired) {  // the line passes through the desired optical centre: no depth there
          out.set_valid(r, false);
          out.set_valid(r + 1, false);
          continue;
        }
        plane = map_.plane(desired->plane);
      } else {
        plane = InverseDepthPlane::fronto_parallel(depth_value_);
      }
      const Feature<2> f = line_feature(measured.rho, theta, plane);  // [6.31]
      out.s.segment<2>(r) = f.s;
      out.L_hat.middleRows<2>(r) = f.L;
      if (out.wants_L_true())
        out.L_true().middleRows<2>(r) = measured.J * line_feature(line->rho, line->theta, line->plane).L;
    }
  }

 private:
  std::size_t lines() const { return geometry_.points.size() / 2; }

  // What the image of s* gave each line: its theta (the reference of s's)
  // and the plane fitted to its strip's depth.
  struct DesiredLine {
    std::optional<double> theta;
    std::optional<InverseDepthPlane> plane;
  };

  void measure_rendered(const sdk::Request& request, sdk::SensorOutput& out) {
    const bool star = request.for_s_star;
    const sdk::CameraImage image = ctx_.camera_image({}, request.at);
    std::vector<std::uint8_t> noisy;
    const vision::ColourView view = colour_view(image, options_, rng_(), noisy);
    const sdk::CameraModel& truth = camera_.true_model();
    const sdk::CameraModel& model = camera_.model_camera();
    const Pose cMo = camera_.cMf(geometry_.body, request.at);
    const Pose cdMo = camera_.cMf(geometry_.body, sdk::At::Desired);
    const auto inside = [&](const Eigen::Vector2d& px) {
      return px.x() >= 0.0 && px.y() >= 0.0 && px.x() < truth.width && px.y() < truth.height;
    };
    if (last_.size() != lines()) last_.assign(lines(), std::nullopt);
    if (desired_.size() != lines()) desired_.assign(lines(), DesiredLine{});
    const double band = options_.gate_px;
    for (std::size_t i = 0; i < lines(); ++i) {
      const int r = 2 * static_cast<int>(i);
      const auto invalid = [&] {
        out.set_valid(r, false);
        out.set_valid(r + 1, false);
      };
      if (star) desired_[i] = DesiredLine{};
      // The band's extent: the exact projection of the end points.
      const std::optional<Eigen::Vector2d> a = true_pixel(cMo * geometry_.points[2 * i], truth);
      const std::optional<Eigen::Vector2d> b = true_pixel(cMo * geometry_.points[2 * i + 1], truth);
      if (!a || !b || !inside(*a) || !inside(*b) || !((*b - *a).norm() > 2.0 * band)) {
        invalid();
        continue;
      }
      const vision::ImageLine predicted = star || !last_[i] ? pixel_line(*a, *b) : *last_[i];
      const std::optional<vision::ImageLine> fitted =
          vision::fit_line(view, predicted, *a, *b, band, options_.threshold);
      if (!fitted) {  // the strip is hidden or too short: invalid, its last line stays the prediction
        invalid();
        continue;
      }
      if (!star) last_[i] = *fitted;
      // Two points of the pixel line (the feet of a and b on it), read through the model.
      const Eigen::Vector2d n(std::cos(fitted->theta), std::sin(fitted->theta));
      const Eigen::Vector2d pa = *a - (n.dot(*a) - fitted->rho) * n, pb = *b - (n.dot(*b) - fitted->rho) * n;
      const Eigen::Vector2d xa = pixel_to_model(pa, model), xb = pixel_to_model(pb, model);
      const Vector3 h = Vector3(xa.x(), xa.y(), 1.0).cross(Vector3(xb.x(), xb.y(), 1.0));  // [6.26]
      const double hn = h.head<2>().norm();
      if (!(hn > 0.0) || !h.allFinite()) {
        invalid();
        continue;
      }
      const double rho = -h.z() / hn;  // [6.27]
      double theta = std::atan2(h.y(), h.x());
      // The 2 pi representative: s* near the exact desired line, s near the measured s*.
      if (!star && desired_[i].theta) {
        theta = near_angle(theta, *desired_[i].theta, 2.0 * kPi);
      } else if (const std::optional<ProjectedLine> d = true_line(cdMo, i)) {
        theta = near_angle(theta, map_line(map_, d->rho, d->theta).theta, 2.0 * kPi);
      }

      const std::optional<InverseDepthPlane> fitted_plane =
          depth_ == DepthChoice::Constant ? std::nullopt : strip_plane(image, *fitted, pa, pb, band, i);
      if (star) desired_[i] = DesiredLine{theta, fitted_plane};
      std::optional<InverseDepthPlane> plane = InverseDepthPlane::fronto_parallel(depth_value_);
      if (depth_ == DepthChoice::Current) plane = fitted_plane;
      if (depth_ == DepthChoice::Desired) plane = desired_[i].plane;
      if (!plane) {
        invalid();
        continue;
      }
      const Feature<2> f = line_feature(rho, theta, *plane);  // [6.31]
      out.s.segment<2>(r) = f.s;
      out.L_hat.middleRows<2>(r) = f.L;
    }
  }

  // The plane 1/Z = A x + B y + C [6.25] (model coordinates) of the depth
  // image over the band of the fitted line between the feet pa, pb (shrunk by
  // the band at each end, as fit_line's), on the pixels of strip i's mark.
  std::optional<InverseDepthPlane> strip_plane(const sdk::CameraImage& image, const vision::ImageLine& line,
                                               const Eigen::Vector2d& pa, const Eigen::Vector2d& pb, double band,
                                               std::size_t i) const {
    const sdk::CameraModel& model = camera_.model_camera();
    const Eigen::Vector2d n(std::cos(line.theta), std::sin(line.theta));
    const double length = (pb - pa).norm();
    const Eigen::Vector2d along = (pb - pa) / length;
    const std::uint32_t id = geometry_.segmentation_id == 0 ? 0 : geometry_.segmentation_id + static_cast<std::uint32_t>(i);
    const Eigen::Vector2d lo = pa.cwiseMin(pb) - Eigen::Vector2d::Constant(band),
                          hi = pa.cwiseMax(pb) + Eigen::Vector2d::Constant(band);
    const int u0 = std::max(0, static_cast<int>(std::floor(lo.x()))), v0 = std::max(0, static_cast<int>(std::floor(lo.y())));
    const int u1 = std::min(image.width - 1, static_cast<int>(std::ceil(hi.x())));
    const int v1 = std::min(image.height - 1, static_cast<int>(std::ceil(hi.y())));
    PlaneFit fit;
    for (int v = v0; v <= v1; ++v)
      for (int u = u0; u <= u1; ++u) {
        const Eigen::Vector2d p(u, v);
        const double t = (p - pa).dot(along);
        if (std::abs(n.dot(p) - line.rho) > band || t < band || t > length - band) continue;
        if (image.segmentation != nullptr && id != 0 && image.id_at(u, v) != id) continue;
        const float Z = image.depth_at(u, v);
        if (!(std::isfinite(Z) && Z > 0.0f)) continue;
        fit.add(pixel_to_model(p, model), 1.0 / Z);
      }
    return fit.solve();
  }

  // The true image of line i seen from cMo, or nothing when it passes through
  // the optical centre (or has no image).
  std::optional<ProjectedLine> true_line(const Pose& cMo, std::size_t i) const {
    const Vector3 cP1 = cMo * geometry_.points[2 * i], cP2 = cMo * geometry_.points[2 * i + 1];
    try {
      return project_line(cP1, cP2 - cP1);
    } catch (const std::invalid_argument&) {
      return std::nullopt;
    }
  }

  // As true_line, and nothing when an end point is behind the camera or outside the image.
  std::optional<ProjectedLine> visible_line(const Pose& cMo, std::size_t i) const {
    Eigen::Vector2d x_true, x;
    if (!camera_.project(cMo * geometry_.points[2 * i], x_true, x) ||
        !camera_.project(cMo * geometry_.points[2 * i + 1], x_true, x))
      return std::nullopt;
    return true_line(cMo, i);
  }

  const sdk::Context& ctx_;
  IdealCamera camera_;
  ModelMap map_;
  std::string target_;
  sdk::TargetGeometry geometry_;
  DepthChoice depth_;
  double depth_value_;
  RenderedOptions options_;
  std::mt19937_64 rng_;                              // rendered: the image noise's seeds
  std::vector<std::optional<vision::ImageLine>> last_;  // rendered: each line last measured in s, pixels
  std::vector<DesiredLine> desired_;                 // rendered: what s* measured
};

}  // namespace
}  // namespace servosim::sensors

SERVOSIM_SENSOR_PLUGIN(servosim::sensors::CameraLines, "camera_lines", "1.0",
                       "Image lines (rho, theta) of a target's 3-D segments with L [6.31]",
                       SERVOSIM_PARAM_STRING("target", SERVOSIM_REQUIRED, "target whose segments are observed"),
                       SERVOSIM_PARAM_CHOICE("depth", "current", "current|desired|constant",
                                             "depth of the lines in L-hat: current (true), desired (at the desired "
                                             "pose), constant"),
                       SERVOSIM_PARAM_NUMBER("depth_value", "1.0", "depth used when depth = constant, m").above(0.0),
                       SERVOSIM_RENDERED_MODE_PARAMS);
