// include: merging (maps key by key, lists and scalars replaced, null
// removes), nested includes, cycles, and error marks that point into the file
// where the offending node is.
#include "servosim/scene/scene_loader.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "scene_test_util.hpp"

namespace servosim::scene {
namespace {

using testing::load_error;
using testing::position_of;
using testing::TempDir;

std::string normal(const std::filesystem::path& p) { return p.lexically_normal().string(); }

// Everything a scene needs, for files that include it.
const char* const kBase = R"(name: base
seed: 1
world:
  bodies:
    - name: target
    - name: other
targets:
  - {name: square, body: target, points: [[0, 0, 0]]}
cameras:
  - name: camera
    intrinsics: {fx: 800, fy: 800, cx: 320, cy: 240, width: 640, height: 480}
    relative_to: target
    initial_cMo: {translation: [0, 0, 1]}
    desired_cMo: {translation: [0, 0, 0.5]}
sensors:
  - {name: points, plugin: camera_points, camera: camera, params: {depth: current}}
controller:
  plugin: regulator
  params: {combination: current, extra: 1}
  gain: 0.5
stop: {max_iterations: 100}
plugin_path: [plugins]
)";

TEST(SceneInclude, MapsMergeKeyByKeyListsAndScalarsAreReplaced) {
  TempDir dir;
  dir.write("common/base.yaml", kBase);
  std::filesystem::create_directories(dir.path() / "common/plugins");
  const std::string top_text = R"(include: ../common/base.yaml
seed: 7
world:
  bodies:
    - name: target
      pose: {translation: [0, 0, 0.1]}
controller:
  params: {combination: desired}
  gain: {adaptive: {l0: 2, linf: 0.5, slope0: 10}}
stop: {error_norm: 1.0e-3}
)";
  const std::string top = dir.write("scenes/top.yaml", top_text);
  const Scene s = load_scene(top);

  EXPECT_EQ(s.name, "base");  // only the included file sets it
  EXPECT_EQ(s.seed, 7u);      // scalar: the including file wins
  ASSERT_EQ(s.bodies.size(), 1u);  // list: replaced, not appended
  EXPECT_TRUE(s.bodies[0].wMb.translation().isApprox(Vector3(0, 0, 0.1)));
  // The camera (from base) resolves against the body list of the merge.
  EXPECT_TRUE(s.cameras[0].wMc_desired.translation().isApprox(Vector3(0, 0, 0.1 - 0.5)));
  // Map: merged, key order of the first writer, values of the last.
  EXPECT_EQ(s.controller.plugin, "regulator");
  ASSERT_EQ(s.controller.params.size(), 2u);
  EXPECT_EQ(s.controller.params[0].key, "combination");
  EXPECT_EQ(s.controller.params[0].value, "desired");
  EXPECT_EQ(s.controller.params[1].key, "extra");
  EXPECT_EQ(s.controller.params[1].value, "1");
  // Each param's mark is in the file that wrote it.
  const std::string base_path = normal(dir.path() / "common/base.yaml");
  EXPECT_EQ(s.controller.params[0].mark.file, top);
  EXPECT_EQ(s.controller.params[0].mark.line, position_of(top_text, "desired}").line);
  EXPECT_EQ(s.controller.params[0].mark.column, position_of(top_text, "desired}").column);
  EXPECT_EQ(s.controller.params[1].mark.file, base_path);
  EXPECT_EQ(s.controller.params[1].mark.line, position_of(kBase, "1}").line);
  EXPECT_EQ(s.controller.params[1].mark.column, position_of(kBase, "1}").column);
  // A scalar replaced by a map.
  EXPECT_TRUE(s.controller.gain.adaptive);
  EXPECT_EQ(s.controller.gain.l0, 2.0);
  EXPECT_EQ(s.stop.error_norm, 1e-3);
  EXPECT_EQ(s.stop.max_iterations, 100);
  // Paths resolve against the file that wrote them; the scene's directory is the top file's.
  ASSERT_EQ(s.plugin_path.size(), 1u);
  EXPECT_EQ(s.plugin_path[0], normal(dir.path() / "common/plugins"));
  EXPECT_EQ(s.directory, normal(dir.path() / "scenes"));
  EXPECT_EQ(s.name, "base");
}

