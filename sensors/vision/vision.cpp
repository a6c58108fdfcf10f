#include "vision.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <tuple>
#include <utility>

#include "servosim/math/linalg.hpp"

namespace servosim::vision {
namespace {

constexpr int kMaxSide = 1 << 15;  // keeps width * height * 3 well inside int
constexpr int kRimGrow = 2;        // px the components grow by so that the anti-aliased rim counts
constexpr int kRingNear = 3;       // the background ring, px outside a component's bounding box
constexpr int kRingFar = 4;

template <typename View>
bool valid(const View& view, const void* pixels, std::size_t bytes_per_pixel) {
  return pixels != nullptr && view.width > 0 && view.height > 0 && view.width <= kMaxSide && view.height <= kMaxSide &&
         view.stride_bytes >= bytes_per_pixel * static_cast<std::size_t>(view.width);
}
bool valid(const ColourView& v) { return valid(v, v.rgb, 3); }
bool valid(const IdView& v) { return valid(v, v.ids, 4) && v.stride_bytes % 4 == 0; }

bool finite(double x) { return std::isfinite(x); }
bool finite(const Eigen::Vector2d& p) { return p.allFinite(); }

// The caller's pixels as a cv::Mat header, read only (OpenCV wants a non-const pointer).
cv::Mat wrap(const ColourView& v) {
  return cv::Mat(v.height, v.width, CV_8UC3, const_cast<std::uint8_t*>(v.rgb), v.stride_bytes);
}

// Grey levels in float, BT.601 weights: kept unrounded for sub-pixel weights.
cv::Mat grey_of(const ColourView& v) {
  cv::Mat grey(v.height, v.width, CV_32F);
  for (int j = 0; j < v.height; ++j) {
    const std::uint8_t* row = v.rgb + static_cast<std::size_t>(j) * v.stride_bytes;
    float* out = grey.ptr<float>(j);
    for (int i = 0; i < v.width; ++i) {
      out[i] = static_cast<float>(0.299 * row[3 * i] + 0.587 * row[3 * i + 1] + 0.114 * row[3 * i + 2]);
    }
  }
  return grey;
}

using Histogram = std::array<double, 256>;

Histogram histogram_of(const cv::Mat& grey) {
  Histogram h{};
  for (int j = 0; j < grey.rows; ++j) {
    const float* row = grey.ptr<float>(j);
    for (int i = 0; i < grey.cols; ++i) h[static_cast<std::size_t>(std::clamp(std::lround(row[i]), 0L, 255L))] += 1.0;
  }
  return h;
}

// Otsu's threshold of the bins [0, end): the level t maximising the
// between-class variance w0 w1 (m0 - m1)^2, dark = bin < t. A plateau of the
// maximum (empty bins between two levels) gives its middle, not its start.
// -1 when the bins hold fewer than two levels.
double otsu(const Histogram& h, int end) {
  double n = 0.0, sum = 0.0;
  for (int k = 0; k < end; ++k) {
    n += h[k];
    sum += k * h[k];
  }
  if (n <= 0.0) return -1.0;
  double n0 = 0.0, sum0 = 0.0, best = -1.0;
  int first = -1, last = -1;
  for (int k = 0; k + 1 < end; ++k) {
    n0 += h[k];
    sum0 += k * h[k];
    const double n1 = n - n0;
    if (n0 <= 0.0 || n1 <= 0.0) continue;
    const double d = sum0 / n0 - (sum - sum0) / n1;
    const double between = n0 * n1 * d * d;
    if (between > best * (1.0 + 1e-12)) {
      best = between;
      first = last = k;
    } else if (between >= best * (1.0 - 1e-12)) {
      last = k;
    }
  }
  if (first < 0) return -1.0;
  return 0.5 * (first + last) + 1.0;  // bins <= the plateau's middle are dark
}

// See dark_threshold() in the header.
double auto_threshold(const cv::Mat& grey) {
  const Histogram h = histogram_of(grey);
  const double t1 = otsu(h, 256);
  if (t1 < 0.0) return 128.0;  // one grey level: nothing is darker than the rest
  const int end1 = static_cast<int>(std::ceil(t1));
  const double t2 = otsu(h, end1);
  if (t2 < 0.0) return t1;
  double n_low = 0.0, s_low = 0.0, n_high = 0.0, s_high = 0.0;
  for (int k = 0; k < end1; ++k) {
    (k < t2 ? n_low : n_high) += h[k];
    (k < t2 ? s_low : s_high) += k * h[k];
  }
  const bool minority = n_low > 0.0 && n_low < n_high;
  return minority && s_low / n_low < 0.5 * (s_high / n_high) ? t2 : t1;
}

double threshold_for(const cv::Mat& grey, double requested) {
  return requested < 0.0 ? auto_threshold(grey) : requested;
}

cv::Mat dark_mask(const cv::Mat& grey, double threshold) {
  cv::Mat mask(grey.size(), CV_8U);
  for (int j = 0; j < grey.rows; ++j) {
    const float* g = grey.ptr<float>(j);
    std::uint8_t* m = mask.ptr<std::uint8_t>(j);
    for (int i = 0; i < grey.cols; ++i) m[i] = g[i] < threshold ? 255 : 0;
  }
  return mask;
}

double median(std::vector<float>& values) {
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

// A labelled dark component, with what its sub-pixel measures need.
struct Component {
  int label = 0;
  cv::Rect box;
  int pixels = 0;
};

struct Components {
  cv::Mat labels;  // CV_32S
  std::vector<Component> list;
};

Components components_of(const cv::Mat& mask) {
  Components c;
  cv::Mat stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, c.labels, stats, centroids, 8, CV_32S);
  for (int k = 1; k < n; ++k) {
    c.list.push_back({k,
                      cv::Rect(stats.at<int>(k, cv::CC_STAT_LEFT), stats.at<int>(k, cv::CC_STAT_TOP),
                               stats.at<int>(k, cv::CC_STAT_WIDTH), stats.at<int>(k, cv::CC_STAT_HEIGHT)),
                      stats.at<int>(k, cv::CC_STAT_AREA)});
  }
  return c;
}

bool touches_border(const cv::Rect& box, const cv::Size& size) {
  return box.x <= 0 || box.y <= 0 || box.x + box.width >= size.width || box.y + box.height >= size.height;
}

// The local background level: the median grey of the non-dark pixels of a
// ring kRingNear..kRingFar px outside the box. nullopt when the ring is all dark or off the image.
std::optional<double> ring_level(const cv::Mat& grey, const cv::Mat& labels, const cv::Rect& box) {
  std::vector<float> ring;
  const cv::Rect image(0, 0, grey.cols, grey.rows);
  const cv::Rect far(box.x - kRingFar, box.y - kRingFar, box.width + 2 * kRingFar, box.height + 2 * kRingFar);
  const cv::Rect near(box.x - kRingNear + 1, box.y - kRingNear + 1, box.width + 2 * kRingNear - 2,
                      box.height + 2 * kRingNear - 2);
  const cv::Rect clipped = far & image;
  for (int j = clipped.y; j < clipped.y + clipped.height; ++j) {
    for (int i = clipped.x; i < clipped.x + clipped.width; ++i) {
      if (near.contains(cv::Point(i, j)) || labels.at<int>(j, i) != 0) continue;
      ring.push_back(grey.at<float>(j, i));
    }
  }
  if (ring.empty()) return std::nullopt;
  return median(ring);
}

// The component's pixels grown by kRimGrow px, less other components' pixels:
// (window in image coordinates, its mask).
std::pair<cv::Rect, cv::Mat> grown_region(const cv::Mat& labels, const Component& c) {
  const cv::Rect window =
      cv::Rect(c.box.x - kRimGrow, c.box.y - kRimGrow, c.box.width + 2 * kRimGrow, c.box.height + 2 * kRimGrow) &
      cv::Rect(0, 0, labels.cols, labels.rows);
  const cv::Mat l = labels(window);
  cv::Mat own = (l == c.label);
  cv::Mat grown;
  cv::dilate(own, grown, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * kRimGrow + 1, 2 * kRimGrow + 1)));
  grown &= (l == 0) | own;
  return {window, grown};
}

