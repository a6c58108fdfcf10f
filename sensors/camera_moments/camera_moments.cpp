// camera_moments: image moments of a planar target (chapter section 6.2.4.3),
// in normalized coordinates:
//  - a `polygon` target: the exact moments of the region bounded by the image
//    of its vertices (the image of a planar polygon is the polygon of the
//    projected vertices), L [6.34], [6.36], [6.38], [6.40];
//  - a `points` target: discrete moments m_ij = sum_k x_k^i y_k^j, L from the
//    points' [6.16] (image_moments.hpp); their area is a = mu20 + mu02
//    (Tahri & Chaumette, "Point-based and region-based image moments for
//    visual servoing of planar objects", IEEE T-RO 2005), not N.
// s = the selected ones of (a, xg, yg, alpha, xn, yn, an, qx, qy) (param
// `features`),
// then the moments of param `moments`, each m_ij [6.33] or mu_ij [6.37]
// written "m20", "mu11" (single digits i, j, 1 <= i + j <= 7; mu00, m00,
// mu10 = mu01 = 0 are refused). alpha [6.39] has period pi; of its
// representatives alpha + k pi, s reports the one in
// (alpha* - pi/2, alpha* + pi/2], alpha* that of the desired image, so s - s*
// has no jump.
//
// Normalised features (Tahri & Chaumette 2005): an = Z* sqrt(a*/a),
// xn = an xg, yn = an yg, L by the chain rule (normalized_area_centroid).
// a* is the area a of the desired image. Z* is the depth, at the desired
// pose, of the target's plane along the ray through the desired image's
// centroid (xg*, yg*): 1/Z* = A* xg* + B* yg* + C* [6.25] with (A*, B*, C*)
// the target plane seen from the desired pose. The paper's Z* is "the desired
// depth" of a plane parallel to the image, where every depth of the plane is
// the same; this one is defined for any desired view, is the 1/Zg of [6.34]
// at the desired pose (positive wherever L is defined), does not depend on
// where the target's frame has its origin, and makes (xn*, yn*, an*) the
// camera-frame point of the plane seen at the desired centroid (for a
// parallel desired plane: the image centroid's 3-D point). The measured
// desired centroid is read back through the model intrinsics to its true
// ray, so Z* is the true depth there whatever the model. Z* and a* come from
// the desired configuration (sdk::At::Desired) at each measurement, whatever
// `depth` is: they define s, not L-hat's plane. A wrong Z* only scales xn,
// yn, an, s* and their L together.
//
// qx, qy: Re q, Im q, q = c30 conj(c21)^3 / |c21|^4 of the centred complex
// moments of third order (Moments::third_order_invariants): invariant to
// the image's translations, rotation and scaling, so for a target parallel
// to the image they move with wx, wy only (Tahri & Chaumette 2005's way of
// completing xn, yn, an, alpha).
//
// Depth. Every L needs the target plane 1/Z = A x + B y + C [6.25], from the
// target's plane n . X = d (fitted once, in the body frame): `depth`
//   current:  the plane at the measured configuration (true);
//   desired:  the plane at the desired pose (with the current moments);
//   constant: the fronto-parallel plane Z = depth_value.
//
// Model errors. The image is the world's true camera read back through the
// controller's intrinsics: x_m = kx x + bx, y_m = ky y + by. s and L-hat use
// the moments of the measured image and the plane mapped into measured
// coordinates ((A, B, C) K^-1: each image point keeps its true depth).
// L_true, the exact derivative of the measured s, is the chain rule of that
// affine map over the true moments: a_m = kx ky a, mu_ij,m = kx^(i+1) ky^(j+1)
// mu_ij (region; kx^i ky^j discrete), m_ij,m = sum of binomial terms of m_kl;
// the discrete area a_m = kx^2 mu20 + ky^2 mu02; xn, yn, an by the same chain
// rule as L-hat, over (a_m, xg_m, yg_m) and their exact L; qx, qy likewise
// over the measured mu_3j and their exact L.
//
// Loss: a vertex (or point) behind the camera or outside the image, a
// degenerate image (zero area), an undefined orientation (mu20 == mu02 and
// mu11 == 0, e.g. a square seen face-on), undefined qx, qy (c21 = 0) throw
// SERVOSIM_FEATURE_LOST.
//
// mode: rendered (rendered_points.hpp): the moments of the camera's rendered
// image, in the model's normalized coordinates.
//  - polygon: the raw moments m_ij of the target's dark region (the largest
//    dark region, vision::region_moments with coverage weights), computed
//    directly with the model's fx, fy, cx, cy (the pixel moments map affinely
//    to the model's coordinates; the model's distortion is not undone: the
//    moments of a distorted region are not those of a polygon's image). The
//    features and their L come from those raw moments (Moments::of_region:
//    [6.34], [6.36], [6.38], [6.40] as in ideal mode).
//  - points: the dots of the image (DotTracker: their centroids, through
//    pixel_to_model), their discrete moments as in ideal mode.
// Depth `current`: the plane 1/Z = A x + B y + C [6.25] fitted by least
// squares to the depth image, over the pixels of the polygon's mark
// (segmentation id) or at the dots; `desired`: the same fit in the image of
// s*; `constant` as in ideal mode. alpha's reference alpha*, and a*, Z* of
// xn, yn, an, are those of the image of s* (Z* from its fitted plane at its
// measured centroid). A region touching the border, too small, not found, a
// dot not seen, or a plane that cannot be fitted: every row invalid (never
// guessed); a row whose own feature is undefined (alpha of a round image,
// qx, qy with c21 = 0): that row invalid. No L_true.