TEST(SceneInclude, ListOfIncludesInOrderAndNested) {
  TempDir dir;
  dir.write("rest.yaml", kBase);
  std::filesystem::create_directories(dir.path() / "plugins");
  dir.write("a.yaml", "include: rest.yaml\nname: from_a\nseed: 1\n");
  dir.write("sub/c.yaml", "name: from_c\noutput: {log: false}\n");
  dir.write("b.yaml", "include: [sub/c.yaml]\nseed: 2\n");
  const std::string top = dir.write("top.yaml", "include: [a.yaml, b.yaml]\n");
  const Scene s = load_scene(top);
  EXPECT_EQ(s.seed, 2u);           // b over a
  EXPECT_EQ(s.name, "from_c");     // c, through b, over a
  EXPECT_FALSE(s.output.log);      // c, two levels down
  EXPECT_EQ(s.controller.plugin, "regulator");  // rest, through a
}

TEST(SceneInclude, ADiamondIsNotACycle) {
  TempDir dir;
  dir.write("d.yaml", kBase);
  std::filesystem::create_directories(dir.path() / "plugins");
  dir.write("b.yaml", "include: d.yaml\nseed: 3\n");
  dir.write("c.yaml", "include: d.yaml\n");
  const std::string top = dir.write("top.yaml", "include: [b.yaml, c.yaml]\n");
  // c re-includes d after b: d's seed (1) comes back over b's.
  EXPECT_EQ(load_scene(top).seed, 1u);
}

TEST(SceneInclude, ErrorInIncludedFileIsMarkedThere) {
  TempDir dir;
  std::string base = kBase;
  base.replace(base.find("fx: 800"), 7, "fx: -800");
  dir.write("common/base.yaml", base);
  std::filesystem::create_directories(dir.path() / "common/plugins");
  const std::string top = dir.write("scenes/top.yaml", "include: ../common/base.yaml\nseed: 3\n");
  try {
    load_scene(top);
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.mark().file, normal(dir.path() / "common/base.yaml")) << e.what();
    EXPECT_EQ(e.mark().line, position_of(base, "-800").line);
    EXPECT_EQ(e.mark().column, position_of(base, "-800").column);
    EXPECT_EQ(e.key(), "cameras[0].intrinsics.fx");
    EXPECT_NE(e.detail().find("expected a number > 0"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("common/base.yaml:11:"), std::string::npos) << e.what();
  }
}

TEST(SceneInclude, UnknownKeyInIncludedFileIsMarkedThere) {
  TempDir dir;
  const std::string base = std::string(kBase) + "stopp: {}\n";
  dir.write("base.yaml", base);
  std::filesystem::create_directories(dir.path() / "plugins");
  const std::string top = dir.write("top.yaml", "include: base.yaml\n");
  const SceneError e = load_error(std::string("include: base.yaml\n"), top);
  EXPECT_EQ(e.mark().file, normal(dir.path() / "base.yaml"));
  EXPECT_EQ(e.mark().line, position_of(base, "stopp").line);
  EXPECT_EQ(e.mark().column, 1);
  EXPECT_EQ(e.key(), "stopp");
  EXPECT_NE(e.detail().find("did you mean 'stop'?"), std::string::npos);
}

TEST(SceneInclude, BadOverrideIsMarkedInTheIncludingFile) {
  TempDir dir;
  dir.write("base.yaml", kBase);
  std::filesystem::create_directories(dir.path() / "plugins");
  const std::string text = "include: base.yaml\ncontroller:\n  gain: fast\n";
  const std::string top = dir.write("top.yaml", text);
  const SceneError e = load_error(text, top);
  EXPECT_EQ(e.mark().file, top);
  EXPECT_EQ(e.mark().line, 3);
  EXPECT_EQ(e.mark().column, 9);
  EXPECT_EQ(e.key(), "controller.gain");
}

TEST(SceneInclude, MissingKeyAfterTheMergeIsMarkedAtTheIncludingMap) {
  TempDir dir;
  std::string base = kBase;
  base.replace(base.find("  gain: 0.5\n"), 12, "");
  dir.write("base.yaml", base);
  std::filesystem::create_directories(dir.path() / "plugins");
  const std::string text = "include: base.yaml\ncontroller:\n  plugin: other\n";
  const std::string top = dir.write("top.yaml", text);
  const SceneError e = load_error(text, top);
  EXPECT_EQ(e.key(), "controller.gain");
  EXPECT_EQ(e.mark().file, top);  // the merged controller map is the including file's
  EXPECT_EQ(e.mark().line, 3);
  EXPECT_EQ(e.mark().column, 3);
}

