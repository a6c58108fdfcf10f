// Writing a finished run into its output directory: log.csv (streamed during
// the run, closed here), summary.json (atomically) and the plots the scene
// asks for (each atomically; a plot that cannot be drawn is a warning).
#pragma once

#include <string>
#include <vector>

#include "output_dir.hpp"
#include "servosim/host/simulation.hpp"
#include "servosim/output/file_io.hpp"

namespace servosim::cli {

struct WrittenOutputs {
  std::vector<std::string> written;   // paths
  std::vector<std::string> errors;    // an output that could not be written: the exit code says so
  std::vector<std::string> warnings;  // a plot that could not be drawn: the verdict stands
};

// `stream`: the run's log.csv, or nullptr when the scene writes none.
WrittenOutputs write_run_outputs(const host::Simulation& sim, const OutputDir& dir, output::LogStream* stream);

}  // namespace servosim::cli
