// The servosim command as a user runs it: exit codes (0 converged, 1 not,
// 2 bad input), the files a run writes, error messages with file:line:col,
// byte-identical logs for the same scene and seed.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "run_servosim.hpp"
#include "read_file.hpp"

namespace {

namespace fs = std::filesystem;

const std::string kScenes = std::string(SERVOSIM_SOURCE_DIR) + "/scenes/";
const std::string kTestScenes = std::string(SERVOSIM_TEST_SCENES) + "/";

using Result = servosim::test::CommandResult;
using servosim::test::servosim;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(testing::TempDir()) / ("servosim_cli_" + name);
  fs::remove_all(d);
  return d;
}

TEST(Cli, RunWritesLogSummaryAndPlotsAndExitsZero) {
  const fs::path out = fresh_dir("run");
  const Result r = servosim("run " + kScenes + "square_ibvs_mean.yaml --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("converged"), std::string::npos) << r.output;
  for (const char* f : {"log.csv", "summary.json", "image_trajectories.png", "velocity.png", "camera_trajectory.png",
                        "error.png"}) {
    ASSERT_TRUE(fs::exists(out / f)) << f;
    EXPECT_GT(fs::file_size(out / f), 100u) << f;
    EXPECT_NE(r.output.find((out / f).string()), std::string::npos) << "the run lists " << f;
  }
  const std::string log = servosim::test::read_file(out / "log.csv");
  const std::string header = log.substr(0, log.find('\n'));
  for (const char* c : {"iteration,", ",time,", ",error_norm,", ",v_x,", ",v_y,", ",v_z,", ",w_x,", ",w_y,", ",w_z,"})
    EXPECT_NE(header.find(c), std::string::npos) << c;
  EXPECT_NE(servosim::test::read_file(out / "summary.json").find("\"converged\": true"), std::string::npos);
  // PNG signature.
  EXPECT_EQ(servosim::test::read_file(out / "velocity.png").substr(1, 3), "PNG");
}

TEST(Cli, SameSceneGivesByteIdenticalLog) {
  const fs::path a = fresh_dir("a"), b = fresh_dir("b");
  ASSERT_EQ(servosim("run -q --no-plots " + kScenes + "square_ibvs_current.yaml --out " + a.string()).code, 0);
  ASSERT_EQ(servosim("run -q --no-plots " + kScenes + "square_ibvs_current.yaml --out " + b.string()).code, 0);
  const std::string la = servosim::test::read_file(a / "log.csv");
  EXPECT_GT(la.size(), 1000u);
  EXPECT_EQ(la, servosim::test::read_file(b / "log.csv"));
  EXPECT_EQ(servosim::test::read_file(a / "summary.json"), servosim::test::read_file(b / "summary.json"));
}

TEST(Cli, NotConvergedExitsOne) {
  const fs::path out = fresh_dir("lm");
  const Result r = servosim("run --no-plots " + kTestScenes + "local_minimum.yaml --out " + out.string());
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("local_minimum"), std::string::npos) << r.output;
  EXPECT_NE(servosim::test::read_file(out / "summary.json").find("\"reason\": \"local_minimum\""), std::string::npos);
}

TEST(Cli, BadSceneExitsTwoWithFileLineAndColumn) {
  const fs::path dir = fresh_dir("bad");
  fs::create_directories(dir);
  const fs::path scene = dir / "bad.yaml";
  std::ofstream(scene) << "include: " << kScenes << "common/square_world.yaml\n"
                       << "sensors:\n"
                       << "  - {name: p, plugin: camera_points, camera: camera, params: {target: square}}\n"
                       << "controller:\n"
                       << "  plugin: regulator\n"
                       << "  gian: 0.5\n";
  for (const char* cmd : {"run", "check"}) {
    const std::string out = std::string(cmd) == "run" ? " --out " + (dir / "out").string() : "";
    const Result r = servosim(std::string(cmd) + " " + scene.string() + out);
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find(scene.string() + ":6:3"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("gian"), std::string::npos) << r.output;
  }
}

