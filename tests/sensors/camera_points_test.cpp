// Tests of the camera_points sensor plugin (sensors/camera_points), through its C ABI only.
//
// Target: 4 non-coplanar points of the object. On 29 scenes (viewing_scenes:
// 25 random, 4 at or next to the desired pose):
// - s against the projection computed here (the true camera's pixel read
//   back through the model intrinsics), in normalized coordinates and pixels,
//   with the true and a wrong model;
// - L_hat (depth current) and L_true against central differences of s under
//   motions of the fake camera, h = 1e-6, each row within 1e-6 of its largest
//   entry (test kit's finite_difference_L);
// - under a wrong model (model_intrinsics != intrinsics) L_true is still the
//   derivative of the measured s, in both units, and L_hat is not;
// - depth = desired takes Z* from the desired target's points at the desired
//   pose, written out here from [6.16];
// - s* of a desired_target, computed at the desired pose and learned there
//   (the camera put at its desired pose, measure for s*), is that target's
//   image, not the target's;
// - the rows declare their image points (x and y of point i, units);
// - points leaving the image or behind the camera are invalid rows; refused
//   parameters, with their messages.
// - mode: rendered (ABI 2.3 camera_image), on images drawn here (dark discs,
//   their coverage integrated on 16 x 16 sub-pixels): s is the dots'
//   centroids read through the model, found near the exact projection and
//   then followed; a missing dot is an invalid point; the depth image gives
//   L-hat's Z; a host without the service is refused with a message.
#include <gtest/gtest.h>

#include <cmath>

#include <string>
#include <vector>

#include "finite_difference.hpp"
#include "sensor_plugin_harness.hpp"

