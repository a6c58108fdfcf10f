// example_centroid's own test: the built plugin loaded through its C ABI with
// servosim's test kit (servosim/testkit.hpp), as the host would drive it,
// over a FakeHost that holds a camera and a square target of 4 points.
//
// - the rows declare one image point (x and y of point 0, normalized);
// - s is the mean of the points' projections [6.12], computed here, now and
//   at the desired configuration;
// - L_true matches central differences of s under the six twist generators
//   of the camera frame at 20 seeded random poses (check_jacobian, each row
//   within 1e-6 of its largest entry); L_hat, the point matrix at the mean
//   depth, does not;
// - fronto-parallel poses: L_hat's translation columns are exact, its
//   rotation columns are not: L_true - L_hat holds exactly the spread of the
//   image points (their second-order centred moments n20, n11, n02);
// - refusals: a missing or unknown target (SERVOSIM_BAD_PARAMETER at
//   creation), a point behind the camera (SERVOSIM_FEATURE_LOST).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <servosim/math/se3.hpp>
#include <servosim/testkit.hpp>

namespace {

using servosim::Pose;
using servosim::Vector3;
namespace testkit = servosim::testkit;

constexpr double kPi = 3.14159265358979323846;
constexpr double kFdTolerance = 1e-6;  // relative to each row's largest entry

const servosim_plugin& plugin() { return testkit::load_plugin(EXAMPLE_CENTROID_PLUGIN); }

// A square of side 0.2 m in the plane z = 0 of the body "target".
const std::vector<Vector3> kSquare = {Vector3(-0.1, -0.1, 0.0), Vector3(0.1, -0.1, 0.0), Vector3(0.1, 0.1, 0.0),
                                      Vector3(-0.1, 0.1, 0.0)};
// The target body away from the world's origin, so that frame mix-ups show.
const Pose kWMo = servosim::pose_from_translation_theta_u(Vector3(0.3, -0.2, 0.5), Vector3(0.2, -0.1, 0.4));

// The world of these tests: the camera "camera" (the sensor's own frame) and
// the target "square" on the body "target".
class ExampleCentroid : public ::testing::Test {
 protected:
  ExampleCentroid() {
    host.set_camera("camera", servosim::sdk::CameraModel{800.0, 800.0, 320.0, 240.0, 640, 480});
    host.place("target", kWMo);
    host.set_target("square", SERVOSIM_GEOMETRY_POINTS, kSquare, 0.0, "target");
    place_camera(Pose(Eigen::Translation3d(0.0, 0.0, 1.0)), Pose(Eigen::Translation3d(0.0, 0.0, 0.75)));
  }

  // The camera where it sees the target at cMo now and at cdMo at the desired configuration.
  void place_camera(const Pose& cMo, const Pose& cdMo) {
    host.current["camera"] = kWMo * cMo.inverse();
    host.desired["camera"] = kWMo * cdMo.inverse();
  }

  testkit::FakeHost host;  // declared before every instance that uses it
};

// The image points of the square seen at cMo [6.12].
std::vector<Eigen::Vector2d> project(const Pose& cMo) {
  std::vector<Eigen::Vector2d> out;
  for (const Vector3& oX : kSquare) {
    const Vector3 cX = cMo * oX;
    out.emplace_back(cX.x() / cX.z(), cX.y() / cX.z());
  }
  return out;
}

Eigen::Vector2d mean(const std::vector<Eigen::Vector2d>& points) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (const auto& p : points) sum += p;
  return sum / static_cast<double>(points.size());
}

// Seeded random poses of the target in the camera: in front, within 40 deg
// of facing it.
std::vector<Pose> random_poses(unsigned seed, int n) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> lateral(-0.15, 0.15), depth(0.5, 1.5), angle(0.0, 40.0 * kPi / 180.0),
      unit(-1.0, 1.0);
  std::vector<Pose> out;
  for (int i = 0; i < n; ++i) {
    const Vector3 t(lateral(rng), lateral(rng), depth(rng));
    const Vector3 axis = Vector3(unit(rng), unit(rng), unit(rng)).normalized();
    out.push_back(servosim::pose_from_translation_theta_u(t, angle(rng) * axis));
  }
  return out;
}

