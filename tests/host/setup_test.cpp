// Set-up checks of a run and the stop rule: a sensor must sit on a camera
// that moves with the controlled one (its L is moved into the control frame
// by a constant [6.6]; a fixed, eye-to-hand camera needs [6.9]-[6.11], not
// there yet), and stop.at_convergence: false keeps a converged run going to
// its iteration or time limit.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "servosim/host/model.hpp"
#include "servosim/host/simulation.hpp"
#include "servosim/scene/scene_loader.hpp"

namespace servosim {
namespace {

// A path inside tests/host/scenes, so that `include:` resolves from there.
const std::string kVirtual = std::string(SERVOSIM_TEST_SCENES) + "/setup_test.yaml";

// 1-based "line:column" of the first `needle` in `text`, counted here.
std::string line_column(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  EXPECT_NE(at, std::string::npos) << "'" << needle << "' not in the test's YAML";
  int line = 1, column = 1;
  for (std::size_t i = 0; i < at && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return std::to_string(line) + ":" + std::to_string(column);
}

// The square task, with cameras on a fixed tripod (scene_cam, and scene_top
// carried by it) and on the controlled camera (side, and side_top carried by
// it). `sensors` is the YAML list.
std::string mounts_yaml(const std::string& sensors) {
  return "include: ../../../scenes/common/square_world.yaml\n"
         "name: setup_mounts\n"
         "world:\n"
         "  bodies:\n"
         "    - name: target\n"
         "      shape: {type: box, size: [0.3, 0.3, 0.005]}\n"
         "    - name: tripod\n"
         "      pose: {translation: [0.3, 0, 1.2]}\n"
         "cameras:\n"
         "  - name: camera\n"
         "    intrinsics: {fx: 800, fy: 800, cx: 320, cy: 240, width: 640, height: 480}\n"
         "    relative_to: target\n"
         "    initial_cMo: {translation: [0.15, -0.1, 1.0], theta_u_deg: [10, -10, 50]}\n"
         "    desired_cMo: {translation: [0, 0, 0.75]}\n"
         "  - name: scene_cam\n"
         "    intrinsics: {fx: 600, fy: 600, cx: 320, cy: 240, width: 640, height: 480}\n"
         "    mount: {body: tripod, pose: {rpy_deg: [180, 0, 0]}}\n"
         "  - name: scene_top\n"
         "    intrinsics: {fx: 600, fy: 600, cx: 320, cy: 240, width: 640, height: 480}\n"
         "    mount: {body: scene_cam, pose: {translation: [0.05, 0, 0]}}\n"
         "  - name: side\n"
         "    intrinsics: {fx: 600, fy: 600, cx: 320, cy: 240, width: 640, height: 480}\n"
         "    mount: {body: camera, pose: {translation: [0.12, 0, 0], rpy_deg: [0, -8, 0]}}\n"
         "  - name: side_top\n"
         "    intrinsics: {fx: 600, fy: 600, cx: 320, cy: 240, width: 640, height: 480}\n"
         "    mount: {body: side, pose: {translation: [0, 0.05, 0], rpy_deg: [3, 0, 0]}}\n"
         "sensors:\n" +
         sensors +
         "controller:\n"
         "  plugin: regulator\n"
         "  params: {combination: mean}\n"
         "  gain: 0.5\n";
}

std::string points_sensor(const std::string& name, const std::string& camera, const std::string& role = "primary") {
  return "  - {name: " + name + ", plugin: camera_points, camera: " + camera + ", role: " + role +
         ", params: {target: square, depth: current}}\n";
}

// The SetupError message of building the run, or "" when it was accepted.
std::string setup_error(const scene::Scene& scene) {
  const loader::PluginRegistry registry = host::registry_for(scene);
  try {
    host::Simulation sim(scene, registry);
  } catch (const host::SetupError& e) {
    return e.what();
  }
  return "";
}

TEST(HostSetup, SensorOnAFixedCameraIsRefused) {
  struct Case {
    std::string sensors;
    std::string refused_sensor;  // "sensors[i] (name)"
    std::string needle;          // where its map starts in the YAML
    std::string camera;
  };
  const std::vector<Case> cases = {
      // The only sensor, on the tripod's camera.
      {points_sensor("q", "scene_cam"), "sensors[0] (q)", "{name: q", "scene_cam"},
      // Beside a good sensor, as a secondary one: the role does not matter.
      {points_sensor("p", "camera") + points_sensor("q", "scene_cam", "secondary"), "sensors[1] (q)", "{name: q",
       "scene_cam"},
      // Carried by the tripod's camera: still fixed.
      {points_sensor("p", "camera") + points_sensor("r", "scene_top"), "sensors[1] (r)", "{name: r", "scene_top"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.refused_sensor + " on " + c.camera);
    const std::string yaml = mounts_yaml(c.sensors);
    const scene::Scene scene = scene::load_scene_from_string(yaml, kVirtual);
    const std::string error = setup_error(scene);
    ASSERT_FALSE(error.empty()) << "a sensor on the fixed camera '" << c.camera << "' was accepted";
    const std::string prefix = kVirtual + ":" + line_column(yaml, c.needle) + ": " + c.refused_sensor + ": ";
    EXPECT_EQ(error.rfind(prefix, 0), 0u) << "expected the prefix '" << prefix << "', got: " << error;
    EXPECT_NE(error.find("camera '" + c.camera + "' does not move with the controlled camera 'camera'"),
              std::string::npos)
        << error;
  }
}

TEST(HostSetup, SensorOnACameraCarriedByTheControlledOneIsAccepted) {
  // side_top is carried by side, carried by camera: two mounts to the control frame.
  for (const std::string& sensors :
       {points_sensor("q", "side"), points_sensor("p", "camera") + points_sensor("q", "side_top")}) {
    SCOPED_TRACE(sensors);
    const scene::Scene scene = scene::load_scene_from_string(mounts_yaml(sensors), kVirtual);
    const loader::PluginRegistry registry = host::registry_for(scene);
    try {
      host::Simulation sim(scene, registry);
      const host::RunResult& r = sim.run();
      EXPECT_TRUE(r.summary.converged) << r.summary.reason << ": " << r.summary.message;
      EXPECT_LT(r.summary.final_translation_error_m, 1e-4);
    } catch (const host::SetupError& e) {
      ADD_FAILURE() << "refused: " << e.what();
    }
  }
}

// --- stop.at_convergence ------------------------------------------------------

host::RunResult run(const scene::Scene& scene) {
  const loader::PluginRegistry registry = host::registry_for(scene);
  host::Simulation sim(scene, registry);
  return sim.run();
}

scene::Scene ibvs_mean(const std::string& stop) {
  return scene::load_scene_from_string("include: ../../../scenes/square_ibvs_mean.yaml\nstop: " + stop + "\n",
                                       kVirtual);
}

// First iteration of the streak of |e| < threshold that lasts to the end of the log; -1 if the last row is above.
long streak_start(const std::vector<double>& error_norm, double threshold) {
  long since = -1;
  for (std::size_t i = error_norm.size(); i-- > 0;) {
    if (!(error_norm[i] < threshold)) break;
    since = static_cast<long>(i);
  }
  return since;
}

TEST(HostSetup, AtConvergenceFalseRunsToTheIterationLimit) {
  const scene::Scene scene = ibvs_mean("{max_iterations: 800, at_convergence: false}");
  ASSERT_FALSE(scene.stop.at_convergence);
  const double threshold = scene.stop.error_norm;
  const host::RunResult r = run(scene);
  const auto& sum = r.summary;
  EXPECT_TRUE(sum.converged) << sum.reason << ": " << sum.message;
  EXPECT_EQ(sum.reason, "converged");
  EXPECT_EQ(sum.iterations, 800);
  ASSERT_EQ(r.log.num_rows(), 800u);
  const std::vector<double> e = r.log.column("error_norm");
  const long since = streak_start(e, threshold);
  ASSERT_GT(since, 0) << "the run did not converge within 800 iterations: the test needs one that does";
  ASSERT_LT(since, 700) << "the run converged too late to show that it kept going";
  EXPECT_NE(sum.message.find("since iteration " + std::to_string(since)), std::string::npos)
      << "log: |e| < " << threshold << " from iteration " << since << "; message: " << sum.message;
  EXPECT_NE(sum.message.find("800 iterations"), std::string::npos) << sum.message;

  // The default rule stops at the first iteration below the threshold, the
  // same one here (|e| decreases), with the same log up to there.
  const host::RunResult stopped = run(ibvs_mean("{max_iterations: 800}"));
  EXPECT_EQ(stopped.summary.reason, "converged");
  EXPECT_EQ(stopped.summary.iterations, since);
  ASSERT_EQ(stopped.log.num_rows(), static_cast<std::size_t>(since) + 1);
  const std::vector<double> e_stopped = stopped.log.column("error_norm");
  for (long i = 0; i <= since; ++i) ASSERT_EQ(e_stopped[i], e[i]) << "iteration " << i;
  // Kept going, the camera only got closer.
  EXPECT_LE(sum.final_translation_error_m, stopped.summary.final_translation_error_m);
}

TEST(HostSetup, AtConvergenceFalseRunsToTheTimeLimit) {
  // 0.04 s per iteration: 32.02 s is passed after 801 iterations (a margin off the 800th's 32 s).
  const scene::Scene scene = ibvs_mean("{max_iterations: 100000, max_time: 32.02, at_convergence: false}");
  const host::RunResult r = run(scene);
  EXPECT_EQ(r.summary.reason, "converged") << r.summary.message;
  EXPECT_EQ(r.summary.iterations, 801);
  const long since = streak_start(r.log.column("error_norm"), scene.stop.error_norm);
  ASSERT_GT(since, 0);
  EXPECT_NE(r.summary.message.find("since iteration " + std::to_string(since)), std::string::npos)
      << r.summary.message;
  EXPECT_NE(r.summary.message.find("the maximum time"), std::string::npos) << r.summary.message;
}

TEST(HostSetup, AtConvergenceFalseWithoutConvergenceIsMaxIterations) {
  const scene::Scene scene = ibvs_mean("{max_iterations: 50, at_convergence: false}");
  const host::RunResult r = run(scene);
  const std::vector<double> e = r.log.column("error_norm");
  ASSERT_EQ(e.size(), 50u);
  ASSERT_GT(e.back(), scene.stop.error_norm) << "the run converged in 50 iterations: the test needs one that does not";
  EXPECT_FALSE(r.summary.converged);
  EXPECT_EQ(r.summary.reason, "max_iterations") << r.summary.message;
  EXPECT_EQ(r.summary.iterations, 50);
  EXPECT_NE(r.summary.message.find("50 iterations"), std::string::npos) << r.summary.message;
  EXPECT_EQ(r.summary.message.find("since iteration"), std::string::npos) << r.summary.message;
}

}  // namespace
}  // namespace servosim