#include <algorithm>
#include <cctype>
#include <cmath>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "angles.hpp"
#include "ideal_camera.hpp"
#include "rendered_points.hpp"
#include "sensor_params.hpp"
#include "servosim/math/linalg.hpp"
#include "servosim/vs/image_moments.hpp"

namespace servosim::sensors {
namespace {

double binomial(int n, int k) {
  double c = 1.0;
  for (int i = 1; i <= k; ++i) c = c * (n - k + i) / i;
  return c;
}

enum class RowKind { Area, Xg, Yg, Alpha, Xn, Yn, An, Qx, Qy, Raw, Centred };

struct Row {
  RowKind kind;
  int i = 0, j = 0;
  std::string name;
  bool normalised() const { return kind == RowKind::Xn || kind == RowKind::Yn || kind == RowKind::An; }
  // Order of the moments its L needs; the area of points, mu20 + mu02, is of order 2.
  int order(bool region) const {
    switch (kind) {
      case RowKind::Xg:
      case RowKind::Yg: return 2;
      case RowKind::Area:
      case RowKind::Xn:
      case RowKind::Yn:
      case RowKind::An: return region ? 2 : 3;
      case RowKind::Alpha: return 3;
      case RowKind::Qx:
      case RowKind::Qy: return 4;
      default: return i + j + 1;
    }
  }
};

Row parse_feature(const std::string& text) {
  if (text == "a") return {RowKind::Area, 0, 0, text};
  if (text == "xg") return {RowKind::Xg, 0, 0, text};
  if (text == "yg") return {RowKind::Yg, 0, 0, text};
  if (text == "alpha") return {RowKind::Alpha, 0, 0, text};
  if (text == "xn") return {RowKind::Xn, 0, 0, text};
  if (text == "yn") return {RowKind::Yn, 0, 0, text};
  if (text == "an") return {RowKind::An, 0, 0, text};
  if (text == "qx") return {RowKind::Qx, 0, 0, text};
  if (text == "qy") return {RowKind::Qy, 0, 0, text};
  throw std::invalid_argument(
      "camera_moments: parameter 'features': expected a list of a, xg, yg, alpha, xn, yn, an, qx, qy, got '" + text +
      "'");
}

Row parse_moment(const std::string& text) {
  const bool centred = text.rfind("mu", 0) == 0;
  const std::string digits = text.empty() ? std::string() : text.substr(centred ? 2 : 1);
  const auto bad = [&](const std::string& why) {
    return std::invalid_argument("camera_moments: parameter 'moments': '" + text + "' " + why);
  };
  if (text.empty() || text[0] != 'm' || digits.size() != 2 || !std::isdigit(static_cast<unsigned char>(digits[0])) ||
      !std::isdigit(static_cast<unsigned char>(digits[1])))
    throw bad("is not a moment: expected m<i><j> or mu<i><j> with digits i, j (e.g. m20, mu11)");
  const int i = digits[0] - '0', j = digits[1] - '0';
  if (i + j > Moments::kMaxOrder - 1)
    throw bad("has order " + std::to_string(i + j) + "; its interaction matrix needs moments of order i + j + 1 <= " +
              std::to_string(Moments::kMaxOrder) + ", so i + j <= " + std::to_string(Moments::kMaxOrder - 1));
  if (i + j == 0) throw bad("is the area: use 'a' in parameter 'features'");
  if (centred && i + j == 1) throw bad("is identically 0 (a centred moment of order 1)");
  return {centred ? RowKind::Centred : RowKind::Raw, i, j, text};
}

class CameraMoments : public sdk::Sensor {
 public:
  explicit CameraMoments(const sdk::Context& ctx)
      : ctx_(ctx),
        camera_(ctx),
        map_(camera_.model_map()),
        target_(ctx.string("target")),
        geometry_(read_target_geometry(ctx, "camera_moments", target_)),
        depth_(depth_choice(ctx)),
        depth_value_(ctx.number("depth_value")),
        options_(ctx),
        tracker_(ctx, camera_, options_),
        rng_(ctx.seed() ^ 0x9e3779b97f4a7c15ull) {
    const std::string who = "camera_moments: target '" + target_ + "'";
    if (geometry_.kind != sdk::GeometryKind::Polygon && geometry_.kind != sdk::GeometryKind::Points)
      throw std::invalid_argument(who + " is a " + geometry_kind_name(geometry_.kind) +
                                  " target; expected polygon (a planar region) or points (discrete moments)");
    region_ = geometry_.kind == sdk::GeometryKind::Polygon;
    if (geometry_.points.size() < 3)
      throw std::invalid_argument(who + " has " + std::to_string(geometry_.points.size()) +
                                  " vertices or points; expected at least 3");
    fit_plane(who);

    std::set<std::string> seen;
    const auto add = [&](Row row, const char* param) {
      if (!seen.insert(row.name).second)
        throw std::invalid_argument("camera_moments: parameter '" + std::string(param) + "': '" + row.name +
                                    "' is given twice");
      order_ = std::max(order_, row.order(region_));
      normalised_ = normalised_ || row.normalised();
      rows_.push_back(std::move(row));
    };
    for (const std::string& f : ctx.strings("features")) add(parse_feature(f), "features");
    for (const std::string& m : ctx.strings("moments")) add(parse_moment(m), "moments");
    if (rows_.empty())
      throw std::invalid_argument("camera_moments: parameters 'features' and 'moments' are both empty: nothing to "
                                  "measure");
  }