TEST_F(ExampleCentroid, DeclaresOneRequiredParameter) {
  const servosim_plugin& p = plugin();
  EXPECT_EQ(p.kind, SERVOSIM_KIND_SENSOR);
  EXPECT_STREQ(p.name, "example_centroid");
  ASSERT_EQ(p.param_count, 1);
  const servosim_param_spec& target = *SERVOSIM_ELEMENT(servosim_param_spec, p.params, 0);
  EXPECT_STREQ(target.name, "target");
  EXPECT_EQ(target.type, SERVOSIM_PARAM_STRING);
  EXPECT_EQ(target.default_value, nullptr);  // required
}

TEST_F(ExampleCentroid, RowsAreOneImagePoint) {
  const testkit::SensorUnderTest sensor(plugin(), host, {{"target", "square"}});
  ASSERT_EQ(sensor.dimension(), 2);
  const std::vector<testkit::Row> rows = sensor.rows();
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].name, "xg");
  EXPECT_EQ(rows[1].name, "yg");
  EXPECT_EQ(rows[0].kind, SERVOSIM_FEATURE_IMAGE_X);
  EXPECT_EQ(rows[1].kind, SERVOSIM_FEATURE_IMAGE_Y);
  for (const testkit::Row& r : rows) {
    EXPECT_EQ(r.point, 0) << r.name;
    EXPECT_EQ(r.units, SERVOSIM_IMAGE_NORMALIZED) << r.name;
    EXPECT_EQ(r.period, 0.0) << r.name;
  }
}

TEST_F(ExampleCentroid, ValueIsTheMeanOfTheProjectedPoints) {
  const testkit::SensorUnderTest sensor(plugin(), host, {{"target", "square"}});
  const std::vector<Pose> current = random_poses(1001, 10), desired_poses = random_poses(1002, 10);
  for (std::size_t i = 0; i < current.size(); ++i) {
    const Pose& cMo = current[i];
    const Pose& cdMo = desired_poses[i];
    place_camera(cMo, cdMo);
    const testkit::Measurement now = sensor.measure(SERVOSIM_AT_CURRENT);
    ASSERT_TRUE(now.ok()) << now.error;
    EXPECT_TRUE(now.all_valid());
    EXPECT_LT((now.s - mean(project(cMo))).cwiseAbs().maxCoeff(), 1e-12) << "s = " << now.s.transpose();
    // s*, computed at the desired configuration.
    const testkit::Measurement desired = sensor.measure(SERVOSIM_AT_DESIRED, true);
    ASSERT_TRUE(desired.ok()) << desired.error;
    EXPECT_LT((desired.s - mean(project(cdMo))).cwiseAbs().maxCoeff(), 1e-12) << "s* = " << desired.s.transpose();
  }
}

TEST_F(ExampleCentroid, TrueMatrixMatchesFiniteDifferencesAndTheModelDoesNot) {
  const testkit::SensorUnderTest sensor(plugin(), host, {{"target", "square"}});
  for (const Pose& cMo : random_poses(1003, 20)) {
    place_camera(cMo, cMo);
    const testkit::JacobianCheck check = testkit::check_jacobian(sensor, host);
    ASSERT_TRUE(check.measured.has_L_true) << "the sensor declares L_true when asked for it";
    EXPECT_TRUE(check.L_true.within(kFdTolerance)) << check.report();
    // The model at the mean depth misses the points' spread: far beyond
    // the differences' own error (~1e-9 here).
    EXPECT_GT(check.L_hat.worst().error, 1e-3) << check.report();
  }
}