// A mesh that assimp cannot use is the scene's error, marked at the shape's
// `file:` value, in our words (no assimp text).
TEST(Cli, AnUnreadableMeshIsMarkedAtItsFileValue) {
  const fs::path dir = fresh_dir("mesh");
  fs::create_directories(dir);
  std::ofstream(dir / "garbage.obj") << "\x01\x02 this is not a mesh\n";
  std::ofstream(dir / "points.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2 3\n";
  std::ofstream(dir / "rock.xyz") << "1 2 3\n";
  struct Case {
    const char* file;
    const char* expect;
  };
  for (const Case& c : {Case{"garbage.obj", "holds no mesh"}, Case{"points.obj", "has no triangles"},
                        Case{"rock.xyz", "expected a mesh file of a format servosim reads"}}) {
    const fs::path scene = dir / "mesh.yaml";
    std::ofstream(scene) << "world:\n"
                         << "  bodies:\n"
                         << "    - name: target\n"
                         << "      shape: {type: box, size: [0.3, 0.3, 0.005]}\n"
                         << "    - name: rock\n"
                         << "      pose: {translation: [1, 0, 0]}\n"
                         << "      shape: {type: mesh, file: " << c.file << "}\n"
                         << "targets: [{name: square, body: target, points: [[-0.1, -0.1, 0], [0.1, -0.1, 0], "
                            "[0.1, 0.1, 0], [-0.1, 0.1, 0]]}]\n"
                         << "cameras:\n"
                         << "  - name: camera\n"
                         << "    intrinsics: {fx: 800, fy: 800, cx: 320, cy: 240, width: 640, height: 480}\n"
                         << "    relative_to: target\n"
                         << "    initial_cMo: {translation: [0.15, -0.1, 1.0], theta_u_deg: [10, -10, 50]}\n"
                         << "    desired_cMo: {translation: [0, 0, 0.75]}\n"
                         << "sensors: [{name: p, plugin: camera_points, camera: camera, params: {target: square}}]\n"
                         << "controller: {plugin: regulator, gain: 0.5}\n";
    const Result r = servosim("check " + scene.string());
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_EQ(r.output.rfind("error: " + scene.string() + ":7:33: world.bodies[1].shape.file: ", 0), 0u) << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("(body 'rock')"), std::string::npos) << r.output;
    for (const char* library : {"Unable to open", "assimp", "Assimp", "OBJ", "No suitable reader"})
      EXPECT_EQ(r.output.find(library), std::string::npos) << r.output;
  }
}

TEST(Cli, UnknownPluginExitsTwo) {
  const fs::path dir = fresh_dir("unknown");
  fs::create_directories(dir);
  const fs::path scene = dir / "unknown.yaml";
  std::ofstream(scene) << "include: " << kScenes << "common/square_world.yaml\n"
                       << "sensors:\n"
                       << "  - {name: p, plugin: camera_pionts, camera: camera, params: {target: square}}\n"
                       << "controller: {plugin: regulator, gain: 0.5}\n";
  const Result r = servosim("check " + scene.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("camera_pionts"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(scene.string() + ":3:"), std::string::npos) << r.output;
}

TEST(Cli, CheckAcceptsAGoodScene) {
  const Result r = servosim("check " + kScenes + "square_pbvs_cto_thetau.yaml");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("OK"), std::string::npos) << r.output;
}

TEST(Cli, PluginsListsKindVersionAndParameters) {
  const Result r = servosim("plugins");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("regulator (controller, version"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("camera_points (sensor, version"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("combination"), std::string::npos) << r.output;
}

TEST(Cli, HelpAndBadArguments) {
  EXPECT_EQ(servosim("--help").code, 0);
  EXPECT_NE(servosim("run --help").output.find("--out"), std::string::npos);
  EXPECT_EQ(servosim("run").code, 2);
  EXPECT_EQ(servosim("frobnicate").code, 2);
  EXPECT_EQ(servosim("run /nonexistent/scene.yaml").code, 2);
}

}  // namespace
