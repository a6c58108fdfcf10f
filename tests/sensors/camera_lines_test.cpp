// Tests of the camera_lines sensor plugin (sensors/camera_lines), through its C ABI only.
//
// Target: the 4 edges of a square (z = 0 of the object frame) and one more
// 3-D line out of that plane. On 29 scenes (viewing_scenes: 25 random, 4 at
// or next to the desired pose):
// - s against the line through the two projected end points, computed here
//   (homogeneous cross product of the measured image points, independent of
//   project_line), theta taken within pi of theta* of the desired image:
//   1e-10, also with model intrinsics != truth;
// - L_hat (depth current) against central differences of s under motions of
//   the fake camera, wMc <- wMc exp(+-h xi_k), h = 1e-6: 1e-6 absolute (|s|,
//   |L| are O(1): truncation O(h^2), rounding O(1e-16 / h)); L_true likewise,
//   also with a wrong model (it is the exact derivative of the measured s);
// - with a wrong model, L_hat's lambda_rho, lambda_theta against the true
//   depths of the line's points back-projected from their measured images;
// - s*, L* of measure(desired) against measure(current) with the camera at the
//   desired pose (a learned s*): 1e-12; depth = desired: L* against the
//   differences at the desired pose;
// - depth = constant: exact for lines in a fronto-parallel plane at depth_value.
// The directed orientation: rolling the camera by phi about its optical axis
// gives theta = theta* - phi (within pi of theta*) and rho = rho*, never -rho*,
// even past phi = pi/2. Loss of view per line; refused parameters.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "finite_difference.hpp"
#include "sensor_plugin_harness.hpp"
#include "servosim/math/se3.hpp"
#include "servosim/vs/line_feature.hpp"

