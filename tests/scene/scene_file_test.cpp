// The files a scene names (engine/scene/src/scene_file.cpp): the scene file,
// its includes and mesh files must be regular files within their size limit
// (servosim/scene/limits.hpp), checked before they are opened; a path holds no
// control character. Each refusal is marked at the entry that names the file
// and says what the file is. (Regressions of the scene fuzzer's findings: a
// directory, FIFO or device read as "no such file"; a 1 GiB include read
// whole, then parsed; a control character in a path shown raw.)
#include "servosim/scene/scene_loader.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>

#include "scene_test_util.hpp"
#include "servosim/scene/limits.hpp"

namespace servosim::scene {
namespace {

namespace fs = std::filesystem;
using testing::load_error;
using testing::position_of;
using testing::TempDir;

std::string normal(const fs::path& p) { return p.lexically_normal().string(); }

// A sparse file: its size without a block written (reading it would be slow).
void make_sparse(const fs::path& file, std::uintmax_t size) {
  std::ofstream(file, std::ios::binary).close();
  fs::resize_file(file, size);
}

void make_fifo(const fs::path& file) { ASSERT_EQ(::mkfifo(file.c_str(), 0600), 0) << file; }

// The include entry's error: key, mark at the entry, and the detail's words.
void expect_include_refused(const TempDir& dir, const std::string& entry, const std::string& words) {
  SCOPED_TRACE(entry);
  const std::string text = "seed: 1\ninclude: " + entry + "\n";
  const SceneError e = load_error(text, (dir.path() / "top.yaml").string());
  EXPECT_EQ(e.key(), "include");
  EXPECT_EQ(e.mark().file, (dir.path() / "top.yaml").string());
  EXPECT_EQ(e.mark().line, 2);
  EXPECT_EQ(e.mark().column, 10);
  EXPECT_NE(e.detail().find(words), std::string::npos) << e.what();
  EXPECT_EQ(e.detail().find("no such file"), std::string::npos) << e.what();
}

TEST(SceneFile, AnIncludeThatIsNotARegularFileIsRefusedAsWhatItIs) {
  TempDir dir;
  fs::create_directories(dir.path() / "sub.yaml");
  make_fifo(dir.path() / "pipe.yaml");  // opened, it would block the loader
  expect_include_refused(dir, "sub.yaml", "it is a directory, expected a file");
  expect_include_refused(dir, "pipe.yaml", "it is a FIFO (named pipe), expected a file");
  expect_include_refused(dir, "/dev/null", "it is a character device, expected a file");
  expect_include_refused(dir, "/dev/zero", "it is a character device, expected a file");
}

TEST(SceneFile, AMissingIncludeSaysNoSuchFileAndWhereItLooked) {
  TempDir dir;
  const SceneError e = load_error("include: nope.yaml\n", (dir.path() / "top.yaml").string());
  EXPECT_EQ(e.detail(), "cannot read included file 'nope.yaml' (looked for " + normal(dir.path() / "nope.yaml") +
                            "): no such file");
}

TEST(SceneFile, AHugeIncludeIsRefusedWithoutBeingRead) {
  TempDir dir;
  make_sparse(dir.path() / "big.yaml", std::uintmax_t{1} << 30);
  // Read, it would take seconds and gigabytes (the loader used to); refused
  // on its size, it takes a stat.
  expect_include_refused(dir, "big.yaml", "it is 1 GiB, larger than the 16 MiB a scene file may have");
  make_sparse(dir.path() / "just_over.yaml", limits::kMaxSceneFileBytes + 1);
  expect_include_refused(dir, "just_over.yaml", "larger than the 16 MiB a scene file may have");
}

TEST(SceneFile, TheSceneFileItselfIsCheckedTheSameWay) {
  TempDir dir;
  fs::create_directories(dir.path() / "d.yaml");
  make_fifo(dir.path() / "p.yaml");
  make_sparse(dir.path() / "big.yaml", std::uintmax_t{1} << 30);
  const struct {
    std::string file, words;
  } cases[] = {
      {(dir.path() / "d.yaml").string(), "cannot read the scene file: it is a directory, expected a file"},
      {(dir.path() / "p.yaml").string(), "cannot read the scene file: it is a FIFO (named pipe), expected a file"},
      {(dir.path() / "big.yaml").string(), "cannot read the scene file: it is 1 GiB, larger than the 16 MiB"},
      {(dir.path() / "none.yaml").string(), "cannot read the scene file: no such file"},
      {(dir.path() / "none.yaml" / "x.yaml").string(), "cannot read the scene file: no such file"},
      {(dir.path() / std::string(5000, 'p')).string(), "the path is"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.file.substr(0, 200));
    try {
      load_scene(c.file);
      ADD_FAILURE() << "loaded";
    } catch (const SceneError& e) {
      EXPECT_EQ(e.mark().line, 0);  // a whole file: nothing to point into
      EXPECT_NE(e.detail().find(c.words), std::string::npos) << e.what();
    }
  }
}

TEST(SceneFile, AControlCharacterInAPathIsRefusedAndShownEscaped) {
  TempDir dir;
  const std::string top = (dir.path() / "top.yaml").string();
  // YAML's escapes write the byte: \x01 and \0 (a NUL would cut the path
  // short where the system reads it).
  for (const char* entry : {"\"bad\\x01name.yaml\"", "\"nul\\0byte.yaml\"", "\"new\\nline.yaml\""}) {
    SCOPED_TRACE(entry);
    const SceneError e = load_error(std::string("include: ") + entry + "\n", top);
    EXPECT_EQ(e.key(), "include");
    EXPECT_EQ(e.mark().line, 1);
    EXPECT_EQ(e.mark().column, 10);
    const std::string what = e.what();
    EXPECT_NE(what.find("without control characters"), std::string::npos) << what;
    EXPECT_NE(what.find("\\x"), std::string::npos) << what;  // shown as \xNN
    for (char c : what) EXPECT_FALSE(static_cast<unsigned char>(c) < 0x20 && c != '\n') << what;
  }
}

TEST(SceneFile, MeshFilesAreCheckedAtTheShapesFileValue) {
  TempDir dir;
  fs::create_directories(dir.path() / "meshes/dir.obj");
  make_fifo(dir.path() / "meshes/pipe.obj");
  make_sparse(dir.path() / "meshes/huge.obj", limits::kMaxMeshFileBytes + 1);
  dir.write("meshes/ok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const auto scene_with = [](const std::string& file) {
    return "world:\n  bodies:\n    - name: b\n      shape: {type: mesh, file: " + file +
           "}\ntargets: []\nsensors: []\n";
  };
  const struct {
    std::string file, words;
  } cases[] = {
      {"meshes/dir.obj", "it is a directory, expected a file"},
      {"meshes/pipe.obj", "it is a FIFO (named pipe), expected a file"},
      {"meshes/huge.obj", "larger than the 256 MiB a mesh file may have"},
      {"/dev/zero", "it is a character device, expected a file"},
      {"meshes/none.obj", "no mesh file 'meshes/none.obj'"},
  };
  const std::string top = (dir.path() / "top.yaml").string();
  for (const auto& c : cases) {
    SCOPED_TRACE(c.file);
    const std::string text = scene_with(c.file);
    const SceneError e = load_error(text, top);
    EXPECT_EQ(e.key(), "world.bodies[0].shape.file") << e.what();
    EXPECT_EQ(e.mark().line, position_of(text, c.file).line);
    EXPECT_EQ(e.mark().column, position_of(text, c.file).column);
    EXPECT_NE(e.detail().find(c.words), std::string::npos) << e.what();
  }
  // A regular mesh passes the loader, and its mark is kept for whoever reads it.
  const std::string ok = scene_with("meshes/ok.obj");
  const SceneError later = load_error(ok, top);  // refused for the empty sensors, after the mesh
  EXPECT_EQ(later.key(), "sensors");
  const std::string good = "world:\n  bodies:\n    - name: b\n      shape: {type: mesh, file: meshes/ok.obj}\n"
                           "targets: [{name: t, body: b, points: [[0, 0, 0]]}]\n"
                           "cameras: [{name: c, intrinsics: {fx: 1, fy: 1, cx: 0, cy: 0, width: 1, height: 1},\n"
                           "           initial_wMc: {}, desired_wMc: {}}]\n"
                           "sensors: [{name: s, plugin: p, camera: c}]\ncontroller: {plugin: r, gain: 0.5}\n";
  const Scene s = load_scene_from_string(good, top);
  EXPECT_EQ(s.bodies[0].shape.mesh_file, normal(dir.path() / "meshes/ok.obj"));
  EXPECT_EQ(s.bodies[0].shape.mesh_mark.file, top);
  EXPECT_EQ(s.bodies[0].shape.mesh_mark.line, 4);
  EXPECT_EQ(s.bodies[0].shape.mesh_mark.column, position_of(good, "meshes/ok.obj").column);
}

TEST(SceneFile, IncludeChainsAreBoundedInDepthAndInCount) {
  TempDir dir;
  // 20 files in a row: the 17th is one too deep.
  for (int i = 0; i < 20; ++i)
    dir.write("c" + std::to_string(i) + ".yaml", "include: c" + std::to_string(i + 1) + ".yaml\n");
  const SceneError deep = load_error("include: c0.yaml\n", (dir.path() / "top.yaml").string());
  EXPECT_NE(deep.detail().find("includes nested deeper than 16 files"), std::string::npos) << deep.what();
  EXPECT_EQ(deep.mark().file, normal(dir.path() / "c14.yaml"));
  // The chain that led there: 15 include entries, 8 shown, then the outermost.
  EXPECT_EQ(deep.included_from().size(), 15u);
  EXPECT_EQ(deep.included_from().back().file, (dir.path() / "top.yaml").string());
  EXPECT_NE(std::string(deep.what()).find("\n  ... (6 more)\n  included from " + (dir.path() / "top.yaml").string()),
            std::string::npos)
      << deep.what();

  // Eight includes of eight includes of ...: 8^4 loads, refused at 256.
  for (int level = 0; level < 4; ++level) {
    std::string list;
    for (int i = 0; i < 8; ++i) list += (i ? ", d" : "d") + std::to_string(level + 1) + ".yaml";
    dir.write("d" + std::to_string(level) + ".yaml", "include: [" + list + "]\n");
  }
  dir.write("d4.yaml", "seed: 2\n");
  const SceneError wide = load_error("include: d0.yaml\n", (dir.path() / "top.yaml").string());
  EXPECT_NE(wide.detail().find("more than 256 included files"), std::string::npos) << wide.what();
}

}  // namespace
}  // namespace servosim::scene
