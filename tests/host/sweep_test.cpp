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
#include "servosim/scene/scene_error.hpp"
#include "servosim/scene/scene_loader.hpp"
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
  output::SweepTable one{runner.varied_columns(), run_samples(runner, all, 1)};
  output::SweepTable two{runner.varied_columns(), run_samples(runner, all, 2)};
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
  // An arm's camera is not free: its initial pose cannot be swept.
  const std::string arm = write_sweep(dir, "scenes: [" + kScenes + "arm_ibvs_square.yaml]\ninitial_pose: {angle_deg: 10}\n");
  try {
    SweepRunner runner(scene::load_sweep(arm));
    ADD_FAILURE() << "accepted";
  } catch (const scene::SceneError& ex) {
    EXPECT_NE(std::string(ex.what()).find("is not free-flying (it rides robot"), std::string::npos) << ex.what();
  }
  // Through the command: exit 2, the file and line.
  const auto r = test::servosim("sweep " + write_sweep(dir, head + "sample: 3\n") + " -o " + (dir / "out").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("sweep.yaml:2:1: sample: unknown key 'sample'; did you mean 'samples'?"), std::string::npos) << r.output;
  fs::remove_all(dir);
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
