// Tests of the camera_moments sensor plugin (sensors/camera_moments), through its C ABI only.
//
// Targets: a pentagon (`polygon`, region moments) and 6 points (`points`,
// discrete moments), both in the tilted plane z = 0.2 x - 0.1 y of the object
// frame. s = (a, xg, yg, alpha, xn, yn, an, qx, qy) (points: a = mu20 + mu02) and 14
// raw and centred moments of orders 1-3. On 29 scenes (viewing_scenes: 25
// random, 4 at or next to the desired pose):
// - s against moments computed here by an independent method: the integral
//   over a fan of triangles with the 7-point degree-5 Gauss rule (exact for
//   these polynomials of degree <= 3), centred moments integrated directly
//   (not from the raw ones), discrete moments summed; alpha within pi/2 of
//   alpha* of the desired image; xn, yn, an (Tahri & Chaumette 2005) with a*
//   the area of the desired image and Z* the depth of the target plane along
//   the true ray of the desired image's centroid, computed here; qx, qy from
//   complex moments c21, c30 summed or integrated here: 1e-9 relative, also
//   with a wrong model;
// - L_hat (depth current) against central differences of s under motions of
//   the fake camera, wMc <- wMc exp(+-h xi_k), h = 1e-6: each row within 1e-6
//   of its own largest entry (the moments span several orders of magnitude;
//   truncation O(h^2), rounding O(1e-16 / h) relative); L_true likewise, also
//   with a wrong model (the exact derivative of the measured s);
// - with a wrong model, L_hat gives each measured image point its true depth;
// - s*, L* against measure(current) at the desired pose: 1e-12 relative;
//   depth = desired: L* against the differences there; depth = constant: exact
//   for a fronto-parallel target at depth_value.
// alpha under a roll phi of the camera: alpha* - phi, within pi/2 of alpha*.
// xn, yn, an of a target in a plane parallel to the image, at a parallel
// desired view: an = Z and the translation block of L is -I3; qx, qy do not
// move with vx, vy, vz, wz.
// Loss of view and refused parameters, with their messages.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <functional>
#include <string>
#include <vector>

#include "finite_difference.hpp"
#include "sensor_plugin_harness.hpp"
#include "servosim/math/se3.hpp"