double component_median(const cv::Mat& grey, const cv::Mat& labels, const Component& c) {
  std::vector<float> values;
  values.reserve(static_cast<std::size_t>(c.pixels));
  for (int j = c.box.y; j < c.box.y + c.box.height; ++j)
    for (int i = c.box.x; i < c.box.x + c.box.width; ++i)
      if (labels.at<int>(j, i) == c.label) values.push_back(grey.at<float>(j, i));
  return median(values);
}

// 1-D integrals over each pixel [k - 1/2, k + 1/2] (k = first .. first + n - 1)
// of x^p dx, x = (w - c) / f: I[p][k - first].
std::vector<std::vector<double>> pixel_integrals(int first, int n, double f, double c, int order) {
  std::vector<std::vector<double>> I(static_cast<std::size_t>(order + 1),
                                     std::vector<double>(static_cast<std::size_t>(n)));
  for (int k = 0; k < n; ++k) {
    const double x0 = (first + k - 0.5 - c) / f, x1 = (first + k + 0.5 - c) / f;
    double p0 = x0, p1 = x1;  // x^(p + 1)
    for (int p = 0; p <= order; ++p) {
      I[static_cast<std::size_t>(p)][static_cast<std::size_t>(k)] = (p1 - p0) / (p + 1);
      p0 *= x0;
      p1 *= x1;
    }
  }
  return I;
}

