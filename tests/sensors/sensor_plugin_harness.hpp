// Drives a built sensor plugin through its C ABI only, as the host does,
// with the installed test kit (servosim/testkit.hpp): dlopen the .so, call
// its entry point, create() an instance over a fake servosim_host whose frame
// poses and cameras the test chooses, then measure() into host-owned buffers.
// Nothing of the SDK's C++ layer is used on this side, so the tests see
// exactly what a host sees.
#pragma once

#include <gtest/gtest.h>

#include <map>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "finite_difference.hpp"
#include "servosim/math/se3.hpp"
#include "servosim/math/types.hpp"
#include "servosim/plugin_abi.h"
#include "servosim/testkit.hpp"

namespace servosim::test {

// A configuration of the fake world: object, current and desired camera.
struct ViewingScene {
  Pose wMo, wMc, wMcd;
};

// The installed test kit's fake host (servosim/testkit.hpp) with the one
// camera "camera" (the sensor's own frame) and the one object "object" these
// tests use: `truth` and `model` are that camera's intrinsics.
class FakeSensorHost : public testkit::FakeHost {
 public:
  FakeSensorHost()
      : truth(true_cameras["camera"] = sdk::CameraModel{500.0, 500.0, 640.0, 480.0, 1280, 960}),
        model(model_cameras["camera"] = truth) {}

  // The object at wMo (it stays there at the desired configuration), the
  // camera at wMc now and at wMcd at the desired configuration.
  void set_scene(const Pose& wMo, const Pose& wMc, const Pose& wMcd) {
    place(object, wMo);
    current[own_frame] = wMc;
    desired[own_frame] = wMcd;
  }
  void set_scene(const ViewingScene& scene) { set_scene(scene.wMo, scene.wMc, scene.wMcd); }

  // A target's tagged geometry, its points in the frame `body`.
  void set_target(const std::string& name, int32_t kind, const std::vector<Vector3>& points, double radius = 0.0,
                  const std::string& body = "object") {
    testkit::FakeHost::set_target(name, kind, points, radius, body);
  }

