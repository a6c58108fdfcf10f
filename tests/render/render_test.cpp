// The EGL renderer against the analytic pinhole projection u = cx + fx X/Z,
// v = cy + fy Y/Z [6.17] and against ray casts of the same shapes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <thread>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "servosim/math/se3.hpp"
#include "servosim/render/distortion.hpp"
#include "servosim/render/projection.hpp"
#include "servosim/render/renderer.hpp"
#include "servosim/render/texture.hpp"

namespace servosim::render {
namespace {

constexpr std::uint32_t kSheet = 9;

PinholeCamera camera_640x480() {
  PinholeCamera c;
  c.fx = c.fy = 800.0;
  c.cx = 320.0;
  c.cy = 240.0;
  c.width = 640;
  c.height = 480;
  c.near = 0.05;
  c.far = 10.0;
  // Away from the world's origin, turned: the renderer must use wMc.
  c.wMc = pose_from_translation_theta_u(Vector3(0.4, -0.3, 1.2), Vector3(0.3, -0.5, 0.2));
  return c;
}

Eigen::Vector2d project(const PinholeCamera& c, const Vector3& cP) {
  return {c.cx + c.fx * cP.x() / cP.z(), c.cy + c.fy * cP.y() / cP.z()};
}

// The ray through the centre of pixel (i, j), in the camera frame, with z = 1.
Vector3 pixel_ray(const PinholeCamera& c, int i, int j) { return {(i - c.cx) / c.fx, (j - c.cy) / c.fy, 1.0}; }

// Mean pixel coordinates of the pixels with this id: a sub-pixel centroid.
std::optional<Eigen::Vector2d> centroid(const Image<std::uint32_t>& seg, std::uint32_t id, int* count = nullptr) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int n = 0;
  for (int v = 0; v < seg.height; ++v) {
    for (int u = 0; u < seg.width; ++u) {
      if (seg.at(u, v) == id) {
        sum += Eigen::Vector2d(u, v);
        ++n;
      }
    }
  }
  if (count != nullptr) *count = n;
  if (n == 0) return std::nullopt;
  return sum / n;
}

// A white square sheet facing the camera at depth Z, four black dots of radius 1 cm on it.
struct DotTarget {
  std::vector<Vector3> cP;  // dot centres in the camera frame
  DrawList scene;
};

// A white square sheet (id kSheet) of half side s centred on `centre`, normal
// n, in the camera's frame, alone in its DrawList.
DrawList tilted_sheet(const PinholeCamera& camera, const Vector3& centre, const Vector3& n, double s) {
  const Vector3 e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  DrawList list;
  list.objects.push_back({Polygon{{centre - s * e1 - s * e2, centre + s * e1 - s * e2, centre + s * e1 + s * e2,
                                   centre - s * e1 + s * e2}},
                          camera.wMc, Vector3::Ones(), kSheet});
  return list;
}

DotTarget dot_target(const PinholeCamera& camera, double Z, bool with_sheet = true) {
  DotTarget t;
  t.cP = {{-0.087, -0.093, Z}, {0.113, -0.071, Z}, {0.094, 0.1047, Z}, {-0.1023, 0.0861, Z}};
  const Pose wMo = camera.wMc;  // the target's frame is the camera's: coordinates in the camera frame
  if (with_sheet) {
    Object sheet{Polygon{{{-0.2, -0.2, Z}, {0.2, -0.2, Z}, {0.2, 0.2, Z}, {-0.2, 0.2, Z}}}, wMo, Vector3::Ones(),
                 kSheet};
    t.scene.objects.push_back(sheet);
  }
  for (std::size_t k = 0; k < t.cP.size(); ++k) {
    t.scene.objects.push_back(
        {Disc{t.cP[k], -Vector3::UnitZ(), 0.01}, wMo, Vector3::Zero(), static_cast<std::uint32_t>(k + 1)});
  }
  return t;
}

class RenderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    try {
      renderer_ = make_egl_renderer();
    } catch (const RenderError& e) {
      GTEST_SKIP() << e.what();
    }
  }
  Frame render(const DrawList& scene, const PinholeCamera& camera) {
    Frame frame;
    renderer_->render(scene, camera, frame);
    return frame;
  }
  std::unique_ptr<Renderer> renderer_;
};

