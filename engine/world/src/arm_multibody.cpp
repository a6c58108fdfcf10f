#include "servosim/world/arm_multibody.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyLink.h>

#include <Eigen/Eigenvalues>

#include <stdexcept>

#include "bullet_convert.hpp"

namespace servosim::world {

namespace {

using detail::from_bullet;
using detail::to_bullet;
using detail::to_bullet_quaternion;

// Bullet takes a link's inertia as a diagonal in the link's own frame at its
// centre of mass: the URDF inertial frame turned to the principal axes.
struct PrincipalInertia {
  Pose lMB = Pose::Identity();  // the Bullet link frame in the URDF link frame
  double mass = 0.0;
  Vector3 moments = Vector3::Zero();
};

PrincipalInertia principal(const robot::Inertial& inertial) {
  PrincipalInertia p;
  if (!(inertial.mass > 0.0)) return p;  // a massless (fixed) link: its frame is the URDF one
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(inertial.inertia);
  Matrix3 V = eig.eigenvectors();
  if (V.determinant() < 0.0) V.col(2) = -V.col(2);  // a rotation, not a reflection
  p.lMB = inertial.lMi;
  p.lMB.linear() = inertial.lMi.linear() * V;
  p.mass = inertial.mass;
  p.moments = eig.eigenvalues();
  return p;
}

}  // namespace

ArmMultiBody::ArmMultiBody(const robot::RobotModel& robot, const Pose& wMb) : robot_(robot) {
  const auto& links = robot.links();
  const auto& joints = robot.joints();
  std::vector<PrincipalInertia> inertia;
  inertia.reserve(links.size());
  for (const auto& l : links) inertia.push_back(principal(l.inertial));
  lMB_.reserve(links.size());
  for (const auto& p : inertia) lMB_.push_back(p.lMB);

  // Bullet wants every parent before its children: breadth first from the root.
  std::vector<int> order;
  std::vector<int> frontier{robot.root()};
  while (!frontier.empty()) {
    std::vector<int> next;
    for (int l : frontier)
      for (int j : links[static_cast<std::size_t>(l)].child_joints) {
        order.push_back(j);
        next.push_back(joints[static_cast<std::size_t>(j)].child_link);
      }
    frontier = std::move(next);
  }
  bullet_link_.assign(links.size(), -1);
  for (std::size_t k = 0; k < order.size(); ++k)
    bullet_link_[static_cast<std::size_t>(joints[static_cast<std::size_t>(order[k])].child_link)] = static_cast<int>(k);

  const PrincipalInertia& base = inertia[static_cast<std::size_t>(robot.root())];
  body_ = std::make_unique<btMultiBody>(static_cast<int>(order.size()), base.mass, to_bullet(base.moments),
                                        /*fixedBase=*/true, /*canSleep=*/false);
  body_->setBaseWorldTransform(to_bullet(Pose(wMb * base.lMB)));

  q_link_.assign(static_cast<std::size_t>(robot.dof()), -1);
  for (std::size_t k = 0; k < order.size(); ++k) {
    const robot::Joint& joint = joints[static_cast<std::size_t>(order[k])];
    const Pose& Cp = lMB_[static_cast<std::size_t>(joint.parent_link)];
    const Pose& Ci = lMB_[static_cast<std::size_t>(joint.child_link)];
    const PrincipalInertia& child = inertia[static_cast<std::size_t>(joint.child_link)];
    const int parent = bullet_link_[static_cast<std::size_t>(joint.parent_link)];
    const int i = static_cast<int>(k);
    // At q = 0 the child's Bullet frame in the parent's: Cp^-1 pMj Ci.
    const Matrix3 pRi = Cp.linear().transpose() * joint.pMj.linear() * Ci.linear();
    const btQuaternion parent_to_this = to_bullet_quaternion(pRi.transpose());
    // The pivot is the joint frame's origin.
    const btVector3 parent_com_to_pivot =
        to_bullet(Vector3(Cp.linear().transpose() * (joint.pMj.translation() - Cp.translation())));
    const btVector3 pivot_to_com = to_bullet(Vector3(Ci.linear().transpose() * Ci.translation()));
    const btVector3 axis = to_bullet(Vector3(Ci.linear().transpose() * joint.axis));
    const btVector3 moments = to_bullet(child.moments);
    switch (joint.type) {
      case robot::JointType::Revolute:
      case robot::JointType::Continuous:
        body_->setupRevolute(i, child.mass, moments, parent, parent_to_this, axis, parent_com_to_pivot, pivot_to_com,
                             /*disableParentCollision=*/true);
        break;
      case robot::JointType::Prismatic:
        body_->setupPrismatic(i, child.mass, moments, parent, parent_to_this, axis, parent_com_to_pivot, pivot_to_com,
                              /*disableParentCollision=*/true);
        break;
      case robot::JointType::Fixed:
        body_->setupFixed(i, child.mass, moments, parent, parent_to_this, parent_com_to_pivot, pivot_to_com);
        break;
    }
    if (joint.q_index >= 0) q_link_[static_cast<std::size_t>(joint.q_index)] = i;
  }
  body_->finalizeMultiDof();
  update_cache();
}

ArmMultiBody::~ArmMultiBody() = default;

void ArmMultiBody::set_positions(const robot::VectorX& q) {
  if (q.size() != robot_.dof())
    throw std::invalid_argument("ArmMultiBody: " + std::to_string(q.size()) + " joint positions for a robot of " +
                                std::to_string(robot_.dof()));
  for (int i = 0; i < robot_.dof(); ++i) {
    body_->setJointPos(q_link_[static_cast<std::size_t>(i)], q(i));
    body_->setJointVel(q_link_[static_cast<std::size_t>(i)], 0.0);
  }
  update_cache();
}

robot::VectorX ArmMultiBody::positions() const {
  robot::VectorX q(robot_.dof());
  for (int i = 0; i < robot_.dof(); ++i) q(i) = body_->getJointPos(q_link_[static_cast<std::size_t>(i)]);
  return q;
}

robot::VectorX ArmMultiBody::velocities() const {
  robot::VectorX q_dot(robot_.dof());
  for (int i = 0; i < robot_.dof(); ++i) q_dot(i) = body_->getJointVel(q_link_[static_cast<std::size_t>(i)]);
  return q_dot;
}

void ArmMultiBody::update_cache() {
  btAlignedObjectArray<btQuaternion> world_to_local;
  btAlignedObjectArray<btVector3> local_origin;
  body_->forwardKinematics(world_to_local, local_origin);
}

Pose ArmMultiBody::link_pose(int link) const {
  if (link < 0 || link >= static_cast<int>(bullet_link_.size()))
    throw std::invalid_argument("ArmMultiBody: no link " + std::to_string(link));
  const int b = bullet_link_[static_cast<std::size_t>(link)];
  const btTransform wMB = b < 0 ? body_->getBaseWorldTransform() : body_->getLink(b).m_cachedWorldTransform;
  return from_bullet(wMB) * lMB_[static_cast<std::size_t>(link)].inverse();
}

}  // namespace servosim::world
