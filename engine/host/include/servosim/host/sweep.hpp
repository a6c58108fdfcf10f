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

// One sample's varied values (NaN where the sweep does not vary it).
struct SweepSample {
  std::size_t index = 0;  // in the whole sweep: scene * draws_per_scene + draw
  std::size_t scene = 0;  // into Sweep::scenes
  std::size_t draw = 0;   // grid point * samples + random draw: the same values on every scene
  double angle_deg = 0.0;
  Vector3 axis = Vector3::UnitZ();
  Vector3 translation = Vector3::Zero();
  double gain = 0.0, focal_scale = 1.0, principal_offset_px = 0.0;
  std::uint64_t seed = 0;  // the scene seed of the run
};

class SweepRunner {
 public:
  // Loads every base scene and builds its Model (SceneError, SetupError in
  // the scenes' words); refuses, at the sweep file's key, a variation a
  // scene cannot take (an initial pose for a camera that rides a robot).
  SweepRunner(scene::Sweep sweep, const std::vector<std::string>& plugin_dirs = {});
  ~SweepRunner();

  const scene::Sweep& sweep() const { return sweep_; }
  std::size_t size() const;             // samples in the whole sweep
  std::size_t draws_per_scene() const;  // grid points x samples
  // results.csv's varied columns, in order ("angle_deg", "axis_x", ...).
  const std::vector<std::string>& varied_columns() const { return columns_; }

  SweepSample sample(std::size_t index) const;
  // The sample's scene: its base scene with the sample's values.
  scene::Scene scene_of(const SweepSample& sample) const;
  // Runs one sample to its stop (thread-safe: each call its own run). When
  // *interrupt becomes non-zero the run stops at its next iteration, outcome
  // "interrupted".
  output::SweepRow run(std::size_t index, const std::atomic<int>* interrupt = nullptr) const;

 private:
  std::vector<double> varied_values(const SweepSample& sample) const;

  scene::Sweep sweep_;
  std::vector<std::shared_ptr<const Model>> models_;  // per base scene
  std::vector<Vector3> rotation_centre_;               // per base scene: about's point, desired camera frame
  std::vector<std::string> columns_;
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