// Each dot of a sheet facing the camera, three ways:
// - the segmentation's centroid (ids are sampled at pixel centres) equals the
//   centroid of the pixel centres inside the ideal image of the disc, an
//   axis-aligned ellipse of radii fx r / Z, fy r / Z: the rasterization is
//   exact; that binary centroid itself strays up to ~0.15 px from the
//   projection at these radii (~9 px), by digitization alone;
// - the grey-level centroid of the anti-aliased colour image (weights: how
//   much darker than the sheet) is within 0.1 px of the projection u = cx + fx X/Z.
void expect_dots_at_projection(const DotTarget& target, const PinholeCamera& camera, const Frame& frame) {
  const double sheet = frame.colour.at(camera.width / 2, camera.height / 2, 0);  // between the dots
  ASSERT_GT(sheet, 100.0);
  for (std::size_t k = 0; k < target.cP.size(); ++k) {
    const std::uint32_t id = static_cast<std::uint32_t>(k + 1);
    const Eigen::Vector2d p = project(camera, target.cP[k]);
    const double rx = camera.fx * 0.01 / target.cP[k].z(), ry = camera.fy * 0.01 / target.cP[k].z();
    const int u0 = static_cast<int>(p.x() - rx) - 3, u1 = static_cast<int>(p.x() + rx) + 3;
    const int v0 = static_cast<int>(p.y() - ry) - 3, v1 = static_cast<int>(p.y() + ry) + 3;

    int n = 0, n_ideal = 0;
    const auto c = centroid(frame.segmentation, id, &n);
    ASSERT_TRUE(c) << "dot " << id << " not drawn";
    Eigen::Vector2d ideal = Eigen::Vector2d::Zero(), grey = Eigen::Vector2d::Zero();
    double mass = 0.0;
    for (int v = v0; v <= v1; ++v) {
      for (int u = u0; u <= u1; ++u) {
        if (std::pow((u - p.x()) / rx, 2) + std::pow((v - p.y()) / ry, 2) < 1.0) {
          ideal += Eigen::Vector2d(u, v);
          ++n_ideal;
        }
        const double w = std::clamp((sheet - frame.colour.at(u, v, 0)) / sheet, 0.0, 1.0);
        grey += w * Eigen::Vector2d(u, v);
        mass += w;
      }
    }
    ideal /= n_ideal;
    grey /= mass;
    EXPECT_NEAR((*c - ideal).norm(), 0.0, 0.04)
        << "dot " << id << ": " << c->transpose() << " vs " << ideal.transpose();
    EXPECT_NEAR(n, n_ideal, 2) << "dot " << id;
    EXPECT_NEAR((*c - p).norm(), 0.0, 0.15) << "dot " << id;
    EXPECT_NEAR(grey.x(), p.x(), 0.1) << "dot " << id;
    EXPECT_NEAR(grey.y(), p.y(), 0.1) << "dot " << id;
    EXPECT_NEAR(mass, M_PI * rx * ry, 0.02 * M_PI * rx * ry) << "dot " << id;  // its area, in pixels
  }
}

TEST(Projection, MapsPixelCentresToWindowCoordinates) {
  const PinholeCamera c = camera_640x480();
  const Eigen::Matrix4d P = gl_projection(c);
  const Vector3 X(0.12, -0.07, 0.9);
  const Eigen::Vector4d clip = P * X.homogeneous();
  const Eigen::Vector3d ndc = clip.head<3>() / clip.w();
  // Window coordinates are u + 0.5, v + 0.5: pixel (i, j) is sampled at (i + 0.5, j + 0.5).
  EXPECT_NEAR(0.5 * (ndc.x() + 1.0) * c.width, project(c, X).x() + 0.5, 1e-9);
  EXPECT_NEAR(0.5 * (ndc.y() + 1.0) * c.height, project(c, X).y() + 0.5, 1e-9);
  EXPECT_NEAR(linear_depth(0.5 * (ndc.z() + 1.0), c.near, c.far), 0.9, 1e-12);
  EXPECT_NEAR(linear_depth(0.0, c.near, c.far), c.near, 1e-12);
  EXPECT_NEAR(linear_depth(1.0, c.near, c.far), c.far, 1e-9);
}

TEST_F(RenderTest, DotCentroidsMatchTheProjectionWithinATenthOfAPixel) {
  const PinholeCamera camera = camera_640x480();
  const DotTarget target = dot_target(camera, 0.8);
  const Frame frame = render(target.scene, camera);
  ASSERT_EQ(frame.segmentation.width, 640);
  ASSERT_EQ(frame.segmentation.height, 480);
  expect_dots_at_projection(target, camera, frame);
}

TEST_F(RenderTest, DepthIsTheMetricZ) {
  const PinholeCamera camera = camera_640x480();
  const DotTarget target = dot_target(camera, 0.8);
  const Frame frame = render(target.scene, camera);
  for (const Vector3& cP : target.cP) {
    const Eigen::Vector2d p = project(camera, cP);
    EXPECT_NEAR(frame.depth.at(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))), 0.8, 1e-3);
  }
  EXPECT_EQ(frame.depth.at(2, 2), std::numeric_limits<float>::infinity());  // beyond the sheet: nothing

  // A sheet turned by 50 deg: the depth of each pixel is where its ray meets the plane n . X = d.
  const Vector3 n = Eigen::AngleAxisd(50.0 * M_PI / 180.0, Vector3(0.6, 0.8, 0.0)) * Vector3::UnitZ();
  const Vector3 centre(0.02, -0.01, 0.9);
  const Frame f = render(tilted_sheet(camera, centre, n, 0.15), camera);
  int checked = 0;
  for (int j = 0; j < camera.height; j += 7) {
    for (int i = 0; i < camera.width; i += 7) {
      if (f.segmentation.at(i, j) != kSheet) continue;
      const Vector3 ray = pixel_ray(camera, i, j);
      EXPECT_NEAR(f.depth.at(i, j), n.dot(centre) / n.dot(ray), 1e-3) << i << ", " << j;
      ++checked;
    }
  }
  EXPECT_GT(checked, 500);
}

