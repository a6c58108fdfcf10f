// Tests of the camera_sphere sensor plugin (sensors/camera_sphere), through its C ABI only.
//
// Target: a sphere of radius 0.08 m centred off the object origin. On 29
// scenes (viewing_scenes: 25 random, 4 at or next to the desired pose):
// - s = (a, xg, yg) against the area and centroid of the polygon of 16384
//   projected points of the limb (the contact circle of the tangent cone,
//   computed here from the sphere, independently of sphere_feature): the
//   inscribed polygon misses O(1/N^2) = O(1e-8) of the area, so 1e-7
//   relative on a, 1e-8 on xg, yg; also with a wrong model;
// - L_hat (depth current) against central differences of s under motions of
//   the fake camera, wMc <- wMc exp(+-h xi_k), h = 1e-6: each row within 1e-6
//   of its own largest entry; L_true likewise, also with a wrong model;
// - with a wrong model, L_hat's plane is the limb plane at the measured image
//   points (their true depths, from back-projection here);
// - the rotations about the sphere's centre are in the kernel of L_hat [6.89];
// - s*, L* against measure(current) at the desired pose: 1e-12 relative;
//   depth = desired: L* against the differences there; depth = constant:
//   exact for a sphere on the optical axis with depth_value = (Z0^2 - R^2)/Z0
//   (the limb plane's depth, [6.88]).
// Loss of view and refused parameters, with their messages.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "finite_difference.hpp"
#include "sensor_plugin_harness.hpp"
#include "servosim/math/se3.hpp"

