// Tests of the proximity sensor plugin (sensors/proximity), through its C ABI
// only, over the test kit's fake host whose ray caster is a plane of the test's
// (z_p = 0 of a frame p, optionally cut at an edge), intersected here by a
// 3x3 solve that shares nothing with the plugin's formula.
//
// - s = the distances along each beam, against that solve, for tilted planes;
// - L_hat (normal: hit, fit) and L_true against central differences of s
//   under motions of the sensor frame (test kit, h = 1e-6), on planes tilted
//   by 0 to 65 deg, for the four parallel beams of Fig. 6.23, a fan from one
//   origin and random beams; each row within 1e-7 of its largest entry (the
//   worst error is printed);
// - normal: perpendicular is [ -u^T (u x o)^T ] ([6.103], [6.105]), the
//   derivative only where the plane is perpendicular to the beams;
// - o = 0, u = z_s: L is engine/vs rangefinder_interaction;
// - the planar rest [6.106]: four beams on a plane parallel to the tool, L of
//   rank 3 with kernel (v_x, v_y, omega_z), for every normal choice; on a
//   tilted plane the kernel is the plane's own motions (v . n = 0, omega // n);
// - no echo (nothing within max_range, closer than min_range, past the 80 deg
//   incidence, a dropout) is an invalid row with a message, never a distance;
//   `fit` without 3 echoes off one line is FEATURE_LOST;
// - noise and dropout: their statistics, the same seed giving the same
//   readings, another seed others, s* free of both;
// - refused parameters, with their messages.
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "finite_difference.hpp"
#include "sensor_plugin_harness.hpp"
#include "servosim/math/linalg.hpp"
#include "servosim/math/theta_u.hpp"
#include "servosim/vs/rangefinder_feature.hpp"