TEST_F(RenderTest, SegmentationNamesTheObjects) {
  const PinholeCamera camera = camera_640x480();
  const DotTarget target = dot_target(camera, 0.8);
  const Frame frame = render(target.scene, camera);
  EXPECT_EQ(frame.segmentation.at(320, 240), kSheet);  // between the dots
  EXPECT_EQ(frame.segmentation.at(2, 2), 0u);          // outside the sheet (it spans +-100 px)
  for (std::size_t k = 0; k < target.cP.size(); ++k) {
    const Eigen::Vector2d p = project(camera, target.cP[k]);
    EXPECT_EQ(frame.segmentation.at(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))), k + 1);
  }
}

TEST_F(RenderTest, DotsOnATiltedSheetAreNeverHiddenByIt) {
  const PinholeCamera camera = camera_640x480();
  // Sheet and dots turned together by 60 deg about the dots' centre line.
  const Pose tilt = Pose(Eigen::Translation3d(0, 0, 0.8) * Eigen::AngleAxisd(60.0 * M_PI / 180.0, Vector3::UnitY()) *
                         Eigen::Translation3d(0, 0, -0.8));
  DotTarget with = dot_target(camera, 0.8, true), without = dot_target(camera, 0.8, false);
  for (DrawList* scene : {&with.scene, &without.scene}) {
    for (Object& o : scene->objects) o.wMo = camera.wMc * tilt;
  }
  const Frame a = render(with.scene, camera), b = render(without.scene, camera);
  for (std::uint32_t id = 1; id <= 4; ++id) {
    int na = 0, nb = 0;
    centroid(a.segmentation, id, &na);
    centroid(b.segmentation, id, &nb);
    EXPECT_GT(nb, 50) << "dot " << id;
    EXPECT_EQ(na, nb) << "dot " << id;
  }
}

TEST_F(RenderTest, IntrinsicsMoveThePointsAsThePinholeModelPredicts) {
  PinholeCamera camera = camera_640x480();
  camera.fx = 610.0;
  camera.fy = 705.0;
  camera.cx = 300.3;
  camera.cy = 250.7;
  const DotTarget target = dot_target(camera, 0.8);
  expect_dots_at_projection(target, camera, render(target.scene, camera));

  // Another image size, the principal point off-centre.
  camera.width = 800;
  camera.height = 600;
  camera.fx = 910.0;
  camera.fy = 890.0;
  camera.cx = 431.25;
  camera.cy = 287.6;
  expect_dots_at_projection(target, camera, render(target.scene, camera));
}

// Compares a rendered object with ray casts through every pixel centre:
// `hit` gives the ray parameter t along (x, y, 1) in the camera frame, its Z.
// A pixel may differ only on the silhouette (a neighbour with the other answer).
void expect_matches_ray_cast(const Frame& frame, const PinholeCamera& camera, std::uint32_t id,
                             const std::function<std::optional<double>(const Vector3& ray)>& hit) {
  const int w = camera.width, h = camera.height;
  std::vector<std::optional<double>> truth(static_cast<std::size_t>(w * h));
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) truth[static_cast<std::size_t>(j * w + i)] = hit(pixel_ray(camera, i, j));
  int inside = 0, wrong = 0;
  for (int j = 1; j + 1 < h; ++j) {
    for (int i = 1; i + 1 < w; ++i) {
      const auto& t = truth[static_cast<std::size_t>(j * w + i)];
      bool boundary = false;
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di)
          boundary |= truth[static_cast<std::size_t>((j + dj) * w + i + di)].has_value() != t.has_value();
      if (boundary) continue;
      const bool drawn = frame.segmentation.at(i, j) == id;
      if (drawn != t.has_value()) ++wrong;
      if (t && drawn) {
        ++inside;
        EXPECT_NEAR(frame.depth.at(i, j), *t, 1e-3) << i << ", " << j;
      }
    }
  }
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(inside, 1000);
}

TEST_F(RenderTest, BoxSilhouetteAndDepthMatchRayCasts) {
  const PinholeCamera camera = camera_640x480();
  const Vector3 size(0.12, 0.08, 0.05);
  const Pose cMo = pose_from_translation_theta_u(Vector3(0.05, -0.03, 0.7), Vector3(0.4, 0.3, 0.5));
  DrawList scene;
  scene.objects.push_back({Box{size}, camera.wMc * cMo, Vector3(0.2, 0.6, 0.9), 7});
  const Frame frame = render(scene, camera);
  const Pose oMc = cMo.inverse();
  expect_matches_ray_cast(frame, camera, 7, [&](const Vector3& ray) -> std::optional<double> {
    const Vector3 o = oMc.translation(), d = oMc.linear() * ray;
    double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {  // slabs
      const double ta = (-0.5 * size[a] - o[a]) / d[a], tb = (0.5 * size[a] - o[a]) / d[a];
      t0 = std::max(t0, std::min(ta, tb));
      t1 = std::min(t1, std::max(ta, tb));
    }
    if (t0 > t1 || t1 < 0.0) return std::nullopt;
    return t0;
  });
}