namespace servosim {
namespace {

using test::FakeSensorHost;
using test::Measurement;
using test::Params;
using test::SensorInstance;

constexpr double kPi = 3.14159265358979323846;
constexpr double kValueTol = 1e-10;
constexpr double kExactTol = 1e-12;
constexpr double kH = 1e-6;
constexpr double kFdTol = 1e-6;

const servosim_plugin& plugin() { return test::load_sensor_plugin(SERVOSIM_TEST_PLUGIN); }

// Segments of the object frame: a square's edges, then a line out of its plane.
std::vector<Vector3> segments() {
  const Vector3 p0(-0.1, -0.1, 0), p1(0.1, -0.1, 0), p2(0.1, 0.1, 0), p3(-0.1, 0.1, 0);
  return {p0, p1, p1, p2, p2, p3, p3, p0, Vector3(0.05, -0.08, -0.1), Vector3(-0.07, 0.06, 0.08)};
}
constexpr int kLines = 5;

void add_targets(FakeSensorHost& host) {
  host.set_target("edges", SERVOSIM_GEOMETRY_SEGMENTS, segments());
  host.set_target("corners", SERVOSIM_GEOMETRY_POINTS, {Vector3(0, 0, 0), Vector3(0.1, 0, 0)});
  host.set_target("ball", SERVOSIM_GEOMETRY_SPHERE, {Vector3(0, 0, 0)}, 0.1);
  host.set_target("dot", SERVOSIM_GEOMETRY_SEGMENTS, {Vector3(0.1, 0, 0), Vector3(0.1, 0, 0)});
}

Params params(const std::string& depth = "current", const std::string& depth_value = "1.0") {
  return {{"target", "edges"}, {"depth", depth}, {"depth_value", depth_value}};
}

// The measured normalized image of the object point oP: the true camera's
// pixel read back through the model intrinsics.
Eigen::Vector2d measured_point(const FakeSensorHost& host, const Pose& cMo, const Vector3& oP) {
  const Vector3 X = cMo * oP;
  const double u = host.truth.cx + host.truth.fx * X.x() / X.z();
  const double v = host.truth.cy + host.truth.fy * X.y() / X.z();
  return {(u - host.model.cx) / host.model.fx, (v - host.model.cy) / host.model.fy};
}

// (rho, theta) of the directed image line through the images of P1 then P2:
// x cos(theta) + y sin(theta) = rho with (cos, sin) along p1 x p2 (homogeneous).
Eigen::Vector2d image_line(const FakeSensorHost& host, const Pose& cMo, const Vector3& P1, const Vector3& P2) {
  const Eigen::Vector2d a = measured_point(host, cMo, P1), b = measured_point(host, cMo, P2);
  const Vector3 n = Vector3(a.x(), a.y(), 1.0).cross(Vector3(b.x(), b.y(), 1.0));
  return {-n.z() / std::hypot(n.x(), n.y()), std::atan2(n.y(), n.x())};
}

// s at the camera wMc, from exact geometry: theta within pi of theta* (desired camera wMcd).
VectorX expected_s(const FakeSensorHost& host, const Pose& wMo, const Pose& wMc, const Pose& wMcd) {
  const std::vector<Vector3> seg = segments();
  VectorX s(2 * kLines);
  for (int i = 0; i < kLines; ++i) {
    const Eigen::Vector2d l = image_line(host, inverse(wMc) * wMo, seg[2 * i], seg[2 * i + 1]);
    const Eigen::Vector2d ld = image_line(host, inverse(wMcd) * wMo, seg[2 * i], seg[2 * i + 1]);
    s(2 * i) = l(0);
    s(2 * i + 1) = ld(1) + std::remainder(l(1) - ld(1), 2.0 * kPi);
  }
  return s;
}

TEST(CameraLinesPlugin, DescriptorDeclaresItsParameters) {
  const servosim_plugin& p = plugin();
  EXPECT_STREQ(p.name, "camera_lines");
  EXPECT_EQ(p.kind, SERVOSIM_KIND_SENSOR);
  ASSERT_EQ(p.param_count, 3);
  EXPECT_STREQ(p.params[0].name, "target");
  EXPECT_EQ(p.params[0].default_value, nullptr);  // required
  EXPECT_STREQ(p.params[1].name, "depth");
  EXPECT_STREQ(p.params[1].default_value, "current");
  EXPECT_STREQ(p.params[2].name, "depth_value");
}

TEST(CameraLinesPlugin, DimensionNamesAndPeriods) {
  FakeSensorHost host;
  add_targets(host);
  host.set_scene(Pose::Identity(), Pose::Identity(), Pose::Identity());
  const SensorInstance sensor(plugin(), host, params());
  ASSERT_EQ(sensor.dimension(), 2 * kLines);
  const std::vector<std::string> names = sensor.names();
  const std::vector<double> periods = sensor.periods();
  for (int i = 0; i < kLines; ++i) {
    EXPECT_EQ(names[2 * i], "rho" + std::to_string(i));
    EXPECT_EQ(names[2 * i + 1], "theta" + std::to_string(i));
    EXPECT_EQ(periods[2 * i], 0.0);
    EXPECT_DOUBLE_EQ(periods[2 * i + 1], 2.0 * kPi);
  }
}

TEST(CameraLinesPlugin, ValuesMatchTheLineThroughTheProjectedEndPoints) {
  const auto scenes = test::viewing_scenes(501);
  for (bool wrong_model : {false, true}) {
    FakeSensorHost host;
    add_targets(host);
    if (wrong_model) host.model = {550.0, 470.0, 600.0, 500.0, 1280, 960};
    host.set_scene(scenes[0].wMo, scenes[0].wMc, scenes[0].wMcd);
    const SensorInstance sensor(plugin(), host, params());
    for (std::size_t i = 0; i < scenes.size(); ++i) {
      SCOPED_TRACE("scene " + std::to_string(i) + (wrong_model ? ", wrong model" : ""));
      const test::ViewingScene& sc = scenes[i];
      host.set_scene(sc.wMo, sc.wMc, sc.wMcd);
      const Measurement now = sensor.measure(SERVOSIM_AT_CURRENT);
      ASSERT_EQ(now.status, SERVOSIM_OK) << now.error;
      EXPECT_TRUE(now.all_valid());
      EXPECT_TRUE(test::matrices_near(now.s, expected_s(host, sc.wMo, sc.wMc, sc.wMcd), kValueTol));
      const Measurement star = sensor.measure(SERVOSIM_AT_DESIRED);
      ASSERT_EQ(star.status, SERVOSIM_OK) << star.error;
      EXPECT_TRUE(test::matrices_near(star.s, expected_s(host, sc.wMo, sc.wMcd, sc.wMcd), kValueTol));
      if (!wrong_model) {
        EXPECT_TRUE(test::matrices_near(now.L_true, now.L_hat, kExactTol));
      }
    }
  }
}

TEST(CameraLinesPlugin, InteractionMatrixMatchesFiniteDifferencesOfCameraMotion) {
  const auto scenes = test::viewing_scenes(502);
  FakeSensorHost host;
  add_targets(host);
  host.set_scene(scenes[0].wMo, scenes[0].wMc, scenes[0].wMcd);
  const SensorInstance sensor(plugin(), host, params());
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    SCOPED_TRACE("scene " + std::to_string(i));
    host.set_scene(scenes[i].wMo, scenes[i].wMc, scenes[i].wMcd);
    const Measurement now = sensor.measure(SERVOSIM_AT_CURRENT);
    ASSERT_EQ(now.status, SERVOSIM_OK) << now.error;
    const MatrixX L_fd = test::camera_motion_interaction(sensor, host, kH);
    EXPECT_TRUE(test::matrices_near(now.L_hat, L_fd, kFdTol));
    EXPECT_TRUE(test::matrices_near(now.L_true, L_fd, kFdTol));
  }
}

// With model intrinsics != truth, L_true is still the exact derivative of the measured s.
TEST(CameraLinesPlugin, TrueMatrixIsTheDerivativeOfTheMeasuredLinesUnderAWrongModel) {
  const auto scenes = test::viewing_scenes(503, 12);
  FakeSensorHost host;
  add_targets(host);
  host.model = {550.0, 470.0, 600.0, 500.0, 1280, 960};
  host.set_scene(scenes[0].wMo, scenes[0].wMc, scenes[0].wMcd);
  const SensorInstance sensor(plugin(), host, params());
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    SCOPED_TRACE("scene " + std::to_string(i));
    host.set_scene(scenes[i].wMo, scenes[i].wMc, scenes[i].wMcd);
    const Measurement now = sensor.measure(SERVOSIM_AT_CURRENT);
    ASSERT_EQ(now.status, SERVOSIM_OK) << now.error;
    const MatrixX L_fd = test::camera_motion_interaction(sensor, host, kH);
    EXPECT_TRUE(test::matrices_near(now.L_true, L_fd, kFdTol));
    EXPECT_FALSE(test::matrices_near(now.L_hat, L_fd, 1e-3));  // L_hat is the model's estimate
  }
}

