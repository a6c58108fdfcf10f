// scenes/moments_normalized.yaml: s = (xn, yn, an, alpha, qx, qy) of the
// pentagon (Tahri & Chaumette, "Point-based and region-based image moments
// for visual servoing of planar objects", IEEE T-RO 2005), C = L+ at the
// current s [6.82]-[6.83]. Whole runs through the Simulation; each test
// measures on the trajectory what the decoupling predicts: (xn, yn, an) is
// the target's centroid in the camera frame when the target is parallel to
// the image (L translation block -I3), so it, and the image centroid, move on
// straight lines; the camera itself moves on a straight line when it does not
// have to turn. The bounds are the measured values with a margin; each test
// prints what it measured.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "servosim/host/model.hpp"
#include "servosim/host/simulation.hpp"
#include "servosim/math/se3.hpp"
#include "servo_run.hpp"
#include "servosim/scene/scene_loader.hpp"

namespace servosim {
namespace {

const std::string kScene = std::string(SERVOSIM_SOURCE_DIR) + "/scenes/moments_normalized.yaml";

using test::run_scene;
using test::ServoRun;

// How far a path is from the straight line through its ends.
struct Straightness {
  double chord;      // |end - start|
  double deviation;  // largest distance from the line
  double length;     // of the polyline
};

Straightness straightness(const std::vector<Vector3>& path) {
  const Vector3 a = path.front(), b = path.back();
  const Vector3 u = (b - a).normalized();
  Straightness s{(b - a).norm(), 0.0, 0.0};
  for (std::size_t i = 0; i < path.size(); ++i) {
    const Vector3 d = path[i] - a;
    s.deviation = std::max(s.deviation, (d - d.dot(u) * u).norm());
    if (i > 0) s.length += (path[i] - path[i - 1]).norm();
  }
  return s;
}

std::vector<Vector3> columns(const ServoRun& r, const char* x, const char* y, const char* z) {
  const auto& log = r.result.log;
  std::vector<Vector3> out;
  for (std::size_t i = 0; i < log.num_rows(); ++i) out.emplace_back(log.at(i, x), log.at(i, y), log.at(i, z));
  return out;
}

std::vector<Vector3> camera_path(const ServoRun& r) {
  std::vector<Vector3> out;
  for (const Pose& wMc : r.wMc) out.push_back(wMc.translation());
  return out;
}

// The pentagon's area centroid (object frame = world frame in this scene),
// by the shoelace formula.
Vector3 pentagon_centroid() {
  const double P[5][2] = {{-0.12, -0.08}, {0.1, -0.1}, {0.14, 0.09}, {-0.06, 0.11}, {-0.14, 0.03}};
  double a = 0.0, cx = 0.0, cy = 0.0;
  for (int i = 0; i < 5; ++i) {
    const double* p = P[i];
    const double* q = P[(i + 1) % 5];
    const double cross = p[0] * q[1] - q[0] * p[1];
    a += 0.5 * cross;
    cx += (p[0] + q[0]) * cross;
    cy += (p[1] + q[1]) * cross;
  }
  return {cx / (6.0 * a), cy / (6.0 * a), 0.0};
}

// The target's centroid in the camera frame along the run, cMw wXg.
std::vector<Vector3> centroid_in_camera(const ServoRun& r) {
  std::vector<Vector3> out;
  for (const Pose& wMc : r.wMc) out.push_back(inverse(wMc) * pentagon_centroid());
  return out;
}

// The scene with the features (and nothing else) replaced.
scene::Scene with_features(scene::Scene scene, const std::vector<std::string>& features) {
  bool found = false;
  for (scene::PluginParam& p : scene.sensors.front().params)
    if (p.key == "features") {
      p.items = features;
      p.value = "[";
      for (std::size_t i = 0; i < features.size(); ++i) p.value += (i ? ", " : "") + features[i];
      p.value += "]";
      found = true;
    }
  EXPECT_TRUE(found);
  return scene;
}

// The scene started from the desired pose moved by a translation only:
// cMo = (0.15, -0.1, 1.0) m, no rotation (the standard task's translation).
scene::Scene translation_only(scene::Scene scene) {
  scene::Camera& cam = scene.cameras.front();
  EXPECT_TRUE(cam.wMc_desired.linear().isIdentity(1e-15));
  EXPECT_TRUE(cam.wMc_desired.translation().isApprox(Vector3(0.0, 0.0, -0.75), 1e-15));  // the target at the origin
  Pose cMo = Pose::Identity();
  cMo.translation() = Vector3(0.15, -0.1, 1.0);
  cam.wMc_initial = inverse(cMo);
  return scene;
}

const std::vector<std::string> kClassic = {"a", "xg", "yg", "alpha", "qx", "qy"};

TEST(MomentsNormalized, ConvergesToTheDesiredPose) {
  const ServoRun r = run_scene(scene::load_scene(kScene));
  const auto& s = r.result.summary;
  ASSERT_TRUE(s.converged) << s.reason << ": " << s.message;
  std::printf("[ info ] %ld iterations, |e| = %.3g, pose error %.3g m, %.3g deg\n", static_cast<long>(s.iterations),
              s.final_error_norm,
              s.final_translation_error_m, s.final_rotation_error_deg);
  EXPECT_EQ(s.reason, "converged");
  EXPECT_LT(s.final_error_norm, r.scene.stop.error_norm);
  EXPECT_LT(s.final_translation_error_m, 1e-6);
  EXPECT_LT(s.final_rotation_error_deg, 1e-4);
  EXPECT_LT(s.iterations, 1000);
}

// With the exact square L and C = L+, e_dot = -lambda e: |e| decays as
// exp(-lambda t), per iteration by 1 - lambda dt (first order in dt):
// measured within 3.3e-4 on every iteration; bound 0.1 %.
TEST(MomentsNormalized, ErrorDecaysExponentially) {
  const ServoRun r = run_scene(scene::load_scene(kScene));
  ASSERT_TRUE(r.result.summary.converged) << r.result.summary.reason;
  const double expected = 1.0 - r.scene.controller.gain.constant * r.scene.timing.control_period;
  const std::vector<double> e = r.result.log.column("error_norm");
  double worst = 0.0;
  for (std::size_t i = 0; i + 1 < e.size(); ++i) worst = std::max(worst, std::abs(e[i + 1] / e[i] - expected));
  std::printf("[ info ] largest |e_k+1 / e_k - (1 - lambda dt)| = %.3g\n", worst);
  EXPECT_LT(worst, 1e-3 * expected);
}

// (xn, yn, an) moves on a straight line in feature space (its error keeps its
// direction), and so does the image centroid (xg, yg) = (xn / an, yn / an),
// the central projection of that line: measured 0.13 % and 0.24 % of the
// chord (the O(dt) bend of holding the twist over a period); bound 0.5 %.
TEST(MomentsNormalized, NormalisedCentroidAndImageCentroidMoveOnStraightLines) {
  const ServoRun r = run_scene(scene::load_scene(kScene));
  ASSERT_TRUE(r.result.summary.converged) << r.result.summary.reason;
  const std::vector<Vector3> n = columns(r, "s_m_xn", "s_m_yn", "s_m_an");
  std::vector<Vector3> image;
  for (const Vector3& p : n) image.emplace_back(p.x() / p.z(), p.y() / p.z(), 0.0);
  const Straightness sn = straightness(n), si = straightness(image);
  std::printf("[ info ] (xn, yn, an): deviation / chord = %.3g; image centroid: %.3g (chord %.3g)\n",
              sn.deviation / sn.chord, si.deviation / si.chord, si.chord);
  ASSERT_GT(si.chord, 0.1);
  EXPECT_LT(sn.deviation / sn.chord, 5e-3);
  EXPECT_LT(si.deviation / si.chord, 5e-3);
}

// The target's centroid, in the camera frame, moves on a nearly straight
// line: (xn, yn, an) is that point while the target is parallel to the image
// (at the end; 14 deg of tilt at the start: measured |(xn, yn, an) - cXg|
// <= 1.75 cm). Measured deviation 2.45 % of the chord; with (a, xg, yg) in
// place of (xn, yn, an) (same alpha, qx, qy, same C), 3.95 %.
TEST(MomentsNormalized, TargetCentroidMovesNearlyStraightInTheCameraFrame) {
  const scene::Scene scene = scene::load_scene(kScene);
  const ServoRun r = run_scene(scene);
  const ServoRun classic = run_scene(with_features(scene, kClassic));
  ASSERT_TRUE(r.result.summary.converged) << r.result.summary.reason;
  ASSERT_TRUE(classic.result.summary.converged) << classic.result.summary.reason;
  const std::vector<Vector3> cXg = centroid_in_camera(r);
  const std::vector<Vector3> n = columns(r, "s_m_xn", "s_m_yn", "s_m_an");
  double gap = 0.0;
  for (std::size_t i = 0; i < n.size(); ++i) gap = std::max(gap, (n[i] - cXg[i]).norm());
  EXPECT_LT(gap, 0.025);
  EXPECT_LT((n.back() - cXg[n.size() - 1]).norm(), 1e-6);
  const Straightness s = straightness(cXg), sc = straightness(centroid_in_camera(classic));
  std::printf("[ info ] centroid in the camera frame: deviation / chord = %.3g (with a, xg, yg: %.3g); "
              "max |(xn, yn, an) - cXg| = %.3g m\n",
              s.deviation / s.chord, sc.deviation / sc.chord, gap);
  EXPECT_LT(s.deviation / s.chord, 0.035);
  EXPECT_LT(s.deviation, 0.75 * sc.deviation);
}

// The camera's own path: it turns by 52 deg while it translates, and the
// decoupling is in its (turning) frame, so its path in the world is not a
// straight line: measured 9.1 cm off the 35 cm chord, 1.20 times its length.
// Bounded here (1.25) so that a regression shows.
TEST(MomentsNormalized, CameraPathOfTheStandardTask) {
  const ServoRun r = run_scene(scene::load_scene(kScene));
  ASSERT_TRUE(r.result.summary.converged) << r.result.summary.reason;
  const Straightness s = straightness(camera_path(r));
  std::printf("[ info ] camera: deviation %.3g m, chord %.3g m, length / chord = %.4g\n", s.deviation, s.chord,
              s.length / s.chord);
  EXPECT_LT(s.length / s.chord, 1.25);
}

// Without a rotation to make (the standard translation only), the target
// stays parallel to the image, xn, yn, an are exactly its centroid in the
// camera frame and alpha, qx, qy stay at s*: v = lambda (s_n - s_n*), and the
// camera moves on a straight line (measured deviation 2.9e-14 m, rounding;
// bound 1e-9 m). With (a, xg, yg) instead it does not (a ~ 1/Z^2, xg = X/Z:
// measured 4.6 mm off the 31 cm chord; bound > 2 mm).
TEST(MomentsNormalized, TranslationOnlyGivesAStraightCameraPath) {
  const scene::Scene scene = translation_only(scene::load_scene(kScene));
  const ServoRun r = run_scene(scene);
  const ServoRun classic = run_scene(with_features(scene, kClassic));
  ASSERT_TRUE(r.result.summary.converged) << r.result.summary.reason;
  ASSERT_TRUE(classic.result.summary.converged) << classic.result.summary.reason;
  const Straightness s = straightness(camera_path(r)), sc = straightness(camera_path(classic));
  std::printf("[ info ] translation only: camera deviation %.3g m over %.3g m (with a, xg, yg: %.3g m), "
              "%ld iterations\n",
              s.deviation, s.chord, sc.deviation, static_cast<long>(r.result.summary.iterations));
  EXPECT_LT(s.deviation, 1e-9);
  EXPECT_GT(sc.deviation, 2e-3);
  EXPECT_LT(r.result.summary.final_translation_error_m, 1e-6);
}

}  // namespace
}  // namespace servosim
