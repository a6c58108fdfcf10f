// The singular configurations of the 6 x 6 interaction matrix of three image
// points [MIC 93, PAP 95] (section 6.3.2.1.1, Fig. 6.9): the three points
// aligned in the image, or the camera's optical centre C on the cylinder
// through the three 3-D points' circumcircle, its axis normal to their plane.
#pragma once

#include "servosim/math/types.hpp"

namespace servosim {

// Image points count as aligned when twice their triangle's area is at most
// this times its longest side squared (normalized coordinates).
inline constexpr double kImageAlignmentTolerance = 1e-6;

struct ThreePointSingularity {
  bool defined = false;  // false: the 3-D points are aligned (no circumcircle)
  Vector3 centre = Vector3::Zero(), normal = Vector3::UnitZ();  // the circumcircle, camera frame
  double radius = 0.0;
  double axis_distance = 0.0;   // of C to the cylinder's axis
  double distance = 0.0;        // of C to the cylinder: |axis_distance - radius|
  double plane_distance = 0.0;  // of C to the points' plane
  bool in_front = false;        // every point has Z > 0 (else no image alignment is judged)
  double image_alignment = 0.0; // 2 area / longest side^2 of the image triangle
  bool aligned_in_image = false;
};

// The three points in the camera frame (C at the origin).
ThreePointSingularity three_point_singularity(const Vector3& cX1, const Vector3& cX2, const Vector3& cX3);

}  // namespace servosim
