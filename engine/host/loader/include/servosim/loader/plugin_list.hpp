// The text of `servosim plugins`: every plugin found, its parameters, and
// the libraries that were refused, with the reason.
#pragma once

#include <string>

#include "servosim/loader/plugin_registry.hpp"

namespace servosim::loader {

// One plugin:
//   camera_points (sensor, version 1.0)
//     Image points of a target [6.11]
//     file: /path/camera_points.so
//     parameters:
//       target  string  required       the target's name
//       depth   string  = "current"    ...
std::string format_plugin(const Plugin& plugin);

// Every plugin by name, then the search path and the refusals.
std::string format_plugin_list(const PluginRegistry& registry);

}  // namespace servosim::loader
