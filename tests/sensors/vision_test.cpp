// sensors/vision on images of the EGL renderer, against the analytic pinhole
// projection u = cx + fx X/Z, v = cy + fy Y/Z [6.17] of the same marks; the
// homography against exact synthetic points. Skips the rendered cases with
// the reason when EGL cannot start.
#include "vision.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <vector>

#include "servosim/math/se3.hpp"
#include "servosim/math/theta_u.hpp"
#include "servosim/render/renderer.hpp"
#include "servosim/vs/image_moments.hpp"

namespace servosim::vision {
namespace {

constexpr double kF = 800.0, kCx = 320.0, kCy = 240.0;
constexpr int kWidth = 640, kHeight = 480;
constexpr double kDotRadius = 0.01;
const Vector3 kMarkColour = Vector3::Constant(0.05);

render::PinholeCamera camera() {
  render::PinholeCamera c;
  c.fx = c.fy = kF;
  c.cx = kCx;
  c.cy = kCy;
  c.width = kWidth;
  c.height = kHeight;
  c.near = 0.05;
  c.far = 10.0;
  return c;  // wMc = I: world coordinates are the camera's
}

Eigen::Vector2d project(const Vector3& cP) { return {kCx + kF * cP.x() / cP.z(), kCy + kF * cP.y() / cP.z()}; }
Eigen::Vector2d normalized(const Eigen::Vector2d& uv) { return {(uv.x() - kCx) / kF, (uv.y() - kCy) / kF}; }

// The target: a light plate (Box 0.3 x 0.3 x 0.005, grey 0.75) whose front
// face is o's z = 0 plane, seen from o's -z side, marks painted on that face.
render::DrawList plate_scene(const Pose& cMo) {
  render::DrawList scene;
  scene.background = Vector3(0.55, 0.65, 0.8);
  scene.light.direction = Vector3::UnitZ();  // along the optical axis
  scene.light.ambient = 0.2;
  scene.objects.push_back({render::Box{Vector3(0.3, 0.3, 0.005)}, cMo * Eigen::Translation3d(0.0, 0.0, 0.0025),
                           Vector3::Constant(0.75), 1});
  return scene;
}

// Eight dots, no two alike in their neighbours (o frame, on the face).
const std::vector<Vector3> kDots = {{-0.1, -0.1, 0},   {0.1, -0.1, 0},  {0.1, 0.1, 0},    {-0.1, 0.1, 0},
                                    {0.0, -0.06, 0.0}, {0.06, 0.02, 0}, {-0.04, 0.05, 0}, {-0.11, 0.0, 0}};

render::DrawList dot_scene(const Pose& cMo) {
  render::DrawList scene = plate_scene(cMo);
  for (std::size_t k = 0; k < kDots.size(); ++k) {
    scene.objects.push_back(
        {render::Disc{kDots[k], -Vector3::UnitZ(), kDotRadius}, cMo, kMarkColour, static_cast<std::uint32_t>(10 + k)});
  }
  return scene;
}

const Pose kFrontal = pose_from_translation_theta_u(Vector3(0.01, -0.015, 0.8), Vector3(0.02, -0.03, 0.1));
const Pose kTilted = pose_from_translation_theta_u(Vector3(-0.02, 0.01, 0.8), Vector3(0.45, -0.3, 0.2));  // ~31 deg

// Centroid and area (pixels) of a simple polygon, by the shoelace formula.
std::pair<Eigen::Vector2d, double> polygon_centroid(const std::vector<Eigen::Vector2d>& p) {
  double a = 0.0;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (std::size_t k = 0; k < p.size(); ++k) {
    const Eigen::Vector2d &p0 = p[k], &p1 = p[(k + 1) % p.size()];
    const double cross = p0.x() * p1.y() - p1.x() * p0.y();
    a += cross;
    c += cross * (p0 + p1);
  }
  return {c / (3.0 * a), std::abs(0.5 * a)};
}

// The exact image of a dot: its rim (a 720-gon) projected. Its centroid is
// what find_dots measures; the projection of the disc's centre differs by perspective.
std::pair<Eigen::Vector2d, double> dot_image(const Pose& cMo, const Vector3& centre) {
  std::vector<Eigen::Vector2d> rim;
  for (int k = 0; k < 720; ++k) {
    const double a = 2.0 * M_PI * k / 720.0;
    rim.push_back(project(cMo * (centre + kDotRadius * Vector3(std::cos(a), std::sin(a), 0.0))));
  }
  return polygon_centroid(rim);
}

std::vector<Eigen::Vector2d> projected_dots(const Pose& cMo) {
  std::vector<Eigen::Vector2d> p;
  for (const Vector3& d : kDots) p.push_back(project(cMo * d));
  return p;
}

ColourView view_of(const render::Image<std::uint8_t>& image) {
  return {image.width, image.height, image.stride, image.pixels.data()};
}
ColourView view_of(const std::vector<std::uint8_t>& rgb, int width, int height) {
  return {width, height, 3 * static_cast<std::size_t>(width), rgb.data()};
}
IdView view_of(const render::Image<std::uint32_t>& image) {
  return {image.width, image.height, image.stride * sizeof(std::uint32_t), image.pixels.data()};
}

double rotation_error_deg(const Matrix3& a, const Matrix3& b) {
  return theta_u_from_rotation(a.transpose() * b).norm() * 180.0 / M_PI;
}

class VisionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    try {
      renderer_ = render::make_egl_renderer();
    } catch (const render::RenderError& e) {
      GTEST_SKIP() << e.what();
    }
  }
  render::Frame render(const render::DrawList& scene) {
    render::Frame frame;
    renderer_->render(scene, camera(), frame);
    return frame;
  }
  std::unique_ptr<render::Renderer> renderer_;
};

