#include "servosim/host/plant.hpp"

#include <stdexcept>

#include "servosim/math/se3.hpp"
#include "servosim/world/world.hpp"

namespace servosim::host {

FreeFlyingCamera::FreeFlyingCamera(world::World& world, int frame) : world_(world), frame_(frame) {
  if (frame < 0 || frame >= world.frame_count())
    throw std::logic_error("FreeFlyingCamera: no frame " + std::to_string(frame));
  wMc_ = world.wMf(frame);
}

Eigen::Matrix<double, 6, Eigen::Dynamic> FreeFlyingCamera::jacobian() const {
  return Eigen::Matrix<double, 6, Eigen::Dynamic>::Identity(6, 6);
}

bool FreeFlyingCamera::apply(const Eigen::VectorXd& v, double dt) {
  if (v.size() != 6) throw std::logic_error("FreeFlyingCamera::apply: a twist has 6 components");
  const Vector6 xi = Vector6(v) * dt;
  if (!xi.allFinite()) return false;
  const Pose next = wMc_ * se3_exp(xi);
  if (!next.matrix().allFinite()) return false;
  place(next);
  return true;
}

const Pose& FreeFlyingCamera::control_pose() const { return wMc_; }

void FreeFlyingCamera::place(const Pose& wMc) {
  wMc_ = wMc;
  world_.set_camera_pose(frame_, wMc_);
}

}  // namespace servosim::host
