#include "run_frames.hpp"

#include <cmath>
#include <map>

#include "output_dir.hpp"
#include "servosim/host/camera_images.hpp"
#include "servosim/output/log_columns.hpp"

namespace servosim::cli {

RunFrames::RunFrames(host::Simulation& sim, const std::string& run_dir, const output::FrameOptions& options)
    : sim_(sim), writer_(run_dir, options), active_(options.every > 0 || options.video) {
  if (!active_) return;
  try {
    host::thread_renderer();
  } catch (const render::RenderError& e) {
    throw OutputError(std::string("--frames / --video: ") + e.what());
  }
  // Each camera's image points and lines, as the sensors declared them.
  const scene::Scene& scene = sim.scene();
  std::map<std::string, std::size_t> column;
  const auto& columns = sim.result().log.columns();
  for (std::size_t i = 0; i < columns.size(); ++i) column[columns[i].name] = i;
  points_.resize(scene.cameras.size());
  lines_.resize(scene.cameras.size());
  const auto feature = [&](const std::string& x, const std::string& y, bool pixels) {
    return Feature{column.at(output::columns::s(x)), column.at(output::columns::s(y)),
                   column.at(output::columns::s_star(x)), column.at(output::columns::s_star(y)), pixels};
  };
  for (const host::CameraImageFeatures& declared : sim.result().image_features) {
    const scene::Camera* camera = declared.camera.empty() ? &scene.cameras.front() : scene.find_camera(declared.camera);
    if (camera == nullptr) continue;
    const auto c = static_cast<std::size_t>(camera - scene.cameras.data());
    for (const auto& [x, y] : declared.points) points_[c].push_back(feature(x, y, declared.pixels));
    for (const auto& [rho, theta] : declared.lines) lines_[c].push_back(feature(rho, theta, declared.pixels));
  }
}

output::CameraOverlay RunFrames::overlay(std::size_t camera) const {
  // Features as the controller's model reads them, drawn where that model sees them.
  const scene::CameraIntrinsics& K = sim_.scene().cameras[camera].model_intrinsics;
  const output::OverlayCamera model{K.fx, K.fy, K.cx, K.cy, K.width, K.height, K.distortion};
  const std::vector<double>& row = sim_.last_row();
  output::CameraOverlay o;
  for (const Feature& p : points_[camera]) {
    o.measured.push_back(output::overlay_point(row[p.x], row[p.y], p.pixels, model));
    o.desired.push_back(output::overlay_point(row[p.x_star], row[p.y_star], p.pixels, model));
  }
  for (const Feature& l : lines_[camera]) {
    o.measured_lines.push_back(output::overlay_line(row[l.x], row[l.y], l.pixels, model));
    o.desired_lines.push_back(output::overlay_line(row[l.x_star], row[l.y_star], l.pixels, model));
  }
  return o;
}

void RunFrames::add(std::int64_t iteration, bool last) {
  if (!active_ || failed_) return;
  try {
    const bool render = writer_.wants_frame(iteration, last);
    for (std::size_t c = 0; c < sim_.scene().cameras.size(); ++c) {
      const render::Frame* frame = render ? &sim_.camera_images().frame(c, host::Configuration::Current) : nullptr;
      writer_.add(sim_.scene().cameras[c].name, iteration, overlay(c), frame, last);
    }
    last_iteration_ = iteration;
    last_written_ = last;
  } catch (const std::exception& e) {  // our words from the writer or the renderer; the run goes on
    failed_ = true;
    warnings_.push_back(std::string("frames are no longer written: ") + e.what());
  }
}

void RunFrames::observe(std::int64_t iteration, bool last) { add(iteration, last); }

std::vector<std::string> RunFrames::finish() {
  if (active_ && !last_written_ && sim_.result().log.rows_offered() > 0) add(last_iteration_ + 1, true);
  try {
    return writer_.finish();
  } catch (const std::exception& e) {
    warnings_.push_back(e.what());
    return {};
  }
}

}  // namespace servosim::cli
