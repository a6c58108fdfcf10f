// Whole runs: a scene file, the plugins built in this tree, the servo loop.
// Each test checks a property of the trajectory that the chapter predicts for
// the control law, measured on the log the run wrote.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "servosim/host/model.hpp"
#include "servosim/host/simulation.hpp"
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "servosim/math/linalg.hpp"
#include "servosim/output/log_columns.hpp"
#include "servosim/math/se3.hpp"
#include "servo_run.hpp"
#include "servosim/scene/scene_loader.hpp"
#include "servosim/vs/point_feature.hpp"

namespace servosim {
namespace {

const std::string kScenes = std::string(SERVOSIM_SOURCE_DIR) + "/scenes/";
const std::string kTestScenes = std::string(SERVOSIM_TEST_SCENES) + "/";

using test::run_scene;
using test::ServoRun;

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

// With the exact L and C = I, de/dt = -lambda e: the error keeps its
// direction in feature space (up to the O(dt) effect of holding the twist over
// a period). A stricter check than the ratio: an L moved into the wrong frame
// turns e away from its initial direction.
TEST_P(Pbvs, ErrorKeepsItsDirection) {
  const ServoRun r = run_scene(kScenes + GetParam());
  ASSERT_TRUE(r.result.summary.converged) << r.result.summary.reason;
  const auto& log = r.result.log;
  std::vector<std::size_t> cols;
  for (std::size_t c = 0; c < log.num_columns(); ++c)
    if (log.columns()[c].name.rfind("e_", 0) == 0) cols.push_back(c);
  ASSERT_EQ(cols.size(), 6u);
  auto e_at = [&](std::size_t i) {
    Vector6 e;
    for (int j = 0; j < 6; ++j) e(j) = log(i, cols[j]);
    return e;
  };
  const Vector6 u0 = e_at(0).normalized();
  double worst = 0.0;
  for (std::size_t i = 0; i < log.num_rows(); ++i) {
    const Vector6 e = e_at(i);
    if (e.norm() < 1e-9) break;
    worst = std::max(worst, std::acos(std::min(1.0, e.normalized().dot(u0))));
  }
  EXPECT_LT(worst, 2e-3) << "largest angle between e_k and e_0, rad";
}

TEST_P(Pbvs, ReachesTheDesiredPose) {
  const ServoRun r = run_scene(kScenes + GetParam());
  ASSERT_TRUE(r.result.summary.converged) << r.result.summary.reason;
  EXPECT_LT(r.result.summary.final_translation_error_m, 1e-3);
  EXPECT_LT(r.result.summary.final_rotation_error_deg, 0.1);
}

INSTANTIATE_TEST_SUITE_P(Scenes, Pbvs,
                         ::testing::Values("square_pbvs_cto_thetau.yaml", "square_pbvs_cstartc_thetau.yaml",
                                           "../tests/host/scenes/side_camera_pbvs.yaml"));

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
                                           "square_ibvs_mean.yaml", "lines_ibvs.yaml", "moments_ibvs.yaml",
                                           "two_cameras_ibvs.yaml", "../tests/host/scenes/side_camera_only.yaml",
                                           "../tests/host/scenes/square_ibvs_pixels.yaml"));

// --- the image features the sensors declare ----------------------------------

// Points and lines (ABI 2.4), per camera, as frames and plots draw them.
TEST(ImageFeatures, CollectedPerCameraFromTheSensorsDeclarations) {
  scene::Scene lines = scene::load_scene(kScenes + "lines_ibvs.yaml");
  lines.stop.max_iterations = 1;
  const host::RunResult a = run_scene(lines).result;
  ASSERT_EQ(a.image_features.size(), 1u);
  EXPECT_TRUE(a.image_features[0].points.empty());
  EXPECT_FALSE(a.image_features[0].pixels);
  ASSERT_EQ(a.image_features[0].lines.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(a.image_features[0].lines[i].first, "l_rho" + std::to_string(i));
    EXPECT_EQ(a.image_features[0].lines[i].second, "l_theta" + std::to_string(i));
  }
  scene::Scene two = scene::load_scene(kScenes + "two_cameras_ibvs.yaml");
  two.stop.max_iterations = 1;
  const host::RunResult b = run_scene(two).result;
  ASSERT_EQ(b.image_features.size(), 2u);
  for (const host::CameraImageFeatures& f : b.image_features) {
    EXPECT_EQ(f.points.size(), 4u) << f.camera;
    EXPECT_TRUE(f.lines.empty()) << f.camera;
  }
  EXPECT_NE(b.image_features[0].camera, b.image_features[1].camera);
}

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

