// The simulated world: a Bullet world holding the scene's bodies and the
// free-flying cameras (kinematic bodies), with scripted body motion and ray
// casts. One World per run: it owns all the mutable physical state.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "servosim/math/types.hpp"
#include "servosim/scene/scene.hpp"

namespace servosim::world {

struct RayHit {
  double distance = 0.0;
  Vector3 normal = Vector3::Zero();
};

class World {
 public:
  explicit World(const scene::Scene& scene);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Index of a frame (a body or a camera) by name; -1 when unknown. Frame
  // indices are stable for the life of the world: look them up once.
  int frame_index(const std::string& name) const;
  const std::string& frame_name(int index) const;
  int frame_count() const;

  // Pose of a frame in the world now, or with the cameras at their desired
  // poses (all other frames as they are now). A camera's desired pose given
  // relative to a body (relative_to) stays relative to it when the body moves;
  // a mounted camera follows its carrier in both.
  const Pose& wMf(int frame) const;
  const Pose& wMf_desired(int frame) const;

  // Moves a free camera (a kinematic body) to a new world pose; the cameras it
  // carries follow. Throws std::logic_error for a body or a mounted camera.
  void set_camera_pose(int frame, const Pose& wMc);

  // Advances the world by dt: scripted bodies move by the exact integral of
  // their constant velocity, in world axes about the body's own origin
  // (docs/notation.md, "Scripted body motion"): w_t_b += linear dt,
  // wRb <- exp([angular]x dt) wRb.
  void step(double dt);
  double time() const { return time_; }

  // First hit of a ray, world frame; nothing within max_distance -> nullopt.
  std::optional<RayHit> cast_ray(const Vector3& origin, const Vector3& direction, double max_distance) const;

 private:
  struct Frame;
  struct Bullet;
  void sync_to_bullet(int frame);
  void update_dependents();

  std::vector<Frame> frames_;
  std::unique_ptr<Bullet> bullet_;
  double physics_step_ = 0.001;
  double time_ = 0.0;
};

}  // namespace servosim::world
