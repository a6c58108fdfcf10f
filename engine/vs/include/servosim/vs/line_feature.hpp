// 2-D image line features (rho, theta) (chapter section 6.2.4.2, [6.21]-[6.31]).
//
// Convention [6.27]: the image line is the set of normalized points (x, y) with
//
//   x cos(theta) + y sin(theta) = rho,
//
// i.e. (cos theta, sin theta) is a unit normal of the line and rho its signed
// distance to the principal point along that normal. The pairs (rho, theta),
// (rho, theta + 2 pi k) and (-rho, theta + pi) describe the same line; the
// interaction matrix [6.31] is consistent with all of them (theta -> theta+pi,
// rho -> -rho changes the sign of the rho row only, as it must).
//
// Normalisation: project_line returns theta = atan2(b, a) in (-pi, pi], with
// (a, b, c) the normal of the interpretation plane n = P x u (camera frame),
// so the orientation follows the direction u given for the 3-D line and is
// continuous under motion except for the 2 pi wrap of theta. To keep a signal
// continuous (e.g. compare s with s*), align each measurement with a reference
// theta through line_align() before differencing.
#pragma once

#include "servosim/math/types.hpp"
#include "servosim/vs/feature.hpp"

namespace servosim {

// Interaction matrix of the line (rho, theta) [6.31], the 3-D line lying in
// the plane 1/Z = A x + B y + C [6.25] (any plane through the 3-D line other
// than its interpretation plane, i.e. not containing the optical centre):
//
//   L_rho   = [ l_rho cos(t)  l_rho sin(t)  -l_rho rho  (1+rho^2) sin(t)  -(1+rho^2) cos(t)   0 ]
//   L_theta = [ l_th  cos(t)  l_th  sin(t)  -l_th  rho     -rho cos(t)        -rho sin(t)     -1 ]
//
//   l_rho = -A rho cos(t) - B rho sin(t) - C,   l_th = -A sin(t) + B cos(t).
//
// L does not depend on which such plane is given (two of them differ by a
// multiple of (cos t, sin t, -rho), which cancels in l_rho and l_th).
// s = (rho, theta) as given. Throws std::invalid_argument on non-finite input.
Feature<2> line_feature(double rho, double theta, const InverseDepthPlane& plane);

// The image of a 3-D line of the camera frame and a plane through it.
struct ProjectedLine {
  double rho = 0.0;
  double theta = 0.0;  // in (-pi, pi]
  // 1/Z = A x + B y + C on the 3-D line; see project_line for the choice.
  InverseDepthPlane plane;
};

// Projects the 3-D line {cP + t cU} (camera frame, cU != 0, need not be unit):
// (rho, theta) of its image from the interpretation plane normal n = cP x cU,
// n . (x, y, 1) = 0 [6.26]-[6.27], and the plane h1 [6.24] of [6.25].
//
// Choice of h1: the plane through the line orthogonal to its interpretation
// plane, i.e. through the line and normal to D, the foot of the perpendicular
// from the optical centre to the line:  D . X = |D|^2, so
// (A, B, C) = D / |D|^2 [6.25]. It never contains the optical centre (|D| > 0)
// and is the plane farthest from the degenerate interpretation plane.
//
// Throws std::invalid_argument when the line passes through the optical centre
// (its image is a point), lies in the focal plane Z = 0 (no image), lies
// entirely behind the camera, or when an input is not finite or cU = 0.
ProjectedLine project_line(const Vector3& cP, const Vector3& cU);

// line_feature(project_line(cP, cU)): (rho, theta) of the image of the 3-D
// line and its interaction matrix [6.31].
Feature<2> line_feature(const Vector3& cP, const Vector3& cU);

// The representative (+-rho, theta + k pi) of the line (rho, theta) whose theta
// lies in (theta_ref - pi/2, theta_ref + pi/2]: the one continuous with a
// previous value or comparable with a desired value theta_ref. Evaluate
// line_feature at the returned pair so that L matches it.
Eigen::Vector2d line_align(double rho, double theta, double theta_ref);

}  // namespace servosim
