// Shapes to triangles on the CPU, in double, in the camera frame: the GPU
// then gets small float coordinates relative to the camera, whatever the
// world's extent.
#pragma once

#include <cstdint>
#include <vector>

#include "servosim/render/draw_list.hpp"

namespace servosim::render {

struct Vertex {
  float position[3];  // camera frame
  float normal[3];    // camera frame, unit
  float colour[3];
  float uv[2];  // texture coordinates (draw_list.hpp's Texture), (0, 0) the image's top left; 0 untextured
  std::uint32_t id;
};

bool is_decal(const Geometry& geometry);

// Whether the object shows its texture: one is set and the shape takes one
// (not meshes or decals).
bool is_textured(const Object& object);

// How the texture coordinates of a textured object run beyond [0, 1]:
// repeated (tiles, around a sphere or a cylinder) or clamped (one copy).
struct TextureWrap {
  bool repeat_u = false, repeat_v = false;
};
TextureWrap texture_wrap(const Object& object);

// Appends the triangles of `object` (three vertices each) as seen from
// camera c, with texture coordinates where is_textured(object). Throws
// RenderError for a shape (or a texture) that cannot be drawn.
void append_triangles(const Object& object, const Pose& cMo, std::vector<Vertex>& out);

}  // namespace servosim::render