// Each of the dots of a frontal and of a tilted plate: found, and its
// centroid within 0.1 px of the centroid of its exact image (and of the
// projection of its centre, but for the perspective offset between the two);
// the area within 3 % of the image's.
TEST_F(VisionTest, DotsAreWithinATenthOfAPixelOfTheProjection) {
  for (const Pose& cMo : {kFrontal, kTilted}) {
    const render::Frame frame = render(dot_scene(cMo));
    const std::vector<Dot> dots = find_dots(view_of(frame.colour));
    ASSERT_EQ(dots.size(), kDots.size());
    const auto matched = match_dots(projected_dots(cMo), dots, 5.0);
    double worst_image = 0.0, worst_centre = 0.0, worst_bias = 0.0;
    for (std::size_t k = 0; k < kDots.size(); ++k) {
      ASSERT_TRUE(matched[k]) << "dot " << k;
      const auto [image_centroid, image_area] = dot_image(cMo, kDots[k]);
      const Eigen::Vector2d centre = project(cMo * kDots[k]);
      worst_image = std::max(worst_image, (*matched[k] - image_centroid).norm());
      worst_centre = std::max(worst_centre, (*matched[k] - centre).norm());
      worst_bias = std::max(worst_bias, (image_centroid - centre).norm());
      EXPECT_LT((*matched[k] - image_centroid).norm(), 0.1) << "dot " << k;
      // The image centroid of a tilted disc is off its centre's projection by perspective alone.
      EXPECT_LT((*matched[k] - centre).norm(), 0.1 + (image_centroid - centre).norm()) << "dot " << k;
      const auto dot = std::find_if(dots.begin(), dots.end(), [&](const Dot& d) { return d.centroid == *matched[k]; });
      EXPECT_NEAR(dot->area, image_area, 0.03 * image_area) << "dot " << k;
    }
    std::printf(
        "dots: worst error %.4f px to the image centroid, %.4f px to the centre's projection (perspective "
        "offset of the image centroid %.4f px)\n",
        worst_image, worst_centre, worst_bias);
  }
}