// Under a wrong model L_hat keeps the true depth of the line's points at their
// measured image positions: in [6.31], lambda_rho = -1/Z at the image point
// (rho cos t, rho sin t) and lambda_theta = d(1/Z)/dt along (-sin t, cos t),
// here from back-projecting measured image points onto the 3-D line.
TEST(CameraLinesPlugin, EstimatedMatrixUsesTheTrueDepthOfTheLinesPoints) {
  const auto scenes = test::viewing_scenes(507, 12);
  FakeSensorHost host;
  add_targets(host);
  host.model = {550.0, 470.0, 600.0, 500.0, 1280, 960};
  host.set_scene(scenes[0].wMo, scenes[0].wMc, scenes[0].wMcd);
  const SensorInstance sensor(plugin(), host, params());
  const std::vector<Vector3> seg = segments();
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    SCOPED_TRACE("scene " + std::to_string(i));
    host.set_scene(scenes[i].wMo, scenes[i].wMc, scenes[i].wMcd);
    const Pose cMo = inverse(scenes[i].wMc) * scenes[i].wMo;
    const Measurement now = sensor.measure(SERVOSIM_AT_CURRENT);
    ASSERT_EQ(now.status, SERVOSIM_OK) << now.error;
    for (int l = 0; l < kLines; ++l) {
      const double rho = now.s(2 * l), c = std::cos(now.s(2 * l + 1)), s = std::sin(now.s(2 * l + 1));
      const Vector3 P1 = cMo * seg[2 * l], U = cMo * seg[2 * l + 1] - P1;
      // 1/Z of the 3-D line's point seen at the measured image point foot + t (-s, c).
      const auto inverse_depth = [&](double t) {
        const double xm = rho * c - t * s, ym = rho * s + t * c;
        const Vector3 ray((host.model.cx + host.model.fx * xm - host.truth.cx) / host.truth.fx,
                          (host.model.cy + host.model.fy * ym - host.truth.cy) / host.truth.fy, 1.0);
        Eigen::Matrix<double, 3, 2> M;  // P1 + lambda U = mu ray
        M << U, -ray;
        const Eigen::Vector2d lm = M.colPivHouseholderQr().solve(-P1);
        return 1.0 / lm(1);
      };
      const double l_rho = -inverse_depth(0.0), l_theta = (inverse_depth(0.05) - inverse_depth(-0.05)) / 0.1;
      EXPECT_NEAR(now.L_hat(2 * l, 0), l_rho * c, 1e-9);
      EXPECT_NEAR(now.L_hat(2 * l, 1), l_rho * s, 1e-9);
      EXPECT_NEAR(now.L_hat(2 * l + 1, 0), l_theta * c, 1e-9);
      EXPECT_NEAR(now.L_hat(2 * l + 1, 1), l_theta * s, 1e-9);
    }
  }
}

