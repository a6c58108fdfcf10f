// Tests of the hybrid_2half_d sensor plugin (sensors/hybrid_2half_d), through
// its C ABI only, for both variants.
//
// Scenes: viewing_scenes (25 random, 4 at or next to the desired pose),
// each with a characteristic point oP within 0.1 m of the object origin; the
// fake camera (fx = fy = 500, 1280 x 960) sees it from both poses.
// - s and s* against exact geometry computed here (x = X/Z through the
//   camera's pixels, thetaU through Eigen::AngleAxis): 1e-10;
// - e = s - s* against the chapter's task vector as engine/vs forms it
//   (hybrid_2half_d_feature [6.73], hybrid_2half_d_translation_feature [6.75]): 1e-10;
// - L_hat against the engine/vs matrices at the chosen depth (current,
//   desired, constant): 1e-12;
// - L_hat (exact model, depth current) and L_true (any model) against central
//   differences of s under wMc <- wMc exp(+-h xi_k), h = 1e-6: 1e-6 absolute
//   (|s|, |L| are O(1): truncation O(h^2), rounding O(1e-16 / h));
// - wrong model intrinsics show in s and L_hat; invalid rows when the point
//   leaves the image or goes behind the camera; learned s* == computed s*: 1e-12;
// - parameters the plugin refuses, with their messages.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "finite_difference.hpp"
#include "sensor_plugin_harness.hpp"
#include "servosim/math/se3.hpp"
#include "servosim/vs/hybrid_2half_d.hpp"