bool moment_arguments_ok(int order, double fx, double fy, double cx, double cy) {
  return order >= 0 && order <= kMaxMomentOrder && finite(fx) && finite(fy) && finite(cx) && finite(cy) && fx > 0.0 &&
         fy > 0.0;
}

// m_pq = sum over the window's pixels of w(i, j) Iu[p](i) Iv[q](j); `weight`
// gives w of a pixel of the window (local coordinates).
template <typename Weight>
std::vector<double> moments_over(const cv::Rect& window, int order, double fx, double fy, double cx, double cy,
                                 const Weight& weight) {
  const auto Iu = pixel_integrals(window.x, window.width, fx, cx, order);
  const auto Iv = pixel_integrals(window.y, window.height, fy, cy, order);
  std::vector<double> m(static_cast<std::size_t>(moment_index(0, order) + 1), 0.0);
  std::vector<double> row(static_cast<std::size_t>(order + 1));  // sum over a row of w Iu[p]
  for (int j = 0; j < window.height; ++j) {
    std::fill(row.begin(), row.end(), 0.0);
    for (int i = 0; i < window.width; ++i) {
      const double w = weight(i, j);
      if (w <= 0.0) continue;
      for (int p = 0; p <= order; ++p)
        row[static_cast<std::size_t>(p)] += w * Iu[static_cast<std::size_t>(p)][static_cast<std::size_t>(i)];
    }
    for (int p = 0; p <= order; ++p)
      for (int q = 0; p + q <= order; ++q)
        m[static_cast<std::size_t>(moment_index(p, q))] +=
            row[static_cast<std::size_t>(p)] * Iv[static_cast<std::size_t>(q)][static_cast<std::size_t>(j)];
  }
  return m;
}

// The standard normal deviates of Box-Muller on mt19937_64 (both fully
// specified, unlike std::normal_distribution): the same bytes everywhere.
class Gaussian {
 public:
  explicit Gaussian(std::uint64_t seed) : engine_(seed) {}
  double operator()() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    // u1 in (0, 1], u2 in [0, 1): 53-bit uniforms from the top bits.
    const double u1 = (static_cast<double>(engine_() >> 11) + 1.0) * 0x1.0p-53;
    const double u2 = static_cast<double>(engine_() >> 11) * 0x1.0p-53;
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * M_PI * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * M_PI * u2);
  }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// Smallest over largest singular value of the centred points (rows): 0 for
// points on a line (2-D) or a plane (3-D).
template <int D>
double flatness(const std::vector<Eigen::Matrix<double, D, 1>>& points) {
  Eigen::Matrix<double, D, 1> mean = Eigen::Matrix<double, D, 1>::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix<double, Eigen::Dynamic, D> A(points.size(), D);
  for (std::size_t k = 0; k < points.size(); ++k) A.row(static_cast<Eigen::Index>(k)) = (points[k] - mean).transpose();
  const Eigen::VectorXd s = singular_values(A);  // the SVD compiled once, in engine/math
  return s(0) > 0.0 ? s(D - 1) / s(0) : 0.0;
}

Matrix3 to_eigen(const cv::Mat& m) {
  Matrix3 out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = m.at<double>(r, c);
  return out;
}