TEST(CameraLinesPlugin, DesiredFeaturesEqualThoseMeasuredAtTheDesiredPose) {
  const auto scenes = test::viewing_scenes(504);
  for (const char* depth : {"current", "desired"}) {
    FakeSensorHost host;
    add_targets(host);
    host.model = {520.0, 490.0, 630.0, 470.0, 1280, 960};
    host.set_scene(scenes[0].wMo, scenes[0].wMc, scenes[0].wMcd);
    const SensorInstance sensor(plugin(), host, params(depth));
    for (std::size_t i = 0; i < scenes.size(); ++i) {
      SCOPED_TRACE(std::string("depth ") + depth + ", scene " + std::to_string(i));
      host.set_scene(scenes[i].wMo, scenes[i].wMc, scenes[i].wMcd);
      const Measurement computed = sensor.measure(SERVOSIM_AT_DESIRED);
      host.current[host.own_frame] = scenes[i].wMcd;  // the host "learning" s*
      const Measurement learned = sensor.measure(SERVOSIM_AT_CURRENT);
      ASSERT_EQ(computed.status, SERVOSIM_OK) << computed.error;
      ASSERT_EQ(learned.status, SERVOSIM_OK) << learned.error;
      EXPECT_TRUE(test::matrices_near(learned.s, computed.s, kExactTol));
      EXPECT_TRUE(test::matrices_near(learned.L_hat, computed.L_hat, kExactTol));
    }
  }
}

// depth = desired: L* = L at s*, the derivative of s at the desired pose; away
// from it, the current (rho, theta) with the desired line's plane.
TEST(CameraLinesPlugin, DesiredDepthMatrixIsTheDerivativeAtTheDesiredPose) {
  const auto scenes = test::viewing_scenes(505);
  FakeSensorHost host;
  add_targets(host);
  host.set_scene(scenes[0].wMo, scenes[0].wMc, scenes[0].wMcd);
  const SensorInstance sensor(plugin(), host, params("desired"));
  const std::vector<Vector3> seg = segments();
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    SCOPED_TRACE("scene " + std::to_string(i));
    const test::ViewingScene& sc = scenes[i];
    host.set_scene(sc.wMo, sc.wMc, sc.wMcd);
    const Measurement now = sensor.measure(SERVOSIM_AT_CURRENT);
    const Measurement star = sensor.measure(SERVOSIM_AT_DESIRED);
    ASSERT_EQ(now.status, SERVOSIM_OK) << now.error;
    ASSERT_EQ(star.status, SERVOSIM_OK) << star.error;
    const Pose cdMo = inverse(sc.wMcd) * sc.wMo;
    for (int l = 0; l < kLines; ++l) {
      const Vector3 P1 = cdMo * seg[2 * l], P2 = cdMo * seg[2 * l + 1];
      const ProjectedLine desired = project_line(P1, P2 - P1);
      const Feature<2> f = line_feature(now.s(2 * l), now.s(2 * l + 1), desired.plane);
      EXPECT_TRUE(test::matrices_near(now.L_hat.middleRows<2>(2 * l), f.L, kExactTol));
    }
    host.current[host.own_frame] = sc.wMcd;
    EXPECT_TRUE(test::matrices_near(star.L_hat, test::camera_motion_interaction(sensor, host, kH), kFdTol));
  }
}

