// One servo run: a World, the sensor and controller plugin instances, and the
// loop of DESIGN.md "One control iteration". The scene is the fixed model;
// everything mutable lives in the Simulation, so several can run at once.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "servosim/host/run_result.hpp"
#include "servosim/math/types.hpp"
#include "servosim/plugin_abi.h"
#include "servosim/scene/scene.hpp"

namespace servosim::host {

// A plugin chosen for a scene entry, with its parameters checked against the
// plugin's declared ones and defaults filled in.
struct ResolvedPlugin {
  const servosim_plugin* descriptor = nullptr;
  std::vector<std::pair<std::string, std::string>> params;
};

// Finds the plugin a scene entry names and validates its parameters; throws
// std::runtime_error with the file:line:col of the entry on failure.
// `where` names the entry, e.g. "sensors[0] (points)".
using PluginResolver = std::function<ResolvedPlugin(const std::string& plugin, servosim_kind kind,
                                                    const std::vector<scene::PluginParam>& params,
                                                    const scene::SourceMark& mark, const std::string& where)>;

// Thrown for errors a user causes while a run is set up (bad plugin, bad
// parameter, a sensor refusing the scene): the CLI turns it into exit code 2.
struct SetupError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Simulation {
 public:
  Simulation(const scene::Scene& scene, const PluginResolver& resolve);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  // One control iteration: measure, stack, control, log, stop checks, then
  // apply the twist for one control period. Returns false once stopped.
  bool step();
  // Steps until a stop condition; calls progress(iteration) now and then.
  const RunResult& run(const std::function<void(const RunResult&)>& progress = {});

  const RunResult& result() const;
  // Stacked primary features of the last iteration.
  const VectorX& s() const;
  const VectorX& s_star() const;
  const Pose& wMc() const;  // pose of the controlled camera
  const scene::Scene& scene() const;

  struct Impl;  // defined in simulation.cpp

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace servosim::host