// Dots followed from one image to the next (the last measure as the
// prediction), a predicted dot with no dot near it, and a dot cut by the
// image border, which is not measured.
TEST_F(VisionTest, MatchDotsFollowsTheDotsAndReportsTheMissingOnes) {
  const Pose moved = kTilted * se3_exp((Vector6() << 0.01, -0.005, 0.004, 0.01, -0.015, 0.02).finished());
  const std::vector<Dot> first = find_dots(view_of(render(dot_scene(kTilted)).colour));
  const std::vector<Dot> second = find_dots(view_of(render(dot_scene(moved)).colour));
  const auto start = match_dots(projected_dots(kTilted), first, 5.0);
  std::vector<Eigen::Vector2d> predicted;
  for (const auto& p : start) {
    ASSERT_TRUE(p);
    predicted.push_back(*p);
  }
  predicted.push_back(project(kTilted * Vector3(0.05, 0.08, 0.0)));  // no dot there
  const auto next = match_dots(predicted, second, 20.0);
  ASSERT_EQ(next.size(), kDots.size() + 1);
  for (std::size_t k = 0; k < kDots.size(); ++k) {
    ASSERT_TRUE(next[k]) << "dot " << k;
    EXPECT_LT((*next[k] - project(moved * kDots[k])).norm(), 0.15) << "dot " << k;
  }
  EXPECT_FALSE(next.back());

  // Dot 7, at o's x = -0.11, centred 2 px from the left border: cut, dropped.
  const double tx = (2.0 - kCx) * 0.8 / kF + 0.11;
  const Pose edge = pose_from_translation_theta_u(Vector3(tx, 0.0, 0.8), Vector3::Zero());
  const std::vector<Dot> cut = find_dots(view_of(render(dot_scene(edge)).colour));
  EXPECT_EQ(cut.size(), kDots.size() - 1);
  const auto at_edge = match_dots(projected_dots(edge), cut, 15.0);
  for (std::size_t k = 0; k < kDots.size(); ++k) {
    EXPECT_EQ(at_edge[k].has_value(), k != 7) << "dot " << k;
  }

  // One to one: two points near one dot, the nearer takes it.
  const std::vector<Dot> one = {Dot{Eigen::Vector2d(10, 10), 50.0, 1}};
  const auto shared = match_dots({Eigen::Vector2d(12, 10), Eigen::Vector2d(11, 10)}, one, 5.0);
  EXPECT_FALSE(shared[0]);
  ASSERT_TRUE(shared[1]);
  EXPECT_EQ(*shared[1], Eigen::Vector2d(10, 10));
}

