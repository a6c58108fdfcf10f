// What a run produced: the per-iteration log and the final verdict.
#pragma once

#include <string>
#include <vector>

#include "servosim/output/run_log.hpp"
#include "servosim/output/summary.hpp"

namespace servosim::host {

struct RunResult {
  output::RunLog log;
  output::Summary summary;
  bool finished = false;
  // Warnings and errors the plugins logged through the host.
  std::vector<std::string> messages;
  // Feature names (x, y) of the image points among the features, for the
  // image-trajectory plot.
  std::vector<std::pair<std::string, std::string>> image_point_features;
};

}  // namespace servosim::host
