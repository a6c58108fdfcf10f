#include "servosim/scene/pose_spec.hpp"

#include <gtest/gtest.h>

#include <random>

namespace servosim::scene {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTol = 1e-12;

// R = Rz(yaw) Ry(pitch) Rx(roll), built from Eigen's AngleAxis, not our code.
Matrix3 eigen_rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Vector3::UnitZ()) * Eigen::AngleAxisd(pitch, Vector3::UnitY()) *
          Eigen::AngleAxisd(roll, Vector3::UnitX()))
      .toRotationMatrix();
}

TEST(PoseSpec, RpyMatchesEigenAngleAxisAtRandomAngles) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  for (int i = 0; i < 50; ++i) {
    const Vector3 rpy(angle(rng), angle(rng) / 2.0, angle(rng));
    EXPECT_TRUE(rotation_from_rpy(rpy).isApprox(eigen_rpy(rpy.x(), rpy.y(), rpy.z()), kTol)) << rpy.transpose();
  }
}

TEST(PoseSpec, RpySingleAxesFollowTheRightHandRule) {
  // Yaw of +90 deg turns x onto y.
  EXPECT_TRUE((rotation_from_rpy(Vector3(0, 0, kPi / 2)) * Vector3::UnitX()).isApprox(Vector3::UnitY(), kTol));
  // Roll of +90 deg turns y onto z.
  EXPECT_TRUE((rotation_from_rpy(Vector3(kPi / 2, 0, 0)) * Vector3::UnitY()).isApprox(Vector3::UnitZ(), kTol));
  // Pitch of +90 deg turns z onto x.
  EXPECT_TRUE((rotation_from_rpy(Vector3(0, kPi / 2, 0)) * Vector3::UnitZ()).isApprox(Vector3::UnitX(), kTol));
}

TEST(PoseSpec, ThetaURadiansMatchesEigenAngleAxis) {
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 50; ++i) {
    const Vector3 tu(n(rng), n(rng), n(rng));
    PoseSpec spec;
    spec.form = RotationForm::ThetaU;
    spec.unit = AngleUnit::Radians;
    spec.angles = tu;
    spec.translation = Vector3(n(rng), n(rng), n(rng));
    const Pose M = pose_from_spec(spec);
    const Matrix3 expected = Eigen::AngleAxisd(tu.norm(), tu.normalized()).toRotationMatrix();
    EXPECT_TRUE(M.linear().isApprox(expected, kTol));
    EXPECT_TRUE(M.translation().isApprox(spec.translation, kTol));
  }
}

TEST(PoseSpec, DegreesAreConvertedForBothForms) {
  PoseSpec tu_deg;
  tu_deg.form = RotationForm::ThetaU;
  tu_deg.unit = AngleUnit::Degrees;
  tu_deg.angles = Vector3(10, -10, 50);
  const Vector3 tu_rad = Vector3(10, -10, 50) * kPi / 180.0;
  EXPECT_TRUE(pose_from_spec(tu_deg).linear().isApprox(
      Eigen::AngleAxisd(tu_rad.norm(), tu_rad.normalized()).toRotationMatrix(), kTol));

  PoseSpec rpy_deg;
  rpy_deg.form = RotationForm::Rpy;
  rpy_deg.unit = AngleUnit::Degrees;
  rpy_deg.angles = Vector3(30, -45, 120);
  EXPECT_TRUE(pose_from_spec(rpy_deg).linear().isApprox(
      eigen_rpy(30 * kPi / 180, -45 * kPi / 180, 120 * kPi / 180), kTol));
  // The same numbers read as radians give another rotation.
  rpy_deg.unit = AngleUnit::Radians;
  EXPECT_FALSE(pose_from_spec(rpy_deg).linear().isApprox(
      eigen_rpy(30 * kPi / 180, -45 * kPi / 180, 120 * kPi / 180), 1e-3));
}

TEST(PoseSpec, NoRotationIsTheIdentity) {
  PoseSpec spec;
  spec.translation = Vector3(1, 2, 3);
  spec.angles = Vector3(1, 1, 1);  // ignored: no rotation form
  const Pose M = pose_from_spec(spec);
  EXPECT_TRUE(M.linear().isApprox(Matrix3::Identity(), kTol));
  EXPECT_TRUE(M.translation().isApprox(Vector3(1, 2, 3), kTol));
}

TEST(PoseSpec, RotationKeysNameTheirFormAndUnit) {
  struct Expected {
    const char* key;
    RotationForm form;
    AngleUnit unit;
  };
  const Expected expected[] = {{"theta_u_deg", RotationForm::ThetaU, AngleUnit::Degrees},
                               {"theta_u_rad", RotationForm::ThetaU, AngleUnit::Radians},
                               {"rpy_deg", RotationForm::Rpy, AngleUnit::Degrees},
                               {"rpy_rad", RotationForm::Rpy, AngleUnit::Radians}};
  ASSERT_EQ(rotation_keys().size(), 4u);
  for (const Expected& e : expected) {
    const std::optional<RotationKey> k = find_rotation_key(e.key);
    ASSERT_TRUE(k.has_value()) << e.key;
    EXPECT_EQ(k->key, e.key);
    EXPECT_EQ(k->form, e.form) << e.key;
    EXPECT_EQ(k->unit, e.unit) << e.key;
  }
  // Nothing implicit: a unit or a form must be named.
  for (const char* bare : {"rpy", "theta_u", "rotation", "rpy_degrees", "RPY_DEG", "translation"})
    EXPECT_FALSE(find_rotation_key(bare).has_value()) << bare;
}

}  // namespace
}  // namespace servosim::scene
