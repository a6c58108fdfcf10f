// regulator: the task-function regulator of section 6.3.2, e = C (s - s*)
// [6.59] driven by v = -lambda D (s - s*) - D de/dt_hat [6.64], with C chosen
// by `combination` (servosim/vs/control_law.hpp):
//   current    C = L_hat+                [6.82]-[6.83]
//   desired    C = L*+                   [6.77]-[6.79]
//   mean       C = ((L_hat + L*)/2)+     [6.86]
//   identity   C = I_6, D = L_hat^-1     [6.67] (k = 6 only)
//   transpose  C = L_hat^T               (gradient law)
// D = C except for identity. The gain lambda is the host's (constant or
// adaptive). D goes back to the host, which logs the stability product D L_s
// [6.79], [6.81], with the rank and condition number of the matrix the law is
// built on. That matrix is singular when a singular value is at most 1e-6 of
// the largest (engine/math kDefaultRankTolerance): `singular: stop` (default)
// then stops the run (SERVOSIM_SINGULAR); `singular: damp` uses damped least
// squares, mu = damping x sigma_max, everywhere instead.
//
// feedforward: de/dt_hat from two successive iterations [6.102],
//   de/dt_hat = (e_k - e_{k-1}) / dt - L_mid v_applied,  L_mid = (L_hat_k + L_hat_{k-1}) / 2,
// the mean of L_hat over the period (second-order accurate); zero at the
// first iteration and whenever the iterations are not consecutive.
#include <optional>
#include <stdexcept>
#include <string>

#include "servosim/sdk.hpp"
#include "servosim/vs/control_law.hpp"

namespace servosim::controllers {
namespace {

// Up to 32 features (16 points) the regulator lives on the stack, with no
// allocation in the loop; more features use the dynamic one.
constexpr int kMaxStackRows = 32;

Combination combination_param(const std::string& text) {
  try {
    return parse_combination(text);
  } catch (const std::invalid_argument& e) {
    std::string what = e.what();
    const std::string own = "combination: ";  // parse_combination's prefix, said again below
    if (what.compare(0, own.size(), own) == 0) what.erase(0, own.size());
    throw std::invalid_argument("parameter 'combination' of plugin 'regulator': " + what);
  }
}

class RegulatorController : public sdk::Controller {
 public:
  explicit RegulatorController(const sdk::Context& ctx)
      : combination_(combination_param(ctx.string("combination"))),
        feedforward_(ctx.boolean("feedforward")),
        on_singular_(ctx.string("singular") == "damp" ? Singularity::Damp : Singularity::Stop),
        damping_(ctx.number("damping")) {
    if (on_singular_ == Singularity::Stop && ctx.given("damping"))
      ctx.log(sdk::LogLevel::Warning, "regulator: 'damping' is used only with singular: damp; ignored");
  }

  void compute(const sdk::ControllerInput& in, sdk::ControllerOutput& out) override {
    if (in.k < 1) throw sdk::Error(SERVOSIM_ERROR, "regulator: no primary features to regulate (k = 0)");
    if (in.k <= kMaxStackRows)
      run(small_, in, out);
    else
      run(large_, in, out);
  }

 private:
  // The host's lambda(|e|), or, for an adaptive gain on the pre-gain velocity
  // (ViSP's vpServo), lambda(|D e|_inf), reported back.
  template <typename R>
  static double gain(const R& reg, const sdk::ControllerInput& in, sdk::ControllerOutput& out) {
    if (!in.gain_on_velocity()) return in.lambda;
    const double lambda = in.gain_at(reg.velocity(1.0, in.e).template lpNorm<Eigen::Infinity>());
    out.set_lambda(lambda);
    return lambda;
  }

  template <typename R>
  void run(std::optional<R>& regulator, const sdk::ControllerInput& in, sdk::ControllerOutput& out) {
    if (!regulator || regulator->k() != in.k) {
      try {
        regulator.emplace(combination_, in.k, on_singular_, damping_);
      } catch (const std::invalid_argument& e) {  // identity with k != 6: the scene's choice
        throw std::invalid_argument("regulator: " + std::string(e.what()));
      }
      have_previous_ = false;
    }
    R& reg = *regulator;
    const bool regular = reg.update(in.L_hat, in.L_star);
    out.set_rank(reg.rank(), reg.condition_number());
    if (!regular) throw sdk::Error(SERVOSIM_SINGULAR, "regulator: " + reg.singularity_message());
    out.set_D(reg.control_matrix());  // D of v = -lambda D e: the host forms D L_s [6.79], [6.81]
    const double lambda = gain(reg, in, out);
    if (!feedforward_) {
      out.v = reg.velocity(lambda, in.e);
      return;
    }
    rate_.setZero(in.k);
    if (have_previous_ && in.iteration == previous_iteration_ + 1 && in.dt > 0.0)
      estimate_error_rate_into(in.e, e_previous_, in.dt, 0.5 * (L_previous_ + in.L_hat), in.v_applied, rate_);
    out.v = reg.velocity(lambda, in.e, rate_);
    e_previous_ = in.e;
    L_previous_ = in.L_hat;
    previous_iteration_ = in.iteration;
    have_previous_ = true;
  }

  Combination combination_;
  bool feedforward_;
  Singularity on_singular_;
  double damping_;
  std::optional<Regulator<Eigen::Dynamic, kMaxStackRows>> small_;
  std::optional<Regulator<Eigen::Dynamic>> large_;
  // Feed-forward state: the previous iteration's error and L_hat.
  VectorX e_previous_, rate_;
  InteractionMatrixX L_previous_;
  int64_t previous_iteration_ = -1;
  bool have_previous_ = false;
};

}  // namespace
}  // namespace servosim::controllers

SERVOSIM_CONTROLLER_PLUGIN(servosim::controllers::RegulatorController, "regulator", "1.0",
                           "Task-function regulator e = C (s - s*) [6.59]-[6.86]",
                           SERVOSIM_PARAM_CHOICE("combination", "mean", "current|desired|mean|identity|transpose",
                                                 "C: L_hat+ [6.82], L*+ [6.77], ((L_hat + L*)/2)+ [6.86], "
                                                 "I (k = 6) [6.67] or L_hat^T"),
                           SERVOSIM_PARAM_CHOICE("singular", "stop", "stop|damp",
                                                 "a matrix with sigma_min <= 1e-6 sigma_max: stop the run, or "
                                                 "use damped least squares everywhere"),
                           SERVOSIM_PARAM_NUMBER("damping", "0.01",
                                                 "singular: damp: mu = damping x sigma_max")
                               .above(0.0)
                               .max(1.0),
                           SERVOSIM_PARAM_BOOL("feedforward", "false",
                                               "subtract C de/dt_hat estimated from successive errors [6.102]"));
