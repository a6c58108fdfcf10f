// A plugin that fails or returns non-finite values stops the run cleanly:
// the summary says plugin_error (or feature_lost) with the plugin's message,
// and nothing non-finite reaches the controller or the camera.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "servosim/host/model.hpp"
#include "servosim/host/simulation.hpp"
#include "servosim/scene/scene_loader.hpp"

namespace servosim {
namespace {

// The standard square task; `extra_sensor` and `controller` are YAML lines.
scene::Scene make_scene(const std::string& extra_sensor, const std::string& controller) {
  const std::string yaml = "include: ../../../scenes/common/square_world.yaml\n"
                           "name: faults\n"
                           "sensors:\n"
                           "  - {name: p, plugin: camera_points, camera: camera, params: {target: square}}\n" +
                           extra_sensor + "controller:\n" + controller;
  return scene::load_scene_from_string(yaml, std::string(SERVOSIM_TEST_SCENES) + "/faults.yaml");
}

const std::string kRegulator = "  plugin: regulator\n  params: {combination: current}\n  gain: 0.5\n";

output::Summary run(const scene::Scene& scene) {
  const loader::PluginRegistry registry = host::registry_for(scene, {SERVOSIM_TEST_FIXTURE_DIR});
  host::Simulation sim(scene, registry);
  const host::RunResult& r = sim.run();
  EXPECT_TRUE(r.finished);
  // The camera never received a non-finite twist.
  EXPECT_TRUE(sim.wMc().matrix().allFinite());
  return r.summary;
}

std::string faulty_sensor(const std::string& fault) {
  return "  - {name: f, plugin: faulty_sensor, camera: camera, role: secondary, params: {fault: " + fault +
         ", after: 3}}\n";
}

TEST(PluginFaults, SensorErrorStopsWithItsMessage) {
  const output::Summary s = run(make_scene(faulty_sensor("error"), kRegulator));
  EXPECT_FALSE(s.converged);
  EXPECT_EQ(s.reason, "plugin_error");
  EXPECT_NE(s.message.find("faulty_sensor: simulated failure"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("sensor 'f'"), std::string::npos) << s.message;
  EXPECT_EQ(s.iterations, 3);
}

TEST(PluginFaults, SensorLossIsFeatureLost) {
  const output::Summary s = run(make_scene(faulty_sensor("lost"), kRegulator));
  EXPECT_EQ(s.reason, "feature_lost");
  EXPECT_NE(s.message.find("simulated loss"), std::string::npos) << s.message;
}

TEST(PluginFaults, NonFiniteFeatureIsCaught) {
  const output::Summary s = run(make_scene(faulty_sensor("nan_s"), kRegulator));
  EXPECT_EQ(s.reason, "plugin_error");
  EXPECT_NE(s.message.find("non-finite"), std::string::npos) << s.message;
  EXPECT_EQ(s.iterations, 3);
}

// A non-finite s* is bad input, found before the run: the sensor's entry
// in the scene is named, file:line:col.
TEST(PluginFaults, NonFiniteDesiredFeaturesAreMarkedAtTheSensorsEntry) {
  const scene::Scene scene = make_scene(faulty_sensor("nan_s_star"), kRegulator);
  const loader::PluginRegistry registry = host::registry_for(scene, {SERVOSIM_TEST_FIXTURE_DIR});
  try {
    host::Simulation sim(scene, registry);
    FAIL() << "a NaN in s* was accepted";
  } catch (const host::SetupError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(std::string(SERVOSIM_TEST_SCENES) + "/faults.yaml:5:5: sensors[1] (f): ", 0), 0u) << what;
    EXPECT_NE(what.find("sensor 'f' returned a non-finite value in s*: feature f_f (row 0) (nan) at the desired pose"),
              std::string::npos)
        << what;
  }
}

TEST(PluginFaults, NonFiniteInteractionMatrixIsCaught) {
  const output::Summary s = run(make_scene(faulty_sensor("nan_L"), kRegulator));
  EXPECT_EQ(s.reason, "plugin_error");
  EXPECT_NE(s.message.find("non-finite"), std::string::npos) << s.message;
}

TEST(PluginFaults, ControllerErrorStopsWithItsMessage) {
  const output::Summary s =
      run(make_scene("", "  plugin: faulty_controller\n  params: {fault: error, after: 4}\n  gain: 0.5\n"));
  EXPECT_EQ(s.reason, "plugin_error");
  EXPECT_NE(s.message.find("faulty_controller: simulated failure"), std::string::npos) << s.message;
  EXPECT_EQ(s.iterations, 4);
}

TEST(PluginFaults, NonFiniteVelocityIsCaught) {
  const output::Summary s =
      run(make_scene("", "  plugin: faulty_controller\n  params: {fault: nan, after: 2}\n  gain: 0.5\n"));
  EXPECT_EQ(s.reason, "plugin_error");
  EXPECT_NE(s.message.find("non-finite velocity"), std::string::npos) << s.message;
  EXPECT_EQ(s.iterations, 2);
}

// The fixtures themselves behave until told otherwise: with fault none the
// square task converges although a secondary sensor is attached.
TEST(PluginFaults, HarmlessFixtureConverges) {
  const output::Summary s = run(make_scene(faulty_sensor("none"), kRegulator));
  EXPECT_TRUE(s.converged) << s.reason << ": " << s.message;
}

}  // namespace
}  // namespace servosim