  int dimension() const override { return static_cast<int>(rows_.size()); }
  std::string feature_name(int row) const override { return rows_[static_cast<std::size_t>(row)].name; }
  double feature_period(int row) const override {
    return rows_[static_cast<std::size_t>(row)].kind == RowKind::Alpha ? kPi : 0.0;
  }

  // With both xg and yg among the rows, (xg, yg) is an image point, the
  // region's centroid: drawn in the image trajectories and the run's frames.
  sdk::FeatureInfo feature_info(int row) const override {
    const RowKind kind = rows_[static_cast<std::size_t>(row)].kind;
    bool xg = false, yg = false;
    for (const Row& r : rows_) {
      xg = xg || r.kind == RowKind::Xg;
      yg = yg || r.kind == RowKind::Yg;
    }
    sdk::FeatureInfo info = sdk::Sensor::feature_info(row);
    if (xg && yg && kind == RowKind::Xg) return sdk::image_x(feature_name(row), 0);
    if (xg && yg && kind == RowKind::Yg) return sdk::image_y(feature_name(row), 0);
    return info;
  }

  void measure(const sdk::Request& request, sdk::SensorOutput& out) override {
    if (options_.rendered) return measure_rendered(request, out);
    const sdk::At at = request.at;
    try {
      measure_rows(at, out);
    } catch (const std::invalid_argument& e) {
      throw sdk::Error(SERVOSIM_FEATURE_LOST, "camera_moments: target '" + target_ + "': " + e.what());
    }
  }

 private:
  // What one rendered image gives: the moments (region or discrete) and the
  // plane fitted to its depth.
  struct RenderedImage {
    std::optional<Moments> region;
    std::optional<Moments> points;
    std::optional<InverseDepthPlane> plane;
    bool measured() const { return region || points; }
  };

