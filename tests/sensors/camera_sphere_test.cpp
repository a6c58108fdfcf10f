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

namespace servosim::test {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kExactRel = 1e-12;
constexpr double kFdRel = 1e-6;
constexpr double kRadius = 0.08;
const Near kExact{rows_near, kExactRel};
const Near kFd{rows_near, kFdRel};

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

// (a, xg, yg) of the polygon of N projected limb points of the sphere (cX0, R).
Eigen::Vector3d limb_polygon_moments(const FakeSensorHost& host, const Vector3& X0, double R, int N = 16384) {
  const double d2 = X0.squaredNorm(), K = d2 - R * R;
  const Vector3 centre = X0 * (K / d2);
  const double r = R * std::sqrt(K / d2);
  const Vector3 e1 = X0.unitOrthogonal(), e2 = X0.normalized().cross(e1);
  std::vector<Eigen::Vector2d> p;
  for (int k = 0; k < N; ++k) {
    const double t = 2.0 * kPi * k / N;
    p.push_back(measured_image(host, centre + r * (std::cos(t) * e1 + std::sin(t) * e2)));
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
  expect_descriptor(plugin(), "camera_sphere",
                    {{"target", kRequired}, {"depth", "current"}, {"depth_value"},
                     {"mode", "ideal", SERVOSIM_PARAM_CHOICE}, {"threshold", "-1"}, {"gate", "15"}, {"min_dot_area", "4"},
                     {"pixel_noise", "0"}, {"blur", "0"}, {"centroid_noise", "0"}});
}

TEST(CameraSpherePlugin, DimensionNamesAndPeriods) {
  FakeSensorHost host;
  add_targets(host);
  host.set_scene(Pose::Identity(), Pose::Identity(), Pose::Identity());
  const SensorInstance sensor(plugin(), host, params());
  EXPECT_EQ(sensor.names(), (std::vector<std::string>{"a", "xg", "yg"}));
  EXPECT_EQ(sensor.periods(), (std::vector<double>{0.0, 0.0, 0.0}));
  // (xg, yg) is declared as image point 0, normalized: the frames and plots draw it.
  const auto rows = sensor.rows();
  EXPECT_EQ(rows[0].kind, SERVOSIM_FEATURE_GENERIC);
  EXPECT_EQ(rows[1].kind, SERVOSIM_FEATURE_IMAGE_X);
  EXPECT_EQ(rows[2].kind, SERVOSIM_FEATURE_IMAGE_Y);
  EXPECT_EQ(rows[1].point, 0);
  EXPECT_EQ(rows[2].point, 0);
  EXPECT_EQ(rows[1].units, SERVOSIM_IMAGE_NORMALIZED);
}

TEST(CameraSpherePlugin, ValuesMatchThePolygonOfTheProjectedLimb) {
  const auto value_near = [](const FakeSensorHost& host, const ViewingScene& sc, const VectorX& s, const Pose& wMc) {
    return image_near(s, limb_polygon_moments(host, inverse(wMc) * sc.wMo * kCentre, kRadius));
  };
  expect_values_match(plugin(), params(), add_targets, viewing_scenes(701), "", value_near, kExact);
}

TEST(CameraSpherePlugin, InteractionMatrixMatchesFiniteDifferencesOfCameraMotion) {
  const auto scenes = viewing_scenes(702);
  HostedSensor hs(plugin(), params(), add_targets, scenes[0]);
  expect_matches_camera_motion(hs, scenes, "", kFd, kH);
}

TEST(CameraSpherePlugin, TrueMatrixIsTheDerivativeOfTheMeasuredImageUnderAWrongModel) {
  const auto scenes = viewing_scenes(703, 12);
  HostedSensor hs(plugin(), params(), add_targets, scenes[0], &kWrongModel);
  expect_only_true_matrix_is_the_derivative(hs, scenes, "", kFd, kH);
}

// Under a wrong model L_hat's plane is the limb plane X0 . X = K at the
// measured image points: L_xg(vx) = -1/Zg at (xg, yg), L_a(vx) = -a A with A
// the x-slope of 1/Z, both from back-projecting measured points onto that plane.
TEST(CameraSpherePlugin, EstimatedMatrixUsesTheLimbPlaneAtTheMeasuredPoints) {
  const auto scenes = viewing_scenes(704, 12);
  HostedSensor hs(plugin(), params(), add_targets, scenes[0], &kWrongModel);
  for_each_scene(hs.host, scenes, "", [&](std::size_t, const ViewingScene& sc) {
    const Measurement now = hs.sensor.measure(SERVOSIM_AT_CURRENT);
    ASSERT_EQ(now.status, SERVOSIM_OK) << now.error;
    const Vector3 X0 = inverse(sc.wMc) * sc.wMo * kCentre;
    const double K = X0.squaredNorm() - kRadius * kRadius;
    const auto inverse_depth = [&](double x, double y) { return X0.dot(true_ray(hs.host, {x, y})) / K; };
    const double a = now.s(0), xg = now.s(1), yg = now.s(2);
    EXPECT_NEAR(now.L_hat(1, 0), -inverse_depth(xg, yg), 1e-9);
    const double A = (inverse_depth(xg + 0.1, yg) - inverse_depth(xg - 0.1, yg)) / 0.2;
    EXPECT_NEAR(now.L_hat(0, 0), -a * A, 1e-9 * a);
  });
}

// [6.89]: a camera turning about the sphere's centre X0, v = X0 x omega, sees no change.
TEST(CameraSpherePlugin, RotationsAboutTheCentreAreInTheKernel) {
  const auto scenes = viewing_scenes(705);
  HostedSensor hs(plugin(), params(), add_targets, scenes[0]);
  for_each_scene(hs.host, scenes, "", [&](std::size_t, const ViewingScene& sc) {
    const Measurement now = hs.sensor.measure(SERVOSIM_AT_CURRENT);
    ASSERT_EQ(now.status, SERVOSIM_OK) << now.error;
    const Vector3 X0 = inverse(sc.wMc) * sc.wMo * kCentre;
    for (int k = 0; k < 3; ++k) {
      Vector6 xi;
      xi << X0.cross(Vector3::Unit(k)), Vector3::Unit(k);
      const VectorX Lxi = now.L_hat * xi;
      for (int r = 0; r < 3; ++r) EXPECT_NEAR(Lxi(r), 0.0, 1e-12 * now.L_hat.row(r).cwiseAbs().maxCoeff());
    }
  });
}

TEST(CameraSpherePlugin, DesiredFeaturesEqualThoseMeasuredAtTheDesiredPose) {
  const auto scenes = viewing_scenes(706);
  const auto s_near = [](const VectorX& a, const VectorX& b) {
    return rows_near(a.transpose(), b.transpose(), kExactRel);
  };
  for (const char* depth : {"current", "desired"}) {
    HostedSensor hs(plugin(), params(depth), add_targets, scenes[0], &kOtherModel);
    expect_desired_equals_learned(hs, scenes, std::string("depth ") + depth + ", ", s_near, kExact);
  }
}

// Away from the desired pose the desired limb plane is not the current one.
TEST(CameraSpherePlugin, DesiredDepthMatrixIsTheDerivativeAtTheDesiredPose) {
  const auto scenes = viewing_scenes(707);
  HostedSensor hs(plugin(), params("desired"), add_targets, scenes[0]);
  const SensorInstance exact(plugin(), hs.host, params("current"));
  expect_desired_depth_is_the_derivative_at_the_desired_pose(hs, exact, scenes, "", kFd, kH);
}

// [6.88]: a sphere on the optical axis has the fronto-parallel limb plane of
// depth (Z0^2 - R^2) / Z0: depth = constant with that value is exact there.
TEST(CameraSpherePlugin, ConstantDepthIsExactForACentredSphereAtTheLimbDepth) {
  for (double Z0 : {0.4, 0.8, 1.5}) {
    SCOPED_TRACE("Z0 " + std::to_string(Z0));
    FakeSensorHost host;
    add_targets(host);
    const Pose wMc = pose_at(kCentre - Vector3(0, 0, Z0));
    host.set_scene(Pose::Identity(), wMc, wMc);
    const double limb_depth = (Z0 * Z0 - kRadius * kRadius) / Z0;
    char text[64];
    std::snprintf(text, sizeof text, "%.17g", limb_depth);
    expect_constant_depth_is_exact(plugin(), host, params("constant", text), params("constant", std::to_string(Z0)),
                                   kFd, kH);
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
    host.set_scene(Pose::Identity(), inverse(pose_at(lc.cto)), inverse(pose_at(lc.cdto)));
    const SensorInstance sensor(plugin(), host, {{"target", "unit"}, {"depth", lc.depth}});
    expect_lost(sensor.measure(SERVOSIM_AT_CURRENT), lc.message);
  }
}

TEST(CameraSpherePlugin, BadParametersAreRefusedWithAMessage) {
  FakeSensorHost host;
  add_targets(host);
  host.set_scene(Pose::Identity(), Pose::Identity(), Pose::Identity());
  expect_refused(plugin(), host, {
      {{{"target", "dots"}}, "camera_sphere: target 'dots' is a points target; expected sphere"},
      {{{"target", "edges"}}, "camera_sphere: target 'edges' is a segments target; expected sphere"},
      {{{"target", "tri"}}, "camera_sphere: target 'tri' is a polygon target; expected sphere"},
      {{{"target", "flat"}}, "camera_sphere: target 'flat': expected one centre and a radius > 0 (got 0"},
      {{{"target", "nowhere"}}, "camera_sphere: parameter 'target': no target 'nowhere'"},
      {{{"depth", "current"}}, "missing required parameter 'target'"},
      {{{"target", "ball"}, {"depth", "near"}}, "expected one of: current, desired, constant, got 'near'"},
      {{{"target", "ball"}, {"depth", "constant"}, {"depth_value", "0"}}, "parameter 'depth_value' of plugin 'camera_sphere': expected a number > 0, got '0'"},
      {{{"target", "ball"}, {"radius", "1"}}, "unknown parameter 'radius'"},
  });
}

// mode: rendered on a synthetic segmentation image: the pixels whose centre
// lies inside the exact image ellipse (the tangent cone (X0 . p)^2 >= K |p|^2,
// p = (x, y, 1)) carry the sphere's id. s against the ideal one: a within
// 0.3 %, xg, yg within 2e-4 (a pixel's sampling: 1 px = 2e-3 here); L_hat,
// whose limb plane comes from the centre recovered from (a, xg, yg) and R,
// against the ideal L_hat: each row within 2 % of its largest entry.
TEST(CameraSpherePlugin, RenderedMatchesIdealOnASegmentationImage) {
  const auto scenes = viewing_scenes(703);
  int compared = 0;
  for (std::size_t k = 0; k < scenes.size(); ++k) {
    SCOPED_TRACE("scene " + std::to_string(k));
    FakeSensorHost host;
    add_targets(host);
    host.targets["ball"].segmentation_id = 7;
    host.set_scene(scenes[k]);
    const sdk::CameraModel& cam = host.truth;
    for (const bool desired : {false, true}) {
      const Pose cMo = inverse(desired ? scenes[k].wMcd : scenes[k].wMc) * scenes[k].wMo;
      const Vector3 X0 = cMo * kCentre;
      const double K = X0.squaredNorm() - kRadius * kRadius;
      testkit::FakeHost::Image im;
      im.width = cam.width;
      im.height = cam.height;
      const std::size_t n = static_cast<std::size_t>(cam.width) * cam.height;
      im.rgb.assign(3 * n, 160);
      im.depth.assign(n, 1.0f);
      im.segmentation.assign(n, 0);
      for (int v = 0; v < cam.height; ++v)
        for (int u = 0; u < cam.width; ++u) {
          const Vector3 p((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
          const double d = X0.dot(p);
          if (d > 0.0 && d * d >= K * p.squaredNorm()) im.segmentation[static_cast<std::size_t>(v) * cam.width + u] = 7;
        }
      (desired ? host.desired_images : host.current_images)["camera"] = std::move(im);
    }
    const SensorInstance ideal(plugin(), host, params());
    Params rendered_params = params();
    rendered_params.push_back({"mode", "rendered"});
    const SensorInstance rendered(plugin(), host, rendered_params);
    for (const int32_t at : {SERVOSIM_AT_DESIRED, SERVOSIM_AT_CURRENT}) {
      const Measurement want = ideal.measure(at, false);
      const Measurement got = rendered.measure(at, false);
      ASSERT_TRUE(got.ok()) << got.error;
      if (!want.ok()) {  // the ellipse leaves the image: the rendered rows are invalid
        EXPECT_FALSE(got.all_valid());
        continue;
      }
      if (!got.all_valid()) continue;  // the region touches the border (the ideal test is on its bounding box)
      ++compared;
      EXPECT_NEAR(got.s(0), want.s(0), 3e-3 * want.s(0));
      EXPECT_NEAR(got.s(1), want.s(1), 2e-4);
      EXPECT_NEAR(got.s(2), want.s(2), 2e-4);
      for (int r = 0; r < 3; ++r)
        EXPECT_LT((got.L_hat.row(r) - want.L_hat.row(r)).norm(), 2e-2 * want.L_hat.row(r).cwiseAbs().maxCoeff())
            << "row " << r << ": rendered " << got.L_hat.row(r) << ", ideal " << want.L_hat.row(r);
    }
  }
  EXPECT_GT(compared, 10);
}

}  // namespace
}  // namespace servosim::test
