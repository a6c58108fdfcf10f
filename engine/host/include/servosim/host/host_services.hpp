// The services a plugin instance calls (servosim_host, plugin_abi.h): C
// functions over one instance's context. They never throw through the
// plugin's frames (every C++ failure, an allocation included, becomes a
// status or is dropped) and validate what they get: NULL pointers, unknown
// names, a zero or non-finite ray direction, a range that is not finite and
// positive give SERVOSIM_BAD_PARAMETER.
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "servosim/plugin_abi.h"
#include "servosim/scene/scene.hpp"

namespace servosim::world {
class World;
}

namespace servosim::host {

class CameraImages;

// What the services read, shared by every instance of one run. The clock is
// the run's: simulated time = iteration x control period.
struct ServiceWorld {
  const scene::Scene* scene = nullptr;
  const world::World* world = nullptr;
  const double* time = nullptr;  // the run's simulated time, s
  // Warnings and errors the plugins log (log service, level >= WARNING).
  std::vector<std::string>* messages = nullptr;
  std::size_t max_messages = 1000;  // beyond this, messages are counted in dropped_messages
  std::size_t* dropped_messages = nullptr;
  CameraImages* images = nullptr;  // the camera_image service's renders (NULL: no pixels in this run)
};

// One instance's service table; its address is the context the plugin gets
// back, so it must not move while the instance lives (hold it by pointer).
class InstanceServices {
 public:
  // `frame`: the world frame index of the instance's own frame (a sensor's
  // frame, the controlled camera for the controller), -1 for none.
  InstanceServices(const ServiceWorld& world, int frame, std::string frame_name);
  InstanceServices(const InstanceServices&) = delete;
  InstanceServices& operator=(const InstanceServices&) = delete;

  const servosim_host* table() const { return &table_; }

  // For the service functions.
  const ServiceWorld& world() const { return world_; }
  int frame() const { return frame_; }
  const std::string& frame_name() const { return frame_name_; }

  // What the instance observes, as the host learns it from its services: the
  // frames of the targets whose geometry it asked for (the object of the
  // relative motion s depends on, docs/design.md "The task Jacobian").
  const std::vector<std::string>& observed() const { return observed_; }
  void note_observed(const std::string& frame) const {
    if (std::find(observed_.begin(), observed_.end(), frame) == observed_.end()) observed_.push_back(frame);
  }

 private:
  servosim_host table_{};
  ServiceWorld world_;
  int frame_;
  std::string frame_name_;
  mutable std::vector<std::string> observed_;  // a service call of a const table notes it
};

}  // namespace servosim::host
