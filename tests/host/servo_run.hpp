// A whole run of a scene through the Simulation, for the host's tests that
// look at its trajectory: the log and summary, and the controlled camera's
// pose at every iteration.
#pragma once

#include <vector>

#include "servosim/host/model.hpp"
#include "servosim/host/simulation.hpp"
#include "servosim/math/types.hpp"
#include "servosim/scene/scene.hpp"

namespace servosim::test {

struct ServoRun {
  scene::Scene scene;
  host::RunResult result;
  std::vector<Pose> wMc;  // before each iteration's motion, then the final pose
};

inline ServoRun run_scene(const scene::Scene& scene) {
  ServoRun r{scene, {}, {}};
  const loader::PluginRegistry registry = host::registry_for(r.scene);
  host::Simulation sim(r.scene, registry);
  do {
    r.wMc.push_back(sim.wMc());
  } while (sim.step());
  r.wMc.push_back(sim.wMc());
  r.result = sim.result();
  return r;
}

}  // namespace servosim::test
