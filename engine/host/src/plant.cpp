#include "servosim/host/plant.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "servosim/math/linalg.hpp"
#include "servosim/math/se3.hpp"
#include "servosim/math/twist_transform.hpp"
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

bool FreeFlyingCamera::moves(int frame) const {
  for (int f = frame; f >= 0; f = world_.frame_spec(f).carrier)
    if (f == frame_) return true;
  return false;
}

Eigen::Matrix<double, 6, Eigen::Dynamic> FreeFlyingCamera::frame_jacobian(int frame) const {
  if (frame == frame_) return jacobian();
  if (!moves(frame)) return Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, 6);
  return twist_transform(inverse(world_.wMf(frame)) * wMc_);  // fVc [6.6]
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

Eigen::VectorXd FreeFlyingCamera::save() const {
  return Eigen::Map<const Eigen::VectorXd>(wMc_.matrix().data(), 16);
}

void FreeFlyingCamera::restore(const Eigen::VectorXd& state) {
  Pose wMc;
  wMc.matrix() = Eigen::Map<const Eigen::Matrix4d>(state.data());
  place(wMc);
}

std::unique_ptr<Plant> make_plant(world::World& world, int control_frame) {
  // The control frame carried by a robot's link (through any mounts): that
  // robot is the plant.
  for (int f = control_frame; f >= 0; f = world.frame_spec(f).carrier)
    if (world.frame_spec(f).kind == world::WorldModel::FrameSpec::Kind::Link)
      return std::make_unique<ArmPlant>(world, world.frame_spec(f).robot, control_frame);
  return std::make_unique<FreeFlyingCamera>(world, control_frame);
}

ArmPlant::ArmPlant(world::World& world, int robot, int frame) : world_(world), robot_(robot), frame_(frame) {
  link_ = link_of(frame);
  if (link_ < 0) throw std::logic_error("ArmPlant: frame " + world.frame_name(frame) + " is not on the robot");
  lMc_ = pose_on_link(frame);
  model_lMc_ = Pose::Identity();
  for (int f = frame; world_.frame_spec(f).kind != world::WorldModel::FrameSpec::Kind::Link;
       f = world_.frame_spec(f).carrier)
    model_lMc_ = world_.frame_spec(f).model_bMf * model_lMc_;
  model_error_ = world.robot(robot).kinematic_error || !(model_lMc_.matrix() == lMc_.matrix());
}

Pose ArmPlant::pose_on_link(int frame) const {
  Pose lMf = Pose::Identity();  // the mounts' poses, composed exactly
  for (int f = frame; world_.frame_spec(f).kind != world::WorldModel::FrameSpec::Kind::Link;
       f = world_.frame_spec(f).carrier)
    lMf = world_.frame_spec(f).bMf * lMf;
  return lMf;
}

int ArmPlant::dof() const { return world_.robot(robot_).model->dof(); }

Eigen::Matrix<double, 6, Eigen::Dynamic> ArmPlant::jacobian() const {
  return world_.robot(robot_).model->jacobian(world_.robot_q(robot_), link_, lMc_, robot::Expressed::Frame);
}

Eigen::Matrix<double, 6, Eigen::Dynamic> ArmPlant::model_jacobian() const {
  if (!model_error_) return jacobian();
  const auto& r = world_.robot(robot_);
  return r.controller_model->jacobian(world_.robot_q(robot_) + r.joint_offsets, link_, model_lMc_,
                                      robot::Expressed::Frame);
}

int ArmPlant::link_of(int frame) const {
  for (int f = frame; f >= 0; f = world_.frame_spec(f).carrier) {
    const world::WorldModel::FrameSpec& spec = world_.frame_spec(f);
    if (spec.kind == world::WorldModel::FrameSpec::Kind::Link) return spec.robot == robot_ ? spec.link : -1;
  }
  return -1;
}

bool ArmPlant::moves_rigidly_with_control(int frame) const { return link_of(frame) == link_; }

Eigen::Matrix<double, 6, Eigen::Dynamic> ArmPlant::frame_jacobian(int frame) const {
  if (frame == frame_) return jacobian();
  const int link = link_of(frame);
  if (link < 0) return Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, dof());
  return world_.robot(robot_).model->jacobian(world_.robot_q(robot_), link, pose_on_link(frame),
                                              robot::Expressed::Frame);
}

