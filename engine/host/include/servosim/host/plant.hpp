// What the controller moves (docs/design.md, "The plant"): it owns its state
// and its integration over a control period, and gives the Jacobian of the
// control frame. The free-flying camera is the plant of the chapter's
// simulations; ArmPlant is the URDF arm that carries the camera.
#pragma once

#include <Eigen/Core>

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "servosim/math/types.hpp"

namespace servosim::world {
class World;
}

namespace servosim::host {

class Plant {
 public:
  virtual ~Plant() = default;

  // Degrees of freedom: the size of the command apply() takes.
  virtual int dof() const = 0;
  // The world frame whose twist the controller commands (the control frame).
  virtual int control_frame() const = 0;
  // J (6 x dof): the twist of the control frame, expressed in it, produced by
  // a unit command in each degree of freedom, now.
  virtual Eigen::Matrix<double, 6, Eigen::Dynamic> jacobian() const = 0;
  // The controller's model of J (scene: a robot's kinematic_model, a hand-eye
  // camera's model_pose): what the task Jacobian J_s = L cVn nJn(q) [6.5] and
  // the resolution of a twist into a command are built on. J itself when
  // the model is exact (has_model_error() false).
  virtual Eigen::Matrix<double, 6, Eigen::Dynamic> model_jacobian() const { return jacobian(); }
  virtual bool has_model_error() const { return false; }
  // The same for any world frame: its twist, in it, per unit command; zero
  // columns for a frame the plant does not move (a fixed camera, a body).
  virtual Eigen::Matrix<double, 6, Eigen::Dynamic> frame_jacobian(int frame) const = 0;
  // Whether the plant moves `frame` rigidly with the control frame (the
  // camera and what it carries; the links' frames on the control frame's link).
  virtual bool moves_rigidly_with_control(int frame) const = 0;
  // Whether the plant moves `frame` at all.
  virtual bool moves(int frame) const = 0;
  // Integrates the command over dt and writes the new state into the world.
  // Returns false, changing nothing, when the new state would not be finite
  // (the task diverged).
  virtual bool apply(const Eigen::VectorXd& command, double dt) = 0;
  // The pose of the control frame in the world, and placing it there (to
  // learn s* at the desired pose, or to check a Jacobian): exact for the
  // free camera; an arm solves its inverse kinematics.
  virtual const Pose& control_pose() const = 0;
  virtual void place(const Pose& wMc) = 0;
  // The plant's state, to put it back exactly after place() (an arm's
  // inverse kinematics would come back only to rounding).
  virtual Eigen::VectorXd save() const = 0;
  virtual void restore(const Eigen::VectorXd& state) = 0;

  // The command that makes the control frame move with twist v (in it): v
  // itself for the free camera; for an arm, joint velocities q_dot = J+ v,
  // damped near a singular configuration. Non-finite in, non-finite out.
  virtual Eigen::VectorXd command_for(const Vector6& v) const { return Eigen::VectorXd(v); }
  // The command as the plant can follow it: an arm scales a q_dot that
  // exceeds a joint's URDF velocity limit down, all joints alike (its
  // direction kept), and says so; the free camera takes any twist.
  virtual Eigen::VectorXd bounded(const Eigen::VectorXd& command, bool* scaled) const {
    if (scaled != nullptr) *scaled = false;
    return command;
  }

  // Joint-space state for the log: the joints' names (empty for the free
  // camera), their positions, and the smallest singular value of J (NaN for
  // the free camera, whose J = I).
  virtual std::vector<std::string> joint_names() const { return {}; }
  virtual Eigen::VectorXd lower_limits() const { return {}; }
  virtual Eigen::VectorXd upper_limits() const { return {}; }
  virtual Eigen::VectorXd joint_positions() const { return {}; }
  virtual double jacobian_sigma_min() const { return std::numeric_limits<double>::quiet_NaN(); }
  // How many joints the last apply() stopped at a limit their command would
  // have crossed (0 for the free camera).
  virtual int joints_at_limit() const { return 0; }
};

// The plant of a scene: the arm carrying cameras[0] when it is on a robot,
// else the free-flying camera.
std::unique_ptr<Plant> make_plant(world::World& world, int control_frame);

// The free-flying camera: a kinematic body moved by the exact exponential of
// the commanded twist over one control period, wMc <- wMc exp(v dt), in its
// current frame (the twist is held constant over the period); J = I6.
class FreeFlyingCamera final : public Plant {
 public:
  // `frame` must be a free camera of `world` (not mounted); its pose there
  // is the initial state.
  FreeFlyingCamera(world::World& world, int frame);

