#include "run_outputs.hpp"

#include <filesystem>
#include <iostream>

#include "servosim/output/plots.hpp"

namespace servosim::cli {

namespace {

output::PlotSpec plot_spec(const host::Simulation& sim) {
  const scene::Scene& scene = sim.scene();
  const host::RunResult& result = sim.result();
  output::PlotSpec spec;
  spec.title = scene.name;
  const scene::Camera& cam = scene.cameras.front();
  // One image view per camera and units, as the sensors declared their rows.
  for (const host::CameraImagePoints& declared : result.image_points) {
    const scene::Camera* c = declared.camera.empty() ? &cam : scene.find_camera(declared.camera);
    output::ImageView view;
    view.camera = c ? c->name : declared.camera;
    int label = 1;
    for (const auto& [x, y] : declared.points)
      view.points.push_back(output::image_point_from_features(std::to_string(label++), x, y));
    view.units = declared.pixels ? output::ImageUnits::pixels : output::ImageUnits::normalized;
    if (c) {
      const scene::CameraIntrinsics& K = c->model_intrinsics;
      if (declared.pixels)
        view.area = output::ImageArea{0.0, double(K.width), 0.0, double(K.height)};
      else
        view.area = output::ImageArea{-K.cx / K.fx, (K.width - K.cx) / K.fx, -K.cy / K.fy, (K.height - K.cy) / K.fy};
    }
    if (!view.points.empty()) spec.image_views.push_back(std::move(view));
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
    const output::PlotResult plots = output::write_plots(result.log, plot_spec(sim), dir);
    for (const auto& p : plots.written) written.push_back(p);
    // A plot that fails does not change the run's verdict.
    for (const auto& f : plots.failures) std::cerr << "servosim: warning: " << f.message << "\n";
    for (const auto& w : plots.warnings) std::cerr << "servosim: warning: " << w.message << "\n";
  }
  return written;
}

}  // namespace servosim::cli
