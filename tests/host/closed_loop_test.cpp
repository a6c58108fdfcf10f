// Whole runs: a scene file, the plugins built in this tree, the servo loop.
// Each test checks a property of the trajectory that the chapter predicts for
// the control law, measured on the log the run wrote.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "servosim/host/plugin_resolver.hpp"
#include "servosim/host/simulation.hpp"
#include "servosim/math/se3.hpp"
#include "servosim/scene/scene_loader.hpp"

namespace servosim {
namespace {

const std::string kScenes = std::string(SERVOSIM_SOURCE_DIR) + "/scenes/";
const std::string kTestScenes = std::string(SERVOSIM_TEST_SCENES) + "/";

// A finished run of a scene, with the camera pose at every iteration.
struct ServoRun {
  scene::Scene scene;
  host::RunResult result;
  std::vector<Pose> wMc;  // before each iteration's motion, then the final pose
};

ServoRun run_scene(const scene::Scene& scene) {
  ServoRun r{scene, {}, {}};
  const loader::PluginRegistry registry = host::registry_for(r.scene);
  host::Simulation sim(r.scene, host::registry_resolver(registry));
  do {
    r.wMc.push_back(sim.wMc());
  } while (sim.step());
  r.wMc.push_back(sim.wMc());
  r.result = sim.result();
  return r;
}

ServoRun run_scene(const std::string& path) { return run_scene(scene::load_scene(path)); }

std::vector<double> column(const ServoRun& r, const std::string& name) { return r.result.log.column(name); }

// Distance of p from the line through a and b.
double distance_to_line(const Vector3& p, const Vector3& a, const Vector3& b) {
  const Vector3 u = (b - a).normalized();
  const Vector3 d = p - a;
  return (d - d.dot(u) * u).norm();
}

// --- PBVS: exact L, k = 6, C = I --------------------------------------------

class Pbvs : public ::testing::TestWithParam<const char*> {};

// |e| decays as exp(-lambda t): per iteration |e_k+1| / |e_k| = 1 - lambda dt
// to first order in dt. Checked within 1% on every iteration.
TEST_P(Pbvs, ErrorDecaysExponentially) {
  const ServoRun r = run_scene(kScenes + GetParam());
  ASSERT_TRUE(r.result.summary.converged) << r.result.summary.reason << ": " << r.result.summary.message;
  const double lambda = r.scene.controller.gain.constant;
  const double dt = r.scene.timing.control_period;
  const double expected = 1.0 - lambda * dt;
  const std::vector<double> e = column(r, "error_norm");
  ASSERT_GT(e.size(), 100u);
  for (std::size_t i = 0; i + 1 < e.size(); ++i)
    ASSERT_NEAR(e[i + 1] / e[i], expected, 0.01 * expected) << "iteration " << i << ", |e| = " << e[i];
}

TEST_P(Pbvs, ReachesTheDesiredPose) {
  const ServoRun r = run_scene(kScenes + GetParam());
  ASSERT_TRUE(r.result.summary.converged) << r.result.summary.reason;
  EXPECT_LT(r.result.summary.final_translation_error_m, 1e-3);
  EXPECT_LT(r.result.summary.final_rotation_error_deg, 0.1);
}

INSTANTIATE_TEST_SUITE_P(Scenes, Pbvs,
                         ::testing::Values("square_pbvs_cto_thetau.yaml", "square_pbvs_cstartc_thetau.yaml"));

// s = (c*_t_c, thetaU): the optical centre moves on the straight line from its
// initial to its desired position (chapter Fig. 6.12).
TEST(PbvsCstarTc, CameraMovesOnAStraightLine) {
  const ServoRun r = run_scene(kScenes + "square_pbvs_cstartc_thetau.yaml");
  ASSERT_TRUE(r.result.summary.converged) << r.result.summary.reason;
  const Vector3 a = r.wMc.front().translation();
  const Vector3 b = r.scene.cameras.front().wMc_desired.translation();
  ASSERT_GT((b - a).norm(), 0.1);
  double worst = 0.0;
  for (const Pose& p : r.wMc) worst = std::max(worst, distance_to_line(p.translation(), a, b));
  EXPECT_LT(worst, 1e-3) << "largest distance of the camera from the straight line, m";
}

// s = (c_t_o, thetaU): c_t_o decreases exponentially along a fixed direction,
// so the image of the target origin, (X/Z, Y/Z), moves on a straight line
// (chapter Fig. 6.11). That holds in continuous time; a twist held constant
// over a control period bends the path by O(dt). So: the largest distance
// from the line is small at dt = 0.04 s and shrinks 4x (within 20%) when dt
// is 4x shorter. The log's s columns hold c_t_o.
double image_line_deviation(const ServoRun& r) {
  const auto& log = r.result.log;
  std::vector<Vector3> image;
  for (std::size_t i = 0; i < log.num_rows(); ++i) {
    const Vector3 t(log.at(i, "s_pose_tx"), log.at(i, "s_pose_ty"), log.at(i, "s_pose_tz"));
    image.emplace_back(t.x() / t.z(), t.y() / t.z(), 0.0);
  }
  const Vector3 a = image.front(), b = image.back();
  EXPECT_GT((b - a).norm(), 0.05);
  double worst = 0.0;
  for (const Vector3& p : image) worst = std::max(worst, distance_to_line(p, a, b));
  return worst / (b - a).norm();
}

TEST(PbvsCtO, TargetOriginMovesOnAStraightLineInTheImage) {
  scene::Scene scene = scene::load_scene(kScenes + "square_pbvs_cto_thetau.yaml");
  const ServoRun coarse = run_scene(scene);
  ASSERT_TRUE(coarse.result.summary.converged) << coarse.result.summary.reason;
  scene.timing.control_period /= 4.0;
  scene.timing.physics_steps_per_control /= 4;
  scene.stop.max_iterations *= 4;
  const ServoRun fine = run_scene(scene);
  ASSERT_TRUE(fine.result.summary.converged) << fine.result.summary.reason;
  const double d_coarse = image_line_deviation(coarse), d_fine = image_line_deviation(fine);
  EXPECT_LT(d_coarse, 2e-3) << "largest distance from the straight image line / its length, dt = 0.04 s";
  EXPECT_NEAR(d_coarse / d_fine, 4.0, 0.8) << "the deviation is first order in dt";
}

// --- IBVS on 4 points ------------------------------------------------------

class Ibvs : public ::testing::TestWithParam<const char*> {};

TEST_P(Ibvs, ConvergesToTheDesiredPose) {
  const ServoRun r = run_scene(kScenes + GetParam());
  const auto& s = r.result.summary;
  ASSERT_TRUE(s.converged) << s.reason << ": " << s.message;
  EXPECT_EQ(s.reason, "converged");
  EXPECT_LT(s.final_error_norm, r.scene.stop.error_norm);
  EXPECT_LT(s.final_translation_error_m, 1e-3);
  EXPECT_LT(s.final_rotation_error_deg, 0.1);
  EXPECT_LT(s.iterations, r.scene.stop.max_iterations);
}

INSTANTIATE_TEST_SUITE_P(Scenes, Ibvs,
                         ::testing::Values("square_ibvs_current.yaml", "square_ibvs_desired.yaml",
                                           "square_ibvs_mean.yaml"));

// --- desired features and gain ---------------------------------------------

// s* learned by placing the camera at the desired pose and measuring [6.3.1]
// equals s* computed from the desired pose, in ideal mode.
TEST(Desired, LearnedEqualsComputed) {
  scene::Scene scene = scene::load_scene(kScenes + "square_ibvs_mean.yaml");
  scene.stop.max_iterations = 1;
  const ServoRun computed = run_scene(scene);
  scene.sensors.front().desired = scene::Sensor::Desired::Learned;
  const ServoRun learned = run_scene(scene);
  const auto& a = computed.result.log;
  const auto& b = learned.result.log;
  int compared = 0;
  for (const auto& c : a.columns())
    if (c.name.rfind("sstar_", 0) == 0) {
      EXPECT_NEAR(a.at(0, c.name), b.at(0, c.name), 1e-14) << c.name;
      ++compared;
    }
  EXPECT_EQ(compared, 8);
  // And the camera was put back: the first iteration starts at the initial pose.
  EXPECT_TRUE(learned.wMc.front().isApprox(computed.wMc.front(), 1e-15));
}

// lambda(|e|) = (l0 - linf) exp(-l0' |e| / (l0 - linf)) + linf, evaluated
// here independently on every logged |e|; the large gain near convergence
// shortens the run.
TEST(Gain, AdaptiveGainFollowsTheErrorAndSpeedsConvergence) {
  scene::Scene scene = scene::load_scene(kScenes + "square_ibvs_mean.yaml");
  const ServoRun constant = run_scene(scene);
  scene.controller.gain.adaptive = true;
  scene.controller.gain.l0 = 4.0;
  scene.controller.gain.linf = 0.4;
  scene.controller.gain.slope0 = 30.0;
  const ServoRun adaptive = run_scene(scene);
  ASSERT_TRUE(adaptive.result.summary.converged) << adaptive.result.summary.reason;
  const auto& log = adaptive.result.log;
  for (std::size_t i = 0; i < log.num_rows(); ++i) {
    const double e = log.at(i, "error_norm");
    EXPECT_NEAR(log.at(i, "lambda"), 3.6 * std::exp(-30.0 * e / 3.6) + 0.4, 1e-12) << "row " << i;
  }
  EXPECT_LT(adaptive.result.summary.iterations, constant.result.summary.iterations / 2);
}

// --- determinism -----------------------------------------------------------

TEST(Determinism, SameSceneSameLogBytes) {
  const ServoRun a = run_scene(kScenes + "square_ibvs_mean.yaml");
  const ServoRun b = run_scene(kScenes + "square_ibvs_mean.yaml");
  ASSERT_GT(a.result.log.num_rows(), 10u);
  EXPECT_EQ(a.result.log.to_csv(), b.result.log.to_csv());
}

// --- the log -----------------------------------------------------------------

// Every row: e_<f> = s_<f> - sstar_<f> for each component and error_norm =
// |e|, so the columns hold what their names say.
TEST(Log, FeatureColumnsAgreeWithEachOther) {
  const ServoRun r = run_scene(kScenes + "square_ibvs_current.yaml");
  const auto& log = r.result.log;
  std::vector<std::string> features;
  for (const auto& c : log.columns())
    if (c.name.rfind("sstar_", 0) == 0) features.push_back(c.name.substr(6));
  ASSERT_EQ(features.size(), 8u);
  for (std::size_t i = 0; i < log.num_rows(); ++i) {
    double e2 = 0.0;
    for (const auto& f : features) {
      const double e = log.at(i, "e_" + f);
      EXPECT_NEAR(e, log.at(i, "s_" + f) - log.at(i, "sstar_" + f), 1e-15) << f << " row " << i;
      e2 += e * e;
    }
    EXPECT_NEAR(std::sqrt(e2), log.at(i, "error_norm"), 1e-14) << "row " << i;
    EXPECT_EQ(log.at(i, "iteration"), static_cast<double>(i));
  }
}

// --- the chapter's failure modes, detected and reported ----------------------

// s* unreachable: the loop stops where e is in Ker C with s != s* [6.85].
TEST(FailureModes, LocalMinimumIsReported) {
  const ServoRun r = run_scene(kTestScenes + "local_minimum.yaml");
  const auto& s = r.result.summary;
  EXPECT_FALSE(s.converged);
  EXPECT_EQ(s.reason, "local_minimum") << s.message;
  EXPECT_GT(s.final_error_norm, 1e-3);
  // At the stop, v = -lambda L+ e vanishes although e does not.
  const std::size_t last = r.result.log.num_rows() - 1;
  double v2 = 0.0;
  for (const char* c : {"v_x", "v_y", "v_z", "w_x", "w_y", "w_z"}) v2 += std::pow(r.result.log.at(last, c), 2);
  EXPECT_LT(std::sqrt(v2), 1e-6 * r.result.log.at(last, "lambda") * r.result.log.at(last, "error_norm"));
}

TEST(FailureModes, AlignedPointsAreASingularTask) {
  const ServoRun r = run_scene(kTestScenes + "aligned_points.yaml");
  const auto& s = r.result.summary;
  EXPECT_FALSE(s.converged);
  EXPECT_EQ(s.reason, "singular_task") << s.message;
  EXPECT_NE(s.message.find("rank"), std::string::npos) << s.message;
}

TEST(FailureModes, FeatureLeavingTheImageIsReported) {
  const ServoRun r = run_scene(kTestScenes + "leaves_view.yaml");
  const auto& s = r.result.summary;
  EXPECT_FALSE(s.converged);
  EXPECT_EQ(s.reason, "feature_lost") << s.message;
  EXPECT_GT(s.iterations, 0);
}

}  // namespace
}  // namespace servosim
