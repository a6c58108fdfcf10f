#include "run_outputs.hpp"

#include <filesystem>

#include "servosim/output/plots.hpp"

namespace servosim::cli {

namespace {

output::PlotSpec plot_spec(const host::Simulation& sim) {
  const scene::Scene& scene = sim.scene();
  const host::RunResult& result = sim.result();
  output::PlotSpec spec;
  spec.title = scene.name;
  int label = 1;
  for (const auto& [x, y] : result.image_point_features)
    spec.image_points.push_back(output::image_point_from_features(std::to_string(label++), x, y));
  // The image points are pixels when the sensor named them xp/yp.
  spec.image_pixels = !result.image_point_features.empty() &&
                      result.image_point_features.front().first.find("_xp") != std::string::npos;
  const scene::Camera& cam = scene.cameras.front();
  const scene::CameraIntrinsics& K = cam.model_intrinsics;
  if (spec.image_pixels) {
    spec.image_area = output::ImageArea{0.0, double(K.width), 0.0, double(K.height)};
  } else {
    spec.image_area = output::ImageArea{-K.cx / K.fx, (K.width - K.cx) / K.fx, -K.cy / K.fy, (K.height - K.cy) / K.fy};
  }
  // The camera trajectory in the desired camera frame, as the chapter draws it.
  spec.wMr = cam.wMc_desired;
  spec.frame_name = "c*";
  return spec;
}

}  // namespace

std::vector<std::string> write_run_outputs(const host::Simulation& sim, const std::string& dir) {
  std::filesystem::create_directories(dir);
  const host::RunResult& result = sim.result();
  const scene::Scene& scene = sim.scene();
  std::vector<std::string> written;
  if (scene.output.log) {
    result.log.write_csv(dir + "/log.csv");
    written.push_back(dir + "/log.csv");
  }
  output::write_summary_json(result.summary, dir + "/summary.json");
  written.push_back(dir + "/summary.json");
  if (scene.output.plots && result.log.num_rows() > 0) {
    for (const auto& p : output::write_plots(result.log, plot_spec(sim), dir)) written.push_back(p);
  }
  return written;
}

}  // namespace servosim::cli
