// The fixed part of a run, as MuJoCo's mjModel is to its mjData: the scene as
// loaded, the values derived from it, and the plugins its entries name —
// found, checked and loaded, with their parameters validated — computed once
// and never changed. Many Simulations, in many threads, run
// from one Model without re-reading anything or re-opening a library; each
// owns its world, its plugin instances and its log.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "servosim/loader/param_validation.hpp"
#include "servosim/loader/plugin_registry.hpp"
#include "servosim/scene/scene.hpp"

namespace servosim::world {
class WorldModel;
}

namespace servosim::host {

// Thrown for errors a user causes while a run is set up (bad plugin, bad
// parameter, a sensor refusing the scene): the CLI turns it into exit code 2.
// The message names the scene file, line and column of the entry.
struct SetupError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A plugin chosen for a scene entry, with its parameters checked against the
// plugin's declaration and the defaults filled in. `plugin` keeps the library
// loaded for as long as it (or an instance made from it) lives.
struct ResolvedPlugin {
  loader::Plugin plugin;
  loader::ParamSet params;
};

class Model {
 public:
  // Resolves every plugin the scene names in `registry` and validates its
  // parameters; reads the meshes; checks what a run needs of the scene (a
  // camera to control, a primary sensor, sensor frames that exist and move
  // with the controlled camera). Throws SetupError listing the entry
  // (file:line:col, "sensors[0] (points)") and the reason. The registry may
  // be destroyed afterwards.
  Model(scene::Scene scene, const loader::PluginRegistry& registry);
  // A model of a variant of base's scene (a sweep's sample): `varied` is
  // base.scene() with other run-time values only — the cameras' initial
  // poses (an arm's q_initial solved again: world::Unreachable when it
  // cannot), their model intrinsics and hand-eye poses, the arms' kinematic
  // models, the plugins' parameters (validated again where they differ:
  // SetupError), the gain, the seed, the stop rules — and shares base's
  // meshes and plugins (nothing is read or opened again).
  Model(const Model& base, scene::Scene varied);

  const scene::Scene& scene() const { return scene_; }
  // The world's fixed content, meshes read once (world/world_model.hpp).
  const world::WorldModel& world() const { return *world_; }
  // One per scene sensor, in scene order.
  const std::vector<ResolvedPlugin>& sensor_plugins() const { return sensors_; }
  const ResolvedPlugin& controller_plugin() const { return controller_; }

  // The controlled camera: scene().cameras.front().
  const scene::Camera& controlled_camera() const { return scene_.cameras.front(); }
  // The frame whose twist the controller commands: cameras[0], or, for a
  // fixed cameras[0] (eye-to-hand), the robot's link it observes.
  const std::string& control_frame() const {
    const scene::Camera& c = controlled_camera();
    return c.eye_to_hand ? c.relative_to : c.name;
  }
  // "sensors[2] (points)": how messages name sensor i.
  std::string sensor_label(std::size_t i) const;

 private:
  scene::Scene scene_;
  std::shared_ptr<const world::WorldModel> world_;
  std::vector<ResolvedPlugin> sensors_;
  ResolvedPlugin controller_;
};

// The seed of one plugin instance: the scene's seed mixed with the instance's
// name (FNV-1a, then splitmix64), so that every instance draws its own
// stream and the scene's seed decides them all.
uint64_t instance_seed(uint64_t scene_seed, const std::string& instance_name);

// The registry for a scene: the plugins it names, and nothing else, found in
// `extra_dirs` (--plugin-path), the scene's plugin_path, then the default
// search path (SERVOSIM_PLUGIN_PATH, the build tree, the install dir). The
// scene's own directory only when its plugin_path names it (e.g. ".").
loader::PluginRegistry registry_for(const scene::Scene& scene, const std::vector<std::string>& extra_dirs = {});

// A Model of `scene` with the plugins of registry_for(scene, extra_dirs).
std::shared_ptr<const Model> make_model(scene::Scene scene, const std::vector<std::string>& extra_dirs = {});

}  // namespace servosim::host
