#include "servosim/vs/point_feature.hpp"

namespace servosim {

namespace {

void require_intrinsics(const Intrinsics& K, const char* who) {
  require(K.fx > 0.0 && std::isfinite(K.fx), who, "intrinsic fx must be finite and > 0", K.fx);
  require(K.fy > 0.0 && std::isfinite(K.fy), who, "intrinsic fy must be finite and > 0", K.fy);
  require_finite(K.cx, who, "intrinsic cx");
  require_finite(K.cy, who, "intrinsic cy");
}

}  // namespace

Feature<2> point_feature(const Vector3& cX) {
  require_finite(cX, "point_feature", "camera-frame point cX");
  require(cX.z() > 0.0, "point_feature", "point must be in front of the camera: depth Z must be > 0", cX.z());
  const double x = cX.x() / cX.z();  // [6.12]
  const double y = cX.y() / cX.z();
  return {Eigen::Vector2d(x, y), point_interaction(x, y, cX.z())};
}

Eigen::Vector2d pixel_to_normalized(double xp, double yp, const Intrinsics& K) {
  require_intrinsics(K, "pixel_to_normalized");
  require_finite(xp, "pixel_to_normalized", "xp");
  require_finite(yp, "pixel_to_normalized", "yp");
  return {(xp - K.cx) / K.fx, (yp - K.cy) / K.fy};  // [6.17]
}

Eigen::Vector2d normalized_to_pixel(double x, double y, const Intrinsics& K) {
  require_intrinsics(K, "normalized_to_pixel");
  require_finite(x, "normalized_to_pixel", "x");
  require_finite(y, "normalized_to_pixel", "y");
  return {K.cx + K.fx * x, K.cy + K.fy * y};  // [6.18]
}

InteractionMatrix<2> point_interaction_px(double xp, double yp, double Z, const Intrinsics& K) {
  require_intrinsics(K, "point_interaction_px");
  require(Z > 0.0 && std::isfinite(Z), "point_interaction_px", "depth Z must be finite and > 0", Z);
  require_finite(xp, "point_interaction_px", "xp");
  require_finite(yp, "point_interaction_px", "yp");
  InteractionMatrix<2> L = point_interaction((xp - K.cx) / K.fx, (yp - K.cy) / K.fy, Z);
  L.row(0) *= K.fx;  // [6.19]
  L.row(1) *= K.fy;
  return L;
}

Feature<2> point_feature_px(const Vector3& cX, const Intrinsics& K) {
  require_intrinsics(K, "point_feature_px");
  require_finite(cX, "point_feature_px", "camera-frame point cX");
  require(cX.z() > 0.0, "point_feature_px", "point must be in front of the camera: depth Z must be > 0", cX.z());
  const double x = cX.x() / cX.z();  // [6.12]
  const double y = cX.y() / cX.z();
  const Eigen::Vector2d p(K.cx + K.fx * x, K.cy + K.fy * y);  // [6.18]
  return {p, point_interaction_px(p.x(), p.y(), cX.z(), K)};
}

Eigen::Vector2d point_zoom_column_px(double xp, double yp, double f, const Intrinsics& K) {
  require(f > 0.0 && std::isfinite(f), "point_zoom_column_px", "focal length f must be finite and > 0", f);
  require_finite(xp, "point_zoom_column_px", "xp");
  require_finite(yp, "point_zoom_column_px", "yp");
  require_finite(K.cx, "point_zoom_column_px", "intrinsic cx");
  require_finite(K.cy, "point_zoom_column_px", "intrinsic cy");
  return {(xp - K.cx) / f, (yp - K.cy) / f};  // [6.20]
}

}  // namespace servosim
