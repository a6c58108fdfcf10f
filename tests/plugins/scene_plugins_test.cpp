// A scene's plugins, end to end: the scene names them, the host's registry
// (servosim/host/model.hpp registry_for) loads those alone from --plugin-path,
// the scene's plugin_path and SERVOSIM_PLUGIN_PATH, and a plugin the run
// cannot use is an error naming the scene file, line and column and the entry.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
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
  EXPECT_TRUE(contains(e, "plugin libraries there: ")) << e;
  EXPECT_TRUE(contains(e, "good_sensor")) << e;  // what the user probably meant is listed
  EXPECT_FALSE(contains(e, dir.path.string() + ",")) << e;  // the scene's directory is not searched unless named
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

// The trust rule (docs/scene-format.md): a library beside a scene is not
// searched because it is there; the scene's plugin_path must name the
// directory ("." is the scene's own).
TEST(ScenePlugins, TheScenesDirectoryIsSearchedOnlyWhenItsPluginPathSaysSo) {
  SceneDir dir;
  fs::copy_file(fixture_file("good_sensor"), dir.path / "good_sensor.so");
  std::string text = scene_text("  - {name: points, plugin: good_sensor, camera: camera, params: {target: square}}");
  text.replace(text.find(fixture_dir("good_sensor") + ", "), fixture_dir("good_sensor").size() + 2, "");
  const std::string e = setup_error(dir.write(text));
  EXPECT_TRUE(contains(e, "no plugin named 'good_sensor'")) << e;
  EXPECT_TRUE(contains(e, "looked for good_sensor.so and libgood_sensor.so in:")) << e;
  EXPECT_FALSE(contains(e, dir.path.string() + ",")) << "the scene's directory was searched: " << e;

  text.replace(text.find("plugin_path: ["), 14, "plugin_path: [., ");
  const scene::Scene scene = scene::load_scene(dir.write(text));
  const loader::PluginRegistry registry = host::registry_for(scene);
  const loader::Plugin* sensor = registry.find("good_sensor");
  ASSERT_NE(sensor, nullptr);
  EXPECT_EQ(sensor->file, (dir.path / "good_sensor.so").string());
  EXPECT_TRUE(registry.refusals().empty());
}

// A run opens only the libraries its scene names: another library in the
// same directory is never loaded, so its code never runs.
TEST(ScenePlugins, ARunLoadsOnlyTheLibrariesItsSceneNames) {
  SceneDir dir;
  fs::copy_file(fixture_file("good_sensor"), dir.path / "good_sensor.so");
  fs::copy_file(fixture_dir("marker_library") + "/marker_library.so", dir.path / "stray.so");
  const fs::path marker = dir.path / "loaded.txt";
  const EnvPath env(dir.path.string());  // the directory is on the search path
  ::setenv("SERVOSIM_TEST_MARKER", marker.c_str(), 1);
  std::string text = scene_text("  - {name: points, plugin: good_sensor, camera: camera, params: {target: square}}");
  const std::string file = dir.write(text);
  {
    const scene::Scene scene = scene::load_scene(file);
    host::Simulation sim(scene, host::registry_for(scene));
  }
  const std::string cli = std::string(SERVOSIM_CLI) + " check " + file + " > /dev/null 2>&1";
  EXPECT_EQ(std::system(cli.c_str()), 0);
  EXPECT_FALSE(fs::exists(marker)) << "a library the scene does not name was loaded";
  // `servosim plugins` scans everything (and so loads it: the marker appears).
  const std::string list = std::string(SERVOSIM_CLI) + " plugins > /dev/null 2>&1";
  EXPECT_EQ(std::system(list.c_str()), 0);
  EXPECT_TRUE(fs::exists(marker));
  ::unsetenv("SERVOSIM_TEST_MARKER");
}

// `servosim plugins` probes each library in a child process: one that aborts
// when loaded is listed as refused, and the listing goes on.
TEST(ScenePlugins, ALibraryThatCrashesWhenLoadedDoesNotEndThePluginListing) {
  const std::string out = (fs::temp_directory_path() / ("servosim_plugins_" + std::to_string(::getpid()))).string();
  const std::string cmd = std::string(SERVOSIM_CLI) + " plugins --plugin-path " + fixture_dir("crashing_library") +
                          " --plugin-path " + fixture_dir("good_sensor") + " > " + out + " 2>&1";
  const int status = std::system(cmd.c_str());
  std::ifstream in(out);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  fs::remove(out);
  EXPECT_EQ(status, 0) << text;
  EXPECT_TRUE(contains(text, "good_sensor (sensor, version 2.1)")) << text;
  EXPECT_TRUE(contains(text, fixture_dir("crashing_library") + "/crashing_library.so: loading it crashed the probe "
                             "process (signal 6, Aborted): not loaded"))
      << text;
}

// A file named after the plugin must declare that plugin.
TEST(ScenePlugins, AFileNamedAfterAPluginMustDeclareIt) {
  SceneDir dir;
  fs::copy_file(fixture_file("good_controller"), dir.path / "good_sensor.so");
  std::string text = scene_text("  - {name: points, plugin: good_sensor, camera: camera, params: {target: square}}");
  text.replace(text.find(fixture_dir("good_sensor") + ", "), fixture_dir("good_sensor").size() + 2, "");
  text.replace(text.find("plugin_path: ["), 14, "plugin_path: [., ");
  const std::string e = setup_error(dir.write(text));
  EXPECT_TRUE(contains(e, "declares the plugin 'good_controller'")) << e;
}

}  // namespace
}  // namespace servosim