// Hartley's normalization: the points moved to their centroid and scaled to
// a mean distance of sqrt(2), as the matrix T doing it.
Matrix3 normalizing_transform(const std::vector<Eigen::Vector2d>& points) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  double spread = 0.0;
  for (const auto& p : points) spread += (p - mean).norm();
  spread /= static_cast<double>(points.size());
  const double s = spread > 0.0 ? std::sqrt(2.0) / spread : 1.0;
  Matrix3 T;
  T << s, 0.0, -s * mean.x(), 0.0, s, -s * mean.y(), 0.0, 0.0, 1.0;
  return T;
}

// The homography H with to ~ H from, by the normalized DLT (least squares on
// the algebraic error, in double: exact for exact points, where
// cv::findHomography's refinement stops ~1e-7 short). nullopt when it is not
// unique: the second smallest singular value of the DLT system <= 1e-9 times
// the largest (e.g. points on a line, or three of four on one).
std::optional<Matrix3> homography_dlt(const std::vector<Eigen::Vector2d>& from,
                                      const std::vector<Eigen::Vector2d>& to) {
  const Matrix3 T = normalizing_transform(from), Tt = normalizing_transform(to);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * static_cast<Eigen::Index>(from.size()), 9);
  for (std::size_t k = 0; k < from.size(); ++k) {
    const Vector3 s = T * from[k].homogeneous(), d = Tt * to[k].homogeneous();
    const Eigen::Index r = 2 * static_cast<Eigen::Index>(k);
    A.block<1, 3>(r, 3) = -d.z() * s.transpose();
    A.block<1, 3>(r, 6) = d.y() * s.transpose();
    A.block<1, 3>(r + 1, 0) = d.z() * s.transpose();
    A.block<1, 3>(r + 1, 6) = -d.x() * s.transpose();
  }
  const SvdFactors svd = svd_factors(A);
  const Eigen::VectorXd& sv = svd.sigma;
  if (!(sv(7) > 1e-9 * sv(0))) return std::nullopt;
  const Eigen::Matrix<double, 9, 1> h = svd.V.col(8);
  Matrix3 Hn;
  Hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  const Matrix3 H = Tt.inverse() * Hn * T;
  if (!H.allFinite()) return std::nullopt;
  return H;
}

// One solution (R, t, n) of H = R + t n^T, |n| = 1.
struct Decomposition {
  Matrix3 R;
  Vector3 t, n;
};

// The four solutions of a Euclidean homography H (middle singular value 1)
// by the SVD method of Ma, Soatto, Kosecka & Sastry, "An Invitation to 3-D
// Vision", section 5.3.3: with H^T H = V diag(s1^2, 1, s3^2) V^T,
//   u1,2 = (sqrt(1 - s3^2) v1 +- sqrt(s1^2 - 1) v3) / sqrt(s1^2 - s3^2),
//   U = [v2, u, v2 x u], W = [H v2, H u, H v2 x H u],
//   R = W U^T, n = v2 x u, t = (H - R) n, and (R, -t, -n).
// Not cv::decomposeHomographyMat: it takes every H with |H^T H - I| < 1e-3 for
// a rotation (t = 0, R = H, not orthonormal), which would freeze the
// translation of a servo near its goal. A pure rotation here (s1^2 - s3^2 <=
// 1e-12) gives one solution, t = 0, n = 0, R the rotation nearest H.
std::vector<Decomposition> decompose_homography(const Matrix3& H) {
  const SvdFactors svd = svd_factors(H);  // square: U is whole
  const Vector3 s = svd.sigma;
  const Matrix3 V = svd.V;
  const double s1 = s(0) * s(0), s3 = s(2) * s(2);
  if (s1 - s3 <= 1e-12) {
    Matrix3 R = svd.U * V.transpose();
    if (R.determinant() < 0.0) R = -R;
    return {{R, Vector3::Zero(), Vector3::Zero()}};
  }
  const double a = std::sqrt(std::max(0.0, 1.0 - s3)), b = std::sqrt(std::max(0.0, s1 - 1.0));
  const double c = std::sqrt(s1 - s3);
  const Vector3 v1 = V.col(0), v2 = V.col(1), v3 = V.col(2);
  std::vector<Decomposition> out;
  for (const Vector3& u : {Vector3((a * v1 + b * v3) / c), Vector3((a * v1 - b * v3) / c)}) {
    Matrix3 U, W;
    U << v2, u, v2.cross(u);
    W << H * v2, H * u, (H * v2).cross(H * u);
    const Matrix3 R = W * U.transpose();
    const Vector3 normal = v2.cross(u).normalized(), t = (H - R) * normal;
    if (!R.allFinite() || !t.allFinite() || !normal.allFinite()) continue;
    out.push_back({R, t, normal});
    out.push_back({R, -t, -normal});
  }
  return out;
}

}  // namespace

