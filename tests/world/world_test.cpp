// The Bullet world: frames and poses, ray casts against every shape type
// checked against analytic ray-shape intersections (computed here, in the
// body frame, independently of Bullet), scripted motion against its closed
// form, cameras mounted on cameras and bodies, desired poses that follow a
// moving body, and mesh loading (assets/meshes/unit_tetrahedron.obj) with its
// errors.
#include "servosim/world/world.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

#include "finite_difference.hpp"
#include "servosim/scene/scene.hpp"
#include "servosim/scene/scene_loader.hpp"

namespace servosim::world {
namespace {

using scene::Body;
using scene::Camera;
using scene::Scene;
using scene::Shape;

constexpr double kPi = 3.14159265358979323846;
// Bullet is the float64 build: its hits agree with the exact geometry to
// about the convergence of its convex cast, far below this.
constexpr double kRayTol = 1e-9;
constexpr double kPoseTol = 1e-12;

const std::string kTetrahedronFile = std::string(SERVOSIM_SOURCE_DIR) + "/assets/meshes/unit_tetrahedron.obj";

Pose make_pose(const Matrix3& R, const Vector3& t) {
  Pose M = Pose::Identity();
  M.linear() = R;
  M.translation() = t;
  return M;
}

Pose random_pose(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return make_pose(test::random_rotation(rng), Vector3(u(rng), u(rng), u(rng)));
}

Vector3 random_unit(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Vector3(n(rng), n(rng), n(rng)).normalized();
}

::testing::AssertionResult poses_near(const Pose& actual, const Pose& expected, double tol) {
  const double err = (actual.matrix() - expected.matrix()).cwiseAbs().maxCoeff();
  if (err <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "max |actual - expected| = " << err << " > " << tol << "\nactual\n"
                                       << actual.matrix() << "\nexpected\n"
                                       << expected.matrix();
}

Body make_body(const std::string& name, const Shape& shape, const Pose& wMb) {
  Body b;
  b.name = name;
  b.shape = shape;
  b.wMb = wMb;
  return b;
}

Scene scene_with(std::vector<Body> bodies) {
  Scene s;
  s.name = "world_test";
  s.bodies = std::move(bodies);
  return s;
}

Shape plane_shape(const Vector3& normal, double offset) {
  Shape s;
  s.type = Shape::Type::Plane;
  s.normal = normal;
  s.offset = offset;
  return s;
}
Shape box_shape(const Vector3& size) {
  Shape s;
  s.type = Shape::Type::Box;
  s.size = size;
  return s;
}
Shape sphere_shape(double radius) {
  Shape s;
  s.type = Shape::Type::Sphere;
  s.radius = radius;
  return s;
}
Shape cylinder_shape(double radius, double height) {
  Shape s;
  s.type = Shape::Type::Cylinder;
  s.radius = radius;
  s.height = height;
  return s;
}
Shape mesh_shape(const std::string& file, double scale) {
  Shape s;
  s.type = Shape::Type::Mesh;
  s.mesh_file = file;
  s.scale = scale;
  return s;
}

// ---- analytic ray-shape intersections, body frame ---------------------------
// Each gives the first t >= 0 where o + t d (d unit) enters the solid, and the
// outward normal there; the ray origin is outside.

struct Hit {
  double t = 0.0;
  Vector3 n = Vector3::Zero();
};
using LocalCast = std::function<std::optional<Hit>(const Vector3& o, const Vector3& d)>;

// The plane n.x = offset, seen from its front side (n.o > offset).
std::optional<Hit> cast_plane(const Vector3& n, double offset, const Vector3& o, const Vector3& d) {
  const double nd = n.dot(d);
  if (nd == 0.0) return std::nullopt;
  const double t = (offset - n.dot(o)) / nd;
  if (t < 0.0) return std::nullopt;
  return Hit{t, n};
}

// A convex polyhedron as half-spaces n_i.x <= c_i: the entry is the largest
// entering-face parameter, provided it is before the first exit.
struct HalfSpace {
  Vector3 n;
  double c;
};
std::optional<Hit> cast_polyhedron(const std::vector<HalfSpace>& faces, const Vector3& o, const Vector3& d) {
  double t_in = -std::numeric_limits<double>::infinity(), t_out = std::numeric_limits<double>::infinity();
  Vector3 n_in = Vector3::Zero();
  for (const HalfSpace& f : faces) {
    const double nd = f.n.dot(d), gap = f.c - f.n.dot(o);
    if (nd == 0.0) {
      if (gap < 0.0) return std::nullopt;  // parallel to the face and outside it
      continue;
    }
    const double t = gap / nd;
    if (nd < 0.0 && t > t_in) {
      t_in = t;
      n_in = f.n;
    } else if (nd > 0.0) {
      t_out = std::min(t_out, t);
    }
  }
  if (!(t_in <= t_out) || t_in < 0.0) return std::nullopt;
  return Hit{t_in, n_in};
}

std::vector<HalfSpace> box_faces(const Vector3& size) {
  std::vector<HalfSpace> faces;
  for (int k = 0; k < 3; ++k) {
    faces.push_back({Vector3::Unit(k), 0.5 * size(k)});
    faces.push_back({-Vector3::Unit(k), 0.5 * size(k)});
  }
  return faces;
}

std::optional<Hit> cast_sphere(double r, const Vector3& o, const Vector3& d) {
  const double b = o.dot(d), c = o.squaredNorm() - r * r;
  const double disc = b * b - c;
  if (disc < 0.0) return std::nullopt;
  const double t = -b - std::sqrt(disc);
  if (t < 0.0) return std::nullopt;
  return Hit{t, (o + t * d) / r};
}

// Axis z, centred: the side x^2 + y^2 = r^2 for |z| <= h/2, the caps z = +-h/2.
std::optional<Hit> cast_cylinder(double r, double height, const Vector3& o, const Vector3& d) {
  const double h = 0.5 * height;
  std::optional<Hit> best;
  auto keep = [&](double t, const Vector3& n) {
    if (t >= 0.0 && (!best || t < best->t)) best = Hit{t, n};
  };
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a > 0.0) {
    const double b = o.x() * d.x() + o.y() * d.y(), c = o.x() * o.x() + o.y() * o.y() - r * r;
    const double disc = b * b - a * c;
    if (disc >= 0.0) {
      const double t = (-b - std::sqrt(disc)) / a;
      const Vector3 p = o + t * d;
      if (std::abs(p.z()) <= h) keep(t, Vector3(p.x(), p.y(), 0.0) / r);
    }
  }
  if (d.z() != 0.0) {
    for (double side : {-1.0, 1.0}) {
      const double t = (side * h - o.z()) / d.z();
      const Vector3 p = o + t * d;
      if (p.x() * p.x() + p.y() * p.y() <= r * r) keep(t, Vector3(0.0, 0.0, side));
    }
  }
  return best;
}

// The unit right tetrahedron of assets/meshes/unit_tetrahedron.obj, scaled.
const std::array<Vector3, 4> kTetrahedronVertices = {Vector3(0, 0, 0), Vector3(1, 0, 0), Vector3(0, 1, 0),
                                                     Vector3(0, 0, 1)};
std::vector<HalfSpace> tetrahedron_faces(double scale) {
  return {{-Vector3::UnitX(), 0.0},
          {-Vector3::UnitY(), 0.0},
          {-Vector3::UnitZ(), 0.0},
          {Vector3(1, 1, 1).normalized(), scale / std::sqrt(3.0)}};
}

// ---- the ray-cast harness -----------------------------------------------------

struct ShapeCase {
  Shape shape;
  LocalCast cast;                                       // analytic, body frame
  std::function<Vector3(std::mt19937&)> inside_point;  // a random point of the solid, body frame
  Vector3 centre;                                       // body frame
  double bounding_radius;                               // about `centre`
};

// For `poses` body poses (the identity first, then random ones) and `rays`
// rays each: rays from outside aimed at random points of the solid hit where
// the analytic intersection says; rays passing outside the bounding sphere
// miss; a max_distance just short of the hit gives nullopt, just beyond it the
// same hit.
void check_rays(const ShapeCase& sc, unsigned stream, int poses = 4, int rays = 40) {
  std::mt19937 rng = test::seeded_rng(stream);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  double worst_distance = 0.0, worst_normal = 0.0;
  for (int p = 0; p < poses; ++p) {
    const Pose wMb = p == 0 ? Pose::Identity() : random_pose(rng);
    const World world(scene_with({make_body("solid", sc.shape, wMb)}));
    const Vector3 w_centre = wMb * sc.centre;
    const double launch = sc.bounding_radius + 1.0 + 2.0 * u01(rng);
    for (int k = 0; k < rays; ++k) {
      SCOPED_TRACE("pose " + std::to_string(p) + ", ray " + std::to_string(k));
      const Vector3 origin = w_centre + launch * random_unit(rng);
      const Vector3 aim = wMb * sc.inside_point(rng);
      const Vector3 dir = (aim - origin).normalized();
      const std::optional<Hit> expected = sc.cast(wMb.inverse() * origin, wMb.linear().transpose() * dir);
      ASSERT_TRUE(expected.has_value()) << "test bug: a ray aimed inside the solid must hit it";
      const Vector3 w_normal = wMb.linear() * expected->n;

      const std::optional<RayHit> hit = world.cast_ray(origin, dir, 10.0);
      ASSERT_TRUE(hit.has_value()) << "expected a hit at " << expected->t;
      EXPECT_NEAR(hit->distance, expected->t, kRayTol);
      EXPECT_LT((hit->normal - w_normal).norm(), kRayTol)
          << "normal " << hit->normal.transpose() << ", expected " << w_normal.transpose();
      worst_distance = std::max(worst_distance, std::abs(hit->distance - expected->t));
      worst_normal = std::max(worst_normal, (hit->normal - w_normal).norm());

      if (k % 4 == 0) {
        // The distance is in metres whatever max_distance (and |direction|) is.
        const std::optional<RayHit> far = world.cast_ray(origin, 2.5 * dir, 100.0);
        ASSERT_TRUE(far.has_value());
        EXPECT_NEAR(far->distance, expected->t, kRayTol);
        EXPECT_FALSE(world.cast_ray(origin, dir, expected->t - 1e-6).has_value())
            << "max_distance " << expected->t - 1e-6 << " is short of the hit at " << expected->t;
        const std::optional<RayHit> just = world.cast_ray(origin, dir, expected->t + 1e-6);
        ASSERT_TRUE(just.has_value()) << "max_distance just beyond the hit at " << expected->t;
        EXPECT_NEAR(just->distance, expected->t, kRayTol);
      }

      // A miss: the line passes farther than the bounding radius from the centre.
      const Vector3 w = random_unit(rng);
      const Vector3 closest = w_centre + (sc.bounding_radius + 0.05 + u01(rng)) * w;
      const Vector3 miss_dir = (random_unit(rng).cross(w)).normalized();
      const Vector3 miss_origin = closest - 3.0 * miss_dir;
      ASSERT_FALSE(sc.cast(wMb.inverse() * miss_origin, wMb.linear().transpose() * miss_dir).has_value())
          << "test bug: the miss ray meets the solid";
      EXPECT_FALSE(world.cast_ray(miss_origin, miss_dir, 10.0).has_value());
      // Aimed away from the solid.
      EXPECT_FALSE(world.cast_ray(origin, -dir, 10.0).has_value());
    }
  }
  std::cout << "[ worst ] |distance - analytic| = " << worst_distance << ", |normal - analytic| = " << worst_normal
            << "\n";
}

TEST(WorldRayCast, BoxMatchesSlabIntersection) {
  const Vector3 size(0.4, 0.6, 0.2);
  ShapeCase sc;
  sc.shape = box_shape(size);
  sc.cast = [size](const Vector3& o, const Vector3& d) { return cast_polyhedron(box_faces(size), o, d); };
  sc.inside_point = [size](std::mt19937& rng) -> Vector3 {
    std::uniform_real_distribution<double> u(-0.5, 0.5);
    return Vector3(u(rng) * size.x(), u(rng) * size.y(), u(rng) * size.z());
  };
  sc.centre = Vector3::Zero();
  sc.bounding_radius = 0.5 * size.norm();
  check_rays(sc, 1);
}

TEST(WorldRayCast, SphereMatchesQuadratic) {
  const double r = 0.3;
  ShapeCase sc;
  sc.shape = sphere_shape(r);
  sc.cast = [r](const Vector3& o, const Vector3& d) { return cast_sphere(r, o, d); };
  sc.inside_point = [r](std::mt19937& rng) -> Vector3 {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    return r * std::cbrt(u(rng)) * random_unit(rng);
  };
  sc.centre = Vector3::Zero();
  sc.bounding_radius = r;
  check_rays(sc, 2);
}

TEST(WorldRayCast, CylinderMatchesSideAndCaps) {
  const double r = 0.25, height = 0.7;
  ShapeCase sc;
  sc.shape = cylinder_shape(r, height);
  sc.cast = [r, height](const Vector3& o, const Vector3& d) { return cast_cylinder(r, height, o, d); };
  sc.inside_point = [r, height](std::mt19937& rng) -> Vector3 {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double rho = r * std::sqrt(u(rng)), phi = 2.0 * kPi * u(rng);
    return Vector3(rho * std::cos(phi), rho * std::sin(phi), (u(rng) - 0.5) * height);
  };
  sc.centre = Vector3::Zero();
  sc.bounding_radius = std::hypot(r, 0.5 * height);
  check_rays(sc, 3);
}

TEST(WorldRayCast, MeshMatchesTetrahedron) {
  for (double scale : {1.0, 0.5}) {
    SCOPED_TRACE("scale " + std::to_string(scale));
    ShapeCase sc;
    sc.shape = mesh_shape(kTetrahedronFile, scale);
    sc.cast = [scale](const Vector3& o, const Vector3& d) { return cast_polyhedron(tetrahedron_faces(scale), o, d); };
    sc.inside_point = [scale](std::mt19937& rng) -> Vector3 {
      // Uniform barycentric weights (a flat Dirichlet) over the four vertices.
      std::exponential_distribution<double> e(1.0);
      std::array<double, 4> w{e(rng), e(rng), e(rng), e(rng)};
      const double sum = w[0] + w[1] + w[2] + w[3];
      Vector3 p = Vector3::Zero();
      for (int i = 0; i < 4; ++i) p += (w[i] / sum) * scale * kTetrahedronVertices[i];
      return p;
    };
    sc.centre = Vector3::Constant(0.25 * scale);
    sc.bounding_radius = (scale * kTetrahedronVertices[1] - sc.centre).norm();
    check_rays(sc, scale == 1.0 ? 4u : 5u);
  }
}

TEST(WorldRayCast, PlaneWithNormalAndOffset) {
  std::mt19937 rng = test::seeded_rng(6);
  std::uniform_real_distribution<double> u(-2.0, 2.0), h(0.2, 3.0);
  double worst = 0.0;
  for (int p = 0; p < 4; ++p) {
    const Vector3 n = p == 0 ? Vector3::UnitZ() : random_unit(rng);
    const double offset = p == 0 ? 0.0 : u(rng);
    const Pose wMb = p == 0 ? Pose::Identity() : random_pose(rng);
    const World world(scene_with({make_body("floor", plane_shape(n, offset), wMb)}));
    // A frame of the plane, in the body: a point on it and two tangents.
    const Vector3 b_on = offset * n;
    const Vector3 t1 = n.unitOrthogonal(), t2 = n.cross(t1);
    for (int k = 0; k < 30; ++k) {
      SCOPED_TRACE("plane " + std::to_string(p) + ", ray " + std::to_string(k));
      const Vector3 b_aim = b_on + u(rng) * t1 + u(rng) * t2;
      const Vector3 b_origin = b_on + u(rng) * t1 + u(rng) * t2 + h(rng) * n;  // in front
      const Vector3 origin = wMb * b_origin, dir = wMb.linear() * (b_aim - b_origin).normalized();
      const std::optional<Hit> expected = cast_plane(n, offset, b_origin, wMb.linear().transpose() * dir);
      ASSERT_TRUE(expected.has_value());
      const std::optional<RayHit> hit = world.cast_ray(origin, dir, 20.0);
      ASSERT_TRUE(hit.has_value()) << "expected a hit at " << expected->t;
      EXPECT_NEAR(hit->distance, expected->t, kRayTol);
      EXPECT_LT((hit->normal - wMb.linear() * n).norm(), kRayTol) << "normal " << hit->normal.transpose();
      worst = std::max(worst, std::abs(hit->distance - expected->t));
      EXPECT_FALSE(world.cast_ray(origin, dir, expected->t - 1e-6).has_value());
      EXPECT_FALSE(world.cast_ray(origin, -dir, 20.0).has_value()) << "aimed away from the plane";
      // Parallel to the plane, in front of it.
      EXPECT_FALSE(world.cast_ray(origin, wMb.linear() * t1, 20.0).has_value());
    }
  }
  std::cout << "[ worst ] |distance - analytic| = " << worst << "\n";
}

// Rays pick the nearest of several bodies; bare frames and cameras are never hit.
TEST(WorldRayCast, NearestBodyWinsAndFramesAreTransparent) {
  Scene s = scene_with({make_body("ball", sphere_shape(0.3), make_pose(Matrix3::Identity(), Vector3(0, 0, 0))),
                        make_body("crate", box_shape(Vector3(0.2, 0.2, 0.2)),
                                  make_pose(Matrix3::Identity(), Vector3(2, 0, 0))),
                        make_body("marker", Shape{}, make_pose(Matrix3::Identity(), Vector3(0, 3, 0)))});
  Camera c;
  c.name = "camera";
  c.wMc_initial = make_pose(Matrix3::Identity(), Vector3(0, -3, 0));
  c.wMc_desired = c.wMc_initial;
  s.cameras.push_back(c);
  const World world(s);

  const auto from_left = world.cast_ray(Vector3(-3, 0, 0), Vector3::UnitX(), 10.0);
  ASSERT_TRUE(from_left.has_value());
  EXPECT_NEAR(from_left->distance, 3.0 - 0.3, kRayTol);
  EXPECT_LT((from_left->normal + Vector3::UnitX()).norm(), kRayTol);
  const auto from_right = world.cast_ray(Vector3(5, 0, 0), -Vector3::UnitX(), 10.0);
  ASSERT_TRUE(from_right.has_value());
  EXPECT_NEAR(from_right->distance, 5.0 - 2.1, kRayTol);
  EXPECT_LT((from_right->normal - Vector3::UnitX()).norm(), kRayTol);
  // Through the bare body's and the camera's origins, nothing else on the line.
  EXPECT_FALSE(world.cast_ray(Vector3(-3, 3, 0), Vector3::UnitX(), 10.0).has_value());
  EXPECT_FALSE(world.cast_ray(Vector3(-3, -3, 0), Vector3::UnitX(), 10.0).has_value());
  EXPECT_FALSE(world.cast_ray(Vector3(0, 3, -3), Vector3::UnitZ(), 10.0).has_value());
}

// ---- frames ---------------------------------------------------------------------

Scene frames_scene(std::mt19937& rng) {
  Scene s = scene_with({make_body("target", box_shape(Vector3(0.3, 0.3, 0.01)), random_pose(rng)),
                        make_body("ball", sphere_shape(0.1), random_pose(rng)),
                        make_body("marker", Shape{}, random_pose(rng))});
  for (const char* name : {"camera", "scene_camera"}) {
    Camera c;
    c.name = name;
    c.wMc_initial = random_pose(rng);
    c.wMc_desired = random_pose(rng);
    s.cameras.push_back(c);
  }
  return s;
}

TEST(WorldFrames, BodiesCamerasAndWorldAreFrames) {
  std::mt19937 rng = test::seeded_rng(10);
  const Scene s = frames_scene(rng);
  const World world(s);
  EXPECT_EQ(world.frame_count(), static_cast<int>(s.bodies.size() + s.cameras.size()) + 1);

  std::vector<int> seen;
  for (const Body& b : s.bodies) {
    const int i = world.frame_index(b.name);
    ASSERT_GE(i, 0) << b.name;
    EXPECT_EQ(world.frame_name(i), b.name);
    EXPECT_TRUE(poses_near(world.wMf(i), b.wMb, kPoseTol)) << b.name;
    EXPECT_TRUE(poses_near(world.wMf_desired(i), b.wMb, kPoseTol)) << b.name << ": bodies stay where they are";
    seen.push_back(i);
  }
  for (const Camera& c : s.cameras) {
    const int i = world.frame_index(c.name);
    ASSERT_GE(i, 0) << c.name;
    EXPECT_EQ(world.frame_name(i), c.name);
    EXPECT_TRUE(poses_near(world.wMf(i), c.wMc_initial, kPoseTol)) << c.name;
    EXPECT_TRUE(poses_near(world.wMf_desired(i), c.wMc_desired, kPoseTol)) << c.name;
    seen.push_back(i);
  }
  const int w = world.frame_index("world");
  ASSERT_GE(w, 0);
  EXPECT_EQ(world.frame_name(w), "world");
  EXPECT_TRUE(poses_near(world.wMf(w), Pose::Identity(), 0.0));
  EXPECT_TRUE(poses_near(world.wMf_desired(w), Pose::Identity(), 0.0));
  seen.push_back(w);
  std::sort(seen.begin(), seen.end());
  EXPECT_EQ(std::adjacent_find(seen.begin(), seen.end()), seen.end()) << "two names share a frame index";

  EXPECT_EQ(world.frame_index("nope"), -1);
  EXPECT_EQ(world.frame_index(""), -1);
  EXPECT_EQ(world.frame_index("Camera"), -1) << "names are case-sensitive";
  EXPECT_THROW(world.frame_name(world.frame_count()), std::out_of_range);
  EXPECT_THROW(world.wMf(-1), std::out_of_range);
}

TEST(WorldFrames, SetCameraPoseMovesOnlyThatCamera) {
  std::mt19937 rng = test::seeded_rng(11);
  const Scene s = frames_scene(rng);
  World world(s);
  const int cam = world.frame_index("camera"), other = world.frame_index("scene_camera");
  const int target = world.frame_index("target");
  const Pose wMc = random_pose(rng);
  world.set_camera_pose(cam, wMc);
  EXPECT_TRUE(poses_near(world.wMf(cam), wMc, 0.0));
  EXPECT_TRUE(poses_near(world.wMf_desired(cam), s.cameras[0].wMc_desired, 0.0)) << "the desired pose is fixed";
  EXPECT_TRUE(poses_near(world.wMf(other), s.cameras[1].wMc_initial, 0.0));
  EXPECT_TRUE(poses_near(world.wMf(target), s.bodies[0].wMb, 0.0));
  // Stepping moves no camera.
  world.step(0.01);
  EXPECT_TRUE(poses_near(world.wMf(cam), wMc, 0.0));

  try {
    world.set_camera_pose(target, wMc);
    ADD_FAILURE() << "set_camera_pose accepted a body";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("'target'"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(poses_near(world.wMf(target), s.bodies[0].wMb, 0.0));
}

// ---- scripted motion ---------------------------------------------------------------

// The documented convention (docs/notation.md, "Scripted body motion"): a
// constant (linear v, angular w), both in world axes, moves the body origin by
// v t and turns the body axes about that origin by exp(w t) in world axes:
// wMb(t) = [exp([w] t) R0, t0 + v t].
Pose closed_form_motion(const Pose& wMb0, const Vector3& v, const Vector3& w, double t) {
  const Matrix3 R = w.norm() == 0.0 ? Matrix3::Identity()
                                    : Eigen::AngleAxisd(w.norm() * t, w.normalized()).toRotationMatrix();
  return make_pose(R * wMb0.linear(), wMb0.translation() + t * v);
}

TEST(WorldMotion, ConstantTwistIsIntegratedExactly) {
  std::mt19937 rng = test::seeded_rng(20);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 4; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    Body mover = make_body("mover", box_shape(Vector3(0.2, 0.3, 0.1)), random_pose(rng));
    mover.linear_velocity = Vector3(u(rng), u(rng), u(rng));
    mover.angular_velocity = 2.0 * Vector3(u(rng), u(rng), u(rng));
    if (trial == 1) mover.linear_velocity.setZero();   // rotation only
    if (trial == 2) mover.angular_velocity.setZero();  // translation only
    const Body still = make_body("still", sphere_shape(0.1), random_pose(rng));
    Scene s = scene_with({mover, still});
    Camera c;
    c.name = "camera";
    c.wMc_initial = c.wMc_desired = random_pose(rng);
    s.cameras.push_back(c);

    // Two step sizes reach the same closed form: the integral is exact, not Euler's.
    for (const auto& [dt, n] : {std::pair<double, int>{0.001, 1500}, std::pair<double, int>{0.05, 30}}) {
      World world(s);
      EXPECT_EQ(world.time(), 0.0);
      const int m = world.frame_index("mover");
      for (int i = 0; i < n; ++i) world.step(dt);
      const double t = n * dt;
      EXPECT_NEAR(world.time(), t, 1e-12);
      const Pose expected = closed_form_motion(mover.wMb, mover.linear_velocity, mover.angular_velocity, t);
      EXPECT_TRUE(poses_near(world.wMf(m), expected, 1e-11)) << "dt " << dt;
      EXPECT_TRUE(poses_near(world.wMf_desired(m), expected, 1e-11)) << "a body's desired pose is its pose now";
      EXPECT_TRUE(poses_near(world.wMf(world.frame_index("still")), still.wMb, 0.0));
      EXPECT_TRUE(poses_near(world.wMf(world.frame_index("camera")), c.wMc_initial, 0.0));
      EXPECT_TRUE(poses_near(world.wMf(world.frame_index("world")), Pose::Identity(), 0.0));
    }
  }
}

// Pins the scripted-motion frame with numbers worked by hand, on a body whose
// initial axes are turned and whose origin is off the world's: linear is the
// velocity of the body's origin in world axes, angular the rotation in world
// axes about the body's own origin. Neither a twist in the body frame
// (wMb0 exp(t xi)) nor a screw about the world origin (exp(t xi) wMb0).
TEST(WorldMotion, ScriptedVelocityIsInWorldAxesAboutTheBodyOrigin) {
  Pose wMb0 = Pose::Identity();
  wMb0.linear() << 0, 0, 1,  // Rz(pi/2) Rx(pi/2): x_b = y_w, y_b = z_w, z_b = x_w
      1, 0, 0,               //
      0, 1, 0;
  wMb0.translation() = Vector3(1.0, 2.0, 0.5);
  Body mover = make_body("mover", box_shape(Vector3(0.2, 0.2, 0.2)), wMb0);
  mover.linear_velocity = Vector3(0.3, -0.1, 0.2);   // m/s, world axes
  mover.angular_velocity = Vector3(0.0, 0.0, kPi / 4);  // rad/s, about the world's z through the body origin
  World world(scene_with({mover}));
  const int m = world.frame_index("mover");
  for (int i = 0; i < 200; ++i) world.step(0.01);  // t = 2 s: a quarter turn

  // Origin: (1, 2, 0.5) + 2 (0.3, -0.1, 0.2), whatever the body's axes.
  // Axes: Rz(pi/2) wRb0 = Rz(pi) Rx(pi/2): x_b = -x_w, y_b = z_w, z_b = y_w.
  Pose expected = Pose::Identity();
  expected.linear() << -1, 0, 0,  //
      0, 0, 1,                    //
      0, 1, 0;
  expected.translation() = Vector3(1.6, 1.8, 0.9);
  EXPECT_TRUE(poses_near(world.wMf(m), expected, 1e-12));

  Vector6 xi;
  xi << mover.linear_velocity, mover.angular_velocity;
  EXPECT_FALSE(poses_near(world.wMf(m), wMb0 * se3_exp(2.0 * xi), 0.1)) << "read as a body-frame twist";
  EXPECT_FALSE(poses_near(world.wMf(m), se3_exp(2.0 * xi) * wMb0, 0.1)) << "read as a world-origin twist";
}

// The world's rays see a scripted body where it has moved to.
TEST(WorldMotion, RaysFollowAMovingBody) {
  Body ball = make_body("ball", sphere_shape(0.2), Pose::Identity());
  ball.linear_velocity = Vector3(2.0, 0.0, 0.0);
  ball.angular_velocity = Vector3(0.0, 0.0, 1.0);
  World world(scene_with({ball}));
  const Vector3 down = -Vector3::UnitZ();
  ASSERT_TRUE(world.cast_ray(Vector3(0, 0, 2), down, 5.0).has_value());
  for (int i = 0; i < 100; ++i) world.step(0.01);  // 1 s: the centre is at x = 2
  EXPECT_FALSE(world.cast_ray(Vector3(0, 0, 2), down, 5.0).has_value()) << "still hit where the ball was";
  const auto hit = world.cast_ray(Vector3(2, 0, 2), down, 5.0);
  ASSERT_TRUE(hit.has_value()) << "the ball is not hit where it moved to";
  EXPECT_NEAR(hit->distance, 2.0 - 0.2, kRayTol);
  EXPECT_LT((hit->normal - Vector3::UnitZ()).norm(), kRayTol);

  // A rotating box: its faces turn with it.
  Body crate = make_body("crate", box_shape(Vector3(1.0, 0.2, 0.2)), Pose::Identity());
  crate.angular_velocity = Vector3(0.0, 0.0, kPi / 2.0);  // a quarter turn per second
  World turning(scene_with({crate}));
  const auto before = turning.cast_ray(Vector3(0, 3, 0), -Vector3::UnitY(), 10.0);
  ASSERT_TRUE(before.has_value());
  EXPECT_NEAR(before->distance, 3.0 - 0.1, kRayTol);
  for (int i = 0; i < 1000; ++i) turning.step(0.001);
  const auto after = turning.cast_ray(Vector3(0, 3, 0), -Vector3::UnitY(), 10.0);
  ASSERT_TRUE(after.has_value());
  EXPECT_NEAR(after->distance, 3.0 - 0.5, 1e-9);
  EXPECT_LT((after->normal - Vector3::UnitY()).norm(), 1e-9);
}

// ---- dependent frames: mounts and desired poses kept relative ------------------

Camera make_camera(const std::string& name, const Pose& wMc_initial, const Pose& wMc_desired) {
  Camera c;
  c.name = name;
  c.wMc_initial = wMc_initial;
  c.wMc_desired = wMc_desired;
  return c;
}

// A camera carried by a camera or a body, with the poses the scene loader
// resolves for it: the carrier's initial and desired poses, times bMc.
Camera mounted_on(const std::string& name, const std::string& carrier, const Pose& carrier_initial,
                  const Pose& carrier_desired, const Pose& bMc) {
  Camera c = make_camera(name, carrier_initial * bMc, carrier_desired * bMc);
  c.mount = carrier;
  c.bMc = bMc;
  return c;
}

TEST(WorldMounts, CameraOnAnEarlierCameraFollowsItsCarrier) {
  std::mt19937 rng = test::seeded_rng(30);
  const Pose wMtripod = random_pose(rng);
  Scene s = scene_with({make_body("target", box_shape(Vector3(0.3, 0.3, 0.01)), random_pose(rng)),
                        make_body("tripod", Shape{}, wMtripod)});
  const Camera controlled = make_camera("camera", random_pose(rng), random_pose(rng));
  const Pose bMside = random_pose(rng), bMtop = random_pose(rng), bMfixed = random_pose(rng);
  const Camera side = mounted_on("side", "camera", controlled.wMc_initial, controlled.wMc_desired, bMside);
  // Carried by a carried camera: the chain resolves in one pass (carriers come first).
  const Camera top = mounted_on("top", "side", side.wMc_initial, side.wMc_desired, bMtop);
  const Camera fixed = mounted_on("fixed", "tripod", wMtripod, wMtripod, bMfixed);
  s.cameras = {controlled, side, top, fixed};
  World world(s);
  const int cam = world.frame_index("camera"), i_side = world.frame_index("side"), i_top = world.frame_index("top"),
            i_fixed = world.frame_index("fixed");
  EXPECT_TRUE(poses_near(world.wMf(i_side), controlled.wMc_initial * bMside, kPoseTol));
  EXPECT_TRUE(poses_near(world.wMf(i_top), controlled.wMc_initial * bMside * bMtop, kPoseTol));

  for (int trial = 0; trial < 3; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const Pose X = random_pose(rng);
    world.set_camera_pose(cam, X);
    EXPECT_TRUE(poses_near(world.wMf(cam), X, 0.0));
    EXPECT_TRUE(poses_near(world.wMf(i_side), X * bMside, kPoseTol));
    EXPECT_TRUE(poses_near(world.wMf(i_top), X * bMside * bMtop, kPoseTol));
    // The desired configuration is the carrier's desired pose, which moving it now does not change.
    EXPECT_TRUE(poses_near(world.wMf_desired(cam), controlled.wMc_desired, 0.0));
    EXPECT_TRUE(poses_near(world.wMf_desired(i_side), world.wMf_desired(cam) * bMside, kPoseTol));
    EXPECT_TRUE(poses_near(world.wMf_desired(i_side), controlled.wMc_desired * bMside, kPoseTol));
    EXPECT_TRUE(poses_near(world.wMf_desired(i_top), controlled.wMc_desired * bMside * bMtop, kPoseTol));
    // A camera on a fixed body stays put.
    EXPECT_TRUE(poses_near(world.wMf(i_fixed), wMtripod * bMfixed, kPoseTol));
    EXPECT_TRUE(poses_near(world.wMf_desired(i_fixed), wMtripod * bMfixed, kPoseTol));
  }

  // A mounted camera cannot be moved on its own, and a refused move changes nothing.
  const Pose side_before = world.wMf(i_side);
  for (const char* name : {"side", "top", "fixed"}) {
    const int i = world.frame_index(name);
    const Pose before = world.wMf(i);
    try {
      world.set_camera_pose(i, random_pose(rng));
      ADD_FAILURE() << "set_camera_pose accepted the mounted camera '" << name << "'";
    } catch (const std::logic_error& e) {
      EXPECT_NE(std::string(e.what()).find("'" + std::string(name) + "'"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("mounted"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(poses_near(world.wMf(i), before, 0.0)) << name;
  }
  EXPECT_TRUE(poses_near(world.wMf(i_side), side_before, 0.0));
}

TEST(WorldMounts, MountOnAnUnknownOrLaterFrameIsRefused) {
  for (const char* carrier : {"nowhere", "later"}) {
    SCOPED_TRACE(carrier);
    Scene s = scene_with({make_body("target", Shape{}, Pose::Identity())});
    s.cameras = {make_camera("camera", Pose::Identity(), Pose::Identity()),
                 mounted_on("side", carrier, Pose::Identity(), Pose::Identity(), Pose::Identity()),
                 make_camera("later", Pose::Identity(), Pose::Identity())};
    try {
      const World world(s);
      ADD_FAILURE() << "a mount on '" << carrier << "' was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("'side'"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("'" + std::string(carrier) + "'"), std::string::npos) << e.what();
    }
  }
}

// relative_to a body with a scripted motion: the desired pose moves with the
// body, so that cMo at the desired configuration stays the scene's cdMo; the
// camera itself, and a camera whose desired pose is in the world, do not move.
TEST(WorldDesired, RelativeToAMovingBodyKeepsTheDesiredCMo) {
  std::mt19937 rng = test::seeded_rng(31);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Body mover = make_body("target", box_shape(Vector3(0.3, 0.3, 0.01)), random_pose(rng));
  mover.linear_velocity = Vector3(u(rng), u(rng), u(rng));
  mover.angular_velocity = Vector3(u(rng), u(rng), u(rng));
  Scene s = scene_with({mover});
  const Pose cdMo = make_pose(test::random_rotation(rng), Vector3(0.1 * u(rng), 0.1 * u(rng), 0.75));
  Camera cam = make_camera("camera", random_pose(rng), mover.wMb * cdMo.inverse());
  cam.relative_to = "target";
  const Pose bMc = random_pose(rng);
  const Camera side = mounted_on("side", "camera", cam.wMc_initial, cam.wMc_desired, bMc);
  const Camera still = make_camera("scene_camera", random_pose(rng), random_pose(rng));
  s.cameras = {cam, side, still};

  for (const auto& [dt, n] : {std::pair<double, int>{0.001, 1200}, std::pair<double, int>{0.04, 30}}) {
    SCOPED_TRACE("dt " + std::to_string(dt));
    World world(s);
    const int target = world.frame_index("target"), c = world.frame_index("camera"),
              i_side = world.frame_index("side"), i_still = world.frame_index("scene_camera");
    EXPECT_TRUE(poses_near(world.wMf_desired(c), cam.wMc_desired, kPoseTol));
    for (int i = 1; i <= n; ++i) {
      world.step(dt);
      if (i % (n / 3) != 0) continue;
      SCOPED_TRACE("step " + std::to_string(i));
      // The body where its closed form puts it (independent of the world's integration).
      const Pose wMb = closed_form_motion(mover.wMb, mover.linear_velocity, mover.angular_velocity, i * dt);
      ASSERT_TRUE(poses_near(world.wMf(target), wMb, 1e-11));
      EXPECT_TRUE(poses_near(world.wMf_desired(c), wMb * cdMo.inverse(), 1e-10));
      EXPECT_TRUE(poses_near(world.wMf_desired(c).inverse() * world.wMf(target), cdMo, 1e-10))
          << "cMo at the desired configuration is no longer the scene's";
      EXPECT_TRUE(poses_near(world.wMf(c), cam.wMc_initial, 0.0)) << "the camera itself moved";
      // Its passenger's desired pose follows too; its current one does not.
      EXPECT_TRUE(poses_near(world.wMf_desired(i_side), wMb * cdMo.inverse() * bMc, 1e-10));
      EXPECT_TRUE(poses_near(world.wMf(i_side), cam.wMc_initial * bMc, kPoseTol));
      EXPECT_TRUE(poses_near(world.wMf_desired(i_still), still.wMc_desired, 0.0));
    }
    // Moving the camera leaves its desired pose relative to the body.
    const Pose X = random_pose(rng);
    world.set_camera_pose(c, X);
    EXPECT_TRUE(poses_near(world.wMf_desired(c), world.wMf(target) * cdMo.inverse(), 1e-12));
    EXPECT_TRUE(poses_near(world.wMf(i_side), X * bMc, kPoseTol));
  }
}

// ---- meshes ------------------------------------------------------------------------

// The asset itself: four vertices, four triangles, each wound so that
// (v1 - v0) x (v2 - v0) points away from the centroid.
TEST(WorldMesh, TetrahedronAssetHasOutwardWinding) {
  std::ifstream in(kTetrahedronFile);
  ASSERT_TRUE(in) << "cannot read " << kTetrahedronFile;
  std::vector<Vector3> v;
  std::vector<std::array<int, 3>> f;
  for (std::string line; std::getline(in, line);) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "v") {
      Vector3 p;
      ls >> p.x() >> p.y() >> p.z();
      v.push_back(p);
    } else if (tag == "f") {
      std::array<int, 3> idx{};
      ls >> idx[0] >> idx[1] >> idx[2];
      std::string extra;
      EXPECT_FALSE(ls >> extra) << "not a triangle: " << line;
      f.push_back(idx);
    }
  }
  ASSERT_EQ(v.size(), 4u);
  ASSERT_EQ(f.size(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(v[i], kTetrahedronVertices[i]) << "vertex " << i;
  const Vector3 centroid = 0.25 * (v[0] + v[1] + v[2] + v[3]);
  for (const auto& idx : f) {
    const Vector3 a = v[idx[0] - 1], b = v[idx[1] - 1], c = v[idx[2] - 1];
    EXPECT_GT((b - a).cross(c - a).dot(a - centroid), 0.0) << "face " << idx[0] << " " << idx[1] << " " << idx[2];
  }
}

// A scene file names its mesh relative to itself; the loader makes the path
// absolute and the world loads it at the body's pose.
TEST(WorldMesh, LoadsTheMeshOfAYamlScene) {
  const std::string yaml = R"(
world:
  bodies:
    - name: tetra
      pose: {translation: [0.5, -0.25, 1.0], rpy_deg: [0, 0, 90]}
      shape: {type: mesh, file: ../../assets/meshes/unit_tetrahedron.obj, scale: 2.0}
targets:
  - name: corner
    body: tetra
    points: [[0, 0, 0]]
cameras:
  - name: camera
    intrinsics: {fx: 800, fy: 800, cx: 320, cy: 240, width: 640, height: 480}
    initial_wMc: {translation: [0.1, 0.2, 4.0], rpy_deg: [180, 0, 0]}
    desired_wMc: {translation: [0, 0, 3.0], rpy_deg: [180, 0, 30]}
sensors:
  - name: p
    plugin: camera_points
    camera: camera
    params: {target: corner}
controller:
  plugin: regulator
  gain: 0.5
)";
  const Scene s = scene::load_scene_from_string(yaml, std::string(SERVOSIM_SOURCE_DIR) + "/tests/world/virtual.yaml");
  ASSERT_EQ(s.bodies.size(), 1u);
  EXPECT_TRUE(std::filesystem::path(s.bodies[0].shape.mesh_file).is_absolute()) << s.bodies[0].shape.mesh_file;
  EXPECT_TRUE(std::filesystem::equivalent(s.bodies[0].shape.mesh_file, kTetrahedronFile));
  const World world(s);

  // The poses, computed here from the numbers written above.
  const Pose wMb = make_pose(Eigen::AngleAxisd(kPi / 2.0, Vector3::UnitZ()).toRotationMatrix(),
                             Vector3(0.5, -0.25, 1.0));
  const Matrix3 Rx = Eigen::AngleAxisd(kPi, Vector3::UnitX()).toRotationMatrix();
  const Pose wMc0 = make_pose(Rx, Vector3(0.1, 0.2, 4.0));
  const Pose wMc1 = make_pose(Eigen::AngleAxisd(kPi / 6.0, Vector3::UnitZ()).toRotationMatrix() * Rx,
                              Vector3(0.0, 0.0, 3.0));
  EXPECT_TRUE(poses_near(world.wMf(world.frame_index("tetra")), wMb, 1e-12));
  EXPECT_TRUE(poses_near(world.wMf(world.frame_index("camera")), wMc0, 1e-12));
  EXPECT_TRUE(poses_near(world.wMf_desired(world.frame_index("camera")), wMc1, 1e-12));

  // Straight down onto the slanted face x + y + z = 2 (body frame), at the
  // body point (0.3, 0.4, 1.3).
  const Vector3 b_point(0.3, 0.4, 1.3);
  const Vector3 origin = wMb * b_point + Vector3(0, 0, 2.0);
  const auto expected = cast_polyhedron(tetrahedron_faces(2.0), wMb.inverse() * origin,
                                        wMb.linear().transpose() * -Vector3::UnitZ());
  ASSERT_TRUE(expected.has_value());
  EXPECT_NEAR(expected->t, 2.0, 1e-12);
  const auto hit = world.cast_ray(origin, -Vector3::UnitZ(), 5.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->distance, 2.0, kRayTol);
  EXPECT_LT((hit->normal - wMb.linear() * Vector3(1, 1, 1).normalized()).norm(), kRayTol);
}

// A scratch file, removed on destruction.
class ScratchFile {
 public:
  ScratchFile(const std::string& name, const std::string& text)
      : path_(std::filesystem::temp_directory_path() /
              ("servosim_world_test_" + std::to_string(::getpid()) + "_" +
               name)) {
    std::ofstream(path_, std::ios::binary) << text;
  }
  ~ScratchFile() {
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;
  std::string str() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

// The World constructor's error for a body's mesh, or "" when it loaded.
std::string mesh_error(const std::string& file) {
  try {
    const World world(scene_with({make_body("rock", mesh_shape(file, 1.0), Pose::Identity())}));
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(WorldMesh, MissingOrUnreadableMeshNamesTheFile) {
  const std::string missing = std::string(SERVOSIM_SOURCE_DIR) + "/assets/meshes/no_such_mesh.obj";
  const std::string missing_error = mesh_error(missing);
  EXPECT_NE(missing_error.find(missing), std::string::npos) << "got: '" << missing_error << "'";
  EXPECT_NE(missing_error.find("'rock'"), std::string::npos) << "got: '" << missing_error << "'";

  const ScratchFile garbage("garbage.obj", std::string("\x01\x02 this is not a mesh \xff\xfe\n"));
  const std::string garbage_error = mesh_error(garbage.str());
  EXPECT_NE(garbage_error.find(garbage.str()), std::string::npos) << "got: '" << garbage_error << "'";
  EXPECT_NE(garbage_error.back(), ' ') << "the reason is missing: '" << garbage_error << "'";

  // Readable, but without a single triangle (only a polyline).
  const ScratchFile lines("lines.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2 3\n");
  const std::string lines_error = mesh_error(lines.str());
  EXPECT_NE(lines_error.find(lines.str()), std::string::npos) << "got: '" << lines_error << "'";
  EXPECT_NE(lines_error.find("no triangles"), std::string::npos) << "got: '" << lines_error << "'";
}

}  // namespace
}  // namespace servosim::world
