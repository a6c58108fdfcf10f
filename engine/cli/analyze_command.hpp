// servosim analyze SCENE [--at x,y,z] [--along LOG] [--json FILE]: the task
// at the initial and the desired configuration (and along a run's log), as
// host/analysis.hpp analyses it; docs/analyze.md.
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace servosim::cli {

struct AnalyzeOptions {
  std::string scene;
  std::vector<std::string> plugin_path;
  std::string at;     // "x,y,z"; "" for the default point
  std::string along;  // a run's log.csv; "" for none
  std::string json;   // where to write the JSON; "" for none
};

// Registers the `analyze` subcommand of `app`, its options into `opt`.
CLI::App* add_analyze_command(CLI::App& app, AnalyzeOptions& opt);

// Runs it. Exit codes: 0 done, 2 bad input (a scene or a setup error
// propagates to main's handlers as for `check`), 4 the JSON could not be written.
int analyze_command(const AnalyzeOptions& opt);

}  // namespace servosim::cli
