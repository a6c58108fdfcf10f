#include "servosim/vs/line_feature.hpp"

#include <algorithm>
#include <cmath>

#include "servosim/math/check.hpp"

namespace servosim {

namespace {
constexpr double kPi = 3.14159265358979323846;
// Relative threshold below which a line is taken to pass through the optical
// centre, to lie in the focal plane, or to be parallel to it.
constexpr double kDegenerate = 1e-12;
}  // namespace

Feature<2> line_feature(double rho, double theta, const InverseDepthPlane& plane) {
  require_finite(rho, "line_feature", "rho");
  require_finite(theta, "line_feature", "theta");
  require_finite(plane.A, "line_feature", "plane A");
  require_finite(plane.B, "line_feature", "plane B");
  require_finite(plane.C, "line_feature", "plane C");
  const double c = std::cos(theta);
  const double s = std::sin(theta);
  const double l_rho = -plane.A * rho * c - plane.B * rho * s - plane.C;
  const double l_theta = -plane.A * s + plane.B * c;
  const double k = 1.0 + rho * rho;
  Feature<2> f;
  f.s << rho, theta;
  // [6.31]
  f.L << l_rho * c, l_rho * s, -l_rho * rho, k * s, -k * c, 0.0,
         l_theta * c, l_theta * s, -l_theta * rho, -rho * c, -rho * s, -1.0;
  return f;
}

ProjectedLine project_line(const Vector3& cP, const Vector3& cU) {
  require_finite(cP, "project_line", "line point cP");
  require_finite(cU, "project_line", "line direction cU");
  const double u_norm = cU.norm();
  require(u_norm > 0.0, "project_line", "line direction cU must be non-zero, its norm", u_norm);
  const Vector3 u = cU / u_norm;
  // Interpretation plane h2 [6.24]: through the optical centre and the line,
  // normal n = P x u, |n| = distance from the optical centre to the line.
  const Vector3 n = cP.cross(u);
  const double distance = n.norm();
  require(distance > kDegenerate * std::max(1.0, cP.norm()), "project_line",
          "line must not pass through the optical centre: its distance to it", distance);
  const double r = std::hypot(n.x(), n.y());
  require(r > kDegenerate * distance, "project_line",
          "line must not lie in the focal plane Z = 0: in-image norm of the interpretation normal", r);
  require(std::abs(u.z()) > kDegenerate || cP.z() > 0.0, "project_line",
          "line parallel to the image plane must be in front of the camera: depth Z", cP.z());

  ProjectedLine out;
  // [6.26]-[6.27]: a x + b y + c = 0 with (a, b, c) = n; theta = atan2(b, a),
  // rho = -c / sqrt(a^2 + b^2).
  out.theta = std::atan2(n.y(), n.x());
  out.rho = -n.z() / r;
  // h1 [6.24]: the plane D . X = |D|^2 through the line, D its point nearest
  // to the optical centre; (A, B, C) = D / |D|^2 [6.25].
  const Vector3 D = cP - cP.dot(u) * u;
  const double d2 = D.squaredNorm();
  out.plane = InverseDepthPlane{D.x() / d2, D.y() / d2, D.z() / d2};
  return out;
}

Feature<2> line_feature(const Vector3& cP, const Vector3& cU) {
  const ProjectedLine p = project_line(cP, cU);
  return line_feature(p.rho, p.theta, p.plane);
}

Eigen::Vector2d line_align(double rho, double theta, double theta_ref) {
  require_finite(rho, "line_align", "rho");
  require_finite(theta, "line_align", "theta");
  require_finite(theta_ref, "line_align", "theta_ref");
  // theta - theta_ref - k pi in (-pi/2, pi/2]; each pi flips the normal.
  const double k = std::ceil((theta - theta_ref - 0.5 * kPi) / kPi);
  const bool flip = std::fmod(std::abs(k), 2.0) == 1.0;
  return {flip ? -rho : rho, theta - k * kPi};
}

}  // namespace servosim
