// A sweep file (docs/sweeps.md): the base scenes a sweep compares and what
// varies between its samples, read and checked like a scene (SceneError with
// file:line:column and the key). The samples themselves are drawn by
// servosim/host/sweep.hpp.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "servosim/math/types.hpp"
#include "servosim/scene/scene.hpp"

namespace servosim::scene {

// One varied number:
//   0.5                 fixed
//   {uniform: [a, b]}   drawn uniformly in [a, b] for each random draw
//   {grid: [a, b, n]}   n values evenly from a to b (both included): a grid axis
//   {values: [...]}     these values: a grid axis
struct Varied {
  enum class Kind { Fixed, Uniform, Grid };
  Kind kind = Kind::Fixed;
  double low = 0.0, high = 0.0;  // Fixed: low; Uniform: [low, high]
  std::vector<double> values;    // Grid: the axis's values, in order
  SourceMark mark;

  bool random() const { return kind == Kind::Uniform; }
  bool grid() const { return kind == Kind::Grid; }
};

// A rigid displacement that varies: the rotation R(axis, angle), then the
// translation t (an initial pose relative to the desired one, a hand-eye error).
struct VariedDisplacement {
  bool random_axis = false;         // axis: random (uniform on the sphere)
  Vector3 axis = Vector3::UnitZ();  // unit
  Varied angle_deg;                 // about the axis
  Varied translation[3];            // m
  SourceMark mark;
};

// A plugin parameter that varies: `<owner>.<key>: {values: [...]}`, one of
// these texts per grid point (a grid axis), given to the plugin as the
// scene's own value would be.
struct VariedParam {
  std::string owner;  // "controller" or a sensor's name
  std::string key;
  std::vector<std::string> values;  // the scalars as written
  std::vector<SourceMark> marks;
  SourceMark mark;  // of the key
  std::string column() const { return owner + "." + key; }
};

// The adaptive gain lambda(|e|) = (l0 - linf) exp(-slope0 |e| / (l0 - linf)) + linf.
struct VariedAdaptiveGain {
  Varied l0, linf, slope0;
  SourceMark mark;
};

struct Sweep {
  std::string file;  // as given to load_sweep
  std::string name;  // default: the file's stem
  std::uint64_t seed = 1;
  // The base scenes (absolute paths), e.g. one per control law: every
  // sample is run on each of them, with the same varied values.
  std::vector<std::string> scenes;
  std::vector<SourceMark> scene_marks;
  // Random draws per grid point: needed (>= 1) when something is random.
  long samples = 1;
  SourceMark samples_mark;

  // Plugin parameters (the combination C, a sensor's depth model, ...): the
  // first grid axes, in the file's order.
  std::vector<VariedParam> params;

  // The controlled camera's initial pose relative to its desired one:
  // wMc_initial = wMc_desired c*Mc, c*Mc the rotation R(axis, angle) about
  // the desired camera's centre (about: camera) or about the origin of the
  // first target's body (about: target: the camera orbits the target, which
  // stays in view), then the translation t (in the desired camera's frame).
  // A camera on an arm: the arm's initial q is solved for it.
  struct InitialPose : VariedDisplacement {
    bool given = false;
    bool about_target = false;
  } initial_pose;

  std::optional<Varied> gain;                 // the constant gain lambda (replaces the scene's gain law)
  std::optional<VariedAdaptiveGain> adaptive_gain;  // or the adaptive one
  std::optional<Varied> focal_scale;          // model_intrinsics fx, fy = the true ones times this
  std::optional<Varied> principal_offset_px;  // model_intrinsics cx, cy = the true ones plus this
  // The controller's hand-eye pose of the camera on an arm: model bMc = bMc E,
  // E the displacement (rotation about the axis, in the camera's frame, then
  // the translation).
  std::optional<VariedDisplacement> hand_eye;
  std::optional<Varied> link_length_scale;    // the arm's kinematic model: its link lengths times this
  // Its joints read off by this, in deg (m for a prismatic joint): a draw per
  // joint when uniform, else the same value on every joint.
  std::optional<Varied> joint_offset_deg;
  bool noise_seeds = false;                   // each draw its own scene seed (else the scene's)
  std::optional<long> max_iterations;         // overrides each scene's stop.max_iterations
};

// Reads and checks a sweep file; each scene it names is checked to be a
// readable file (loading them is the host's). Throws SceneError.
Sweep load_sweep(const std::string& path);
Sweep load_sweep_from_string(const std::string& yaml, const std::string& virtual_path);

}  // namespace servosim::scene
