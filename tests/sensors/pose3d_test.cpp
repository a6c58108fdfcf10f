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

namespace servosim::test {
namespace {

constexpr double kValueTol = 1e-10;
constexpr double kExactTol = 1e-12;
constexpr double kFdTol = 1e-6;
const Near kExact{matrices_near, kExactTol};
const Near kFd{matrices_near, kFdTol};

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

// The trace of a combination's checks (for_each_scene adds the scene).
std::string describe(const Combination& c) {
  return "translation " + c.translation + ", rotation " + c.rotation + ", ";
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
  if (c.rotation == "cstar_R_c") append(reference_theta_u(cdMc.linear()));
  if (c.rotation == "c_R_cstar") append(reference_theta_u(cdMc.linear().transpose()));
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
  expect_descriptor(plugin(), "pose3d",
                    with_rendered_mode({{"object", kRequired},
                                        {"translation", "c_t_o"},
                                        {"rotation", "cstar_R_c"},
                                        {"target", ""},
                                        {"pnp", "ippe", SERVOSIM_PARAM_CHOICE}}));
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
  const auto scenes = viewing_scenes(401);
  for (const Combination& c : combinations()) {
    HostedSensor hs(plugin(), params_of(c), nullptr, scenes[0]);
    for_each_scene(hs.host, scenes, describe(c), [&](std::size_t, const ViewingScene& sc) {
      const Measurement now = hs.sensor.measure(SERVOSIM_AT_CURRENT);
      ASSERT_EQ(now.status, SERVOSIM_OK) << now.error;
      EXPECT_TRUE(now.all_valid());
      EXPECT_TRUE(matrices_near(now.s, expected_s(c, sc.wMo, sc.wMc, sc.wMcd), kValueTol));
      EXPECT_TRUE(matrices_near(now.L_hat, expected_L(c, sc.wMo, sc.wMc, sc.wMcd), kExactTol));
      EXPECT_EQ(now.L_true, now.L_hat);

      // s*: c_t_o and o_t_c of the desired camera; c*_t_c and thetaU exactly 0.
      const Measurement star = hs.sensor.measure(SERVOSIM_AT_DESIRED);
      ASSERT_EQ(star.status, SERVOSIM_OK) << star.error;
      EXPECT_TRUE(star.all_valid());
      EXPECT_TRUE(matrices_near(star.s, expected_s(c, sc.wMo, sc.wMcd, sc.wMcd), kValueTol));
      EXPECT_TRUE(matrices_near(star.L_hat, expected_L(c, sc.wMo, sc.wMcd, sc.wMcd), kExactTol));
      if (c.rotation != "none") {
        EXPECT_TRUE(star.s.tail<3>().isZero(0.0));
      }
      if (c.translation == "cstar_t_c") {
        EXPECT_TRUE(star.s.head<3>().isZero(0.0));
      }
    });
  }
}

TEST(Pose3dPlugin, InteractionMatrixMatchesFiniteDifferencesOfCameraMotion) {
  const auto scenes = viewing_scenes(402);
  for (const Combination& c : combinations()) {
    HostedSensor hs(plugin(), params_of(c), nullptr, scenes[0]);
    expect_matches_camera_motion(hs, scenes, describe(c), kFd, kH, FdOptions{/*L_true=*/false});
  }
}

TEST(Pose3dPlugin, DesiredFeaturesEqualThoseMeasuredAtTheDesiredPose) {
  const auto scenes = viewing_scenes(403);
  for (const Combination& c : combinations()) {
    HostedSensor hs(plugin(), params_of(c), nullptr, scenes[0]);
    expect_desired_equals_learned(hs, scenes, describe(c), kExact, kExact);
  }
}

// Only the camera moves: with the camera fixed, moving the object changes
// c_t_o but not c*_t_c nor thetaU of c*Rc (both are camera-to-camera).
TEST(Pose3dPlugin, CameraToCameraFeaturesIgnoreTheObject) {
  const auto scenes = viewing_scenes(404, 5);
  FakeSensorHost host;
  host.set_scene(scenes[0]);
  const SensorInstance sensor(plugin(), host, {{"object", "object"}, {"translation", "cstar_t_c"}});
  const Measurement before = sensor.measure(SERVOSIM_AT_CURRENT);
  host.current["object"] = scenes[1].wMo;
  const Measurement after = sensor.measure(SERVOSIM_AT_CURRENT);
  EXPECT_TRUE(matrices_near(after.s, before.s, 0.0));
}

TEST(Pose3dPlugin, BadParametersAreRefusedWithAMessage) {
  FakeSensorHost host;
  host.set_scene(Pose::Identity(), Pose::Identity(), Pose::Identity());
  expect_refused(plugin(), host,
                 {{{{"object", "object"}, {"translation", "x"}},
                   "parameter 'translation' of plugin 'pose3d': expected one of: c_t_o, cstar_t_c, o_t_c, none, got 'x'"},
                  {{{"object", "object"}, {"rotation", "thetau"}},
                   "parameter 'rotation' of plugin 'pose3d': expected one of: cstar_R_c, c_R_cstar, none, got 'thetau'"},
                  {{{"object", "object"}, {"translation", "none"}, {"rotation", "none"}},
                   "pose3d: parameters 'translation' and 'rotation' are both 'none': nothing to measure"},
                  {{{"translation", "c_t_o"}}, "missing required parameter 'object'"},
                  {{{"object", "nowhere"}}, "pose3d: parameter 'object': no frame 'nowhere'"},
                  {{{"object", ""}}, "pose3d: parameter 'object': expected a frame name, got ''"},
                  {{{"object", "object"}, {"scale", "2"}}, "unknown parameter 'scale'"}});
}

}  // namespace
}  // namespace servosim::test
