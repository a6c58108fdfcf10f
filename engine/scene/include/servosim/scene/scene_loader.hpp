// Loading a scene file (docs/scene-format.md) into the immutable Scene model.
#pragma once

#include <string>

#include "servosim/scene/scene.hpp"
#include "servosim/scene/scene_error.hpp"

namespace servosim::scene {

// Reads, merges the includes of, and validates the scene file at `path`
// (relative paths are relative to the working directory). Throws SceneError
// for anything the format does not allow; never returns a partial scene.
Scene load_scene(const std::string& path);

// The same for YAML text: `virtual_path` stands for the file it would be; it
// names the file in error marks and is the base of relative includes, mesh
// files and plugin directories.
Scene load_scene_from_string(const std::string& yaml, const std::string& virtual_path);

}  // namespace servosim::scene