  int dof() const override { return 6; }
  int control_frame() const override { return frame_; }
  Eigen::Matrix<double, 6, Eigen::Dynamic> jacobian() const override;
  Eigen::Matrix<double, 6, Eigen::Dynamic> frame_jacobian(int frame) const override;
  bool moves_rigidly_with_control(int frame) const override { return moves(frame); }
  bool moves(int frame) const override;
  bool apply(const Eigen::VectorXd& v, double dt) override;
  const Pose& control_pose() const override;
  void place(const Pose& wMc) override;
  Eigen::VectorXd save() const override;
  void restore(const Eigen::VectorXd& state) override;

 private:
  world::World& world_;  // shows the state: the camera (and what it carries) moves there
  int frame_;
  Pose wMc_;  // the state
};

// A fixed-base arm carrying the control frame: the camera in its hand
// (eye-in-hand [6.5]) or the object a fixed camera observes (eye-to-hand
// [6.9]-[6.11]). J is the control frame's geometric Jacobian in that frame,
// cJc = cVn nJn(q) of [6.5] (engine/robot). A twist is resolved by damped least squares,
// q_dot = J^T (J J^T + mu^2 I)^-1 v, with mu growing as the smallest singular
// value of J falls below kSingularSigma (exact J+ v above). The command is
// applied over one control period as the robot's actuation says:
//   kinematic  q <- q + q_dot dt exactly; a joint that would cross a position
//              limit stops at it;
//   dynamic    the world's joint motors track q_dot under gravity at the
//              physics step, bounded by the URDF effort limits, the limits
//              kept by Bullet's joint-limit constraints (World::step).
class ArmPlant final : public Plant {
 public:
  static constexpr double kSingularSigma = 1e-3;  // m/rad: below it, the arm is near a singular configuration

  ArmPlant(world::World& world, int robot, int frame);

  int dof() const override;
  int control_frame() const override { return frame_; }
  Eigen::Matrix<double, 6, Eigen::Dynamic> jacobian() const override;
  // J-hat = cVn-hat nJn-hat(q + offsets): the controller's kinematic model
  // at the joints as it reads them, through its hand-eye pose.
  Eigen::Matrix<double, 6, Eigen::Dynamic> model_jacobian() const override;
  bool has_model_error() const override { return model_error_; }
  Eigen::Matrix<double, 6, Eigen::Dynamic> frame_jacobian(int frame) const override;
  bool moves_rigidly_with_control(int frame) const override;
  bool moves(int frame) const override { return link_of(frame) >= 0; }
  bool apply(const Eigen::VectorXd& q_dot, double dt) override;
  Eigen::VectorXd command_for(const Vector6& v) const override;
  Eigen::VectorXd bounded(const Eigen::VectorXd& q_dot, bool* scaled) const override;
  const Pose& control_pose() const override;
  // Inverse kinematics from the current q (throws std::runtime_error when the
  // arm cannot reach wMc within its limits).
  void place(const Pose& wMc) override;
  Eigen::VectorXd save() const override { return joint_positions(); }
  void restore(const Eigen::VectorXd& q) override;
  std::vector<std::string> joint_names() const override;
  Eigen::VectorXd lower_limits() const override;
  Eigen::VectorXd upper_limits() const override;
  Eigen::VectorXd joint_positions() const override;
  double jacobian_sigma_min() const override;
  int joints_at_limit() const override { return joints_at_limit_; }

 private:
  // The link of this robot that carries `frame` (through any mounts), -1 if none.
  int link_of(int frame) const;
  // lMf of a frame link_of() found.
  Pose pose_on_link(int frame) const;

  world::World& world_;
  int robot_;
  int frame_;
  int link_ = -1;
  Pose lMc_ = Pose::Identity();
  Pose model_lMc_ = Pose::Identity();  // the mounts' model poses (model_bMf)
  bool model_error_ = false;
  int joints_at_limit_ = 0;
};

}  // namespace servosim::host
