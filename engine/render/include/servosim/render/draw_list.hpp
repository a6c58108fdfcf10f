// What the renderer draws: a plain list of shapes with poses, colours and
// segmentation ids, and the pinhole camera that sees them. Independent of
// engine/world, which fills it.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <variant>
#include <vector>

#include "servosim/math/types.hpp"

namespace servosim::render {

// Shapes, in their object frame o (the conventions of engine/scene's shapes).
struct Box {
  Vector3 size = Vector3::Ones();  // edge lengths along x, y, z; centred on o
};
struct Sphere {
  double radius = 1.0;  // centred on o
};
struct Cylinder {
  double radius = 1.0;
  double height = 1.0;  // along z, centred on o
};
// A plane drawn as a large square quad: o's z = 0 plane, side 2 half_size.
struct Plane {
  double half_size = 50.0;
};
struct TriangleMesh {
  std::vector<Vector3> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;  // indices into vertices
};

// Targets' appearance: flat marks painted on a surface ("decals"). Decals
// are drawn after the surfaces, in list order, each over the surfaces and
// the decals before it where they are coplanar (a dot on a sheet).
struct Disc {  // a filled disc ("dot") of a metric radius
  Vector3 centre = Vector3::Zero();
  Vector3 normal = Vector3::UnitZ();  // of the plane it lies on; any length but zero
  double radius = 0.01;
};
struct Polygon {                  // a filled simple polygon, convex or not
  std::vector<Vector3> vertices;  // coplanar, in order around it
};

using Geometry = std::variant<Box, Sphere, Cylinder, Plane, TriangleMesh, Disc, Polygon>;

// An RGB8 image painted on a shape (load_texture() in texture.hpp reads one
// from a file). Its pixel values are the surface's colour, in place of the
// object's: rendered = texture * Lambert. Shared, never changed once shared:
// a renderer uploads each Texture once and keeps it while it lives.
//   Box: each face shows the whole image (size 0) or tiles of size m, a
//     copy centred on the face, upright as seen from outside (the +-x and +-y
//     faces with +z up, the +-z faces with +y up).
//   Plane: one copy over the quad (size 0) or tiled every size m, a copy
//     centred on o; image columns along +x, rows down along -y (upright seen
//     from +z).
//   Sphere: equirectangular: columns the longitude atan2(y, x) from 0 to
//     2 pi, rows the colatitude from +z (top) to -z; size unused.
//   Cylinder: wrapped once around (columns the angle atan2(y, x)), rows
//     from z = +height/2 (top) to -height/2; each cap shows the image's
//     inscribed disc; size unused.
//   TriangleMesh, Disc, Polygon: untextured (the texture is ignored).
struct Texture {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // width * height * 3, row 0 the top
  double size = 0.0;              // metres one copy spans (box faces, planes); 0: the whole face
};

struct Object {
  Geometry geometry;
  Pose wMo = Pose::Identity();
  Vector3 colour = Vector3::Constant(0.8);  // RGB in [0, 1]; unused under a texture
  std::uint32_t id = 0;                     // segmentation id; 0 is the background's
  std::shared_ptr<const Texture> texture{};  // none: the plain colour
};

// One directional light, Lambert shading: colour (ambient + (1 - ambient) max(0, n . -direction)),
// both faces of a surface lit alike.
struct Light {
  Vector3 direction = Vector3::UnitZ();  // the way the light travels, world frame; any length but zero
  double ambient = 0.2;
};

struct DrawList {
  std::vector<Object> objects;
  Light light;
  Vector3 background = Vector3::Zero();  // RGB in [0, 1]
};

// A pinhole camera: x right, y down, z forward (docs/notation.md). The point
// (X, Y, Z) of the camera frame is seen at u = cx + fx X / Z, v = cy + fy Y / Z,
// where the pixel of column i and row j (row 0 at the top) has its centre at
// (u, v) = (i, j), as in OpenCV and ViSP: the image spans [-0.5, width - 0.5].
// With a lens distortion (distortion.hpp), (X/Z, Y/Z) is distorted first:
// u = cx + fx x_d, v = cy + fy y_d.
struct PinholeCamera {
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;  // pixels
  int width = 0, height = 0;
  std::array<double, 5> distortion{};  // Brown's k1, k2, p1, p2, k3 (OpenCV's order); all zero: none
  double near = 0.01, far = 100.0;  // metres along z: nothing is drawn outside
  Pose wMc = Pose::Identity();
};

}  // namespace servosim::render