TEST_F(RenderTest, SphereSilhouetteAndDepthMatchRayCasts) {
  const PinholeCamera camera = camera_640x480();
  const Vector3 c(-0.08, 0.05, 0.6);
  const double r = 0.06;
  DrawList scene;
  Pose cMo = Pose::Identity();
  cMo.translation() = c;
  scene.objects.push_back({Sphere{r}, camera.wMc * cMo, Vector3(0.9, 0.3, 0.2), 5});
  const Frame frame = render(scene, camera);
  expect_matches_ray_cast(frame, camera, 5, [&](const Vector3& ray) -> std::optional<double> {
    // |t ray - c|^2 = r^2, the nearer root
    const double a = ray.squaredNorm(), b = -2.0 * ray.dot(c), k = c.squaredNorm() - r * r;
    const double disc = b * b - 4.0 * a * k;
    if (disc < 0.0) return std::nullopt;
    return (-b - std::sqrt(disc)) / (2.0 * a);
  });
}

TEST_F(RenderTest, MeshCylinderAndPlaneAreDrawnAndOccludeByDepth) {
  const PinholeCamera camera = camera_640x480();
  DrawList scene;
  auto at = [&](const Vector3& t) {
    Pose cMo = Pose::Identity();
    cMo.translation() = t;
    return camera.wMc * cMo;
  };
  scene.objects.push_back({Plane{}, at(Vector3(0, 0, 2.0)), Vector3::Constant(0.5), 30});  // the whole background
  const Vector3 a(-0.1, -0.1, 0.9), b(0.1, -0.1, 0.9), c(0.0, 0.1, 1.1);
  scene.objects.push_back({TriangleMesh{{a, b, c}, {{0, 1, 2}}}, camera.wMc, Vector3(1, 0, 0), 31});
  // A cylinder across the view below the triangle, its axis along the camera's x: nearest at Z = 0.5 - r.
  const Pose cMcyl = Pose(Eigen::Translation3d(0.0, 0.1, 0.5) * Eigen::AngleAxisd(M_PI / 2, Vector3::UnitY()));
  scene.objects.push_back({Cylinder{0.03, 0.3}, camera.wMc * cMcyl, Vector3(0, 1, 0), 32});
  const Frame frame = render(scene, camera);

  EXPECT_EQ(frame.segmentation.at(5, 5), 30u);
  EXPECT_NEAR(frame.depth.at(5, 5), 2.0, 1e-3);
  expect_matches_ray_cast(frame, camera, 31, [&](const Vector3& ray) -> std::optional<double> {
    // Moeller-Trumbore, from the camera's centre.
    const Vector3 e1 = b - a, e2 = c - a, p = ray.cross(e2);
    const double det = e1.dot(p);
    const Vector3 s = -a;
    const double u = s.dot(p) / det;
    const Vector3 q = s.cross(e1);
    const double v = ray.dot(q) / det;
    if (u < 0.0 || v < 0.0 || u + v > 1.0) return std::nullopt;
    return e2.dot(q) / det;
  });
  const Eigen::Vector2d on_axis = project(camera, Vector3(0.0, 0.1, 0.5 - 0.03));
  const int i = static_cast<int>(std::lround(on_axis.x())), j = static_cast<int>(std::lround(on_axis.y()));
  EXPECT_EQ(frame.segmentation.at(i, j), 32u);
  EXPECT_NEAR(frame.depth.at(i, j), 0.47, 1e-3);
}

TEST_F(RenderTest, LambertShadingWithOneDirectionalLight) {
  const PinholeCamera camera = camera_640x480();
  DotTarget target = dot_target(camera, 0.8);
  // Light 60 deg off the sheet's normal (the sheet faces the camera: its lit side is -z of the camera).
  target.scene.light.direction = camera.wMc.linear() * Vector3(std::sin(M_PI / 3), 0.0, std::cos(M_PI / 3));
  target.scene.light.ambient = 0.2;
  target.scene.objects[0].colour = Vector3(1.0, 0.5, 0.25);
  const Frame frame = render(target.scene, camera);
  const double lambert = 0.2 + 0.8 * 0.5;
  EXPECT_NEAR(frame.colour.at(320, 240, 0), 255.0 * 1.0 * lambert, 1.0);
  EXPECT_NEAR(frame.colour.at(320, 240, 1), 255.0 * 0.5 * lambert, 1.0);
  EXPECT_NEAR(frame.colour.at(320, 240, 2), 255.0 * 0.25 * lambert, 1.0);
  EXPECT_EQ(frame.colour.at(2, 2, 0), 0);  // the background colour
}

