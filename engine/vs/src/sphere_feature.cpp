#include "servosim/vs/sphere_feature.hpp"

#include <cmath>

#include "servosim/math/check.hpp"
#include "servosim/vs/image_moments.hpp"

namespace servosim {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

SphereImage sphere_image(const Vector3& cX0, double R) {
  constexpr const char* who = "sphere_feature";
  require_finite(cX0, who, "sphere centre cX0");
  require(R > 0.0 && std::isfinite(R), who, "sphere radius R must be finite and > 0", R);
  const double K = cX0.squaredNorm() - R * R;
  require(K > 0.0, who, "camera must be outside the sphere: |X0|^2 - R^2 must be > 0", K);
  const double Z0 = cX0.z();
  require(Z0 > R, who, "sphere must be entirely in front of the camera: Z0 - R must be > 0", Z0 - R);
  const double s2 = Z0 * Z0 - R * R;  // > 0 since Z0 > R > 0
  const double X0 = cX0.x(), Y0 = cX0.y();
  const double c = R * R / (4.0 * s2 * s2);
  SphereImage im;
  im.a = kPi * R * R * std::sqrt(K) / (s2 * std::sqrt(s2));
  im.xg = X0 * Z0 / s2;
  im.yg = Y0 * Z0 / s2;
  im.n20 = c * (s2 + X0 * X0);
  im.n11 = c * X0 * Y0;
  im.n02 = c * (s2 + Y0 * Y0);
  im.limb = {X0 / K, Y0 / K, Z0 / K};  // the contact circle's plane X0 . X = K
  return im;
}

InteractionMatrix<3> sphere_interaction(const SphereImage& image) {
  // [6.34] on the limb plane; the limb slides on the sphere as the camera
  // moves, yet [6.34] stays exact for it (checked by finite differences).
  return area_centroid_interaction(image.a, image.xg, image.yg, image.n20, image.n11, image.n02, image.limb);
}

Feature<3> sphere_feature(const Vector3& cX0, double R) {
  const SphereImage im = sphere_image(cX0, R);
  Feature<3> f;
  f.s << im.a, im.xg, im.yg;
  f.L = sphere_interaction(im);
  return f;
}

}  // namespace servosim