// Strips 8 mm wide along the sides of a 0.2 m square (crossing at its
// corners): each centre line within 0.05 px (at the segment's ends) and
// 1e-3 rad of the projected side, from a prediction 1.5 px and 0.01 rad off.
TEST_F(VisionTest, FitLineFindsTheStripsCentreLines) {
  const std::vector<Vector3> corner = {{-0.1, -0.1, 0}, {0.1, -0.1, 0}, {0.1, 0.1, 0}, {-0.1, 0.1, 0}};
  const double half_width = 0.004;
  for (const Pose& cMo : {kFrontal, kTilted}) {
    render::DrawList scene = plate_scene(cMo);
    for (std::size_t k = 0; k < 4; ++k) {
      const Vector3 a = corner[k], b = corner[(k + 1) % 4];
      const Vector3 along = (b - a).normalized() * half_width, across = Vector3::UnitZ().cross(along);
      scene.objects.push_back(
          {render::Polygon{{a - along - across, b + along - across, b + along + across, a - along + across}}, cMo,
           kMarkColour, static_cast<std::uint32_t>(20 + k)});
    }
    const render::Frame frame = render(scene);
    double worst_distance = 0.0, worst_angle = 0.0;
    for (std::size_t k = 0; k < 4; ++k) {
      const Eigen::Vector2d pa = project(cMo * corner[k]), pb = project(cMo * corner[(k + 1) % 4]);
      const Eigen::Vector2d d = (pb - pa).normalized(), n(-d.y(), d.x());
      const ImageLine truth{n.dot(pa), std::atan2(n.y(), n.x())};
      const ImageLine predicted{truth.rho + 1.5, truth.theta + 0.01};
      const Eigen::Vector2d a = pa + Eigen::Vector2d(1.0, -1.0), b = pb - Eigen::Vector2d(0.5, 0.5);  // predicted too
      const auto line = fit_line(view_of(frame.colour), predicted, a, b, 8.0);
      ASSERT_TRUE(line) << "side " << k;
      EXPECT_LE(std::abs(line->theta - predicted.theta), M_PI / 2) << "side " << k;
      const Eigen::Vector2d fitted(std::cos(line->theta), std::sin(line->theta));
      for (const Eigen::Vector2d& p : {pa, pb}) {
        const double distance = std::abs(fitted.dot(p) - line->rho);
        worst_distance = std::max(worst_distance, distance);
        EXPECT_LT(distance, 0.05) << "side " << k;
      }
      worst_angle = std::max(worst_angle, std::abs(line->theta - truth.theta));
      EXPECT_NEAR(line->theta, truth.theta, 1e-3) << "side " << k;

      // The other representative of the prediction gives the other of the line.
      const auto flipped =
          fit_line(view_of(frame.colour), ImageLine{-predicted.rho, predicted.theta + M_PI}, a, b, 8.0);
      ASSERT_TRUE(flipped);
      EXPECT_NEAR(flipped->theta, line->theta + M_PI, 1e-9);
      EXPECT_NEAR(flipped->rho, -line->rho, 1e-6);
    }
    std::printf("lines: worst distance %.4f px at the segments' ends, worst angle %.2e rad\n", worst_distance,
                worst_angle);
  }
  // A band with no strip in it.
  const render::Frame empty = render(plate_scene(kFrontal));
  EXPECT_FALSE(fit_line(view_of(empty.colour), ImageLine{240.0, M_PI / 2}, {250, 240}, {390, 240}, 8.0));
}

// A filled non-convex pentagon on the tilted plate: its moments against the
// exact moments of the polygon of its projected vertices (the image of a
// planar polygon), from the colour image and from the segmentation.
TEST_F(VisionTest, RegionMomentsMatchTheProjectedPolygon) {
  const std::vector<Vector3> pentagon = {
      {-0.06, -0.05, 0}, {0.07, -0.06, 0}, {0.05, 0.03, 0}, {0.0, 0.0, 0}, {-0.05, 0.07, 0}};
  const auto scene_at = [&](const Pose& cMo) {
    render::DrawList scene = plate_scene(cMo);
    scene.objects.push_back({render::Polygon{pentagon}, cMo, kMarkColour, 30});
    return scene;
  };
  const render::Frame frame = render(scene_at(kTilted));
  std::vector<Eigen::Vector2d> image;
  for (const Vector3& p : pentagon) image.push_back(normalized(project(kTilted * p)));
  const Moments truth = Moments::of_polygon(image, 3);

  const auto check = [&](const std::optional<std::vector<double>>& m, const char* what) {
    ASSERT_TRUE(m) << what;
    ASSERT_EQ(m->size(), 10u) << what;
    const double a = (*m)[moment_index(0, 0)];
    const double xg = (*m)[moment_index(1, 0)] / a, yg = (*m)[moment_index(0, 1)] / a;
    EXPECT_NEAR(a, truth.m(0, 0), 0.005 * truth.m(0, 0)) << what;
    EXPECT_NEAR(xg, truth.xg(), 1e-4) << what;
    EXPECT_NEAR(yg, truth.yg(), 1e-4) << what;
    const double mu20 = (*m)[moment_index(2, 0)] - a * xg * xg, mu02 = (*m)[moment_index(0, 2)] - a * yg * yg;
    const double mu11 = (*m)[moment_index(1, 1)] - a * xg * yg;
    const double scale = truth.mu(2, 0) + truth.mu(0, 2);
    EXPECT_NEAR(mu20, truth.mu(2, 0), 0.01 * scale) << what;
    EXPECT_NEAR(mu11, truth.mu(1, 1), 0.01 * scale) << what;
    EXPECT_NEAR(mu02, truth.mu(0, 2), 0.01 * scale) << what;
    std::printf("moments (%s): area %+.3f %%, centroid (%+.2e, %+.2e), mu20 %+.3f %%\n", what,
                100.0 * (a / truth.m(0, 0) - 1.0), xg - truth.xg(), yg - truth.yg(),
                100.0 * (mu20 / truth.mu(2, 0) - 1.0));
  };
  check(region_moments(view_of(frame.colour), 3, kF, kF, kCx, kCy), "colour");
  check(region_moments(view_of(frame.segmentation), {30}, 3, kF, kF, kCx, kCy), "segmentation");

  // Partly out of the image: not measured.
  const Pose out = pose_from_translation_theta_u(Vector3(0.43, 0.0, 0.8), Vector3(0.45, -0.3, 0.2));
  const render::Frame cut = render(scene_at(out));
  EXPECT_FALSE(region_moments(view_of(cut.colour), 3, kF, kF, kCx, kCy));
  EXPECT_FALSE(region_moments(view_of(cut.segmentation), {30}, 3, kF, kF, kCx, kCy));
  EXPECT_FALSE(region_moments(view_of(frame.colour), kMaxMomentOrder + 1, kF, kF, kCx, kCy));
  EXPECT_FALSE(region_moments(view_of(frame.segmentation), {99}, 3, kF, kF, kCx, kCy));
}