// ------------------------------------------------------------------ noise --

std::vector<std::uint8_t> noisy_copy(const ColourView& image, const ImageNoise& noise, std::uint64_t seed) {
  if (!valid(image) || !finite(noise.pixel_sigma) || !finite(noise.blur_sigma) || noise.pixel_sigma < 0.0 ||
      noise.blur_sigma < 0.0) {
    return {};
  }
  cv::Mat f;
  try {
    wrap(image).convertTo(f, CV_32FC3);  // blurred in float: rounded once, at the end
    if (noise.blur_sigma > 0.0) {
      cv::GaussianBlur(f, f, cv::Size(0, 0), noise.blur_sigma, noise.blur_sigma, cv::BORDER_REFLECT_101);
    }
  } catch (const cv::Exception&) {
    return {};
  }
  const std::size_t row_bytes = 3 * static_cast<std::size_t>(image.width);
  std::vector<std::uint8_t> out(row_bytes * static_cast<std::size_t>(image.height));
  Gaussian gauss(seed);
  for (int j = 0; j < image.height; ++j) {
    const float* in = f.ptr<float>(j);
    std::uint8_t* o = out.data() + static_cast<std::size_t>(j) * row_bytes;
    for (std::size_t k = 0; k < row_bytes; ++k) {
      const double value = in[k] + (noise.pixel_sigma > 0.0 ? noise.pixel_sigma * gauss() : 0.0);
      o[k] = static_cast<std::uint8_t>(std::clamp(std::lround(value), 0L, 255L));
    }
  }
  return out;
}

double dark_threshold(const ColourView& image) { return valid(image) ? auto_threshold(grey_of(image)) : -1.0; }

// ------------------------------------------------------------------- dots --

std::vector<Dot> find_dots(const ColourView& image, const DotOptions& options) {
  if (!valid(image) || !finite(options.threshold) || !finite(options.min_area) || !finite(options.max_area) ||
      options.min_area > options.max_area) {
    return {};
  }
  std::vector<Dot> dots;
  try {
    const cv::Mat grey = grey_of(image);
    const Components cc = components_of(dark_mask(grey, threshold_for(grey, options.threshold)));
    for (const Component& c : cc.list) {
      if (c.pixels < options.min_area || c.pixels > options.max_area || touches_border(c.box, grey.size())) continue;
      const std::optional<double> b = ring_level(grey, cc.labels, c.box);
      if (!b) continue;
      const double m = component_median(grey, cc.labels, c);
      if (!(*b - m > 1.0)) continue;  // no contrast: nothing to weigh with
      const auto [window, region] = grown_region(cc.labels, c);
      Eigen::Vector2d sum = Eigen::Vector2d::Zero();
      double mass = 0.0, area = 0.0;
      for (int j = 0; j < window.height; ++j) {
        for (int i = 0; i < window.width; ++i) {
          if (region.at<std::uint8_t>(j, i) == 0) continue;
          const double g = grey.at<float>(window.y + j, window.x + i);
          const double w = std::max(0.0, *b - g);
          sum += w * Eigen::Vector2d(window.x + i, window.y + j);
          mass += w;
          area += std::min(1.0, w / (*b - m));
        }
      }
      if (mass > 0.0) dots.push_back({sum / mass, area, c.label});
    }
  } catch (const cv::Exception&) {
    return {};
  }
  return dots;
}