namespace servosim {
namespace {

using test::FakeSensorHost;
using test::Measurement;
using test::Params;
using test::SensorInstance;

constexpr double kPi = 3.14159265358979323846;
constexpr double kExactRel = 1e-12;
constexpr double kH = 1e-6;
constexpr double kFdRel = 1e-6;
constexpr double kRadius = 0.08;

const servosim_plugin& plugin() { return test::load_sensor_plugin(SERVOSIM_TEST_PLUGIN); }

const Vector3 kCentre(0.03, -0.02, 0.05);  // object frame

void add_targets(FakeSensorHost& host) {
  host.set_target("ball", SERVOSIM_GEOMETRY_SPHERE, {kCentre}, kRadius);
  host.set_target("unit", SERVOSIM_GEOMETRY_SPHERE, {Vector3::Zero()}, 0.1);
  host.set_target("flat", SERVOSIM_GEOMETRY_SPHERE, {Vector3::Zero()}, 0.0);
  host.set_target("dots", SERVOSIM_GEOMETRY_POINTS, {Vector3::Zero()});
  host.set_target("edges", SERVOSIM_GEOMETRY_SEGMENTS, {Vector3(0, 0, 0), Vector3(0.1, 0, 0)});
  host.set_target("tri", SERVOSIM_GEOMETRY_POLYGON, {Vector3(0, 0, 0), Vector3(0.1, 0, 0), Vector3(0, 0.1, 0)});
}

Params params(const std::string& depth = "current", const std::string& depth_value = "1.0") {
  return {{"target", "ball"}, {"depth", depth}, {"depth_value", depth_value}};
}

Eigen::Vector2d measured(const FakeSensorHost& host, const Vector3& X) {
  const double u = host.truth.cx + host.truth.fx * X.x() / X.z();
  const double v = host.truth.cy + host.truth.fy * X.y() / X.z();
  return {(u - host.model.cx) / host.model.fx, (v - host.model.cy) / host.model.fy};
}

// The true camera's ray (z = 1) through the measured image point x.
Vector3 ray_of(const FakeSensorHost& host, const Eigen::Vector2d& x) {
  return {(host.model.cx + host.model.fx * x.x() - host.truth.cx) / host.truth.fx,
          (host.model.cy + host.model.fy * x.y() - host.truth.cy) / host.truth.fy, 1.0};
}

// (a, xg, yg) of the polygon of N projected limb points of the sphere (cX0, R).
Eigen::Vector3d limb_polygon_moments(const FakeSensorHost& host, const Vector3& X0, double R, int N = 16384) {
  const double d2 = X0.squaredNorm(), K = d2 - R * R;
  const Vector3 centre = X0 * (K / d2);
  const double r = R * std::sqrt(K / d2);
  const Vector3 e1 = X0.unitOrthogonal(), e2 = X0.normalized().cross(e1);
  std::vector<Eigen::Vector2d> p;
  for (int k = 0; k < N; ++k) {
    const double t = 2.0 * kPi * k / N;
    p.push_back(measured(host, centre + r * (std::cos(t) * e1 + std::sin(t) * e2)));
  }
  double a = 0.0, cx = 0.0, cy = 0.0;  // shoelace
  for (int k = 0; k < N; ++k) {
    const Eigen::Vector2d &u = p[k], &w = p[(k + 1) % N];
    const double cross = u.x() * w.y() - w.x() * u.y();
    a += 0.5 * cross;
    cx += (u.x() + w.x()) * cross / 6.0;
    cy += (u.y() + w.y()) * cross / 6.0;
  }
  return {std::abs(a), cx / a, cy / a};
}

::testing::AssertionResult image_near(const VectorX& s, const Eigen::Vector3d& want) {
  const double ea = std::abs(s(0) - want(0)) / want(0), ex = std::abs(s(1) - want(1)), ey = std::abs(s(2) - want(2));
  if (ea <= 1e-7 && ex <= 1e-8 && ey <= 1e-8) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "s = " << s.transpose() << ", limb polygon " << want.transpose()
                                       << ": relative error on a " << ea << ", on xg " << ex << ", on yg " << ey;
}

TEST(CameraSpherePlugin, DescriptorDeclaresItsParameters) {
  const servosim_plugin& p = plugin();
  EXPECT_STREQ(p.name, "camera_sphere");
  EXPECT_EQ(p.kind, SERVOSIM_KIND_SENSOR);
  ASSERT_EQ(p.param_count, 3);
  EXPECT_STREQ(p.params[0].name, "target");
  EXPECT_EQ(p.params[0].default_value, nullptr);  // required
  EXPECT_STREQ(p.params[1].name, "depth");
  EXPECT_STREQ(p.params[1].default_value, "current");
  EXPECT_STREQ(p.params[2].name, "depth_value");
}

TEST(CameraSpherePlugin, DimensionNamesAndPeriods) {
  FakeSensorHost host;
  add_targets(host);
  host.set_scene(Pose::Identity(), Pose::Identity(), Pose::Identity());
  const SensorInstance sensor(plugin(), host, params());
  EXPECT_EQ(sensor.names(), (std::vector<std::string>{"a", "xg", "yg"}));
  EXPECT_EQ(sensor.periods(), (std::vector<double>{0.0, 0.0, 0.0}));
}

TEST(CameraSpherePlugin, ValuesMatchThePolygonOfTheProjectedLimb) {
  const auto scenes = test::viewing_scenes(701);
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
      EXPECT_TRUE(image_near(now.s, limb_polygon_moments(host, inverse(sc.wMc) * sc.wMo * kCentre, kRadius)));
      const Measurement star = sensor.measure(SERVOSIM_AT_DESIRED);
      ASSERT_EQ(star.status, SERVOSIM_OK) << star.error;
      EXPECT_TRUE(image_near(star.s, limb_polygon_moments(host, inverse(sc.wMcd) * sc.wMo * kCentre, kRadius)));
      if (!wrong_model) {
        EXPECT_TRUE(test::rows_near(now.L_true, now.L_hat, kExactRel));
      }
    }
  }
}

TEST(CameraSpherePlugin, InteractionMatrixMatchesFiniteDifferencesOfCameraMotion) {
  const auto scenes = test::viewing_scenes(702);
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
    EXPECT_TRUE(test::rows_near(now.L_hat, L_fd, kFdRel));
    EXPECT_TRUE(test::rows_near(now.L_true, L_fd, kFdRel));
  }
}

TEST(CameraSpherePlugin, TrueMatrixIsTheDerivativeOfTheMeasuredImageUnderAWrongModel) {
  const auto scenes = test::viewing_scenes(703, 12);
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
    EXPECT_TRUE(test::rows_near(now.L_true, L_fd, kFdRel));
    EXPECT_FALSE(test::rows_near(now.L_hat, L_fd, 1e-3));  // L_hat is the model's estimate
  }
}

