// Rendered mode against ideal mode, through the host: camera_lines,
// camera_moments and camera_sphere measuring their features from the camera's
// rendered pixels (engine/host's scene view, the camera_image service) in the
// scenes of scenes/, compared with the exact geometry at the initial and
// desired configurations, and the rendered closed loops run to convergence.
// Skipped where EGL cannot start (no renderer on the machine).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "egl_skip.hpp"
#include "scene_params.hpp"
#include "servosim/host/camera_images.hpp"
#include "servosim/host/model.hpp"
#include "servosim/host/simulation.hpp"
#include "servosim/render/renderer.hpp"
#include "servosim/scene/scene_loader.hpp"

namespace servosim {
namespace {

const std::string kScenes = std::string(SERVOSIM_SOURCE_DIR) + "/scenes/";

scene::Scene rendered(scene::Scene scene) {
  test::set_sensor_param(scene, "mode", "rendered");
  return scene;
}

// s at the initial configuration (the first iteration's) and s*.
struct Features {
  VectorX s, s_star;
};

Features measure(const scene::Scene& scene) {
  const loader::PluginRegistry registry = host::registry_for(scene);
  host::Simulation sim(scene, registry);
  sim.step();  // the stacked s* is filled by the first iteration's measurement
  const Features f{sim.s(), sim.s_star()};
  // SERVOSIM_DUMP_IMAGES=dir: the images the run rendered, as PPM, to look at.
  if (const char* dir = std::getenv("SERVOSIM_DUMP_IMAGES")) {
    for (const auto at : {host::Configuration::Current, host::Configuration::Desired}) {
      const render::Frame& frame = sim.camera_images().frame(0, at);
      const std::string path = std::string(dir) + "/" + scene.name +
                               (at == host::Configuration::Current ? "_current.ppm" : "_desired.ppm");
      if (std::FILE* out = std::fopen(path.c_str(), "wb")) {
        std::fprintf(out, "P6\n%d %d\n255\n", frame.colour.width, frame.colour.height);
        std::fwrite(frame.colour.pixels.data(), 1, frame.colour.pixels.size(), out);
        std::fclose(out);
      }
    }
  }
  return f;
}

// The rendered run: a higher gain than the scene's and a bounded number of
// iterations, so that the suite stays fast (a rendered iteration renders one
// image).
host::RunResult run_rendered(scene::Scene scene, double gain, long iterations) {
  scene = rendered(scene);
  scene.controller.gain.constant = gain;
  scene.stop.max_iterations = iterations;
  scene.stop.error_norm = 1e-7;
  const loader::PluginRegistry registry = host::registry_for(scene);
  host::Simulation sim(scene, registry);
  return sim.run();
}

void report(const char* what, const host::RunResult& r) {
  std::printf("%s, rendered: %s after %lld iterations, final |e| %.2e, pose error %.2e m, %.3f deg\n", what,
              r.summary.reason.c_str(), static_cast<long long>(r.summary.iterations), r.summary.final_error_norm,
              r.summary.final_translation_error_m, r.summary.final_rotation_error_deg);
  if (std::getenv("SERVOSIM_RENDERED_TRACE")) {  // =1: |e| every 10 iterations, to see the floor
    const std::vector<double> e = r.log.column("error_norm");
    for (std::size_t i = 0; i < e.size(); i += 10) std::printf("  %zu: |e| %.3e\n", i, e[i]);
  }
}

// Each row of `rendered` within tolerance[row] of `ideal`.
void expect_agree(const VectorX& ideal, const VectorX& measured, const VectorX& tolerance, const std::string& what) {
  ASSERT_EQ(ideal.size(), measured.size()) << what;
  for (Eigen::Index r = 0; r < ideal.size(); ++r)
    EXPECT_NEAR(measured(r), ideal(r), tolerance(r)) << what << ", row " << r;
  std::printf("%s: |rendered - ideal| per row:", what.c_str());
  for (Eigen::Index r = 0; r < ideal.size(); ++r) std::printf(" %.2e", std::abs(measured(r) - ideal(r)));
  std::printf("\n");
}

// --- camera_lines -------------------------------------------------------------

// rho within 1e-3 and theta within 1e-3 rad at both configurations. The
// strips are painted on the 1 mm plate's faces, 0.5 mm off the segments:
// rho differs by about rho * 0.5e-3 / Z (0.9e-4 for the edges of the square
// at the desired pose).
TEST(RenderedFeatures, LinesAgreeWithIdeal) {
  SERVOSIM_SKIP_WITHOUT_RENDERER();
  const scene::Scene scene = scene::load_scene(kScenes + "lines_ibvs.yaml");
  const Features ideal = measure(scene), measured = measure(rendered(scene));
  VectorX tolerance(8);
  tolerance << 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3;
  expect_agree(ideal.s, measured.s, tolerance, "lines, initial");
  expect_agree(ideal.s_star, measured.s_star, tolerance, "lines, desired");
}

TEST(RenderedFeatures, LinesConverge) {
  SERVOSIM_SKIP_WITHOUT_RENDERER();
  const host::RunResult r = run_rendered(scene::load_scene(kScenes + "lines_ibvs.yaml"), 2.0, 150);
  EXPECT_LT(r.summary.final_translation_error_m, 2e-3) << r.summary.reason << ": " << r.summary.message;
  EXPECT_LT(r.summary.final_rotation_error_deg, 0.2);
  report("lines", r);
}

// --- camera_moments -----------------------------------------------------------

// scenes/moments_ibvs.yaml: its pentagon lies at z = 0, inside the 1 mm
// plate, and is painted on both of its faces (0.5 mm off the model's plane).
scene::Scene moments_scene() { return scene::load_scene(kScenes + "moments_ibvs.yaml"); }

// s = (a, xg, yg, alpha, mu30, mu21): a within 0.5 %, xg, yg within 2e-4
// (the pentagon is painted on the plate's face, 0.5 mm off the model's
// plane: ~1e-4 at the initial tilt, measured 1.1e-4), alpha within 2e-3 rad, mu30, mu21 within 2 % of their size. alpha is the
// most sensitive: the pentagon's image is nearly round (mu20 ~ mu02, mu11 ~
// 0 at the desired pose), so a pixel's coverage moves it most; measured
// 5e-4 (initial) and 3e-4 to 1e-3 (desired) rad, depending on the
// renderer's sampling.
TEST(RenderedFeatures, MomentsAgreeWithIdeal) {
  SERVOSIM_SKIP_WITHOUT_RENDERER();
  const scene::Scene scene = moments_scene();
  const Features ideal = measure(scene), measured = measure(rendered(scene));
  for (const auto& [s, what] : {std::pair{&Features::s, "moments, initial"}, {&Features::s_star, "moments, desired"}}) {
    const VectorX& i = ideal.*s;
    VectorX tolerance(6);
    tolerance << 5e-3 * i(0), 2e-4, 2e-4, 2e-3, 2e-2 * std::abs(i(4)), 2e-2 * std::abs(i(5));
    expect_agree(i, measured.*s, tolerance, what);
  }
}

// The rendered moments jitter at the last pixels' coverage (|e| ~ 1e-4 once
// converged, alpha of a nearly round pentagon being the most sensitive):
// the pose wanders within ~1.5 mm of the desired one from the 120th
// iteration on and settles under 0.5 mm by the 200th.
TEST(RenderedFeatures, MomentsConverge) {
  SERVOSIM_SKIP_WITHOUT_RENDERER();
  const host::RunResult r = run_rendered(moments_scene(), 2.0, 200);
  EXPECT_LT(r.summary.final_translation_error_m, 2e-3) << r.summary.reason << ": " << r.summary.message;
  EXPECT_LT(r.summary.final_rotation_error_deg, 0.2);
  report("moments", r);
}

// --- camera_sphere ------------------------------------------------------------

// scenes/sphere_ibvs.yaml: the ball is the target's sphere, drawn dark.
scene::Scene sphere_scene() { return scene::load_scene(kScenes + "sphere_ibvs.yaml"); }

// s = (a, xg, yg): a within 0.5 %, xg, yg within 1e-4.
TEST(RenderedFeatures, SphereAgreesWithIdeal) {
  SERVOSIM_SKIP_WITHOUT_RENDERER();
  const scene::Scene scene = sphere_scene();
  const Features ideal = measure(scene), measured = measure(rendered(scene));
  for (const auto& [s, what] : {std::pair{&Features::s, "sphere, initial"}, {&Features::s_star, "sphere, desired"}}) {
    const VectorX& i = ideal.*s;
    VectorX tolerance(3);
    tolerance << 5e-3 * i(0), 1e-4, 1e-4;
    expect_agree(i, measured.*s, tolerance, what);
  }
}

// The sphere's task leaves 3 dof free [6.89]: the run reaches s = s*, not the
// desired pose. Checked: the final |e|.
TEST(RenderedFeatures, SphereConverges) {
  SERVOSIM_SKIP_WITHOUT_RENDERER();
  const host::RunResult r = run_rendered(sphere_scene(), 2.0, 150);
  EXPECT_LT(r.summary.final_error_norm, 1e-5) << r.summary.reason << ": " << r.summary.message;
  report("sphere", r);
}

}  // namespace
}  // namespace servosim