std::vector<std::optional<Eigen::Vector2d>> match_dots(const std::vector<Eigen::Vector2d>& predicted,
                                                       const std::vector<Dot>& dots, double gate_px) {
  std::vector<std::optional<Eigen::Vector2d>> matched(predicted.size());
  if (!finite(gate_px) || gate_px <= 0.0) return matched;
  struct Pair {
    double distance;
    std::size_t point, dot;
  };
  std::vector<Pair> pairs;
  for (std::size_t k = 0; k < predicted.size(); ++k) {
    if (!finite(predicted[k])) continue;
    for (std::size_t d = 0; d < dots.size(); ++d) {
      const double distance = (dots[d].centroid - predicted[k]).norm();
      if (distance <= gate_px) pairs.push_back({distance, k, d});
    }
  }
  // Ties broken by index, so that the result does not depend on the sort.
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    return std::tie(a.distance, a.point, a.dot) < std::tie(b.distance, b.point, b.dot);
  });
  std::vector<bool> dot_taken(dots.size(), false);
  for (const Pair& p : pairs) {
    if (matched[p.point] || dot_taken[p.dot]) continue;
    matched[p.point] = dots[p.dot].centroid;
    dot_taken[p.dot] = true;
  }
  return matched;
}

// ------------------------------------------------------------------ lines --

std::optional<ImageLine> fit_line(const ColourView& image, const ImageLine& predicted, const Eigen::Vector2d& a,
                                  const Eigen::Vector2d& b, double band_px, double threshold, int min_pixels) {
  if (!valid(image) || !finite(predicted.rho) || !finite(predicted.theta) || !finite(a) || !finite(b) ||
      !finite(band_px) || !finite(threshold) || band_px <= 0.0 || !((b - a).norm() > 0.0)) {
    return std::nullopt;
  }
  const cv::Mat grey = grey_of(image);
  const double t = threshold_for(grey, threshold);
  const Eigen::Vector2d n_predicted(std::cos(predicted.theta), std::sin(predicted.theta));
  ImageLine line = predicted;
  for (int pass = 0; pass < 3; ++pass) {
    const Eigen::Vector2d n(std::cos(line.theta), std::sin(line.theta)), d(-n.y(), n.x());
    const double lo = std::min(d.dot(a), d.dot(b)) + band_px, hi = std::max(d.dot(a), d.dot(b)) - band_px;
    if (!(lo < hi)) return std::nullopt;
    // The band's bounding box, clipped to the image.
    double u0 = std::numeric_limits<double>::infinity(), v0 = u0, u1 = -u0, v1 = -u0;
    for (const double s : {lo, hi}) {
      for (const double e : {-band_px, band_px}) {
        const Eigen::Vector2d p = (line.rho + e) * n + s * d;
        u0 = std::min(u0, p.x());
        u1 = std::max(u1, p.x());
        v0 = std::min(v0, p.y());
        v1 = std::max(v1, p.y());
      }
    }
    const int i0 = std::max(0, static_cast<int>(std::floor(u0))),
              i1 = std::min(grey.cols - 1, static_cast<int>(std::ceil(u1)));
    const int j0 = std::max(0, static_cast<int>(std::floor(v0))),
              j1 = std::min(grey.rows - 1, static_cast<int>(std::ceil(v1)));
    std::vector<std::pair<Eigen::Vector2d, float>> band;
    std::vector<float> light;
    int dark = 0;
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        const Eigen::Vector2d p(i, j);
        const double along = d.dot(p);
        if (std::abs(n.dot(p) - line.rho) > band_px || along < lo || along > hi) continue;
        const float g = grey.at<float>(j, i);
        band.emplace_back(p, g);
        if (g < t) {
          ++dark;
        } else {
          light.push_back(g);
        }
      }
    }
    if (dark < min_pixels) return std::nullopt;
    const double level = light.empty() ? t : median(light);
    // Weighted PCA [centroid, scatter] of the band.
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    double mass = 0.0;
    for (const auto& [p, g] : band) {
      const double w = std::max(0.0, level - g);
      c += w * p;
      mass += w;
    }
    if (!(mass > 0.0)) return std::nullopt;
    c /= mass;
    Eigen::Matrix2d S = Eigen::Matrix2d::Zero();
    for (const auto& [p, g] : band) {
      const double w = std::max(0.0, level - g);
      S += w * (p - c) * (p - c).transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(S);
    Eigen::Vector2d normal = eig.eigenvectors().col(0);  // the smallest spread: across the strip
    if (normal.dot(n_predicted) < 0.0) normal = -normal;
    const double theta =
        predicted.theta + std::remainder(std::atan2(normal.y(), normal.x()) - predicted.theta, 2.0 * M_PI);
    line = {normal.dot(c), theta};
    if (!finite(line.rho) || !finite(line.theta)) return std::nullopt;
  }
  return line;
}