namespace servosim::test {
namespace {

constexpr double kExactRel = 1e-12;
constexpr double kFdRel = 1e-6;
const Near kExact{rows_near, kExactRel};
const Near kFd{rows_near, kFdRel};

const std::vector<Vector3> kPoints = {Vector3(-0.1, -0.1, 0.0), Vector3(0.1, -0.1, 0.02), Vector3(0.1, 0.1, -0.03),
                                      Vector3(-0.1, 0.1, 0.01)};
// The desired image's object: another body, another shape.
const std::vector<Vector3> kWide = {Vector3(-0.15, -0.08, 0.0), Vector3(0.15, -0.08, 0.0), Vector3(0.15, 0.08, 0.05),
                                    Vector3(-0.15, 0.08, 0.05)};
const Pose kOtherBody = [] {
  Pose M = Pose::Identity();
  M.translation() = Vector3(0.02, -0.03, 0.1);
  M.linear() = Eigen::AngleAxisd(0.2, Vector3(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  return M;
}();

void add_targets(FakeSensorHost& host) {
  host.set_target("square", SERVOSIM_GEOMETRY_POINTS, kPoints);
  host.set_target("wide", SERVOSIM_GEOMETRY_POINTS, kWide, 0.0, "other");
  host.set_target("ball", SERVOSIM_GEOMETRY_SPHERE, {Vector3::Zero()}, 0.1);
  host.set_target("edges", SERVOSIM_GEOMETRY_SEGMENTS, {Vector3(0, 0, 0), Vector3(0.1, 0, 0)});
  host.set_target("empty", SERVOSIM_GEOMETRY_POINTS, {});
  // "other" is placed relative to the object, in each scene (place_other()).
}

// The body of "wide", fixed relative to the object.
void place_other(FakeSensorHost& host) { host.place("other", host.current.at("object") * kOtherBody); }

Params params(const std::string& units = "normalized", const std::string& depth = "current") {
  return {{"target", "square"}, {"units", units}, {"depth", depth}};
}

// What the sensor should measure of the camera-frame point X: normalized
// through the model (measured_image), or the true camera's pixel.
Eigen::Vector2d expected_image(const FakeSensorHost& host, const Vector3& X, bool pixels) {
  if (!pixels) return measured_image(host, X);
  return {host.truth.cx + host.truth.fx * X.x() / X.z(), host.truth.cy + host.truth.fy * X.y() / X.z()};
}

// [6.16], written out here: the interaction matrix of a normalized point at depth Z.
Eigen::Matrix<double, 2, 6> point_matrix(double x, double y, double Z) {
  Eigen::Matrix<double, 2, 6> L;
  L << -1.0 / Z, 0.0, x / Z, x * y, -(1.0 + x * x), y, 0.0, -1.0 / Z, y / Z, 1.0 + y * y, -x * y, -x;
  return L;
}

::testing::AssertionResult image_of(const FakeSensorHost& host, const std::vector<Vector3>& points, const Pose& cMb,
                                    const VectorX& s, bool pixels, double tol) {
  if (s.size() != 2 * static_cast<Eigen::Index>(points.size()))
    return ::testing::AssertionFailure() << "s has " << s.size() << " values";
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d want = expected_image(host, cMb * points[i], pixels);
    const Eigen::Vector2d got = s.segment<2>(2 * static_cast<Eigen::Index>(i));
    if (!((got - want).cwiseAbs().maxCoeff() <= tol * std::max(1.0, want.cwiseAbs().maxCoeff())))
      return ::testing::AssertionFailure() << "point " << i << ": s = " << got.transpose() << ", expected "
                                           << want.transpose();
  }
  return ::testing::AssertionSuccess();
}

TEST(CameraPointsPlugin, DescriptorDeclaresItsParameters) {
  expect_descriptor(plugin(), "camera_points",
                    with_rendered_mode({{"target", kRequired},
                                        {"depth", "current", SERVOSIM_PARAM_CHOICE},
                                        {"depth_value", "1.0", SERVOSIM_PARAM_NUMBER},
                                        {"units", "normalized", SERVOSIM_PARAM_CHOICE},
                                        {"desired_target", ""}}));
}

// The rows say what they are: x and y of image point i, in their units.
TEST(CameraPointsPlugin, RowsDeclareTheirImagePoints) {
  FakeSensorHost host;
  add_targets(host);
  host.set_scene(Pose::Identity(), Pose::Identity(), Pose::Identity());
  for (const char* units : {"normalized", "pixels"}) {
    SCOPED_TRACE(units);
    const bool pixels = std::string(units) == "pixels";
    const SensorInstance sensor(plugin(), host, params(units));
    const auto rows = sensor.rows();
    ASSERT_EQ(rows.size(), 8u);
    for (int r = 0; r < 8; ++r) {
      EXPECT_EQ(rows[r].name, std::string(pixels ? (r % 2 ? "yp" : "xp") : (r % 2 ? "y" : "x")) + std::to_string(r / 2));
      EXPECT_EQ(rows[r].kind, r % 2 ? SERVOSIM_FEATURE_IMAGE_Y : SERVOSIM_FEATURE_IMAGE_X);
      EXPECT_EQ(rows[r].point, r / 2);
      EXPECT_EQ(rows[r].units, pixels ? SERVOSIM_IMAGE_PIXELS : SERVOSIM_IMAGE_NORMALIZED);
      EXPECT_EQ(rows[r].period, 0.0);
    }
  }
}

TEST(CameraPointsPlugin, ValuesAreTheImageReadThroughTheModel) {
  for (const char* units : {"normalized", "pixels"}) {
    const bool pixels = std::string(units) == "pixels";
    const auto value_near = [pixels](const FakeSensorHost& host, const ViewingScene& sc, const VectorX& s,
                                     const Pose& wMc) {
      return image_of(host, kPoints, inverse(wMc) * sc.wMo, s, pixels, kExactRel);
    };
    expect_values_match(plugin(), params(units), add_targets, viewing_scenes(801), std::string(units) + ", ",
                        value_near, kExact);
  }
}

TEST(CameraPointsPlugin, InteractionMatrixMatchesFiniteDifferencesOfCameraMotion) {
  const auto scenes = viewing_scenes(802);
  for (const char* units : {"normalized", "pixels"}) {
    HostedSensor hs(plugin(), params(units), add_targets, scenes[0]);
    expect_matches_camera_motion(hs, scenes, std::string(units) + ", ", kFd, kH, {true, true});
  }
}

// The seams issue's bug: s went through the model's map but L_true did not,
// so the stability diagnostic [6.66], [6.68] was wrong exactly under model error.
TEST(CameraPointsPlugin, TrueMatrixIsTheDerivativeOfTheMeasuredImageUnderAWrongModel) {
  const auto scenes = viewing_scenes(803, 12);
  for (const char* units : {"normalized", "pixels"}) {
    HostedSensor hs(plugin(), params(units), add_targets, scenes[0], &kWrongModel);
    expect_only_true_matrix_is_the_derivative(hs, scenes, std::string(units) + ", ", kFd, kH);
    for_each_scene(hs.host, scenes, std::string(units) + ", ", [&](std::size_t, const ViewingScene&) {
      EXPECT_TRUE(hs.sensor.measure(SERVOSIM_AT_CURRENT).has_L_true);
    });
  }
}

// depth = desired: Z*_i is the depth of the desired image's point i at the
// desired pose; with desired_target, of the desired target's points.
TEST(CameraPointsPlugin, DesiredDepthComesFromTheDesiredTargetAtTheDesiredPose) {
  const auto scenes = viewing_scenes(804, 12);
  for (const bool other : {false, true}) {
    Params p = params("normalized", "desired");
    if (other) p.emplace_back("desired_target", "wide");
    FakeSensorHost host;
    add_targets(host);
    host.set_scene(scenes[0]);
    place_other(host);
    const SensorInstance sensor(plugin(), host, p);
    for_each_scene(host, scenes, other ? "desired_target wide, " : "", [&](std::size_t, const ViewingScene& sc) {
      place_other(host);
      const Measurement now = sensor.measure(SERVOSIM_AT_CURRENT);
      ASSERT_EQ(now.status, SERVOSIM_OK) << now.error;
      const Pose cdMb = inverse(sc.wMcd) * (other ? host.current.at("other") : sc.wMo);
      const std::vector<Vector3>& desired_points = other ? kWide : kPoints;
      for (int i = 0; i < 4; ++i) {
        const double Z_star = (cdMb * desired_points[static_cast<std::size_t>(i)]).z();
        const Eigen::Matrix<double, 2, 6> want = point_matrix(now.s(2 * i), now.s(2 * i + 1), Z_star);
        EXPECT_TRUE(rows_near(now.L_hat.middleRows<2>(2 * i), want, kExactRel)) << "point " << i;
      }
    });
  }
}

// s* of desired_target: computed at the desired configuration, and learned
// (the host puts the camera at its desired pose and asks for s*), it is the
// image of the desired target, in both cases the same.
TEST(CameraPointsPlugin, DesiredImageIsTheDesiredTargetsComputedOrLearned) {
  const auto scenes = viewing_scenes(805, 12);
  for (const bool wrong : {false, true}) {
    HostedSensor hs(plugin(), {{"target", "square"}, {"desired_target", "wide"}}, add_targets, scenes[0],
                    wrong ? &kWrongModel : nullptr);
    for_each_scene(hs.host, scenes, wrong ? "wrong model, " : "", [&](std::size_t, const ViewingScene& sc) {
      place_other(hs.host);
      const Pose cdMb = inverse(sc.wMcd) * hs.host.current.at("other");
      const Measurement computed = hs.sensor.measure(SERVOSIM_AT_DESIRED);
      ASSERT_EQ(computed.status, SERVOSIM_OK) << computed.error;
      EXPECT_TRUE(image_of(hs.host, kWide, cdMb, computed.s, false, kExactRel));
      hs.host.current[hs.host.own_frame] = sc.wMcd;  // learning: the camera at its desired pose
      const Measurement learned = hs.sensor.testkit::SensorUnderTest::measure(SERVOSIM_AT_CURRENT, true);
      ASSERT_EQ(learned.status, SERVOSIM_OK) << learned.error;
      EXPECT_TRUE(image_of(hs.host, kWide, cdMb, learned.s, false, 1e-12));
      // ...while the run's s there is the target's own image.
      const Measurement run = hs.sensor.measure(SERVOSIM_AT_CURRENT);
      EXPECT_TRUE(image_of(hs.host, kPoints, inverse(sc.wMcd) * sc.wMo, run.s, false, kExactRel));
    });
  }
}

TEST(CameraPointsPlugin, PointsOutOfViewAreInvalidRows) {
  FakeSensorHost host;
  add_targets(host);
  // The object 1 m ahead; point 0 pushed out of the image by a shift of the camera.
  host.set_scene(Pose::Identity(), pose_at(Vector3(0, 0, -1)), pose_at(Vector3(0, 0, -1)));
  const SensorInstance sensor(plugin(), host, params());
  Measurement m = sensor.measure(SERVOSIM_AT_CURRENT);
  ASSERT_EQ(m.status, SERVOSIM_OK) << m.error;
  EXPECT_TRUE(m.all_valid());
  // x = X / Z > (1280 - 640) / 500 = 1.28 is outside: shift the camera by -1.2 m in x.
  host.current["camera"] = pose_at(Vector3(1.2, 0, -1));
  m = sensor.measure(SERVOSIM_AT_CURRENT);
  ASSERT_EQ(m.status, SERVOSIM_OK) << m.error;
  // Points 0 and 3 (X = -0.1) are at x = -1.3 / Z < -1.28; points 1 and 2 (X = 0.1) inside.
  EXPECT_EQ(m.valid, (std::vector<uint8_t>{0, 0, 1, 1, 1, 1, 0, 0}));
  host.current["camera"] = pose_at(Vector3(0, 0, 1));  // the object behind the camera
  m = sensor.measure(SERVOSIM_AT_CURRENT);
  EXPECT_EQ(m.valid, std::vector<uint8_t>(8, 0));
}

TEST(CameraPointsPlugin, BadParametersAreRefusedWithAMessage) {
  FakeSensorHost host;
  add_targets(host);
  host.set_scene(Pose::Identity(), Pose::Identity(), Pose::Identity());
  place_other(host);
  expect_refused(plugin(), host, {
      {{{"target", "ball"}}, "camera_points: target 'ball' has no points"},
      {{{"target", "edges"}}, "camera_points: target 'edges' has no points"},
      {{{"target", "empty"}}, "camera_points: target 'empty' is empty"},
      {{{"target", "square"}, {"desired_target", "ball"}}, "desired_target has 1 points, target 'square' has 4"},
      {{{"target", "square"}, {"units", "mm"}}, "parameter 'units' of plugin 'camera_points': expected one of: "
                                                "normalized, pixels, got 'mm'"},
      {{{"target", "square"}, {"depth", "near"}}, "expected one of: current, desired, constant, got 'near'"},
      {{{"target", "square"}, {"depth_value", "0"}}, "expected a number > 0, got '0'"},
      {{{"units", "pixels"}}, "missing required parameter 'target'"},
      {{{"target", "nothing"}}, "camera_points: parameter 'target': no target 'nothing'"},
      {{{"target", "square"}, {"desired_target", "nothing"}}, "camera_points: parameter 'desired_target': no target "
                                                              "'nothing'"},
  });
}

// --- rendered mode ---------------------------------------------------------

// An image of the camera of `host` (1280 x 960): a light grey surface, dark
// discs of radius_px centred at `dots` (pixels), each pixel's grey level the
// exact mean over 16 x 16 sub-pixels; depth Z everywhere.
testkit::FakeHost::Image dots_image(const FakeSensorHost& host, const std::vector<Eigen::Vector2d>& dots,
                                    double radius_px, float Z) {
  testkit::FakeHost::Image im;
  im.width = host.truth.width;
  im.height = host.truth.height;
  const auto n = static_cast<std::size_t>(im.width * im.height);
  im.rgb.assign(3 * n, 200);
  im.depth.assign(n, Z);
  im.segmentation.assign(n, 1);
  for (const Eigen::Vector2d& c : dots) {
    const int u0 = static_cast<int>(std::floor(c.x() - radius_px - 1)), u1 = static_cast<int>(std::ceil(c.x() + radius_px + 1));
    const int v0 = static_cast<int>(std::floor(c.y() - radius_px - 1)), v1 = static_cast<int>(std::ceil(c.y() + radius_px + 1));
    for (int v = std::max(0, v0); v <= std::min(im.height - 1, v1); ++v)
      for (int u = std::max(0, u0); u <= std::min(im.width - 1, u1); ++u) {
        int inside = 0;
        for (int a = 0; a < 16; ++a)
          for (int b = 0; b < 16; ++b) {
            const double du = u - 0.5 + (a + 0.5) / 16.0 - c.x(), dv = v - 0.5 + (b + 0.5) / 16.0 - c.y();
            inside += du * du + dv * dv <= radius_px * radius_px ? 1 : 0;
          }
        const double grey = 200.0 - (200.0 - 10.0) * inside / 256.0;
        for (int ch = 0; ch < 3; ++ch) im.rgb[3 * (static_cast<std::size_t>(v) * im.width + u) + ch] = static_cast<uint8_t>(std::lround(grey));
      }
  }
  return im;
}

// The true pixels of the square's points seen from the scene's camera.
std::vector<Eigen::Vector2d> true_pixels(const FakeSensorHost& host, const Pose& wMc) {
  std::vector<Eigen::Vector2d> px;
  for (const Vector3& p : kPoints) {
    const Vector3 X = inverse(wMc) * host.current.at("object") * p;
    px.emplace_back(host.truth.cx + host.truth.fx * X.x() / X.z(), host.truth.cy + host.truth.fy * X.y() / X.z());
  }
  return px;
}

Params rendered_params(const std::string& units = "normalized") {
  Params p = params(units);
  p.emplace_back("mode", "rendered");
  return p;
}

TEST(CameraPointsPlugin, RenderedModeMeasuresTheDotsInTheImage) {
  FakeSensorHost host;
  add_targets(host);
  const Pose wMc = pose_at(Vector3(0.01, -0.02, -1.0));
  host.set_scene(Pose::Identity(), wMc, wMc);
  // The dots drawn 0.4 px and -0.3 px off the projection: s is what the
  // image shows, not the geometry.
  std::vector<Eigen::Vector2d> dots = true_pixels(host, wMc);
  for (auto& d : dots) d += Eigen::Vector2d(0.4, -0.3);
  host.current_images["camera"] = dots_image(host, dots, 6.0, 0.9f);
  for (const char* units : {"normalized", "pixels"}) {
    SCOPED_TRACE(units);
    const bool pixels = std::string(units) == "pixels";
    const SensorInstance sensor(plugin(), host, rendered_params(units));
    const Measurement m = sensor.measure(SERVOSIM_AT_CURRENT);
    ASSERT_EQ(m.status, SERVOSIM_OK) << m.error;
    ASSERT_TRUE(m.all_valid());
    EXPECT_FALSE(m.has_L_true);
    for (std::size_t i = 0; i < dots.size(); ++i) {
      const Eigen::Vector2d want =
          pixels ? dots[i] : Eigen::Vector2d((dots[i].x() - host.model.cx) / host.model.fx, (dots[i].y() - host.model.cy) / host.model.fy);
      const double tol = 0.02 * (pixels ? 1.0 : 1.0 / host.truth.fx);  // 0.02 px
      EXPECT_NEAR(m.s(2 * i), want.x(), tol) << "point " << i;
      EXPECT_NEAR(m.s(2 * i + 1), want.y(), tol) << "point " << i;
      if (!pixels) {  // L-hat at the measured point with the depth image's Z [6.16]
        const Eigen::Matrix<double, 2, 6> L = point_matrix(m.s(2 * i), m.s(2 * i + 1), 0.9);
        EXPECT_LT((m.L_hat.middleRows<2>(2 * i) - L).cwiseAbs().maxCoeff(), 1e-6);
      }
    }
  }
}

TEST(CameraPointsPlugin, RenderedModeFollowsTheDotsAndReportsAMissingOneInvalid) {
  FakeSensorHost host;
  add_targets(host);
  const Pose wMc = pose_at(Vector3(0.0, 0.0, -1.0));
  host.set_scene(Pose::Identity(), wMc, wMc);
  std::vector<Eigen::Vector2d> dots = true_pixels(host, wMc);
  host.current_images["camera"] = dots_image(host, dots, 6.0, 1.0f);
  const SensorInstance sensor(plugin(), host, rendered_params("pixels"));
  ASSERT_EQ(sensor.measure(SERVOSIM_AT_CURRENT).status, SERVOSIM_OK);
  // The dots move 5 px in the image while the geometry stays: followed from
  // where they were, not from the projection.
  for (auto& d : dots) d += Eigen::Vector2d(5.0, 3.0);
  host.current_images["camera"] = dots_image(host, dots, 6.0, 1.0f);
  Measurement m = sensor.measure(SERVOSIM_AT_CURRENT);
  ASSERT_EQ(m.status, SERVOSIM_OK) << m.error;
  ASSERT_TRUE(m.all_valid());
  for (std::size_t i = 0; i < dots.size(); ++i) EXPECT_NEAR(m.s(2 * i), dots[i].x(), 0.02);
  // Dot 2 gone (hidden): its point is invalid, the others still measured.
  std::vector<Eigen::Vector2d> three = dots;
  three.erase(three.begin() + 2);
  host.current_images["camera"] = dots_image(host, three, 6.0, 1.0f);
  m = sensor.measure(SERVOSIM_AT_CURRENT);
  ASSERT_EQ(m.status, SERVOSIM_OK) << m.error;
  EXPECT_EQ(m.valid, (std::vector<uint8_t>{1, 1, 1, 1, 0, 0, 1, 1}));
  // A dot half its size where dot 1 was (half hidden): not taken for it.
  std::vector<Eigen::Vector2d> with_small = {dots[0], dots[2], dots[3]};
  testkit::FakeHost::Image im = dots_image(host, with_small, 6.0, 1.0f);
  const testkit::FakeHost::Image small = dots_image(host, {dots[1]}, 3.0, 1.0f);
  for (std::size_t b = 0; b < im.rgb.size(); ++b) im.rgb[b] = std::min(im.rgb[b], small.rgb[b]);
  host.current_images["camera"] = im;
  m = sensor.measure(SERVOSIM_AT_CURRENT);
  ASSERT_EQ(m.status, SERVOSIM_OK) << m.error;
  EXPECT_EQ(m.valid, (std::vector<uint8_t>{1, 1, 0, 0, 1, 1, 1, 1}));
}

TEST(CameraPointsPlugin, RenderedModeNeedsTheCameraImageService) {
  FakeSensorHost host;
  add_targets(host);
  host.set_scene(Pose::Identity(), pose_at(Vector3(0, 0, -1)), pose_at(Vector3(0, 0, -1)));
  host.raw().struct_size = SERVOSIM_FIELD_END(servosim_host, cast_ray);  // a 2.2 host
  const SensorInstance sensor(plugin(), host, rendered_params());
  const Measurement m = sensor.measure(SERVOSIM_AT_CURRENT);
  EXPECT_NE(m.status, SERVOSIM_OK);
  EXPECT_NE(m.error.find("no 'camera_image' service"), std::string::npos) << m.error;
}

}  // namespace
}  // namespace servosim::test
