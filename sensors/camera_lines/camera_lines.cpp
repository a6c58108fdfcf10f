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
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "angles.hpp"
#include "ideal_camera.hpp"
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

class CameraLines : public sdk::Sensor {
 public:
  explicit CameraLines(const sdk::Context& ctx)
      : camera_(ctx),
        map_(camera_.model_map()),
        target_(ctx.string("target")),
        geometry_(read_target_geometry(ctx, "camera_lines", target_)),
        depth_(depth_choice(ctx)),
        depth_value_(ctx.number("depth_value")) {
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

  void measure(const sdk::Request& request, sdk::SensorOutput& out) override {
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

  IdealCamera camera_;
  ModelMap map_;
  std::string target_;
  sdk::TargetGeometry geometry_;
  DepthChoice depth_;
  double depth_value_;
};

}  // namespace
}  // namespace servosim::sensors

SERVOSIM_SENSOR_PLUGIN(servosim::sensors::CameraLines, "camera_lines", "1.0",
                       "Image lines (rho, theta) of a target's 3-D segments with L [6.31]",
                       SERVOSIM_PARAM_STRING("target", SERVOSIM_REQUIRED, "target whose segments are observed"),
                       SERVOSIM_PARAM_CHOICE("depth", "current", "current|desired|constant",
                                             "depth of the lines in L-hat: current (true), desired (at the desired "
                                             "pose), constant"),
                       SERVOSIM_PARAM_NUMBER("depth_value", "1.0", "depth used when depth = constant, m").above(0.0));
