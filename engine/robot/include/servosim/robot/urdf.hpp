// Robot descriptions in URDF: parsed by urdfdom (the model's numbers are
// urdfdom's), checked element by element first, so that every error names
// the file, the line and column, and the element, in our words (urdfdom and
// TinyXML print or return their own text, which never reaches a user).
//
// Supported: revolute, continuous, prismatic and fixed joints of one tree
// (a fixed-base arm); <inertial>, <limit>, <axis>, <origin>; collision
// geometry of boxes, cylinders, spheres and meshes (a path relative to the
// URDF file). Refused with a reason: floating and planar joints, package://
// URIs, a moving link without mass.
#pragma once

#include <string>
#include <vector>

#include "servosim/robot/robot_model.hpp"
#include "servosim/scene/scene_error.hpp"

namespace servosim::robot {

// Errors are scene::SceneError: marked in the URDF file, with `included_from`
// the marks of the scene entries that led there (innermost first).
RobotModel load_urdf(const std::string& path, const std::vector<scene::SourceMark>& included_from = {});

// The same on text; `file` names it in messages and resolves mesh paths.
RobotModel parse_urdf(const std::string& xml, const std::string& file,
                      const std::vector<scene::SourceMark>& included_from = {});

}  // namespace servosim::robot
