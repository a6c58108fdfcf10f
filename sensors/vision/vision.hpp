// Visual features measured from pixels: what a sensor plugin in `rendered`
// mode reads from the camera images the renderer produces (docs/design.md,
// "Rendering"): dots, straight lines, region moments, the pose from points and
// the motion from a planar homography.
//
// Images are views of buffers the caller owns, row 0 at the top; the pixel of
// column i and row j is centred on (u, v) = (i, j), as in the renderer, OpenCV
// and ViSP. Targets are dark marks on lighter surfaces: "dark" is a grey level
// below a threshold, grey = 0.299 R + 0.587 G + 0.114 B (ITU-R BT.601, as
// OpenCV's RGB2GRAY). Normalized image coordinates are x = (u - cx) / fx,
// y = (v - cy) / fy [6.17].
//
// Every function is pure and never throws: a bad view (null pixels, size <= 0,
// a stride shorter than a row) or bad arguments give an empty result or
// std::nullopt. OpenCV does the work inside vision.cpp; no OpenCV type is
// seen here.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "servosim/math/types.hpp"

namespace servosim::vision {

// ------------------------------------------------------------------ views --

// RGB8, 3 bytes a pixel; stride_bytes from one row to the next (>= 3 width).
struct ColourView {
  int width = 0, height = 0;
  std::size_t stride_bytes = 0;
  const std::uint8_t* rgb = nullptr;
};

// Z in metres in the camera frame, +infinity where nothing was drawn.
struct DepthView {
  int width = 0, height = 0;
  std::size_t stride_bytes = 0;  // >= 4 width
  const float* depth = nullptr;
};

// Segmentation ids, 0 the background's.
struct IdView {
  int width = 0, height = 0;
  std::size_t stride_bytes = 0;  // >= 4 width
  const std::uint32_t* ids = nullptr;
};

// ------------------------------------------------------------------ noise --

// Measurement noise, to study a feature's robustness to it.
struct ImageNoise {
  double pixel_sigma = 0.0;  // grey levels (of 255), Gaussian, independent per pixel and channel
  double blur_sigma = 0.0;   // pixels, the standard deviation of a Gaussian blur
};

// A copy of `image` blurred by blur_sigma, then given Gaussian noise of
// pixel_sigma, rounded and saturated to [0, 255]; returned as a packed RGB8
// buffer (stride 3 width). The blur mirrors the image at its border (OpenCV's
// BORDER_REFLECT_101). The noise is a Box-Muller transform of std::mt19937_64
// seeded with `seed`, both fully specified by the standard: the same seed
// gives the same bytes on every platform. Empty for a bad view or a negative
// or non-finite sigma.
std::vector<std::uint8_t> noisy_copy(const ColourView& image, const ImageNoise& noise, std::uint64_t seed);

// The automatic dark threshold the functions below use when given a negative
// one: Otsu's threshold of the grey image; when the pixels below it hold two
// levels again, the darker a minority and under half as bright as the other
// (marks on a surface darker than a background, which took Otsu's first
// split), Otsu's threshold of those pixels instead. Pixels with grey <
// threshold are dark. -1 for a bad view. When a third level (shading, a dark
// background) still spoils it, pass a threshold between the marks' grey level
// and their surface's.
double dark_threshold(const ColourView& image);

// ------------------------------------------------------------------- dots --

struct DotOptions {
  double threshold = -1.0;  // grey level: dark below it; < 0: dark_threshold()
  double min_area = 4.0;    // pixels of the thresholded component, inclusive
  double max_area = 1e5;
};

struct Dot {
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  // pixels (u, v), sub-pixel
  double area = 0.0;  // pixels, sub-pixel: the sum of each pixel's coverage by the dark mark
  int label = 0;      // the connected component's label (> 0), for debugging
};

// Dark dots: the 8-connected components of the dark pixels whose pixel count
// is in [min_area, max_area], except those touching the image border (a dot
// cut by the border would be measured off its centre). Each centroid is the
// darkness-weighted mean of the pixel centres, weight max(0, b - grey), over
// the component dilated by 2 px (the anti-aliased rim counts) less other
// components' pixels; b, the local background, is the median grey of a ring 3
// to 4 px outside the component's bounding box (its non-dark pixels). area
// sums clamp((b - grey) / (b - m), 0, 1) over the same pixels, m the median
// grey of the component. Ordered by label (row-major order of each
// component's first pixel). Empty for a bad view or options (a non-finite
// threshold, min_area > max_area).
//
// The centroid is that of the dot's image, which for a disc seen at an angle
// is not the projection of its centre (perspective: up to 0.07 px for 1 cm
// dots at 0.8 m on a plate tilted by 31 deg, f = 800).
std::vector<Dot> find_dots(const ColourView& image, const DotOptions& options = {});

// Matches predicted image points to dots, one to one: of all (point, dot)
// pairs no farther apart than gate_px, the nearest first, greedily (a point
// or a dot taken is not taken again). Returns, for each predicted point, its
// dot's centroid, or nullopt when no free dot lies within gate_px (the dot is
// hidden, off the image, or another point took it). Where two dots are almost
// equally near (dots merging or crossing) the nearer one is taken, right or
// wrong: keep gate_px under half the smallest distance between predicted dots
// and predict well. A non-finite predicted point gets nullopt; gate_px <= 0
// or non-finite gives all nullopt.
std::vector<std::optional<Eigen::Vector2d>> match_dots(const std::vector<Eigen::Vector2d>& predicted,
                                                       const std::vector<Dot>& dots, double gate_px);

// ------------------------------------------------------------------ lines --

// The line u cos(theta) + v sin(theta) = rho, in pixel coordinates.
struct ImageLine {
  double rho = 0.0;    // pixels
  double theta = 0.0;  // radians
};

// The centre line of a painted strip near a predicted segment. The pixels
// used are those within band_px of the predicted line whose projection on it
// falls in [a, b] shrunk by band_px at each end (a, b: the predicted segment's
// end points, pixels), so that strips crossing at a square's corners are left
// out. The line is the darkness-weighted total least squares fit (weighted
// PCA: the weighted centroid and the direction of largest weighted spread),
// weights max(0, b - grey) with b the median grey of the band's non-dark
// pixels; it is fitted three times, the band re-centred on the last fit, so
// a prediction a few pixels off does not cut the strip unevenly. Returns the
// representative (rho, theta) or (-rho, theta + pi) whose theta is within
// pi/2 of predicted.theta (theta = predicted.theta + [-pi/2, pi/2]).
// nullopt for a bad view or arguments (band_px <= 0, a == b, non-finite), a
// band shorter than 2 band_px, or fewer than min_pixels dark pixels in it.
// threshold < 0: dark_threshold(). band_px should exceed the strip's half
// width by 2 px or more.
std::optional<ImageLine> fit_line(const ColourView& image, const ImageLine& predicted, const Eigen::Vector2d& a,
                                  const Eigen::Vector2d& b, double band_px, double threshold = -1.0,
                                  int min_pixels = 20);

// ---------------------------------------------------------------- moments --

// The index of m_pq in the vectors region_moments returns: moments grouped by
// order p + q, q rising within an order: m00, m10, m01, m20, m11, m02, m30, ...
// (as engine/vs's Moments). A vector of order N has (N + 1)(N + 2)/2 entries.
constexpr int moment_index(int p, int q) { return (p + q) * (p + q + 1) / 2 + q; }
constexpr int kMaxMomentOrder = 8;

// Raw moments m_pq = integral of x^p y^q dx dy [6.33] for p + q <= order
// (0..kMaxMomentOrder), in normalized coordinates, of the largest dark
// region: the largest 8-connected component of dark pixels (threshold < 0:
// dark_threshold()). nullopt when it has fewer than min_pixels pixels or
// touches the image border (the region leaves the image and its moments
// would be wrong; a dark background touching the border is "the largest":
// pass a threshold below its level). Each pixel counts with its coverage
// clamp((b - grey) / (b - m), 0, 1) (b: the local background level as in
// find_dots, m: the region's median grey) over the component dilated by 2 px,
// as a uniform square of 1/fx by 1/fy: the integral of x^p y^q over each pixel
// is exact, so area and centroid are sub-pixel accurate. nullopt also for a
// bad view, order out of range, fx or fy <= 0 or any non-finite argument.
std::optional<std::vector<double>> region_moments(const ColourView& image, int order, double fx, double fy, double cx,
                                                  double cy, double threshold = -1.0, int min_pixels = 20);

// The same moments of the segmented region, the pixels whose id is one of
// `ids`, each a full pixel (binary weights; ids are sampled at pixel centres).
// nullopt when fewer than min_pixels pixels have those ids, when one lies on
// the image border (the region leaves the image), or for bad arguments.
std::optional<std::vector<double>> region_moments(const IdView& image, const std::vector<std::uint32_t>& ids, int order,
                                                  double fx, double fy, double cx, double cy, int min_pixels = 20);

// ------------------------------------------------------------------- pose --

enum class PnpMethod {
  Iterative,  // Levenberg-Marquardt on the reprojection error (OpenCV SOLVEPNP_ITERATIVE); >= 4 points
              // (planar) or >= 6 (not planar) without a guess
  Ippe,       // infinitesimal plane-based pose (SOLVEPNP_IPPE): coplanar points only, >= 4
};

// The pose cMo of an object from its points (object frame, metres) and their
// normalized image points, in the same order, by OpenCV's solvePnP with K = I
// and no distortion, then refined by Levenberg-Marquardt (solvePnPRefineLM).
// With a guess (cMo) Iterative starts from it; Ippe ignores it. Ippe needs
// coplanar points: the smallest singular value of the centred points <=
// 1e-6 times the largest, else nullopt. nullopt also on fewer than 4 points,
// sizes that differ, non-finite input, a failed or non-finite solution, or a
// solution with a point not in front of the camera (Z <= 0).
std::optional<Pose> pose_from_points(const std::vector<Eigen::Vector3d>& object_points,
                                     const std::vector<Eigen::Vector2d>& normalized_image_points, PnpMethod method,
                                     const Pose* guess = nullptr);

// ------------------------------------------------------------- homography --

// The camera's motion from the current view to the desired one of a planar
// target, without a 3-D model (2-1/2-D servoing [6.73]). With c*Mc the pose
// of the current camera frame in the desired one, X* = c*Rc X + c*tc for a
// point X of the current frame, and the target's plane n*^T X* = d* (d* > 0,
// n* a unit vector from the desired camera towards the plane), the desired
// and current normalized points are related by x ~ H x*,
//   H = cRc* + (ctc* / d*) n*^T   (the Euclidean homography, scaled so).
struct HomographyMotion {
  Matrix3 cdRc = Matrix3::Identity();   // c*Rc: X* = c*Rc X + c*tc; thetaU of [6.73] is its
  Vector3 t_over_d = Vector3::Zero();   // c*tc / d*, in the desired frame
  Vector3 normal = Vector3::UnitZ();    // n*, the plane's unit normal in the desired frame
  double Z_over_Zstar_of_point0 = 1.0;  // Z/Z* of the first point [6.73]: (H x*_0)_z, H scaled as above
};

// H from the points by least squares (the normalized DLT in double, >= 4
// points), scaled so that its middle singular value is 1 and x . H x* > 0, is
// decomposed into its four (R, t, n) (the SVD method of Ma, Soatto, Kosecka &
// Sastry, "An Invitation to 3-D Vision", 5.3.3). Kept are those that see every
// point in front of both cameras (n^T x*_k > 0: Z*_k = d* / n^T x*_k > 0;
// (H x*_k)_z = Z_k / Z*_k > 0); of those, the one whose normal is nearest
// expected_normal_in_desired (any non-zero length). Z_k x_k = Z*_k H x*_k with
// x = (x, y, 1): the ratio Z/Z* is the third row of H x*. When the views differ
// by a rotation alone (t = 0) the plane is not seen: normal is then the
// expected one. nullopt on fewer than 4 points, sizes that differ, non-finite
// input, a degenerate configuration (the least-squares H not unique: points
// on a line, three of four on one; or H singular: smallest singular value <=
// 1e-9 times the largest), or no solution that sees every point.
// (cv::findHomography and cv::decomposeHomographyMat are not used: the first
// stops ~1e-7 short of an exact H, the second takes every H within 1e-3 of a
// rotation for one, t = 0, which would freeze a servo's translation near its
// goal.)
std::optional<HomographyMotion> homography_motion(const std::vector<Eigen::Vector2d>& current_normalized,
                                                  const std::vector<Eigen::Vector2d>& desired_normalized,
                                                  const Eigen::Vector3d& expected_normal_in_desired);

}  // namespace servosim::vision