// Under a wrong model L_hat's plane is the limb plane X0 . X = K at the
// measured image points: L_xg(vx) = -1/Zg at (xg, yg), L_a(vx) = -a A with A
// the x-slope of 1/Z, both from back-projecting measured points onto that plane.
TEST(CameraSpherePlugin, EstimatedMatrixUsesTheLimbPlaneAtTheMeasuredPoints) {
  const auto scenes = test::viewing_scenes(704, 12);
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
    const Vector3 X0 = inverse(scenes[i].wMc) * scenes[i].wMo * kCentre;
    const double K = X0.squaredNorm() - kRadius * kRadius;
    const auto inverse_depth = [&](double x, double y) { return X0.dot(ray_of(host, {x, y})) / K; };
    const double a = now.s(0), xg = now.s(1), yg = now.s(2);
    EXPECT_NEAR(now.L_hat(1, 0), -inverse_depth(xg, yg), 1e-9);
    const double A = (inverse_depth(xg + 0.1, yg) - inverse_depth(xg - 0.1, yg)) / 0.2;
    EXPECT_NEAR(now.L_hat(0, 0), -a * A, 1e-9 * a);
  }
}

// [6.89]: a camera turning about the sphere's centre X0, v = X0 x omega, sees no change.
TEST(CameraSpherePlugin, RotationsAboutTheCentreAreInTheKernel) {
  const auto scenes = test::viewing_scenes(705);
  FakeSensorHost host;
  add_targets(host);
  host.set_scene(scenes[0].wMo, scenes[0].wMc, scenes[0].wMcd);
  const SensorInstance sensor(plugin(), host, params());
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    SCOPED_TRACE("scene " + std::to_string(i));
    host.set_scene(scenes[i].wMo, scenes[i].wMc, scenes[i].wMcd);
    const Measurement now = sensor.measure(SERVOSIM_AT_CURRENT);
    ASSERT_EQ(now.status, SERVOSIM_OK) << now.error;
    const Vector3 X0 = inverse(scenes[i].wMc) * scenes[i].wMo * kCentre;
    for (int k = 0; k < 3; ++k) {
      Vector6 xi;
      xi << X0.cross(Vector3::Unit(k)), Vector3::Unit(k);
      const VectorX Lxi = now.L_hat * xi;
      for (int r = 0; r < 3; ++r) EXPECT_NEAR(Lxi(r), 0.0, 1e-12 * now.L_hat.row(r).cwiseAbs().maxCoeff());
    }
  }
}

TEST(CameraSpherePlugin, DesiredFeaturesEqualThoseMeasuredAtTheDesiredPose) {
  const auto scenes = test::viewing_scenes(706);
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
      EXPECT_TRUE(test::rows_near(learned.s.transpose(), computed.s.transpose(), kExactRel));
      EXPECT_TRUE(test::rows_near(learned.L_hat, computed.L_hat, kExactRel));
    }
  }
}

TEST(CameraSpherePlugin, DesiredDepthMatrixIsTheDerivativeAtTheDesiredPose) {
  const auto scenes = test::viewing_scenes(707);
  FakeSensorHost host;
  add_targets(host);
  host.set_scene(scenes[0].wMo, scenes[0].wMc, scenes[0].wMcd);
  const SensorInstance sensor(plugin(), host, params("desired"));
  const SensorInstance exact(plugin(), host, params("current"));
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    SCOPED_TRACE("scene " + std::to_string(i));
    host.set_scene(scenes[i].wMo, scenes[i].wMc, scenes[i].wMcd);
    const Measurement star = sensor.measure(SERVOSIM_AT_DESIRED);
    ASSERT_EQ(star.status, SERVOSIM_OK) << star.error;
    if (i < 25) {  // away from the desired pose the desired limb plane is not the current one
      EXPECT_FALSE(test::rows_near(sensor.measure(SERVOSIM_AT_CURRENT).L_hat, exact.measure(SERVOSIM_AT_CURRENT).L_hat,
                                   1e-6));
    }
    host.current[host.own_frame] = scenes[i].wMcd;
    EXPECT_TRUE(test::rows_near(star.L_hat, test::camera_motion_interaction(sensor, host, kH), kFdRel));
  }
}

