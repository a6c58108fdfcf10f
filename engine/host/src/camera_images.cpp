#include "servosim/host/camera_images.hpp"

#include "servosim/world/world.hpp"

namespace servosim::host {

render::Renderer& thread_renderer() {
  thread_local std::unique_ptr<render::Renderer> renderer;
  thread_local std::string failure;  // EGL could not start on this thread: why
  if (renderer) return *renderer;
  if (!failure.empty()) throw render::RenderError(failure);
  try {
    renderer = render::make_egl_renderer();
  } catch (const render::RenderError& e) {
    failure = e.what();
    throw;
  }
  return *renderer;
}

CameraImages::CameraImages(const scene::Scene& scene, const world::World& world)
    : scene_(scene), world_(world), cache_(scene.cameras.size()) {}

bool CameraImages::unchanged(const Cached& c, Configuration at) const {
  if (!c.valid || static_cast<int>(c.poses.size()) != world_.frame_count()) return false;
  for (int f = 0; f < world_.frame_count(); ++f) {
    const Pose& now = at == Configuration::Desired ? world_.wMf_desired(f) : world_.wMf(f);
    if (now.matrix() != c.poses[static_cast<std::size_t>(f)].matrix()) return false;  // exactly as rendered
  }
  return true;
}

const render::Frame& CameraImages::frame(std::size_t camera, Configuration at) {
  Cached& c = cache_.at(camera)[at == Configuration::Desired ? 1 : 0];
  if (unchanged(c, at)) return c.frame;
  render::Renderer& renderer = thread_renderer();
  if (!textures_) textures_ = load_textures(scene_);
  c.valid = false;
  c.poses.resize(static_cast<std::size_t>(world_.frame_count()));
  for (int f = 0; f < world_.frame_count(); ++f)
    c.poses[static_cast<std::size_t>(f)] = at == Configuration::Desired ? world_.wMf_desired(f) : world_.wMf(f);
  const scene::Camera& cam = scene_.cameras[camera];
  const int cf = world_.frame_index(cam.name);
  c.wMc = c.poses[static_cast<std::size_t>(cf)];
  render::DrawList list = draw_list(world_, scene_, at, &*textures_);
  list.light.direction = c.wMc.linear().col(2);  // a headlight: what faces the camera is lit
  renderer.render(list, pinhole(cam, c.wMc), c.frame);
  c.valid = true;
  ++renders_;
  return c.frame;
}

const Pose& CameraImages::wMc(std::size_t camera, Configuration at) const {
  return cache_.at(camera)[at == Configuration::Desired ? 1 : 0].wMc;
}

}  // namespace servosim::host