// ---------------------------------------------------------------- moments --

std::optional<std::vector<double>> region_moments(const ColourView& image, int order, double fx, double fy, double cx,
                                                  double cy, double threshold, int min_pixels) {
  if (!valid(image) || !moment_arguments_ok(order, fx, fy, cx, cy) || !finite(threshold)) return std::nullopt;
  try {
    const cv::Mat grey = grey_of(image);
    const Components cc = components_of(dark_mask(grey, threshold_for(grey, threshold)));
    const auto largest = std::max_element(cc.list.begin(), cc.list.end(),
                                          [](const Component& x, const Component& y) { return x.pixels < y.pixels; });
    if (largest == cc.list.end() || largest->pixels < min_pixels || touches_border(largest->box, grey.size())) {
      return std::nullopt;
    }
    const std::optional<double> b = ring_level(grey, cc.labels, largest->box);
    if (!b) return std::nullopt;
    const double m = component_median(grey, cc.labels, *largest);
    if (!(*b - m > 1.0)) return std::nullopt;
    const auto [window, region] = grown_region(cc.labels, *largest);
    const cv::Mat g = grey(window);
    const double level = *b, contrast = *b - m;
    return moments_over(window, order, fx, fy, cx, cy, [&](int i, int j) {
      if (region.at<std::uint8_t>(j, i) == 0) return 0.0;
      return std::clamp((level - g.at<float>(j, i)) / contrast, 0.0, 1.0);  // the pixel's coverage
    });
  } catch (const cv::Exception&) {
    return std::nullopt;
  }
}

std::optional<std::vector<double>> region_moments(const IdView& image, const std::vector<std::uint32_t>& ids, int order,
                                                  double fx, double fy, double cx, double cy, int min_pixels) {
  if (!valid(image) || !moment_arguments_ok(order, fx, fy, cx, cy) || ids.empty()) return std::nullopt;
  std::vector<std::uint32_t> sorted = ids;
  std::sort(sorted.begin(), sorted.end());
  const auto row_of = [&](int j) {
    return image.ids + static_cast<std::size_t>(j) * (image.stride_bytes / sizeof(std::uint32_t));
  };
  const auto in_region = [&](int i, int j) { return std::binary_search(sorted.begin(), sorted.end(), row_of(j)[i]); };
  int count = 0, i0 = image.width, i1 = -1, j0 = image.height, j1 = -1;
  for (int j = 0; j < image.height; ++j) {
    for (int i = 0; i < image.width; ++i) {
      if (!in_region(i, j)) continue;
      ++count;
      i0 = std::min(i0, i);
      i1 = std::max(i1, i);
      j0 = std::min(j0, j);
      j1 = std::max(j1, j);
    }
  }
  if (count < min_pixels || count == 0) return std::nullopt;
  if (i0 == 0 || j0 == 0 || i1 == image.width - 1 || j1 == image.height - 1) return std::nullopt;
  const cv::Rect window(i0, j0, i1 - i0 + 1, j1 - j0 + 1);
  return moments_over(window, order, fx, fy, cx, cy,
                      [&](int i, int j) { return in_region(window.x + i, window.y + j) ? 1.0 : 0.0; });
}

// ------------------------------------------------------------------- pose --