// [6.88]: a sphere on the optical axis has the fronto-parallel limb plane of
// depth (Z0^2 - R^2) / Z0: depth = constant with that value is exact there.
TEST(CameraSpherePlugin, ConstantDepthIsExactForACentredSphereAtTheLimbDepth) {
  for (double Z0 : {0.4, 0.8, 1.5}) {
    SCOPED_TRACE("Z0 " + std::to_string(Z0));
    FakeSensorHost host;
    add_targets(host);
    Pose wMc = Pose::Identity();
    wMc.translation() = kCentre - Vector3(0, 0, Z0);
    host.set_scene(Pose::Identity(), wMc, wMc);
    const double limb_depth = (Z0 * Z0 - kRadius * kRadius) / Z0;
    char text[64];
    std::snprintf(text, sizeof text, "%.17g", limb_depth);
    const SensorInstance sensor(plugin(), host, params("constant", text));
    const Measurement now = sensor.measure(SERVOSIM_AT_CURRENT);
    ASSERT_EQ(now.status, SERVOSIM_OK) << now.error;
    EXPECT_TRUE(test::rows_near(now.L_hat, test::camera_motion_interaction(sensor, host, kH), kFdRel));
    const SensorInstance wrong(plugin(), host, params("constant", std::to_string(Z0)));
    EXPECT_FALSE(test::rows_near(wrong.measure(SERVOSIM_AT_CURRENT).L_hat, now.L_hat, 1e-3));
  }
}

struct LossCase {
  Vector3 cto, cdto;  // the unit sphere's centre in the current and desired camera
  std::string depth;
  std::string message;
};

TEST(CameraSpherePlugin, LossOfViewIsReported) {
  const std::vector<LossCase> cases = {
      // centre at x = 1.2 < 1.28 but its image extends past the border
      {Vector3(1.2, 0, 1), Vector3(0, 0, 1), "current", "camera_sphere: target 'unit': its image (pixels u in ["},
      {Vector3(0, 0.9, 1), Vector3(0, 0, 1), "current", "is not entirely inside the 1280 x 960 image"},
      {Vector3(0, 0, -1), Vector3(0, 0, 1), "current", "camera_sphere: target 'unit': sphere_feature: sphere must be "
                                                       "entirely in front of the camera"},
      {Vector3(0.2, 0, 0.05), Vector3(0, 0, 1), "current", "sphere must be entirely in front of the camera"},
      {Vector3(0, 0, 0.05), Vector3(0, 0, 1), "current", "camera must be outside the sphere"},
      {Vector3(0, 0, 1), Vector3(0, 0.02, 0.03), "desired",
       "camera_sphere: target 'unit' at the desired pose: sphere_feature: camera must be outside the sphere"},
  };
  for (const LossCase& lc : cases) {
    SCOPED_TRACE(lc.message);
    FakeSensorHost host;
    add_targets(host);
    Pose cMo = Pose::Identity(), cdMo = Pose::Identity();
    cMo.translation() = lc.cto;
    cdMo.translation() = lc.cdto;
    host.set_scene(Pose::Identity(), inverse(cMo), inverse(cdMo));
    const SensorInstance sensor(plugin(), host, {{"target", "unit"}, {"depth", lc.depth}});
    const Measurement m = sensor.measure(SERVOSIM_AT_CURRENT);
    EXPECT_EQ(m.status, SERVOSIM_FEATURE_LOST) << m.error;
    EXPECT_NE(m.error.find(lc.message), std::string::npos) << "error: '" << m.error << "'";
  }
}

struct BadCase {
  Params params;
  std::string message;  // a substring of the error
};

TEST(CameraSpherePlugin, BadParametersAreRefusedWithAMessage) {
  FakeSensorHost host;
  add_targets(host);
  host.set_scene(Pose::Identity(), Pose::Identity(), Pose::Identity());
  const std::vector<BadCase> cases = {
      {{{"target", "dots"}}, "camera_sphere: target 'dots' is a points target; expected sphere"},
      {{{"target", "edges"}}, "camera_sphere: target 'edges' is a segments target; expected sphere"},
      {{{"target", "tri"}}, "camera_sphere: target 'tri' is a polygon target; expected sphere"},
      {{{"target", "flat"}}, "camera_sphere: target 'flat': expected one centre and a radius > 0 (got 0"},
      {{{"target", "nowhere"}}, "camera_sphere: parameter 'target': no target 'nowhere'"},
      {{{"depth", "current"}}, "missing required parameter 'target'"},
      {{{"target", "ball"}, {"depth", "near"}}, "parameter 'depth': expected current, desired or constant, got 'near'"},
      {{{"target", "ball"}, {"depth", "constant"}, {"depth_value", "0"}}, "camera_sphere: depth_value must be > 0"},
      {{{"target", "ball"}, {"radius", "1"}}, "unknown parameter 'radius'"},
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
