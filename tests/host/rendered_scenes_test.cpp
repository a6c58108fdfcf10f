// The closed loop through pixels (docs/design.md, "Rendering"): the five
// standard 4-point scenes with their sensors in `rendered` mode (the dots'
// centroids measured in the rendered image, the pose by solvePnP) converge
// to the desired pose; pixel noise leaves a residual that the summary
// reports; an occluding body makes a point invalid and stops the run with
// feature_lost. Skipped, with the reason, only where EGL cannot start.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "egl_skip.hpp"
#include "scene_params.hpp"
#include "servo_run.hpp"
#include "servosim/host/camera_images.hpp"
#include "servosim/render/distortion.hpp"
#include "servosim/output/summary.hpp"
#include "servosim/scene/scene_loader.hpp"

namespace servosim {
namespace {

using test::run_scene;
using test::set_sensor_param;

const std::string kScenes = std::string(SERVOSIM_SOURCE_DIR) + "/scenes/";

scene::Scene rendered(const std::string& file) {
  scene::Scene s = scene::load_scene(kScenes + file);
  set_sensor_param(s, "mode", "rendered");
  if (s.sensors.front().plugin == "pose3d") set_sensor_param(s, "target", "square");
  return s;
}

// A whole run that ends at the desired pose within the bounds.
void expect_at_the_goal(const scene::Scene& s) {
  const auto run = run_scene(s);
  const output::Summary& summary = run.result.summary;
  EXPECT_EQ(summary.reason, output::stop_reason::converged) << summary.message;
  EXPECT_LT(summary.final_translation_error_m, 2e-3);
  EXPECT_LT(summary.final_rotation_error_deg, 0.2);
}

class StandardScenesRendered : public ::testing::TestWithParam<const char*> {};

TEST_P(StandardScenesRendered, ConvergeToTheDesiredPose) {
  SERVOSIM_SKIP_WITHOUT_RENDERER();
  scene::Scene s = rendered(GetParam());
  s.stop.max_iterations = 1000;
  expect_at_the_goal(s);
}

INSTANTIATE_TEST_SUITE_P(FivePointLaws, StandardScenesRendered,
                         ::testing::Values("square_ibvs_current.yaml", "square_ibvs_desired.yaml",
                                           "square_ibvs_mean.yaml", "square_pbvs_cto_thetau.yaml",
                                           "square_pbvs_cstartc_thetau.yaml"));

// s of the first iteration of a scene.
VectorX first_s(const scene::Scene& s) {
  const loader::PluginRegistry registry = host::registry_for(s);
  host::Simulation sim(s, registry);
  sim.step();
  return sim.s();
}

// The 2-1/2-D scene: the square's task with hybrid_2half_d on its corner 0.
scene::Scene hybrid_scene(const std::string& mode, const std::string& estimation) {
  scene::Scene s = scene::load_scene(kScenes + "square_pbvs_cto_thetau.yaml");
  scene::Sensor& sensor = s.sensors.front();
  sensor.plugin = "hybrid_2half_d";
  sensor.params = {{"object", "target"}, {"point", "[-0.1, -0.1, 0]"}, {"mode", mode}};
  if (mode == "rendered") {
    sensor.params.emplace_back("target", "square");
    sensor.params.emplace_back("estimation", estimation);
  }
  s.controller.params = {{"combination", "current"}};
  return s;
}

// Pose and 2-1/2-D features from pixels agree with the exact ones at the
// initial pose (1 m away, tilted): translations within 1 mm, thetaU within
// 0.1 deg (0.2 deg from the homography of 4 points), image points within
// 0.15 px (f = 800). The pixels' share: the dots are painted on the plate's
// faces, 0.5 mm off the target's points, and a tilted disc's image centroid
// is not its centre's projection (~0.1 px here together).
TEST(RenderedFeatures, PoseAndHybridFromPixelsAgreeWithTheExactOnes) {
  SERVOSIM_SKIP_WITHOUT_RENDERER();
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  for (const char* file : {"square_pbvs_cto_thetau.yaml", "square_pbvs_cstartc_thetau.yaml"}) {
    SCOPED_TRACE(file);
    const VectorX ideal = first_s(scene::load_scene(kScenes + file));
    const VectorX px = first_s(rendered(file));
    ASSERT_EQ(ideal.size(), 6);
    ASSERT_EQ(px.size(), 6);
    EXPECT_LT((px.head<3>() - ideal.head<3>()).cwiseAbs().maxCoeff(), 1e-3);
    EXPECT_LT((px.tail<3>() - ideal.tail<3>()).norm(), 0.1 * kDeg);
  }
  const VectorX ideal = first_s(hybrid_scene("ideal", ""));
  for (const char* estimation : {"pnp", "homography"}) {
    SCOPED_TRACE(estimation);
    const VectorX px = first_s(hybrid_scene("rendered", estimation));
    ASSERT_EQ(px.size(), 6);
    EXPECT_LT((px.head<2>() - ideal.head<2>()).cwiseAbs().maxCoeff(), 0.15 / 800.0);
    EXPECT_LT((px.tail<3>() - ideal.tail<3>()).norm(), (std::string(estimation) == "pnp" ? 0.1 : 0.2) * kDeg);
  }
}

TEST(RenderedFeatures, HybridServoingFromPixelsConverges) {
  SERVOSIM_SKIP_WITHOUT_RENDERER();
  for (const char* estimation : {"pnp", "homography"}) {
    SCOPED_TRACE(estimation);
    scene::Scene s = hybrid_scene("rendered", estimation);
    s.stop.max_iterations = 1000;
    expect_at_the_goal(s);
  }
}

// A distorted lens (k1 = -0.2, k2 = 0.05, p1 = 1e-3, p2 = -5e-4): the image
// points, moved by several pixels by the lens, are undistorted by a model
// that knows the lens back onto those of the same camera without it (within
// 0.1 px, f = 800: the lens map's resampling); a model that takes the lens
// for a perfect pinhole reads them where the lens put them, as the Brown
// model predicts (within 0.1 px) -- a calibration error.
TEST(RenderedDistortion, TheModelsLensDecidesWhereThePointsAreRead) {
  SERVOSIM_SKIP_WITHOUT_RENDERER();
  const std::array<double, 5> lens = {-0.2, 0.05, 1e-3, -5e-4, 0.0};
  scene::Scene s = rendered("square_ibvs_mean.yaml");
  const VectorX pinhole = first_s(s);
  s.cameras.front().intrinsics.distortion = lens;
  s.cameras.front().model_intrinsics.distortion = lens;
  const VectorX known = first_s(s);
  s.cameras.front().model_intrinsics.distortion = {};
  const VectorX unknown = first_s(s);
  ASSERT_EQ(pinhole.size(), 8);
  double moved = 0.0;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d x = pinhole.segment<2>(2 * i);
    EXPECT_LT((known.segment<2>(2 * i) - x).norm() * 800.0, 0.1) << "point " << i;
    EXPECT_LT((unknown.segment<2>(2 * i) - render::distort(x, lens)).norm() * 800.0, 0.1) << "point " << i;
    moved = std::max(moved, (render::distort(x, lens) - x).norm() * 800.0);
  }
  EXPECT_GT(moved, 3.0);  // the lens matters here
}

// Runs render in parallel, each thread with its own EGL context (contexts
// are thread-affine): two rendered runs at once on two threads give, bit for
// bit, what the same run gives alone; a thread's second run reuses its
// context.
TEST(RenderedThreads, RunsOnTwoThreadsAreTheRunAlone) {
  SERVOSIM_SKIP_WITHOUT_RENDERER();
  scene::Scene s = rendered("square_ibvs_mean.yaml");
  s.stop.max_iterations = 40;
  const auto last_row = [&s] {  // the 40th iteration's logged row
    const output::RunLog log = run_scene(s).result.log;
    return log.num_rows() == 40 ? std::vector<double>(log.row(39), log.row(39) + log.num_columns()) : std::vector<double>();
  };
  const std::vector<double> alone = last_row();
  std::vector<double> a, b, b2;
  std::thread ta([&] { a = last_row(); });
  std::thread tb([&] {
    b = last_row();
    b2 = last_row();
  });
  ta.join();
  tb.join();
  ASSERT_FALSE(alone.empty());
  // Bit for bit (the row's NaNs, where nothing is logged, included).
  const auto same = [&alone](const std::vector<double>& v) {
    return v.size() == alone.size() && std::memcmp(v.data(), alone.data(), v.size() * sizeof(double)) == 0;
  };
  EXPECT_TRUE(same(a));
  EXPECT_TRUE(same(b));
  EXPECT_TRUE(same(b2));
}

TEST(RenderedNoise, PixelNoiseLeavesAResidualNearTheGoal) {
  SERVOSIM_SKIP_WITHOUT_RENDERER();
  scene::Scene s = rendered("square_ibvs_mean.yaml");
  set_sensor_param(s, "pixel_noise", "4");
  // Started 1 cm and 3 deg from the goal: 150 iterations reach the noise's floor.
  Pose offset = Pose::Identity();
  offset.translation() = Vector3(0.01, -0.005, 0.005);
  offset.linear() = Eigen::AngleAxisd(3.0 * 3.14159265358979323846 / 180.0, Vector3(0.2, 0.3, 1.0).normalized()).toRotationMatrix();
  s.cameras.front().wMc_initial = s.cameras.front().wMc_desired * offset;
  s.stop.max_iterations = 150;
  const auto noisy = run_scene(s);
  const output::Summary& summary = noisy.result.summary;
  // The noise never lets |s - s*| reach the stop threshold: the run goes its
  // whole length, converged near the goal, and reports what is left.
  EXPECT_EQ(summary.reason, output::stop_reason::max_iterations) << summary.message;
  EXPECT_GT(summary.final_error_norm, 1e-6);
  EXPECT_LT(summary.final_error_norm, 1e-2);
  EXPECT_LT(summary.final_translation_error_m, 5e-3);
  EXPECT_LT(summary.final_rotation_error_deg, 0.5);
  // Deterministic from the scene's seed: the same run twice is the same run.
  const auto again = run_scene(s);
  EXPECT_EQ(again.result.summary.final_error_norm, summary.final_error_norm);
}

TEST(RenderedOcclusion, AHiddenDotStopsTheRunWithFeatureLost) {
  SERVOSIM_SKIP_WITHOUT_RENDERER();
  const scene::Scene s = scene::load_scene(std::string(SERVOSIM_TEST_SCENES) + "/rendered_occlusion.yaml");
  const auto run = run_scene(s);
  const output::Summary& summary = run.result.summary;
  EXPECT_EQ(summary.reason, output::stop_reason::feature_lost) << summary.message;
  EXPECT_GT(summary.iterations, 10);  // seen, then hidden: not lost from the start
  EXPECT_NE(summary.message.find("p"), std::string::npos) << summary.message;
}

}  // namespace
}  // namespace servosim
