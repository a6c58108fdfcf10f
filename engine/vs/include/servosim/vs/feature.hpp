// Shared vocabulary of the feature library (engine/vs).
//
// A feature is a small function of measured or geometric quantities that
// returns its value s and its interaction matrix L_s (k x 6), such that
// s_dot = L_s v with v = (v, omega) the camera twist relative to the scene,
// expressed in the camera frame [6.2]-[6.3]. L always multiplies the
// observer's own twist relative to what it observes, never the object's; a
// feature whose twist is expressed in another frame says which
// (docs/notation.md, "Whose twist an interaction matrix multiplies"). Image
// quantities are in normalized coordinates unless a name says _px.
#pragma once

#include "servosim/math/plane.hpp"
#include "servosim/math/types.hpp"

namespace servosim {

// A feature's value and its interaction matrix.
template <int K>
struct Feature {
  Eigen::Matrix<double, K, 1> s;
  InteractionMatrix<K> L;
};
using FeatureX = Feature<Eigen::Dynamic>;

// Inverse depth of a plane in normalized image coordinates: every point of the
// plane seen at (x, y) has 1/Z = A x + B y + C [6.25]. The plane
// n . X = d (camera frame, d != 0; the convention of plane.hpp) gives
// (A, B, C) = n / d.
struct InverseDepthPlane {
  double A = 0.0;
  double B = 0.0;
  double C = 0.0;

  double inverse_depth(double x, double y) const { return A * x + B * y + C; }
  // From a plane n . X = d, d != 0 (the plane does not contain the optical
  // centre). Throws unless n and d are finite and d != 0; n need not be unit
  // (A, B, C scale as n / d).
  static InverseDepthPlane from_plane(const Plane& plane);
  static InverseDepthPlane from_plane(const Vector3& n, double d);
  // The fronto-parallel plane Z = depth.
  static InverseDepthPlane fronto_parallel(double depth);
};

// Pinhole intrinsics [6.17]: x = (xp - cx) / fx, y = (yp - cy) / fy.
struct Intrinsics {
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;
};

}  // namespace servosim