  RenderedImage measure_image(const sdk::Request& request) {
    RenderedImage im;
    const sdk::CameraModel& model = camera_.model_camera();
    PlaneFit fit;
    if (region_) {
      const sdk::CameraImage image = ctx_.camera_image({}, request.at);
      std::vector<std::uint8_t> noisy;
      const vision::ColourView view = colour_view(image, options_, rng_(), noisy);
      const std::optional<std::vector<double>> m =
          vision::region_moments(view, order_, model.fx, model.fy, model.cx, model.cy, options_.threshold);
      if (!m) return im;  // not found, too small or touching the border
      try {
        im.region = Moments::of_region(*m, order_);
      } catch (const std::invalid_argument&) {
        return im;
      }
      // The depth image over the polygon's mark.
      const std::uint32_t id = geometry_.segmentation_id;
      if (id != 0 && image.segmentation != nullptr && image.depth != nullptr)
        for (int v = 0; v < image.height; ++v)
          for (int u = 0; u < image.width; ++u) {
            if (image.id_at(u, v) != id) continue;
            const float Z = image.depth_at(u, v);
            if (std::isfinite(Z) && Z > 0.0f) fit.add(pixel_to_model(Eigen::Vector2d(u, v), model), 1.0 / Z);
          }
    } else {
      const DotTracker::Measurement dots = tracker_.measure(request, geometry_);
      std::vector<Eigen::Vector2d> x;
      for (std::size_t k = 0; k < dots.pixels.size(); ++k) {
        if (!dots.pixels[k]) return im;  // a point not seen: no moments of the points
        x.push_back(pixel_to_model(*dots.pixels[k], model));
        if (dots.depth[k] > 0.0) fit.add(x.back(), 1.0 / dots.depth[k]);
      }
      try {
        im.points = Moments::of_points(x, order_);
      } catch (const std::invalid_argument&) {
        return im;
      }
    }
    im.plane = fit.solve();
    return im;
  }

  // The image of s*: measured with s*, or now when s is measured first.
  const RenderedImage& desired_image() {
    if (!desired_) {
      sdk::Request request;
      request.at = sdk::At::Desired;
      request.for_s_star = true;
      desired_ = measure_image(request);
    }
    return *desired_;
  }

  void measure_rendered(const sdk::Request& request, sdk::SensorOutput& out) {
    const int n = static_cast<int>(rows_.size());
    const auto all_invalid = [&] {
      for (int r = 0; r < n; ++r) out.set_valid(r, false);
    };
    RenderedImage im = measure_image(request);
    if (request.for_s_star) desired_ = im;
    if (!im.measured()) return all_invalid();
    const RenderedImage& desired = request.for_s_star ? *desired_ : desired_image();
    std::optional<InverseDepthPlane> plane = InverseDepthPlane::fronto_parallel(depth_value_);
    if (depth_ == DepthChoice::Current) plane = im.plane;
    if (depth_ == DepthChoice::Desired) plane = desired.plane;
    if (!plane) return all_invalid();
    if (im.region)
      rendered_rows(*im.region, *plane, request.for_s_star, desired, desired.region ? &*desired.region : nullptr, out);
    else
      rendered_rows(*im.points, *plane, request.for_s_star, desired, desired.points ? &*desired.points : nullptr, out);
  }

