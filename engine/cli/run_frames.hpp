// The frames of `servosim run --frames / --depth-frames / --video`: every
// camera rendered at the iterations the FrameWriter asks for (the images the
// sensors rendered in that iteration are reused), with the image points and
// lines of s and s* drawn over them (docs/outputs.md, "Frames and videos").
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "servosim/host/simulation.hpp"
#include "servosim/output/frames.hpp"

namespace servosim::cli {

class RunFrames {
 public:
  // Throws OutputError (exit 2) when frames are asked for and EGL cannot
  // start, saying why.
  RunFrames(host::Simulation& sim, const std::string& run_dir, const output::FrameOptions& options);
  // Whether any frame is asked for.
  bool active() const { return active_; }
  // For Simulation::on_iteration.
  void observe(std::int64_t iteration, bool last);
  // After the run: the final frame (the world as the run left it) when the
  // run stopped without a last iteration (a feature lost, max_iterations,
  // an interruption), then the videos closed. The files written.
  std::vector<std::string> finish();
  // Why frames stopped being written (a render or a write failed); the run
  // itself goes on.
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  struct Feature {  // the log columns of an image point's (x, y) or an image line's (rho, theta), and their units
    std::size_t x = 0, y = 0, x_star = 0, y_star = 0;
    bool pixels = false;
  };
  void add(std::int64_t iteration, bool last);
  output::CameraOverlay overlay(std::size_t camera) const;

  host::Simulation& sim_;
  output::FrameWriter writer_;
  bool active_ = false;
  bool failed_ = false;
  bool last_written_ = false;
  std::int64_t last_iteration_ = -1;
  std::vector<std::vector<Feature>> points_;  // per scene camera
  std::vector<std::vector<Feature>> lines_;   // per scene camera
  std::vector<std::string> warnings_;
};

}  // namespace servosim::cli