// A context is current on one thread at a time: a renderer made on one
// thread renders on another, and two renderers render at once, each frame
// the same as the serial one's.
TEST_F(RenderTest, RenderersRenderOnOtherThreadsAndInParallel) {
  const PinholeCamera camera = camera_640x480();
  const DotTarget target = dot_target(camera, 0.8);
  const Frame serial = render(target.scene, camera);
  std::unique_ptr<Renderer> second = make_egl_renderer();
  Frame a, b;
  std::thread ta([&] {
    for (int k = 0; k < 3; ++k) renderer_->render(target.scene, camera, a);
  });
  std::thread tb([&] {
    for (int k = 0; k < 3; ++k) second->render(target.scene, camera, b);
  });
  ta.join();
  tb.join();
  for (const Frame* f : {&a, &b}) {
    EXPECT_EQ(f->colour.pixels, serial.colour.pixels);
    EXPECT_EQ(f->depth.pixels, serial.depth.pixels);
    EXPECT_EQ(f->segmentation.pixels, serial.segmentation.pixels);
  }
  renderer_->render(target.scene, camera, a);  // and back on this thread
  EXPECT_EQ(a.segmentation.pixels, serial.segmentation.pixels);
}

TEST_F(RenderTest, RefusesWhatItCannotDraw) {
  PinholeCamera camera = camera_640x480();
  Frame frame;
  DrawList bowtie;
  bowtie.objects.push_back(
      {Polygon{{{0, 0, 1}, {0.2, 0.2, 1}, {0.2, 0, 1}, {0, 0.1, 1}}}, Pose::Identity(), Vector3::Ones(), 3});
  try {
    renderer_->render(bowtie, camera, frame);
    FAIL() << "a self-crossing polygon was drawn";
  } catch (const RenderError& e) {
    EXPECT_NE(std::string(e.what()).find("object id 3: the polygon is not simple"), std::string::npos) << e.what();
  }
  DrawList mesh;
  mesh.objects.push_back({TriangleMesh{{Vector3::Zero()}, {{0, 1, 2}}}, Pose::Identity(), Vector3::Ones(), 4});
  EXPECT_THROW(renderer_->render(mesh, camera, frame), RenderError);
  camera.near = 0.0;
  EXPECT_THROW(renderer_->render(DrawList{}, camera, frame), RenderError);
}


// ---- lens distortion ----------------------------------------------------------

// The distorted image of a point: u = cx + fx x_d, x_d = distort(X/Z, Y/Z).
Eigen::Vector2d project_distorted(const PinholeCamera& c, const Vector3& cP) {
  const Eigen::Vector2d x_d = distort(Eigen::Vector2d(cP.x() / cP.z(), cP.y() / cP.z()), c.distortion);
  return {c.cx + c.fx * x_d.x(), c.cy + c.fy * x_d.y()};
}

// Dots out to the image's corners (~0.42 of the normalized field), where a
// barrel lens moves them by ~10 px, on a white sheet wider than the view.
DotTarget wide_dot_target(const PinholeCamera& camera, double Z) {
  DotTarget t;
  for (const auto& [x, y] : std::vector<std::pair<double, double>>{
           {0.33, 0.24}, {-0.31, 0.22}, {0.30, -0.25}, {-0.34, -0.23}, {0.02, -0.01}, {0.15, 0.06}, {-0.12, 0.17}})
    t.cP.emplace_back(x * Z, y * Z, Z);
  const double X = 0.6 * Z, Y = 0.45 * Z;
  t.scene.objects.push_back(
      {Polygon{{{-X, -Y, Z}, {X, -Y, Z}, {X, Y, Z}, {-X, Y, Z}}}, camera.wMc, Vector3::Ones(), kSheet});
  for (std::size_t k = 0; k < t.cP.size(); ++k)
    t.scene.objects.push_back(
        {Disc{t.cP[k], -Vector3::UnitZ(), 0.01}, camera.wMc, Vector3::Zero(), static_cast<std::uint32_t>(k + 1)});
  return t;
}

PinholeCamera distorted_camera(const Distortion& k) {
  PinholeCamera c = camera_640x480();
  c.cx = 316.4;  // off-centre: the canvas's principal point is shifted, its sub-pixel phase kept
  c.cy = 243.7;
  c.distortion = k;
  return c;
}