namespace servosim::test {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kValueRel = 1e-9;
constexpr double kExactRel = 1e-12;
constexpr double kFdRel = 1e-6;
const Near kExact{rows_near, kExactRel};
const Near kFd{rows_near, kFdRel};

Vector3 on_plane(double x, double y) { return {x, y, 0.2 * x - 0.1 * y}; }

std::vector<Vector3> pentagon() {
  return {on_plane(-0.12, -0.08), on_plane(0.1, -0.1), on_plane(0.14, 0.09), on_plane(-0.06, 0.11),
          on_plane(-0.14, 0.03)};
}

std::vector<Vector3> dots() {
  std::vector<Vector3> p = pentagon();
  p.push_back(on_plane(0.02, 0.01));
  return p;
}

const std::vector<std::string> kMoments = {"m10", "m01", "m20", "m11",  "m02",  "mu20", "mu11",
                                           "mu02", "m21", "m03", "mu30", "mu21", "mu12", "mu03"};

std::string list(const std::vector<std::string>& items) {
  std::string out = "[";
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + items[i];
  return out + "]";
}

void add_targets(FakeSensorHost& host) {
  host.set_target("poly", SERVOSIM_GEOMETRY_POLYGON, pentagon());
  host.set_target("dots", SERVOSIM_GEOMETRY_POINTS, dots());
  host.set_target("square", SERVOSIM_GEOMETRY_POLYGON,
                  {Vector3(-0.1, -0.1, 0), Vector3(0.1, -0.1, 0), Vector3(0.1, 0.1, 0), Vector3(-0.1, 0.1, 0)});
  host.set_target("edges", SERVOSIM_GEOMETRY_SEGMENTS, {Vector3(0, 0, 0), Vector3(0.1, 0, 0)});
  host.set_target("ball", SERVOSIM_GEOMETRY_SPHERE, {Vector3(0, 0, 0)}, 0.1);
  host.set_target("line", SERVOSIM_GEOMETRY_POINTS, {Vector3(0, 0, 0), Vector3(0.1, 0, 0), Vector3(0.2, 0, 0)});
  host.set_target("bent", SERVOSIM_GEOMETRY_POLYGON,
                  {Vector3(0, 0, 0), Vector3(0.1, 0, 0), Vector3(0.1, 0.1, 0.05), Vector3(0, 0.1, 0)});
  host.set_target("two", SERVOSIM_GEOMETRY_POINTS, {Vector3(0, 0, 0), Vector3(0.1, 0, 0)});
}

struct Case {
  std::string target;
  std::vector<std::string> features;
  bool region;
};

const std::vector<Case> kCases = {{"poly", {"a", "xg", "yg", "alpha", "xn", "yn", "an", "qx", "qy"}, true},
                                  {"dots", {"an", "qy", "xg", "a", "yg", "alpha", "yn", "xn", "qx"}, false}};

// The targets' plane n . X = 0 in the object frame: z = 0.2 x - 0.1 y.
const Vector3 kPlaneNormal = Vector3(-0.2, 0.1, 1.0).normalized();

Params params_of(const Case& c, const std::string& depth = "current", const std::string& depth_value = "1.0") {
  return {{"target", c.target},
          {"features", list(c.features)},
          {"moments", list(kMoments)},
          {"depth", depth},
          {"depth_value", depth_value}};
}

// ----------------------------------------------------------- reference moments

using Integrand = std::function<double(double, double)>;

// Integral over the polygon (any orientation, positive area) by a fan of
// triangles from vertex 0, each with the 7-point rule exact for degree 5.
double integrate(const std::vector<Eigen::Vector2d>& v, const Integrand& f) {
  const double r = std::sqrt(15.0);
  const double a1 = (6.0 - r) / 21.0, w1 = (155.0 - r) / 1200.0;
  const double a2 = (6.0 + r) / 21.0, w2 = (155.0 + r) / 1200.0;
  const double bary[7][3] = {{1.0 / 3, 1.0 / 3, 1.0 / 3}, {a1, a1, 1 - 2 * a1}, {a1, 1 - 2 * a1, a1},
                             {1 - 2 * a1, a1, a1},       {a2, a2, 1 - 2 * a2}, {a2, 1 - 2 * a2, a2},
                             {1 - 2 * a2, a2, a2}};
  const double w[7] = {0.225, w1, w1, w1, w2, w2, w2};
  double total = 0.0, signed_area = 0.0;
  for (std::size_t k = 1; k + 1 < v.size(); ++k) {
    const Eigen::Vector2d &p = v[0], &q = v[k], &s = v[k + 1];
    const double area = 0.5 * ((q - p).x() * (s - p).y() - (q - p).y() * (s - p).x());  // signed
    signed_area += area;
    double sum = 0.0;
    for (int n = 0; n < 7; ++n) {
      const Eigen::Vector2d x = bary[n][0] * p + bary[n][1] * q + bary[n][2] * s;
      sum += w[n] * f(x.x(), x.y());
    }
    total += area * sum;
  }
  return signed_area < 0.0 ? -total : total;
}

double sum_over(const std::vector<Eigen::Vector2d>& v, const Integrand& f) {
  double total = 0.0;
  for (const Eigen::Vector2d& x : v) total += f(x.x(), x.y());
  return total;
}

struct Reference {
  double a, xg, yg, alpha;  // a: the area feature, m00 of a region, mu20 + mu02 of points
  std::complex<double> q;   // of qx, qy
  std::function<double(int, int)> m, mu;
};

Reference reference(const FakeSensorHost& host, const Pose& cMo, const std::vector<Vector3>& body, bool region) {
  std::vector<Eigen::Vector2d> image;
  for (const Vector3& p : body) image.push_back(measured_image(host, cMo * p));
  const auto moment = [image, region](const Integrand& f) { return region ? integrate(image, f) : sum_over(image, f); };
  Reference r;
  const double m00 = moment([](double, double) { return 1.0; });
  r.xg = moment([](double x, double) { return x; }) / m00;
  r.yg = moment([](double, double y) { return y; }) / m00;
  r.m = [moment](int i, int j) {
    return moment([i, j](double x, double y) { return std::pow(x, i) * std::pow(y, j); });
  };
  const double xg = r.xg, yg = r.yg;
  r.mu = [moment, xg, yg](int i, int j) {
    return moment([=](double x, double y) { return std::pow(x - xg, i) * std::pow(y - yg, j); });
  };
  r.alpha = 0.5 * std::atan2(2.0 * r.mu(1, 1), r.mu(2, 0) - r.mu(0, 2));
  r.a = region ? m00 : r.mu(2, 0) + r.mu(0, 2);
  // q = c30 conj(c21)^3 / |c21|^4 of the centred complex moments
  using Complex = std::complex<double>;
  const auto complex_moment = [moment, xg, yg](int p, int q) {
    const auto part = [=](bool imag) {
      return moment([=](double x, double y) {
        const Complex z(x - xg, y - yg);
        const Complex v = std::pow(z, p) * std::pow(std::conj(z), q);
        return imag ? v.imag() : v.real();
      });
    };
    return Complex(part(false), part(true));
  };
  const Complex c21 = complex_moment(2, 1), c30 = complex_moment(3, 0);
  r.q = c30 * std::pow(std::conj(c21), 3) / std::pow(std::abs(c21), 4);
  return r;
}

// Z* of xn, yn, an: the depth of the target plane, seen from cdMo, along the
// true camera's ray through the measured centroid (xg, yg) of the desired image.
double desired_depth(const FakeSensorHost& host, const Pose& cdMo, double xg, double yg) {
  const Vector3 n = cdMo.linear() * kPlaneNormal;
  return n.dot(cdMo.translation()) / n.dot(true_ray(host, Eigen::Vector2d(xg, yg)));
}

VectorX expected_s(const FakeSensorHost& host, const Case& c, const Pose& wMo, const Pose& wMc, const Pose& wMcd) {
  const std::vector<Vector3> body = c.region ? pentagon() : dots();
  const Reference r = reference(host, inverse(wMc) * wMo, body, c.region);
  const Reference star = reference(host, inverse(wMcd) * wMo, body, c.region);
  const double Z_star = desired_depth(host, inverse(wMcd) * wMo, star.xg, star.yg);
  const double an = Z_star * std::sqrt(star.a / r.a);
  std::vector<double> s;
  for (const std::string& f : c.features)
    s.push_back(f == "a"    ? r.a
                : f == "xg" ? r.xg
                : f == "yg" ? r.yg
                : f == "xn" ? an * r.xg
                : f == "yn" ? an * r.yg
                : f == "an" ? an
                : f == "qx" ? r.q.real()
                : f == "qy" ? r.q.imag()
                            : star.alpha + std::remainder(r.alpha - star.alpha, kPi));
  for (const std::string& m : kMoments) {
    const bool centred = m.rfind("mu", 0) == 0;
    const int i = m[centred ? 2 : 1] - '0', j = m[centred ? 3 : 2] - '0';
    s.push_back(centred ? r.mu(i, j) : r.m(i, j));
  }
  return Eigen::Map<VectorX>(s.data(), static_cast<Eigen::Index>(s.size()));
}

::testing::AssertionResult values_near(const VectorX& got, const VectorX& want, double rel) {
  if (got.size() != want.size()) return ::testing::AssertionFailure() << "size " << got.size() << " != " << want.size();
  for (Eigen::Index i = 0; i < got.size(); ++i)
    if (!(std::abs(got(i) - want(i)) <= rel * std::abs(want(i)) + 1e-300))
      return ::testing::AssertionFailure() << "row " << i << ": " << got(i) << " != " << want(i) << " (rel " << rel
                                           << ")\ngot:\n"
                                           << got.transpose() << "\nwant:\n"
                                           << want.transpose();
  return ::testing::AssertionSuccess();
}

// ----------------------------------------------------------------- tests

TEST(CameraMomentsPlugin, DescriptorDeclaresItsParameters) {
  expect_descriptor(plugin(), "camera_moments",
                    {{"target", kRequired},
                     {"depth", "current"},
                     {"depth_value"},
                     {"features", "[a, xg, yg, alpha]", SERVOSIM_PARAM_STRING_LIST},
                     {"moments", "[]"},
                     {"mode", "ideal", SERVOSIM_PARAM_CHOICE}, {"threshold", "-1"}, {"gate", "15"}, {"min_dot_area", "4"},
                     {"pixel_noise", "0"}, {"blur", "0"}, {"centroid_noise", "0"}});
}

TEST(CameraMomentsPlugin, DimensionNamesAndPeriods) {
  FakeSensorHost host;
  add_targets(host);
  host.set_scene(Pose::Identity(), Pose::Identity(), Pose::Identity());
  using Names = std::vector<std::string>;
  const SensorInstance plain(plugin(), host, {{"target", "poly"}});
  EXPECT_EQ(plain.names(), (Names{"a", "xg", "yg", "alpha"}));
  EXPECT_EQ(plain.periods(), (std::vector<double>{0.0, 0.0, 0.0, kPi}));
  const SensorInstance mixed(plugin(), host,
                             {{"target", "poly"}, {"features", "[alpha, xg]"}, {"moments", "[mu20, m11]"}});
  EXPECT_EQ(mixed.names(), (Names{"alpha", "xg", "mu20", "m11"}));
  EXPECT_EQ(mixed.periods(), (std::vector<double>{kPi, 0.0, 0.0, 0.0}));
  const SensorInstance only_moments(plugin(), host, {{"target", "dots"}, {"features", "[]"}, {"moments", "[m20]"}});
  EXPECT_EQ(only_moments.names(), (Names{"m20"}));
  const SensorInstance normalised(plugin(), host, {{"target", "dots"}, {"features", "[xn, yn, an, alpha, a]"}});
  EXPECT_EQ(normalised.names(), (Names{"xn", "yn", "an", "alpha", "a"}));
  EXPECT_EQ(normalised.periods(), (std::vector<double>{0.0, 0.0, 0.0, kPi, 0.0}));
  // (xg, yg) is an image point only when both are rows: the centroid, drawn by frames and plots.
  const auto kinds = [](const SensorInstance& sensor) {
    std::vector<int32_t> k;
    for (const auto& r : sensor.rows()) k.push_back(r.kind);
    return k;
  };
  EXPECT_EQ(kinds(plain), (std::vector<int32_t>{SERVOSIM_FEATURE_GENERIC, SERVOSIM_FEATURE_IMAGE_X,
                                                SERVOSIM_FEATURE_IMAGE_Y, SERVOSIM_FEATURE_GENERIC}));
  EXPECT_EQ(plain.rows()[1].point, 0);
  EXPECT_EQ(kinds(mixed), std::vector<int32_t>(4, SERVOSIM_FEATURE_GENERIC));  // xg without yg
}

TEST(CameraMomentsPlugin, ValuesMatchAnIndependentIntegration) {
  for (const Case& c : kCases) {
    const auto value_near = [&c](const FakeSensorHost& host, const ViewingScene& sc, const VectorX& s,
                                 const Pose& wMc) {
      return values_near(s, expected_s(host, c, sc.wMo, wMc, sc.wMcd), kValueRel);
    };
    expect_values_match(plugin(), params_of(c), add_targets, viewing_scenes(601), c.target + ", ", value_near, kExact);
  }
}

TEST(CameraMomentsPlugin, InteractionMatrixMatchesFiniteDifferencesOfCameraMotion) {
  const auto scenes = viewing_scenes(602);
  for (const Case& c : kCases) {
    HostedSensor hs(plugin(), params_of(c), add_targets, scenes[0]);
    expect_matches_camera_motion(hs, scenes, c.target + ", ", kFd, kH);
  }
}

TEST(CameraMomentsPlugin, TrueMatrixIsTheDerivativeOfTheMeasuredMomentsUnderAWrongModel) {
  const auto scenes = viewing_scenes(603, 12);
  for (const Case& c : kCases) {
    HostedSensor hs(plugin(), params_of(c), add_targets, scenes[0], &kWrongModel);
    expect_only_true_matrix_is_the_derivative(hs, scenes, c.target + ", ", kFd, kH);
  }
}

// Under a wrong model L_hat keeps the true depth of each measured image point.
// Points: L_xg, L_yg are the means of the points' [6.16] at their measured
// positions and true depths Z_k (from the poses, here). Polygon: the plane
// (A, B, C) read back from L_a = [-aA, -aB, ...] and L_xg(vx) = -1/Zg gives
// every vertex its true inverse depth at its measured position.
TEST(CameraMomentsPlugin, EstimatedMatrixUsesTheTrueDepthOfEachMeasuredPoint) {
  const auto scenes = viewing_scenes(607, 12);
  HostedSensor hs(plugin(), {{"target", "dots"}, {"features", "[xg, yg]"}}, add_targets, scenes[0], &kWrongModel);
  const SensorInstance& points = hs.sensor;
  const SensorInstance region(plugin(), hs.host, {{"target", "poly"}, {"features", "[a, xg, yg]"}});
  for_each_scene(hs.host, scenes, "", [&](std::size_t, const ViewingScene& sc) {
    const Pose cMo = inverse(sc.wMc) * sc.wMo;
    const Measurement p = points.measure(SERVOSIM_AT_CURRENT);
    ASSERT_EQ(p.status, SERVOSIM_OK) << p.error;
    MatrixX mean = MatrixX::Zero(2, 6);
    for (const Vector3& oP : dots()) {
      const Eigen::Vector2d x = measured_image(hs.host, cMo * oP);
      const double Z = (cMo * oP).z();
      MatrixX L(2, 6);  // [6.16]
      L << -1 / Z, 0, x.x() / Z, x.x() * x.y(), -(1 + x.x() * x.x()), x.y(),
           0, -1 / Z, x.y() / Z, 1 + x.y() * x.y(), -x.x() * x.y(), -x.x();
      mean += L / static_cast<double>(dots().size());
    }
    EXPECT_TRUE(rows_near(p.L_hat, mean, 1e-12));

    const Measurement r = region.measure(SERVOSIM_AT_CURRENT);
    ASSERT_EQ(r.status, SERVOSIM_OK) << r.error;
    const double a = r.s(0), A = -r.L_hat(0, 0) / a, B = -r.L_hat(0, 1) / a;
    const double C = -r.L_hat(1, 0) - A * r.s(1) - B * r.s(2);
    for (const Vector3& oP : pentagon()) {
      const Eigen::Vector2d x = measured_image(hs.host, cMo * oP);
      EXPECT_NEAR(A * x.x() + B * x.y() + C, 1.0 / (cMo * oP).z(), 1e-9);
    }
  });
}

TEST(CameraMomentsPlugin, DesiredFeaturesEqualThoseMeasuredAtTheDesiredPose) {
  const auto scenes = viewing_scenes(604);
  const auto s_near = [](const VectorX& a, const VectorX& b) { return values_near(a, b, kExactRel); };
  for (const Case& c : kCases)
    for (const char* depth : {"current", "desired"}) {
      HostedSensor hs(plugin(), params_of(c, depth), add_targets, scenes[0], &kOtherModel);
      expect_desired_equals_learned(hs, scenes, c.target + ", depth " + depth + ", ", s_near, kExact);
    }
}

// Away from the desired pose the desired plane is not the current one.
TEST(CameraMomentsPlugin, DesiredDepthMatrixIsTheDerivativeAtTheDesiredPose) {
  const auto scenes = viewing_scenes(605);
  for (const Case& c : kCases) {
    HostedSensor hs(plugin(), params_of(c, "desired"), add_targets, scenes[0]);
    const SensorInstance exact(plugin(), hs.host, params_of(c, "current"));
    expect_desired_depth_is_the_derivative_at_the_desired_pose(hs, exact, scenes, c.target + ", ", kFd, kH);
  }
}

// depth = constant is exact for a target in a fronto-parallel plane at depth_value.
TEST(CameraMomentsPlugin, ConstantDepthIsExactForAFrontoParallelTargetAtThatDepth) {
  auto rng = seeded_rng(606);
  std::uniform_real_distribution<double> u(-0.2, 0.2), roll(-3.0, 3.0), depth(0.5, 1.5);
  const Vector3 n = on_plane(1, 0).cross(on_plane(0, 1)).normalized();  // the targets' plane normal, object frame
  for (const Case& c : kCases)
    for (int i = 0; i < 10; ++i) {
      SCOPED_TRACE(c.target + ", pose " + std::to_string(i));
      FakeSensorHost host;
      add_targets(host);
      const double Z = depth(rng);
      Pose cMo = Pose::Identity();
      cMo.linear() = Eigen::AngleAxisd(roll(rng), Vector3::UnitZ()).toRotationMatrix() *
                     Eigen::Quaterniond::FromTwoVectors(n, Vector3::UnitZ()).toRotationMatrix();
      cMo.translation() = Vector3(u(rng), u(rng), Z);  // the plane through the object origin, at depth Z
      // The desired camera 0.1 m further back (xn, yn, an take Z* and a* there).
      host.set_scene(Pose::Identity(), inverse(cMo), inverse(cMo) * pose_at(Vector3(0.01, -0.02, -0.1)));
      expect_constant_depth_is_exact(plugin(), host, params_of(c, "constant", std::to_string(Z)),
                                     params_of(c, "constant", std::to_string(1.3 * Z)), kFd, kH);
    }
}

// A roll phi of the camera about its optical axis turns the image by -phi:
// alpha = alpha* - phi, reported within pi/2 of alpha* (period pi).
TEST(CameraMomentsPlugin, OrientationFollowsARollOfTheCameraWithinHalfAPeriod) {
  const Pose wMcd = pose_at(Vector3(0.02, -0.03, -0.9));
  for (const Case& c : kCases) {
    HostedSensor hs(plugin(), {{"target", c.target}, {"features", "[alpha]"}}, add_targets,
                    {Pose::Identity(), wMcd, wMcd});
    const Measurement star = hs.sensor.measure(SERVOSIM_AT_DESIRED);
    ASSERT_EQ(star.status, SERVOSIM_OK) << star.error;
    for_each_roll(hs.sensor, hs.host, wMcd, c.target + ", ", [&](double phi, const Measurement& now) {
      EXPECT_NEAR(now.s(0), star.s(0) + std::remainder(-phi, kPi), 1e-9);
      EXPECT_LE(std::abs(now.s(0) - star.s(0)), 0.5 * kPi + 1e-12);
    });
  }
}

// Tahri & Chaumette 2005: a target in a plane parallel to the image at depth
// Z, the desired view parallel too (depth Z*, another centroid and roll):
// an = Z (1e-12 relative) and L_hat of (xn, yn, an), depth current, has the
// translation block -I3 (1e-12), as has L_true; then the differences agree
// (kFd). A square polygon and 6 points, 10 seeded configurations each.
TEST(CameraMomentsPlugin, NormalisedFeaturesDecoupleTranslationsForAParallelTarget) {
  const auto flat_targets = [](FakeSensorHost& host) {
    std::vector<Vector3> pts;
    for (const Vector3& p : dots()) pts.emplace_back(p.x(), p.y(), 0.0);
    host.set_target("flat_dots", SERVOSIM_GEOMETRY_POINTS, pts);
    std::vector<Vector3> poly;
    for (const Vector3& p : pentagon()) poly.emplace_back(p.x(), p.y(), 0.0);
    host.set_target("flat_poly", SERVOSIM_GEOMETRY_POLYGON, poly);
  };
  auto rng = seeded_rng(608);
  std::uniform_real_distribution<double> o(-0.2, 0.2), roll(-3.0, 3.0), depth(0.5, 1.5);
  const auto parallel_view = [&](double Z) {
    return pose_at(Vector3(o(rng) * Z, o(rng) * Z, Z), Eigen::AngleAxisd(roll(rng), Vector3::UnitZ()).toRotationMatrix());
  };
  for (const char* target : {"flat_poly", "flat_dots"})
    for (int i = 0; i < 10; ++i) {
      SCOPED_TRACE(std::string(target) + ", configuration " + std::to_string(i));
      const double Z = depth(rng);
      const Pose cMo = parallel_view(Z), cdMo = parallel_view(depth(rng));
      HostedSensor hs(plugin(), {{"target", target}, {"features", "[xn, yn, an, qx, qy]"}}, flat_targets,
                      {Pose::Identity(), inverse(cMo), inverse(cdMo)});
      const Measurement now = hs.sensor.measure(SERVOSIM_AT_CURRENT);
      ASSERT_EQ(now.status, SERVOSIM_OK) << now.error;
      EXPECT_NEAR(now.s(2), Z, 1e-12 * Z);
      EXPECT_TRUE(matrices_near(now.L_hat.topLeftCorner(3, 3), -Matrix3::Identity(), 1e-12));
      EXPECT_TRUE(matrices_near(now.L_true.topLeftCorner(3, 3), -Matrix3::Identity(), 1e-12));
      const double size = now.L_hat.bottomRows(2).cwiseAbs().maxCoeff();
      for (int c : {0, 1, 2, 5})
        for (int r = 3; r < 5; ++r) EXPECT_NEAR(now.L_hat(r, c), 0.0, 1e-10 * size) << r << "," << c;
      expect_matches_camera_motion(hs.sensor, hs.host, kFd, kH);
    }
}

// xn, yn, an need the desired image: with the target behind the desired
// camera they are lost, naming Z* and a*; the other features are not.
TEST(CameraMomentsPlugin, NormalisedFeaturesNeedTheDesiredImage) {
  FakeSensorHost host;
  add_targets(host);
  host.set_scene(Pose::Identity(), inverse(pose_at(Vector3(0.01, 0.02, 1.0))),
                 inverse(pose_at(Vector3(0.01, 0.02, -1.0))));
  const SensorInstance normalised(plugin(), host, {{"target", "dots"}, {"features", "[xg, an]"}});
  expect_lost(normalised.measure(SERVOSIM_AT_CURRENT),
              "camera_moments: target 'dots': xn, yn, an need Z* and a* of the desired image");
  const SensorInstance plain(plugin(), host, {{"target", "dots"}, {"features", "[a, xg]"}});
  const Measurement now = plain.measure(SERVOSIM_AT_CURRENT);
  EXPECT_EQ(now.status, SERVOSIM_OK) << now.error;
}

struct LossCase {
  std::string target, features;
  Vector3 cto;        // cMo translation
  double tilt_x;      // cMo rotation about x
  std::string message;
};

TEST(CameraMomentsPlugin, LossOfViewIsReported) {
  const std::vector<LossCase> cases = {
      // vertex 1 (0.1, -0.1, 0.03) at x = (1.25 + 0.1) / 1.03 > 1.28; vertex 0 at 1.13 / 0.984 inside
      {"poly", "[a, xg, yg, alpha]", Vector3(1.25, 0, 1), 0.0,
       "camera_moments: target 'poly': vertex 1 is behind the camera or outside the image"},
      {"dots", "[xg, yg]", Vector3(0, 0, -1), 0.0,
       "camera_moments: target 'dots': point 0 is behind the camera or outside the image"},
      // a square seen face-on, centred: mu20 = mu02, mu11 = 0
      {"square", "[a, xg, yg, alpha]", Vector3(0, 0, 1), 0.0,
       "camera_moments: target 'square': image_moments: orientation alpha undefined"},
      // the camera in the square's plane: its image is a segment
      {"square", "[a, xg, yg]", Vector3(0, 0, 1), kPi / 2, "camera_moments: target 'square': "},
      // a square seen face-on off the axis: its image is a square, centrally symmetric, c21 = 0
      {"square", "[qx]", Vector3(0.1, 0, 1), 0.0,
       "camera_moments: target 'square': image_moments: third-order invariants undefined"},
  };
  for (const LossCase& lc : cases) {
    SCOPED_TRACE(lc.message);
    FakeSensorHost host;
    add_targets(host);
    const Pose cMo = pose_at(lc.cto, Eigen::AngleAxisd(lc.tilt_x, Vector3::UnitX()).toRotationMatrix());
    host.set_scene(Pose::Identity(), inverse(cMo), inverse(pose_at(Vector3(0.01, 0.02, 1.0))));
    const SensorInstance sensor(plugin(), host, {{"target", lc.target}, {"features", lc.features}});
    expect_lost(sensor.measure(SERVOSIM_AT_CURRENT), lc.message);
    if (lc.target != "square") {
      const Measurement star = sensor.measure(SERVOSIM_AT_DESIRED);
      EXPECT_EQ(star.status, SERVOSIM_OK) << star.error;
    }
  }
}

TEST(CameraMomentsPlugin, BadParametersAreRefusedWithAMessage) {
  FakeSensorHost host;
  add_targets(host);
  host.set_scene(Pose::Identity(), Pose::Identity(), Pose::Identity());
  expect_refused(plugin(), host, {
      {{{"target", "edges"}}, "camera_moments: target 'edges' is a segments target; expected polygon"},
      {{{"target", "ball"}}, "camera_moments: target 'ball' is a sphere target; expected polygon"},
      {{{"target", "nowhere"}}, "camera_moments: parameter 'target': no target 'nowhere'"},
      {{{"depth", "current"}}, "missing required parameter 'target'"},
      {{{"target", "poly"}, {"features", "[a, area]"}},
       "camera_moments: parameter 'features': expected a list of a, xg, yg, alpha, xn, yn, an, qx, qy, got 'area'"},
      {{{"target", "poly"}, {"features", "[xg, xg]"}}, "camera_moments: parameter 'features': 'xg' is given twice"},
      {{{"target", "dots"}, {"features", "[an, xn, an]"}}, "camera_moments: parameter 'features': 'an' is given twice"},
      {{{"target", "poly"}, {"moments", "[m20, m20]"}}, "camera_moments: parameter 'moments': 'm20' is given twice"},
      {{{"target", "poly"}, {"moments", "[m3]"}}, "camera_moments: parameter 'moments': 'm3' is not a moment"},
      {{{"target", "poly"}, {"moments", "[n20]"}}, "camera_moments: parameter 'moments': 'n20' is not a moment"},
      {{{"target", "poly"}, {"moments", "[mu2x]"}}, "camera_moments: parameter 'moments': 'mu2x' is not a moment"},
      {{{"target", "poly"}, {"moments", "[m44]"}}, "camera_moments: parameter 'moments': 'm44' has order 8"},
      {{{"target", "poly"}, {"moments", "[mu10]"}}, "'mu10' is identically 0"},
      {{{"target", "poly"}, {"moments", "[m00]"}}, "'m00' is the area: use 'a' in parameter 'features'"},
      {{{"target", "poly"}, {"features", "[]"}}, "parameters 'features' and 'moments' are both empty"},
      {{{"target", "poly"}, {"features", "a"}}, "parameter 'features' of plugin 'camera_moments': expected"},
      {{{"target", "line"}, {"features", "[xg]"}},
       "camera_moments: target 'line': its vertices or points are all on one line"},
      {{{"target", "bent"}}, "camera_moments: target 'bent': vertex or point"},
      {{{"target", "two"}, {"features", "[xg]"}},
       "camera_moments: target 'two' has 2 vertices or points; expected at least 3"},
      {{{"target", "poly"}, {"depth", "far"}}, "expected one of: current, desired, constant, got 'far'"},
      {{{"target", "poly"}, {"depth", "constant"}, {"depth_value", "-1"}}, "parameter 'depth_value' of plugin 'camera_moments': expected a number > 0, got '-1'"},
      {{{"target", "poly"}, {"units", "pixels"}}, "unknown parameter 'units'"},
  });
}

}  // namespace
}  // namespace servosim::test