// ViSP's adaptive-gain tutorial (tutorial-ibvs-4pts-plotter-gain-adaptive.cpp:
// vpAdaptiveGain(4, 0.4, 30) on the 4-point square, until |e|^2 < 1e-4),
// run with ViSP 3.7.1 (its plotter left out, vpSimulatorCamera's motion
// written out: the velocity saturation it applies, 1 m/s and 90 deg/s, never
// acts here) for the three interaction matrices vpServo offers. ViSP's
// iteration count and its |e| at a few iterations are the reference;
// scenes/square_ibvs_adaptive.yaml is the tutorial's CURRENT case.
struct VispAdaptiveRun {
  const char* combination;
  int64_t converged_at;  // ViSP's "Convergence in N iterations": e(N) is the first below the threshold
  double e_norm[4];      // |e| at iterations 0, 10, 50, 90
};

class VispAdaptiveGain : public ::testing::TestWithParam<VispAdaptiveRun> {};

TEST_P(VispAdaptiveGain, ReproducesViSPsTutorial) {
  const VispAdaptiveRun& visp = GetParam();
  scene::Scene scene = scene::load_scene(kScenes + "square_ibvs_adaptive.yaml");
  ASSERT_TRUE(scene.controller.gain.on_velocity);
  for (auto& p : scene.controller.params)
    if (p.key == "combination") p.value = visp.combination;
  const ServoRun r = run_scene(scene);
  ASSERT_TRUE(r.result.summary.converged) << r.result.summary.reason;
  const auto e = column(r, "error_norm");
  const auto iteration = column(r, "iteration");
  ASSERT_FALSE(e.empty());
  // Within one iteration of ViSP's count (the bar); in fact the same.
  EXPECT_NEAR(iteration.back(), static_cast<double>(visp.converged_at), 1.0);
  EXPECT_EQ(static_cast<int64_t>(iteration.back()), visp.converged_at);
  const int at[4] = {0, 10, 50, 90};
  for (int i = 0; i < 4; ++i) {
    ASSERT_LT(static_cast<std::size_t>(at[i]), e.size());
    EXPECT_NEAR(e[static_cast<std::size_t>(at[i])], visp.e_norm[i], 1e-9 * visp.e_norm[i]) << "iteration " << at[i];
  }
  // The gain applied is lambda(x) with x = |D e|_inf = |v|_inf / lambda (v =
  // -lambda D e), on every row; and it is not lambda(|e|).
  const scene::Gain& g = scene.controller.gain;
  double largest_difference = 0.0;
  for (std::size_t row = 0; row < e.size(); ++row) {
    const double lambda = r.result.log.at(row, "lambda");
    double v_inf = 0.0;
    for (const char* c : output::columns::twist) v_inf = std::max(v_inf, std::abs(r.result.log.at(row, c)));
    EXPECT_NEAR(lambda, g.at(v_inf / lambda), 1e-12) << "row " << row;
    largest_difference = std::max(largest_difference, std::abs(lambda - g.at(e[row])));
  }
  EXPECT_GT(largest_difference, 0.05);
}

INSTANTIATE_TEST_SUITE_P(
    Combinations, VispAdaptiveGain,
    ::testing::Values(
        VispAdaptiveRun{"current", 91, {0.46910834244102045, 0.39911042761864929, 0.19494704377110536,
                                        0.010176631661754882}},
        VispAdaptiveRun{"mean", 96, {0.46910834244102045, 0.4168037143484391, 0.22119154268244182,
                                     0.021949321525851259}},
        VispAdaptiveRun{"desired", 101, {0.46910834244102045, 0.44314023095014321, 0.27091950884353222,
                                         0.042679277971773781}}),
    [](const ::testing::TestParamInfo<VispAdaptiveRun>& param_info) {
      return std::string(param_info.param.combination);
    });

// --- target tracking [6.101]-[6.102] ----------------------------------------

// The square moves at 5 cm/s. The plain law keeps a drag error; the integral
// and the Kalman-estimated de/dt bring the steady-state error below 1e-4.
scene::Scene tracking_scene(const std::string& estimator) {
  scene::Scene scene = scene::load_scene(kScenes + "square_tracking.yaml");
  for (auto& p : scene.controller.params)
    if (p.key == "estimator") p.value = estimator;
  return scene;
}

TEST(Tracking, PlainLawKeepsADragError) {
  const ServoRun r = run_scene(tracking_scene("none"));
  const auto e = column(r, "error_norm");
  EXPECT_EQ(r.result.summary.reason, "max_iterations");
  // Steady: the same error over the last 500 iterations, well above 1e-4.
  EXPECT_GT(e.back(), 1e-2);
  EXPECT_NEAR(e[e.size() - 500], e.back(), 1e-3 * e.back());
}

