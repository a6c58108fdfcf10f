// The seams between the host, the SDK and the plugins: who decides that a
// task is singular, what "no exact L" looks like in the log, what a run needs
// of its registry and its model, and that one model runs in many threads.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "servosim/host/model.hpp"
#include "servosim/host/simulation.hpp"
#include "servosim/math/linalg.hpp"
#include "servosim/math/se3.hpp"
#include "servosim/math/theta_u.hpp"
#include "servosim/scene/scene_loader.hpp"

namespace servosim {
namespace {

const std::string kScenes = std::string(SERVOSIM_SOURCE_DIR) + "/scenes/";
// A path inside tests/host/scenes, so that `include:` resolves from there.
const std::string kVirtual = std::string(SERVOSIM_TEST_SCENES) + "/seams_test.yaml";

scene::Scene from_yaml(const std::string& yaml) { return scene::load_scene_from_string(yaml, kVirtual); }

std::shared_ptr<const host::Model> model_of(const scene::Scene& scene) {
  return host::make_model(scene, {SERVOSIM_TEST_FIXTURE_DIR});
}

host::RunResult run(const scene::Scene& scene) {
  host::Simulation sim(model_of(scene));
  return sim.run();
}

const std::string kSquare = "include: ../../../scenes/common/square_world.yaml\nname: seams\n";

// --- "no exact L" is explicit -------------------------------------------------

// A primary sensor that gives no L_true: the stability product is unknown,
// NaN in every row, not 0 ("not decreasing").
TEST(NoExactMatrix, StabilityIsNaNNotZero) {
  const host::RunResult r = run(from_yaml(
      kSquare +
      "sensors:\n"
      "  - {name: p, plugin: camera_points, camera: camera, params: {target: square}}\n"
      "  - {name: f, plugin: faulty_sensor, camera: camera, params: {fault: none}}\n"
      "controller: {plugin: regulator, params: {combination: mean}, gain: 0.5}\n"));
  ASSERT_TRUE(r.summary.converged) << r.summary.reason << ": " << r.summary.message;
  const std::vector<double> stability = r.log.column("stability_min_eig");
  ASSERT_GT(stability.size(), 10u);
  for (std::size_t i = 0; i < stability.size(); ++i) EXPECT_TRUE(std::isnan(stability[i])) << "row " << i;
  // With every sensor giving it, the column is a number.
  const host::RunResult exact = run(scene::load_scene(kScenes + "square_ibvs_mean.yaml"));
  EXPECT_TRUE(std::isfinite(exact.log.at(0, "stability_min_eig")));
}

// A non-finite L_true is a plugin error like a non-finite L_hat, named exactly.
TEST(NoExactMatrix, NonFiniteExactMatrixIsReportedWhereItIs) {
  const host::RunResult r = run(from_yaml(
      kSquare +
      "sensors:\n"
      "  - {name: p, plugin: camera_points, camera: camera, params: {target: square}}\n"
      "  - {name: f, plugin: faulty_sensor, camera: camera, params: {fault: nan_L_true, after: 3}}\n"
      "controller: {plugin: regulator, params: {combination: current}, gain: 0.5}\n"));
  EXPECT_EQ(r.summary.reason, "plugin_error");
  EXPECT_EQ(r.summary.message,
            "sensor 'f' returned a non-finite value in L_true: feature f_f (row 0), column w_y (nan) at iteration 3");
  EXPECT_EQ(r.summary.iterations, 3);
}

// --- singularity has one owner: the controller, on the matrix its law uses ---

std::string rank_deficient(const std::string& combination) {
  return kSquare +
         "sensors:\n"
         "  - {name: r, plugin: rank_deficient_sensor, camera: camera, params: {zero_row: 5}}\n"
         "controller: {plugin: regulator, params: {combination: " +
         combination + "}, gain: 0.5}\n";
}

// L_hat has a zero row at every current pose, L* is regular: C = L*+ [6.77]
// never uses L_hat, so the run must not stop on it; C = L_hat+ must.
TEST(Singularity, DesiredLawIgnoresASingularCurrentMatrix) {
  const host::RunResult desired = run(from_yaml(rank_deficient("desired")));
  EXPECT_TRUE(desired.summary.converged) << desired.summary.reason << ": " << desired.summary.message;
  EXPECT_EQ(desired.log.at(0, "rank"), 6.0);  // the rank of L*, the matrix the law uses
  const host::RunResult current = run(from_yaml(rank_deficient("current")));
  EXPECT_EQ(current.summary.reason, "singular_task");
  EXPECT_NE(current.summary.message.find("L_hat (6 x 6) has rank 5 < 6"), std::string::npos)
      << current.summary.message;
  EXPECT_EQ(current.summary.iterations, 0);
}

// Redundant features, k = 5 > m = 3: the sphere's (a, xg, yg) and the image of
// its centre (x, y) all depend on the centre's position only. The hybrid
// controller's C = W L+ branch [6.98] runs (the host no longer refuses L_hat of
// rank 3 < 5) and e1 converges.
TEST(Singularity, HybridRunsWithRedundantFeatures) {
  const host::RunResult r = run(from_yaml(
      "include: ../../../scenes/sphere_ibvs.yaml\nname: redundant\n"
      "targets:\n"
      "  - {name: ball, body: ball, sphere: {center: [0, 0, 0], radius: 0.05}}\n"
      "  - {name: centre, body: ball, points: [[0, 0, 0]]}\n"
      "sensors:\n"
      "  - {name: b, plugin: camera_sphere, camera: camera, params: {target: ball}}\n"
      "  - {name: c, plugin: camera_points, camera: camera, params: {target: centre}}\n"
      "controller: {plugin: hybrid, params: {secondary: velocity}, gain: 0.5}\n"
      "stop: {error_norm: 1.0e-6, max_iterations: 3000}\n"));
  ASSERT_TRUE(r.summary.converged) << r.summary.reason << ": " << r.summary.message;
  const auto rank = r.log.column("rank");
  for (double v : rank) EXPECT_EQ(v, 3.0);
  int k = 0;
  for (const auto& c : r.log.columns()) k += c.name.rfind("sstar_", 0) == 0 ? 1 : 0;
  EXPECT_EQ(k, 5);
}

// --- camera_points under model error -----------------------------------------

// The standard 4-point task with C = ((L_hat + L*)/2)+ [6.86] and a camera
// model that is wrong (focal lengths and principal point). The stability
// column is min eig of the symmetric part of D L_s [6.81], recomputed here
// from the logged camera poses: the points projected by the true camera, read
// back through the model (x_m = (cx + fx x - cx_m) / fx_m), L_hat [6.16]
// written out at x_m with the true depth, L* at s* with Z*, and the exact L_s
// of the measured s: the true [6.16] with its rows scaled by fx / fx_m, fy / fy_m.
Eigen::Matrix<double, 2, 6> point_matrix(double x, double y, double Z) {
  Eigen::Matrix<double, 2, 6> L;
  L << -1.0 / Z, 0.0, x / Z, x * y, -(1.0 + x * x), y, 0.0, -1.0 / Z, y / Z, 1.0 + y * y, -x * y, -x;
  return L;
}

TEST(ModelError, CameraPointsStabilityColumnMatchesAnIndependentComputation) {
  const scene::Scene scene = from_yaml(
      kSquare +
      "cameras:\n"
      "  - name: camera\n"
      "    intrinsics: {fx: 800, fy: 800, cx: 320, cy: 240, width: 640, height: 480}\n"
      "    model_intrinsics: {fx: 720, fy: 860, cx: 300, cy: 255, width: 640, height: 480}\n"
      "    relative_to: target\n"
      "    initial_cMo: {translation: [0.15, -0.1, 1.0], theta_u_deg: [10, -10, 50]}\n"
      "    desired_cMo: {translation: [0, 0, 0.75]}\n"
      "sensors:\n"
      "  - {name: p, plugin: camera_points, camera: camera, params: {target: square}}\n"
      "controller: {plugin: regulator, params: {combination: mean}, gain: 0.5}\n"
      "stop: {max_iterations: 40}\n");
  const host::RunResult r = run(scene);
  ASSERT_GE(r.log.num_rows(), 40u) << r.summary.reason << ": " << r.summary.message;
  const scene::CameraIntrinsics& K = scene.cameras[0].intrinsics;
  const scene::CameraIntrinsics& M = scene.cameras[0].model_intrinsics;
  const Pose wMo = scene.find_body("target")->wMb;
  const std::vector<Vector3>& P = scene.find_target("square")->points;
  struct Image {
    MatrixX L_hat, L_true;
  };
  const auto image_at = [&](const Pose& wMc) {
    Image im{MatrixX(8, 6), MatrixX(8, 6)};
    for (int i = 0; i < 4; ++i) {
      const Vector3 X = inverse(wMc) * wMo * P[static_cast<std::size_t>(i)];
      const double x = X.x() / X.z(), y = X.y() / X.z();
      const double xm = (K.cx + K.fx * x - M.cx) / M.fx, ym = (K.cy + K.fy * y - M.cy) / M.fy;
      im.L_hat.middleRows<2>(2 * i) = point_matrix(xm, ym, X.z());
      im.L_true.middleRows<2>(2 * i) = Eigen::Vector2d(K.fx / M.fx, K.fy / M.fy).asDiagonal() * point_matrix(x, y, X.z());
    }
    return im;
  };
  const MatrixX L_star = image_at(scene.cameras[0].wMc_desired).L_hat;
  for (std::size_t row = 0; row < 40; row += 13) {
    Pose wMc = Pose::Identity();
    wMc.translation() = Vector3(r.log.at(row, "cam_x"), r.log.at(row, "cam_y"), r.log.at(row, "cam_z"));
    wMc.linear() =
        rotation_from_theta_u(Vector3(r.log.at(row, "cam_tux"), r.log.at(row, "cam_tuy"), r.log.at(row, "cam_tuz")));
    const Image now = image_at(wMc);
    const Matrix6 DLs = pseudo_inverse(MatrixX(0.5 * (now.L_hat + L_star))) * now.L_true;
    const double expected =
        Eigen::SelfAdjointEigenSolver<Matrix6>(0.5 * (DLs + DLs.transpose())).eigenvalues()(0);
    EXPECT_NEAR(r.log.at(row, "stability_min_eig"), expected, 1e-9) << "row " << row;
  }
}

// --- a run outlives its registry; one model, many runs, many threads ----------

TEST(ModelAndRuns, SimulationOutlivesItsRegistryAndModelHandle) {
  std::unique_ptr<host::Simulation> sim;
  {
    const scene::Scene scene = scene::load_scene(kScenes + "square_ibvs_mean.yaml");
    const loader::PluginRegistry registry = host::registry_for(scene);
    sim = std::make_unique<host::Simulation>(std::make_shared<const host::Model>(scene, registry));
  }  // the registry and the caller's model handle are gone; the plugins' code must stay mapped
  const host::RunResult& r = sim->run();
  EXPECT_TRUE(r.summary.converged) << r.summary.reason;
  sim.reset();  // destroy() runs in still-loaded libraries
}

TEST(ModelAndRuns, ThreadsGiveTheSerialLogBytes) {
  const auto model = model_of(scene::load_scene(kScenes + "square_ibvs_mean.yaml"));
  const std::string serial = host::Simulation(model).run().log.to_csv();
  ASSERT_GT(serial.size(), 1000u);
  constexpr int kThreads = 4;
  std::vector<std::string> logs(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] { logs[static_cast<std::size_t>(t)] = host::Simulation(model).run().log.to_csv(); });
  for (auto& th : threads) th.join();
  for (int t = 0; t < kThreads; ++t) EXPECT_EQ(logs[static_cast<std::size_t>(t)], serial) << "thread " << t;
}

// The model reads its meshes once: a run made after the mesh file is gone
// still has the mesh (a ray cast onto it through a sensor would find it; here
// the run simply starts and converges).
TEST(ModelAndRuns, MeshesAreReadOnceByTheModel) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("servosim_seams_mesh_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path mesh = dir / "tetra.obj";
  fs::copy_file(fs::path(SERVOSIM_SOURCE_DIR) / "assets/meshes/unit_tetrahedron.obj", mesh,
                fs::copy_options::overwrite_existing);
  const std::string yaml = "include: " + kScenes + "common/square_world.yaml\nname: seams\n" +
                           "world:\n  bodies:\n"
                           "    - {name: target, pose: {translation: [0, 0, 0]}, shape: {type: box, size: [0.3, 0.3, "
                           "0.005]}}\n"
                           "    - {name: rock, pose: {translation: [1, 0, 0]}, shape: {type: mesh, file: " +
                           mesh.string() +
                           "}}\n"
                           "sensors:\n"
                           "  - {name: p, plugin: camera_points, camera: camera, params: {target: square}}\n"
                           "controller: {plugin: regulator, params: {combination: mean}, gain: 0.5}\n";
  const auto model = model_of(scene::load_scene_from_string(yaml, (dir / "scene.yaml").string()));
  fs::remove_all(dir);
  host::Simulation sim(model);
  EXPECT_TRUE(sim.run().summary.converged);
}

TEST(ModelAndRuns, InstanceSeedsComeFromTheScenesSeedAndName) {
  EXPECT_EQ(host::instance_seed(1, "p"), host::instance_seed(1, "p"));
  EXPECT_NE(host::instance_seed(1, "p"), host::instance_seed(2, "p"));
  EXPECT_NE(host::instance_seed(1, "p"), host::instance_seed(1, "q"));
  EXPECT_NE(host::instance_seed(0, ""), 0u);
}

// --- a sensor's frame need not be a camera ---------------------------------

// A frame carried by the controlled camera, without intrinsics: a sensor that
// needs none runs on it; a camera sensor is refused by its plugin, at its entry.
TEST(SensorFrames, AFrameWithoutIntrinsicsCarriesASensor) {
  const std::string head = kSquare +
                           "frames:\n"
                           "  - {name: probe, mount: {body: camera, pose: {translation: [0.05, 0, 0]}}}\n"
                           "controller: {plugin: regulator, params: {combination: mean}, gain: 0.5}\n"
                           "sensors:\n"
                           "  - {name: p, plugin: camera_points, camera: camera, params: {target: square}}\n";
  const host::RunResult r =
      run(from_yaml(head + "  - {name: f, plugin: faulty_sensor, frame: probe, role: secondary}\n"));
  EXPECT_TRUE(r.summary.converged) << r.summary.reason << ": " << r.summary.message;
  try {
    run(from_yaml(head + "  - {name: q, plugin: camera_points, frame: probe, params: {target: square}}\n"));
    ADD_FAILURE() << "a camera sensor on a frame without intrinsics was accepted";
  } catch (const host::SetupError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("sensors[1] (q): "), std::string::npos) << what;
    EXPECT_NE(what.find("camera_points: the frame 'probe' of sensor 'q' is not a camera (it has no intrinsics)"),
              std::string::npos)
        << what;
  }
}

}  // namespace
}  // namespace servosim
