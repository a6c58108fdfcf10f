// The parameters several sensor plugins share, read and checked at creation
// so that a bad scene fails there, naming the plugin, the parameter and the
// value, and not in the first measure().
#pragma once

#include <stdexcept>
#include <string>

#include "servosim/sdk.hpp"

namespace servosim::sensors {

// The depth a sensor puts into its L-hat (the scene's `depth` parameter).
enum class DepthChoice { Current, Desired, Constant };

// `plugin`, when given, starts the message ("hybrid_2half_d: parameter 'depth': ...").
inline DepthChoice parse_depth_choice(const std::string& text, const char* plugin = nullptr) {
  if (text == "current") return DepthChoice::Current;
  if (text == "desired") return DepthChoice::Desired;
  if (text == "constant") return DepthChoice::Constant;
  throw std::invalid_argument((plugin ? std::string(plugin) + ": " : std::string()) +
                              "parameter 'depth': expected current, desired or constant, got '" + text + "'");
}

// depth_value is used (and must be > 0) only with depth = constant.
inline void check_depth_value(const char* plugin, DepthChoice depth, double depth_value) {
  if (depth == DepthChoice::Constant && !(depth_value > 0.0))
    throw std::invalid_argument(std::string(plugin) + ": depth_value must be > 0 (got " + std::to_string(depth_value) +
                                ")");
}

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
