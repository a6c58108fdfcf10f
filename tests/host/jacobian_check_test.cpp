// `servosim check --jacobian`: every shipped scene's interaction matrices
// match central differences of s at the initial and the desired pose; a wrong
// entry is caught and named (feature, twist column); L-hat decides only for a
// sensor without L_true; angle rows are wrapped at the branch cut; rows and
// measures that fail are reported, not judged; the command's exit codes.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "run_servosim.hpp"
#include "egl_skip.hpp"
#include "servosim/host/jacobian_check.hpp"
#include "servosim/host/model.hpp"
#include "servosim/host/simulation.hpp"
#include "servosim/scene/scene_loader.hpp"

namespace servosim {
namespace {

namespace fs = std::filesystem;
using host::CheckOutcome;
using host::CheckedAt;

const std::string kScenes = std::string(SERVOSIM_SOURCE_DIR) + "/scenes/";

host::JacobianReport check(const scene::Scene& scene) {
  host::Simulation sim(host::make_model(scene, {SERVOSIM_TEST_FIXTURE_DIR}));
  const Eigen::Matrix4d before = sim.wMc().matrix();
  host::JacobianReport report = host::check_jacobians(sim);
  EXPECT_EQ(sim.wMc().matrix(), before) << "the plant is put back exactly";
  EXPECT_EQ(report.checks.size(), 2 * scene.sensors.size());
  return report;
}

// A scene in tests/host/scenes (for its includes) from YAML text.
scene::Scene scene_from(const std::string& yaml) {
  return scene::load_scene_from_string(yaml, std::string(SERVOSIM_TEST_SCENES) + "/jacobian.yaml");
}

// The square world with one wrong_jacobian sensor named "bad"; `params` are its extra parameters.
std::string wrong_jacobian_yaml(const std::string& params, const std::string& include = "../../../scenes/") {
  return "include: " + include + "common/square_world.yaml\n"
         "name: wrong_jacobian\n"
         "sensors:\n"
         "  - {name: bad, plugin: wrong_jacobian, camera: camera, params: {target: square" +
         (params.empty() ? "" : ", " + params) +
         "}}\n"
         "controller:\n"
         "  plugin: regulator\n"
         "  gain: 0.5\n";
}

TEST(JacobianCheck, EveryShippedSceneMatchesAtBothPoses) {
  int scenes = 0;
  for (const auto& entry : fs::directory_iterator(kScenes)) {
    if (entry.path().extension() != ".yaml") continue;
    ++scenes;
    SCOPED_TRACE(entry.path().filename().string());
    scene::Scene shipped = scene::load_scene(entry.path().string());
    // A sensor measuring from pixels is not checked (its s moves in the
    // pixels' steps, RenderedSensorsAreNotChecked): its ideal mode is.
    for (scene::Sensor& sensor : shipped.sensors)
      for (scene::PluginParam& p : sensor.params)
        if (p.key == "mode") p.value = "ideal";
    const host::JacobianReport report = check(shipped);
    const std::string text = host::format_jacobian_report(report);
    EXPECT_FALSE(report.failed()) << text;
    EXPECT_TRUE(report.complete()) << text;
    for (const host::SensorCheck& c : report.checks) {
      EXPECT_EQ(c.outcome, CheckOutcome::Pass) << c.label << "\n" << text;
      EXPECT_TRUE(c.L_true.given) << c.label << ": every shipped sensor gives L_true";
      EXPECT_TRUE(c.L_true.judged);
      EXPECT_FALSE(c.L_hat.judged);
      EXPECT_LE(c.L_true.compare.worst().error, report.options.tolerance) << c.label << "\n" << text;
    }
    EXPECT_NE(text.find("verdict: PASS"), std::string::npos) << text;
  }
  EXPECT_GE(scenes, 11);
}

TEST(JacobianCheck, RenderedSensorsAreNotChecked) {
  SERVOSIM_SKIP_WITHOUT_RENDERER();  // setting the run up measures s* from a rendered image
  const host::JacobianReport report = check(scene::load_scene(kScenes + "square_ibvs_rendered.yaml"));
  const std::string text = host::format_jacobian_report(report);
  EXPECT_FALSE(report.failed()) << text;
  EXPECT_FALSE(report.complete()) << text;
  ASSERT_FALSE(report.checks.empty());
  for (const host::SensorCheck& c : report.checks) {
    EXPECT_EQ(c.outcome, CheckOutcome::NotChecked) << text;
    EXPECT_NE(c.problem.find("measured from rendered pixels (mode: rendered)"), std::string::npos) << c.problem;
  }
}

TEST(JacobianCheck, AWrongEntryOfLTrueFailsAndIsNamed) {
  // The sign of w_y in row 1 (y): -x y, not small for corner 0 of the square at either pose.
  const host::JacobianReport report = check(scene_from(wrong_jacobian_yaml("wrong_row: 1, wrong_column: 4")));
  const std::string text = host::format_jacobian_report(report);
  EXPECT_TRUE(report.failed()) << text;
  for (const host::SensorCheck& c : report.checks) {
    EXPECT_EQ(c.outcome, CheckOutcome::Fail) << text;
    ASSERT_TRUE(c.L_true.judged);
    EXPECT_FALSE(c.L_true.within);
    const jacobian::RowError& w = c.L_true.compare.worst();
    EXPECT_EQ(c.names[static_cast<std::size_t>(w.row)], "bad_y");
    EXPECT_EQ(w.column, 4);
    EXPECT_GT(w.error, 1e-3);
    EXPECT_NEAR(w.analytic, -w.numeric, 1e-6 * std::abs(w.numeric) + 1e-9) << "the flipped sign";
    EXPECT_TRUE(c.L_hat.within) << "L_hat is right";
  }
  EXPECT_NE(text.find("L_true  FAIL   worst bad_y / w_y"), std::string::npos) << text;
  EXPECT_NE(text.find("initial pose: FAIL"), std::string::npos) << text;
  EXPECT_NE(text.find("desired pose: FAIL"), std::string::npos) << text;
  EXPECT_NE(text.find("verdict: FAIL"), std::string::npos) << text;
}

TEST(JacobianCheck, TheCorrectVariantPasses) {
  const host::JacobianReport report = check(scene_from(wrong_jacobian_yaml("")));
  const std::string text = host::format_jacobian_report(report);
  EXPECT_FALSE(report.failed()) << text;
  EXPECT_TRUE(report.complete()) << text;
  for (const host::SensorCheck& c : report.checks) {
    EXPECT_EQ(c.outcome, CheckOutcome::Pass) << text;
    EXPECT_TRUE(c.L_hat.within) << text;
  }
  EXPECT_NE(text.find("verdict: PASS"), std::string::npos) << text;
}

TEST(JacobianCheck, AWrongLHatIsReportedButNotJudgedWhenLTrueIsGiven) {
  // As with depth: desired or wrong model_intrinsics: L_hat is a model.
  const host::JacobianReport report =
      check(scene_from(wrong_jacobian_yaml("wrong_row: 0, wrong_column: 4, wrong_in: L_hat")));
  const std::string text = host::format_jacobian_report(report);
  EXPECT_FALSE(report.failed()) << text;
  for (const host::SensorCheck& c : report.checks) {
    EXPECT_EQ(c.outcome, CheckOutcome::Pass) << text;
    EXPECT_FALSE(c.L_hat.judged);
    EXPECT_FALSE(c.L_hat.within);
    EXPECT_EQ(c.L_hat.compare.worst().row, 0);
    EXPECT_EQ(c.L_hat.compare.worst().column, 4);
  }
  EXPECT_NE(text.find("L_hat   model  worst bad_x / w_y"), std::string::npos) << text;
}

TEST(JacobianCheck, WithoutLTrueLHatDecides) {
  {
    const host::JacobianReport report =
        check(scene_from(wrong_jacobian_yaml("wrong_row: 1, wrong_column: 4, wrong_in: L_hat, give_L_true: false")));
    const std::string text = host::format_jacobian_report(report);
    EXPECT_TRUE(report.failed()) << text;
    for (const host::SensorCheck& c : report.checks) {
      EXPECT_EQ(c.outcome, CheckOutcome::Fail) << text;
      EXPECT_FALSE(c.L_true.given);
      EXPECT_TRUE(c.L_hat.judged);
      EXPECT_EQ(c.names[static_cast<std::size_t>(c.L_hat.compare.worst().row)], "bad_y");
      EXPECT_EQ(c.L_hat.compare.worst().column, 4);
    }
    EXPECT_NE(text.find("L_true  -      not given"), std::string::npos) << text;
    EXPECT_NE(text.find("L_hat at the initial pose, bad_y / w_y"), std::string::npos) << text;
  }
  {
    const host::JacobianReport report = check(scene_from(wrong_jacobian_yaml("give_L_true: false")));
    EXPECT_FALSE(report.failed()) << host::format_jacobian_report(report);
    for (const host::SensorCheck& c : report.checks) {
      EXPECT_EQ(c.outcome, CheckOutcome::Pass);
      EXPECT_TRUE(c.L_hat.judged);
    }
  }
}

TEST(JacobianCheck, AngleRowsAreWrappedAtTheBranchCut) {
  // The camera turned half a turn about its axis from the desired pose: every
  // line's theta is theta* + pi, the end of camera_lines' range (theta* - pi,
  // theta* + pi], so a rotation about z by +-h jumps theta by 2 pi on one side.
  const host::JacobianReport report = check(scene_from(
      "include: ../../../scenes/lines_ibvs.yaml\n"
      "name: lines_half_turn\n"
      "cameras:\n"
      "  - name: camera\n"
      "    intrinsics: {fx: 800, fy: 800, cx: 320, cy: 240, width: 640, height: 480}\n"
      "    relative_to: target\n"
      "    initial_cMo: {translation: [0.02, -0.01, 0.8], theta_u_deg: [0, 0, 180]}\n"
      "    desired_cMo: {translation: [0, 0, 0.75]}\n"));
  const std::string text = host::format_jacobian_report(report);
  ASSERT_EQ(report.checks.size(), 2u);
  const host::SensorCheck& initial = report.checks[0];
  const host::SensorCheck& desired = report.checks[1];
  ASSERT_EQ(initial.at, CheckedAt::Initial);
  for (int r = 1; r < static_cast<int>(initial.s.size()); r += 2)  // theta rows
    EXPECT_NEAR(std::abs(initial.s(r) - desired.s(r)), M_PI, 1e-9) << initial.names[static_cast<std::size_t>(r)];
  EXPECT_LT(initial.numeric.cwiseAbs().maxCoeff(), 10.0) << "no 2 pi / 2h in the differences\n" << text;
  EXPECT_FALSE(report.failed()) << text;
  EXPECT_TRUE(report.complete()) << text;
}

TEST(JacobianCheck, RowsOutOfViewAreReportedNotJudged) {
  // Two corners of the square outside the image at the initial pose.
  const host::JacobianReport report = check(scene_from(
      "include: ../../../scenes/square_ibvs_current.yaml\n"
      "name: half_in_view\n"
      "cameras:\n"
      "  - name: camera\n"
      "    intrinsics: {fx: 800, fy: 800, cx: 320, cy: 240, width: 640, height: 480}\n"
      "    relative_to: target\n"
      "    initial_cMo: {translation: [0.35, 0, 1.0]}\n"
      "    desired_cMo: {translation: [0, 0, 0.75]}\n"));
  const std::string text = host::format_jacobian_report(report);
  EXPECT_FALSE(report.failed()) << text;
  EXPECT_FALSE(report.complete()) << text;
  const host::SensorCheck& initial = report.checks[0];
  EXPECT_EQ(initial.outcome, CheckOutcome::Pass) << text;
  EXPECT_EQ(initial.unchecked_rows, (std::vector<int>{2, 3, 4, 5})) << text;
  EXPECT_NE(text.find("not checked (the plugin marks them invalid here or at a perturbed pose): "
                      "p_x1 p_y1 p_x2 p_y2"),
            std::string::npos)
      << text;
  EXPECT_TRUE(report.checks[1].unchecked_rows.empty());
  EXPECT_NE(text.find("initial pose: PASS on 4 of 8 features"), std::string::npos) << text;
  EXPECT_NE(text.find("verdict: INCOMPLETE"), std::string::npos) << text;
}

TEST(JacobianCheck, AMeasureThatFailsIsReportedNotJudged) {
  // Calls: 0 s* (set-up), 1 the initial pose, 2 +h v_x, 3 -h v_x: lost.
  const host::JacobianReport report = check(scene_from(wrong_jacobian_yaml("lost_at_call: 3")));
  const std::string text = host::format_jacobian_report(report);
  EXPECT_FALSE(report.failed()) << text;
  EXPECT_FALSE(report.complete()) << text;
  EXPECT_EQ(report.checks[0].outcome, CheckOutcome::NotChecked) << text;
  EXPECT_EQ(report.checks[1].outcome, CheckOutcome::Pass) << text;
  EXPECT_NE(text.find("initial pose: NOT CHECKED"), std::string::npos) << text;
  EXPECT_NE(text.find("cannot measure with the sensor frame moved by -h along v_x"), std::string::npos) << text;
  EXPECT_NE(text.find("feature lost: wrong_jacobian: simulated loss"), std::string::npos) << text;
  EXPECT_NE(text.find("verdict: INCOMPLETE"), std::string::npos) << text;
}

// --- the command ------------------------------------------------------------

using Result = test::CommandResult;
using test::servosim;

fs::path scene_file(const std::string& name, const std::string& yaml) {
  const fs::path dir = fs::path(testing::TempDir()) / "servosim_jacobian_cli";
  fs::create_directories(dir);
  const fs::path file = dir / (name + ".yaml");
  std::ofstream(file) << yaml;
  return file;
}

TEST(JacobianCheckCli, AShippedScenePassesWithExitZero) {
  const Result r = servosim("check --jacobian " + kScenes + "square_ibvs_mean.yaml");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("PASS"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("sensors[0] (p)"), std::string::npos) << r.output;
}

TEST(JacobianCheckCli, AWrongJacobianExitsOneAndNamesIt) {
  const fs::path scene = scene_file("wrong", wrong_jacobian_yaml("wrong_row: 1, wrong_column: 4", kScenes));
  const Result r = servosim("check --jacobian " + scene.string() + " -P " + SERVOSIM_TEST_FIXTURE_DIR);
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("FAIL"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("bad_y / w_y"), std::string::npos) << r.output;
  // The same scene without --jacobian is a valid scene.
  EXPECT_EQ(servosim("check " + scene.string() + " -P " + SERVOSIM_TEST_FIXTURE_DIR).code, 0);
  // A looser tolerance lets it through: the flipped entry is a few percent of its row.
  EXPECT_EQ(servosim("check --jacobian --tolerance 0.5 " + scene.string() + " -P " + SERVOSIM_TEST_FIXTURE_DIR).code,
            0);
}

TEST(JacobianCheckCli, UncheckedRowsExitThree) {
  const fs::path scene = scene_file("half_in_view", "include: " + kScenes + "square_ibvs_current.yaml\n"
                                    "name: half_in_view\n"
                                    "cameras:\n"
                                    "  - name: camera\n"
                                    "    intrinsics: {fx: 800, fy: 800, cx: 320, cy: 240, width: 640, height: 480}\n"
                                    "    relative_to: target\n"
                                    "    initial_cMo: {translation: [0.35, 0, 1.0]}\n"
                                    "    desired_cMo: {translation: [0, 0, 0.75]}\n");
  const Result r = servosim("check --jacobian " + scene.string());
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("INCOMPLETE"), std::string::npos) << r.output;
}

TEST(JacobianCheckCli, HelpGivesTheExitCodesAndBadArgumentsExitTwo) {
  const Result help = servosim("check --help");
  EXPECT_EQ(help.code, 0);
  for (const char* s : {"--jacobian", "--tolerance", "--verbose", "Exit codes", "3 (--jacobian)"})
    EXPECT_NE(help.output.find(s), std::string::npos) << s << "\n" << help.output;
  EXPECT_EQ(servosim("check --jacobian --tolerance -1 " + kScenes + "square_ibvs_mean.yaml").code, 2);
  EXPECT_EQ(servosim("check --jacobian /nonexistent/scene.yaml").code, 2);
  EXPECT_EQ(servosim("check --verbose " + kScenes + "square_ibvs_mean.yaml").code, 2) << "--verbose needs --jacobian";
}

}  // namespace
}  // namespace servosim