// The pose of the tilted plate from its eight rendered dots.
TEST_F(VisionTest, PoseFromRenderedDots) {
  const render::Frame frame = render(dot_scene(kTilted));
  const auto matched = match_dots(projected_dots(kTilted), find_dots(view_of(frame.colour)), 5.0);
  std::vector<Eigen::Vector2d> x;
  for (const auto& p : matched) {
    ASSERT_TRUE(p);
    x.push_back(normalized(*p));
  }
  const Pose guess = kTilted * se3_exp((Vector6() << 0.01, 0.01, -0.02, 0.03, -0.02, 0.02).finished());
  struct Case {
    const char* name;
    PnpMethod method;
    const Pose* guess;
  };
  for (const Case& c : {Case{"ippe", PnpMethod::Ippe, nullptr}, Case{"iterative", PnpMethod::Iterative, &guess},
                        Case{"iterative, no guess", PnpMethod::Iterative, nullptr}}) {
    const std::optional<Pose> cMo = pose_from_points(kDots, x, c.method, c.guess);
    ASSERT_TRUE(cMo) << c.name;
    const double dt = (cMo->translation() - kTilted.translation()).norm();
    const double dr = rotation_error_deg(cMo->linear(), kTilted.linear());
    EXPECT_LT(dt, 1e-3) << c.name;
    EXPECT_LT(dr, 0.1) << c.name;
    std::printf("pose (%s): translation %.3f mm, rotation %.4f deg\n", c.name, 1e3 * dt, dr);
  }
}

// ------------------------------------------------------ without a renderer --

TEST(VisionPoseFromPoints, RefusesWhatItCannotSolve) {
  std::vector<Vector3> X = kDots;
  std::vector<Eigen::Vector2d> x;
  for (const Vector3& p : X) x.push_back(normalized(project(kTilted * p)));
  const auto exact = pose_from_points(X, x, PnpMethod::Ippe);
  ASSERT_TRUE(exact);
  EXPECT_LT((exact->matrix() - kTilted.matrix()).norm(), 1e-9);
  X[2].z() = 0.05;  // no longer planar
  EXPECT_FALSE(pose_from_points(X, x, PnpMethod::Ippe));
  EXPECT_FALSE(pose_from_points({kDots.begin(), kDots.begin() + 3}, {x.begin(), x.begin() + 3}, PnpMethod::Ippe));
  EXPECT_FALSE(pose_from_points(kDots, {x.begin(), x.begin() + 5}, PnpMethod::Iterative));
  x[0].x() = std::nan("");
  EXPECT_FALSE(pose_from_points(kDots, x, PnpMethod::Iterative));
}