  std::string object = "object";
  sdk::CameraModel& truth;  // true_cameras["camera"]
  sdk::CameraModel& model;  // model_cameras["camera"]
};

#ifdef SERVOSIM_TEST_PLUGIN
// The plugin this test executable is built for (servosim_sensor_test() in CMakeLists.txt).
inline const servosim_plugin& plugin() { return testkit::load_plugin(SERVOSIM_TEST_PLUGIN); }
#endif

using Params = testkit::Params;
using CreateResult = testkit::CreateResult;
using Measurement = testkit::Measurement;

// One plugin instance (the kit's), measured the way these tests ask:
// measure(at[, want_L_true]); at the desired configuration it measures s*.
class SensorInstance : public testkit::SensorUnderTest {
 public:
  using testkit::SensorUnderTest::SensorUnderTest;
  Measurement measure(int32_t at, bool want_L_true = true) const {
    return testkit::SensorUnderTest::measure(at, at == SERVOSIM_AT_DESIRED, want_L_true);
  }
};

// Central differences of s under motions of the (fake) camera along each twist
// generator, wMc <- wMc exp(+-h xi_k): the numerical twin of L,
// from the test kit (the same code as `servosim check --jacobian`).
inline MatrixX camera_motion_interaction(const SensorInstance& sensor, FakeSensorHost& host, double h) {
  return testkit::finite_difference_L(sensor, host, h);
}

// matrices_near row by row, each row's tolerance relative to its own size:
// |analytic - numeric| <= rel * max |analytic row| in every row (for features
// of very different magnitudes, e.g. moments of several orders).
inline ::testing::AssertionResult rows_near(const MatrixX& analytic, const MatrixX& numeric, double rel) {
  if (analytic.rows() != numeric.rows() || analytic.cols() != numeric.cols())
    return matrices_near(analytic, numeric, 0.0);
  for (Eigen::Index r = 0; r < analytic.rows(); ++r) {
    const double scale = analytic.row(r).cwiseAbs().maxCoeff();
    const double err = (analytic.row(r) - numeric.row(r)).cwiseAbs().maxCoeff();
    if (!(err <= rel * scale) || !analytic.row(r).allFinite())
      return ::testing::AssertionFailure() << "row " << r << ": max |analytic - numeric| = " << err << " > " << rel
                                           << " * " << scale << "\nanalytic:\n"
                                           << analytic << "\nnumeric:\n"
                                           << numeric;
  }
  return ::testing::AssertionSuccess();
}

// The pose t, R (aMb with its origin at t in a).
inline Pose pose_at(const Vector3& t, const Matrix3& R = Matrix3::Identity()) {
  Pose M = Pose::Identity();
  M.linear() = R;
  M.translation() = t;
  return M;
}

// A rotation by `angle` about z: for a camera, a roll about its optical axis.
inline Pose roll_about_z(double angle) {
  return pose_at(Vector3::Zero(), Eigen::AngleAxisd(angle, Vector3::UnitZ()).toRotationMatrix());
}

// How many of viewing_scenes() are random, before those at or next to the desired pose.
inline constexpr int kRandomScenes = 25;

// `count` random scenes from a fixed seed: the object anywhere in the world,
// both cameras looking at it (test::random_viewing_pose: depth 0.6-1.5 m,
// tilt <= 0.5 rad), the current one also rolled about its optical axis by up
// to 2 rad, so that theta of c*Rc stays below 3 rad < pi. Then four scenes
// with the current camera at, or within a tiny rotation of, the desired one
// (theta = 0, 1e-9, 1e-5, 5e-3: the series branches of thetaU and L_omega).
inline std::vector<ViewingScene> viewing_scenes(unsigned stream, int count = kRandomScenes) {
  auto rng = seeded_rng(stream);
  std::uniform_real_distribution<double> t(-1.0, 1.0), a(-2.0, 2.0);
  std::vector<ViewingScene> out;
  for (int i = 0; i < count; ++i) {
    ViewingScene s;
    s.wMo = Pose::Identity();
    s.wMo.linear() = random_rotation(rng);
    s.wMo.translation() = Vector3(t(rng), t(rng), t(rng));
    const Pose cdMo = random_viewing_pose(rng);
    const Pose cMo = roll_about_z(a(rng)) * random_viewing_pose(rng);
    s.wMcd = s.wMo * inverse(cdMo);
    s.wMc = s.wMo * inverse(cMo);
    out.push_back(s);
  }
  for (double theta : {0.0, 1e-9, 1e-5, 5e-3}) {
    ViewingScene s;
    s.wMo = Pose::Identity();
    s.wMo.translation() = Vector3(t(rng), t(rng), t(rng));
    s.wMcd = s.wMo * inverse(random_viewing_pose(rng));
    Pose cdMc = Pose::Identity();
    cdMc.linear() = Eigen::AngleAxisd(theta, Vector3(0.2, -0.4, 0.9).normalized()).toRotationMatrix();
    cdMc.translation() = Vector3(0.02, -0.03, 0.05);
    s.wMc = s.wMcd * cdMc;
    out.push_back(s);
  }
  return out;
}

// thetaU of a rotation through Eigen's AngleAxis: independent of servosim's
// theta_u_from_rotation. theta in [0, pi].
inline Vector3 reference_theta_u(const Matrix3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

// ------------------------------------------------------------ shared checks
// What several plugins' tests check in the same way. Each test passes its own
// tolerances; the checks are finite differences of s and the ABI's contract.

// The step of the central differences of every sensor test: with |s|, |L| of
// O(1), truncation O(h^2) = 1e-12, rounding O(1e-16 / h) = 1e-10.
inline constexpr double kH = 1e-6;

// The model intrinsics of the tests where the model must differ from the truth.
inline const sdk::CameraModel kWrongModel{550.0, 470.0, 600.0, 500.0, 1280, 960};
inline const sdk::CameraModel kOtherModel{520.0, 490.0, 630.0, 470.0, 1280, 960};

// The normalized image point a sensor measures of the camera-frame point X:
// the true camera's pixel read back through the model intrinsics.
inline Eigen::Vector2d measured_image(const FakeSensorHost& host, const Vector3& X) {
  const double u = host.truth.cx + host.truth.fx * X.x() / X.z();
  const double v = host.truth.cy + host.truth.fy * X.y() / X.z();
  return {(u - host.model.cx) / host.model.fx, (v - host.model.cy) / host.model.fy};
}

// The true camera's ray (z = 1) through the measured image point x: measured_image undone.
inline Vector3 true_ray(const FakeSensorHost& host, const Eigen::Vector2d& x) {
  return {(host.model.cx + host.model.fx * x.x() - host.truth.cx) / host.truth.fx,
          (host.model.cy + host.model.fy * x.y() - host.truth.cy) / host.truth.fy, 1.0};
}

// A comparison at a tolerance: matrices_near (absolute) or rows_near (each row relative to its size).
struct Near {
  ::testing::AssertionResult (*near)(const MatrixX&, const MatrixX&, double);
  double tol;
  ::testing::AssertionResult operator()(const MatrixX& a, const MatrixX& b) const { return near(a, b, tol); }
};

inline ::testing::AssertionResult contains(const std::string& error, const std::string& wanted) {
  if (error.find(wanted) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "error: '" << error << "'\nwanted: '" << wanted << "'";
}

// A parameter the descriptor declares: its name and, where given, its default
// (kRequired: none) and type.
inline constexpr const char* kRequired = nullptr;
struct DeclaredParam {
  const char* name;
  std::optional<const char*> default_value = std::nullopt;
  std::optional<int32_t> type = std::nullopt;
};

// A camera sensor's own parameters followed by those of rendered mode
// (SERVOSIM_RENDERED_MODE_PARAMS, sensors/common/rendered_points.hpp).
inline std::vector<DeclaredParam> with_rendered_mode(std::vector<DeclaredParam> own) {
  for (const DeclaredParam& p : std::vector<DeclaredParam>{{"mode", "ideal", SERVOSIM_PARAM_CHOICE},
                                                           {"threshold", "-1", SERVOSIM_PARAM_NUMBER},
                                                           {"gate", "15", SERVOSIM_PARAM_NUMBER},
                                                           {"min_dot_area", "4", SERVOSIM_PARAM_NUMBER},
                                                           {"pixel_noise", "0", SERVOSIM_PARAM_NUMBER},
                                                           {"blur", "0", SERVOSIM_PARAM_NUMBER},
                                                           {"centroid_noise", "0", SERVOSIM_PARAM_NUMBER}})
    own.push_back(p);
  return own;
}

inline void expect_descriptor(const servosim_plugin& p, const char* name, const std::vector<DeclaredParam>& params) {
  EXPECT_STREQ(p.name, name);
  EXPECT_EQ(p.kind, SERVOSIM_KIND_SENSOR);
  ASSERT_EQ(p.param_count, static_cast<int32_t>(params.size()));
  for (std::size_t i = 0; i < params.size(); ++i) {
    SCOPED_TRACE("parameter " + std::to_string(i));
    EXPECT_STREQ(p.params[i].name, params[i].name);
    if (params[i].default_value) {
      EXPECT_STREQ(p.params[i].default_value, *params[i].default_value);
    }
    if (params[i].type) {
      EXPECT_EQ(p.params[i].type, *params[i].type);
    }
  }
}

// Parameters create() must refuse: SERVOSIM_BAD_PARAMETER and an error containing `message`.
struct BadCase {
  Params params;
  std::string message;
};

inline void expect_refused(const servosim_plugin& plugin, const FakeSensorHost& host,
                           const std::vector<BadCase>& cases) {
  for (const BadCase& bad : cases) {
    const CreateResult r = SensorInstance::try_create(plugin, host, bad.params);
    EXPECT_EQ(r.status, SERVOSIM_BAD_PARAMETER) << r.error;
    EXPECT_TRUE(contains(r.error, bad.message));
  }
}

// A loss of view: SERVOSIM_FEATURE_LOST and an error containing `message`.
inline void expect_lost(const Measurement& m, const std::string& message) {
  EXPECT_EQ(m.status, SERVOSIM_FEATURE_LOST) << m.error;
  EXPECT_TRUE(contains(m.error, message));
}

// A sensor on a fake host of its own: the test's targets (add_targets, may
// be null), model intrinsics `model` (null: the truth), created with the host
// at `first`.
struct HostedSensor {
  HostedSensor(const servosim_plugin& plugin, const Params& params, void (*add_targets)(FakeSensorHost&),
               const ViewingScene& first, const sdk::CameraModel* model = nullptr)
      : sensor(plugin, prepared(host, add_targets, first, model), params) {}

  FakeSensorHost host;
  SensorInstance sensor;

 private:
  static const FakeSensorHost& prepared(FakeSensorHost& host, void (*add_targets)(FakeSensorHost&),
                                        const ViewingScene& first, const sdk::CameraModel* model) {
    if (add_targets) add_targets(host);
    if (model) host.model = *model;
    host.set_scene(first);
    return host;
  }
};

// Each scene in turn with the host set to it, traced "<label>scene <i>": check(i, scene).
template <typename Check>
void for_each_scene(FakeSensorHost& host, const std::vector<ViewingScene>& scenes, const std::string& label,
                    Check&& check) {
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    SCOPED_TRACE(label + "scene " + std::to_string(i));
    host.set_scene(scenes[i]);
    check(i, scenes[i]);
  }
}

// s at the current and s* at the desired camera of every scene, all rows
// valid, against the test's own computation: value_near(host, scene, s, wMc)
// with wMc the camera s was measured at. Once with the true model, where
// L_true == L_hat too (to `exact`), once with kWrongModel.
template <typename ValueNear>
void expect_values_match(const servosim_plugin& plugin, const Params& params, void (*add_targets)(FakeSensorHost&),
                         const std::vector<ViewingScene>& scenes, const std::string& label, ValueNear&& value_near,
                         Near exact) {
  for (bool wrong_model : {false, true}) {
    HostedSensor hs(plugin, params, add_targets, scenes[0], wrong_model ? &kWrongModel : nullptr);
    for_each_scene(hs.host, scenes, label + (wrong_model ? "wrong model, " : ""),
                   [&](std::size_t, const ViewingScene& sc) {
                     const Measurement now = hs.sensor.measure(SERVOSIM_AT_CURRENT);
                     ASSERT_EQ(now.status, SERVOSIM_OK) << now.error;
                     EXPECT_TRUE(now.all_valid());
                     EXPECT_TRUE(value_near(hs.host, sc, now.s, sc.wMc));
                     const Measurement star = hs.sensor.measure(SERVOSIM_AT_DESIRED);
                     ASSERT_EQ(star.status, SERVOSIM_OK) << star.error;
                     EXPECT_TRUE(value_near(hs.host, sc, star.s, sc.wMcd));
                     if (!wrong_model) {
                       EXPECT_TRUE(exact(now.L_true, now.L_hat));
                     }
                   });
  }
}

// What expect_matches_camera_motion checks besides L_hat.
struct FdOptions {
  bool L_true = true;      // L_true against the differences too
  bool all_valid = false;  // every row valid
};

// L_hat (and L_true) at the host's configuration against the central
// differences of s under motions of the camera, step h (camera_motion_interaction).
inline void expect_matches_camera_motion(const SensorInstance& sensor, FakeSensorHost& host, Near fd, double h,
                                         FdOptions options = {}) {
  const Measurement now = sensor.measure(SERVOSIM_AT_CURRENT);
  ASSERT_EQ(now.status, SERVOSIM_OK) << now.error;
  if (options.all_valid) {
    ASSERT_TRUE(now.all_valid());
  }
  const MatrixX L_fd = camera_motion_interaction(sensor, host, h);
  EXPECT_TRUE(fd(now.L_hat, L_fd));
  if (options.L_true) {
    EXPECT_TRUE(fd(now.L_true, L_fd));
  }
}

inline void expect_matches_camera_motion(HostedSensor& hs, const std::vector<ViewingScene>& scenes,
                                         const std::string& label, Near fd, double h, FdOptions options = {}) {
  for_each_scene(hs.host, scenes, label, [&](std::size_t, const ViewingScene&) {
    expect_matches_camera_motion(hs.sensor, hs.host, fd, h, options);
  });
}

// Under model intrinsics != truth (the caller's): L_true is still the
// derivative of the measured s; L_hat, the model's estimate, is not (not
// within 1e-3 in fd's measure).
inline void expect_only_true_matrix_is_the_derivative(HostedSensor& hs, const std::vector<ViewingScene>& scenes,
                                                      const std::string& label, Near fd, double h) {
  for_each_scene(hs.host, scenes, label, [&](std::size_t, const ViewingScene&) {
    const Measurement now = hs.sensor.measure(SERVOSIM_AT_CURRENT);
    ASSERT_EQ(now.status, SERVOSIM_OK) << now.error;
    const MatrixX L_fd = camera_motion_interaction(hs.sensor, hs.host, h);
    EXPECT_TRUE(fd(now.L_true, L_fd));
    EXPECT_FALSE(fd.near(now.L_hat, L_fd, 1e-3));
  });
}

// s*, L* of measure(desired) against measure(current) with the host's camera
// moved to the desired pose wMcd (the host "learning" s*): s_near(s, s*),
// L_near(L, L*); L_true* too where with_true.
template <typename SNear>
void expect_desired_equals_learned(const SensorInstance& sensor, FakeSensorHost& host, const Pose& wMcd,
                                   SNear&& s_near, Near L_near, bool with_true = false) {
  const Measurement computed = sensor.measure(SERVOSIM_AT_DESIRED);
  host.current[host.own_frame] = wMcd;
  const Measurement learned = sensor.measure(SERVOSIM_AT_CURRENT);
  ASSERT_EQ(computed.status, SERVOSIM_OK) << computed.error;
  ASSERT_EQ(learned.status, SERVOSIM_OK) << learned.error;
  EXPECT_TRUE(s_near(learned.s, computed.s));
  EXPECT_TRUE(L_near(learned.L_hat, computed.L_hat));
  if (with_true) {
    EXPECT_TRUE(L_near(learned.L_true, computed.L_true));
  }
}

template <typename SNear>
void expect_desired_equals_learned(HostedSensor& hs, const std::vector<ViewingScene>& scenes, const std::string& label,
                                   SNear&& s_near, Near L_near) {
  for_each_scene(hs.host, scenes, label, [&](std::size_t, const ViewingScene& sc) {
    expect_desired_equals_learned(hs.sensor, hs.host, sc.wMcd, s_near, L_near);
  });
}

// L* is the derivative of s at the desired pose wMcd (where the host's camera is moved).
inline void expect_desired_matrix_is_the_derivative_there(const SensorInstance& sensor, FakeSensorHost& host,
                                                          const Pose& wMcd, Near fd, double h) {
  const Measurement star = sensor.measure(SERVOSIM_AT_DESIRED);
  ASSERT_EQ(star.status, SERVOSIM_OK) << star.error;
  host.current[host.own_frame] = wMcd;
  EXPECT_TRUE(fd(star.L_hat, camera_motion_interaction(sensor, host, h)));
}

// depth = desired (`desired`) against depth = current (`current`, on the same
// host): away from the desired pose (the random scenes) L_hat differs, not
// within 1e-6 in fd's measure (the desired geometry is not the current one);
// at the desired pose L* is the derivative of s.
inline void expect_desired_depth_is_the_derivative_at_the_desired_pose(HostedSensor& desired,
                                                                      const SensorInstance& current,
                                                                      const std::vector<ViewingScene>& scenes,
                                                                      const std::string& label, Near fd, double h) {
  for_each_scene(desired.host, scenes, label, [&](std::size_t i, const ViewingScene& sc) {
    if (i < kRandomScenes) {
      EXPECT_FALSE(fd.near(desired.sensor.measure(SERVOSIM_AT_CURRENT).L_hat,
                           current.measure(SERVOSIM_AT_CURRENT).L_hat, 1e-6));
    }
    expect_desired_matrix_is_the_derivative_there(desired.sensor, desired.host, sc.wMcd, fd, h);
  });
}

// depth = constant where that depth is exact: L_hat with the parameters
// `exact` against the differences; with `wrong` (another depth_value) L_hat
// is not that L_hat (not within 1e-3 in fd's measure).
inline void expect_constant_depth_is_exact(const servosim_plugin& plugin, FakeSensorHost& host, const Params& exact,
                                           const Params& wrong, Near fd, double h) {
  const SensorInstance sensor(plugin, host, exact);
  const Measurement now = sensor.measure(SERVOSIM_AT_CURRENT);
  ASSERT_EQ(now.status, SERVOSIM_OK) << now.error;
  EXPECT_TRUE(fd(now.L_hat, camera_motion_interaction(sensor, host, h)));
  const SensorInstance other(plugin, host, wrong);
  EXPECT_FALSE(fd.near(other.measure(SERVOSIM_AT_CURRENT).L_hat, now.L_hat, 1e-3));
}

// The camera rolled about its optical axis from wMcd by phi = -3.1, -3.0, ..., 3.1
// (traced "<label>roll <phi>"): check(phi, now), `now` measured there.
template <typename Check>
void for_each_roll(const SensorInstance& sensor, FakeSensorHost& host, const Pose& wMcd, const std::string& label,
                   Check&& check) {
  for (double phi = -3.1; phi <= 3.1; phi += 0.1) {
    SCOPED_TRACE(label + "roll " + std::to_string(phi));
    host.current[host.own_frame] = wMcd * roll_about_z(phi);
    const Measurement now = sensor.measure(SERVOSIM_AT_CURRENT);
    ASSERT_EQ(now.status, SERVOSIM_OK) << now.error;
    check(phi, now);
  }
}

}  // namespace servosim::test