// Each dot's darkness-weighted centroid (as expect_dots_at_projection) is
// where Brown's model puts its centre, u = cx + fx x_d: the canvas, its
// resampling and the map agree with distort() to a small fraction of a pixel.
TEST_F(RenderTest, DistortedDotCentroidsAreWhereBrownsModelPutsThem) {
  for (const Distortion& k : {Distortion{-0.2, 0.05, 1e-3, -5e-4, 0.0}, Distortion{0.15, -0.02, -8e-4, 6e-4, 0.01}}) {
    const PinholeCamera camera = distorted_camera(k);
    const DotTarget target = wide_dot_target(camera, 0.8);
    const Frame frame = render(target.scene, camera);
    ASSERT_EQ(frame.colour.width, 640);
    ASSERT_EQ(frame.colour.height, 480);
    const double sheet = frame.colour.at(250, 330, 0);  // between the dots
    ASSERT_GT(sheet, 100.0);
    double worst = 0.0;
    for (std::size_t d = 0; d < target.cP.size(); ++d) {
      const Eigen::Vector2d p = project_distorted(camera, target.cP[d]);
      const Eigen::Vector2d pinhole = project(camera, target.cP[d]);
      const int r = 16;  // the dot's ~10 px radius and its anti-aliased edge
      Eigen::Vector2d grey = Eigen::Vector2d::Zero();
      double mass = 0.0;
      for (int v = static_cast<int>(p.y()) - r; v <= static_cast<int>(p.y()) + r; ++v) {
        for (int u = static_cast<int>(p.x()) - r; u <= static_cast<int>(p.x()) + r; ++u) {
          const double w = std::clamp((sheet - frame.colour.at(u, v, 0)) / sheet, 0.0, 1.0);
          grey += w * Eigen::Vector2d(u, v);
          mass += w;
        }
      }
      ASSERT_GT(mass, 100.0) << "dot " << d + 1 << " not drawn near " << p.transpose();
      grey /= mass;
      worst = std::max(worst, (grey - p).norm());
      EXPECT_NEAR(grey.x(), p.x(), 0.15) << "dot " << d + 1 << " (pinhole " << pinhole.transpose() << ")";
      EXPECT_NEAR(grey.y(), p.y(), 0.15) << "dot " << d + 1 << " (pinhole " << pinhole.transpose() << ")";
      EXPECT_EQ(frame.segmentation.at(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))),
                d + 1);
    }
    std::printf("distortion k1 = %g: worst dot centroid error %.4f px\n", k[0], worst);
    RecordProperty("worst_centroid_error_px_k1_" + std::to_string(k[0]), std::to_string(worst));
  }
}

// Depth is the Z of the point the pixel's undistorted ray meets, and the
// segmentation covers what that ray hits.
TEST_F(RenderTest, DistortedDepthIsTheZOfTheUndistortedRay) {
  const PinholeCamera camera = distorted_camera({-0.2, 0.05, 1e-3, -5e-4, 0.0});
  const Vector3 n = Eigen::AngleAxisd(30.0 * M_PI / 180.0, Vector3(0.6, 0.8, 0.0)) * Vector3::UnitZ();
  const Vector3 centre(0.01, -0.02, 0.9);
  const Frame f = render(tilted_sheet(camera, centre, n, 0.3), camera);
  int checked = 0;
  double worst = 0.0;
  for (int j = 0; j < camera.height; j += 5) {
    for (int i = 0; i < camera.width; i += 5) {
      if (f.segmentation.at(i, j) != kSheet) continue;
      const Eigen::Vector2d x =
          undistort(Eigen::Vector2d((i - camera.cx) / camera.fx, (j - camera.cy) / camera.fy), camera.distortion);
      const double Z = n.dot(centre) / n.dot(Vector3(x.x(), x.y(), 1.0));
      worst = std::max(worst, std::abs(f.depth.at(i, j) - Z));
      EXPECT_NEAR(f.depth.at(i, j), Z, 1e-3) << i << ", " << j;
      ++checked;
    }
  }
  EXPECT_GT(checked, 3000);
  std::printf("distorted depth: worst |Z - Z_ray| %.2e m over %d pixels\n", worst, checked);
}

// No distortion, no change: the pinhole path, bit for bit, also after the
// same renderer drew a distorted camera (its canvas, other framebuffers).
TEST_F(RenderTest, ZeroDistortionGivesTheSameBytesAsBefore) {
  const PinholeCamera camera = camera_640x480();
  const DotTarget target = dot_target(camera, 0.8);
  const Frame before = render(target.scene, camera);
  PinholeCamera distorted = camera;
  distorted.distortion = {-0.2, 0.05, 1e-3, -5e-4, 0.0};
  const Frame lens = render(target.scene, distorted);
  EXPECT_NE(lens.colour.pixels, before.colour.pixels);
  const Frame after = render(target.scene, camera);
  Frame fresh;
  make_egl_renderer()->render(target.scene, camera, fresh);
  for (const Frame* f : {&after, static_cast<const Frame*>(&fresh)}) {
    EXPECT_EQ(f->colour.pixels, before.colour.pixels);
    EXPECT_EQ(f->depth.pixels, before.depth.pixels);
    EXPECT_EQ(f->segmentation.pixels, before.segmentation.pixels);
  }
  // And a distorted camera again: its cached map gives the same frame.
  EXPECT_EQ(render(target.scene, distorted).colour.pixels, lens.colour.pixels);
}

