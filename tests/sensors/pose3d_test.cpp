// Tests of the pose3d sensor plugin (sensors/pose3d), through its C ABI only.
//
// For every combination of `translation` and `rotation` and 29 scenes
// (viewing_scenes: 25 random, 4 at or next to the desired pose):
// - s and s* against exact geometry computed here from the fake host's poses
//   (thetaU through Eigen::AngleAxis, not servosim's own function): 1e-10;
// - L_hat against the engine/vs feature functions (the wiring): 1e-12, and
//   L_true == L_hat exactly (ideal mode);
// - L_hat against central differences of s under motions of the fake camera,
//   wMc <- wMc exp(+-h xi_k), h = 1e-6: 1e-6 absolute (|s|, |L| are O(1): the
//   truncation error is O(h^2), the rounding error O(1e-16 / h));
// - s*, L* of measure(desired) against measure(current) with the camera
//   placed at the desired pose (what a `learned` s* would be): 1e-12.
// And parameters the plugin refuses, with their messages.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "finite_difference.hpp"
#include "sensor_plugin_harness.hpp"
#include "servosim/math/se3.hpp"
#include "servosim/vs/pose_features.hpp"

namespace servosim {
namespace {

using test::FakeSensorHost;
using test::Measurement;
using test::Params;
using test::SensorInstance;

constexpr double kValueTol = 1e-10;
constexpr double kExactTol = 1e-12;
constexpr double kH = 1e-6;
constexpr double kFdTol = 1e-6;

const servosim_plugin& plugin() { return test::load_sensor_plugin(SERVOSIM_TEST_PLUGIN); }

struct Combination {
  std::string translation, rotation;
};

std::vector<Combination> combinations() {
  std::vector<Combination> out;
  for (const char* t : {"c_t_o", "cstar_t_c", "o_t_c", "none"})
    for (const char* r : {"cstar_R_c", "c_R_cstar", "none"})
      if (std::string(t) != "none" || std::string(r) != "none") out.push_back({t, r});
  return out;
}

Params params_of(const Combination& c) {
  return {{"object", "object"}, {"translation", c.translation}, {"rotation", c.rotation}};
}

std::string describe(const Combination& c, int scene) {
  return "translation " + c.translation + ", rotation " + c.rotation + ", scene " + std::to_string(scene);
}

// s at the configuration (wMc, wMo), with c*Mc = inverse(wMcd) wMc, from exact geometry.
VectorX expected_s(const Combination& c, const Pose& wMo, const Pose& wMc, const Pose& wMcd) {
  const Pose cMo = inverse(wMc) * wMo;
  const Pose cdMc = inverse(wMcd) * wMc;
  std::vector<double> s;
  const auto append = [&s](const Vector3& v) { s.insert(s.end(), v.data(), v.data() + 3); };
  if (c.translation == "c_t_o") append(cMo.translation());
  if (c.translation == "o_t_c") append(inverse(cMo).translation());
  if (c.translation == "cstar_t_c") append(cdMc.translation());
  if (c.rotation == "cstar_R_c") append(test::reference_theta_u(cdMc.linear()));
  if (c.rotation == "c_R_cstar") append(test::reference_theta_u(cdMc.linear().transpose()));
  return Eigen::Map<VectorX>(s.data(), static_cast<Eigen::Index>(s.size()));
}

// L at the configuration, stacked from the engine/vs features of [6.45]-[6.54].
MatrixX expected_L(const Combination& c, const Pose& wMo, const Pose& wMc, const Pose& wMcd) {
  const Pose cMo = inverse(wMc) * wMo;
  const Pose cdMc = inverse(wMcd) * wMc;
  std::vector<InteractionMatrix<3>> blocks;
  if (c.translation == "c_t_o") blocks.push_back(object_origin_feature(cMo).L);
  if (c.translation == "o_t_c") blocks.push_back(camera_origin_in_object_feature(cMo).L);
  if (c.translation == "cstar_t_c") blocks.push_back(camera_origin_in_desired_feature(cdMc).L);
  if (c.rotation == "cstar_R_c") blocks.push_back(theta_u_cdRc_feature(cdMc.linear()).L);
  if (c.rotation == "c_R_cstar") blocks.push_back(theta_u_cRcd_feature(cdMc.linear().transpose()).L);
  MatrixX L(3 * static_cast<int>(blocks.size()), 6);
  for (std::size_t i = 0; i < blocks.size(); ++i) L.middleRows<3>(3 * static_cast<int>(i)) = blocks[i];
  return L;
}

TEST(Pose3dPlugin, DescriptorDeclaresItsParameters) {
  const servosim_plugin& p = plugin();
  EXPECT_STREQ(p.name, "pose3d");
  EXPECT_EQ(p.kind, SERVOSIM_KIND_SENSOR);
  ASSERT_EQ(p.param_count, 3);
  EXPECT_STREQ(p.params[0].name, "object");
  EXPECT_EQ(p.params[0].default_value, nullptr);  // required
  EXPECT_STREQ(p.params[1].name, "translation");
  EXPECT_STREQ(p.params[1].default_value, "c_t_o");
  EXPECT_STREQ(p.params[2].name, "rotation");
  EXPECT_STREQ(p.params[2].default_value, "cstar_R_c");
}

TEST(Pose3dPlugin, DimensionAndFeatureNames) {
  FakeSensorHost host;
  host.set_scene(Pose::Identity(), Pose::Identity(), Pose::Identity());
  using Names = std::vector<std::string>;
  EXPECT_EQ(SensorInstance(plugin(), host, {{"object", "object"}}).names(),
            (Names{"tx", "ty", "tz", "tux", "tuy", "tuz"}));
  EXPECT_EQ(SensorInstance(plugin(), host, {{"object", "object"}, {"translation", "none"}}).names(),
            (Names{"tux", "tuy", "tuz"}));
  EXPECT_EQ(SensorInstance(plugin(), host, {{"object", "object"}, {"rotation", "none"}}).names(),
            (Names{"tx", "ty", "tz"}));
}

TEST(Pose3dPlugin, ValuesAndMatricesMatchExactGeometry) {
  const auto scenes = test::viewing_scenes(401);
  for (const Combination& c : combinations()) {
    FakeSensorHost host;
    host.set_scene(scenes[0].wMo, scenes[0].wMc, scenes[0].wMcd);
    const SensorInstance sensor(plugin(), host, params_of(c));
    for (std::size_t i = 0; i < scenes.size(); ++i) {
      SCOPED_TRACE(describe(c, static_cast<int>(i)));
      const test::ViewingScene& sc = scenes[i];
      host.set_scene(sc.wMo, sc.wMc, sc.wMcd);

      const Measurement now = sensor.measure(SERVOSIM_AT_CURRENT);
      ASSERT_EQ(now.status, SERVOSIM_OK) << now.error;
      EXPECT_TRUE(now.all_valid());
      EXPECT_TRUE(test::matrices_near(now.s, expected_s(c, sc.wMo, sc.wMc, sc.wMcd), kValueTol));
      EXPECT_TRUE(test::matrices_near(now.L_hat, expected_L(c, sc.wMo, sc.wMc, sc.wMcd), kExactTol));
      EXPECT_EQ(now.L_true, now.L_hat);

      // s*: c_t_o and o_t_c of the desired camera; c*_t_c and thetaU exactly 0.
      const Measurement star = sensor.measure(SERVOSIM_AT_DESIRED);
      ASSERT_EQ(star.status, SERVOSIM_OK) << star.error;
      EXPECT_TRUE(star.all_valid());
      EXPECT_TRUE(test::matrices_near(star.s, expected_s(c, sc.wMo, sc.wMcd, sc.wMcd), kValueTol));
      EXPECT_TRUE(test::matrices_near(star.L_hat, expected_L(c, sc.wMo, sc.wMcd, sc.wMcd), kExactTol));
      if (c.rotation != "none") EXPECT_TRUE(star.s.tail<3>().isZero(0.0));
      if (c.translation == "cstar_t_c") EXPECT_TRUE(star.s.head<3>().isZero(0.0));
    }
  }
}

TEST(Pose3dPlugin, InteractionMatrixMatchesFiniteDifferencesOfCameraMotion) {
  const auto scenes = test::viewing_scenes(402);
  for (const Combination& c : combinations()) {
    FakeSensorHost host;
    host.set_scene(scenes[0].wMo, scenes[0].wMc, scenes[0].wMcd);
    const SensorInstance sensor(plugin(), host, params_of(c));
    for (std::size_t i = 0; i < scenes.size(); ++i) {
      SCOPED_TRACE(describe(c, static_cast<int>(i)));
      host.set_scene(scenes[i].wMo, scenes[i].wMc, scenes[i].wMcd);
      const Measurement now = sensor.measure(SERVOSIM_AT_CURRENT);
      ASSERT_EQ(now.status, SERVOSIM_OK) << now.error;
      EXPECT_TRUE(test::matrices_near(now.L_hat, test::camera_motion_interaction(sensor, host, kH), kFdTol));
    }
  }
}

TEST(Pose3dPlugin, DesiredFeaturesEqualThoseMeasuredAtTheDesiredPose) {
  const auto scenes = test::viewing_scenes(403);
  for (const Combination& c : combinations()) {
    FakeSensorHost host;
    host.set_scene(scenes[0].wMo, scenes[0].wMc, scenes[0].wMcd);
    const SensorInstance sensor(plugin(), host, params_of(c));
    for (std::size_t i = 0; i < scenes.size(); ++i) {
      SCOPED_TRACE(describe(c, static_cast<int>(i)));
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

// Only the camera moves: with the camera fixed, moving the object changes
// c_t_o but not c*_t_c nor thetaU of c*Rc (both are camera-to-camera).
TEST(Pose3dPlugin, CameraToCameraFeaturesIgnoreTheObject) {
  const auto scenes = test::viewing_scenes(404, 5);
  FakeSensorHost host;
  host.set_scene(scenes[0].wMo, scenes[0].wMc, scenes[0].wMcd);
  const SensorInstance sensor(plugin(), host, {{"object", "object"}, {"translation", "cstar_t_c"}});
  const Measurement before = sensor.measure(SERVOSIM_AT_CURRENT);
  host.current["object"] = scenes[1].wMo;
  const Measurement after = sensor.measure(SERVOSIM_AT_CURRENT);
  EXPECT_TRUE(test::matrices_near(after.s, before.s, 0.0));
}

struct BadCase {
  Params params;
  servosim_status status;
  std::string message;  // a substring of the error
};

TEST(Pose3dPlugin, BadParametersAreRefusedWithAMessage) {
  FakeSensorHost host;
  host.set_scene(Pose::Identity(), Pose::Identity(), Pose::Identity());
  const std::vector<BadCase> cases = {
      {{{"object", "object"}, {"translation", "x"}},
       SERVOSIM_BAD_PARAMETER,
       "pose3d: parameter 'translation': expected c_t_o, cstar_t_c, o_t_c or none, got 'x'"},
      {{{"object", "object"}, {"rotation", "thetau"}},
       SERVOSIM_BAD_PARAMETER,
       "pose3d: parameter 'rotation': expected cstar_R_c, c_R_cstar or none, got 'thetau'"},
      {{{"object", "object"}, {"translation", "none"}, {"rotation", "none"}},
       SERVOSIM_BAD_PARAMETER,
       "pose3d: parameters 'translation' and 'rotation' are both 'none': nothing to measure"},
      {{{"translation", "c_t_o"}}, SERVOSIM_BAD_PARAMETER, "missing required parameter 'object'"},
      {{{"object", "nowhere"}}, SERVOSIM_BAD_PARAMETER, "pose3d: parameter 'object': no frame 'nowhere'"},
      {{{"object", ""}}, SERVOSIM_BAD_PARAMETER, "pose3d: parameter 'object': expected a frame name, got ''"},
      {{{"object", "object"}, {"scale", "2"}}, SERVOSIM_BAD_PARAMETER, "unknown parameter 'scale'"},
  };
  for (const BadCase& bad : cases) {
    const test::CreateResult r = SensorInstance::try_create(plugin(), host, bad.params);
    EXPECT_EQ(r.status, bad.status) << r.error;
    EXPECT_NE(r.error.find(bad.message), std::string::npos) << "error: '" << r.error << "'\nwanted: '" << bad.message
                                                            << "'";
  }
}

}  // namespace
}  // namespace servosim
