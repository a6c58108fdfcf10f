// The cameras' images of one run, rendered when first asked for (the
// camera_image service of ABI 2.3, the frames a run writes) and kept while
// the world does not move: one render per camera, configuration and
// iteration at most, and none at all in a run that asks for no pixel.
//
// The renderer is the calling thread's: one EGL context per thread (contexts
// are thread-affine), created on the first render of the thread and reused
// by every later run on it (a sweep's worker renders its runs with one
// context).
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "servosim/host/scene_view.hpp"
#include "servosim/math/types.hpp"
#include "servosim/render/image.hpp"
#include "servosim/render/renderer.hpp"
#include "servosim/scene/scene.hpp"

namespace servosim::world {
class World;
}

namespace servosim::host {

// The calling thread's renderer, created on first use. Throws
// render::RenderError saying why when EGL cannot start (and again, with the
// same reason, at every later call on that thread, without retrying).
render::Renderer& thread_renderer();

class CameraImages {
 public:
  CameraImages(const scene::Scene& scene, const world::World& world);

  // The images of scene.cameras[camera] at `at`: rendered now unless the
  // world is as it was at the last render of that camera and configuration.
  // Throws render::RenderError.
  const render::Frame& frame(std::size_t camera, Configuration at);
  // The camera's pose of that frame.
  const Pose& wMc(std::size_t camera, Configuration at) const;
  // Renders done so far (for the benchmarks and the summary).
  long renders() const { return renders_; }

 private:
  struct Cached {
    bool valid = false;
    std::vector<Pose> poses;  // every frame's pose when it was rendered
    render::Frame frame;
    Pose wMc = Pose::Identity();
  };
  bool unchanged(const Cached& c, Configuration at) const;

  const scene::Scene& scene_;
  const world::World& world_;
  std::optional<Textures> textures_;  // decoded at the first render
  std::vector<std::array<Cached, 2>> cache_;  // per camera: current, desired
  long renders_ = 0;
};

}  // namespace servosim::host
