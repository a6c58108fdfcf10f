// What a run produced: the per-iteration log and the final verdict.
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "servosim/output/run_log.hpp"
#include "servosim/output/summary.hpp"

namespace servosim::host {

// The image points and lines of one camera among the primary features, as
// the sensors declared them (servosim_feature_info), for frames and the
// image-trajectory plot.
struct CameraImageFeatures {
  std::string camera;
  bool pixels = false;  // the coordinates' units: pixels, else normalized
  // (x, y) feature names: log columns s_<x>, s_<y> and sstar_<x>, sstar_<y>.
  std::vector<std::pair<std::string, std::string>> points;
  // (rho, theta) feature names of lines x cos(theta) + y sin(theta) = rho [6.27].
  std::vector<std::pair<std::string, std::string>> lines;
};

struct RunResult {
  output::RunLog log;
  output::Summary summary;
  bool finished = false;
  // Warnings and errors the plugins logged through the host (at most 1000;
  // the rest are counted in dropped_messages).
  std::vector<std::string> messages;
  std::size_t dropped_messages = 0;
  // Per camera and units, in the order the sensors first name them.
  std::vector<CameraImageFeatures> image_features;
  // The joints of the arm that carries the camera (none for the free-flying
  // camera), with their position limits: the log's q_<name> columns.
  struct Joint {
    std::string name;
    double lower = 0.0, upper = 0.0;
  };
  std::vector<Joint> joints;
};

}  // namespace servosim::host
