#include "run_frames.hpp"

#include <cmath>
#include <map>

#include "output_dir.hpp"
#include "servosim/host/camera_images.hpp"
#include "servosim/output/log_columns.hpp"
#include "servosim/render/distortion.hpp"

namespace servosim::cli {

RunFrames::RunFrames(host::Simulation& sim, const std::string& run_dir, const output::FrameOptions& options)
    : sim_(sim), writer_(run_dir, options), active_(options.every > 0 || options.video) {
  if (!active_) return;
  try {
    host::thread_renderer();
  } catch (const render::RenderError& e) {
    throw OutputError(std::string("--frames / --video: ") + e.what());
  }
  // Each camera's image points, as the sensors declared them.
  const scene::Scene& scene = sim.scene();
  std::map<std::string, std::size_t> column;
  const auto& columns = sim.result().log.columns();
  for (std::size_t i = 0; i < columns.size(); ++i) column[columns[i].name] = i;
  points_.resize(scene.cameras.size());
  for (const host::CameraImagePoints& declared : sim.result().image_points) {
    const scene::Camera* camera = declared.camera.empty() ? &scene.cameras.front() : scene.find_camera(declared.camera);
    if (camera == nullptr) continue;
    auto& points = points_[static_cast<std::size_t>(camera - scene.cameras.data())];
    for (const auto& [x, y] : declared.points)
      points.push_back({column.at(output::columns::s(x)), column.at(output::columns::s(y)),
                        column.at(output::columns::s_star(x)), column.at(output::columns::s_star(y)),
                        declared.pixels});
  }
}

output::CameraOverlay RunFrames::overlay(std::size_t camera) const {
  // Points as the controller's model reads them, drawn back where that model
  // sees them: its distortion and intrinsics [6.17] (the measured pixel
  // itself when the model is the truth).
  const scene::CameraIntrinsics& K = sim_.scene().cameras[camera].model_intrinsics;
  const std::vector<double>& row = sim_.last_row();
  const auto to_pixel = [&](double x, double y, bool pixels) {
    output::OverlayPoint p;
    p.valid = std::isfinite(x) && std::isfinite(y);
    if (!p.valid) return p;
    if (pixels) {  // undistorted model pixels: back to normalized first
      x = (x - K.cx) / K.fx;
      y = (y - K.cy) / K.fy;
    }
    const Eigen::Vector2d d = render::distort(Eigen::Vector2d(x, y), K.distortion);
    p.u = K.cx + K.fx * d.x();
    p.v = K.cy + K.fy * d.y();
    return p;
  };
  output::CameraOverlay o;
  for (const Point& p : points_[camera]) {
    o.measured.push_back(to_pixel(row[p.x], row[p.y], p.pixels));
    o.desired.push_back(to_pixel(row[p.x_star], row[p.y_star], p.pixels));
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