  // The rows of s and L-hat from moments `mom` on `plane`; Md: the desired
  // image's moments (alpha*, a*, Z*), or null.
  void rendered_rows(const Moments& mom, const InverseDepthPlane& plane, bool star, const RenderedImage& desired,
                     const Moments* Md, sdk::SensorOutput& out) const {
    std::optional<double> alpha_star;
    std::optional<NormalisationReference> ref;
    if (Md != nullptr) {
      try {
        alpha_star = Md->orientation();
      } catch (const std::invalid_argument&) {
      }
      if (desired.plane) {
        const double inverse_Z = desired.plane->inverse_depth(Md->xg(), Md->yg());
        try {
          if (inverse_Z > 0.0) ref = NormalisationReference{1.0 / inverse_Z, Md->area()};
        } catch (const std::invalid_argument&) {
        }
      }
    }
    std::optional<Feature<2>> invariants;
    std::optional<Feature<3>> normalised;
    for (std::size_t r = 0; r < rows_.size(); ++r) {
      const Row& row = rows_[r];
      const int ri = static_cast<int>(r);
      try {
        switch (row.kind) {
          case RowKind::Area:
            out.s(ri) = mom.area();
            out.L_hat.row(ri) = mom.interaction_area(plane);  // [6.34]
            break;
          case RowKind::Xg:
          case RowKind::Yg: {
            const int k = row.kind == RowKind::Xg ? 0 : 1;
            out.s(ri) = k == 0 ? mom.xg() : mom.yg();
            out.L_hat.row(ri) = mom.interaction_centroid(plane).row(k);  // [6.34]
            break;
          }
          case RowKind::Xn:
          case RowKind::Yn:
          case RowKind::An: {
            if (!ref) throw std::invalid_argument("no Z*, a* from the desired image");
            const int k = row.kind == RowKind::Xn ? 0 : row.kind == RowKind::Yn ? 1 : 2;
            if (!normalised) normalised = mom.normalized_feature(ref->Z_star, ref->a_star, plane);
            out.s(ri) = normalised->s(k);
            out.L_hat.row(ri) = normalised->L.row(k);
            break;
          }
          case RowKind::Qx:
          case RowKind::Qy: {
            const int k = row.kind == RowKind::Qx ? 0 : 1;
            if (!invariants) invariants = mom.third_order_invariants(plane);
            out.s(ri) = invariants->s(k);
            out.L_hat.row(ri) = invariants->L.row(k);
            break;
          }
          case RowKind::Alpha: {
            double alpha = mom.orientation();  // [6.39]
            if (!star && alpha_star) alpha = near_angle(alpha, *alpha_star, kPi);
            out.s(ri) = alpha;
            out.L_hat.row(ri) = mom.interaction_orientation(plane);  // [6.40]
            break;
          }
          case RowKind::Raw:
            out.s(ri) = mom.m(row.i, row.j);
            out.L_hat.row(ri) = mom.interaction_m(row.i, row.j, plane);  // [6.36]
            break;
          case RowKind::Centred:
            out.s(ri) = mom.mu(row.i, row.j);
            out.L_hat.row(ri) = mom.interaction_mu(row.i, row.j, plane);  // [6.38]
            break;
        }
      } catch (const std::invalid_argument&) {
        out.set_valid(ri, false);
      }
    }
  }

  // The plane of best fit of the vertices (or points), body frame; refuses
  // collinear or non-coplanar geometry (L assumes one plane).
  void fit_plane(const std::string& who) {
    const Eigen::Index n = static_cast<Eigen::Index>(geometry_.points.size());
    centre_ = Vector3::Zero();
    for (const Vector3& p : geometry_.points) centre_ += p;
    centre_ /= static_cast<double>(n);
    Eigen::MatrixXd centred(n, 3);
    double extent = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      centred.row(i) = (geometry_.points[static_cast<std::size_t>(i)] - centre_).transpose();
      extent = std::max(extent, centred.row(i).norm());
    }
    const SvdFactors svd = svd_factors(centred);  // compiled once, in engine/math
    if (!(svd.sigma[1] > 1e-9 * svd.sigma[0]))
      throw std::invalid_argument(who + ": its vertices or points are all on one line; expected a planar figure");
    normal_ = svd.V.col(2);
    for (Eigen::Index i = 0; i < n; ++i) {
      const double off = std::abs(centred.row(i).dot(normal_.transpose()));
      if (off > 1e-6 * extent)
        throw std::invalid_argument(who + ": vertex or point " + std::to_string(i) + " is " + std::to_string(off) +
                                    " m off the plane of the others; expected a planar figure");
    }
  }

  // 1/Z = A x + B y + C of the target plane seen from cMo, true coordinates.
  InverseDepthPlane true_plane(const Pose& cMo) const {
    const Vector3 n = cMo.linear() * normal_;
    const double d = n.dot(cMo * centre_);
    if (!(std::abs(d) > 1e-12))
      throw std::invalid_argument("the camera is in the target's plane (seen edge-on)");
    return InverseDepthPlane::from_plane(n, d);
  }

  Moments moments_of(const std::vector<Eigen::Vector2d>& image) const {
    return region_ ? Moments::of_polygon(image, order_) : Moments::of_points(image, order_);
  }

