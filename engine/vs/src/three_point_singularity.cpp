#include "servosim/vs/three_point_singularity.hpp"

#include <algorithm>
#include <cmath>

namespace servosim {

ThreePointSingularity three_point_singularity(const Vector3& cX1, const Vector3& cX2, const Vector3& cX3) {
  ThreePointSingularity out;
  const Vector3 a = cX2 - cX1, b = cX3 - cX1;
  const Vector3 axb = a.cross(b);
  const double longest = std::max({a.squaredNorm(), b.squaredNorm(), (b - a).squaredNorm()});
  out.defined = longest > 0.0 && axb.norm() > kImageAlignmentTolerance * longest;
  if (out.defined) {
    // The circumcentre: X1 + (|a|^2 b x (a x b) + |b|^2 (a x b) x a) / (2 |a x b|^2).
    const Vector3 offset = (a.squaredNorm() * b.cross(axb) + b.squaredNorm() * axb.cross(a)) / (2.0 * axb.squaredNorm());
    out.centre = cX1 + offset;
    out.radius = offset.norm();
    out.normal = axb.normalized();
    const Vector3 d = -out.centre;  // C - centre
    out.plane_distance = std::abs(d.dot(out.normal));
    out.axis_distance = (d - d.dot(out.normal) * out.normal).norm();
    out.distance = std::abs(out.axis_distance - out.radius);
  }
  out.in_front = cX1.z() > 0.0 && cX2.z() > 0.0 && cX3.z() > 0.0;
  if (out.in_front) {
    const Eigen::Vector2d x1 = cX1.head<2>() / cX1.z(), x2 = cX2.head<2>() / cX2.z(), x3 = cX3.head<2>() / cX3.z();
    const Eigen::Vector2d u = x2 - x1, v = x3 - x1;
    const double side = std::max({u.squaredNorm(), v.squaredNorm(), (v - u).squaredNorm()});
    const double area2 = std::abs(u.x() * v.y() - u.y() * v.x());
    out.image_alignment = side > 0.0 ? area2 / side : 0.0;
    out.aligned_in_image = out.image_alignment <= kImageAlignmentTolerance;
  }
  return out;
}

}  // namespace servosim