namespace servosim::test {
namespace {

using Vector2 = Eigen::Vector2d;

constexpr double kValueTol = 1e-10;
constexpr double kExactTol = 1e-12;
constexpr double kFdTol = 1e-6;
const Near kExact{matrices_near, kExactTol};
const Near kFd{matrices_near, kFdTol};

const char* const kVariants[] = {"xy_logz_thetau", "cstar_t_c_xy_thetauz"};

bool first_variant(const std::string& variant) { return variant == "xy_logz_thetau"; }

struct Scene {
  ViewingScene poses;
  Vector3 oP;
};

std::vector<Scene> scenes(unsigned stream) {
  auto rng = seeded_rng(stream + 1000);
  std::uniform_real_distribution<double> p(-0.1, 0.1);
  std::vector<Scene> out;
  for (const auto& v : viewing_scenes(stream)) out.push_back({v, Vector3(p(rng), p(rng), p(rng))});
  return out;
}

std::string point_text(const Vector3& P) {
  char buffer[128];
  std::snprintf(buffer, sizeof buffer, "[%.17g, %.17g, %.17g]", P.x(), P.y(), P.z());
  return buffer;
}

Params params_of(const std::string& variant, const Vector3& oP, const std::string& depth = "current",
                 double depth_value = 1.0) {
  return {{"object", "object"},
          {"variant", variant},
          {"point", point_text(oP)},
          {"depth", depth},
          {"depth_value", std::to_string(depth_value)}};
}

// Exact geometry of one configuration (camera at wMc), read through the model
// intrinsics as a camera would: x = (u - cx_model) / fx_model.
struct Geometry {
  Vector3 cP;
  Vector2 x_true, x;
  Pose cdMc;
};

Geometry geometry(const FakeSensorHost& host, const Pose& wMc, const Pose& wMcd, const Pose& wMo, const Vector3& oP) {
  Geometry g;
  g.cP = inverse(wMc) * wMo * oP;
  g.x_true = g.cP.head<2>() / g.cP.z();
  g.x = measured_image(host, g.cP);
  g.cdMc = inverse(wMcd) * wMc;
  return g;
}

VectorX expected_s(const std::string& variant, const Geometry& g) {
  const Vector3 tu = reference_theta_u(g.cdMc.linear());
  VectorX s(6);
  if (first_variant(variant))
    s << g.x, std::log(g.cP.z()), tu;
  else
    s << g.cdMc.translation(), g.x, tu.z();
  return s;
}

MatrixX expected_L(const std::string& variant, const Geometry& g, double Z_hat) {
  if (first_variant(variant))
    return hybrid_2half_d_interaction(g.x, Z_hat, reference_theta_u(g.cdMc.linear()));
  return hybrid_2half_d_translation_interaction(g.cdMc.linear(), g.x, Z_hat);
}

// Each variant on each scene of `stream`, on a fresh host at that scene with
// model intrinsics `model` (null: the truth): check(variant, scene, host).
template <typename Check>
void for_each_variant_and_scene(unsigned stream, const sdk::CameraModel* model, Check&& check) {
  const auto all = scenes(stream);
  for (const std::string variant : kVariants) {
    for (std::size_t i = 0; i < all.size(); ++i) {
      SCOPED_TRACE(variant + ", scene " + std::to_string(i));
      FakeSensorHost host;
      if (model) host.model = *model;
      host.set_scene(all[i].poses);
      check(variant, all[i], host);
    }
  }
}

TEST(Hybrid2HalfDPlugin, DescriptorAndFeatureNames) {
  const servosim_plugin& p = plugin();
  EXPECT_STREQ(p.name, "hybrid_2half_d");
  EXPECT_EQ(p.kind, SERVOSIM_KIND_SENSOR);
  FakeSensorHost host;
  host.set_scene(Pose::Identity(), Pose::Identity(), Pose::Identity());
  using Names = std::vector<std::string>;
  EXPECT_EQ(SensorInstance(p, host, {{"object", "object"}}).names(),
            (Names{"x", "y", "logZ", "tux", "tuy", "tuz"}));  // default variant xy_logz_thetau
  EXPECT_EQ(SensorInstance(p, host, {{"object", "object"}, {"variant", "cstar_t_c_xy_thetauz"}}).names(),
            (Names{"tx", "ty", "tz", "x", "y", "tuz"}));
}

TEST(Hybrid2HalfDPlugin, ErrorIsTheChaptersTaskFunction) {
  for_each_variant_and_scene(501, nullptr, [](const std::string& variant, const Scene& sc, FakeSensorHost& host) {
    const SensorInstance sensor(plugin(), host, params_of(variant, sc.oP));
    const Measurement now = sensor.measure(SERVOSIM_AT_CURRENT);
    const Measurement star = sensor.measure(SERVOSIM_AT_DESIRED);
    ASSERT_EQ(now.status, SERVOSIM_OK) << now.error;
    ASSERT_EQ(star.status, SERVOSIM_OK) << star.error;
    ASSERT_TRUE(now.all_valid());
    ASSERT_TRUE(star.all_valid());

    const Geometry g = geometry(host, sc.poses.wMc, sc.poses.wMcd, sc.poses.wMo, sc.oP);
    const Geometry gd = geometry(host, sc.poses.wMcd, sc.poses.wMcd, sc.poses.wMo, sc.oP);
    EXPECT_TRUE(matrices_near(now.s, expected_s(variant, g), kValueTol));
    EXPECT_TRUE(matrices_near(star.s, expected_s(variant, gd), kValueTol));
    // The rows that vanish at the desired pose are exactly 0 in s*.
    if (first_variant(variant)) {
      EXPECT_TRUE(star.s.tail<3>().isZero(0.0));
    } else {
      EXPECT_TRUE(star.s.head<3>().isZero(0.0));
      EXPECT_EQ(star.s(5), 0.0);
    }

    // e = s - s* is the chapter's e ([6.73] / [6.75] as engine/vs writes it).
    const VectorX chapter_e = first_variant(variant)
                                  ? VectorX(hybrid_2half_d_feature(g.x, g.cP.z(), gd.x, gd.cP.z(), g.cdMc.linear()).s)
                                  : VectorX(hybrid_2half_d_translation_feature(g.cdMc, g.x, g.cP.z(), gd.x).s);
    EXPECT_TRUE(matrices_near(now.s - star.s, chapter_e, kValueTol));

    EXPECT_TRUE(matrices_near(now.L_hat, expected_L(variant, g, g.cP.z()), kExactTol));
    EXPECT_TRUE(matrices_near(star.L_hat, expected_L(variant, gd, gd.cP.z()), kExactTol));
    EXPECT_TRUE(matrices_near(now.L_true, now.L_hat, kExactTol));  // exact model, true depth
  });
}

TEST(Hybrid2HalfDPlugin, DepthParameterChoosesTheDepthOfLHat) {
  for_each_variant_and_scene(502, nullptr, [](const std::string& variant, const Scene& sc, FakeSensorHost& host) {
    const Geometry g = geometry(host, sc.poses.wMc, sc.poses.wMcd, sc.poses.wMo, sc.oP);
    const Geometry gd = geometry(host, sc.poses.wMcd, sc.poses.wMcd, sc.poses.wMo, sc.oP);
    const double Z_star = gd.cP.z();

    const SensorInstance desired(plugin(), host, params_of(variant, sc.oP, "desired"));
    const SensorInstance constant(plugin(), host, params_of(variant, sc.oP, "constant", 0.8));
    const Measurement a = desired.measure(SERVOSIM_AT_CURRENT);
    const Measurement b = constant.measure(SERVOSIM_AT_CURRENT);
    ASSERT_EQ(a.status, SERVOSIM_OK) << a.error;
    ASSERT_EQ(b.status, SERVOSIM_OK) << b.error;
    EXPECT_TRUE(matrices_near(a.L_hat, expected_L(variant, g, Z_star), kExactTol));
    EXPECT_TRUE(matrices_near(b.L_hat, expected_L(variant, g, 0.8), kExactTol));
    // s does not depend on the depth chosen for L_hat; L_true stays exact.
    EXPECT_TRUE(matrices_near(a.s, expected_s(variant, g), kValueTol));
    EXPECT_TRUE(matrices_near(b.s, expected_s(variant, g), kValueTol));
    EXPECT_TRUE(matrices_near(a.L_true, expected_L(variant, g, g.cP.z()), kExactTol));
    // At the desired pose, depth current and desired coincide.
    const Measurement star = desired.measure(SERVOSIM_AT_DESIRED);
    EXPECT_TRUE(matrices_near(star.L_hat, expected_L(variant, gd, Z_star), kExactTol));
  });
}

TEST(Hybrid2HalfDPlugin, InteractionMatrixMatchesFiniteDifferencesOfCameraMotion) {
  for_each_variant_and_scene(503, nullptr, [](const std::string& variant, const Scene& sc, FakeSensorHost& host) {
    const SensorInstance sensor(plugin(), host, params_of(variant, sc.oP));
    expect_matches_camera_motion(sensor, host, kFd, kH, FdOptions{/*L_true=*/true, /*all_valid=*/true});
  });
}

// Wrong model intrinsics: x is read through them, so s and L_hat carry the
// error; L_true stays the exact derivative of the s that is measured.
TEST(Hybrid2HalfDPlugin, CalibrationErrorsShowInSAndLHat) {
  for_each_variant_and_scene(504, &kWrongModel, [](const std::string& variant, const Scene& sc, FakeSensorHost& host) {
    const SensorInstance sensor(plugin(), host, params_of(variant, sc.oP));
    const Measurement now = sensor.measure(SERVOSIM_AT_CURRENT);
    ASSERT_EQ(now.status, SERVOSIM_OK) << now.error;
    const Geometry g = geometry(host, sc.poses.wMc, sc.poses.wMcd, sc.poses.wMo, sc.oP);
    ASSERT_GT((g.x - g.x_true).norm(), 1e-3);
    EXPECT_TRUE(matrices_near(now.s, expected_s(variant, g), kValueTol));
    EXPECT_TRUE(matrices_near(now.L_hat, expected_L(variant, g, g.cP.z()), kExactTol));
    EXPECT_TRUE(matrices_near(now.L_true, camera_motion_interaction(sensor, host, kH), kFdTol));
    EXPECT_GT((now.L_hat - now.L_true).cwiseAbs().maxCoeff(), 1e-3);
  });
}

TEST(Hybrid2HalfDPlugin, DesiredFeaturesEqualThoseMeasuredAtTheDesiredPose) {
  for_each_variant_and_scene(505, &kOtherModel, [](const std::string& variant, const Scene& sc, FakeSensorHost& host) {
    const SensorInstance sensor(plugin(), host, params_of(variant, sc.oP));
    expect_desired_equals_learned(sensor, host, sc.poses.wMcd, kExact, kExact, /*with_true=*/true);
  });
}

// The point outside the image: its x, y rows are invalid (s and L zero
// there), the others measured. Behind the camera: log Z too.
TEST(Hybrid2HalfDPlugin, RowsOfALostPointAreInvalid) {
  Pose wMc = Pose::Identity();
  wMc.linear() = Eigen::AngleAxisd(0.3, Vector3::UnitZ()).toRotationMatrix();
  const Vector3 tu(0.0, 0.0, 0.3);  // thetaU of c*Rc, c* = world
  struct Case {
    const char* variant;
    Vector3 oP;
    std::vector<uint8_t> valid;
    std::vector<int> checked;  // rows with an expected value
    VectorX s;
  };
  const Vector3 outside(1.5, 0.0, 1.0);  // x = 1.43 > (1280 - 640) / 500
  const Vector3 behind(0.0, 0.0, -1.0);
  std::vector<Case> cases = {
      {"xy_logz_thetau", outside, {0, 0, 1, 1, 1, 1}, {2, 3, 4, 5}, VectorX(6)},
      {"xy_logz_thetau", behind, {0, 0, 0, 1, 1, 1}, {3, 4, 5}, VectorX(6)},
      {"cstar_t_c_xy_thetauz", outside, {1, 1, 1, 0, 0, 1}, {0, 1, 2, 5}, VectorX(6)},
      {"cstar_t_c_xy_thetauz", behind, {1, 1, 1, 0, 0, 1}, {0, 1, 2, 5}, VectorX(6)},
  };
  cases[0].s << 0, 0, std::log(1.0), tu;
  cases[1].s << 0, 0, 0, tu;
  cases[2].s << 0, 0, 0, 0, 0, 0.3;
  cases[3].s = cases[2].s;
  for (const std::string depth : {"current", "constant"}) {
    for (const Case& c : cases) {
      SCOPED_TRACE(std::string(c.variant) + ", point " + point_text(c.oP) + ", depth " + depth);
      FakeSensorHost host;
      host.set_scene(Pose::Identity(), wMc, Pose::Identity());
      const SensorInstance sensor(plugin(), host, params_of(c.variant, c.oP, depth));
      const Measurement m = sensor.measure(SERVOSIM_AT_CURRENT);
      ASSERT_EQ(m.status, SERVOSIM_OK) << m.error;
      EXPECT_EQ(m.valid, c.valid);
      ASSERT_TRUE(m.s.allFinite() && m.L_hat.allFinite() && m.L_true.allFinite());
      for (int r = 0; r < 6; ++r) {
        if (c.valid[r]) continue;
        EXPECT_EQ(m.s(r), 0.0) << "row " << r;
        EXPECT_TRUE(m.L_hat.row(r).isZero(0.0)) << "row " << r;
        EXPECT_TRUE(m.L_true.row(r).isZero(0.0)) << "row " << r;
      }
      for (int r : c.checked) EXPECT_NEAR(m.s(r), c.s(r), kValueTol) << "row " << r;
    }
  }
}

TEST(Hybrid2HalfDPlugin, BadParametersAreRefusedWithAMessage) {
  FakeSensorHost host;
  host.set_scene(Pose::Identity(), Pose::Identity(), Pose::Identity());
  expect_refused(plugin(), host, {
      {{{"object", "object"}, {"variant", "xy"}},
       "parameter 'variant' of plugin 'hybrid_2half_d': expected one of: xy_logz_thetau, cstar_t_c_xy_thetauz, got 'xy'"},
      {{{"object", "object"}, {"depth", "deep"}},
       "parameter 'depth' of plugin 'hybrid_2half_d': expected one of: current, desired, constant, got 'deep'"},
      {{{"object", "object"}, {"depth", "constant"}, {"depth_value", "-0.5"}},
       "parameter 'depth_value' of plugin 'hybrid_2half_d': expected a number > 0, got '-0.5'"},
      {{{"object", "object"}, {"point", "[0.1, 0.2]"}},
       "parameter 'point' of plugin 'hybrid_2half_d': expected a list of 3 numbers [a, b, ...], got 2 items"},
      {{{"object", "object"}, {"point", "0.1"}}, "parameter 'point' of plugin 'hybrid_2half_d': expected"},
      {{{"variant", "xy_logz_thetau"}}, "missing required parameter 'object'"},
      {{{"object", "nowhere"}}, "hybrid_2half_d: parameter 'object': no frame 'nowhere'"},
  });
}

}  // namespace
}  // namespace servosim::test
