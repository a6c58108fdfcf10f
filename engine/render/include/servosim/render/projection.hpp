// The pinhole camera as OpenGL sees it.
#pragma once

#include <Eigen/Core>

#include "servosim/render/draw_list.hpp"

namespace servosim::render {

// Camera frame to clip space. OpenGL samples the pixel of column i, row j at
// window coordinates (i + 0.5, j + 0.5); this matrix puts (X, Y, Z) at window
// (cx + fx X/Z + 0.5, cy + fy Y/Z + 0.5), so that the pixel (i, j) is centred
// on (u, v) = (i, j) and row 0 (the first row glReadPixels returns) is v = 0,
// the top: the image needs no flip. Depth: near -> -1, far -> +1 in NDC.
Eigen::Matrix4d gl_projection(const PinholeCamera& camera);

// Z in metres of a depth-buffer value d in [0, 1] of gl_projection().
double linear_depth(double d, double near, double far);

// Throws RenderError unless fx, fy > 0, width, height > 0, 0 < near < far, all finite (distortion too).
void check_camera(const PinholeCamera& camera);

}  // namespace servosim::render
