// The shipped controllers and the scene's gain law: an adaptive gain on the
// law's pre-gain velocity (ViSP's vpServo: lambda(|D e|_inf)) is evaluated by
// the controller and reported; the host's lambda is used otherwise. The
// expected velocities are computed here from the pseudo-inverse by SVD.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <Eigen/SVD>

#include "servosim/testkit.hpp"

namespace servosim {
namespace {

using testkit::ControllerCall;
using testkit::ControllerUnderTest;

const servosim_plugin& shipped(const std::string& name) {
  return testkit::load_plugin(std::string(SERVOSIM_TEST_BUILD_PLUGIN_DIR) + "/" + name + ".so");
}

Eigen::MatrixXd pinv(const Eigen::MatrixXd& A) {
  return Eigen::JacobiSVD<Eigen::MatrixXd>(A, Eigen::ComputeThinU | Eigen::ComputeThinV)
      .solve(Eigen::MatrixXd::Identity(A.rows(), A.rows()));
}

// lambda(x) = (l0 - linf) exp(-slope0 x / (l0 - linf)) + linf, written out.
double adaptive(double l0, double linf, double slope0, double x) {
  return (l0 - linf) * std::exp(-slope0 * x / (l0 - linf)) + linf;
}

servosim_gain gain_law(servosim_gain_kind kind) {
  servosim_gain g{};
  g.kind = kind;
  g.constant = 0.5;
  g.at_zero = 4.0;
  g.at_infinity = 0.4;
  g.slope_at_zero = 30.0;
  return g;
}

struct Task {
  Eigen::VectorXd s, s_star;
  Eigen::MatrixXd L, L_star;
};

Task random_task(int k, unsigned seed) {
  std::srand(seed);
  Task t;
  t.s = 0.1 * Eigen::VectorXd::Random(k);
  t.s_star = 0.1 * Eigen::VectorXd::Random(k);
  t.L = Eigen::MatrixXd::Random(k, 6);
  t.L_star = t.L + 0.2 * Eigen::MatrixXd::Random(k, 6);
  return t;
}

class GainOnVelocity : public ::testing::TestWithParam<std::string> {};

TEST_P(GainOnVelocity, RegulatorEvaluatesTheLawOnTheInfinityNormOfDe) {
  const std::string combination = GetParam();
  const testkit::FakeHost host;
  const ControllerUnderTest controller(shipped("regulator"), host, {{"combination", combination}});
  const Task t = random_task(8, 7);
  const Eigen::MatrixXd D = combination == "current"   ? pinv(t.L)
                            : combination == "desired" ? pinv(t.L_star)
                                                       : pinv(0.5 * (t.L + t.L_star));
  const Eigen::VectorXd De = D * (t.s - t.s_star);
  const double lambda = adaptive(4.0, 0.4, 30.0, De.lpNorm<Eigen::Infinity>());
  // The value the host passes is lambda(|e|): it must not be the one applied.
  const double host_lambda = adaptive(4.0, 0.4, 30.0, (t.s - t.s_star).norm());
  ASSERT_GT(std::abs(lambda - host_lambda), 1e-3);

  ControllerCall call;
  call.gain = gain_law(SERVOSIM_GAIN_ADAPTIVE_VELOCITY);
  const auto r = controller.compute(t.s, t.s_star, t.L, t.L_star, host_lambda, call);
  ASSERT_EQ(r.status, SERVOSIM_OK) << r.error;
  EXPECT_NEAR(r.lambda, lambda, 1e-12);
  EXPECT_LT((r.v - (-lambda * De)).norm(), 1e-10 * De.norm()) << r.v.transpose();
}

INSTANTIATE_TEST_SUITE_P(Combinations, GainOnVelocity, ::testing::Values("current", "desired", "mean"));

TEST(GainOnError, RegulatorAppliesTheHostsLambdaAndReportsNone) {
  const testkit::FakeHost host;
  const ControllerUnderTest controller(shipped("regulator"), host, {{"combination", "current"}});
  const Task t = random_task(8, 11);
  for (const servosim_gain_kind kind : {SERVOSIM_GAIN_CONSTANT, SERVOSIM_GAIN_ADAPTIVE_ERROR}) {
    ControllerCall call;
    call.gain = gain_law(kind);
    const auto r = controller.compute(t.s, t.s_star, t.L, t.L_star, 1.7, call);
    ASSERT_EQ(r.status, SERVOSIM_OK) << r.error;
    EXPECT_TRUE(std::isnan(r.lambda)) << "kind " << kind;
    EXPECT_LT((r.v + 1.7 * pinv(t.L) * (t.s - t.s_star)).norm(), 1e-10);
  }
  // A host that gives no gain law (an ABI 2.0 input): the input's lambda.
  const auto r = controller.compute(t.s, t.s_star, t.L, t.L_star, 0.3);
  ASSERT_EQ(r.status, SERVOSIM_OK) << r.error;
  EXPECT_TRUE(std::isnan(r.lambda));
  EXPECT_LT((r.v + 0.3 * pinv(t.L) * (t.s - t.s_star)).norm(), 1e-10);
}

TEST(GainOnVelocity, TrackingWithoutEstimatorIsTheRegulatorsLaw) {
  const testkit::FakeHost host;
  const ControllerUnderTest controller(shipped("tracking"), host, {{"estimator", "none"}, {"combination", "current"}});
  const Task t = random_task(6, 3);
  const Eigen::VectorXd De = pinv(t.L) * (t.s - t.s_star);
  const double lambda = adaptive(4.0, 0.4, 30.0, De.lpNorm<Eigen::Infinity>());
  ControllerCall call;
  call.gain = gain_law(SERVOSIM_GAIN_ADAPTIVE_VELOCITY);
  const auto r = controller.compute(t.s, t.s_star, t.L, t.L_star, 99.0, call);
  ASSERT_EQ(r.status, SERVOSIM_OK) << r.error;
  EXPECT_NEAR(r.lambda, lambda, 1e-12);
  EXPECT_LT((r.v + lambda * De).norm(), 1e-10);
}

TEST(GainOnVelocity, HybridEvaluatesItOnThePrimaryPart) {
  const testkit::FakeHost host;
  // Secondary at rest: v is the primary part -lambda D e alone, D = W+ C reported.
  const ControllerUnderTest controller(shipped("hybrid"), host, {{"secondary", "velocity"}});
  const Task t = random_task(8, 5);
  ControllerCall call;
  call.gain = gain_law(SERVOSIM_GAIN_ADAPTIVE_VELOCITY);
  const auto r = controller.compute(t.s, t.s_star, t.L, t.L_star, 99.0, call);
  ASSERT_EQ(r.status, SERVOSIM_OK) << r.error;
  ASSERT_EQ(r.D.cols(), 8);
  // Full-rank 8 x 6 L: W+ C = L+ with C = W = ... whatever the split, D e is the law's own.
  const Eigen::VectorXd De = r.D * (t.s - t.s_star);
  EXPECT_LT((r.D - pinv(t.L)).norm(), 1e-9);
  const double lambda = adaptive(4.0, 0.4, 30.0, De.lpNorm<Eigen::Infinity>());
  EXPECT_NEAR(r.lambda, lambda, 1e-12);
  EXPECT_LT((r.v + lambda * De).norm(), 1e-10);
}

}  // namespace
}  // namespace servosim
