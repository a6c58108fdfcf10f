// The PluginResolver of a run, backed by a PluginRegistry: finds the plugin a
// scene entry names (of the right kind) and validates its parameters against
// the plugin's declaration. The registry must outlive every Simulation built
// with the resolver (it keeps the libraries mapped).
#pragma once

#include "servosim/host/simulation.hpp"
#include "servosim/loader/plugin_registry.hpp"

namespace servosim::host {

PluginResolver registry_resolver(const loader::PluginRegistry& registry);

// The registry for a scene: its plugin_path, its directory, then the default
// search path (SERVOSIM_PLUGIN_PATH, the build tree, the install dir).
loader::PluginRegistry registry_for(const scene::Scene& scene, const std::vector<std::string>& extra_dirs = {});

}  // namespace servosim::host
