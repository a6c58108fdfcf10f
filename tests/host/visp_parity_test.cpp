// servosim against ViSP itself, iteration by iteration: the standard 4-point
// task as a ViSP program writes it (vpServo with vpFeaturePoint, the camera
// moved by vpSimulatorCamera: wMc <- wMc exp(v dt)), and the same task as a
// shipped scene. Every iteration's |s - s*|, velocity and camera pose must
// agree, and the run must end at the same iteration. Built only where ViSP
// is installed (cmake/ViSPReference.cmake; CI installs it).
#include <gtest/gtest.h>

#include <visp3/vs/vpAdaptiveGain.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "servosim/host/model.hpp"
#include "servosim/host/simulation.hpp"
#include "servosim/output/log_columns.hpp"
#include "servosim/scene/scene_loader.hpp"
#include "visp_square_task.hpp"

namespace servosim {
namespace {

const std::string kScenes = std::string(SERVOSIM_SOURCE_DIR) + "/scenes/";

// One iteration of either run: |s - s*| before the motion, the velocity
// applied, and the camera pose cMo the iteration started from.
struct Iteration {
  double error_norm = 0.0;
  Vector6 v = Vector6::Zero();
  Eigen::Matrix4d cMo = Eigen::Matrix4d::Identity();
};

struct Case {
  const char* name;
  const char* scene;
  const char* combination;                 // servosim's regulator; ViSP's interaction matrix type
  vpServo::vpServoIteractionMatrixType visp_type;
  bool adaptive;                           // vpAdaptiveGain(4, 0.4, 30), else lambda = 0.5
};

// The ViSP program: ViSP's own 4-point tutorial (visp_square_task.hpp),
// stopped at |e|^2 < threshold^2.
std::vector<Iteration> run_visp(const Case& c, double threshold, int max_iterations) {
  test::VispSquareTask visp(c.visp_type, 0.040);
  if (c.adaptive)
    visp.task.setLambda(vpAdaptiveGain(4, 0.4, 30));
  else
    visp.task.setLambda(0.5);
  std::vector<Iteration> out;
  for (int k = 0; k < max_iterations; ++k) {
    const vpHomogeneousMatrix cMo = visp.track();
    const vpColVector v = visp.task.computeControlLaw();
    Iteration it;
    it.error_norm = std::sqrt(visp.task.getError().sumSquare());
    for (unsigned i = 0; i < 6; ++i) it.v(i) = v[i];
    for (unsigned r = 0; r < 4; ++r)
      for (unsigned col = 0; col < 4; ++col) it.cMo(r, col) = cMo[r][col];
    out.push_back(it);
    // vpSimulatorCamera would scale a velocity beyond 1 m/s or 90 deg/s
    // down; servosim's free-flying camera does not: the comparison holds
    // only while ViSP's stays below (checked by the caller).
    visp.robot.setVelocity(vpRobot::CAMERA_FRAME, v);
    if (visp.task.getError().sumSquare() < threshold * threshold) break;
  }
  return out;
}

std::vector<Iteration> run_servosim(const Case& c, double threshold, int max_iterations) {
  scene::Scene scene = scene::load_scene(kScenes + c.scene);
  for (auto& p : scene.controller.params)
    if (p.key == "combination") p.value = c.combination;
  scene.stop.error_norm = threshold;
  scene.stop.max_iterations = max_iterations;
  const loader::PluginRegistry registry = host::registry_for(scene);
  host::Simulation sim(scene, registry);
  std::vector<Pose> wMc;
  do {
    wMc.push_back(sim.wMc());
  } while (sim.step());
  const output::RunLog& log = sim.result().log;
  std::vector<Iteration> out;
  const Pose wMo = Pose::Identity();  // the target body sits at the world origin
  for (std::size_t row = 0; row < log.num_rows(); ++row) {
    Iteration it;
    it.error_norm = log.at(row, output::columns::error_norm);
    for (int i = 0; i < 6; ++i) it.v(i) = log.at(row, output::columns::twist[i]);
    it.cMo = (wMc[row].inverse() * wMo).matrix();
    out.push_back(it);
  }
  return out;
}

class VispParity : public ::testing::TestWithParam<Case> {};

TEST_P(VispParity, EveryIterationAgreesWithViSP) {
  const Case& c = GetParam();
  constexpr double kThreshold = 0.01;  // ViSP's tutorials: |e|^2 < 1e-4
  constexpr int kMax = 1000;
  const std::vector<Iteration> visp = run_visp(c, kThreshold, kMax);
  const std::vector<Iteration> ours = run_servosim(c, kThreshold, kMax);
  ASSERT_GT(visp.size(), 10u);
  ASSERT_LT(visp.size(), static_cast<std::size_t>(kMax)) << "ViSP did not converge";
  EXPECT_EQ(ours.size(), visp.size()) << "servosim stops at iteration " << ours.size() - 1 << ", ViSP at "
                                      << visp.size() - 1;
  double worst_e = 0.0, worst_v = 0.0, worst_pose = 0.0;
  for (std::size_t k = 0; k < std::min(ours.size(), visp.size()); ++k) {
    ASSERT_LE(visp[k].v.head<3>().cwiseAbs().maxCoeff(), 1.0) << "ViSP's simulator saturates at iteration " << k;
    ASSERT_LE(visp[k].v.tail<3>().cwiseAbs().maxCoeff(), vpMath::rad(90)) << "ViSP's simulator saturates";
    worst_e = std::max(worst_e, std::abs(ours[k].error_norm - visp[k].error_norm));
    worst_v = std::max(worst_v, (ours[k].v - visp[k].v).cwiseAbs().maxCoeff());
    worst_pose = std::max(worst_pose, (ours[k].cMo - visp[k].cMo).cwiseAbs().maxCoeff());
  }
  std::cout << c.name << ": " << visp.size() - 1 << " iterations; largest difference from ViSP: |e| " << worst_e
            << ", v " << worst_v << ", cMo " << worst_pose << "\n";
  EXPECT_LT(worst_e, 1e-12);
  EXPECT_LT(worst_v, 1e-12);
  EXPECT_LT(worst_pose, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(
    FourPoints, VispParity,
    ::testing::Values(Case{"current", "square_ibvs_current.yaml", "current", vpServo::CURRENT, false},
                      Case{"desired", "square_ibvs_desired.yaml", "desired", vpServo::DESIRED, false},
                      Case{"mean", "square_ibvs_mean.yaml", "mean", vpServo::MEAN, false},
                      Case{"adaptive_current", "square_ibvs_adaptive.yaml", "current", vpServo::CURRENT, true},
                      Case{"adaptive_desired", "square_ibvs_adaptive.yaml", "desired", vpServo::DESIRED, true},
                      Case{"adaptive_mean", "square_ibvs_adaptive.yaml", "mean", vpServo::MEAN, true}),
    [](const ::testing::TestParamInfo<Case>& param_info) { return std::string(param_info.param.name); });

}  // namespace
}  // namespace servosim
