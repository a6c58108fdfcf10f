// One servo run: the per-run state — a World, the plant, the sensor and
// controller plugin instances, the log — over a shared, immutable Model, and
// the loop of docs/design.md "One control iteration". Several Simulations of
// one Model can run at once, each in its own thread.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "servosim/host/model.hpp"
#include "servosim/host/run_result.hpp"
#include "servosim/math/types.hpp"
#include "servosim/scene/scene.hpp"

namespace servosim::output {
class LogStream;
}

namespace servosim::host {

struct JacobianOptions;
class CameraImages;
struct JacobianReport;

class Simulation {
 public:
  // Creates the run's state from the model: the world, the plugin instances
  // (throws SetupError when one refuses the scene), s* at the desired pose.
  explicit Simulation(std::shared_ptr<const Model> model);
  // The same with a Model built from `scene` and `registry` (one run).
  Simulation(const scene::Scene& scene, const loader::PluginRegistry& registry);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  // One control iteration: measure, stack, control, log, stop checks, then
  // apply the command for one control period. Returns false once stopped.
  bool step();
  // Steps until a stop condition; calls progress(result) now and then. When
  // *interrupt becomes non-zero (a signal handler's flag: the signal number)
  // the run stops at the next iteration boundary with reason "interrupted".
  const RunResult& run(const std::function<void(const RunResult&)>& progress = {},
                       const std::atomic<int>* interrupt = nullptr);
  // Stops the run now (between iterations), reason "interrupted".
  void interrupt_now(const std::string& message);

  // Every logged row also goes to `stream` as it is logged (log.csv written
  // while the run goes); result().log then keeps at most keep_rows rows,
  // evenly spread and the last one (0: all). Call before the first step.
  void stream_rows_to(output::LogStream* stream, std::size_t keep_rows);

  // Called after each iteration is logged and its stop checks made, with the
  // world as it was measured (before the iteration's motion): e.g. to write
  // the cameras' frames. `last`: the run stops at this iteration (a run that
  // stops otherwise, at a measurement or at max_iterations, makes no call
  // with last = true).
  void on_iteration(std::function<void(std::int64_t iteration, bool last)> observer);
  // The cameras' images of this run, rendered on demand (camera_images.hpp).
  CameraImages& camera_images();
  // The last logged row, in result().log.columns() order.
  const std::vector<double>& last_row() const;

  const RunResult& result() const;
  // Stacked primary features of the last iteration.
  const VectorX& s() const;
  const VectorX& s_star() const;
  const Pose& wMc() const;  // pose of the controlled camera
  const scene::Scene& scene() const;
  const Model& model() const;

  struct Impl;  // defined in src/simulation_impl.hpp (not installed)

 private:
  // Works on the run's state (the plant, the sensor slots): jacobian_check.hpp.
  friend JacobianReport check_jacobians(Simulation& sim, const JacobianOptions& options);
  friend struct AnalysisAccess;  // analysis.cpp: the task at chosen configurations (analysis.hpp)

  std::unique_ptr<Impl> impl_;
};

}  // namespace servosim::host
