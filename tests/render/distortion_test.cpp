// Brown's lens model (servosim/render/distortion.hpp): the forward model
// against OpenCV's projectPoints, its Jacobian against finite differences,
// the inverse against the forward model and against OpenCV's undistortPoints.
#include "servosim/render/distortion.hpp"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <random>
#include <vector>

namespace servosim::render {
namespace {

const Distortion kBarrel = {-0.2, 0.05, 1e-3, -5e-4, 0.0};
const Distortion kPincushion = {0.15, -0.02, -8e-4, 6e-4, 0.01};
const Distortion kStrong = {-0.35, 0.12, 2e-3, 1e-3, -0.015};

// Normalized points over a wide field (|x|, |y| <= 0.6, about 62 deg across), fixed seed.
std::vector<Eigen::Vector2d> field_points() {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coordinate(-0.6, 0.6);
  std::vector<Eigen::Vector2d> points = {Eigen::Vector2d::Zero(), {0.6, 0.45}, {-0.6, 0.45}, {0.6, -0.45}};
  for (int k = 0; k < 200; ++k) points.emplace_back(coordinate(rng), coordinate(rng));
  return points;
}

TEST(Distortion, ZeroIsTheIdentity) {
  const Distortion none{};
  EXPECT_FALSE(has_distortion(none));
  EXPECT_TRUE(has_distortion(kBarrel));
  for (const Eigen::Vector2d& x : field_points()) {
    EXPECT_EQ(distort(x, none), x);
    EXPECT_EQ(undistort(x, none), x);
  }
}

TEST(Distortion, ForwardModelIsOpenCVs) {
  for (const Distortion& k : {kBarrel, kPincushion, kStrong}) {
    std::vector<cv::Point3d> object;
    for (const Eigen::Vector2d& x : field_points()) object.emplace_back(x.x(), x.y(), 1.0);
    std::vector<cv::Point2d> image;
    const cv::Matx33d K = cv::Matx33d::eye();
    const std::vector<double> D(k.begin(), k.end());
    cv::projectPoints(object, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, image);
    for (std::size_t i = 0; i < object.size(); ++i) {
      const Eigen::Vector2d x_d = distort(Eigen::Vector2d(object[i].x, object[i].y), k);
      EXPECT_NEAR(x_d.x(), image[i].x, 1e-14);
      EXPECT_NEAR(x_d.y(), image[i].y, 1e-14);
    }
  }
}

TEST(Distortion, JacobianMatchesCentralDifferences) {
  const double h = 1e-6;
  for (const Distortion& k : {kBarrel, kPincushion, kStrong}) {
    for (const Eigen::Vector2d& x : field_points()) {
      const Eigen::Matrix2d J = distortion_jacobian(x, k);
      for (int c = 0; c < 2; ++c) {
        const Eigen::Vector2d e = h * Eigen::Vector2d::Unit(c);
        const Eigen::Vector2d numeric = (distort(x + e, k) - distort(x - e, k)) / (2.0 * h);
        EXPECT_LT((J.col(c) - numeric).norm(), 1e-8) << x.transpose();
      }
    }
  }
}

TEST(Distortion, UndistortInvertsDistortToTheDoublesPrecision) {
  double worst = 0.0;
  for (const Distortion& k : {kBarrel, kPincushion, kStrong}) {
    for (const Eigen::Vector2d& x : field_points()) {
      const Eigen::Vector2d x_d = distort(x, k);
      const Eigen::Vector2d back = undistort(x_d, k);
      worst = std::max(worst, (back - x).norm());
      EXPECT_LT((back - x).norm(), 1e-12) << x.transpose();
      EXPECT_LT((distort(back, k) - x_d).norm(), 1e-12) << x.transpose();
      // And the other way round: a distorted point, undistorted, distorts back onto itself.
      EXPECT_LT((distort(undistort(x, k), k) - x).norm(), 1e-12) << x.transpose();
    }
  }
  RecordProperty("worst_round_trip", std::to_string(worst));
}

TEST(Distortion, UndistortAgreesWithOpenCVsIterations) {
  for (const Distortion& k : {kBarrel, kPincushion}) {
    std::vector<cv::Point2d> distorted, undistorted;
    for (const Eigen::Vector2d& x : field_points()) {
      const Eigen::Vector2d x_d = distort(x, k);
      distorted.emplace_back(x_d.x(), x_d.y());
    }
    const std::vector<double> D(k.begin(), k.end());
    cv::undistortPoints(distorted, undistorted, cv::Matx33d::eye(), D, cv::noArray(), cv::noArray(),
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-16));
    for (std::size_t i = 0; i < distorted.size(); ++i) {
      const Eigen::Vector2d ours = undistort(Eigen::Vector2d(distorted[i].x, distorted[i].y), k);
      EXPECT_NEAR(ours.x(), undistorted[i].x, 1e-9);
      EXPECT_NEAR(ours.y(), undistorted[i].y, 1e-9);
    }
  }
}

}  // namespace
}  // namespace servosim::render