// A fronto-parallel target: every point at the same depth Z. Then L_hat's
// translation columns are exact, and L_true - L_hat is, in the rotation
// columns, the spread of the image points:
//   [ 0 0 0  n11 -n20 0 ]     n_ij = mean((x - xg)^i (y - yg)^j)
//   [ 0 0 0  n02 -n11 0 ]
// so L_hat is not exact even here.
TEST_F(ExampleCentroid, FrontoParallelModelMissesOnlyTheSpreadOfThePoints) {
  const testkit::SensorUnderTest sensor(plugin(), host, {{"target", "square"}});
  std::mt19937 rng(1004);
  std::uniform_real_distribution<double> lateral(-0.15, 0.15), depth(0.5, 1.5), roll(-kPi, kPi);
  for (int i = 0; i < 10; ++i) {
    const Pose cMo = servosim::pose_from_translation_theta_u(Vector3(lateral(rng), lateral(rng), depth(rng)),
                                                             Vector3(0.0, 0.0, roll(rng)));
    place_camera(cMo, cMo);
    const testkit::JacobianCheck check = testkit::check_jacobian(sensor, host);
    const Eigen::MatrixXd& L_hat = check.measured.L_hat;
    // Entries of order 1 here: the differences' tolerance, absolute.
    EXPECT_LT((L_hat.leftCols(3) - check.numeric.leftCols(3)).cwiseAbs().maxCoeff(), kFdTolerance) << check.report();
    EXPECT_FALSE(check.L_hat.within(1e-3)) << check.report();

    const std::vector<Eigen::Vector2d> x = project(cMo);
    const Eigen::Vector2d g = mean(x);
    double n20 = 0.0, n11 = 0.0, n02 = 0.0;
    for (const auto& p : x) {
      n20 += (p.x() - g.x()) * (p.x() - g.x()) / 4.0;
      n11 += (p.x() - g.x()) * (p.y() - g.y()) / 4.0;
      n02 += (p.y() - g.y()) * (p.y() - g.y()) / 4.0;
    }
    Eigen::Matrix<double, 2, 6> spread;
    spread << 0, 0, 0, n11, -n20, 0, 0, 0, 0, n02, -n11, 0;
    EXPECT_LT((check.measured.L_true - L_hat - spread).cwiseAbs().maxCoeff(), 1e-12)
        << "L_true - L_hat:\n" << check.measured.L_true - L_hat << "\nexpected:\n" << spread;
  }
}

TEST_F(ExampleCentroid, TrueMatrixOnlyWhenTheHostAsks) {
  const testkit::SensorUnderTest sensor(plugin(), host, {{"target", "square"}});
  const testkit::Measurement m = sensor.measure(SERVOSIM_AT_CURRENT, false, /*want_L_true=*/false);
  ASSERT_TRUE(m.ok()) << m.error;
  EXPECT_FALSE(m.has_L_true);
}

TEST_F(ExampleCentroid, RefusesAMissingOrUnknownTarget) {
  const testkit::CreateResult missing = testkit::SensorUnderTest::try_create(plugin(), host, {});
  EXPECT_EQ(missing.status, SERVOSIM_BAD_PARAMETER);
  EXPECT_NE(missing.error.find("missing required parameter 'target'"), std::string::npos) << missing.error;
  const testkit::CreateResult unknown = testkit::SensorUnderTest::try_create(plugin(), host, {{"target", "nowhere"}});
  EXPECT_EQ(unknown.status, SERVOSIM_BAD_PARAMETER);
  EXPECT_NE(unknown.error.find("target_geometry('nowhere')"), std::string::npos) << unknown.error;
}

TEST_F(ExampleCentroid, PointBehindTheCameraIsAFeatureLost) {
  const testkit::SensorUnderTest sensor(plugin(), host, {{"target", "square"}});
  place_camera(Pose(Eigen::Translation3d(0.0, 0.0, -1.0)), Pose(Eigen::Translation3d(0.0, 0.0, 0.75)));
  const testkit::Measurement m = sensor.measure(SERVOSIM_AT_CURRENT);
  EXPECT_EQ(m.status, SERVOSIM_FEATURE_LOST);
  EXPECT_NE(m.error.find("behind the camera"), std::string::npos) << m.error;
  EXPECT_TRUE(sensor.measure(SERVOSIM_AT_DESIRED, true).ok()) << "the desired configuration still sees it";
}

}  // namespace