// depth = constant is exact when the lines lie in a fronto-parallel plane at depth_value.
TEST(CameraLinesPlugin, ConstantDepthIsExactForFrontoParallelLinesAtThatDepth) {
  auto rng = test::seeded_rng(506);
  std::uniform_real_distribution<double> u(-0.2, 0.2), roll(-3.0, 3.0), depth(0.5, 1.5);
  for (int i = 0; i < 10; ++i) {
    FakeSensorHost host;
    const std::vector<Vector3> seg = segments();  // the square's edges, all in z = 0
    host.set_target("edges", SERVOSIM_GEOMETRY_SEGMENTS, std::vector<Vector3>(seg.begin(), seg.begin() + 8));
    const double Z = depth(rng);
    Pose cMo = Pose::Identity();
    cMo.linear() = Eigen::AngleAxisd(roll(rng), Vector3::UnitZ()).toRotationMatrix();
    cMo.translation() = Vector3(u(rng), u(rng), Z);
    host.set_scene(Pose::Identity(), inverse(cMo), Pose::Identity());
    const SensorInstance sensor(plugin(), host, params("constant", std::to_string(Z)));
    const Measurement now = sensor.measure(SERVOSIM_AT_CURRENT);
    ASSERT_EQ(now.status, SERVOSIM_OK) << now.error;
    EXPECT_TRUE(test::matrices_near(now.L_hat, test::camera_motion_interaction(sensor, host, kH), kFdTol));
    const SensorInstance wrong(plugin(), host, params("constant", std::to_string(1.3 * Z)));
    EXPECT_FALSE(test::matrices_near(wrong.measure(SERVOSIM_AT_CURRENT).L_hat, now.L_hat, 1e-3));
  }
}

// The image of a roll phi of the camera about its optical axis is rotated by
// -phi: theta = theta* - phi, rho = rho*, for every phi (a directed line keeps
// its rho; s stays within pi of s*).
TEST(CameraLinesPlugin, OrientationStaysDirectedUnderARollOfTheCamera) {
  FakeSensorHost host;
  add_targets(host);
  Pose wMcd = Pose::Identity();
  wMcd.translation() = Vector3(0.02, -0.03, -0.9);
  host.set_scene(Pose::Identity(), wMcd, wMcd);
  const SensorInstance sensor(plugin(), host, params());
  const Measurement star = sensor.measure(SERVOSIM_AT_DESIRED);
  ASSERT_EQ(star.status, SERVOSIM_OK) << star.error;
  for (double phi = -3.1; phi <= 3.1; phi += 0.1) {
    SCOPED_TRACE("roll " + std::to_string(phi));
    Pose roll = Pose::Identity();
    roll.linear() = Eigen::AngleAxisd(phi, Vector3::UnitZ()).toRotationMatrix();
    host.current[host.own_frame] = wMcd * roll;
    const Measurement now = sensor.measure(SERVOSIM_AT_CURRENT);
    ASSERT_EQ(now.status, SERVOSIM_OK) << now.error;
    ASSERT_TRUE(now.all_valid());
    for (int l = 0; l < kLines; ++l) {
      EXPECT_NEAR(now.s(2 * l), star.s(2 * l), kValueTol);
      EXPECT_NEAR(now.s(2 * l + 1), star.s(2 * l + 1) - phi, kValueTol);
    }
  }
}

