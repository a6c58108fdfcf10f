// Stage 6 of a control iteration (docs/design.md): the scene's stop
// conditions, checked in this order after the control:
//   converged      |e| < stop.error_norm (with stop.at_convergence: false the
//                  run goes on, and is judged converged at its limit if |e|
//                  stayed below the threshold);
//   local_minimum  |v| < kKernelRatio lambda |e| for kKernelStreak iterations:
//                  e in Ker C with s != s* [6.80], [6.85];
// and after the motion:
//   max_iterations / max_time, time being iteration x control period.
// (singular_task and plugin_error come from the controller's status;
// feature_lost and plugin_error from the sensors.)
#pragma once

#include <cstdint>
#include <optional>

#include "servosim/host/sensor_stack.hpp"
#include "servosim/scene/scene.hpp"

namespace servosim::host {

class StopRules {
 public:
  static constexpr double kKernelRatio = 1e-6;
  static constexpr int kKernelStreak = 5;

  StopRules(const scene::Stop& stop, double control_period) : stop_(stop), period_(control_period) {}

  // After the control of `iteration`: converged or a local minimum.
  std::optional<StopRequest> after_control(int64_t iteration, double error_norm, double v_norm, double lambda);
  // After the motion, when `iterations` have run: the iteration and time limits.
  std::optional<StopRequest> after_motion(int64_t iterations);

 private:
  scene::Stop stop_;
  double period_;
  int kernel_streak_ = 0;
  int64_t converged_since_ = -1;  // first iteration of the current streak with |e| < stop.error_norm
};

}  // namespace servosim::host