// Two views of a planar target, exact: the motion of the desired camera to
// the current one, the plane's normal and Z/Z* [6.73] of point 0 to 1e-9.
TEST(VisionHomographyMotion, RecoversTheMotionOfExactViews) {
  const std::vector<Vector3> oP = {{-0.1, -0.1, 0}, {0.12, -0.08, 0}, {0.09, 0.11, 0},
                                   {-0.1, 0.1, 0},  {0.02, -0.03, 0}, {-0.05, 0.04, 0}};
  const Pose cdMo = pose_from_translation_theta_u(Vector3(0.02, -0.01, 0.7), Vector3(0.1, -0.05, 0.02));
  // Far, and near the goal (0.1 mm, 0.01 deg: |H^T H - I| ~ 1e-4, which
  // cv::decomposeHomographyMat would call a pure rotation).
  const Pose near_goal = se3_exp((Vector6() << 1e-4, -5e-5, 8e-5, 1e-4, 1.5e-4, -1e-4).finished()) * cdMo;
  for (const Pose& cMo :
       {pose_from_translation_theta_u(Vector3(0.1, 0.05, 1.1), Vector3(0.3, 0.4, -0.6)),
        pose_from_translation_theta_u(Vector3(-0.05, 0.02, 0.6), Vector3(-0.2, 0.1, 1.2)), near_goal}) {
    std::vector<Eigen::Vector2d> x, xd;
    for (const Vector3& p : oP) {
      x.push_back((cMo * p).hnormalized());
      xd.push_back((cdMo * p).hnormalized());
    }
    const Pose cdMc = cdMo * inverse(cMo);
    Vector3 n_star = cdMo.linear().col(2);  // o's z in the desired frame
    double d_star = n_star.dot(cdMo.translation());
    if (d_star < 0.0) {
      n_star = -n_star;
      d_star = -d_star;
    }
    const auto motion = homography_motion(x, xd, Vector3(0.1, 0.0, 1.0));
    ASSERT_TRUE(motion);
    EXPECT_LT((motion->cdRc - cdMc.linear()).norm(), 1e-9);
    EXPECT_LT((motion->t_over_d - cdMc.translation() / d_star).norm(), 1e-9);
    EXPECT_LT((motion->normal - n_star).norm(), 1e-9);
    EXPECT_NEAR(motion->Z_over_Zstar_of_point0, (cMo * oP[0]).z() / (cdMo * oP[0]).z(), 1e-9);
  }

  // Degenerate: points on a line, too few, sizes that differ.
  std::vector<Eigen::Vector2d> line, line_d;
  for (int k = 0; k < 5; ++k) {
    line.emplace_back(0.01 * k, 0.02 * k);
    line_d.emplace_back(0.015 * k, -0.01 * k);
  }
  EXPECT_FALSE(homography_motion(line, line_d, Vector3::UnitZ()));
  const std::vector<Eigen::Vector2d> three = {{0, 0}, {0.1, 0}, {0, 0.1}};
  EXPECT_FALSE(homography_motion(three, three, Vector3::UnitZ()));
  const std::vector<Eigen::Vector2d> four = {{0, 0}, {0.1, 0}, {0, 0.1}, {0.1, 0.12}};
  EXPECT_FALSE(homography_motion(four, three, Vector3::UnitZ()));
  // Views that are the same: no motion, the plane not seen (the expected normal comes back).
  const auto still = homography_motion(four, four, Vector3(0.0, 0.0, 2.0));
  ASSERT_TRUE(still);
  EXPECT_LT((still->cdRc - Matrix3::Identity()).norm(), 1e-12);
  EXPECT_LT(still->t_over_d.norm(), 1e-12);
  EXPECT_LT((still->normal - Vector3::UnitZ()).norm(), 1e-12);
  EXPECT_NEAR(still->Z_over_Zstar_of_point0, 1.0, 1e-12);
}

