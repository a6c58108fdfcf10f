#include "servosim/scene/scene.hpp"

#include <cmath>

#include "echo.hpp"

namespace servosim::scene {

std::string SourceMark::str() const {
  // A path is shown whole (it is what a user looks for), escaped only.
  std::string out = file.empty() ? std::string("<scene>") : detail::printable(file, std::string::npos);
  if (line > 0) out += ":" + std::to_string(line) + ":" + std::to_string(column);
  return out;
}

bool Robot::has_kinematic_error() const {
  if (length_scale != 1.0) return true;
  for (const double o : joint_offsets)
    if (o != 0.0) return true;
  return false;
}

long Timing::physics_steps_per_control() const { return std::lround(control_period / physics_step); }

double Gain::at(double error_norm) const {
  if (!adaptive) return constant;
  const double span = l0 - linf;
  if (!(span > 0.0)) return linf;  // degenerate: the loader refuses l0 <= linf
  return span * std::exp(-slope0 * error_norm / span) + linf;
}

namespace {

template <typename T>
const T* find_named(const std::vector<T>& items, const std::string& name) {
  for (const T& item : items)
    if (item.name == name) return &item;
  return nullptr;
}

}  // namespace

const Body* Scene::find_body(const std::string& name) const { return find_named(bodies, name); }
const Robot* Scene::find_robot(const std::string& name) const { return find_named(robots, name); }
const Target* Scene::find_target(const std::string& name) const { return find_named(targets, name); }
const Camera* Scene::find_camera(const std::string& name) const { return find_named(cameras, name); }
const Frame* Scene::find_frame(const std::string& name) const { return find_named(frames, name); }
const Sensor* Scene::find_sensor(const std::string& name) const { return find_named(sensors, name); }

}  // namespace servosim::scene