TEST_F(RenderTest, RefusesANonFiniteDistortion) {
  PinholeCamera camera = camera_640x480();
  camera.distortion[1] = std::numeric_limits<double>::quiet_NaN();
  Frame frame;
  EXPECT_THROW(renderer_->render(DrawList{}, camera, frame), RenderError);
}

// ---- textures -------------------------------------------------------------------

// A scratch PNG written with OpenCV (which stores BGR); removed on destruction.
class PngFile {
 public:
  PngFile(const std::string& name, const cv::Mat& bgr)
      : path_((std::filesystem::temp_directory_path() / (std::to_string(::getpid()) + "_" + name)).string()) {
    cv::imwrite(path_, bgr);
  }
  ~PngFile() { std::remove(path_.c_str()); }
  PngFile(const PngFile&) = delete;
  PngFile& operator=(const PngFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// 2 x 2 texels, RGB: top left, top right; bottom left, bottom right.
const std::uint8_t kChecker[2][2][3] = {{{200, 30, 30}, {30, 180, 40}}, {{20, 40, 210}, {220, 210, 40}}};

cv::Mat checker_bgr() {
  cv::Mat m(2, 2, CV_8UC3);
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i)
      m.at<cv::Vec3b>(j, i) = cv::Vec3b(kChecker[j][i][2], kChecker[j][i][1], kChecker[j][i][0]);
  return m;
}

TEST(Texture, LoadsAPngAsRgbRowZeroTop) {
  const PngFile png("checker.png", checker_bgr());
  const auto t = load_texture(png.path(), 0.25);
  ASSERT_EQ(t->width, 2);
  ASSERT_EQ(t->height, 2);
  EXPECT_EQ(t->size, 0.25);
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i)
      for (int c = 0; c < 3; ++c) EXPECT_EQ(t->rgb[static_cast<std::size_t>((j * 2 + i) * 3 + c)], kChecker[j][i][c]);
}

TEST(Texture, RefusesWhatIsNotAnImage) {
  const std::string text = (std::filesystem::temp_directory_path() / (std::to_string(::getpid()) + "_not.png")).string();
  std::ofstream(text) << "not an image\n";
  for (const auto& [path, words] : {std::make_pair(text, std::string("not an image PNG/JPEG could decode")),
                                    std::make_pair(text + ".missing", std::string("no such file"))}) {
    try {
      load_texture(path, 0.0);
      ADD_FAILURE() << path << " was read";
    } catch (const RenderError& e) {
      EXPECT_NE(std::string(e.what()).find("cannot read texture '" + path + "': " + words), std::string::npos)
          << e.what();
    }
  }
  std::remove(text.c_str());
}

// A textured object lit along the view: the point oP (object frame) shows
// the texel the mapping puts there times Lambert, ambient 0.2 + 0.8 cos of
// its normal oN to the view. Within 3 of 255: the nearest pixel centre is up
// to 0.7 px from the texel's centre, where bilinear filtering mixes in ~1%
// of the neighbour (160 levels away on the checker).
void expect_texel(const Frame& frame, const PinholeCamera& camera, const Pose& cMo, const Vector3& oP, int row,
                  int column, const Vector3& oN = Vector3::UnitZ()) {
  const Eigen::Vector2d p = project(camera, cMo * oP);
  const int u = static_cast<int>(std::lround(p.x())), v = static_cast<int>(std::lround(p.y()));
  const double lambert = 0.2 + 0.8 * std::abs((cMo.linear() * oN).z());
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(frame.colour.at(u, v, c), lambert * kChecker[row][column][c], 3.0)
        << "at " << oP.transpose() << ", channel " << c << ": texel (" << row << ", " << column << ") of the checker";
}

// The object frame facing the camera, upright: o's x the camera's x, o's y up
// (the camera's -y), o's z towards the camera.
Pose facing(const Vector3& centre) {
  return Pose(Eigen::Translation3d(centre) * Eigen::AngleAxisd(M_PI, Vector3::UnitX()));
}

