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

namespace servosim::test {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kValueTol = 1e-10;
constexpr double kExactTol = 1e-12;
constexpr double kFdTol = 1e-6;
const Near kExact{matrices_near, kExactTol};
const Near kFd{matrices_near, kFdTol};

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

// (rho, theta) of the directed image line through the images of P1 then P2:
// x cos(theta) + y sin(theta) = rho with (cos, sin) along p1 x p2 (homogeneous).
Eigen::Vector2d image_line(const FakeSensorHost& host, const Pose& cMo, const Vector3& P1, const Vector3& P2) {
  const Eigen::Vector2d a = measured_image(host, cMo * P1), b = measured_image(host, cMo * P2);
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
  expect_descriptor(plugin(), "camera_lines",
                    {{"target", kRequired}, {"depth", "current"}, {"depth_value"},
                     {"mode", "ideal", SERVOSIM_PARAM_CHOICE}, {"threshold", "-1"}, {"gate", "15"}, {"min_dot_area", "4"},
                     {"pixel_noise", "0"}, {"blur", "0"}, {"centroid_noise", "0"}});
}

TEST(CameraLinesPlugin, DimensionNamesPeriodsAndLines) {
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
  // Each (rho, theta) pair is declared as one image line (ABI 2.4), in normalized units.
  const auto rows = sensor.rows();
  for (int r = 0; r < 2 * kLines; ++r) {
    EXPECT_EQ(rows[r].kind, r % 2 ? SERVOSIM_FEATURE_LINE_THETA : SERVOSIM_FEATURE_LINE_RHO) << r;
    EXPECT_EQ(rows[r].line, r / 2) << r;
    EXPECT_EQ(rows[r].units, SERVOSIM_IMAGE_NORMALIZED) << r;
  }
}

TEST(CameraLinesPlugin, ValuesMatchTheLineThroughTheProjectedEndPoints) {
  const auto value_near = [](const FakeSensorHost& host, const ViewingScene& sc, const VectorX& s, const Pose& wMc) {
    return matrices_near(s, expected_s(host, sc.wMo, wMc, sc.wMcd), kValueTol);
  };
  expect_values_match(plugin(), params(), add_targets, viewing_scenes(501), "", value_near, kExact);
}

TEST(CameraLinesPlugin, InteractionMatrixMatchesFiniteDifferencesOfCameraMotion) {
  const auto scenes = viewing_scenes(502);
  HostedSensor hs(plugin(), params(), add_targets, scenes[0]);
  expect_matches_camera_motion(hs, scenes, "", kFd, kH);
}

// With model intrinsics != truth, L_true is still the exact derivative of the measured s.
TEST(CameraLinesPlugin, TrueMatrixIsTheDerivativeOfTheMeasuredLinesUnderAWrongModel) {
  const auto scenes = viewing_scenes(503, 12);
  HostedSensor hs(plugin(), params(), add_targets, scenes[0], &kWrongModel);
  expect_only_true_matrix_is_the_derivative(hs, scenes, "", kFd, kH);
}

// Under a wrong model L_hat keeps the true depth of the line's points at their
// measured image positions: in [6.31], lambda_rho = -1/Z at the image point
// (rho cos t, rho sin t) and lambda_theta = d(1/Z)/dt along (-sin t, cos t),
// here from back-projecting measured image points onto the 3-D line.
TEST(CameraLinesPlugin, EstimatedMatrixUsesTheTrueDepthOfTheLinesPoints) {
  const auto scenes = viewing_scenes(507, 12);
  HostedSensor hs(plugin(), params(), add_targets, scenes[0], &kWrongModel);
  const FakeSensorHost& host = hs.host;
  const std::vector<Vector3> seg = segments();
  for_each_scene(hs.host, scenes, "", [&](std::size_t, const ViewingScene& sc) {
    const Pose cMo = inverse(sc.wMc) * sc.wMo;
    const Measurement now = hs.sensor.measure(SERVOSIM_AT_CURRENT);
    ASSERT_EQ(now.status, SERVOSIM_OK) << now.error;
    for (int l = 0; l < kLines; ++l) {
      const double rho = now.s(2 * l), c = std::cos(now.s(2 * l + 1)), s = std::sin(now.s(2 * l + 1));
      const Vector3 P1 = cMo * seg[2 * l], U = cMo * seg[2 * l + 1] - P1;
      // 1/Z of the 3-D line's point seen at the measured image point foot + t (-s, c).
      const auto inverse_depth = [&](double t) {
        const Vector3 ray = true_ray(host, {rho * c - t * s, rho * s + t * c});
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
  });
}

TEST(CameraLinesPlugin, DesiredFeaturesEqualThoseMeasuredAtTheDesiredPose) {
  const auto scenes = viewing_scenes(504);
  for (const char* depth : {"current", "desired"}) {
    HostedSensor hs(plugin(), params(depth), add_targets, scenes[0], &kOtherModel);
    expect_desired_equals_learned(hs, scenes, std::string("depth ") + depth + ", ", kExact, kExact);
  }
}

// depth = desired: L* = L at s*, the derivative of s at the desired pose; away
// from it, the current (rho, theta) with the desired line's plane.
TEST(CameraLinesPlugin, DesiredDepthMatrixIsTheDerivativeAtTheDesiredPose) {
  const auto scenes = viewing_scenes(505);
  HostedSensor hs(plugin(), params("desired"), add_targets, scenes[0]);
  const std::vector<Vector3> seg = segments();
  for_each_scene(hs.host, scenes, "", [&](std::size_t, const ViewingScene& sc) {
    const Measurement now = hs.sensor.measure(SERVOSIM_AT_CURRENT);
    ASSERT_EQ(now.status, SERVOSIM_OK) << now.error;
    const Pose cdMo = inverse(sc.wMcd) * sc.wMo;
    for (int l = 0; l < kLines; ++l) {
      const Vector3 P1 = cdMo * seg[2 * l], P2 = cdMo * seg[2 * l + 1];
      const ProjectedLine desired = project_line(P1, P2 - P1);
      const Feature<2> f = line_feature(now.s(2 * l), now.s(2 * l + 1), desired.plane);
      EXPECT_TRUE(matrices_near(now.L_hat.middleRows<2>(2 * l), f.L, kExactTol));
    }
    expect_desired_matrix_is_the_derivative_there(hs.sensor, hs.host, sc.wMcd, kFd, kH);
  });
}

// depth = constant is exact when the lines lie in a fronto-parallel plane at depth_value.
TEST(CameraLinesPlugin, ConstantDepthIsExactForFrontoParallelLinesAtThatDepth) {
  auto rng = seeded_rng(506);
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
    expect_constant_depth_is_exact(plugin(), host, params("constant", std::to_string(Z)),
                                   params("constant", std::to_string(1.3 * Z)), kFd, kH);
  }
}

// The image of a roll phi of the camera about its optical axis is rotated by
// -phi: theta = theta* - phi, rho = rho*, for every phi (a directed line keeps
// its rho; s stays within pi of s*).
TEST(CameraLinesPlugin, OrientationStaysDirectedUnderARollOfTheCamera) {
  const Pose wMcd = pose_at(Vector3(0.02, -0.03, -0.9));
  HostedSensor hs(plugin(), params(), add_targets, {Pose::Identity(), wMcd, wMcd});
  const Measurement star = hs.sensor.measure(SERVOSIM_AT_DESIRED);
  ASSERT_EQ(star.status, SERVOSIM_OK) << star.error;
  for_each_roll(hs.sensor, hs.host, wMcd, "", [&](double phi, const Measurement& now) {
    ASSERT_TRUE(now.all_valid());
    for (int l = 0; l < kLines; ++l) {
      EXPECT_NEAR(now.s(2 * l), star.s(2 * l), kValueTol);
      EXPECT_NEAR(now.s(2 * l + 1), star.s(2 * l + 1) - phi, kValueTol);
    }
  });
}

TEST(CameraLinesPlugin, LinesOutOfViewAreInvalid) {
  FakeSensorHost host;
  add_targets(host);
  host.set_target("through_centre", SERVOSIM_GEOMETRY_SEGMENTS,
                  {Vector3(-0.1, -0.1, 0), Vector3(-0.1, 0.1, 0), Vector3(0, 0, 0.5), Vector3(0, 0, 0.2)});
  const auto at = [](const Vector3& t) { return inverse(pose_at(t)); };  // wMc with wMo = I, cMo = (I, t)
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

TEST(CameraLinesPlugin, BadParametersAreRefusedWithAMessage) {
  FakeSensorHost host;
  add_targets(host);
  host.set_scene(Pose::Identity(), Pose::Identity(), Pose::Identity());
  expect_refused(plugin(), host, {
      {{{"target", "corners"}}, "camera_lines: target 'corners' is a points target; expected segments"},
      {{{"target", "ball"}}, "camera_lines: target 'ball' is a sphere target; expected segments"},
      {{{"target", "nowhere"}}, "camera_lines: parameter 'target': no target 'nowhere'"},
      {{{"target", "dot"}}, "camera_lines: target 'dot': segment 0 has two equal end points"},
      {{{"depth", "current"}}, "missing required parameter 'target'"},
      {{{"target", "edges"}, {"depth", "far"}}, "expected one of: current, desired, constant, got 'far'"},
      {{{"target", "edges"}, {"depth", "constant"}, {"depth_value", "0"}}, "parameter 'depth_value' of plugin 'camera_lines': expected a number > 0, got '0'"},
      {{{"target", "edges"}, {"depth_value", "x"}}, "parameter 'depth_value' of plugin 'camera_lines': expected"},
      {{{"target", "edges"}, {"units", "pixels"}}, "unknown parameter 'units'"},
  });
}

}  // namespace
}  // namespace servosim::test
