// Sweeps (servosim/host/sweep.hpp, docs/sweeps.md): samples decided by the
// seed and the index alone, the same bytes whatever runs them (1 or 2
// workers, shards and merge), the sweep file checked like a scene.
#include "servosim/host/sweep.hpp"

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <thread>

#include <Eigen/Geometry>

#include "read_file.hpp"
#include "run_servosim.hpp"
#include "servosim/math/theta_u.hpp"
#include "servosim/host/simulation.hpp"
#include "servosim/scene/scene_error.hpp"
#include "servosim/scene/scene_loader.hpp"
#include "servosim/world/world.hpp"
#include "servosim/world/world_model.hpp"

namespace servosim::host {
namespace {

namespace fs = std::filesystem;

const std::string kScenes = std::string(SERVOSIM_SOURCE_DIR) + "/scenes/";

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(testing::TempDir()) / ("servosim_sweep_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A sweep file in `dir` holding `body` (scene paths relative to scenes/).
std::string write_sweep(const fs::path& dir, const std::string& body) {
  const fs::path file = dir / "sweep.yaml";
  std::ofstream(file) << body;
  return file.string();
}

// 20 samples: 2 laws x 2 grid angles x 5 random draws (translation and focal error).
std::string twenty_samples() {
  return "name: twenty\nseed: 7\nscenes:\n  - " + kScenes + "square_ibvs_mean.yaml\n  - " + kScenes +
         "square_pbvs_cto_thetau.yaml\n"
         "samples: 5\n"
         "initial_pose:\n  axis: [0, 0, 1]\n  angle_deg: {grid: [20, 60, 2]}\n"
         "  translation: [{uniform: [-0.02, 0.02]}, 0.01, {uniform: [-0.05, 0]}]\n"
         "model_errors:\n  focal_scale: {uniform: [0.9, 1.1]}\n"
         "max_iterations: 1500\n";
}

TEST(Sweep, SamplesFollowTheGridAndTheDraws) {
  const fs::path dir = fresh_dir("samples");
  const SweepRunner runner(scene::load_sweep(write_sweep(dir, twenty_samples())));
  ASSERT_EQ(runner.size(), 20u);
  ASSERT_EQ(runner.draws_per_scene(), 10u);
  EXPECT_EQ(runner.varied_columns(), (std::vector<std::string>{"angle_deg", "tx", "ty", "tz", "focal_scale"}));
  std::set<double> tx;
  for (std::size_t i = 0; i < 20; ++i) {
    const SweepSample s = runner.sample(i);
    EXPECT_EQ(s.scene, i / 10);
    EXPECT_EQ(s.angle_deg, s.draw < 5 ? 20.0 : 60.0) << i;  // the grid point, then 5 draws of it
    EXPECT_GE(s.translation.x(), -0.02);
    EXPECT_LE(s.translation.x(), 0.02);
    EXPECT_EQ(s.translation.y(), 0.01);
    EXPECT_GE(s.translation.z(), -0.05);
    EXPECT_LE(s.translation.z(), 0.0);
    EXPECT_GE(s.focal_scale, 0.9);
    EXPECT_LE(s.focal_scale, 1.1);
    if (s.scene == 0) tx.insert(s.translation.x());
    // The same draw on the other law: the laws are compared on the same starts.
    const SweepSample other = runner.sample(s.scene == 0 ? i + 10 : i - 10);
    EXPECT_EQ(other.translation, s.translation);
    EXPECT_EQ(other.focal_scale, s.focal_scale);
  }
  EXPECT_EQ(tx.size(), 10u) << "every draw its own values";
  EXPECT_THROW(runner.sample(20), std::out_of_range);

  // The sample's scene: wMc_initial = wMc_desired (R_z(angle), t), the model's focal length scaled.
  const SweepSample s = runner.sample(7);
  const scene::Scene scene = runner.scene_of(s);
  const scene::Camera& c = scene.cameras.front();
  const double a = s.angle_deg * M_PI / 180.0;
  Matrix3 Rz;
  Rz << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  const Pose cdMc = c.wMc_desired.inverse() * c.wMc_initial;
  EXPECT_TRUE(cdMc.linear().isApprox(Rz, 1e-14));
  EXPECT_TRUE(cdMc.translation().isApprox(s.translation, 1e-14));
  EXPECT_DOUBLE_EQ(c.model_intrinsics.fx, c.intrinsics.fx * s.focal_scale);
  EXPECT_DOUBLE_EQ(c.model_intrinsics.fy, c.intrinsics.fy * s.focal_scale);
  EXPECT_EQ(c.model_intrinsics.cx, c.intrinsics.cx);
  EXPECT_EQ(scene.stop.max_iterations, 1500);

  // Another seed, other draws.
  std::string reseeded = twenty_samples();
  reseeded.replace(reseeded.find("seed: 7"), 7, "seed: 8");
  const SweepRunner other(scene::load_sweep(write_sweep(dir, reseeded)));
  EXPECT_NE(other.sample(3).translation, runner.sample(3).translation);
  fs::remove_all(dir);
}

// about: target: the camera orbits the target's body origin, which stays
// where the desired camera saw it.
TEST(Sweep, AboutTheTargetTheCameraOrbitsIt) {
  const fs::path dir = fresh_dir("orbit");
  const SweepRunner runner(scene::load_sweep(write_sweep(
      dir, "scenes: [" + kScenes + "square_ibvs_mean.yaml]\ninitial_pose: {about: target, axis: [1, 0, 0], angle_deg: 60}\n")));
  const scene::Scene scene = runner.scene_of(runner.sample(0));
  const scene::Camera& c = scene.cameras.front();
  const Pose& wMo = scene.find_body(scene.targets.front().body)->wMb;
  const Vector3 seen_initial = (c.wMc_initial.inverse() * wMo).translation();
  const Vector3 seen_desired = (c.wMc_desired.inverse() * wMo).translation();
  EXPECT_TRUE(seen_initial.isApprox(seen_desired, 1e-12)) << seen_initial.transpose();
  EXPECT_NEAR(seen_desired.z(), 0.75, 1e-12);
  // The camera itself moved on a circle of radius 0.75 about the target, by 60 degrees.
  const double moved = (c.wMc_initial.translation() - c.wMc_desired.translation()).norm();
  EXPECT_NEAR(moved, 2.0 * 0.75 * std::sin(M_PI / 6.0), 1e-12);
  fs::remove_all(dir);
}

// One model per base scene: a sample's model shares its meshes.
TEST(Sweep, ASamplesModelSharesTheMeshes) {
  // The 4-point task with a mesh body in the world, behind the target.
  const fs::path dir = fresh_dir("share");
  std::ofstream(dir / "mesh.yaml")
      << "include: " << kScenes << "square_ibvs_mean.yaml\nname: square_with_mesh\nworld:\n  bodies:\n"
      << "    - {name: target, pose: {translation: [0, 0, 0]}, shape: {type: box, size: [0.3, 0.3, 0.001]}}\n"
      << "    - name: ornament\n      pose: {translation: [0.5, 0.5, -0.3]}\n      shape: {type: mesh, file: "
      << SERVOSIM_SOURCE_DIR << "/assets/meshes/unit_tetrahedron.obj, scale: 0.05}\n";
  const auto model = make_model(scene::load_scene((dir / "mesh.yaml").string()));
  scene::Scene varied = model->scene();
  varied.cameras.front().wMc_initial.translation().z() -= 0.1;
  const Model sample(*model, varied);
  ASSERT_EQ(sample.world().frames().size(), model->world().frames().size());
  int meshes = 0;
  for (std::size_t f = 0; f < sample.world().frames().size(); ++f) {
    EXPECT_EQ(sample.world().frames()[f].mesh, model->world().frames()[f].mesh) << f;
    meshes += model->world().frames()[f].mesh != nullptr;
  }
  EXPECT_EQ(meshes, 1) << "the ornament's mesh, read once";
  const int camera = model->world().frame_index(model->scene().cameras.front().name);
  EXPECT_TRUE(sample.world().frames()[camera].wMf_initial.isApprox(varied.cameras.front().wMc_initial, 0.0));
  EXPECT_FALSE(model->world().frames()[camera].wMf_initial.isApprox(varied.cameras.front().wMc_initial, 1e-6));
  EXPECT_EQ(&sample.sensor_plugins().front().plugin.descriptor(), &model->sensor_plugins().front().plugin.descriptor())
      << "the same loaded library";
  fs::remove_all(dir);
}

// The same results.csv bytes with 1 and 2 workers.
TEST(Sweep, TheSameBytesWhateverTheWorkers) {
  const fs::path dir = fresh_dir("workers");
  const SweepRunner runner(scene::load_sweep(write_sweep(dir, twenty_samples())));
  std::vector<std::size_t> all(runner.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  output::SweepTable one{runner.param_columns(), runner.varied_columns(), run_samples(runner, all, 1)};
  output::SweepTable two{runner.param_columns(), runner.varied_columns(), run_samples(runner, all, 2)};
  ASSERT_EQ(one.rows.size(), 20u);
  const std::string csv = output::format_results_csv(one);
  EXPECT_EQ(csv, output::format_results_csv(two));
  std::set<std::string> outcomes;
  for (const auto& r : one.rows) outcomes.insert(r.outcome);
  EXPECT_TRUE(outcomes.count("converged")) << csv;
  // The rows read back as written.
  const output::SweepTable back = output::parse_results_csv(csv, "results.csv");
  EXPECT_EQ(output::format_results_csv(back), csv);
  fs::remove_all(dir);
}

// The command: shards and merge give the bytes of the whole; a merge of
// shards that miss samples or repeat one is refused.
TEST(Sweep, ShardsMergeIntoTheWhole) {
  const fs::path dir = fresh_dir("shards");
  const std::string sweep = write_sweep(dir, twenty_samples());
  const auto whole = test::servosim("sweep " + sweep + " -q -j 2 -o " + (dir / "whole").string());
  ASSERT_EQ(whole.code, 0) << whole.output;
  for (const char* shard : {"0/3", "1/3", "2/3"}) {
    const auto r = test::servosim("sweep " + sweep + " -q -j 1 --shard " + shard + " -o " +
                                  (dir / ("shard" + std::string(1, shard[0]))).string());
    ASSERT_EQ(r.code, 0) << r.output;
  }
  const auto merged = test::servosim("merge -q " + (dir / "shard0").string() + " " + (dir / "shard1").string() + " " +
                                     (dir / "shard2").string() + " -o " + (dir / "merged").string());
  ASSERT_EQ(merged.code, 0) << merged.output;
  for (const char* f : {"results.csv", "summary.json"})
    EXPECT_EQ(test::read_file(dir / "merged" / f), test::read_file(dir / "whole" / f)) << f;
  for (const char* plot : {"convergence_domain.png", "iterations.png", "outcomes.png"}) {
    EXPECT_TRUE(fs::exists(dir / "whole" / plot)) << plot;
    EXPECT_EQ(test::read_file(dir / "merged" / plot), test::read_file(dir / "whole" / plot)) << plot;
  }
  EXPECT_NE(test::read_file(dir / "shard0/summary.json").find("\"shard\": \"0/3\""), std::string::npos);

  const auto missing =
      test::servosim("merge " + (dir / "shard0").string() + " " + (dir / "shard2").string() + " -o " + (dir / "m2").string());
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.output.find("samples are in no shard"), std::string::npos) << missing.output;
  const auto twice =
      test::servosim("merge " + (dir / "shard0").string() + " " + (dir / "shard0").string() + " -o " + (dir / "m3").string());
  EXPECT_EQ(twice.code, 2);
  EXPECT_NE(twice.output.find("is in two shards"), std::string::npos) << twice.output;
  const auto bad_shard = test::servosim("sweep " + sweep + " --shard 3/3 -o " + (dir / "bad").string());
  EXPECT_EQ(bad_shard.code, 2);
  EXPECT_NE(bad_shard.output.find("expected i/N with 0 <= i < N"), std::string::npos) << bad_shard.output;
  fs::remove_all(dir);
}

// mpirun -n 2: the ranks share the samples, rank 0 writes the bytes of the
// single-process run.
TEST(Sweep, MpirunWritesTheSameBytes) {
#ifndef SERVOSIM_MPIEXEC
  GTEST_SKIP() << "MPI was not found when this was built (cmake/setup-debian.sh installs libopenmpi-dev)";
#else
  const fs::path dir = fresh_dir("mpi");
  const std::string sweep = write_sweep(dir, twenty_samples());
  const auto whole = test::servosim("sweep " + sweep + " -q -j 1 -o " + (dir / "whole").string());
  ASSERT_EQ(whole.code, 0) << whole.output;
  // In a sanitized build the ranks' leak check is off: OpenMPI's own libraries
  // and the MCA components it unloads at MPI_Finalize leave blocks behind
  // (stacks in libopen-pal, libmpi and unloaded modules, which no
  // suppression can name); every other sanitizer check stays on.
  const auto mpi = test::run_command("ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 " + std::string(SERVOSIM_MPIEXEC) +
                                     " -n 2 --oversubscribe --allow-run-as-root " +
                                     SERVOSIM_CLI + " sweep " + sweep + " -o " + (dir / "mpi").string());
  ASSERT_EQ(mpi.code, 0) << mpi.output;
  EXPECT_NE(mpi.output.find("on 2 MPI ranks"), std::string::npos) << mpi.output;
  EXPECT_EQ(mpi.output.find("servosim: sweep"), mpi.output.rfind("servosim: sweep")) << "rank 1 says nothing: "
                                                                                      << mpi.output;
  for (const char* f : {"results.csv", "summary.json"})
    EXPECT_EQ(test::read_file(dir / "mpi" / f), test::read_file(dir / "whole" / f)) << f;
  fs::remove_all(dir);
#endif
}

// Nothing lost: SIGINT stops the sweep; the rows of the samples that ran and
// the summary are written, the exit code is 128 + 2.
TEST(Sweep, AnInterruptedSweepWritesTheSamplesThatRan) {
  const fs::path dir = fresh_dir("interrupt");
  // Far more samples than run in the 2 s before the signal.
  const std::string sweep = write_sweep(dir, "scenes: [" + kScenes + "square_ibvs_mean.yaml]\nsamples: 200000\n"
                                             "initial_pose: {translation: [{uniform: [-0.05, 0.05]}, 0, 0]}\n");
  const std::string out = (dir / "out").string();
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::execl(SERVOSIM_CLI, SERVOSIM_CLI, "sweep", sweep.c_str(), "-q", "-j", "2", "--no-plots", "-o", out.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  std::this_thread::sleep_for(std::chrono::seconds(2));
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  const output::SweepTable table =
      output::parse_results_csv(test::read_file(fs::path(out) / "results.csv"), "results.csv");
  EXPECT_LT(table.rows.size(), 200000u);
  const output::SweepInfo info = output::read_sweep_info(test::read_file(fs::path(out) / "summary.json"), "summary.json");
  EXPECT_EQ(info.samples_total, 200000u);
  EXPECT_NE(test::read_file(fs::path(out) / "summary.json").find("\"samples\": " + std::to_string(table.rows.size())),
            std::string::npos);
  fs::remove_all(dir);
}

// A bad key, a bad value: refused with file:line:column like a scene.
TEST(Sweep, ABadSweepFileIsRefusedWithFileAndLine) {
  const fs::path dir = fresh_dir("bad");
  const auto refusal = [&](const std::string& body) {
    const std::string file = write_sweep(dir, body);
    try {
      scene::load_sweep(file);
    } catch (const scene::SceneError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  const std::string head = "scenes: [" + kScenes + "square_ibvs_mean.yaml]\n";
  std::string e = refusal(head + "initial_pose:\n  angel_deg: 30\n");
  EXPECT_NE(e.find("sweep.yaml:3:3: initial_pose.angel_deg: unknown key 'angel_deg'"), std::string::npos) << e;
  EXPECT_NE(e.find("angle_deg"), std::string::npos) << "the suggestion: " << e;
  e = refusal(head + "gain: {uniform: [1, 0.5]}\n");
  EXPECT_NE(e.find("sweep.yaml:2:17: gain.uniform: expected low <= high, got [1, 0.5]"), std::string::npos) << e;
  e = refusal(head + "gain: {uniform: [0.1, 1]}\n");
  EXPECT_NE(e.find("samples: missing"), std::string::npos) << e;
  e = refusal(head + "samples: 4\n");
  EXPECT_NE(e.find("sweep.yaml:2:10: samples: nothing is random"), std::string::npos) << e;
  e = refusal("scenes: [no_such_scene.yaml]\n");
  EXPECT_NE(e.find("sweep.yaml:1:10: scenes[0]: no scene file 'no_such_scene.yaml'"), std::string::npos) << e;
  e = refusal(head + "initial_pose: {angle_deg: {grid: [0, 180, 0]}}\n");
  EXPECT_NE(e.find("initial_pose.angle_deg.grid[2]"), std::string::npos) << e;
  // A fixed camera's (eye-to-hand) initial pose cannot be swept.
  const std::string fixed =
      write_sweep(dir, "scenes: [" + kScenes + "arm_eye_to_hand.yaml]\ninitial_pose: {angle_deg: 10}\n");
  try {
    SweepRunner runner(scene::load_sweep(fixed));
    ADD_FAILURE() << "accepted";
  } catch (const scene::SceneError& ex) {
    EXPECT_NE(std::string(ex.what()).find("sweep.yaml:2:15: initial_pose: scene 'arm_eye_to_hand'"), std::string::npos)
        << ex.what();
    EXPECT_NE(std::string(ex.what()).find("is fixed (eye-to-hand)"), std::string::npos) << ex.what();
  }
  // Model errors of an arm on a scene without one.
  const std::string no_arm = write_sweep(dir, head + "model_errors: {hand_eye: {angle_deg: 5}}\n");
  try {
    SweepRunner runner(scene::load_sweep(no_arm));
    ADD_FAILURE() << "accepted";
  } catch (const scene::SceneError& ex) {
    EXPECT_NE(std::string(ex.what()).find("sweep.yaml:2:26: model_errors.hand_eye:"), std::string::npos) << ex.what();
    EXPECT_NE(std::string(ex.what()).find("is not in an arm's hand"), std::string::npos) << ex.what();
  }
  e = refusal(head + "adaptive_gain: {l0: 1, linf: {values: [0.2, 1.5]}, slope0: 30}\n");
  EXPECT_NE(e.find("sweep.yaml:2:16: adaptive_gain: expected every l0 above every linf"), std::string::npos) << e;
  e = refusal(head + "gain: 0.5\nadaptive_gain: {l0: 1, linf: 0.1, slope0: 30}\n");
  EXPECT_NE(e.find("expected one of 'gain' or 'adaptive_gain', got both"), std::string::npos) << e;
  // Through the command: exit 2, the file and line.
  const auto r = test::servosim("sweep " + write_sweep(dir, head + "sample: 3\n") + " -o " + (dir / "out").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("sweep.yaml:2:1: sample: unknown key 'sample'; did you mean 'samples'?"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

// A rejected plugin parameter: its owner unknown, its value refused by the
// plugin, at the sweep file's line.
TEST(Sweep, PluginParametersAreCheckedAtTheSweepsLine) {
  const fs::path dir = fresh_dir("bad_params");
  const std::string head = "scenes: [" + kScenes + "square_ibvs_mean.yaml]\n";
  const auto refusal = [&](const std::string& body) {
    try {
      SweepRunner runner(scene::load_sweep(write_sweep(dir, head + body)));
    } catch (const std::runtime_error& e) {  // SceneError, SetupError
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  std::string e = refusal("params:\n  q.depth: {values: [current]}\n");
  EXPECT_NE(e.find("sweep.yaml:3:3: params.q.depth: scene 'square_ibvs_mean'"), std::string::npos) << e;
  EXPECT_NE(e.find("'q' is neither 'controller' nor one of its sensors (controller, p)"), std::string::npos) << e;
  e = refusal("params:\n  controller.combination: {values: [current, sideways]}\n");
  EXPECT_NE(e.find("sweep.yaml:3:46"), std::string::npos) << "the refused value's place: " << e;
  EXPECT_NE(e.find("sideways"), std::string::npos) << e;
  e = refusal("params:\n  p.dept: current\n");  // a parameter the scene does not give: its key's place
  EXPECT_NE(e.find("sweep.yaml:3:3: sensors[0].params.dept: unknown parameter of plugin 'camera_points'"),
            std::string::npos)
      << e;
  e = refusal("params:\n  combination: mean\n");
  EXPECT_NE(e.find("sweep.yaml:3:3: params.combination: expected <owner>.<parameter>"), std::string::npos) << e;
  e = refusal("params:\n  p.depth: {values: [current, current]}\n");
  EXPECT_NE(e.find("sweep.yaml:3:31: params.p.depth.values[1]: 'current' is listed twice"), std::string::npos) << e;
  fs::remove_all(dir);
}

// Plugin parameters are grid axes (the first ones): each sample runs as the
// scene written with those values would, and the laws they make are
// compared in the summary.
TEST(Sweep, PluginParametersRunAsTheSceneWithThem) {
  const fs::path dir = fresh_dir("params");
  const SweepRunner runner(scene::load_sweep(write_sweep(
      dir, "scenes: [" + kScenes + "square_ibvs_mean.yaml]\nparams:\n"
           "  controller.combination: {values: [current, desired]}\n  p.depth: {values: [current, desired]}\n"
           "initial_pose: {angle_deg: {grid: [10, 30, 2]}}\nmax_iterations: 400\n")));
  ASSERT_EQ(runner.size(), 8u);
  EXPECT_EQ(runner.param_columns(), (std::vector<std::string>{"controller.combination", "p.depth"}));
  EXPECT_EQ(runner.varied_columns(), (std::vector<std::string>{"angle_deg", "tx", "ty", "tz"}));
  // Sample 5 = (combination 1, depth 0, angle 1): desired, current, 30 degrees.
  const SweepSample s = runner.sample(5);
  EXPECT_EQ(s.params, (std::vector<std::size_t>{1, 0}));
  EXPECT_EQ(s.angle_deg, 30.0);

  // The same run built by hand from the scene file.
  scene::Scene scene = scene::load_scene(kScenes + "square_ibvs_mean.yaml");
  for (auto& p : scene.controller.params)
    if (p.key == "combination") p.value = "desired";
  scene::Camera& c = scene.cameras.front();
  Pose cdMc = Pose::Identity();
  cdMc.linear() = Eigen::AngleAxisd(30.0 * M_PI / 180.0, Vector3::UnitZ()).toRotationMatrix();
  c.wMc_initial = c.wMc_desired * cdMc;
  scene.stop.max_iterations = 400;
  Simulation by_hand(make_model(scene));
  const RunResult& expected = by_hand.run();
  const output::SweepRow row = runner.run(5);
  EXPECT_EQ(row.params, (std::vector<std::string>{"desired", "current"}));
  EXPECT_EQ(row.outcome, expected.summary.reason);
  EXPECT_EQ(row.iterations, expected.summary.iterations);
  EXPECT_EQ(row.final_error_norm, expected.summary.final_error_norm);
  // The current-L law (sample 1: 0, 0, 1) differs from the desired-L one on the same start.
  const output::SweepRow current = runner.run(1);
  EXPECT_EQ(current.params, (std::vector<std::string>{"current", "current"}));
  EXPECT_NE(current.final_error_norm, row.final_error_norm);

  std::vector<std::size_t> all(runner.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  output::SweepTable table{runner.param_columns(), runner.varied_columns(), run_samples(runner, all, 2)};
  const std::string csv = output::format_results_csv(table);
  EXPECT_EQ(csv.substr(0, csv.find('\n')).substr(0, 58),
            "sample,scene,controller.combination,p.depth,angle_deg,tx,t");
  EXPECT_NE(csv.find("\n5,square_ibvs_mean,desired,current,30,0,0,0,"), std::string::npos) << csv;
  EXPECT_EQ(output::format_results_csv(output::parse_results_csv(csv, "results.csv")), csv);
  const std::string summary = output::format_sweep_summary_json(table, {"params", 1, 8, ""});
  EXPECT_NE(summary.find("\"square_ibvs_mean [combination=desired, depth=current]\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"params\": [\n    \"controller.combination\",\n    \"p.depth\"\n  ]"), std::string::npos)
      << summary;
  fs::remove_all(dir);
}

// The adaptive gain's parameters: the sample's scene has the drawn law.
TEST(Sweep, TheAdaptiveGainVaries) {
  const fs::path dir = fresh_dir("adaptive");
  const SweepRunner runner(scene::load_sweep(write_sweep(
      dir, "scenes: [" + kScenes + "square_ibvs_mean.yaml]\nsamples: 3\n"
           "adaptive_gain: {l0: {uniform: [2, 4]}, linf: {values: [0.2, 0.4]}, slope0: 30}\n")));
  ASSERT_EQ(runner.size(), 6u);
  EXPECT_EQ(runner.varied_columns(), (std::vector<std::string>{"gain_l0", "gain_linf", "gain_slope0"}));
  for (std::size_t i = 0; i < runner.size(); ++i) {
    const SweepSample s = runner.sample(i);
    const scene::Gain& g = runner.scene_of(s).controller.gain;
    EXPECT_TRUE(g.adaptive);
    EXPECT_EQ(g.l0, s.gain_l0);
    EXPECT_GE(g.l0, 2.0);
    EXPECT_LE(g.l0, 4.0);
    EXPECT_EQ(g.linf, i < 3 ? 0.2 : 0.4);
    EXPECT_EQ(g.slope0, 30.0);
  }
  const output::SweepRow row = runner.run(0);
  EXPECT_EQ(row.outcome, "converged");
  fs::remove_all(dir);
}

// A camera in an arm's hand: the arm's initial q is solved for each
// sample's start; a start out of its reach is outcome `unreachable`.
TEST(Sweep, AnArmsCameraStartsWhereTheSampleSays) {
  const fs::path dir = fresh_dir("arm_start");
  const SweepRunner runner(scene::load_sweep(write_sweep(
      dir, "scenes: [" + kScenes + "arm_ibvs_square.yaml]\n"
           "initial_pose: {about: target, axis: [1, 0, 0], angle_deg: 15, translation: [0, 0, {values: [0, -3]}]}\n"
           "max_iterations: 30\n")));
  ASSERT_EQ(runner.size(), 2u);
  const scene::Scene scene = runner.scene_of(runner.sample(0));
  const Model sample(*make_model(scene::load_scene(kScenes + "arm_ibvs_square.yaml")), scene);
  const world::WorldModel::RobotSpec& arm = sample.world().robots().front();
  const Pose wMc = arm.wMb * arm.model->link_pose(arm.q_initial, arm.model->link_index("tool0")) * scene.cameras[0].bMc;
  EXPECT_LT((wMc.matrix() - scene.cameras[0].wMc_initial.matrix()).norm(), 1e-9)
      << "the arm puts the camera at the sample's start";
  const world::World world(sample.world());  // a run starts there
  EXPECT_LT((world.wMf(world.frame_index("camera")).matrix() - scene.cameras[0].wMc_initial.matrix()).norm(), 1e-9);
  const Pose cdMc = scene.cameras[0].wMc_desired.inverse() * scene.cameras[0].wMc_initial;
  EXPECT_NEAR(theta_u_from_rotation(cdMc.linear()).norm() * 180.0 / M_PI, 15.0, 1e-9);
  const output::SweepRow reachable = runner.run(0);
  EXPECT_EQ(reachable.outcome, "max_iterations");
  EXPECT_TRUE(std::isfinite(reachable.final_error_norm));
  const output::SweepRow far = runner.run(1);  // 3 m behind the desired pose: out of the arm's reach
  EXPECT_EQ(far.outcome, "unreachable");
  EXPECT_EQ(far.iterations, 0);
  fs::remove_all(dir);
}

// An arm stopped at a joint limit short of convergence: outcome
// `joint_limit`; the joint-limit avoidance (a varied controller parameter)
// converges from the same start.
TEST(Sweep, AJointHeldAtItsLimitIsTheOutcome) {
  const fs::path dir = fresh_dir("joint_limit");
  const SweepRunner runner(scene::load_sweep(write_sweep(
      dir, "scenes: [" + kScenes + "arm_joint_limits.yaml]\nparams: {controller.joint_limits: {values: [off, projector]}}\n"
           "max_iterations: 800\n")));
  ASSERT_EQ(runner.size(), 2u);
  EXPECT_EQ(runner.run(0).outcome, "joint_limit");
  EXPECT_EQ(runner.run(1).outcome, "converged");
  fs::remove_all(dir);
}

// The hand-eye rotation about the optical axis: the closed loop's product
// (J J-hat+ D) L of log.csv's stability_min_eig is positive definite for a
// small error and not past 90 degrees, where the arm's camera turns away.
TEST(Sweep, AHandEyeErrorEntersTheArmsCommand) {
  const fs::path dir = fresh_dir("hand_eye");
  const SweepRunner runner(scene::load_sweep(write_sweep(
      dir, "scenes: [" + kScenes + "arm_ibvs_square.yaml]\n"
           "model_errors: {hand_eye: {axis: [0, 0, 1], angle_deg: {values: [10, 120]}, translation: [0.01, 0, 0]}}\n")));
  EXPECT_EQ(runner.varied_columns(),
            (std::vector<std::string>{"hand_eye_angle_deg", "hand_eye_tx", "hand_eye_ty", "hand_eye_tz"}));
  const scene::Scene scene = runner.scene_of(runner.sample(1));
  const Pose E = scene.cameras[0].bMc.inverse() * scene.cameras[0].model_bMc;
  EXPECT_NEAR(theta_u_from_rotation(E.linear()).z() * 180.0 / M_PI, 120.0, 1e-9);
  EXPECT_TRUE(E.translation().isApprox(Vector3(0.01, 0, 0), 1e-14));
  const output::SweepRow small = runner.run(0), large = runner.run(1);
  EXPECT_EQ(small.outcome, "converged");
  EXPECT_GT(small.stability_min_eig_initial, 0.0);
  EXPECT_NE(large.outcome, "converged");
  EXPECT_LT(large.stability_min_eig_initial, 0.0);
  fs::remove_all(dir);
}

// The arm's kinematic model: its link lengths and joint offsets per sample.
TEST(Sweep, TheArmsKinematicModelVaries) {
  const fs::path dir = fresh_dir("kinematic");
  const SweepRunner runner(scene::load_sweep(write_sweep(
      dir, "scenes: [" + kScenes + "arm_ibvs_square.yaml]\nsamples: 2\n"
           "model_errors: {link_length_scale: {values: [1, 1.2]}, joint_offset_deg: {uniform: [-2, 2]}}\n")));
  ASSERT_EQ(runner.size(), 4u);
  EXPECT_EQ(runner.varied_columns(),
            (std::vector<std::string>{"link_length_scale", "joint_offset_deg_0", "joint_offset_deg_1",
                                      "joint_offset_deg_2", "joint_offset_deg_3", "joint_offset_deg_4",
                                      "joint_offset_deg_5"}));
  const SweepSample s = runner.sample(3);
  const scene::Scene scene = runner.scene_of(s);
  const scene::Robot& r = scene.robots[0];
  EXPECT_EQ(r.length_scale, 1.2);
  ASSERT_EQ(r.joint_offsets.size(), 6u);
  std::set<double> offsets;
  for (std::size_t j = 0; j < 6; ++j) {
    EXPECT_DOUBLE_EQ(r.joint_offsets[j], s.joint_offset_deg[j] * M_PI / 180.0);
    EXPECT_LE(std::abs(s.joint_offset_deg[j]), 2.0);
    offsets.insert(s.joint_offset_deg[j]);
  }
  EXPECT_EQ(offsets.size(), 6u) << "a draw per joint";
  fs::remove_all(dir);
}

// A law's name: the scene, then each varied parameter by its key, or by its
// whole column where two owners share the key.
TEST(SweepResults, ALawIsNamedByItsSceneAndParameters) {
  output::SweepTable table;
  output::SweepRow row;
  row.scene = "square";
  EXPECT_EQ(output::law_of(table, row), "square");
  table.param_columns = {"p.depth", "q.depth", "controller.combination"};
  row.params = {"current", "desired", "mean"};
  EXPECT_EQ(output::law_of(table, row), "square [p.depth=current, q.depth=desired, combination=mean]");
}

TEST(SweepResults, WilsonIntervals) {
  // Reference values: the Wilson score interval at z = 1.96, computed by hand.
  output::Interval ci = output::wilson_interval(0, 10);
  EXPECT_NEAR(ci.low, 0.0, 1e-12);
  EXPECT_NEAR(ci.high, 0.27753, 1e-5);
  ci = output::wilson_interval(5, 10);
  EXPECT_NEAR(ci.low, 0.23659, 1e-5);
  EXPECT_NEAR(ci.high, 0.76341, 1e-5);
  ci = output::wilson_interval(19, 19);
  EXPECT_NEAR(ci.low, 0.83182, 1e-5);
  EXPECT_NEAR(ci.high, 1.0, 1e-12);
}

}  // namespace
}  // namespace servosim::host
