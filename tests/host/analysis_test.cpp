// servosim analyze through the host on real scenes: the chapter's worked
// examples of virtual links (4 points: rigid; a centred sphere: pivot ball
// [6.89]; four rangefinders on a plane: planar rest [6.106]; one image
// point: annulate linear; one rangefinder: punctual), the stability products
// against matrices written here from [6.16] and the scene's poses, the
// singularity cylinder against a hand computation, and the command itself.
#include "servosim/host/analysis.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "read_file.hpp"
#include "run_servosim.hpp"
#include "servosim/host/model.hpp"
#include "servosim/host/simulation.hpp"
#include "servosim/math/linalg.hpp"
#include "servosim/scene/scene_loader.hpp"

namespace servosim::host {
namespace {

namespace fs = std::filesystem;

const std::string kScenes = std::string(SERVOSIM_SOURCE_DIR) + "/scenes/";
const std::string kTestScenes = std::string(SERVOSIM_TEST_SCENES) + "/";

AnalysisReport analyze_file(const std::string& path, const std::optional<Vector3>& at = std::nullopt) {
  Simulation sim(make_model(scene::load_scene(path)));
  return analyze(sim, at);
}

// [6.16] for a point at (X, Y, Z) in the camera frame, normalized coordinates.
MatrixX point_L(const Vector3& cX) {
  const double x = cX.x() / cX.z(), y = cX.y() / cX.z(), Z = cX.z();
  MatrixX L(2, 6);
  L << -1 / Z, 0, x / Z, x * y, -(1 + x * x), y,  //
      0, -1 / Z, y / Z, 1 + y * y, -x * y, -x;
  return L;
}

// The square's four points (common/square_world.yaml) seen from cMo.
MatrixX square_L(const Pose& cMo) {
  const Vector3 oX[4] = {{-0.1, -0.1, 0}, {0.1, -0.1, 0}, {0.1, 0.1, 0}, {-0.1, 0.1, 0}};
  MatrixX L(8, 6);
  for (int i = 0; i < 4; ++i) L.middleRows(2 * i, 2) = point_L(cMo * oX[i]);
  return L;
}

Pose pose(const Vector3& t, const Vector3& theta_u_deg) {
  Pose p = Pose::Identity();
  const double angle = theta_u_deg.norm() * M_PI / 180.0;
  if (angle > 0) p.linear() = Eigen::AngleAxisd(angle, theta_u_deg.normalized()).toRotationMatrix();
  p.translation() = t;
  return p;
}

double min_sym_eig(const MatrixX& M) {
  return Eigen::SelfAdjointEigenSolver<MatrixX>(0.5 * (M + M.transpose())).eigenvalues()(0);
}

MatrixX pinv(const MatrixX& A) { return A.completeOrthogonalDecomposition().pseudoInverse(); }

const StabilityCondition& condition(const ConfigurationAnalysis& c, const std::string& equation) {
  for (const StabilityCondition& s : c.stability)
    if (s.equation == equation) return s;
  throw std::logic_error("no " + equation);
}

TEST(Analysis, FourPointsAreRigidAndTheirStabilityProductsMatchMatricesWrittenHere) {
  const AnalysisReport r = analyze_file(kScenes + "square_ibvs_mean.yaml");
  ASSERT_EQ(r.configurations.size(), 2u);
  const Pose cMo_initial = pose({0.15, -0.1, 1.0}, {10, -10, 50});
  const Pose cMo_desired = pose({0, 0, 0.75}, {0, 0, 0});
  for (const ConfigurationAnalysis& c : r.configurations) {
    SCOPED_TRACE(c.at.label);
    ASSERT_TRUE(c.problem.empty()) << c.problem;
    EXPECT_EQ(c.link.N, 0);
    EXPECT_EQ(c.link.name, LinkName::Rigid);
    EXPECT_EQ(c.kernel_of, "L_true");
    EXPECT_EQ(c.L_hat.rank, 6);
    ASSERT_TRUE(c.L_true.given);
    ASSERT_TRUE(c.has_D) << c.controller_problem;
  }
  const ConfigurationAnalysis& initial = r.configurations[0];
  const ConfigurationAnalysis& desired = r.configurations[1];
  // The camera is the free-flying control frame: L in it is [6.16] itself.
  const MatrixX L0 = square_L(cMo_initial), Ls = square_L(cMo_desired);
  EXPECT_LT((initial.L_true.L - L0).norm(), 1e-9);
  EXPECT_LT((desired.L_true.L - Ls).norm(), 1e-9);
  EXPECT_LT((desired.L_hat.L - Ls).norm(), 1e-9) << "no model error, depth current";
  // The singular values, computed here.
  EXPECT_LT((initial.L_true.singular_values - Eigen::JacobiSVD<MatrixX>(L0).singularValues()).norm(), 1e-9);

  // [6.66] at s*: C = (L/2 + L*/2)+ = L*+ there: C L (C L)^-1 = I.
  const MatrixX C = pinv(0.5 * (Ls + Ls));
  const MatrixX M66 = C * Ls * (C * Ls).inverse();
  const StabilityCondition& c66 = condition(desired, "[6.66]");
  ASSERT_TRUE(c66.applicable) << c66.reason;
  EXPECT_GT(c66.min_eigenvalue, 0.0);
  EXPECT_NEAR(c66.min_eigenvalue, min_sym_eig(M66), 1e-9);
  EXPECT_TRUE(c66.holds);
  // [6.81] at the initial pose: L*+ L(initial), far from I.
  const StabilityCondition& c81 = condition(initial, "[6.81]");
  ASSERT_TRUE(c81.applicable) << c81.reason;
  EXPECT_NEAR(c81.min_eigenvalue, min_sym_eig(pinv(Ls) * L0), 1e-9);
  EXPECT_LT(c81.min_eigenvalue, 0.99);
  // [6.66] at the initial pose, C the mean law's: C L (C L-hat)^-1 with L-hat = L is I.
  EXPECT_NEAR(condition(initial, "[6.66]").min_eigenvalue, 1.0, 1e-9);
  const StabilityCondition& c68 = condition(initial, "[6.68]");
  EXPECT_FALSE(c68.applicable);
  EXPECT_NE(c68.reason.find("k = 8"), std::string::npos) << c68.reason;
  // The log's D L_true: the mean law's D at the initial pose, computed here.
  const MatrixX D0 = pinv(0.5 * (L0 + Ls));
  EXPECT_NEAR(initial.logged_stability, min_sym_eig(D0 * L0), 1e-9);
}

TEST(Analysis, AFocalErrorInTheModelLowersTheStabilityProducts) {
  const AnalysisReport exact = analyze_file(kScenes + "square_ibvs_mean.yaml");
  const AnalysisReport wrong = analyze_file(kTestScenes + "analysis_square_focal_error.yaml");
  const ConfigurationAnalysis& e = exact.configurations[1];
  const ConfigurationAnalysis& w = wrong.configurations[1];
  ASSERT_TRUE(w.problem.empty()) << w.problem;
  ASSERT_TRUE(w.has_D) << w.controller_problem;
  // The model differs from the truth now.
  EXPECT_GT((w.L_hat.L - w.L_true.L).norm(), 0.1);
  // The product from the report's matrices: at s*, C = (L-hat/2 + L-hat*/2)+.
  const MatrixX C = pinv(0.5 * (w.L_hat.L + w.L_hat_star));
  const MatrixX M66 = C * w.L_true.L * (C * w.L_hat.L).inverse();
  const StabilityCondition& c66 = condition(w, "[6.66]");
  ASSERT_TRUE(c66.applicable) << c66.reason;
  EXPECT_NEAR(c66.min_eigenvalue, min_sym_eig(M66), 1e-9);
  EXPECT_LT(c66.min_eigenvalue, condition(e, "[6.66]").min_eigenvalue - 0.2);
  EXPECT_LT(condition(w, "[6.81]").min_eigenvalue, condition(e, "[6.81]").min_eigenvalue - 0.2);
}

TEST(Analysis, SingularityCylinderOfTheSquaresFirstThreePoints) {
  const AnalysisReport r = analyze_file(kScenes + "square_ibvs_mean.yaml");
  // Points (-0.1, -0.1), (0.1, -0.1), (0.1, 0.1) on z = 0: circumcircle centred at the
  // target's origin, radius sqrt(0.02), axis the target's z. C at oMc's origin.
  const double radius = std::sqrt(0.02);
  for (const auto& [c, cMo] : {std::make_pair(&r.configurations[0], pose({0.15, -0.1, 1.0}, {10, -10, 50})),
                               std::make_pair(&r.configurations[1], pose({0, 0, 0.75}, {0, 0, 0}))}) {
    ASSERT_EQ(c->cylinders.size(), 1u);
    const ThreePointSingularity& s = c->cylinders[0].singularity;
    const Vector3 oC = cMo.inverse().translation();
    ASSERT_TRUE(s.defined);
    EXPECT_NEAR(s.radius, radius, 1e-12);
    EXPECT_NEAR(s.distance, std::abs(std::hypot(oC.x(), oC.y()) - radius), 1e-9);
    EXPECT_NEAR(s.plane_distance, std::abs(oC.z()), 1e-9);
    EXPECT_FALSE(s.aligned_in_image);
  }
}

TEST(Analysis, CentredSphereIsAPivotBallWhoseKernelAtTheCentreIsEquation689) {
  // sphere_ibvs: the sphere's centre on the optical axis at the desired pose;
  // the default point is the ball's body origin, the sphere's centre.
  const AnalysisReport r = analyze_file(kScenes + "sphere_ibvs.yaml");
  MatrixX S689 = MatrixX::Zero(6, 3);
  S689.bottomRows(3) = Matrix3::Identity();
  const ConfigurationAnalysis& d = r.configurations[1];
  ASSERT_TRUE(d.problem.empty()) << d.problem;
  EXPECT_EQ(d.link.name, LinkName::PivotBall) << d.link.reason;
  EXPECT_EQ(d.link.N, 3);
  EXPECT_LT((d.point_c - Vector3(0, 0, 0.5)).norm(), 1e-12);
  EXPECT_LT((d.kernel_echelon - S689).norm(), 1e-8);
  EXPECT_EQ(d.link.rotations.cols(), 3) << "three pure rotations about the centre";
  // Off the axis too (the initial pose), the rotations are about the sphere's centre.
  const ConfigurationAnalysis& i = r.configurations[0];
  EXPECT_EQ(i.link.name, LinkName::PivotBall) << i.link.reason;
  EXPECT_LT((i.kernel_echelon - S689).norm(), 1e-8);
  EXPECT_LT(i.centre_point.norm(), 1e-8);
  // Expressed at the camera's origin instead, the kernel is not [6.89]'s.
  const Vector3 camera_in_ball(0, 0, -0.5);  // desired cMo = (0, 0, 0.5), no rotation
  const ConfigurationAnalysis at_camera = analyze_file(kScenes + "sphere_ibvs.yaml", camera_in_ball).configurations[1];
  EXPECT_EQ(at_camera.link.name, LinkName::PivotBall);
  EXPECT_GT((at_camera.kernel_echelon - S689).norm(), 0.1);
  EXPECT_LT((at_camera.centre_point - Vector3::Zero()).norm(), 1e-8) << "the centre is still the sphere's";
}

TEST(Analysis, FourRangefindersOnAPlaneAreAPlanarRestWithTheKernelOfEquation6106) {
  const AnalysisReport r = analyze_file(kScenes + "proximity_planar_rest.yaml");
  const ConfigurationAnalysis& d = r.configurations[1];
  ASSERT_TRUE(d.problem.empty()) << d.problem;
  EXPECT_EQ(d.L_true.rank, 3);
  EXPECT_EQ(d.link.name, LinkName::PlanarRest) << d.link.reason;
  // At the desired pose the camera's axes are the wall's: [6.106] as printed.
  MatrixX S6106 = MatrixX::Zero(6, 3);
  S6106(0, 0) = S6106(1, 1) = S6106(5, 2) = 1.0;
  EXPECT_LT((d.kernel_echelon - S6106).norm(), 1e-8);
  for (const StabilityCondition& s : d.stability) EXPECT_FALSE(s.applicable) << s.equation;
}

TEST(Analysis, OneImagePointIsAnAnnulateLinearAboutThe3dPoint) {
  const Vector3 point(0.05, -0.03, 0);  // the target's one point, in its body frame
  const AnalysisReport r = analyze_file(kTestScenes + "analysis_single_point.yaml", point);
  for (const ConfigurationAnalysis& c : r.configurations) {
    SCOPED_TRACE(c.at.label);
    ASSERT_TRUE(c.problem.empty()) << c.problem;
    EXPECT_EQ(c.link.N, 4);
    EXPECT_EQ(c.link.T, 1);
    EXPECT_EQ(c.link.R, 3);
    EXPECT_EQ(c.link.name, LinkName::AnnulateLinear) << c.link.reason;
    // The translation is along the projection ray, C to the point (c.point_c).
    const Vector3 t = c.link.translations.col(0).head<3>();
    EXPECT_LT(t.cross(c.point_c.normalized()).norm(), 1e-8);
    // At the point itself, three pure rotations, and the centre is there.
    EXPECT_EQ(c.link.rotations.cols(), 3);
    EXPECT_LT((c.centre_point - point).norm(), 1e-8);
  }
}

TEST(Analysis, OneRangefinderOnAPlaneIsPunctual) {
  const AnalysisReport r = analyze_file(kTestScenes + "analysis_one_rangefinder.yaml");
  const ConfigurationAnalysis& d = r.configurations[1];
  ASSERT_TRUE(d.problem.empty()) << d.problem;
  EXPECT_EQ(d.link.N, 5);
  EXPECT_EQ(d.link.name, LinkName::Punctual) << d.link.reason;
  // The free translations span the wall's plane, the camera's (x, y) at the desired pose.
  EXPECT_LT(d.link.translations.row(2).norm(), 1e-8);
  EXPECT_EQ(r.point_frame, "the control frame 'camera'");
}

// ---- the command

using servosim::test::CommandResult;
using servosim::test::servosim;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(testing::TempDir()) / ("servosim_analyze_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(AnalyzeCommand, PrintsRigidForTheSquareAndWritesJson) {
  const fs::path dir = fresh_dir("json");
  const fs::path json = dir / "analysis.json";
  const CommandResult r = servosim("analyze " + kScenes + "square_ibvs_mean.yaml --json " + json.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("rigid"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("[6.66]"), std::string::npos) << r.output;
  const nlohmann::json j = nlohmann::json::parse(servosim::test::read_file(json.string()));
  EXPECT_EQ(j["format"], "servosim-analysis");
  ASSERT_EQ(j["configurations"].size(), 2u);
  EXPECT_EQ(j["configurations"][0]["label"], "initial");
  EXPECT_EQ(j["configurations"][1]["kernel"]["link"], "rigid");
  EXPECT_EQ(j["configurations"][1]["L_true"]["rank"], 6);
  EXPECT_EQ(j["configurations"][1]["stability"][0]["equation"], "[6.66]");
  EXPECT_EQ(j["configurations"][1]["stability"][0]["holds"], true);
  EXPECT_TRUE(j["configurations"][1]["stability"][1]["holds"].is_null());
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_EQ(e.path(), json) << "no temporary file left";
}

TEST(AnalyzeCommand, ABadPointIsRefusedWithExitCode2) {
  for (const char* bad : {"1,2", "a,b,c", "1,2,3,4", "1,,3", "nan,0,0"}) {
    const CommandResult r = servosim("analyze " + kScenes + "square_ibvs_mean.yaml --at " + bad);
    EXPECT_EQ(r.code, 2) << bad << ": " << r.output;
    EXPECT_NE(r.output.find("--at"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("expected x,y,z"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("rigid"), std::string::npos) << "nothing analysed";
  }
  const CommandResult ok = servosim("analyze " + kScenes + "square_ibvs_mean.yaml --at 0.1,-0.1,0");
  EXPECT_EQ(ok.code, 0) << ok.output;
}

TEST(AnalyzeCommand, AlongARunsLogAndRefusingAFileThatIsNotOne) {
  const fs::path dir = fresh_dir("along");
  const CommandResult run = servosim("run " + kScenes + "square_ibvs_mean.yaml --no-plots -q --out " + (dir / "run").string());
  ASSERT_EQ(run.code, 0) << run.output;
  const fs::path json = dir / "along.json";
  const CommandResult r = servosim("analyze " + kScenes + "square_ibvs_mean.yaml --along " +
                                   (dir / "run" / "log.csv").string() + " --json " + json.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(servosim::test::read_file(json.string()));
  std::ifstream log(dir / "run" / "log.csv");
  std::size_t lines = 0;
  for (std::string line; std::getline(log, line);) ++lines;
  ASSERT_EQ(j["configurations"].size(), 2 + (lines - 1));
  EXPECT_EQ(j["configurations"][2]["iteration"], 0);
  // The first logged pose is the initial one.
  EXPECT_EQ(j["configurations"][2]["kernel"]["link"], "rigid");
  const double s0 = j["configurations"][0]["s"][0], s0_logged = j["configurations"][2]["s"][0];
  EXPECT_NEAR(s0_logged, s0, 1e-6);

  const CommandResult bad = servosim("analyze " + kScenes + "square_ibvs_mean.yaml --along " + kScenes +
                                     "sphere_ibvs.yaml");
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--along"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace servosim::host