TEST(VisionNoisyCopy, IsDeterministicAndHasTheSigmaAskedFor) {
  const int w = 200, h = 150;
  const std::vector<std::uint8_t> flat(3 * w * h, 100);
  const ImageNoise noise{5.0, 0.0};
  const auto a = noisy_copy(view_of(flat, w, h), noise, 7), b = noisy_copy(view_of(flat, w, h), noise, 7);
  const auto c = noisy_copy(view_of(flat, w, h), noise, 8);
  ASSERT_EQ(a.size(), flat.size());
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  double sum = 0.0, sum2 = 0.0;
  for (const std::uint8_t v : a) {
    sum += v - 100.0;
    sum2 += (v - 100.0) * (v - 100.0);
  }
  const double n = static_cast<double>(a.size()), mean = sum / n;
  EXPECT_NEAR(mean, 0.0, 0.05);
  EXPECT_NEAR(std::sqrt(sum2 / n - mean * mean), 5.0, 0.1);  // rounding adds 1/12 to the variance

  // A blurred bright column spreads as the Gaussian: its second moment is sigma^2.
  std::vector<std::uint8_t> column(3 * w * h, 0);
  for (int j = 0; j < h; ++j)
    for (int ch = 0; ch < 3; ++ch) column[static_cast<std::size_t>(3 * (j * w + 100) + ch)] = 255;
  const auto blurred = noisy_copy(view_of(column, w, h), ImageNoise{0.0, 2.0}, 1);
  double m0 = 0.0, m2 = 0.0;
  for (int i = 0; i < w; ++i) {
    const double v = blurred[static_cast<std::size_t>(3 * (75 * w + i))];
    m0 += v;
    m2 += v * (i - 100.0) * (i - 100.0);
  }
  EXPECT_NEAR(std::sqrt(m2 / m0), 2.0, 0.05);

  EXPECT_TRUE(noisy_copy(view_of(flat, w, h), ImageNoise{-1.0, 0.0}, 1).empty());
  EXPECT_TRUE(noisy_copy(ColourView{w, h, 3 * w, nullptr}, noise, 1).empty());
}

TEST_F(VisionTest, DotsStayWithinAThirdOfAPixelUnderNoise) {
  for (const Pose& cMo : {kFrontal, kTilted}) {
    const render::Frame frame = render(dot_scene(cMo));
    const auto noisy = noisy_copy(view_of(frame.colour), ImageNoise{5.0, 0.0}, 42);
    const auto matched = match_dots(projected_dots(cMo), find_dots(view_of(noisy, kWidth, kHeight)), 5.0);
    double worst = 0.0;
    for (std::size_t k = 0; k < kDots.size(); ++k) {
      ASSERT_TRUE(matched[k]) << "dot " << k;
      const double e = (*matched[k] - dot_image(cMo, kDots[k]).first).norm();
      worst = std::max(worst, e);
      EXPECT_LT(e, 0.3) << "dot " << k;
    }
    std::printf("dots, pixel_sigma 5: worst error %.4f px\n", worst);
  }
}

TEST(VisionViews, BadImagesGiveNothing) {
  const std::vector<std::uint8_t> rgb(3 * 10 * 10, 200);
  const ColourView null{10, 10, 30, nullptr}, short_stride{10, 10, 20, rgb.data()}, empty{0, 10, 30, rgb.data()};
  for (const ColourView& v : {null, short_stride, empty}) {
    EXPECT_TRUE(find_dots(v).empty());
    EXPECT_FALSE(fit_line(v, ImageLine{5, 0}, {5, 0}, {5, 9}, 3.0));
    EXPECT_FALSE(region_moments(v, 2, kF, kF, kCx, kCy));
    EXPECT_TRUE(noisy_copy(v, ImageNoise{}, 1).empty());
    EXPECT_LT(dark_threshold(v), 0.0);
  }
  EXPECT_TRUE(find_dots(view_of(rgb, 10, 10)).empty());  // one grey level: no dot
  EXPECT_FALSE(region_moments(IdView{10, 10, 40, nullptr}, {1}, 2, kF, kF, kCx, kCy));
}

}  // namespace
}  // namespace servosim::vision
