// What the camera sensors share in `rendered` mode (docs/design.md,
// "Rendering"): their features are measured from the pixels of the camera's
// rendered image (ABI 2.3 camera_image), not from the target's exact
// geometry, as a real camera would give them.
//
// The dots of a points target are found by threshold and connected
// components, with sub-pixel darkness-weighted centroids (vision::find_dots),
// and matched one to one to the model's points (vision::match_dots):
//  - the first time (and for s*, measured once): near the exact projection of
//    the target's points, as an operator clicks on each dot when a servo
//    starts (ViSP's initClick);
//  - then by continuity: near where each dot was last measured.
// A dot that is occluded, merged with another or cut by the image border has
// no match within the gate, or a match whose area differs by more than 25 %
// from the dot's area in the last image (a dot being hidden, or a dark
// sliver of an occluding body's edge taken for it; the servo's own motion
// changes it by a few per cent an image): its point is reported invalid, never
// guessed (its last position stays the prediction, should it come back).
//
// The measured pixel is converted to normalized coordinates with the
// controller's model intrinsics (and the model's distortion, when it has
// one), so calibration errors act as they would on a robot. Noise, from the
// instance's seed (so from the scene's): Gaussian pixel noise and a blur on
// the image, and a Gaussian jitter on each centroid.
#pragma once

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "servosim/render/distortion.hpp"  // header-only: the Brown model the renderer uses
#include "ideal_camera.hpp"
#include "servosim/sdk.hpp"
#include "servosim/vs/feature.hpp"
#include "vision.hpp"

// The parameters of rendered mode, for a plugin's parameter list.
#define SERVOSIM_RENDERED_MODE_PARAMS                                                                                 \
  SERVOSIM_PARAM_CHOICE("mode", "ideal", "ideal|rendered",                                                            \
                        "ideal: the exact geometry; rendered: measured from the camera's rendered pixels"),          \
      SERVOSIM_PARAM_NUMBER("threshold", "-1", "rendered: grey level under which a pixel is a mark's (< 0: automatic)") \
          .below(256.0),                                                                                              \
      SERVOSIM_PARAM_NUMBER("gate", "15", "rendered: largest motion of a dot between two images, pixels").above(0.0), \
      SERVOSIM_PARAM_NUMBER("min_dot_area", "4", "rendered: smallest dot, pixels").min(1.0),                         \
      SERVOSIM_PARAM_NUMBER("pixel_noise", "0", "rendered: Gaussian noise on every pixel, grey levels (sigma)")       \
          .min(0.0),                                                                                                  \
      SERVOSIM_PARAM_NUMBER("blur", "0", "rendered: Gaussian blur of the image, pixels (sigma)").min(0.0),           \
      SERVOSIM_PARAM_NUMBER("centroid_noise", "0", "rendered: Gaussian jitter of each dot's centroid, pixels (sigma)") \
          .min(0.0)

namespace servosim::sensors {

struct RenderedOptions {
  bool rendered = false;
  double threshold = -1.0;
  double gate_px = 15.0;
  double min_dot_area = 4.0;
  vision::ImageNoise noise;
  double centroid_sigma = 0.0;

  explicit RenderedOptions(const sdk::Context& ctx)
      : rendered(ctx.string("mode") == "rendered"),
        threshold(ctx.number("threshold")),
        gate_px(ctx.number("gate")),
        min_dot_area(ctx.number("min_dot_area")),
        noise{ctx.number("pixel_noise"), ctx.number("blur")},
        centroid_sigma(ctx.number("centroid_noise")) {}
  bool noisy() const { return noise.pixel_sigma > 0.0 || noise.blur_sigma > 0.0; }
};

// A camera's colour image as the vision functions see it, with the noise
// applied (`storage` keeps the noisy copy).
inline vision::ColourView colour_view(const sdk::CameraImage& image, const RenderedOptions& options,
                                      std::uint64_t seed, std::vector<std::uint8_t>& storage) {
  vision::ColourView view{image.width, image.height, image.colour_stride, image.colour};
  if (!options.noisy()) return view;
  storage = vision::noisy_copy(view, options.noise, seed);
  if (storage.empty()) throw std::runtime_error("the image noise could not be applied");
  return vision::ColourView{image.width, image.height, 3 * static_cast<std::size_t>(image.width), storage.data()};
}

// The model camera's reading of a pixel of the true image: normalized
// coordinates through the model intrinsics, undistorted by the model's
// distortion [6.17].
inline Eigen::Vector2d pixel_to_model(const Eigen::Vector2d& px, const sdk::CameraModel& model) {
  const Eigen::Vector2d xd((px.x() - model.cx) / model.fx, (px.y() - model.cy) / model.fy);
  return render::undistort(xd, model.distortion);
}

// Where the true camera sees a camera-frame point, pixels (distorted as the
// true camera is); nullopt behind the camera.
inline std::optional<Eigen::Vector2d> true_pixel(const Vector3& cX, const sdk::CameraModel& truth) {
  if (!(cX.z() > 0.0)) return std::nullopt;
  const Eigen::Vector2d x = render::distort(Eigen::Vector2d(cX.x() / cX.z(), cX.y() / cX.z()), truth.distortion);
  return Eigen::Vector2d(truth.cx + truth.fx * x.x(), truth.cy + truth.fy * x.y());
}

// Least squares 1/Z = A x + B y + C [6.25] over samples (x, y, 1/Z); nothing
// for fewer than 3 samples or samples (nearly) on one line.
class PlaneFit {
 public:
  void add(const Eigen::Vector2d& x, double inverse_depth) {
    const Eigen::Vector3d v(x.x(), x.y(), 1.0);
    M_ += v * v.transpose();
    b_ += inverse_depth * v;
    ++n_;
  }
  std::optional<InverseDepthPlane> solve() const {
    if (n_ < 3) return std::nullopt;
    // The spread of (x, y) about its mean: both directions needed.
    const double n = static_cast<double>(n_);
    const Eigen::Vector2d mean = M_.block<2, 1>(0, 2) / n;
    const Eigen::Matrix2d spread = M_.topLeftCorner<2, 2>() / n - mean * mean.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(spread);
    if (!(eig.eigenvalues()(0) > 1e-12 * std::max(1e-12, eig.eigenvalues()(1)) && eig.eigenvalues()(0) > 1e-14))
      return std::nullopt;
    const Eigen::Vector3d abc = M_.ldlt().solve(b_);
    if (!abc.allFinite()) return std::nullopt;
    return InverseDepthPlane{abc(0), abc(1), abc(2)};
  }

