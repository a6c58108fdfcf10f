#include "servosim/host/stop_rules.hpp"

#include <sstream>
#include <string>

namespace servosim::host {

std::optional<StopRequest> StopRules::after_control(int64_t iteration, double error_norm, double v_norm,
                                                    double lambda) {
  if (error_norm < stop_.error_norm) {
    if (stop_.at_convergence) return StopRequest{"converged", ""};
    if (converged_since_ < 0) converged_since_ = iteration;
  } else {
    converged_since_ = -1;
  }
  kernel_streak_ = v_norm < kKernelRatio * lambda * error_norm ? kernel_streak_ + 1 : 0;
  if (kernel_streak_ >= kKernelStreak) {
    std::ostringstream os;
    os << "local minimum: |v| = " << v_norm << " vanishes while |s - s*| = " << error_norm << " (s - s* in Ker C)";
    return StopRequest{"local_minimum", os.str()};
  }
  return std::nullopt;
}

std::optional<StopRequest> StopRules::after_motion(int64_t iterations) {
  const bool out_of_iterations = iterations >= stop_.max_iterations;
  const double time = static_cast<double>(iterations) * period_;
  if (!out_of_iterations && !(time >= stop_.max_time)) return std::nullopt;
  const std::string limit = out_of_iterations ? std::to_string(stop_.max_iterations) + " iterations"
                                              : "the maximum time";
  if (converged_since_ >= 0) {  // at_convergence: false, and |e| stayed below the threshold
    std::ostringstream os;
    os << "ran for " << limit << "; |s - s*| < " << stop_.error_norm << " since iteration " << converged_since_;
    return StopRequest{"converged", os.str()};
  }
  return StopRequest{out_of_iterations ? "max_iterations" : "max_time", "no convergence within " + limit};
}

}  // namespace servosim::host
