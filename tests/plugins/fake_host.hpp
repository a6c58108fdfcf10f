// A host for tests: the servosim_host services over plain maps. Frame NULL
// and camera NULL name `own_frame` (the ABI's "this instance's own frame").
#pragma once

#include <map>
#include <string>
#include <vector>

#include "servosim/math/types.hpp"
#include "servosim/plugin_abi.h"

namespace servosim::test {

class FakeHost {
 public:
  struct Geometry {
    int32_t kind = SERVOSIM_GEOMETRY_POINTS;
    std::vector<double> xyz;  // 3 per point
    double radius = 0.0;
    std::string body = "world";
  };

  FakeHost() {
    host_.struct_size = sizeof(servosim_host);
    host_.abi_version = SERVOSIM_ABI_VERSION;
    host_.context = this;
    host_.time = [](void* c) { return self(c).time; };
    host_.log = [](void* c, int32_t level, const char* message) {
      self(c).logs.push_back(std::to_string(level) + ":" + (message ? message : "(null)"));
    };
    host_.frame_pose = &frame_pose;
    host_.target_geometry = &target_geometry;
    host_.camera_model = &camera_model;
    host_.cast_ray = &cast_ray;
    frames_current["world"] = Pose::Identity();
    frames_desired["world"] = Pose::Identity();
  }
  FakeHost(const FakeHost&) = delete;
  FakeHost& operator=(const FakeHost&) = delete;

  const servosim_host* get() const { return &host_; }
  servosim_host& raw() { return host_; }

  double time = 0.0;
  std::vector<std::string> logs;
  std::string own_frame = "camera";
  std::map<std::string, Pose> frames_current, frames_desired;
  std::map<std::string, Geometry> targets;
  std::map<std::string, servosim_camera_model> cameras_true, cameras_model;
  double ray_distance = -1.0;  // < 0: nothing is hit

 private:
  static FakeHost& self(void* c) { return *static_cast<FakeHost*>(c); }

  static servosim_status frame_pose(void* c, const char* frame, int32_t at, double out[12]) {
    FakeHost& h = self(c);
    const std::string name = frame ? frame : h.own_frame;
    const auto& frames = at == SERVOSIM_AT_DESIRED ? h.frames_desired : h.frames_current;
    const auto it = frames.find(name);
    if (it == frames.end()) return SERVOSIM_ERROR;
    for (int r = 0; r < 3; ++r) {
      for (int col = 0; col < 3; ++col) out[4 * r + col] = it->second.linear()(r, col);
      out[4 * r + 3] = it->second.translation()(r);
    }
    return SERVOSIM_OK;
  }

  static servosim_status target_geometry(void* c, const char* target, servosim_geometry* out) {
    FakeHost& h = self(c);
    const auto it = target ? h.targets.find(target) : h.targets.end();
    if (it == h.targets.end()) return SERVOSIM_ERROR;
    const Geometry& g = it->second;
    out->kind = g.kind;
    const int32_t points = static_cast<int32_t>(g.xyz.size() / 3);
    out->count = g.kind == SERVOSIM_GEOMETRY_SEGMENTS ? points / 2 : points;
    out->xyz = g.xyz.data();
    out->radius = g.radius;
    out->body = g.body.c_str();
    return SERVOSIM_OK;
  }

  static servosim_status camera_model(void* c, const char* camera, int32_t truth, servosim_camera_model* out) {
    FakeHost& h = self(c);
    const std::string name = camera ? camera : h.own_frame;
    const auto& cameras = truth ? h.cameras_true : h.cameras_model;
    const auto it = cameras.find(name);
    if (it == cameras.end()) return SERVOSIM_ERROR;
    *out = it->second;
    return SERVOSIM_OK;
  }

  static servosim_status cast_ray(void* c, const double origin[3], const double direction[3], double max_distance,
                                  double* out_distance, double out_normal[3]) {
    FakeHost& h = self(c);
    (void)origin;
    if (h.ray_distance < 0.0 || h.ray_distance > max_distance) return SERVOSIM_FEATURE_LOST;
    *out_distance = h.ray_distance;
    if (out_normal)
      for (int i = 0; i < 3; ++i) out_normal[i] = -direction[i];
    return SERVOSIM_OK;
  }

  servosim_host host_{};
};

}  // namespace servosim::test
