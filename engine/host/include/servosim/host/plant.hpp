// What the controller moves (docs/design.md, "The plant"): it owns its state
// and its integration over a control period, and gives the Jacobian of the
// control frame. The free-flying camera is the plant of the chapter's
// simulations; the manipulator issue adds a URDF arm behind the same
// interface.
#pragma once

#include <Eigen/Core>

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
  // Integrates the command over dt and writes the new state into the world.
  // Returns false, changing nothing, when the new state would not be finite
  // (the task diverged).
  virtual bool apply(const Eigen::VectorXd& command, double dt) = 0;
  // The pose of the control frame in the world, and placing it there (to
  // learn s* at the desired pose, or to check a Jacobian): exact for the
  // free camera; an arm solves its inverse kinematics.
  virtual const Pose& control_pose() const = 0;
  virtual void place(const Pose& wMc) = 0;
};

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
  bool apply(const Eigen::VectorXd& v, double dt) override;
  const Pose& control_pose() const override;
  void place(const Pose& wMc) override;

 private:
  world::World& world_;  // shows the state: the camera (and what it carries) moves there
  int frame_;
  Pose wMc_;  // the state
};

}  // namespace servosim::host
