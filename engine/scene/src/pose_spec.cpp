#include "servosim/scene/pose_spec.hpp"

#include <cmath>

#include "servosim/math/check.hpp"
#include "servosim/math/theta_u.hpp"

namespace servosim::scene {

const std::vector<RotationKey>& rotation_keys() {
  static const std::vector<RotationKey> keys = {
      {"theta_u_deg", RotationForm::ThetaU, AngleUnit::Degrees},
      {"theta_u_rad", RotationForm::ThetaU, AngleUnit::Radians},
      {"rpy_deg", RotationForm::Rpy, AngleUnit::Degrees},
      {"rpy_rad", RotationForm::Rpy, AngleUnit::Radians},
  };
  return keys;
}

std::optional<RotationKey> find_rotation_key(const std::string& key) {
  for (const RotationKey& k : rotation_keys())
    if (k.key == key) return k;
  return std::nullopt;
}

Matrix3 rotation_from_rpy(const Vector3& roll_pitch_yaw) {
  require_finite(roll_pitch_yaw, "rotation_from_rpy", "roll_pitch_yaw");
  const double cr = std::cos(roll_pitch_yaw.x()), sr = std::sin(roll_pitch_yaw.x());
  const double cp = std::cos(roll_pitch_yaw.y()), sp = std::sin(roll_pitch_yaw.y());
  const double cy = std::cos(roll_pitch_yaw.z()), sy = std::sin(roll_pitch_yaw.z());
  Matrix3 Rx, Ry, Rz;
  Rx << 1, 0, 0, 0, cr, -sr, 0, sr, cr;
  Ry << cp, 0, sp, 0, 1, 0, -sp, 0, cp;
  Rz << cy, -sy, 0, sy, cy, 0, 0, 0, 1;
  return Rz * Ry * Rx;
}

Pose pose_from_spec(const PoseSpec& spec) {
  require_finite(spec.translation, "pose_from_spec", "translation");
  constexpr double kPi = 3.14159265358979323846;
  const double to_rad = spec.unit == AngleUnit::Degrees ? kPi / 180.0 : 1.0;
  const Vector3 angles = spec.angles * to_rad;
  Pose M = Pose::Identity();
  switch (spec.form) {
    case RotationForm::Identity: break;
    case RotationForm::ThetaU: M.linear() = rotation_from_theta_u(angles); break;
    case RotationForm::Rpy: M.linear() = rotation_from_rpy(angles); break;
  }
  M.translation() = spec.translation;
  return M;
}

}  // namespace servosim::scene
