// hybrid: a visual task controlling m < 6 degrees of freedom with a secondary
// objective in the motions it leaves free (section 6.3.3.2,
// servosim/vs/hybrid_task.hpp):
//
//   e1 = C (s - s*) [6.90],  e = W+ e1 + (I6 - W+ W) e2 [6.92],
//   v = -lambda e - (I6 - W+ W) de2/dt [6.97], [6.100],
//
// W and C recomputed at each iteration from L-hat (Fig. 6.21); m is the rank
// of L-hat by the project's threshold (a singular value at most 1e-6 of the
// largest counts as zero, engine/math kDefaultRankTolerance); C = I_m when the
// features are not redundant (k = m), else C = W L+ [6.98] with L the current
// L-hat or L-hat at s* (`combination`). Secondary objectives:
//   velocity      move at the constant twist `secondary_velocity` (Fig. 6.21)
//   centre_point  h_s = beta/2 |s2|^2 on the scene's secondary features
//                 (role: secondary), e.g. an image point kept at the centre.
// When L-hat has rank 6 no secondary motion is possible (P = 0): the law is
// then the regulator's, and C (6 x k, e = C (s - s*)) goes back to the host for
// the stability diagnostics. A rank-0 L-hat stops the run (SERVOSIM_SINGULAR).
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "servosim/sdk.hpp"
#include "servosim/vs/hybrid_task.hpp"

namespace servosim::controllers {
namespace {

enum class Secondary { Velocity, CentrePoint };
enum class CSource { Current, Desired };

Secondary parse_secondary(const std::string& text) {
  if (text == "velocity") return Secondary::Velocity;
  if (text == "centre_point") return Secondary::CentrePoint;
  throw std::invalid_argument("parameter 'secondary' of plugin 'hybrid': expected velocity or centre_point, got '" +
                              text + "'");
}

CSource parse_c_source(const std::string& text) {
  if (text == "current") return CSource::Current;
  if (text == "desired") return CSource::Desired;
  throw std::invalid_argument("parameter 'combination' of plugin 'hybrid': expected current or desired, got '" +
                              text + "'");
}

Vector6 parse_twist(const std::vector<double>& values) {
  if (values.size() != 6)
    throw std::invalid_argument("parameter 'secondary_velocity' of plugin 'hybrid': expected 6 numbers "
                                "[vx, vy, vz, wx, wy, wz], got " + std::to_string(values.size()));
  Vector6 v;
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(values[i]))
      throw std::invalid_argument("parameter 'secondary_velocity' of plugin 'hybrid': component " +
                                  std::to_string(i) + " is not finite");
    v(i) = values[i];
  }
  return v;
}

double parse_beta(double beta) {
  if (!(beta >= 0.0) || !std::isfinite(beta))
    throw std::invalid_argument("parameter 'beta' of plugin 'hybrid': expected a finite number >= 0, got " +
                                std::to_string(beta));
  return beta;
}

class HybridController : public sdk::Controller {
 public:
  explicit HybridController(const sdk::Context& ctx)
      : ctx_(ctx),
        secondary_(parse_secondary(ctx.string("secondary"))),
        c_source_(parse_c_source(ctx.string("combination"))),
        v2_(parse_twist(ctx.numbers("secondary_velocity"))),
        beta_(parse_beta(ctx.number("beta"))) {
    if (secondary_ == Secondary::Velocity && ctx.given("beta"))
      ctx.log(sdk::LogLevel::Warning, "hybrid: 'beta' is used only with secondary: centre_point; ignored");
    if (secondary_ == Secondary::CentrePoint && ctx.given("secondary_velocity"))
      ctx.log(sdk::LogLevel::Warning, "hybrid: 'secondary_velocity' is used only with secondary: velocity; ignored");
  }

  void compute(const sdk::ControllerInput& in, sdk::ControllerOutput& out) override {
    if (in.k < 1) throw sdk::Error(SERVOSIM_ERROR, "hybrid: no primary features (k = 0)");
    for (int r = 0; r < in.k; ++r)
      if (!in.valid(r))
        throw sdk::Error(SERVOSIM_FEATURE_LOST, "hybrid: primary feature row " + std::to_string(r) + " is not valid");

    L_hat_ = in.L_hat;
    // Rank 0 means L_hat = 0 (hybrid_task finds the rank itself, by SVD).
    if (L_hat_.isZero(0.0)) throw sdk::Error(SERVOSIM_SINGULAR, "hybrid: L_hat has rank 0, there is no visual task");
    const HybridTask task = hybrid_task(L_hat_);

    if (task.k == task.m && c_source_ == CSource::Desired && !warned_identity_) {
      ctx_.log(sdk::LogLevel::Info, "hybrid: the features are not redundant (k = m = " + std::to_string(task.m) +
                                        "): C = I, 'combination' has no effect");
      warned_identity_ = true;
    }
    const MatrixX C = c_source_ == CSource::Desired ? hybrid_combination(task, MatrixX(in.L_star))
                                                    : hybrid_combination(task, L_hat_);
    const VectorX e1 = C * in.e;  // [6.90]

    SecondaryTask secondary;
    if (secondary_ == Secondary::Velocity) {
      secondary = constant_velocity_secondary(v2_);
    } else {
      if (in.k2 < 1)
        throw sdk::Error(SERVOSIM_BAD_PARAMETER,
                         "hybrid: secondary = centre_point needs secondary features, and the scene gives none "
                         "(k2 = 0): add a sensor with role: secondary (e.g. camera_points on the point to centre)");
      secondary = centring_secondary(in.s2, in.L2, beta_);
    }
    // The primary part of the law, v = -lambda W+ C (s - s*) + P (...): D = W+ C
    // (the host forms the stability product from it).
    const MatrixX D = task.W_pinv * C;
    // An adaptive gain on the primary pre-gain velocity |D e|_inf (ViSP's vpServo) is evaluated here.
    double lambda = in.lambda;
    if (in.gain_on_velocity()) {
      lambda = in.gain_at((D * in.e).lpNorm<Eigen::Infinity>());
      out.set_lambda(lambda);
    }
    out.v = hybrid_velocity(task, e1, secondary, lambda);
    out.set_D(D);
    out.set_rank(task.m, task.cond);
  }

 private:
  const sdk::Context& ctx_;
  Secondary secondary_;
  CSource c_source_;
  Vector6 v2_;
  double beta_;
  MatrixX L_hat_;
  bool warned_identity_ = false;
};

}  // namespace
}  // namespace servosim::controllers

SERVOSIM_CONTROLLER_PLUGIN(servosim::controllers::HybridController, "hybrid", "1.0",
                           "Hybrid task: visual task e1 plus a secondary objective in Ker L [6.90]-[6.100]",
                           SERVOSIM_PARAM_CHOICE("secondary", "velocity", "velocity|centre_point",
                                                 "secondary objective"),
                           SERVOSIM_PARAM_NUMBER_LIST("secondary_velocity", "[0, 0, 0, 0, 0, 0]",
                                                      "secondary twist [vx, vy, vz, wx, wy, wz] (m/s, rad/s), "
                                                      "projected onto Ker L")
                               .items(6),
                           SERVOSIM_PARAM_NUMBER("beta", "1.0",
                                                 "weight of the centring cost h_s = beta/2 |s2|^2 (centre_point)")
                               .min(0.0),
                           SERVOSIM_PARAM_CHOICE("combination", "current", "current|desired",
                                                 "L in C = W L+ when k > m: current (L_hat) or desired (L*); "
                                                 "C = I when k = m"));