TEST(CameraLinesPlugin, LinesOutOfViewAreInvalid) {
  FakeSensorHost host;
  add_targets(host);
  host.set_target("through_centre", SERVOSIM_GEOMETRY_SEGMENTS,
                  {Vector3(-0.1, -0.1, 0), Vector3(-0.1, 0.1, 0), Vector3(0, 0, 0.5), Vector3(0, 0, 0.2)});
  const auto at = [](const Vector3& t) {
    Pose cMo = Pose::Identity();
    cMo.translation() = t;
    return inverse(cMo);  // wMc with wMo = I
  };
  {  // x = +0.1 projects at (1.2 + 0.1) / 1 = 1.3 > 640 / 500 = 1.28: of the square only the edge x = -0.1
     // (line 3) is seen; line 4's end point (0.05, -0.08, -0.1) projects at 1.25 / 0.9 > 1.28.
    host.set_scene(Pose::Identity(), at(Vector3(1.2, 0, 1)), at(Vector3(0, 0, 1)));
    const SensorInstance sensor(plugin(), host, params());
    const Measurement m = sensor.measure(SERVOSIM_AT_CURRENT);
    ASSERT_EQ(m.status, SERVOSIM_OK) << m.error;
    const std::vector<uint8_t> expected = {0, 0, 0, 0, 0, 0, 1, 1, 0, 0};
    EXPECT_EQ(m.valid, expected);
    EXPECT_EQ(sensor.measure(SERVOSIM_AT_DESIRED).valid, std::vector<uint8_t>(10, 1));
  }
  {  // behind the camera
    host.set_scene(Pose::Identity(), at(Vector3(0, 0, -1)), at(Vector3(0, 0, 1)));
    const SensorInstance sensor(plugin(), host, params());
    const Measurement m = sensor.measure(SERVOSIM_AT_CURRENT);
    ASSERT_EQ(m.status, SERVOSIM_OK) << m.error;
    EXPECT_EQ(m.valid, std::vector<uint8_t>(10, 0));
  }
  {  // a line through the optical centre has no image line (both end points on the principal point)
    host.set_scene(Pose::Identity(), at(Vector3(0, 0, 1)), at(Vector3(0, 0, 1)));
    const SensorInstance sensor(plugin(), host, {{"target", "through_centre"}});
    const Measurement m = sensor.measure(SERVOSIM_AT_CURRENT);
    ASSERT_EQ(m.status, SERVOSIM_OK) << m.error;
    EXPECT_EQ(m.valid, (std::vector<uint8_t>{1, 1, 0, 0}));
  }
}

struct BadCase {
  Params params;
  std::string message;  // a substring of the error
};

TEST(CameraLinesPlugin, BadParametersAreRefusedWithAMessage) {
  FakeSensorHost host;
  add_targets(host);
  host.set_scene(Pose::Identity(), Pose::Identity(), Pose::Identity());
  const std::vector<BadCase> cases = {
      {{{"target", "corners"}}, "camera_lines: target 'corners' is a points target; expected segments"},
      {{{"target", "ball"}}, "camera_lines: target 'ball' is a sphere target; expected segments"},
      {{{"target", "nowhere"}}, "camera_lines: parameter 'target': no target 'nowhere'"},
      {{{"target", "dot"}}, "camera_lines: target 'dot': segment 0 has two equal end points"},
      {{{"depth", "current"}}, "missing required parameter 'target'"},
      {{{"target", "edges"}, {"depth", "far"}}, "parameter 'depth': expected current, desired or constant, got 'far'"},
      {{{"target", "edges"}, {"depth", "constant"}, {"depth_value", "0"}}, "camera_lines: depth_value must be > 0"},
      {{{"target", "edges"}, {"depth_value", "x"}}, "parameter 'depth_value' of plugin 'camera_lines': expected"},
      {{{"target", "edges"}, {"units", "pixels"}}, "unknown parameter 'units'"},
  };
  for (const BadCase& bad : cases) {
    const test::CreateResult r = SensorInstance::try_create(plugin(), host, bad.params);
    EXPECT_EQ(r.status, SERVOSIM_BAD_PARAMETER) << r.error;
    EXPECT_NE(r.error.find(bad.message), std::string::npos) << "error: '" << r.error << "'\nwanted: '" << bad.message
                                                            << "'";
  }
}

}  // namespace
}  // namespace servosim
