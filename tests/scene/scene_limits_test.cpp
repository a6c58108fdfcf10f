// Values a scene cannot mean (servosim/scene/limits.hpp, docs/scene-format.md
// "Limits"): refused by the loader at their line, so that `servosim check`
// refuses what a run would choke on; values at the bound are accepted.
#include "servosim/scene/scene_loader.hpp"

#include <gtest/gtest.h>

#include <string>

#include "scene_test_util.hpp"
#include "servosim/scene/limits.hpp"

namespace servosim::scene {
namespace {

using testing::load_error;
using testing::position_of;
using testing::TempDir;

const char* const kScene = R"(world:
  bodies:
    - name: target
      pose: {translation: [0, 0, 0], rpy_deg: [0, 0, 0]}
      shape: {type: box, size: [0.3, 0.3, 0.01]}
      motion: {linear: [0, 0, 0], angular: [0, 0, 0]}
targets:
  - name: square
    body: target
    points: [[0, 0, 0]]
cameras:
  - name: camera
    intrinsics: {fx: 800, fy: 800, cx: 320, cy: 240, width: 640, height: 480}
    relative_to: target
    initial_cMo: {translation: [0, 0, 1], theta_u_deg: [0, 0, 0]}
    desired_cMo: {translation: [0, 0, 0.5]}
sensors:
  - name: points
    plugin: camera_points
    camera: camera
controller:
  plugin: regulator
  gain: 0.5
timing: {control_period: 0.04, physics_step: 0.001}
stop: {max_iterations: 3000, max_time: 100}
)";

std::string edited(const std::string& from, const std::string& to) {
  std::string text = kScene;
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' not in the scene";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

struct LimitCase {
  const char* name;
  const char* from;
  const char* to;          // one value beyond its bound
  const char* at_bound;    // the same value at the bound: accepted ("" when none)
  const char* key;
  const char* expect;      // in the detail
  const char* anchor;      // where the mark is, in the edited text
};

const LimitCase kCases[] = {
    // Poses: translations and angles.
    {"Translation", "translation: [0, 0, 1]", "translation: [0, 0, 1000001]", "translation: [0, 0, 1e6]",
     "cameras[0].initial_cMo.translation[2]", "expected a number in [-1e6, 1e6] m, got '1000001'", "1000001"},
    {"AngleDeg", "theta_u_deg: [0, 0, 0]", "theta_u_deg: [0, 0, 10001]", "theta_u_deg: [0, 0, 10000]",
     "cameras[0].initial_cMo.theta_u_deg[2]", "expected a number in [-1e4, 1e4] deg, got '10001'", "10001"},
    {"AngleRad", "rpy_deg: [0, 0, 0]", "rpy_rad: [-175, 0, 0]", "rpy_rad: [-174.5, 0, 0]",
     "world.bodies[0].pose.rpy_rad[0]", "expected a number in [-174.533, 174.533] rad, got '-175'", "-175"},
    {"HugeAngle", "theta_u_deg: [0, 0, 0]", "theta_u_deg: [1e308, 0, 0]", "", "cameras[0].initial_cMo.theta_u_deg[0]",
     "expected a number in [-1e4, 1e4] deg", "1e308"},
    // Geometry.
    {"Point", "points: [[0, 0, 0]]", "points: [[0, -2e6, 0]]", "points: [[0, -1e6, 0]]", "targets[0].points[0][1]",
     "expected a number in [-1e6, 1e6] m", "-2e6"},
    {"BoxSize", "size: [0.3, 0.3, 0.01]", "size: [0.3, 1e7, 0.01]", "size: [0.3, 1e6, 0.01]",
     "world.bodies[0].shape.size[1]", "expected a number in (0, 1e6] m", "1e7"},
    {"Motion", "linear: [0, 0, 0]", "linear: [0, 1001, 0]", "linear: [0, 1000, 0]", "world.bodies[0].motion.linear[1]",
     "expected a number in [-1e3, 1e3] m/s", "1001"},
    {"Spin", "angular: [0, 0, 0]", "angular: [0, 0, -2000]", "angular: [0, 0, -1000]",
     "world.bodies[0].motion.angular[2]", "expected a number in [-1e3, 1e3] rad/s", "-2000"},
    // Intrinsics.
    {"Focal", "fx: 800", "fx: 2e7", "fx: 1e7", "cameras[0].intrinsics.fx", "expected a number in (0, 1e7] px", "2e7"},
    {"Principal", "cy: 240", "cy: -1e8", "cy: -1e7", "cameras[0].intrinsics.cy", "expected a number in [-1e7, 1e7] px",
     "-1e8"},
    // Numbers out of the doubles' normal range: refused, never read as 0 or inf.
    {"Underflow", "cx: 320", "cx: 1e-400", "cx: 2.3e-308", "cameras[0].intrinsics.cx",
     "expected a number, got '1e-400', which is out of range (nonzero, but closer to 0 than 2.2e-308", "1e-400"},
    {"Subnormal", "cx: 320", "cx: -1e-310", "", "cameras[0].intrinsics.cx", "which is out of range", "-1e-310"},
    {"Overflow", "cx: 320", "cx: 1e400", "", "cameras[0].intrinsics.cx",
     "expected a finite number, got '1e400', which is out of range (beyond +-1.8e308)", "1e400"},
    {"LongDigits", "cx: 320", "cx: 0.0000000000000000000000000000000000000000000000000000000000000000000000000000000000000"
                              "000000000000000000000000000000000000000000000000000000000000000000000000000000000000000"
                              "000000000000000000000000000000000000000000000000000000000000000000000000000000000000000"
                              "000000000000000000000000000000000000000000000000000000000000000000000000000000000000001",
     "", "cameras[0].intrinsics.cx", "out of range (nonzero, but closer to 0", "0.000"},
    // Timing and stop.
    {"TinyPhysicsStep", "physics_step: 0.001", "physics_step: 1e-7", "", "timing.physics_step",
     "expected a number in [1e-6, 1e3] s, got '1e-7'", "1e-7"},
    {"TinyControlPeriod", "control_period: 0.04, physics_step: 0.001", "control_period: 5e-7, physics_step: 5e-7",
     "control_period: 1e-6, physics_step: 1e-6", "timing.control_period", "expected a number in [1e-6, 1e3] s",
     "5e-7"},
    {"HugeControlPeriod", "control_period: 0.04, physics_step: 0.001", "control_period: 4000, physics_step: 1",
     "", "timing.control_period", "expected a number in [1e-6, 1e3] s, got '4000'", "4000"},
    {"MaxIterations", "max_iterations: 3000", "max_iterations: 10000001", "max_iterations: 10000000",
     "stop.max_iterations", "expected an integer in [1, 10000000], got '10000001'", "10000001"},
    {"HugeInteger", "max_iterations: 3000", "max_iterations: 99999999999999999999999", "", "stop.max_iterations",
     "expected an integer in [1, 10000000]", "99999999999999999999999"},
    {"NegativeCount", "max_iterations: 3000", "max_iterations: -5", "", "stop.max_iterations",
     "expected an integer in [1, 10000000], got '-5'", "-5"},
    {"MaxTime", "max_time: 100", "max_time: 2e9", "max_time: 1e9", "stop.max_time", "expected a number in (0, 1e9] s",
     "2e9"},
    // The gain against the control period: lambda dt < 2.
    {"GainTimesPeriod", "gain: 0.5", "gain: 50", "gain: 49.99", "controller.gain",
     "expected lambda * control_period < 2 (beyond it the discrete loop e(k+1) = (1 - lambda dt) e(k) cannot "
     "converge, even with C L = I), got lambda = 50 and control_period = 0.04 s (product 2)",
     "50"},
    {"AdaptiveL0TimesPeriod", "gain: 0.5", "gain: {adaptive: {l0: 100, linf: 1, slope0: 30}}",
     "gain: {adaptive: {l0: 49, linf: 1, slope0: 30}}", "controller.gain.adaptive.l0",
     "expected l0 = lambda(0) * control_period < 2", "100"},
    {"PeriodTimesGain", "control_period: 0.04, physics_step: 0.001", "control_period: 5, physics_step: 0.001",
     "control_period: 3.99, physics_step: 0.001", "controller.gain", "got lambda = 0.5 and control_period = 5 s",
     "0.5\ntiming"},
    // Names and text.
    {"ControlCharInValue", "plugin: camera_points", "plugin: \"camera\\tpoints\"", "", "sensors[0].plugin",
     "expected text without control characters or bytes that are not UTF-8, got 'camera\\x09points' (byte 7)",
     "\"camera"},
    {"OnlySecondarySensors", "    camera: camera\n", "    camera: camera\n    role: secondary\n", "", "sensors",
     "expected at least one primary sensor", "- name: points"},
};

class SceneLimitTest : public ::testing::TestWithParam<LimitCase> {};

TEST_P(SceneLimitTest, BeyondIsRefusedAtItsLineAndTheBoundIsAccepted) {
  const LimitCase& c = GetParam();
  const std::string text = edited(c.from, c.to);
  const SceneError e = load_error(text, "scenes/limits.yaml");
  const testing::LineColumn where = position_of(text, c.anchor);
  EXPECT_EQ(e.key(), c.key) << e.what();
  EXPECT_EQ(e.mark().line, where.line) << e.what();
  EXPECT_EQ(e.mark().column, where.column) << e.what();
  EXPECT_NE(e.detail().find(c.expect), std::string::npos) << "lacks '" << c.expect << "': " << e.what();
  if (std::string(c.at_bound).empty()) return;
  EXPECT_NO_THROW(load_scene_from_string(edited(c.from, c.at_bound), "scenes/limits.yaml")) << c.at_bound;
}

INSTANTIATE_TEST_SUITE_P(EachLimit, SceneLimitTest, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<LimitCase>& param_info) { return std::string(param_info.param.name); });

TEST(SceneLimits, TheSceneNameCanNameTheDefaultOutputFolder) {
  for (const char* name : {"..", ".", "a/b", "..\\\\x", "/abs"}) {
    SCOPED_TRACE(name);
    const SceneError e = load_error(std::string("name: \"") + name + "\"\n" + kScene, "scenes/limits.yaml");
    EXPECT_EQ(e.key(), "name");
    EXPECT_EQ(e.mark().line, 1);
    EXPECT_NE(e.detail().find("default output folder out/<name>"), std::string::npos) << e.what();
  }
  const SceneError longer = load_error("name: " + std::string(129, 'n') + "\n" + kScene, "scenes/limits.yaml");
  EXPECT_NE(longer.detail().find("at most 128 characters"), std::string::npos) << longer.what();
  EXPECT_EQ(load_scene_from_string("name: IBVS (mean), 4 points\n" + std::string(kScene), "scenes/limits.yaml").name,
            "IBVS (mean), 4 points");
}

TEST(SceneLimits, ANameLongerThan128CharactersIsRefused) {
  const std::string name = "s" + std::string(128, 'q');
  const std::string text = edited("name: square", "name: " + name);
  const SceneError e = load_error(text, "scenes/limits.yaml");
  EXPECT_EQ(e.key(), "targets[0].name");
  EXPECT_EQ(e.mark().line, position_of(text, name).line);
  EXPECT_NE(e.detail().find("expected a name of at most 128 characters (this one has 129)"), std::string::npos)
      << e.what();
  EXPECT_NO_THROW(load_scene_from_string(edited("name: square", "name: " + name.substr(1)), "scenes/limits.yaml"));
}

TEST(SceneLimits, AKeyOrValueLongerThan4KiBIsRefused) {
  const std::string value(limits::kMaxScalarBytes + 1, 'v');
  const SceneError e = load_error(std::string(kScene) + "output: {log: " + value + "}\n",
                                  "scenes/limits.yaml");
  EXPECT_EQ(e.key(), "output.log");
  EXPECT_NE(e.detail().find("expected a value of at most 4096 bytes, got one of 4097"), std::string::npos)
      << e.what();
  EXPECT_LT(std::string(e.what()).size(), 300u) << "the value is echoed cut";
  // (A plain key is at most 1024 characters for YAML itself: "? " writes a longer one.)
  const SceneError key = load_error(std::string(kScene) + "? " + std::string(5000, 'k') + "\n: 1\n", "scenes/limits.yaml");
  EXPECT_NE(key.detail().find("expected a key of at most 4096 bytes"), std::string::npos) << key.what();
}

TEST(SceneLimits, TheGainBoundHoldsAcrossIncludes) {
  // The gain in one file, the period in another: the mark is the gain's, in
  // its file, with the include that brought it.
  TempDir dir;
  const std::string common = "controller:\n  plugin: regulator\n  gain: 30\n";
  dir.write("common.yaml", common);
  std::string top = edited("controller:\n  plugin: regulator\n  gain: 0.5\n", "include: common.yaml\n");
  top = top.substr(0, top.find("timing:")) + "timing: {control_period: 0.1}\n";
  const SceneError e = load_error(top, (dir.path() / "top.yaml").string());
  EXPECT_EQ(e.mark().file, (dir.path() / "common.yaml").lexically_normal().string());
  EXPECT_EQ(e.mark().line, 3);
  EXPECT_EQ(e.key(), "controller.gain");
  EXPECT_NE(e.detail().find("lambda = 30 and control_period = 0.1 s (product 3)"), std::string::npos) << e.what();
  ASSERT_EQ(e.included_from().size(), 1u);
  EXPECT_EQ(e.included_from()[0].line, position_of(top, "common.yaml").line);
}

}  // namespace
}  // namespace servosim::scene
