// A pose as a scene file writes it: a translation and at most one rotation,
// either a rotation vector theta*u or roll-pitch-yaw angles, in degrees or
// radians (docs/scene-format.md, "Poses").
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "servosim/math/types.hpp"

namespace servosim::scene {

enum class RotationForm { Identity, ThetaU, Rpy };
enum class AngleUnit { Radians, Degrees };

struct PoseSpec {
  Vector3 translation = Vector3::Zero();
  RotationForm form = RotationForm::Identity;
  AngleUnit unit = AngleUnit::Radians;
  Vector3 angles = Vector3::Zero();  // theta*u, or (roll, pitch, yaw)
};

// The rotation keys a pose map may hold, each naming its form and unit:
// theta_u_deg, theta_u_rad, rpy_deg, rpy_rad. Nothing is inferred from the
// values: a bare `rotation:` or `rpy:` is not a key.
struct RotationKey {
  std::string key;
  RotationForm form;
  AngleUnit unit;
};
const std::vector<RotationKey>& rotation_keys();
std::optional<RotationKey> find_rotation_key(const std::string& key);

// R = Rz(yaw) Ry(pitch) Rx(roll), angles in radians.
Matrix3 rotation_from_rpy(const Vector3& roll_pitch_yaw);

// aMb from its spec: translation t = aTb, rotation aRb.
Pose pose_from_spec(const PoseSpec& spec);

}  // namespace servosim::scene
