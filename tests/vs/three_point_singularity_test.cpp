// The singularity cylinder of three points (Fig. 6.9) on configurations
// computed by hand, turned about the optical centre at random (distances
// to C do not change).
#include "servosim/vs/three_point_singularity.hpp"

#include <gtest/gtest.h>

#include "finite_difference.hpp"

namespace servosim {
namespace {

struct Hand {
  Vector3 X[3];
  double radius, axis_distance, distance, plane_distance;
};

TEST(ThreePointSingularity, DistancesComputedByHand) {
  const Hand cases[] = {
      // Circle centre (0, 0, 5), radius 1, plane z = 5: C on the axis.
      {{{1, 0, 5}, {0, 1, 5}, {-1, 0, 5}}, 1.0, 0.0, 1.0, 5.0},
      // Circle centre (1, 0, 5), radius 1: C on the cylinder.
      {{{2, 0, 5}, {1, 1, 5}, {0, 0, 5}}, 1.0, 1.0, 0.0, 5.0},
      // Plane x = 3, centre (3, 0, 4), radius 2: C is 4 from the axis, 2 from the cylinder.
      {{{3, 2, 4}, {3, -2, 4}, {3, 0, 6}}, 2.0, 4.0, 2.0, 3.0},
  };
  auto rng = test::seeded_rng(69);
  for (const Hand& h : cases) {
    for (int trial = 0; trial < 4; ++trial) {
      const Matrix3 R = trial == 0 ? Matrix3::Identity() : test::random_rotation(rng);
      const ThreePointSingularity s = three_point_singularity(R * h.X[0], R * h.X[1], R * h.X[2]);
      ASSERT_TRUE(s.defined);
      EXPECT_NEAR(s.radius, h.radius, 1e-12);
      EXPECT_NEAR(s.axis_distance, h.axis_distance, 1e-12);
      EXPECT_NEAR(s.distance, h.distance, 1e-12);
      EXPECT_NEAR(s.plane_distance, h.plane_distance, 1e-12);
      if (trial == 0) {
        EXPECT_TRUE(s.in_front);
        EXPECT_FALSE(s.aligned_in_image);
      }
    }
  }
}

TEST(ThreePointSingularity, PointsInAPlaneThroughCAreAlignedInTheImage) {
  // The plane y = 0 holds C: the image points all have y = 0.
  const ThreePointSingularity s = three_point_singularity({1, 0, 5}, {-1, 0, 4}, {0, 0, 3});
  ASSERT_TRUE(s.defined);
  EXPECT_NEAR(s.plane_distance, 0.0, 1e-12);
  EXPECT_TRUE(s.aligned_in_image);
  // Aligned 3-D points have no circumcircle.
  EXPECT_FALSE(three_point_singularity({0, 0, 1}, {0, 0, 2}, {0, 0, 3}).defined);
}

}  // namespace
}  // namespace servosim
