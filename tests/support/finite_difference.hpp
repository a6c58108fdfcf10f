// The one perturbation helper of the test suite: interaction matrices are
// checked against central differences of the feature under small motions of
// the camera (or sensor) along each twist generator, pose * exp(h xi_k).
#pragma once

#include <gtest/gtest.h>

#include <random>
#include <sstream>
#include <string>

#include "servosim/math/se3.hpp"
#include "servosim/math/theta_u.hpp"
#include "servosim/math/types.hpp"

namespace servosim::test {

// The camera moves by wMc <- wMc * exp(h xi), so the object, seen from it,
// moves by cMo <- exp(-h xi) * cMo.
inline Pose move_camera(const Pose& cMo, const Vector6& xi, double h) { return se3_exp(-h * xi) * cMo; }

// Central-difference interaction matrix of the feature s(cMo) at cMo:
// column k = (s(cMo moved by +h xi_k) - s(cMo moved by -h xi_k)) / (2 h).
// `s_of_pose` maps the object pose in the camera frame to the feature vector,
// computed from exact geometry, independently of the code under test.
template <typename F>
MatrixX numerical_interaction(F&& s_of_pose, const Pose& cMo, double h = 1e-6) {
  const VectorX s0 = s_of_pose(cMo);
  MatrixX L(s0.size(), 6);
  for (int k = 0; k < 6; ++k) {
    const Vector6 xi = Vector6::Unit(k);
    const VectorX sp = s_of_pose(move_camera(cMo, xi, h));
    const VectorX sm = s_of_pose(move_camera(cMo, xi, -h));
    L.col(k) = (sp - sm) / (2.0 * h);
  }
  return L;
}

// A uniformly random rotation (unit quaternion from 4 Gaussians).
inline Matrix3 random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  return q.toRotationMatrix();
}

// A rotation of angle at most max_angle about a random axis.
inline Matrix3 random_small_rotation(std::mt19937& rng, double max_angle) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> a(-max_angle, max_angle);
  return rotation_from_theta_u(a(rng) * Vector3(n(rng), n(rng), n(rng)).normalized());
}

// cMo of a camera looking at the object origin from a distance in [d_min, d_max],
// tilted by at most max_tilt (rad), the origin offset by up to `offset` in x, y.
inline Pose random_viewing_pose(std::mt19937& rng, double d_min = 0.6, double d_max = 1.5,
                                double max_tilt = 0.5, double offset = 0.1) {
  std::uniform_real_distribution<double> d(d_min, d_max), o(-offset, offset);
  Pose cMo = Pose::Identity();
  cMo.linear() = random_small_rotation(rng, max_tilt);
  cMo.translation() = Vector3(o(rng), o(rng), d(rng));
  return cMo;
}

// Compares an analytic matrix with its numerical twin column by column; on
// failure prints both, the column and the largest difference.
inline ::testing::AssertionResult matrices_near(const MatrixX& analytic, const MatrixX& numeric, double tol) {
  if (analytic.rows() != numeric.rows() || analytic.cols() != numeric.cols()) {
    return ::testing::AssertionFailure() << "size mismatch: analytic " << analytic.rows() << "x" << analytic.cols()
                                         << ", numeric " << numeric.rows() << "x" << numeric.cols();
  }
  const double err = (analytic - numeric).cwiseAbs().maxCoeff();
  if (err <= tol && analytic.allFinite()) return ::testing::AssertionSuccess();
  Eigen::Index r, c;
  (analytic - numeric).cwiseAbs().maxCoeff(&r, &c);
  std::ostringstream os;
  os << "max |analytic - numeric| = " << err << " > tol " << tol << " at (" << r << "," << c << ")\nanalytic:\n"
     << analytic << "\nnumeric:\n"
     << numeric;
  return ::testing::AssertionFailure() << os.str();
}

// Fixed seed for every randomized test; each test derives its own stream.
inline std::mt19937 seeded_rng(unsigned stream) { return std::mt19937(20261213u + 7919u * stream); }

}  // namespace servosim::test
