// The plane convention n . X = d (plane.hpp): moving a plane between frames
// agrees with moving its points, and the checks name the caller.
#include "servosim/math/plane.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <string>

#include "finite_difference.hpp"
#include "servosim/math/se3.hpp"

namespace servosim {
namespace {

// Two points on the plane n . X = d and one off it, in the plane's own frame.
TEST(Plane, SignedDistanceFollowsTheNormal) {
  const Plane p{Vector3(0.0, 0.6, 0.8), 2.0};
  EXPECT_DOUBLE_EQ(signed_distance(p, 2.0 * p.n), 0.0);                // the foot of the origin
  EXPECT_DOUBLE_EQ(signed_distance(p, Vector3::Zero()), -2.0);         // d > 0: origin on the side -n
  EXPECT_DOUBLE_EQ(signed_distance(p, 3.0 * p.n), 1.0);                // one unit along +n
  EXPECT_DOUBLE_EQ(signed_distance(Plane{-p.n, -p.d}, 3.0 * p.n), -1.0);  // (-n, -d): same plane
}

// Points of the plane in frame b, moved to frame a by aMb, lie on
// transform_plane(aMb, plane_b); the normal turns with aRb.
TEST(Plane, TransformMovesThePlaneWithItsPoints) {
  auto rng = test::seeded_rng(30);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int i = 0; i < 20; ++i) {
    const Pose aMb = pose_from_translation_theta_u(Vector3(g(rng), g(rng), g(rng)), Vector3(g(rng), g(rng), g(rng)));
    const Plane plane_b{Vector3(g(rng), g(rng), g(rng)).normalized(), g(rng)};
    const Plane plane_a = transform_plane(aMb, plane_b);
    EXPECT_NEAR(plane_a.n.norm(), 1.0, 1e-12);
    EXPECT_TRUE(test::matrices_near(plane_a.n, aMb.linear() * plane_b.n, 1e-15));
    // Points of the plane in b: its foot plus any in-plane offset.
    const Vector3 t = plane_b.n.unitOrthogonal(), u = plane_b.n.cross(t);
    for (int k = 0; k < 3; ++k) {
      const Vector3 X_b = plane_b.d * plane_b.n + g(rng) * t + g(rng) * u;
      EXPECT_NEAR(signed_distance(plane_b, X_b), 0.0, 1e-12);
      EXPECT_NEAR(signed_distance(plane_a, aMb * X_b), 0.0, 1e-12) << "pose " << i;
    }
    // A point off the plane keeps its signed distance.
    const Vector3 Y_b = plane_b.d * plane_b.n + 0.7 * plane_b.n + g(rng) * t;
    EXPECT_NEAR(signed_distance(plane_a, aMb * Y_b), 0.7, 1e-12);
    // And back again.
    const Plane back = transform_plane(inverse(aMb), plane_a);
    EXPECT_TRUE(test::matrices_near(back.n, plane_b.n, 1e-12));
    EXPECT_NEAR(back.d, plane_b.d, 1e-12);
  }
}

TEST(Plane, RequirePlaneNamesTheCallerAndTheField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto message = [](const Plane& p) -> std::string {
    try {
      require_plane(p, "who", "target plane");
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(message(Plane{Vector3::UnitX(), -3.0}), "");
  EXPECT_NE(message(Plane{Vector3(0.0, 0.0, 2.0), 1.0}).find("who: target plane normal n must be a unit vector"),
            std::string::npos);
  EXPECT_NE(message(Plane{Vector3(nan, 0.0, 1.0), 1.0}).find("target plane normal n"), std::string::npos);
  EXPECT_NE(message(Plane{Vector3::UnitZ(), nan}).find("target plane offset d must be finite"), std::string::npos);
  EXPECT_NE(message(Plane{Vector3::UnitZ(), std::numeric_limits<double>::infinity()}).find("offset d"),
            std::string::npos);
}

}  // namespace
}  // namespace servosim