TEST(Tracking, IntegralTermRemovesTheDragError) {
  const ServoRun r = run_scene(tracking_scene("integral"));
  EXPECT_TRUE(r.result.summary.converged) << r.result.summary.message;
  EXPECT_LT(column(r, "error_norm").back(), 1e-4);
}

TEST(Tracking, KalmanEstimateRemovesTheDragError) {
  const ServoRun r = run_scene(tracking_scene("kalman"));
  EXPECT_TRUE(r.result.summary.converged) << r.result.summary.message;
  EXPECT_LT(column(r, "error_norm").back(), 1e-4);
  // The desired pose is relative to the moving target: the camera ends there.
  EXPECT_LT(r.result.summary.final_translation_error_m, 1e-3);
  EXPECT_LT(r.result.summary.final_rotation_error_deg, 0.1);
}

// --- hybrid task [6.92]-[6.97] (chapter Fig. 6.21) ---------------------------

// e1 converges, then the secondary rotation goes on in Ker L: the sphere's
// image stays put (|e| small) while the camera turns a lot.
TEST(Hybrid, SecondaryMotionLeavesTheSphereImageUnchanged) {
  const ServoRun r = run_scene(kScenes + "sphere_hybrid.yaml");
  ASSERT_TRUE(r.result.summary.converged) << r.result.summary.reason << ": " << r.result.summary.message;
  const auto& log = r.result.log;
  const std::size_t n = log.num_rows();
  ASSERT_GT(n, 600u);
  double worst_late = 0.0;
  for (std::size_t i = 400; i < n; ++i) worst_late = std::max(worst_late, log.at(i, "error_norm"));
  EXPECT_LT(worst_late, 1e-4) << "|e1| after convergence, while the secondary task runs";
  const Pose& at_400 = r.wMc[400];
  const Pose& at_end = r.wMc.back();
  const double turned = Eigen::AngleAxisd(at_400.linear().transpose() * at_end.linear()).angle();
  EXPECT_GT(turned, 0.5) << "rad the camera turned after e1 converged";
  // The applied twist is the secondary one projected onto Ker L, computed here
  // by hand: for a centred sphere at depth Z, Ker L is spanned by the
  // rotations about its centre c = (0, 0, Z), u_i = (c x e_i, e_i), so
  // P (0, 0, 0, w, w, w) = (-Z w', Z w', 0, w', w', w), w' = w / (1 + Z^2).
  const double Z = 0.5, w = 0.05, w1 = w / (1.0 + Z * Z);
  const double expected[6] = {-Z * w1, Z * w1, 0.0, w1, w1, w};
  const char* names[6] = {"v_x", "v_y", "v_z", "w_x", "w_y", "w_z"};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(log.at(n - 1, names[i]), expected[i], 1e-6) << names[i];
}

// --- stability diagnostic -----------------------------------------------------

// stability_min_eig on the first row of the C = L*+ run, against the
// product L*+ L_s of [6.79] computed here from the scene's poses.
TEST(Diagnostics, StabilityProductOfTheDesiredLaw) {
  const ServoRun r = run_scene(kScenes + "square_ibvs_desired.yaml");
  const Pose wMo = r.scene.find_body("target")->wMb;
  const std::vector<Vector3>& P = r.scene.find_target("square")->points;
  auto L_at = [&](const Pose& wMc) {
    MatrixX L(2 * P.size(), 6);
    for (std::size_t i = 0; i < P.size(); ++i) {
      const Vector3 X = inverse(wMc) * wMo * P[i];
      L.middleRows<2>(2 * i) = point_interaction(X.x() / X.z(), X.y() / X.z(), X.z());
    }
    return L;
  };
  const MatrixX L_star = L_at(r.scene.cameras.front().wMc_desired);
  const Matrix6 M = pseudo_inverse(L_star) * L_at(r.wMc.front());
  const Matrix6 sym = 0.5 * (M + M.transpose());
  const double expected = Eigen::SelfAdjointEigenSolver<Matrix6>(sym).eigenvalues()(0);
  EXPECT_NEAR(r.result.log.at(0, "stability_min_eig"), expected, 1e-9);
  EXPECT_LT(expected, 0.9);  // far from s*, L*+ L_s is not the identity
  // Near s*, L_s -> L*: the product tends to I.
  EXPECT_NEAR(r.result.log.at(r.result.log.num_rows() - 1, "stability_min_eig"), 1.0, 1e-4);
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