namespace servosim::test {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kFdRel = 1e-7;
const Near kFd{rows_near, kFdRel};

// The plane z_p = 0 of frame p (world frame), the half x_p >= edge of it.
struct WorldPlane {
  Pose wMp = Pose::Identity();
  double edge = -std::numeric_limits<double>::infinity();
};

// Where the line o + t u meets z_p = 0 of sMp (same frame as o, u): solve
// o + t u = p0 + alpha x_p + beta y_p for (t, alpha, beta).
std::optional<Vector3> line_plane(const Pose& sMp, const Vector3& o, const Vector3& u) {
  Matrix3 A;
  A.col(0) = u;
  A.col(1) = -sMp.linear().col(0);
  A.col(2) = -sMp.linear().col(1);
  const Eigen::FullPivLU<Matrix3> lu(A);
  if (!lu.isInvertible()) return std::nullopt;
  return lu.solve(sMp.translation() - o);
}

void cast_on(testkit::FakeHost& host, const WorldPlane& plane) {
  host.ray_caster = [plane](const Vector3& o, const Vector3& d, double) -> std::optional<sdk::RayHit> {
    const std::optional<Vector3> x = line_plane(plane.wMp, o, d);
    if (!x || !((*x)(0) > 0.0) || (*x)(1) < plane.edge) return std::nullopt;
    const Vector3 n = plane.wMp.linear().col(2);
    return sdk::RayHit{(*x)(0), n.dot(d) < 0.0 ? n : Vector3(-n)};  // facing the ray, as the host's
  };
}

struct BeamSet {
  std::string name;
  std::vector<Vector3> o, u;  // sensor frame; u unit
};

// Fig. 6.23: four beams parallel to z_s at (+-a, +-a, 0).
BeamSet fig_6_23(double a = 0.04) {
  BeamSet b{"Fig. 6.23", {}, {}};
  for (const auto& [x, y] : std::vector<std::pair<double, double>>{{a, a}, {-a, a}, {-a, -a}, {a, -a}}) {
    b.o.emplace_back(x, y, 0.0);
    b.u.push_back(Vector3::UnitZ());
  }
  return b;
}

// Five beams from one origin: z_s and four at 10 deg around it.
BeamSet fan() {
  BeamSet b{"fan", {}, {}};
  const Vector3 o(0.01, -0.02, 0.005);
  b.o.push_back(o);
  b.u.push_back(Vector3::UnitZ());
  for (int k = 0; k < 4; ++k) {
    const double phi = 0.5 * kPi * k + 0.3;
    b.o.push_back(o);
    b.u.push_back(rotation_from_theta_u(10.0 * kDeg * Vector3(std::cos(phi), std::sin(phi), 0.0)) * Vector3::UnitZ());
  }
  return b;
}

// 4 to 6 beams, origins within 5 cm, directions within 12 deg of z_s.
BeamSet random_beams(std::mt19937& rng) {
  std::uniform_int_distribution<int> count(4, 6);
  std::uniform_real_distribution<double> t(-0.05, 0.05);
  BeamSet b{"random", {}, {}};
  for (int i = count(rng); i > 0; --i) {
    b.o.emplace_back(t(rng), t(rng), t(rng));
    b.u.push_back(random_small_rotation(rng, 12.0 * kDeg) * Vector3::UnitZ());
  }
  return b;
}

std::string list(const std::vector<Vector3>& v) {
  std::ostringstream os;
  os << std::setprecision(17) << "[";
  for (std::size_t i = 0; i < v.size(); ++i) os << (i ? ", " : "") << v[i].x() << ", " << v[i].y() << ", " << v[i].z();
  os << "]";
  return os.str();
}

Params beam_params(const BeamSet& b, const std::string& normal = "hit") {
  return {{"origins", list(b.o)}, {"directions", list(b.u)}, {"normal", normal}};
}

// A plane in the sensor frame meeting z_s at `distance`, its normal `tilt`
// from z_s about an axis of the sensor's xy-plane at angle `azimuth`.
Pose tilted_plane(double tilt, double azimuth, double distance = 0.4) {
  Pose sMp = Pose::Identity();
  sMp.linear() = rotation_from_theta_u(tilt * Vector3(std::cos(azimuth), std::sin(azimuth), 0.0)) *
                 rotation_from_theta_u(Vector3(0.0, 0.0, 0.7 * azimuth));  // a spin of p about its normal
  sMp.translation() = Vector3(0.0, 0.0, distance) + sMp.linear() * Vector3(0.05, -0.1, 0.0);  // origin off the beam
  return sMp;
}

// The host with the sensor ("camera", the kit's own frame) at wMs and the plane
// sMp seen from it.
struct Rig {
  explicit Rig(const Pose& wMs = Pose::Identity(), const Pose& sMp = tilted_plane(0.0, 0.0)) { set(wMs, sMp); }
  void set(const Pose& wMs, const Pose& sMp, double edge = -std::numeric_limits<double>::infinity()) {
    host.place(host.own_frame, wMs);
    plane = WorldPlane{wMs * sMp, edge};
    cast_on(host, plane);
  }
  // The distances along the beams, by the test's own solve, in the sensor frame.
  VectorX distances(const BeamSet& b) const {
    const Pose sMp = inverse(host.current.at(host.own_frame)) * plane.wMp;
    VectorX d(static_cast<Eigen::Index>(b.o.size()));
    for (std::size_t i = 0; i < b.o.size(); ++i) d(static_cast<Eigen::Index>(i)) = (*line_plane(sMp, b.o[i], b.u[i]))(0);
    return d;
  }
  FakeSensorHost host;
  WorldPlane plane;
};

Pose random_pose(std::mt19937& rng) {
  std::uniform_real_distribution<double> t(-1.0, 1.0);
  return pose_at(Vector3(t(rng), t(rng), t(rng)), random_rotation(rng));
}

// [ -u^T  (u x o)^T ], the perpendicular-plane model of every beam ([6.103], [6.105]).
MatrixX perpendicular_model(const BeamSet& b) {
  MatrixX L(static_cast<Eigen::Index>(b.o.size()), 6);
  for (std::size_t i = 0; i < b.o.size(); ++i)
    L.row(static_cast<Eigen::Index>(i)) << -b.u[i].transpose(), b.u[i].cross(b.o[i]).transpose();
  return L;
}

// The largest row-relative error of L against the differences (rows_near's measure).
double worst_row_error(const MatrixX& L, const MatrixX& fd) {
  double worst = 0.0;
  for (Eigen::Index r = 0; r < L.rows(); ++r)
    worst = std::max(worst, (L.row(r) - fd.row(r)).cwiseAbs().maxCoeff() / L.row(r).cwiseAbs().maxCoeff());
  return worst;
}

const std::vector<double> kTiltsDeg = {0.0, 15.0, 35.0, 55.0, 65.0};

std::vector<BeamSet> beam_sets(unsigned stream) {
  auto rng = seeded_rng(stream);
  std::vector<BeamSet> sets = {fig_6_23(), fan()};
  for (int i = 0; i < 3; ++i) sets.push_back(random_beams(rng));
  return sets;
}

TEST(ProximityPlugin, DescriptorDeclaresItsParameters) {
  expect_descriptor(plugin(), "proximity",
                    {{"origins", "[0, 0, 0]", SERVOSIM_PARAM_NUMBER_LIST},
                     {"directions", "[0, 0, 1]", SERVOSIM_PARAM_NUMBER_LIST},
                     {"min_range", "0.0", SERVOSIM_PARAM_NUMBER},
                     {"max_range", "2.0", SERVOSIM_PARAM_NUMBER},
                     {"noise_sigma", "0.0", SERVOSIM_PARAM_NUMBER},
                     {"dropout", "0.0", SERVOSIM_PARAM_NUMBER},
                     {"normal", "hit", SERVOSIM_PARAM_CHOICE}});
}

TEST(ProximityPlugin, OneRowPerBeam) {
  Rig rig;
  const SensorInstance sensor(plugin(), rig.host, beam_params(fan()));
  const auto rows = sensor.rows();
  ASSERT_EQ(rows.size(), 5u);
  for (int r = 0; r < 5; ++r) {
    EXPECT_EQ(rows[r].name, "d" + std::to_string(r));
    EXPECT_EQ(rows[r].kind, SERVOSIM_FEATURE_GENERIC);
    EXPECT_EQ(rows[r].period, 0.0);
  }
}

TEST(ProximityPlugin, DistancesAreAlongEachBeamToTheSurface) {
  auto rng = seeded_rng(901);
  for (const BeamSet& b : beam_sets(902)) {
    for (double tilt : kTiltsDeg) {
      SCOPED_TRACE(b.name + ", tilt " + std::to_string(tilt));
      Rig rig(random_pose(rng), tilted_plane(tilt * kDeg, 1.1));
      const SensorInstance sensor(plugin(), rig.host, beam_params(b));
      const Measurement m = sensor.measure(SERVOSIM_AT_CURRENT);
      ASSERT_EQ(m.status, SERVOSIM_OK) << m.error;
      EXPECT_TRUE(m.all_valid());
      EXPECT_TRUE(matrices_near(m.s, rig.distances(b), 1e-12));
      EXPECT_TRUE(m.has_L_true);
    }
  }
}

// The derivation's sign, checked by the test kit's central differences: the
// sensor frame moved by wMs exp(+-h xi_j), the plane fixed in the world.
TEST(ProximityPlugin, InteractionMatrixMatchesFiniteDifferencesOnTiltedPlanes) {
  auto rng = seeded_rng(903);
  double worst_hit = 0.0, worst_fit = 0.0, worst_true = 0.0;
  for (const BeamSet& b : beam_sets(904)) {
    for (double tilt : kTiltsDeg) {
      for (double azimuth : {0.0, 2.0, -2.5}) {
        SCOPED_TRACE(b.name + ", tilt " + std::to_string(tilt) + ", azimuth " + std::to_string(azimuth));
        Rig rig(random_pose(rng), tilted_plane(tilt * kDeg, azimuth));
        for (const char* normal : {"hit", "fit"}) {
          SCOPED_TRACE(normal);
          const SensorInstance sensor(plugin(), rig.host, beam_params(b, normal));
          const Measurement m = sensor.measure(SERVOSIM_AT_CURRENT);
          ASSERT_EQ(m.status, SERVOSIM_OK) << m.error;
          ASSERT_TRUE(m.all_valid());
          const MatrixX L_fd = camera_motion_interaction(sensor, rig.host, kH);
          EXPECT_TRUE(kFd(m.L_hat, L_fd));
          EXPECT_TRUE(kFd(m.L_true, L_fd));
          double& worst = std::string(normal) == "hit" ? worst_hit : worst_fit;
          worst = std::max(worst, worst_row_error(m.L_hat, L_fd));
          worst_true = std::max(worst_true, worst_row_error(m.L_true, L_fd));
        }
      }
    }
  }
  std::cout << "[ worst ] row-relative |L - finite differences|: L_hat (hit) " << worst_hit << ", L_hat (fit) "
            << worst_fit << ", L_true " << worst_true << "\n";
}

// The chapter's model n = -u: [ -u^T (u x o)^T ] whatever the plane; the
// derivative where the plane is perpendicular to parallel beams, a model
// error (not within 1e-3) where it is tilted. L_true stays the derivative.
TEST(ProximityPlugin, PerpendicularModelIsTheChaptersAndWrongOnTiltedPlanes) {
  auto rng = seeded_rng(905);
  for (const BeamSet& b : beam_sets(906)) {
    for (double tilt : kTiltsDeg) {
      SCOPED_TRACE(b.name + ", tilt " + std::to_string(tilt));
      Rig rig(random_pose(rng), tilted_plane(tilt * kDeg, 0.4));
      const SensorInstance sensor(plugin(), rig.host, beam_params(b, "perpendicular"));
      const Measurement m = sensor.measure(SERVOSIM_AT_CURRENT);
      ASSERT_EQ(m.status, SERVOSIM_OK) << m.error;
      EXPECT_TRUE(matrices_near(m.L_hat, perpendicular_model(b), 1e-15));
      const MatrixX L_fd = camera_motion_interaction(sensor, rig.host, kH);
      EXPECT_TRUE(kFd(m.L_true, L_fd));
      if (tilt == 0.0 && b.name == "Fig. 6.23") {
        EXPECT_TRUE(kFd(m.L_hat, L_fd));
      } else {
        EXPECT_FALSE(rows_near(m.L_hat, L_fd, 1e-3));
      }
    }
  }
}

// One beam along z_s from the origin: the engine's exact L_Z and, on a
// perpendicular plane, [6.103].
TEST(ProximityPlugin, BeamAlongTheSensorAxisIsTheEnginesRangefinder) {
  auto rng = seeded_rng(907);
  const BeamSet one{"z_s", {Vector3::Zero()}, {Vector3::UnitZ()}};
  for (double tilt : kTiltsDeg) {
    SCOPED_TRACE("tilt " + std::to_string(tilt));
    const Pose sMp = tilted_plane(tilt * kDeg, -1.3, 0.6);
    Rig rig(random_pose(rng), sMp);
    const SensorInstance sensor(plugin(), rig.host, beam_params(one));
    const Measurement m = sensor.measure(SERVOSIM_AT_CURRENT);
    ASSERT_EQ(m.status, SERVOSIM_OK) << m.error;
    const RowVector6 engine = rangefinder_interaction(sMp.linear().col(2), m.s(0));
    EXPECT_TRUE(matrices_near(m.L_hat, engine, 1e-12));
    if (tilt == 0.0) {
      RowVector6 printed;
      printed << 0.0, 0.0, -1.0, 0.0, 0.0, 0.0;  // [6.103]
      EXPECT_TRUE(matrices_near(m.L_hat, printed, 1e-12));
    }
  }
}

// [6.106]: the four beams of Fig. 6.23 on a plane parallel to the tool give L
// of rank 3, whose kernel is (v_x, v_y, omega_z): the tool may slide on the
// plane and turn about its normal. Each row is then [6.105].
TEST(ProximityPlugin, FourBeamsOnAParallelPlaneMakeThePlanarRest) {
  const BeamSet b = fig_6_23(0.05);
  MatrixX S_star = MatrixX::Zero(6, 3);  // (v_x, v_y, omega_z)
  S_star(0, 0) = S_star(1, 1) = S_star(5, 2) = 1.0;
  MatrixX L_105(4, 6);
  for (int i = 0; i < 4; ++i) L_105.row(i) = rangefinder_interaction_parallel(b.o[static_cast<std::size_t>(i)]);
  auto rng = seeded_rng(908);
  Rig rig(random_pose(rng), tilted_plane(0.0, 0.0, 0.1));
  for (const char* normal : {"hit", "fit", "perpendicular"}) {
    SCOPED_TRACE(normal);
    const SensorInstance sensor(plugin(), rig.host, beam_params(b, normal));
    const Measurement m = sensor.measure(SERVOSIM_AT_CURRENT);
    ASSERT_EQ(m.status, SERVOSIM_OK) << m.error;
    EXPECT_TRUE(matrices_near(m.s, VectorX::Constant(4, 0.1), 1e-14));
    EXPECT_TRUE(matrices_near(m.L_hat, L_105, 1e-12));
    EXPECT_EQ(rank(m.L_hat), 3);
    EXPECT_TRUE(same_subspace(kernel_basis(m.L_hat), S_star));
    EXPECT_TRUE(same_subspace(kernel_basis(m.L_true), S_star));
  }
}

// On a tilted plane (normal n in the sensor frame) the four beams still fix 3
// dof; the free ones are the plane's own: v . n = 0 and omega // n.
TEST(ProximityPlugin, FourBeamsOnATiltedPlaneLeaveThePlanesOwnMotionsFree) {
  const BeamSet b = fig_6_23(0.05);
  for (double tilt : {15.0, 35.0, 55.0}) {
    SCOPED_TRACE("tilt " + std::to_string(tilt));
    const Pose sMp = tilted_plane(tilt * kDeg, 0.9, 0.3);
    Rig rig(Pose::Identity(), sMp);
    const Vector3 n = sMp.linear().col(2);
    MatrixX free = MatrixX::Zero(6, 3);
    free.block<3, 1>(0, 0) = sMp.linear().col(0);
    free.block<3, 1>(0, 1) = sMp.linear().col(1);
    free.block<3, 1>(3, 2) = n;
    for (const char* normal : {"hit", "fit"}) {
      SCOPED_TRACE(normal);
      const SensorInstance sensor(plugin(), rig.host, beam_params(b, normal));
      const Measurement m = sensor.measure(SERVOSIM_AT_CURRENT);
      ASSERT_EQ(m.status, SERVOSIM_OK) << m.error;
      EXPECT_EQ(rank(m.L_hat), 3);
      EXPECT_TRUE(same_subspace(kernel_basis(m.L_hat), free));
    }
  }
}

// ---------------------------------------------------------------- no echo --

// Beam i's row is invalid and every other row valid.
::testing::AssertionResult only_lost(const Measurement& m, const std::vector<int>& lost) {
  if (!m.ok()) return ::testing::AssertionFailure() << "status " << m.status << ": " << m.error;
  for (std::size_t r = 0; r < m.valid.size(); ++r) {
    const bool want_lost = std::find(lost.begin(), lost.end(), static_cast<int>(r)) != lost.end();
    if (m.valid[r] != (want_lost ? 0 : 1))
      return ::testing::AssertionFailure() << "row " << r << ": valid = " << int(m.valid[r]);
  }
  return ::testing::AssertionSuccess();
}

bool logged(const testkit::FakeHost& host, const std::string& wanted) {
  return std::any_of(host.logs.begin(), host.logs.end(),
                     [&](const std::string& l) { return l.find(wanted) != std::string::npos; });
}

TEST(ProximityPlugin, NothingWithinRangeIsNoEcho) {
  Rig rig(Pose::Identity(), tilted_plane(30.0 * kDeg, 0.0, 0.5));
  const BeamSet b = fig_6_23();
  const VectorX d = rig.distances(b);
  // max_range between the shortest and the longest distance: the far beams have no echo.
  const double cut = 0.5 * (d.minCoeff() + d.maxCoeff());
  Params p = beam_params(b);
  p.emplace_back("max_range", std::to_string(cut));
  const SensorInstance sensor(plugin(), rig.host, p);
  std::vector<int> far;
  for (int i = 0; i < 4; ++i)
    if (d(i) > cut) far.push_back(i);
  ASSERT_FALSE(far.empty());
  const Measurement m = sensor.measure(SERVOSIM_AT_CURRENT);
  EXPECT_TRUE(only_lost(m, far));
  EXPECT_TRUE(logged(rig.host, "proximity 'sensor': beam " + std::to_string(far[0]) + " (row d" +
                                   std::to_string(far[0]) + ") has no echo: nothing within max_range"));
  // The plane behind the sensor: no beam has an echo, and none gets a distance.
  rig.set(Pose::Identity(), tilted_plane(0.0, 0.0, -0.5));
  EXPECT_TRUE(only_lost(sensor.measure(SERVOSIM_AT_CURRENT), {0, 1, 2, 3}));
}

TEST(ProximityPlugin, CloserThanMinRangeIsNoEcho) {
  Rig rig(Pose::Identity(), tilted_plane(30.0 * kDeg, 0.0, 0.5));
  const BeamSet b = fig_6_23();
  const VectorX d = rig.distances(b);
  const double cut = 0.5 * (d.minCoeff() + d.maxCoeff());
  Params p = beam_params(b);
  p.emplace_back("min_range", std::to_string(cut));
  const SensorInstance sensor(plugin(), rig.host, p);
  std::vector<int> near;
  for (int i = 0; i < 4; ++i)
    if (d(i) < cut) near.push_back(i);
  EXPECT_TRUE(only_lost(sensor.measure(SERVOSIM_AT_CURRENT), near));
  EXPECT_TRUE(logged(rig.host, "closer than min_range"));
}

// The engine's 80 deg rule, on beams of any direction: a beam 79 deg from the
// normal has its echo, one 81 deg from it has none.
TEST(ProximityPlugin, GrazingBeamsHaveNoEcho) {
  const Vector3 axis = Vector3(0.3, -1.0, 0.0).normalized();
  const BeamSet b{"grazing",
                  {Vector3(0.01, 0.0, 0.0), Vector3(-0.01, 0.02, 0.0)},
                  {rotation_from_theta_u(49.0 * kDeg * axis) * Vector3::UnitZ(),
                   rotation_from_theta_u(51.0 * kDeg * axis) * Vector3::UnitZ()}};
  // The plane's normal 30 deg from z_s about the same axis, the other way: 79 and 81 deg from the beams.
  Pose sMp = pose_at(Vector3(0.0, 0.0, 0.3), rotation_from_theta_u(-30.0 * kDeg * axis));
  Rig rig(Pose::Identity(), sMp);
  const SensorInstance sensor(plugin(), rig.host, beam_params(b));
  EXPECT_TRUE(only_lost(sensor.measure(SERVOSIM_AT_CURRENT), {1}));
  EXPECT_TRUE(logged(rig.host, "beam 1 (row d1) has no echo: " + describe(RangefinderEcho::kGrazing)));
}

// `fit` needs 3 echoes not on one line: fewer, or on one line, and the
// reading is FEATURE_LOST, saying so.
TEST(ProximityPlugin, FitWithoutAPlaneOfEchoesIsLost) {
  const BeamSet b = fig_6_23();  // beams 0 and 3 at x = +0.04, 1 and 2 at x = -0.04
  // The plane only for x_p >= 0: beams 1 and 2 miss.
  Rig rig;
  rig.set(Pose::Identity(), tilted_plane(0.0, 0.0, 0.3) * pose_at(Vector3(-0.05, 0.1, 0.0)), 0.0);
  const SensorInstance fit(plugin(), rig.host, beam_params(b, "fit"));
  expect_lost(fit.measure(SERVOSIM_AT_CURRENT),
              "proximity 'sensor': normal: fit needs at least 3 echoes whose hit points are not on one line, got 2");
  const SensorInstance hit(plugin(), rig.host, beam_params(b, "hit"));
  EXPECT_TRUE(only_lost(hit.measure(SERVOSIM_AT_CURRENT), {1, 2}));
  // Three echoes on one line (x = 0.04, 0.06, 0.08 at y = 0), the fourth beam missing.
  const BeamSet line{"line",
                     {Vector3(0.04, 0.0, 0.0), Vector3(0.06, 0.0, 0.0), Vector3(0.08, 0.0, 0.0), Vector3(-0.04, 0.03, 0.0)},
                     {Vector3::UnitZ(), Vector3::UnitZ(), Vector3::UnitZ(), Vector3::UnitZ()}};
  const SensorInstance on_line(plugin(), rig.host, beam_params(line, "fit"));
  expect_lost(on_line.measure(SERVOSIM_AT_CURRENT), "got 3 on one line");
}

// --------------------------------------------------------- noise, dropout --

Params noisy(double sigma, double dropout, const std::string& normal = "hit") {
  Params p = beam_params(fig_6_23(), normal);
  p.emplace_back("noise_sigma", std::to_string(sigma));
  p.emplace_back("dropout", std::to_string(dropout));
  return p;
}

TEST(ProximityPlugin, NoiseIsGaussianWithTheGivenSigma) {
  Rig rig(Pose::Identity(), tilted_plane(20.0 * kDeg, 0.5, 0.4));
  const VectorX d = rig.distances(fig_6_23());
  const double sigma = 0.01;
  const SensorInstance sensor(plugin(), rig.host, noisy(sigma, 0.0), "sensor", 42);
  const int readings = 2000;
  double sum = 0.0, sum2 = 0.0;
  int n = 0, beyond_3_sigma = 0;
  for (int k = 0; k < readings; ++k) {
    const Measurement m = sensor.measure(SERVOSIM_AT_CURRENT);
    ASSERT_TRUE(m.ok() && m.all_valid()) << m.error;
    for (int i = 0; i < 4; ++i) {
      const double r = m.s(i) - d(i);
      sum += r;
      sum2 += r * r;
      beyond_3_sigma += std::abs(r) > 3.0 * sigma ? 1 : 0;
      ++n;
    }
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  std::cout << "[ info ] noise over " << n << " distances: mean " << mean << ", sigma " << sd << " (asked " << sigma
            << "), beyond 3 sigma " << beyond_3_sigma << "\n";
  EXPECT_LT(std::abs(mean), 4.0 * sigma / std::sqrt(n));
  EXPECT_NEAR(sd, sigma, 0.04 * sigma);  // the sample sigma's own sigma is 0.8% here
  EXPECT_LT(beyond_3_sigma, 0.0027 * n * 2.0);  // 0.27% for a Gaussian
  // s* is the scene's reference, not a reading: no noise.
  const Measurement star = sensor.measure(SERVOSIM_AT_DESIRED);
  ASSERT_EQ(star.status, SERVOSIM_OK) << star.error;
  EXPECT_TRUE(matrices_near(star.s, d, 1e-12));
}

TEST(ProximityPlugin, DropoutsAreLostRowsAtTheGivenRate) {
  Rig rig(Pose::Identity(), tilted_plane(20.0 * kDeg, 0.5, 0.4));
  const double p = 0.25;
  const SensorInstance sensor(plugin(), rig.host, noisy(0.0, p), "sensor", 7);
  const int readings = 2000;
  int lost = 0;
  for (int k = 0; k < readings; ++k) {
    const Measurement m = sensor.measure(SERVOSIM_AT_CURRENT);
    ASSERT_EQ(m.status, SERVOSIM_OK) << m.error;
    for (int i = 0; i < 4; ++i) lost += m.valid[static_cast<std::size_t>(i)] == 0 ? 1 : 0;
  }
  const int n = 4 * readings;
  const double rate = static_cast<double>(lost) / n;
  std::cout << "[ info ] dropout rate " << rate << " over " << n << " beams (asked " << p << ")\n";
  EXPECT_NEAR(rate, p, 4.0 * std::sqrt(p * (1.0 - p) / n));
  EXPECT_TRUE(rig.host.logs.empty()) << "a dropout is the sensor's nature, not a message: " << rig.host.logs[0];
  for (int k = 0; k < 50; ++k) {  // s* never drops out
    const Measurement star = sensor.measure(SERVOSIM_AT_DESIRED);
    ASSERT_EQ(star.status, SERVOSIM_OK) << star.error;
    EXPECT_TRUE(star.all_valid());
  }
}

// Same seed, same readings (valid flags, values and L_hat); another seed,
// other readings. Measuring s* in between draws nothing.
TEST(ProximityPlugin, TheSeedDecidesEveryDraw) {
  Rig rig(Pose::Identity(), tilted_plane(20.0 * kDeg, 0.5, 0.4));
  const auto readings = [&](uint64_t seed, bool with_s_star) {
    const SensorInstance sensor(plugin(), rig.host, noisy(0.002, 0.2, "fit"), "sensor", seed);
    std::vector<Measurement> out;
    for (int k = 0; k < 40; ++k) {
      if (with_s_star) sensor.measure(SERVOSIM_AT_DESIRED);
      out.push_back(sensor.measure(SERVOSIM_AT_CURRENT));
    }
    return out;
  };
  const auto same = [](const std::vector<Measurement>& a, const std::vector<Measurement>& b) {
    for (std::size_t k = 0; k < a.size(); ++k) {
      if (a[k].status != b[k].status || a[k].valid != b[k].valid) return false;
      if (a[k].ok() && (a[k].s != b[k].s || a[k].L_hat != b[k].L_hat)) return false;
    }
    return true;
  };
  const auto first = readings(123, false);
  EXPECT_TRUE(same(first, readings(123, false)));
  EXPECT_TRUE(same(first, readings(123, true)));
  EXPECT_FALSE(same(first, readings(124, false)));
  // With noise, `fit` is realistic: L_hat is not L_true.
  const auto ok = std::find_if(first.begin(), first.end(), [](const Measurement& m) { return m.ok() && m.all_valid(); });
  ASSERT_NE(ok, first.end());
  EXPECT_FALSE(rows_near(ok->L_hat, ok->L_true, 1e-6));
}

// ------------------------------------------------------------- refusals --

TEST(ProximityPlugin, RefusesBeamsItCannotUse) {
  Rig rig;
  const BeamSet line{"line",
                     {Vector3(0.0, 0.0, 0.0), Vector3(0.05, 0.0, 0.0), Vector3(0.1, 0.0, 0.0)},
                     {Vector3::UnitZ(), Vector3::UnitZ(), Vector3::UnitZ()}};
  const BeamSet two{"two", {Vector3::Zero(), Vector3(0.05, 0.0, 0.0)}, {Vector3::UnitZ(), Vector3::UnitZ()}};
  expect_refused(plugin(), rig.host,
                 {{{{"origins", "[0, 0, 0, 1]"}}, "proximity: parameter 'origins': expected 3 numbers (x, y, z) per beam, "
                                                  "got 4 numbers"},
                  {{{"origins", "[0, 0]"}}, "parameter 'origins' of plugin 'proximity': expected a list of 3 to 192"},
                  {{{"directions", "[0, 0, 1, 1]"}}, "parameter 'directions': expected 3 numbers"},
                  {{{"origins", "[0, 0, 0, 0.1, 0, 0]"}, {"directions", "[0, 0, 1]"}},
                   "proximity: parameters 'origins' and 'directions': 2 origins but 1 directions"},
                  {{{"directions", "[0, 0, 0]"}}, "proximity: parameter 'directions': beam 0 has no direction"},
                  {{{"min_range", "0.5"}, {"max_range", "0.2"}},
                   "proximity: parameter 'max_range' (0.2 m) must be greater than 'min_range' (0.5 m)"},
                  {{{"dropout", "1"}}, "dropout"},
                  {{{"noise_sigma", "-0.1"}}, "noise_sigma"},
                  {beam_params(two, "fit"), "proximity: parameter 'normal': fit needs at least 3 beams, got 2"},
                  {beam_params(line, "fit"), "fit needs beams that are not all in one plane"}});
  // The same beams are fine with a normal that needs no fit.
  EXPECT_EQ(SensorInstance::try_create(plugin(), rig.host, beam_params(line, "hit")).status, SERVOSIM_OK);
}

}  // namespace
}  // namespace servosim::test