TEST(SceneInclude, NullRemovesAnIncludedKey) {
  TempDir dir;
  dir.write("base.yaml", kBase);
  std::filesystem::create_directories(dir.path() / "plugins");
  const std::string top = dir.write("top.yaml", "include: base.yaml\ncontroller:\n  params: {extra: ~}\n");
  const Scene s = load_scene(top);
  ASSERT_EQ(s.controller.params.size(), 1u);
  EXPECT_EQ(s.controller.params[0].key, "combination");
  // A null with nothing to remove is an empty value, refused.
  const std::string text = "include: base.yaml\nstop: {max_time: ~}\n";
  const SceneError e = load_error(text, dir.write("top2.yaml", text));
  EXPECT_EQ(e.key(), "stop.max_time");
  EXPECT_NE(e.detail().find("expected a number, got nothing"), std::string::npos) << e.what();
}

TEST(SceneInclude, CycleIsAnErrorNamingTheChain) {
  TempDir dir;
  const std::string a = dir.write("a.yaml", "include: b.yaml\n");
  const std::string b_text = "seed: 1\ninclude: [other.yaml, a.yaml]\n";
  const std::string b = dir.write("b.yaml", b_text);
  dir.write("other.yaml", "seed: 2\n");
  try {
    load_scene(a);
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.mark().file, b);  // where the cycle closes
    EXPECT_EQ(e.mark().line, 2);
    EXPECT_EQ(e.mark().column, position_of(b_text, "a.yaml").column);
    EXPECT_EQ(e.key(), "include[1]");
    EXPECT_EQ(e.detail(), "include cycle: " + a + " -> " + b + " -> " + a);
  }
}

TEST(SceneInclude, SelfIncludeIsACycle) {
  TempDir dir;
  const std::string a = dir.write("a.yaml", "include: ./a.yaml\n");
  const SceneError e = load_error("include: ./a.yaml\n", a);
  EXPECT_EQ(e.key(), "include");
  EXPECT_EQ(e.detail(), "include cycle: " + a + " -> " + a);
}

TEST(SceneInclude, MissingOrMalformedIncludes) {
  TempDir dir;
  const std::string top = (dir.path() / "top.yaml").string();
  const SceneError missing = load_error("seed: 1\ninclude: nope.yaml\n", top);
  EXPECT_EQ(missing.key(), "include");
  EXPECT_EQ(missing.mark().line, 2);
  EXPECT_EQ(missing.mark().column, 10);
  EXPECT_NE(missing.detail().find("cannot read included file 'nope.yaml'"), std::string::npos) << missing.what();

  const SceneError map = load_error("include: {a: 1}\n", top);
  EXPECT_NE(map.detail().find("expected a file name or a list of file names, got a map"), std::string::npos);
  const SceneError item = load_error("include: [a.yaml, [b]]\n", top);
  EXPECT_EQ(item.key(), "include[1]");
  const SceneError nested = load_error("world:\n  include: a.yaml\n", top);
  EXPECT_EQ(nested.key(), "world.include");  // only the top level includes

  dir.write("broken.yaml", "seed: [1\n");
  const SceneError syntax = load_error("include: broken.yaml\n", top);
  EXPECT_EQ(syntax.mark().file, normal(dir.path() / "broken.yaml"));
  EXPECT_NE(syntax.detail().find("YAML syntax error"), std::string::npos);

  dir.write("list.yaml", "- 1\n");
  const SceneError not_map = load_error("include: list.yaml\n", top);
  EXPECT_EQ(not_map.mark().file, normal(dir.path() / "list.yaml"));
  EXPECT_NE(not_map.detail().find("expected a map of scene keys"), std::string::npos);
}

TEST(SceneInclude, MeshInAnIncludedFileResolvesAgainstThatFile) {
  TempDir dir;
  dir.write("lib/meshes/part.obj", "# mesh\n");
  std::filesystem::create_directories(dir.path() / "lib/plugins");
  std::string base = kBase;
  base.replace(base.find("    - name: other\n"), 18,
               "    - name: other\n      shape: {type: mesh, file: meshes/part.obj}\n");
  dir.write("lib/base.yaml", base);
  const Scene s = load_scene_from_string("include: lib/base.yaml\n", (dir.path() / "top.yaml").string());
  ASSERT_EQ(s.bodies.size(), 2u);
  EXPECT_EQ(s.bodies[1].shape.mesh_file, normal(dir.path() / "lib/meshes/part.obj"));
  EXPECT_EQ(s.bodies[1].shape.scale, 1.0);
}

}  // namespace
}  // namespace servosim::scene
