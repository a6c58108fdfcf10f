// What the cameras see: the world of a run as a render::DrawList (its bodies,
// the robots' links, the targets' marks) and each camera as a
// render::PinholeCamera (docs/design.md, "Rendering").
//
// Segmentation ids: a body or a robot's link has its world frame index plus
// one; the targets' marks come after every frame, in the scene's order of
// targets, one id per mark (a point's dot, a segment's strip; a polygon's
// region and a sphere are one mark each): target_segmentation_id() is a
// target's first. 0 is the background.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "servosim/render/draw_list.hpp"
#include "servosim/scene/scene.hpp"

namespace servosim::world {
class World;
}

namespace servosim::host {

enum class Configuration { Current, Desired };  // the world now, or with every frame at its desired pose

// The bodies' textures, decoded once: by file.
using Textures = std::map<std::string, std::shared_ptr<const render::Texture>>;
// Decodes every texture the scene's bodies name. Throws render::RenderError
// naming the scene's file, line and key when one cannot be decoded.
Textures load_textures(const scene::Scene& scene);

// The world at `at`. Bodies in their colour or texture (from `textures`;
// none there: the colour). Targets' points are dots on the plane of their
// body's z axis (a point inside its body's box on both faces of the box, at
// +-half its thickness), segments painted strips on that plane, polygons
// filled, spheres drawn as spheres; each with the target's appearance.
render::DrawList draw_list(const world::World& world, const scene::Scene& scene,
                           Configuration at = Configuration::Current, const Textures* textures = nullptr);

// The id of the first mark of scene.targets[target] in segmentation images.
std::uint32_t target_segmentation_id(const world::World& world, const scene::Scene& scene, std::size_t target);

// The camera of the scene with its true intrinsics (and lens distortion),
// near and far planes, at wMc.
render::PinholeCamera pinhole(const scene::Camera& camera, const Pose& wMc);

}  // namespace servosim::host
