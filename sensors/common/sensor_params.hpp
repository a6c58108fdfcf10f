// The parameters several sensor plugins share, read and checked at creation
// so that a bad scene fails there, naming the plugin, the parameter and the
// value, and not in the first measure().
#pragma once

#include <stdexcept>
#include <string>

#include "servosim/sdk.hpp"

namespace servosim::sensors {

// The depth a sensor puts into its L-hat (the scene's `depth` parameter), a
// declared choice "current|desired|constant" whose depth_value is declared
// > 0: the host and the SDK have checked both before create().
enum class DepthChoice { Current, Desired, Constant };

inline DepthChoice depth_choice(const sdk::Context& ctx) { return static_cast<DepthChoice>(ctx.choice("depth")); }

inline const char* geometry_kind_name(sdk::GeometryKind kind) {
  switch (kind) {
    case sdk::GeometryKind::Points: return "points";
    case sdk::GeometryKind::Segments: return "segments";
    case sdk::GeometryKind::Polygon: return "polygon";
    case sdk::GeometryKind::Sphere: return "sphere";
  }
  return "unknown";
}

// The geometry of the target named by parameter 'target'; an unknown target is
// the scene's error (std::invalid_argument), not the host's.
inline sdk::TargetGeometry read_target_geometry(const sdk::Context& ctx, const char* plugin,
                                                const std::string& target) {
  try {
    return ctx.target_geometry(target);
  } catch (const sdk::Error& e) {
    throw std::invalid_argument(std::string(plugin) + ": parameter 'target': no target '" + target + "' (" + e.what() +
                                ")");
  }
}

// Parameter 'object' must name a frame of the scene.
inline void check_object_frame(const sdk::Context& ctx, const char* plugin, const std::string& object) {
  if (object.empty())
    throw std::invalid_argument(std::string(plugin) + ": parameter 'object': expected a frame name, got ''");
  try {
    ctx.frame_pose(object, sdk::At::Current);
  } catch (const sdk::Error& e) {
    throw std::invalid_argument(std::string(plugin) + ": parameter 'object': no frame '" + object + "' (" + e.what() +
                                ")");
  }
}

}  // namespace servosim::sensors