std::optional<Pose> pose_from_points(const std::vector<Eigen::Vector3d>& object_points,
                                     const std::vector<Eigen::Vector2d>& normalized_image_points, PnpMethod method,
                                     const Pose* guess) {
  const std::size_t n = object_points.size();
  if (n < 4 || normalized_image_points.size() != n) return std::nullopt;
  for (std::size_t k = 0; k < n; ++k) {
    if (!object_points[k].allFinite() || !normalized_image_points[k].allFinite()) return std::nullopt;
  }
  if (guess != nullptr && !guess->matrix().allFinite()) return std::nullopt;
  if (method == PnpMethod::Ippe && !(flatness(object_points) <= 1e-6)) return std::nullopt;

  std::vector<cv::Point3d> X;
  std::vector<cv::Point2d> x;
  for (std::size_t k = 0; k < n; ++k) {
    X.emplace_back(object_points[k].x(), object_points[k].y(), object_points[k].z());
    x.emplace_back(normalized_image_points[k].x(), normalized_image_points[k].y());
  }
  const cv::Mat K = cv::Mat::eye(3, 3, CV_64F);
  const cv::Mat no_distortion;
  cv::Mat rvec(3, 1, CV_64F), tvec(3, 1, CV_64F);
  try {
    bool ok = false;
    if (method == PnpMethod::Ippe) {
      ok = cv::solvePnP(X, x, K, no_distortion, rvec, tvec, false, cv::SOLVEPNP_IPPE);
    } else {
      const bool use_guess = guess != nullptr;
      if (use_guess) {
        cv::Mat R(3, 3, CV_64F);
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) R.at<double>(r, c) = guess->linear()(r, c);
          tvec.at<double>(r) = guess->translation()(r);
        }
        cv::Rodrigues(R, rvec);
      }
      ok = cv::solvePnP(X, x, K, no_distortion, rvec, tvec, use_guess, cv::SOLVEPNP_ITERATIVE);
    }
    if (!ok || !cv::checkRange(rvec) || !cv::checkRange(tvec)) return std::nullopt;
    cv::solvePnPRefineLM(X, x, K, no_distortion, rvec, tvec);
    if (!cv::checkRange(rvec) || !cv::checkRange(tvec)) return std::nullopt;
    cv::Mat R;
    cv::Rodrigues(rvec, R);
    Pose cMo = Pose::Identity();
    cMo.linear() = to_eigen(R);
    cMo.translation() = Vector3(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
    if (!cMo.matrix().allFinite()) return std::nullopt;
    for (const Eigen::Vector3d& p : object_points) {
      if (!((cMo * p).z() > 0.0)) return std::nullopt;  // a point behind the camera: not a view of it
    }
    return cMo;
  } catch (const cv::Exception&) {
    return std::nullopt;
  }
}

// ------------------------------------------------------------- homography --

std::optional<HomographyMotion> homography_motion(const std::vector<Eigen::Vector2d>& current_normalized,
                                                  const std::vector<Eigen::Vector2d>& desired_normalized,
                                                  const Eigen::Vector3d& expected_normal_in_desired) {
  const std::size_t n = current_normalized.size();
  if (n < 4 || desired_normalized.size() != n || !expected_normal_in_desired.allFinite() ||
      !(expected_normal_in_desired.norm() > 0.0)) {
    return std::nullopt;
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (!finite(current_normalized[k]) || !finite(desired_normalized[k])) return std::nullopt;
  }
  const std::optional<Matrix3> found = homography_dlt(desired_normalized, current_normalized);  // x ~ H x*
  if (!found) return std::nullopt;
  Matrix3 H = *found;
  // The scale of R + t n^T: its middle singular value is 1; the sign that
  // puts the points in front (x . H x* > 0).
  const Vector3 s = singular_values(H);
  if (!(s(2) > 1e-9 * s(0))) return std::nullopt;
  H /= s(1);
  double side = 0.0;
  for (std::size_t k = 0; k < n; ++k)
    side += current_normalized[k].homogeneous().dot(H * desired_normalized[k].homogeneous());
  if (side < 0.0) H = -H;

  const Vector3 expected = expected_normal_in_desired.normalized();
  std::optional<HomographyMotion> best;
  double best_alignment = -std::numeric_limits<double>::infinity();
  for (const Decomposition& c : decompose_homography(H)) {
    const Vector3 nd = c.t.isZero(0.0) ? expected : c.n;  // a pure rotation does not see the plane
    bool visible = true;
    for (std::size_t p = 0; p < n && visible; ++p) {
      const Vector3 xs = desired_normalized[p].homogeneous();
      visible = (c.t.isZero(0.0) || nd.dot(xs) > 0.0) && (H * xs).z() > 0.0;  // Z* > 0 and Z / Z* > 0
    }
    const double alignment = nd.dot(expected);
    if (!visible || alignment <= best_alignment) continue;
    best_alignment = alignment;
    HomographyMotion motion;
    motion.cdRc = c.R.transpose();             // c.R = cRc*
    motion.t_over_d = -c.R.transpose() * c.t;  // c*tc = -c*Rc ctc*, c.t = ctc* / d*
    motion.normal = nd;
    motion.Z_over_Zstar_of_point0 = (H * desired_normalized[0].homogeneous()).z();  // Z x = Z* H x*
    best = motion;
  }
  return best;
}

}  // namespace servosim::vision