bool ArmPlant::apply(const Eigen::VectorXd& q_dot, double dt) {
  if (q_dot.size() != dof()) throw std::logic_error("ArmPlant::apply: a command has one value per joint");
  if (world_.robot_is_dynamic(robot_)) {  // the world's step moves the joints
    if (!q_dot.allFinite()) return false;
    const auto& model = *world_.robot(robot_).model;
    const Eigen::VectorXd& q = world_.robot_q(robot_);
    joints_at_limit_ = 0;
    for (int i = 0; i < dof(); ++i)
      joints_at_limit_ += (q(i) <= model.lower_limits()(i) + 1e-9 && q_dot(i) < 0.0) ||
                          (q(i) >= model.upper_limits()(i) - 1e-9 && q_dot(i) > 0.0);
    world_.set_robot_velocity_targets(robot_, q_dot);
    return true;
  }
  const Eigen::VectorXd q = world_.robot_q(robot_) + dt * q_dot;
  if (!q.allFinite()) return false;
  // A joint never crosses its limit: it stops there (and the log says so).
  const auto& model = *world_.robot(robot_).model;
  const Eigen::VectorXd clamped = q.cwiseMax(model.lower_limits()).cwiseMin(model.upper_limits());
  joints_at_limit_ = static_cast<int>((clamped.array() != q.array()).count());
  world_.set_robot_q(robot_, clamped);
  return true;
}

Eigen::VectorXd ArmPlant::command_for(const Vector6& v) const {
  const Eigen::Matrix<double, 6, Eigen::Dynamic> J = model_jacobian();
  const Eigen::VectorXd sigma = singular_values(J);
  const double sigma_min = sigma.size() == 6 ? sigma(5) : 0.0;
  // Damping only near a singular configuration: with mu^2 = s0^2 - sigma_min^2
  // the smallest direction's gain, sigma_min / (sigma_min^2 + mu^2), is
  // sigma_min / s0^2, below 1 / s0 however close to singular J gets.
  const double mu =
      sigma_min >= kSingularSigma ? 0.0 : std::sqrt(kSingularSigma * kSingularSigma - sigma_min * sigma_min);
  return damped_pseudo_inverse(J, mu) * v;
}

Eigen::VectorXd ArmPlant::bounded(const Eigen::VectorXd& q_dot, bool* scaled) const {
  const auto& model = *world_.robot(robot_).model;
  double factor = 1.0;
  for (int i = 0; i < dof(); ++i)
    if (const double limit = model.actuated_joint(i).limits.velocity; std::abs(q_dot(i)) > limit)
      factor = std::min(factor, limit / std::abs(q_dot(i)));
  if (scaled != nullptr) *scaled = factor < 1.0;
  return factor < 1.0 ? Eigen::VectorXd(factor * q_dot) : q_dot;
}

double ArmPlant::jacobian_sigma_min() const {
  const Eigen::VectorXd sigma = singular_values(jacobian());
  return sigma.size() == 6 ? sigma(5) : 0.0;
}

const Pose& ArmPlant::control_pose() const { return world_.wMf(frame_); }

void ArmPlant::place(const Pose& wMc) {
  const auto& r = world_.robot(robot_);
  // From where the arm is (a small move: a Jacobian check), else from the
  // postures solved at load (learning s* at the desired pose).
  for (const Eigen::VectorXd* seed : {&world_.robot_q(robot_), &r.q_desired, &r.q_initial}) {
    if (seed->size() != dof()) continue;
    if (const auto q = r.model->inverse_kinematics(r.wMb.inverse(Eigen::Isometry) * wMc, link_, lMc_, *seed, 1e-13)) {
      world_.set_robot_q(robot_, *q);
      return;
    }
  }
  throw std::runtime_error("robot '" + r.name + "' cannot put its camera at the requested pose");
}

void ArmPlant::restore(const Eigen::VectorXd& q) { world_.set_robot_q(robot_, q); }

std::vector<std::string> ArmPlant::joint_names() const {
  std::vector<std::string> out;
  const auto& model = *world_.robot(robot_).model;
  for (int i = 0; i < model.dof(); ++i) out.push_back(model.actuated_joint(i).name);
  return out;
}

Eigen::VectorXd ArmPlant::lower_limits() const { return world_.robot(robot_).model->lower_limits(); }
Eigen::VectorXd ArmPlant::upper_limits() const { return world_.robot(robot_).model->upper_limits(); }

Eigen::VectorXd ArmPlant::joint_positions() const { return world_.robot_q(robot_); }

}  // namespace servosim::host