  // The moments of the desired image (measured coordinates), when every
  // point is in front of the desired camera and the image is not degenerate.
  std::optional<Moments> desired_moments() const {
    const Pose cdMo = camera_.cMf(geometry_.body, sdk::At::Desired);
    std::vector<Eigen::Vector2d> image;
    for (const Vector3& p : geometry_.points) {
      Eigen::Vector2d x_true, x;
      const Vector3 cX = cdMo * p;
      if (!(cX.z() > 0.0)) return std::nullopt;
      camera_.project(cX, x_true, x);
      image.push_back(x);
    }
    try {
      return moments_of(image);
    } catch (const std::invalid_argument&) {
      return std::nullopt;
    }
  }

  // alpha of the desired image (measured coordinates), when it is defined.
  std::optional<double> desired_orientation() const {
    const std::optional<Moments> Md = desired_moments();
    if (!Md) return std::nullopt;
    try {
      return Md->orientation();
    } catch (const std::invalid_argument&) {
      return std::nullopt;
    }
  }

  // Z* and a* of xn, yn, an (see the header): a* = a of the desired image,
  // 1/Z* = A* xg* + B* yg* + C* [6.25] with the desired plane in measured
  // coordinates (each measured point keeps its true depth).
  struct NormalisationReference {
    double Z_star, a_star;
  };
  NormalisationReference normalisation_reference() const {
    const std::optional<Moments> Md = desired_moments();
    if (!Md)
      throw std::invalid_argument("xn, yn, an need Z* and a* of the desired image, and the target is behind the "
                                  "camera or degenerate at the desired pose");
    const InverseDepthPlane plane = map_.plane(true_plane(camera_.cMf(geometry_.body, sdk::At::Desired)));
    const double inverse_Z = plane.inverse_depth(Md->xg(), Md->yg());
    if (!(inverse_Z > 0.0))
      throw std::invalid_argument("xn, yn, an need Z*, and the target's plane at the desired centroid is not in "
                                  "front of the desired camera (1/Z* = " + std::to_string(inverse_Z) + ")");
    return {1.0 / inverse_Z, Md->area()};
  }

  // L_true of the measured area a_m: kx ky L_a (region), kx^2 L_mu20 + ky^2 L_mu02 (points).
  RowVector6 area_true(const Moments& Mt, const InverseDepthPlane& plane) const {
    if (region_) return map_.kx * map_.ky * Mt.interaction_area(plane);
    return map_.kx * map_.kx * Mt.interaction_mu(2, 0, plane) + map_.ky * map_.ky * Mt.interaction_mu(0, 2, plane);
  }

