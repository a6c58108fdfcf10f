// Setting a plugin parameter of a loaded scene, as the scene file would
// (tests and benchmarks that run a shipped scene with another parameter).
#pragma once

#include <string>

#include "servosim/scene/scene.hpp"

namespace servosim::test {

// Sets `key` of the first sensor (replacing its value, or adding it).
inline void set_sensor_param(scene::Scene& s, const std::string& key, const std::string& value) {
  for (auto& p : s.sensors.front().params)
    if (p.key == key) {
      p.value = value;
      return;
    }
  s.sensors.front().params.emplace_back(key, value);
}

}  // namespace servosim::test
