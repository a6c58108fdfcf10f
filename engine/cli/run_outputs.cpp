#include "run_outputs.hpp"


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
  for (const host::CameraImageFeatures& declared : result.image_features) {
    const scene::Camera* c = declared.camera.empty() ? &cam : scene.find_camera(declared.camera);
    output::ImageView view;
    view.camera = c ? c->name : declared.camera;
    int label = 1;
    for (const auto& [x, y] : declared.points)
      view.points.push_back(output::image_point_from_features(std::to_string(label++), x, y));
    label = 1;
    for (const auto& [rho, theta] : declared.lines)
      view.lines.push_back(output::image_line_from_features(std::to_string(label++), rho, theta));
    view.units = declared.pixels ? output::ImageUnits::pixels : output::ImageUnits::normalized;
    if (c) {
      const scene::CameraIntrinsics& K = c->model_intrinsics;
      if (declared.pixels)
        view.area = output::ImageArea{0.0, double(K.width), 0.0, double(K.height)};
      else
        view.area = output::ImageArea{-K.cx / K.fx, (K.width - K.cx) / K.fx, -K.cy / K.fy, (K.height - K.cy) / K.fy};
    }
    if (!view.points.empty() || (!view.lines.empty() && view.area)) spec.image_views.push_back(std::move(view));
  }
  // The arm's joints, with their limits.
  for (const auto& j : result.joints) spec.arm_joints.push_back({j.name, j.lower, j.upper});
  // The camera trajectory in the desired camera frame, as the chapter draws it.
  spec.wMr = cam.wMc_desired;
  spec.frame_name = "c*";
  return spec;
}

}  // namespace

WrittenOutputs write_run_outputs(const host::Simulation& sim, const OutputDir& dir, output::LogStream* stream) {
  const host::RunResult& result = sim.result();
  const scene::Scene& scene = sim.scene();
  WrittenOutputs out;
  if (stream != nullptr) {
    if (stream->close())
      out.written.push_back(stream->path());
    else
      out.errors.push_back(stream->error());
  }
  try {
    output::write_summary_json(result.summary, dir.file("summary.json"));
    out.written.push_back(dir.file("summary.json"));
  } catch (const std::exception& e) {
    out.errors.push_back(e.what());
  }
  if (scene.output.plots && result.log.num_rows() > 0) {
    try {
      const output::PlotResult plots = output::write_plots(result.log, plot_spec(sim), dir.path());
      for (const auto& p : plots.written) out.written.push_back(p);
      // A plot that cannot be drawn does not change the run's verdict.
      for (const auto& f : plots.failures) out.warnings.push_back(f.message);
      for (const auto& w : plots.warnings) out.warnings.push_back(w.message);
    } catch (const std::exception& e) {
      out.warnings.push_back(std::string("the plots were not drawn: ") + e.what());
    }
  }
  return out;
}

}  // namespace servosim::cli