  void measure_rows(sdk::At at, sdk::SensorOutput& out) const {
    const Pose cMo = camera_.cMf(geometry_.body, at);
    std::vector<Eigen::Vector2d> image, image_true;
    for (std::size_t k = 0; k < geometry_.points.size(); ++k) {
      Eigen::Vector2d x_true, x;
      if (!camera_.project(cMo * geometry_.points[k], x_true, x))
        throw sdk::Error(SERVOSIM_FEATURE_LOST, "camera_moments: target '" + target_ + "': " +
                                                    (region_ ? "vertex " : "point ") + std::to_string(k) +
                                                    " is behind the camera or outside the image");
      image.push_back(x);
      image_true.push_back(x_true);
    }
    const Moments M = moments_of(image);
    const InverseDepthPlane plane_true = true_plane(cMo);
    InverseDepthPlane plane = InverseDepthPlane::fronto_parallel(depth_value_);  // constant
    if (depth_ == DepthChoice::Current) plane = map_.plane(plane_true);
    if (depth_ == DepthChoice::Desired) plane = map_.plane(true_plane(camera_.cMf(geometry_.body, sdk::At::Desired)));
    const bool want_true = out.wants_L_true();
    const std::optional<Moments> Mt = want_true ? std::optional<Moments>(moments_of(image_true)) : std::nullopt;

    // xn, yn, an (Tahri & Chaumette 2005), from (a, xg, yg) and their L.
    Feature<3> normalised{}, normalised_true{};
    if (normalised_) {
      const NormalisationReference ref = normalisation_reference();
      normalised = M.normalized_feature(ref.Z_star, ref.a_star, plane);
      if (want_true) {
        Feature<3> measured;  // (a_m, xg_m, yg_m) with their exact L
        measured.s << M.area(), M.xg(), M.yg();
        measured.L.row(0) = area_true(*Mt, plane_true);
        const InteractionMatrix<2> L_g = Mt->interaction_centroid(plane_true);
        measured.L.row(1) = map_.kx * L_g.row(0);
        measured.L.row(2) = map_.ky * L_g.row(1);
        normalised_true = normalized_area_centroid(measured, ref.Z_star, ref.a_star);
      }
    }

    std::optional<Feature<2>> invariants, invariants_true;  // qx, qy
    for (std::size_t r = 0; r < rows_.size(); ++r) {
      const Row& row = rows_[r];
      const int ri = static_cast<int>(r);
      switch (row.kind) {
        case RowKind::Area: {
          out.s(ri) = M.area();                            // m00, or mu20 + mu02 of points
          out.L_hat.row(ri) = M.interaction_area(plane);  // [6.34]; L_mu20 + L_mu02 of points
          if (want_true) out.L_true().row(ri) = area_true(*Mt, plane_true);
          break;
        }
        case RowKind::Xg:
        case RowKind::Yg: {
          const int k = row.kind == RowKind::Xg ? 0 : 1;
          out.s(ri) = k == 0 ? M.xg() : M.yg();
          out.L_hat.row(ri) = M.interaction_centroid(plane).row(k);  // [6.34]
          if (want_true)
            out.L_true().row(ri) = (k == 0 ? map_.kx : map_.ky) * Mt->interaction_centroid(plane_true).row(k);
          break;
        }
        case RowKind::Xn:
        case RowKind::Yn:
        case RowKind::An: {
          const int k = row.kind == RowKind::Xn ? 0 : row.kind == RowKind::Yn ? 1 : 2;
          out.s(ri) = normalised.s(k);
          out.L_hat.row(ri) = normalised.L.row(k);
          if (want_true) out.L_true().row(ri) = normalised_true.L.row(k);
          break;
        }
        case RowKind::Qx:
        case RowKind::Qy: {
          const int k = row.kind == RowKind::Qx ? 0 : 1;
          if (!invariants) invariants = M.third_order_invariants(plane);
          out.s(ri) = invariants->s(k);
          out.L_hat.row(ri) = invariants->L.row(k);
          if (want_true) {
            if (!invariants_true) invariants_true = invariants_true_of(M, *Mt, plane_true);
            out.L_true().row(ri) = invariants_true->L.row(k);
          }
          break;
        }
        case RowKind::Alpha: {
          double alpha = M.orientation();  // [6.39]
          if (at == sdk::At::Current)
            if (const std::optional<double> ref = desired_orientation()) alpha = near_angle(alpha, *ref, kPi);
          out.s(ri) = alpha;
          out.L_hat.row(ri) = M.interaction_orientation(plane);  // [6.40]
          if (want_true) out.L_true().row(ri) = orientation_true(*Mt, plane_true);
          break;
        }
        case RowKind::Raw: {
          out.s(ri) = M.m(row.i, row.j);
          out.L_hat.row(ri) = M.interaction_m(row.i, row.j, plane);  // [6.36]
          if (want_true) out.L_true().row(ri) = raw_true(*Mt, row.i, row.j, plane_true);
          break;
        }
        case RowKind::Centred: {
          out.s(ri) = M.mu(row.i, row.j);
          out.L_hat.row(ri) = M.interaction_mu(row.i, row.j, plane);  // [6.38]
          if (want_true) {
            const int w = region_ ? 1 : 0;
            out.L_true().row(ri) = std::pow(map_.kx, row.i + w) * std::pow(map_.ky, row.j + w) *
                                 Mt->interaction_mu(row.i, row.j, plane_true);
          }
          break;
        }
      }
    }
  }

  // qx, qy of the measured image with their exact L: the measured mu_ij,m =
  // kx^(i+w) ky^(j+w) mu_ij (w = 1 region, 0 points) and their L through
  // the chain rule of third_order_invariants.
  Feature<2> invariants_true_of(const Moments& M, const Moments& Mt, const InverseDepthPlane& plane) const {
    const int w = region_ ? 1 : 0;
    const int ij[4][2] = {{3, 0}, {2, 1}, {1, 2}, {0, 3}};
    Eigen::Vector4d mu3;
    Eigen::Matrix<double, 4, 6> L_mu3;
    for (int r = 0; r < 4; ++r) {
      const int i = ij[r][0], j = ij[r][1];
      mu3(r) = M.mu(i, j);
      L_mu3.row(r) = std::pow(map_.kx, i + w) * std::pow(map_.ky, j + w) * Mt.interaction_mu(i, j, plane);
    }
    return third_order_invariants(mu3, L_mu3);
  }

