// A fixed-base robot as its URDF describes it (links, joints, limits,
// inertias, collision shapes), with its kinematics: the pose of every link
// for a joint configuration q, and the geometric Jacobian of any frame fixed
// to a link. Immutable once built; q is the caller's.
//
// Frames: `b` the base (the root link's frame), `l` a link's frame (its
// URDF frame, the child frame of its parent joint), `f` a frame fixed to a
// link (a camera, a tool), given by lMf. Twists are (v, omega) of the
// frame's origin (docs/notation.md).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "servosim/math/types.hpp"

namespace servosim::robot {

using Matrix6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using VectorX = Eigen::VectorXd;

enum class JointType { Revolute, Continuous, Prismatic, Fixed };

struct JointLimits {
  bool has_position_limits = false;  // false for continuous joints
  double lower = 0.0, upper = 0.0;   // rad or m
  double velocity = 0.0;             // rad/s or m/s (> 0)
  double effort = 0.0;               // N m or N (> 0)
};

struct Joint {
  std::string name;
  JointType type = JointType::Fixed;
  int parent_link = -1;
  int child_link = -1;
  Pose pMj = Pose::Identity();      // the joint frame in the parent link's frame (URDF <origin>)
  Vector3 axis = Vector3::UnitX();  // unit, in the joint frame (= the child link's frame)
  JointLimits limits;
  int q_index = -1;                 // its coordinate in q; -1 for a fixed joint
};

struct Inertial {
  double mass = 0.0;                          // kg
  Pose lMi = Pose::Identity();                // the inertial frame (at the centre of mass) in the link's frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about the centre of mass, in the inertial frame
};

struct Geometry {
  enum class Kind { Box, Cylinder, Sphere, Mesh };
  Kind kind = Kind::Box;
  Pose lMg = Pose::Identity();  // in the link's frame (URDF <collision><origin>)
  Vector3 size = Vector3::Zero();  // box
  double radius = 0.0;             // cylinder (along its z), sphere
  double length = 0.0;             // cylinder
  std::string mesh_file;           // absolute path
  Vector3 mesh_scale = Vector3::Ones();
};

struct Link {
  std::string name;
  int parent_joint = -1;  // -1 for the root
  std::vector<int> child_joints;
  Inertial inertial;
  std::vector<Geometry> collisions;
};

// In which frame a Jacobian's twist is expressed.
enum class Expressed { Base, Frame };

class RobotModel {
 public:
  // Links and joints in any order; the root is the one link without a parent
  // joint. Throws std::invalid_argument on an inconsistent tree (the URDF
  // loader checks everything first, with the file's lines).
  RobotModel(std::string name, std::vector<Link> links, std::vector<Joint> joints);

  const std::string& name() const { return name_; }
  const std::vector<Link>& links() const { return links_; }
  const std::vector<Joint>& joints() const { return joints_; }
  int root() const { return root_; }
  int dof() const { return static_cast<int>(actuated_.size()); }
  // The joint that q(i) moves.
  const Joint& actuated_joint(int i) const { return joints_[static_cast<std::size_t>(actuated_[static_cast<std::size_t>(i)])]; }
  int link_index(const std::string& name) const;   // -1 when there is none
  int joint_index(const std::string& name) const;  // -1 when there is none

  // Position limits as vectors over q (-inf / +inf for continuous joints).
  VectorX lower_limits() const;
  VectorX upper_limits() const;

  // bMl of every link for the configuration q (dof() values).
  std::vector<Pose> link_poses(const VectorX& q) const;
  Pose link_pose(const VectorX& q, int link) const;

  // The geometric Jacobian of frame f (lMf on link `link`): the twist of f,
  // (v of its origin, omega), is J(q) q_dot, 6 x dof(), expressed in the
  // base frame or in f itself. Columns of joints that do not move f are zero.
  Matrix6X jacobian(const VectorX& q, int link, const Pose& lMf = Pose::Identity(),
                    Expressed expressed = Expressed::Base) const;

  // Inverse kinematics: a q within the position limits with bMf(q) = bMf_goal
  // for frame f (lMf on `link`), by damped least squares from q_seed (the
  // solution nearest the seed the iteration finds); nullopt when no q within
  // the limits reaches it to `tolerance` (position in m, rotation in rad).
  // A redundant arm keeps the seed's self-motion.
  std::optional<VectorX> inverse_kinematics(const Pose& bMf_goal, int link, const Pose& lMf, const VectorX& q_seed,
                                            double tolerance = 1e-12) const;

 private:
  std::vector<int> path_to(int link) const;  // joints from the root down to `link`
  void check_q(const VectorX& q) const;

  std::string name_;
  std::vector<Link> links_;
  std::vector<Joint> joints_;
  std::vector<int> actuated_;  // joint index of q(i)
  std::vector<int> order_;     // joints, every parent before its children
  int root_ = -1;
};

}  // namespace servosim::robot
