#include "lens_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "servosim/render/distortion.hpp"
#include "servosim/render/renderer.hpp"

namespace servosim::render {

bool LensMap::fits(const PinholeCamera& c) const {
  return c.fx == lens.fx && c.fy == lens.fy && c.cx == lens.cx && c.cy == lens.cy && c.width == lens.width &&
         c.height == lens.height && c.distortion == lens.distortion;
}

namespace {

// The undistorted normalized coordinates of pixel (u, v), or nullopt-like NaN where none.
Eigen::Vector2d ray_of(const PinholeCamera& c, double u, double v) {
  const Eigen::Vector2d x_d((u - c.cx) / c.fx, (v - c.cy) / c.fy);
  const Eigen::Vector2d x = undistort(x_d, c.distortion);
  // A point the iteration could not invert (past the model's fold) has no ray.
  if (!x.allFinite() || (distort(x, c.distortion) - x_d).norm() > 1e-9 * (1.0 + x_d.norm()))
    return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  return x;
}

// [lo, hi] of integer canvas pixels along one axis, from the extent of the
// undistorted border, cut to 4 image sides centred on the image.
void canvas_range(double low, double high, int side, int& lo, int& hi) {
  lo = static_cast<int>(std::floor(std::max(low, -1.5 * side))) - kCanvasMargin;
  hi = static_cast<int>(std::ceil(std::min(high, 2.5 * side))) + kCanvasMargin;
}

}  // namespace

LensMap make_lens_map(const PinholeCamera& camera, int max_side) {
  LensMap map;
  map.lens = camera;
  const int w = camera.width, h = camera.height;
  // The distorted image's border, every half pixel, corners included.
  double u_low = 0.0, u_high = w - 1.0, v_low = 0.0, v_high = h - 1.0;
  const auto extend = [&](double u, double v) {
    const Eigen::Vector2d x = ray_of(camera, u, v);
    if (!x.allFinite()) return;
    const double uc = camera.cx + camera.fx * x.x(), vc = camera.cy + camera.fy * x.y();
    u_low = std::min(u_low, uc);
    u_high = std::max(u_high, uc);
    v_low = std::min(v_low, vc);
    v_high = std::max(v_high, vc);
  };
  for (int k = 0; k <= 2 * w; ++k) {
    extend(-0.5 + 0.5 * k, -0.5);
    extend(-0.5 + 0.5 * k, h - 0.5);
  }
  for (int k = 0; k <= 2 * h; ++k) {
    extend(-0.5, -0.5 + 0.5 * k);
    extend(w - 0.5, -0.5 + 0.5 * k);
  }
  int u0 = 0, u1 = 0, v0 = 0, v1 = 0;
  canvas_range(u_low, u_high, w, u0, u1);
  canvas_range(v_low, v_high, h, v0, v1);
  map.canvas = camera;
  map.canvas.distortion = {};
  map.canvas.width = u1 - u0 + 1;
  map.canvas.height = v1 - v0 + 1;
  map.canvas.cx = camera.cx - u0;  // canvas pixel i is the pinhole image's u = u0 + i: the same sub-pixel phase
  map.canvas.cy = camera.cy - v0;
  if (map.canvas.width > max_side || map.canvas.height > max_side)
    throw RenderError("camera: its lens distortion needs an undistorted canvas of " +
                      std::to_string(map.canvas.width) + " x " + std::to_string(map.canvas.height) +
                      " px, more than this OpenGL's " + std::to_string(max_side));

  const auto size = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  map.u.assign(size, std::numeric_limits<float>::quiet_NaN());
  map.v.assign(size, std::numeric_limits<float>::quiet_NaN());
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      const Eigen::Vector2d x = ray_of(camera, i, j);
      if (!x.allFinite()) continue;
      const double uc = map.canvas.cx + camera.fx * x.x(), vc = map.canvas.cy + camera.fy * x.y();
      if (!(uc >= 0.0 && vc >= 0.0 && uc <= map.canvas.width - 1.0 && vc <= map.canvas.height - 1.0)) continue;
      const std::size_t p = static_cast<std::size_t>(j) * static_cast<std::size_t>(w) + static_cast<std::size_t>(i);
      map.u[p] = static_cast<float>(uc);
      map.v[p] = static_cast<float>(vc);
    }
  }
  return map;
}

void resample(const LensMap& map, const Frame& canvas, const Vector3& background, Frame& out) {
  const int w = map.lens.width, h = map.lens.height, cw = canvas.colour.width, ch = canvas.colour.height;
  out.reshape(w, h);
  const auto size = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  std::uint8_t none[3];
  for (int k = 0; k < 3; ++k)
    none[k] = static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(background[k], 0.0, 1.0)));
  const auto index = [&](int i, int j) {
    return static_cast<std::size_t>(j) * static_cast<std::size_t>(cw) + static_cast<std::size_t>(i);
  };
  for (std::size_t p = 0; p < size; ++p) {
    const float u = map.u[p], v = map.v[p];
    if (std::isnan(u)) {
      for (int k = 0; k < 3; ++k) out.colour.pixels[3 * p + k] = none[k];
      out.depth.pixels[p] = std::numeric_limits<float>::infinity();
      out.segmentation.pixels[p] = 0;
      continue;
    }
    // Within [0, size - 1] (make_lens_map): the neighbours below are on the canvas.
    const int i0 = std::min(static_cast<int>(u), cw - 2), j0 = std::min(static_cast<int>(v), ch - 2);
    const float a = u - static_cast<float>(i0), b = v - static_cast<float>(j0);
    const std::size_t q00 = index(i0, j0), q10 = q00 + 1, q01 = index(i0, j0 + 1), q11 = q01 + 1;
    const std::uint8_t* c = canvas.colour.pixels.data();
    for (int k = 0; k < 3; ++k) {
      const float top = (1.0f - a) * c[3 * q00 + k] + a * c[3 * q10 + k];
      const float bottom = (1.0f - a) * c[3 * q01 + k] + a * c[3 * q11 + k];
      out.colour.pixels[3 * p + k] = static_cast<std::uint8_t>(std::lround((1.0f - b) * top + b * bottom));
    }
    const std::size_t nearest = index(static_cast<int>(std::lround(u)), static_cast<int>(std::lround(v)));
    out.depth.pixels[p] = canvas.depth.pixels[nearest];
    out.segmentation.pixels[p] = canvas.segmentation.pixels[nearest];
  }
}

}  // namespace servosim::render