TEST_F(RenderTest, TexturedPlaneShowsTheTexelsWhereTheMappingPutsThem) {
  const PinholeCamera camera = camera_640x480();
  const PngFile png("plane.png", checker_bgr());
  const Pose cMo = facing(Vector3(0.02, -0.01, 0.8));
  DrawList scene;
  scene.light.direction = camera.wMc.linear() * Vector3::UnitZ();  // along the view: Lambert = 1
  scene.objects.push_back({Plane{0.1}, camera.wMc * cMo, Vector3(0.3, 0.3, 0.3), 21, load_texture(png.path(), 0.0)});
  const Frame whole = render(scene, camera);
  // One copy over the quad (size 0): the quadrants' centres.
  for (const auto& [x, y, row, column] : {std::tuple{-0.05, 0.05, 0, 0}, std::tuple{0.05, 0.05, 0, 1},
                                          std::tuple{-0.05, -0.05, 1, 0}, std::tuple{0.05, -0.05, 1, 1}})
    expect_texel(whole, camera, cMo, Vector3(x, y, 0.0), row, column);
  EXPECT_EQ(whole.segmentation.at(320, 240), 21u);

  // Tiled every 4 cm, a copy centred on o: the texel centres sit at +-1 cm, repeated every 4 cm.
  scene.objects[0].texture = load_texture(png.path(), 0.04);
  const Frame tiled = render(scene, camera);
  for (const auto& [x, y, row, column] :
       {std::tuple{-0.01, 0.01, 0, 0}, std::tuple{0.01, 0.01, 0, 1}, std::tuple{-0.01, -0.01, 1, 0},
        std::tuple{0.01, -0.01, 1, 1}, std::tuple{0.05, 0.01, 0, 1}, std::tuple{-0.05, -0.03, 0, 0},
        std::tuple{0.03, -0.05, 1, 0}, std::tuple{-0.07, 0.07, 1, 1}})
    expect_texel(tiled, camera, cMo, Vector3(x, y, 0.0), row, column);

  // The same scene untextured: the plain colour.
  scene.objects[0].texture = nullptr;
  const Frame plain = render(scene, camera);
  EXPECT_NEAR(plain.colour.at(320, 240, 0), 255.0 * 0.3, 1.0);
}

TEST_F(RenderTest, TexturedBoxFaceShowsTheWholeImageUpright) {
  const PinholeCamera camera = camera_640x480();
  const PngFile png("box.png", checker_bgr());
  // The +z face towards the camera, upright with +y up.
  const Pose cMo = facing(Vector3(-0.01, 0.02, 0.8));
  DrawList scene;
  scene.light.direction = camera.wMc.linear() * Vector3::UnitZ();
  scene.objects.push_back(
      {Box{Vector3(0.16, 0.12, 0.1)}, camera.wMc * cMo, Vector3::Ones(), 22, load_texture(png.path(), 0.0)});
  const Frame frame = render(scene, camera);
  for (const auto& [x, y, row, column] : {std::tuple{-0.04, 0.03, 0, 0}, std::tuple{0.04, 0.03, 0, 1},
                                          std::tuple{-0.04, -0.03, 1, 0}, std::tuple{0.04, -0.03, 1, 1}})
    expect_texel(frame, camera, cMo, Vector3(x, y, 0.05), row, column);
}

// A sphere's texture is equirectangular, a cylinder's wrapped around: seen
// from +x (longitude 0, where the image's left and right edges meet), the
// texels of a 4 x 2 image (the checker's columns as its first and last) at
// longitudes +45 deg (column 0) and -45 deg (column 3), the top row above.
TEST_F(RenderTest, TexturedSphereAndCylinderWrapTheImage) {
  const PinholeCamera camera = camera_640x480();
  cv::Mat wide(2, 4, CV_8UC3, cv::Scalar(128, 128, 128));
  checker_bgr().col(0).copyTo(wide.col(0));
  checker_bgr().col(1).copyTo(wide.col(3));
  const PngFile png("round.png", wide);
  const auto texture = load_texture(png.path(), 0.0);
  // o's +x towards the camera, o's z up (the camera's -y).
  Matrix3 cRo;
  cRo.col(0) = -Vector3::UnitZ();
  cRo.col(2) = -Vector3::UnitY();
  cRo.col(1) = cRo.col(2).cross(cRo.col(0));
  Pose cMo = Pose::Identity();
  cMo.linear() = cRo;
  cMo.translation() = Vector3(0.0, 0.0, 0.8);
  DrawList scene;
  scene.light.direction = camera.wMc.linear() * Vector3::UnitZ();
  for (const Geometry& shape : {Geometry{Sphere{0.1}}, Geometry{Cylinder{0.1, 0.2}}}) {
    scene.objects = {{shape, camera.wMc * cMo, Vector3::Ones(), 23, texture}};
    const Frame frame = render(scene, camera);
    // The texel centres: u = 1/8 and 7/8, v = 1/4 (colatitude 45 deg, z = h/2) and 3/4.
    const double r = 0.1, a = M_PI / 4;
    const double up = std::holds_alternative<Sphere>(shape) ? M_PI / 4 : 0.05;  // sphere: from the equator, in rad
    for (const auto& [longitude, high, row, column] : {std::tuple{a, true, 0, 0}, std::tuple{-a, true, 0, 1},
                                                       std::tuple{a, false, 1, 0}, std::tuple{-a, false, 1, 1}}) {
      Vector3 oP, oN;
      if (std::holds_alternative<Sphere>(shape)) {
        const double theta = M_PI / 2 + (high ? -up : up);
        oN = Vector3(std::sin(theta) * std::cos(longitude), std::sin(theta) * std::sin(longitude), std::cos(theta));
        oP = r * oN;
      } else {
        oN = Vector3(std::cos(longitude), std::sin(longitude), 0.0);
        oP = Vector3(r * std::cos(longitude), r * std::sin(longitude), high ? up : -up);
      }
      expect_texel(frame, camera, cMo, oP, row, column, oN);
    }
  }
}

}  // namespace
}  // namespace servosim::render
