// A distorted camera drawn as an undistorted pinhole image on a larger canvas,
// then resampled (docs/design.md, "Rendering"): each pixel centre of the
// distorted image, undistorted (distortion.hpp), falls at a point of the
// canvas, which has the camera's fx, fy, its principal point shifted.
#pragma once

#include <vector>

#include "servosim/render/draw_list.hpp"
#include "servosim/render/image.hpp"

namespace servosim::render {

struct LensMap {
  PinholeCamera lens;    // the distorted camera it was made for (its pose, near and far unused)
  PinholeCamera canvas;  // the undistorted one to draw: lens's fx, fy; cx, cy, width, height of the canvas
  // Canvas coordinates (u, v) of each distorted pixel centre, row-major;
  // NaN where the pixel has no undistorted ray (the model folds over) or the
  // ray falls off a canvas cut to its largest size.
  std::vector<float> u, v;

  // Same intrinsics, distortion and size: the pose, near and far may differ.
  bool fits(const PinholeCamera& camera) const;
};

// Kept this far from the canvas's edge (px): the undistorted image of the
// distorted one's border, bilinear neighbours included.
constexpr int kCanvasMargin = 2;

// The canvas covers the undistorted rays of every point of the distorted
// image, border included (the extremes of a map onto the plane lie on the
// image of the border), cut to at most 4 image sides across, centred on the
// image, and to max_side (the OpenGL's largest framebuffer); Throws
// RenderError when even that is more than max_side.
LensMap make_lens_map(const PinholeCamera& camera, int max_side);

// The distorted frame from the canvas's: colour bilinear, depth (Z in the
// camera frame) and segmentation of the nearest canvas pixel; background,
// +infinity and 0 where a pixel has no ray.
void resample(const LensMap& map, const Frame& canvas, const Vector3& background, Frame& out);

}  // namespace servosim::render
