// Writing a finished run to its output directory: log.csv, summary.json and
// the plots the scene asks for.
#pragma once

#include <string>
#include <vector>

#include "servosim/host/simulation.hpp"

namespace servosim::cli {

// Returns the paths written.
std::vector<std::string> write_run_outputs(const host::Simulation& sim, const std::string& dir);

}  // namespace servosim::cli