 private:
  Eigen::Matrix3d M_ = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b_ = Eigen::Vector3d::Zero();
  long n_ = 0;
};

// Tracks a points target's dots in the rendered images, for s and for s*.
class DotTracker {
 public:
  struct Measurement {
    std::vector<std::optional<Eigen::Vector2d>> pixels;  // true image pixels, nullopt: not seen
    std::vector<double> depth;                           // Z at each dot from the depth image, m (NaN: none)
  };

  DotTracker(const sdk::Context& ctx, const IdealCamera& camera, const RenderedOptions& options)
      : ctx_(ctx), camera_(camera), options_(options), rng_(ctx.seed() ^ 0x9e3779b97f4a7c15ull) {}

  // The dots of `geometry` in the image at request.at.
  Measurement measure(const sdk::Request& request, const sdk::TargetGeometry& geometry) {
    const sdk::CameraImage image = ctx_.camera_image({}, request.at);
    std::vector<std::uint8_t> noisy;
    const vision::ColourView view = colour_view(image, options_, rng_(), noisy);
    std::vector<Eigen::Vector2d>& last = last_[request.for_s_star ? 1 : 0];
    const std::size_t n = geometry.points.size();
    const bool first = last.size() != n || request.for_s_star;
    // The automatic threshold is found in the first image (a histogram of
    // the whole image: ~2 ms) and kept: the marks and their surface keep
    // their grey levels.
    double& threshold = thresholds_[request.for_s_star ? 1 : 0];
    if (first || options_.threshold >= 0.0)
      threshold = options_.threshold >= 0.0 ? options_.threshold : vision::dark_threshold(view);
    vision::DotOptions dots_options;
    dots_options.threshold = threshold;
    dots_options.min_area = options_.min_dot_area;
    const std::vector<vision::Dot> dots = vision::find_dots(view, dots_options);

    std::vector<Eigen::Vector2d> predicted(n);
    double gate = options_.gate_px;
    if (first) {  // the operator's click: at the exact projection
      const Pose cMo = camera_.cMf(geometry.body, request.at);
      for (std::size_t i = 0; i < n; ++i) {
        const auto px = true_pixel(cMo * geometry.points[i], camera_.true_model());
        predicted[i] = px ? *px : Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
      }
    } else {
      predicted = last;
    }
    // Never more than half the distance between two predicted dots: a dot is
    // not taken for its neighbour.
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j) gate = std::min(gate, 0.5 * (predicted[i] - predicted[j]).norm());
    Measurement m;
    m.pixels = vision::match_dots(predicted, dots, gate);
    std::vector<double>& areas = areas_[request.for_s_star ? 1 : 0];
    if (areas.size() != n || request.for_s_star) areas.assign(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      if (!m.pixels[i]) continue;
      double area = 0.0;
      for (const vision::Dot& d : dots)
        if (d.centroid == *m.pixels[i]) area = d.area;
      if (areas[i] > 0.0 && !(area > 0.8 * areas[i] && area < 1.25 * areas[i])) {
        m.pixels[i].reset();  // not the dot it was
        continue;
      }
      areas[i] = area;
    }
    m.depth.assign(n, std::numeric_limits<double>::quiet_NaN());
    std::normal_distribution<double> jitter(0.0, 1.0);
    last = predicted;  // a dot not seen keeps its prediction: where it was last seen
    for (std::size_t i = 0; i < n; ++i) {
      if (!m.pixels[i]) continue;
      if (options_.centroid_sigma > 0.0)
        *m.pixels[i] += options_.centroid_sigma * Eigen::Vector2d(jitter(rng_), jitter(rng_));
      last[i] = *m.pixels[i];
      const int u = static_cast<int>(std::lround(m.pixels[i]->x())), v = static_cast<int>(std::lround(m.pixels[i]->y()));
      if (u >= 0 && v >= 0 && u < image.width && v < image.height) {
        const float Z = image.depth_at(u, v);
        if (std::isfinite(Z)) m.depth[i] = Z;
      }
    }
    return m;
  }

 private:
  const sdk::Context& ctx_;
  const IdealCamera& camera_;
  RenderedOptions options_;
  std::mt19937_64 rng_;
  std::vector<Eigen::Vector2d> last_[2];  // each dot's last known place, for s and for s*
  std::vector<double> areas_[2];          // each dot's last area, pixels (0: not seen yet)
  double thresholds_[2] = {-1.0, -1.0};   // the grey threshold found in the first image
};

}  // namespace servosim::sensors
