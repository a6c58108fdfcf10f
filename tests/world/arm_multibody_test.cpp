// The shipped arms as Bullet multibodies: the link poses Bullet computes for
// a configuration are the robot model's forward kinematics (its own,
// independent code: Featherstone's recursion from per-link offsets at the
// centres of mass), at 20 random configurations of each arm.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "finite_difference.hpp"
#include "servosim/robot/urdf.hpp"
#include "servosim/world/arm_multibody.hpp"

namespace servosim::world {
namespace {

const std::string kRobots = std::string(SERVOSIM_SOURCE_DIR) + "/assets/robots/";

class ArmInBullet : public ::testing::TestWithParam<const char*> {};

TEST_P(ArmInBullet, LinkPosesAreTheForwardKinematics) {
  const robot::RobotModel robot = robot::load_urdf(kRobots + GetParam());
  Pose wMb = Pose::Identity();  // the base somewhere, turned
  wMb.translation() = Vector3(0.5, -0.3, 0.1);
  wMb.linear() = Eigen::AngleAxisd(0.7, Vector3(0.2, -0.4, 1.0).normalized()).toRotationMatrix();
  ArmMultiBody arm(robot, wMb);
  auto rng = test::seeded_rng(91);
  double worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    robot::VectorX q(robot.dof());
    for (int i = 0; i < robot.dof(); ++i) {
      const robot::JointLimits& lim = robot.actuated_joint(i).limits;
      q(i) = std::uniform_real_distribution<double>(lim.lower, lim.upper)(rng);
    }
    arm.set_positions(q);
    EXPECT_LT((arm.positions() - q).cwiseAbs().maxCoeff(), 1e-15);
    const std::vector<Pose> bMl = robot.link_poses(q);
    for (std::size_t l = 0; l < bMl.size(); ++l) {
      const Pose expected = wMb * bMl[l];
      const Pose got = arm.link_pose(static_cast<int>(l));
      const double d = std::max((got.translation() - expected.translation()).norm(),
                                (got.linear() - expected.linear()).norm());
      worst = std::max(worst, d);
      EXPECT_LT(d, 1e-12) << robot.links()[l].name << ", trial " << trial << "\nBullet:\n"
                          << got.matrix() << "\nkinematics:\n" << expected.matrix();
    }
  }
  std::cout << GetParam() << ": largest difference Bullet - kinematics " << worst << "\n";
}

INSTANTIATE_TEST_SUITE_P(Assets, ArmInBullet, ::testing::Values("servosim_arm6.urdf", "servosim_arm7.urdf"),
                         [](const ::testing::TestParamInfo<const char*>& param_info) {
                           std::string name = param_info.param;
                           return name.substr(0, name.find('.'));
                         });

// Prismatic and fixed joints, off-diagonal inertias (principal axes that are
// not the link's) and an inertial frame turned by rpy.
TEST(ArmInBullet, PrismaticFixedAndTurnedInertias) {
  const char* const urdf = R"(<robot name="odd">
  <link name="base"/>
  <link name="slider"><inertial><origin xyz="0.1 0.02 -0.03" rpy="0.3 0.2 -0.1"/><mass value="2"/>
    <inertia ixx="0.3" ixy="0.05" ixz="-0.02" iyy="0.2" iyz="0.01" izz="0.25"/></inertial></link>
  <link name="arm"><inertial><origin xyz="0 0.2 0"/><mass value="1"/>
    <inertia ixx="0.1" ixy="0.02" ixz="0" iyy="0.08" iyz="0" izz="0.12"/></inertial></link>
  <link name="tool"/>
  <joint name="slide" type="prismatic"><parent link="base"/><child link="slider"/>
    <origin xyz="0.1 0 0.2" rpy="0 0.5 0"/><axis xyz="0 1 1"/>
    <limit lower="-0.5" upper="0.5" effort="10" velocity="1"/></joint>
  <joint name="hinge" type="revolute"><parent link="slider"/><child link="arm"/>
    <origin xyz="0 0.1 0" rpy="0.2 0 0.4"/><axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="1"/></joint>
  <joint name="mount" type="fixed"><parent link="arm"/><child link="tool"/>
    <origin xyz="0 0.4 0.05" rpy="0.1 0.2 0.3"/></joint>
</robot>)";
  const robot::RobotModel robot = robot::parse_urdf(urdf, "odd.urdf");
  ArmMultiBody arm(robot, Pose::Identity());
  for (const double s : {-0.4, 0.0, 0.3}) {
    robot::VectorX q(2);
    q << s, 1.1 * s + 0.2;
    arm.set_positions(q);
    const std::vector<Pose> bMl = robot.link_poses(q);
    for (std::size_t l = 0; l < bMl.size(); ++l)
      EXPECT_TRUE(arm.link_pose(static_cast<int>(l)).isApprox(bMl[l], 1e-12))
          << robot.links()[l].name << " at q = " << q.transpose();
  }
}

}  // namespace
}  // namespace servosim::world