  // d alpha_m, alpha_m = 1/2 atan2(Q, P), P = kx^2 mu20 - ky^2 mu02, Q = 2 kx ky mu11 (true mu_ij).
  RowVector6 orientation_true(const Moments& Mt, const InverseDepthPlane& plane) const {
    const double kx = map_.kx, ky = map_.ky;
    const double P = kx * kx * Mt.mu(2, 0) - ky * ky * Mt.mu(0, 2), Q = 2.0 * kx * ky * Mt.mu(1, 1);
    const RowVector6 dP = kx * kx * Mt.interaction_mu(2, 0, plane) - ky * ky * Mt.interaction_mu(0, 2, plane);
    const RowVector6 dQ = 2.0 * kx * ky * Mt.interaction_mu(1, 1, plane);
    return 0.5 * (P * dQ - Q * dP) / (P * P + Q * Q);
  }

  // m_ij,m = w sum_{k<=i, l<=j} C(i,k) C(j,l) kx^k bx^(i-k) ky^l by^(j-l) m_kl, w = kx ky (region) or 1.
  RowVector6 raw_true(const Moments& Mt, int i, int j, const InverseDepthPlane& plane) const {
    const double w = region_ ? map_.kx * map_.ky : 1.0;
    RowVector6 L = RowVector6::Zero();
    for (int k = 0; k <= i; ++k)
      for (int l = 0; l <= j; ++l) {
        const double c = binomial(i, k) * binomial(j, l) * std::pow(map_.kx, k) * std::pow(map_.bx, i - k) *
                         std::pow(map_.ky, l) * std::pow(map_.by, j - l);
        if (c != 0.0) L += c * Mt.interaction_m(k, l, plane);
      }
    return w * L;
  }

  const sdk::Context& ctx_;
  IdealCamera camera_;
  ModelMap map_;
  std::string target_;
  sdk::TargetGeometry geometry_;
  DepthChoice depth_;
  double depth_value_;
  RenderedOptions options_;
  DotTracker tracker_;                     // rendered, points: the dots
  std::mt19937_64 rng_;                    // rendered: the image noise's seeds
  std::optional<RenderedImage> desired_;   // rendered: the image of s*
  bool region_ = true;
  bool normalised_ = false;  // some of xn, yn, an selected: Z*, a* needed
  Vector3 centre_ = Vector3::Zero();  // the target plane, body frame: normal_ . (X - centre_) = 0
  Vector3 normal_ = Vector3::UnitZ();
  std::vector<Row> rows_;
  int order_ = 1;
};

}  // namespace
}  // namespace servosim::sensors

SERVOSIM_SENSOR_PLUGIN(servosim::sensors::CameraMoments, "camera_moments", "1.0",
                       "Image moments of a planar polygon (or discrete moments of points) with L [6.34]-[6.40], "
                       "and the normalised xn, yn, an of Tahri & Chaumette 2005",
                       SERVOSIM_PARAM_STRING("target", SERVOSIM_REQUIRED, "polygon or points target"),
                       SERVOSIM_PARAM_CHOICE("depth", "current", "current|desired|constant",
                                             "target plane in L-hat: current (true), desired (at the desired pose), "
                                             "constant (fronto-parallel at depth_value)"),
                       SERVOSIM_PARAM_NUMBER("depth_value", "1.0", "depth used when depth = constant, m").above(0.0),
                       SERVOSIM_PARAM_STRING_LIST("features", "[a, xg, yg, alpha]",
                                                  "which of a, xg, yg, alpha, xn, yn, an, qx, qy (s keeps the "
                                                  "order given)"),
                       SERVOSIM_PARAM_STRING_LIST("moments", "[]",
                                                  "more moments after the features: m_ij as m20, mu_ij as mu11"),
                       SERVOSIM_RENDERED_MODE_PARAMS);
