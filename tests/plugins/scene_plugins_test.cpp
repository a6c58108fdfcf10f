// A scene's plugins, end to end: the scene names them, the host's registry
// (servosim/host/plugin_resolver.hpp) searches the scene's directory, its
// plugin_path and SERVOSIM_PLUGIN_PATH, and a plugin the run cannot use is
// an error naming the scene file, line and column and the entry.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include "fixtures.hpp"
#include "servosim/host/model.hpp"
#include "servosim/host/simulation.hpp"
#include "servosim/scene/scene_loader.hpp"

namespace servosim {
namespace {

namespace fs = std::filesystem;
using test::fixture_dir;
using test::fixture_file;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

struct SceneDir {
  SceneDir() : path(fs::temp_directory_path() / ("servosim_scene_plugins_" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~SceneDir() { fs::remove_all(path); }
  std::string write(const std::string& text) const {
    const std::string file = (path / "scene.yaml").string();
    std::ofstream(file) << text;
    return file;
  }
  fs::path path;
};

// SERVOSIM_PLUGIN_PATH for one test, restored after.
class EnvPath {
 public:
  explicit EnvPath(const std::string& value) {
    if (const char* old = std::getenv("SERVOSIM_PLUGIN_PATH")) old_ = old;
    ::setenv("SERVOSIM_PLUGIN_PATH", value.c_str(), 1);
  }
  ~EnvPath() {
    if (old_) ::setenv("SERVOSIM_PLUGIN_PATH", old_->c_str(), 1);
    else ::unsetenv("SERVOSIM_PLUGIN_PATH");
  }

 private:
  std::optional<std::string> old_;
};

// One sensor line (flow style: its map and its plugin name share the line),
// the controller, and the fixtures' directories on plugin_path.
std::string scene_text(const std::string& sensor_line) {
  return "world:\n"
         "  bodies:\n"
         "    - name: target\n"
         "targets:\n"
         "  - {name: square, body: target, points: [[0, 0, 0]]}\n"
         "cameras:\n"
         "  - name: camera\n"
         "    intrinsics: {fx: 800, fy: 800, cx: 320, cy: 240, width: 640, height: 480}\n"
         "    relative_to: target\n"
         "    initial_cMo: {translation: [0, 0, 1]}\n"
         "    desired_cMo: {translation: [0, 0, 0.5]}\n"
         "sensors:\n" +
         sensor_line +
         "\n"
         "controller: {plugin: good_controller, gain: 0.5}\n"
         "plugin_path: [" +
         fixture_dir("good_sensor") + ", " + fixture_dir("good_controller") + "]\n";
}

constexpr int kSensorLine = 13;  // the line of `sensor_line` in scene_text()

// The SetupError a Simulation of `file` throws while it resolves its plugins.
std::string setup_error(const std::string& file) {
  const scene::Scene scene = scene::load_scene(file);
  const loader::PluginRegistry registry = host::registry_for(scene);
  try {
    host::Simulation sim(scene, registry);
  } catch (const host::SetupError& e) {
    return e.what();
  }
  ADD_FAILURE() << "the simulation of " << file << " was set up";
  return "";
}

TEST(ScenePlugins, UnknownPluginNamesTheSceneFileLineAndEntry) {
  SceneDir dir;
  const std::string file = dir.write(scene_text("  - {name: points, plugin: good_sensr, camera: camera}"));
  const std::string e = setup_error(file);
  EXPECT_EQ(e.rfind(file + ":" + std::to_string(kSensorLine) + ":", 0), 0u) << e;
  EXPECT_TRUE(contains(e, "sensors[0] (points)")) << e;
  EXPECT_TRUE(contains(e, "no plugin named 'good_sensr'")) << e;
  EXPECT_TRUE(contains(e, "known plugins: ")) << e;
  EXPECT_TRUE(contains(e, "good_sensor")) << e;  // what the user probably meant is listed
  EXPECT_TRUE(contains(e, dir.path.string())) << e;  // the scene's directory was searched
}

TEST(ScenePlugins, PluginOfTheWrongKindIsAnError) {
  SceneDir dir;
  const std::string file = dir.write(scene_text("  - {name: points, plugin: good_controller, camera: camera}"));
  const std::string e = setup_error(file);
  EXPECT_EQ(e.rfind(file + ":" + std::to_string(kSensorLine) + ":", 0), 0u) << e;
  EXPECT_TRUE(contains(e, "plugin 'good_controller' (" + fixture_file("good_controller") +
                              ") is a controller, not a sensor"))
      << e;
}

TEST(ScenePlugins, UnknownParameterIsMarkedAtItsKeyInTheScene) {
  SceneDir dir;
  const std::string line = "  - {name: points, plugin: good_sensor, camera: camera, params: {target: square, gainn: 1}}";
  const std::string file = dir.write(scene_text(line));
  const std::string e = setup_error(file);
  const std::string at = file + ":" + std::to_string(kSensorLine) + ":" + std::to_string(line.find("gainn") + 1);
  EXPECT_TRUE(contains(e, at + ": sensors[0].params.gainn: unknown parameter of plugin 'good_sensor'")) << e;
  EXPECT_TRUE(contains(e, "(did you mean 'gain'?)")) << e;
}

TEST(ScenePlugins, SearchesTheScenesDirectoryBeforeTheEnvironment) {
  SceneDir dir;
  // A copy next to the scene, and the original through SERVOSIM_PLUGIN_PATH.
  fs::copy_file(fixture_file("good_sensor"), dir.path / "good_sensor.so");
  const EnvPath env(fixture_dir("good_sensor"));
  std::string text = scene_text("  - {name: points, plugin: good_sensor, camera: camera, params: {target: square}}");
  text.replace(text.find(fixture_dir("good_sensor") + ", "), fixture_dir("good_sensor").size() + 2, "");
  const scene::Scene scene = scene::load_scene(dir.write(text));
  ASSERT_EQ(scene.plugin_path.size(), 1u);

  const loader::PluginRegistry registry = host::registry_for(scene);
  const auto& path = registry.search_path();
  const auto index = [&](const std::string& d) {
    return std::find(path.begin(), path.end(), fs::path(d).lexically_normal().string()) - path.begin();
  };
  ASSERT_LT(index(dir.path.string()), static_cast<long>(path.size()));
  ASSERT_LT(index(fixture_dir("good_sensor")), static_cast<long>(path.size()));
  EXPECT_LT(index(fixture_dir("good_controller")), index(dir.path.string()));  // plugin_path first
  EXPECT_LT(index(dir.path.string()), index(fixture_dir("good_sensor")));      // then the scene's directory

  const loader::Plugin* sensor = registry.find("good_sensor");
  ASSERT_NE(sensor, nullptr);
  EXPECT_EQ(sensor->file, (dir.path / "good_sensor.so").string());
  ASSERT_NE(registry.find("good_controller"), nullptr);
  // The environment's copy is refused as a duplicate, both files named.
  bool refused = false;
  for (const loader::Refusal& r : registry.refusals())
    refused = refused || (r.file == fixture_file("good_sensor") &&
                          contains(r.reason, "already loaded from " + (dir.path / "good_sensor.so").string()));
  EXPECT_TRUE(refused);
}

}  // namespace
}  // namespace servosim
