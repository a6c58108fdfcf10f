// `servosim sweep`: the samples of a sweep file (servosim/scene/sweep.hpp),
// each a full run through the same Simulation as `servosim run`, on one
// Model per base scene (meshes read and libraries opened once, docs/design.md
// "The model and the runs"), on all cores. A sample is decided by the sweep's seed
// and its index alone, so results do not depend on how many workers, ranks
// or shards ran them (docs/sweeps.md).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "servosim/host/model.hpp"
#include "servosim/output/sweep_results.hpp"
#include "servosim/scene/sweep.hpp"

namespace servosim::host {

// One sample's varied values (their defaults where the sweep does not vary them).
struct SweepSample {
  std::size_t index = 0;  // in the whole sweep: scene * draws_per_scene + draw
  std::size_t scene = 0;  // into Sweep::scenes
  std::size_t draw = 0;   // grid point * samples + random draw: the same values on every scene
  std::vector<std::size_t> params;  // per Sweep::params: the index of its value
  double angle_deg = 0.0;
  Vector3 axis = Vector3::UnitZ();
  Vector3 translation = Vector3::Zero();
  double gain = 0.0;
  double gain_l0 = 0.0, gain_linf = 0.0, gain_slope0 = 0.0;  // adaptive_gain
  double focal_scale = 1.0, principal_offset_px = 0.0;
  double hand_eye_angle_deg = 0.0;
  Vector3 hand_eye_axis = Vector3::UnitZ();
  Vector3 hand_eye_translation = Vector3::Zero();
  double link_length_scale = 1.0;
  std::vector<double> joint_offset_deg;  // per joint of the controlled arm (joint_offset_deg varied)
  std::uint64_t seed = 0;  // the scene seed of the run
};

class SweepRunner {
 public:
  // Loads every base scene and builds its Model (SceneError, SetupError in
  // the scenes' words); refuses, at the sweep file's key, a variation a
  // scene cannot take (an initial pose for a fixed camera, a hand-eye error
  // without an arm, a parameter its plugin does not declare or a value it
  // refuses).
  SweepRunner(scene::Sweep sweep, const std::vector<std::string>& plugin_dirs = {});
  ~SweepRunner();

  const scene::Sweep& sweep() const { return sweep_; }
  std::size_t size() const;             // samples in the whole sweep
  std::size_t draws_per_scene() const;  // grid points x samples
  // results.csv's parameter columns ("controller.combination", ...) and
  // varied columns ("angle_deg", "axis_x", ...), in order.
  const std::vector<std::string>& param_columns() const { return param_columns_; }
  const std::vector<std::string>& varied_columns() const { return columns_; }

  SweepSample sample(std::size_t index) const;
  // The sample's scene: its base scene with the sample's values.
  scene::Scene scene_of(const SweepSample& sample) const;
  // Runs one sample to its stop (thread-safe: each call its own run). When
  // *interrupt becomes non-zero the run stops at its next iteration, outcome
  // "interrupted". A start the arm cannot reach is outcome "unreachable"; a
  // variant a plugin refuses, "setup_error"; a run that stops unconverged
  // with a joint held at its limit, "joint_limit".
  output::SweepRow run(std::size_t index, const std::atomic<int>* interrupt = nullptr) const;

 private:
  std::vector<double> varied_values(const SweepSample& sample) const;

  scene::Sweep sweep_;
  std::vector<std::shared_ptr<const Model>> models_;  // per base scene
  std::vector<Vector3> rotation_centre_;               // per base scene: about's point, desired camera frame
  std::vector<int> robot_;                              // per base scene: the arm the controller moves, or -1
  std::vector<bool> revolute_;                          // the controlled arm's joints: revolute (joint offsets)
  std::vector<std::string> param_columns_, columns_;
};

// Runs `indices` on `workers` threads (0: every core), the rows in the
// order of `indices`. `progress(done, total)` is called from the workers,
// one at a time, after each sample. Once *interrupt is non-zero no sample
// starts, the running ones stop ("interrupted"), and the rows of the samples
// that ran come back (fewer than indices.size()).
std::vector<output::SweepRow> run_samples(const SweepRunner& runner, const std::vector<std::size_t>& indices,
                                          int workers, const std::function<void(std::size_t, std::size_t)>& progress = {},
                                          const std::atomic<int>* interrupt = nullptr);

}  // namespace servosim::host
