// Forward kinematics and geometric Jacobians of the shipped arms
// (assets/robots/) and of small test robots: J against central differences
// of the forward kinematics at 20 random configurations of each arm, in the
// base frame and in the frame itself; link poses against closed-form
// geometry.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <random>
#include <string>

#include "finite_difference.hpp"
#include "servosim/math/linalg.hpp"
#include "servosim/math/theta_u.hpp"
#include "servosim/robot/urdf.hpp"

namespace servosim::robot {
namespace {

const std::string kRobots = std::string(SERVOSIM_SOURCE_DIR) + "/assets/robots/";

// Central differences of bMf(q) = bMl(q) lMf along each q_i: the linear part
// is the velocity of f's origin, the angular part the rotation vector of
// R(q + h) R(q - h)^T over 2 h; both in the base frame.
Matrix6X numerical_jacobian(const RobotModel& robot, const VectorX& q, int link, const Pose& lMf, double h = 1e-6) {
  Matrix6X J(6, robot.dof());
  for (int i = 0; i < robot.dof(); ++i) {
    VectorX qp = q, qm = q;
    qp(i) += h;
    qm(i) -= h;
    const Pose Mp = robot.link_pose(qp, link) * lMf;
    const Pose Mm = robot.link_pose(qm, link) * lMf;
    J.col(i).head<3>() = (Mp.translation() - Mm.translation()) / (2.0 * h);
    J.col(i).tail<3>() = theta_u_from_rotation(Mp.linear() * Mm.linear().transpose()) / (2.0 * h);
  }
  return J;
}

VectorX random_configuration(const RobotModel& robot, std::mt19937& rng) {
  VectorX q(robot.dof());
  for (int i = 0; i < robot.dof(); ++i) {
    const JointLimits& lim = robot.actuated_joint(i).limits;
    std::uniform_real_distribution<double> u(lim.has_position_limits ? lim.lower : -M_PI,
                                             lim.has_position_limits ? lim.upper : M_PI);
    q(i) = u(rng);
  }
  return q;
}

class ShippedArm : public ::testing::TestWithParam<const char*> {};

TEST_P(ShippedArm, JacobianMatchesFiniteDifferencesAt20RandomConfigurations) {
  const RobotModel robot = load_urdf(kRobots + GetParam());
  auto rng = test::seeded_rng(81);
  // A camera 5 cm beside the flange, tilted: the Jacobian of any frame.
  Pose lMf = Pose::Identity();
  lMf.translation() = Vector3(0.05, -0.02, 0.03);
  lMf.linear() = Eigen::AngleAxisd(0.4, Vector3(1, 2, 3).normalized()).toRotationMatrix();
  const int tool = robot.link_index("tool0");
  const int middle = robot.link_index("link3");
  ASSERT_GE(tool, 0);
  ASSERT_GE(middle, 0);
  for (int trial = 0; trial < 20; ++trial) {
    const VectorX q = random_configuration(robot, rng);
    for (const auto& [link, offset] : {std::pair{tool, lMf}, std::pair{tool, Pose::Identity()}, std::pair{middle, lMf}}) {
      const Matrix6X J = robot.jacobian(q, link, offset);
      const Matrix6X Jn = numerical_jacobian(robot, q, link, offset);
      EXPECT_LT((J - Jn).cwiseAbs().maxCoeff(), 1e-8) << "trial " << trial << ", link " << link << "\nJ =\n"
                                                       << J << "\nfinite differences =\n" << Jn;
      // In f's own frame: both blocks rotated by fRb.
      const Eigen::Matrix3d fRb = (robot.link_pose(q, link) * offset).linear().transpose();
      const Matrix6X Jf = robot.jacobian(q, link, offset, Expressed::Frame);
      EXPECT_LT((Jf.topRows<3>() - fRb * Jn.topRows<3>()).cwiseAbs().maxCoeff(), 1e-8) << "trial " << trial;
      EXPECT_LT((Jf.bottomRows<3>() - fRb * Jn.bottomRows<3>()).cwiseAbs().maxCoeff(), 1e-8) << "trial " << trial;
    }
    // A link upstream of a joint does not move with it.
    const Matrix6X J3 = robot.jacobian(q, middle);
    for (int i = 3; i < robot.dof(); ++i) EXPECT_EQ(J3.col(i).norm(), 0.0) << "joint " << i;
  }
}

TEST_P(ShippedArm, LinkPosesAgreeWithOneAnother) {
  const RobotModel robot = load_urdf(kRobots + GetParam());
  auto rng = test::seeded_rng(82);
  const VectorX q = random_configuration(robot, rng);
  const std::vector<Pose> all = robot.link_poses(q);
  for (std::size_t l = 0; l < all.size(); ++l)
    EXPECT_TRUE(all[l].isApprox(robot.link_pose(q, static_cast<int>(l)), 1e-14)) << robot.links()[l].name;
}

// Inverse kinematics reaches poses the arm can take (made by forward
// kinematics of a random q), from a seed 0.3 rad away per joint, within the
// limits; and says so when a pose is out of reach.
TEST_P(ShippedArm, InverseKinematicsReachesWhatForwardKinematicsMade) {
  const RobotModel robot = load_urdf(kRobots + GetParam());
  auto rng = test::seeded_rng(84);
  std::uniform_real_distribution<double> noise(-0.3, 0.3);
  const int tool = robot.link_index("tool0");
  Pose lMf = Pose::Identity();
  lMf.translation() = Vector3(0.0, 0.05, 0.04);
  int solved = 0;
  for (int trial = 0; trial < 20; ++trial) {
    VectorX q_true = random_configuration(robot, rng) * 0.8;  // away from the limits
    const Pose goal = robot.link_pose(q_true, tool) * lMf;
    VectorX seed = q_true;
    for (int i = 0; i < seed.size(); ++i) seed(i) += noise(rng);
    const std::optional<VectorX> q = robot.inverse_kinematics(goal, tool, lMf, seed);
    if (!q) continue;  // a seed can fall in another basin; most do not
    ++solved;
    const Pose reached = robot.link_pose(*q, tool) * lMf;
    EXPECT_LT((reached.translation() - goal.translation()).norm(), 1e-11) << "trial " << trial;
    EXPECT_LT((reached.linear() - goal.linear()).norm(), 1e-11) << "trial " << trial;
    EXPECT_TRUE((q->array() >= robot.lower_limits().array()).all() &&
                (q->array() <= robot.upper_limits().array()).all());
  }
  EXPECT_GE(solved, 18);
  Pose far = Pose::Identity();
  far.translation() = Vector3(3.0, 0.0, 0.5);  // beyond any reach
  EXPECT_FALSE(robot.inverse_kinematics(far, tool, lMf, VectorX::Zero(robot.dof())).has_value());
}

INSTANTIATE_TEST_SUITE_P(Assets, ShippedArm, ::testing::Values("servosim_arm6.urdf", "servosim_arm7.urdf"),
                         [](const ::testing::TestParamInfo<const char*>& param_info) {
                           std::string name = param_info.param;
                           return name.substr(0, name.find('.'));
                         });

TEST(Arm6, IsTheAnthropomorphicArmItsFileDescribes) {
  const RobotModel robot = load_urdf(kRobots + "servosim_arm6.urdf");
  EXPECT_EQ(robot.name(), "servosim_arm6");
  ASSERT_EQ(robot.dof(), 6);
  EXPECT_EQ(robot.links()[static_cast<std::size_t>(robot.root())].name, "base_link");
  for (int i = 0; i < 6; ++i) EXPECT_EQ(robot.actuated_joint(i).name, "joint" + std::to_string(i + 1));
  EXPECT_NEAR(robot.upper_limits()(1), 2.09, 0.0);
  EXPECT_NEAR(robot.lower_limits()(2), -2.53, 0.0);
  EXPECT_DOUBLE_EQ(robot.actuated_joint(0).limits.effort, 200.0);
  const Link& upper_arm = robot.links()[static_cast<std::size_t>(robot.link_index("link2"))];
  EXPECT_DOUBLE_EQ(upper_arm.inertial.mass, 4.0);
  ASSERT_EQ(upper_arm.collisions.size(), 1u);
  EXPECT_EQ(upper_arm.collisions[0].kind, Geometry::Kind::Cylinder);
  EXPECT_DOUBLE_EQ(upper_arm.collisions[0].length, 0.45);

  // Closed form: straight up at q = 0, the flange 1.29 m above the base; with
  // the shoulder pitched by +90 deg about y the arm points along +x at the
  // shoulder's height (0.26 m), reaching 1.03 m; a shoulder yaw of +90 deg
  // then turns it to +y.
  const int tool = robot.link_index("tool0");
  VectorX q = VectorX::Zero(6);
  EXPECT_TRUE(robot.link_pose(q, tool).translation().isApprox(Vector3(0, 0, 1.29), 1e-14));
  q(1) = M_PI / 2;
  EXPECT_LT((robot.link_pose(q, tool).translation() - Vector3(1.03, 0, 0.26)).norm(), 1e-14);
  EXPECT_LT((robot.link_pose(q, tool).linear() - Eigen::AngleAxisd(M_PI / 2, Vector3::UnitY()).toRotationMatrix())
                .norm(),
            1e-14);
  q(0) = M_PI / 2;
  EXPECT_LT((robot.link_pose(q, tool).translation() - Vector3(0, 1.03, 0.26)).norm(), 1e-14);
  // Straight up, the wrist's roll axes align: a singular configuration (rank 5).
  EXPECT_LT(singular_values(robot.jacobian(VectorX::Zero(6), tool))(5), 1e-12);
}

TEST(Arm7, HasOneRedundantDegreeOfFreedom) {
  const RobotModel robot = load_urdf(kRobots + "servosim_arm7.urdf");
  ASSERT_EQ(robot.dof(), 7);
  auto rng = test::seeded_rng(83);
  const VectorX q = random_configuration(robot, rng);
  const Matrix6X J = robot.jacobian(q, robot.link_index("tool0"));
  EXPECT_EQ(rank(J), 6);
  // Its kernel (the self-motion) leaves the tool still.
  const Eigen::MatrixXd K = kernel_basis(J);
  ASSERT_EQ(K.cols(), 1);
  EXPECT_LT((J * K).norm(), 1e-12);
}

// A prismatic joint and a branch (two children of one link), from text.
TEST(Kinematics, PrismaticJointsAndBranches) {
  const char* const urdf = R"(<robot name="gantry">
  <link name="base"/>
  <link name="carriage"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="left"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="right"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="slide" type="prismatic">
    <parent link="base"/><child link="carriage"/>
    <origin xyz="0.1 0.2 0.3" rpy="0.3 -0.2 0.5"/><axis xyz="1 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
  <joint name="turn_left" type="continuous">
    <parent link="carriage"/><child link="left"/>
    <origin xyz="0 0.5 0" rpy="0 0.4 0"/><axis xyz="0 0 1"/><limit effort="10" velocity="1"/>
  </joint>
  <joint name="turn_right" type="revolute">
    <parent link="carriage"/><child link="right"/>
    <origin xyz="0 -0.5 0.1"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
</robot>)";
  const RobotModel robot = parse_urdf(urdf, "gantry.urdf");
  ASSERT_EQ(robot.dof(), 3);
  EXPECT_TRUE(std::isinf(robot.lower_limits()(robot.actuated_joint(1).name == "turn_left" ? 1 : 2)));
  const VectorX q = (VectorX(3) << 0.3, -0.7, 0.4).finished();
  for (const char* link : {"left", "right", "carriage"}) {
    const int l = robot.link_index(link);
    EXPECT_LT((robot.jacobian(q, l) - numerical_jacobian(robot, q, l, Pose::Identity())).cwiseAbs().maxCoeff(), 1e-8)
        << link;
  }
  // The slide moves along its unit axis, rotated into the base by the origin's rpy.
  const Matrix6X J = robot.jacobian(q, robot.link_index("carriage"));
  EXPECT_NEAR(J.col(0).head<3>().norm(), 1.0, 1e-15);
  EXPECT_EQ(J.col(0).tail<3>().norm(), 0.0);
  // A branch does not move with its sibling's joint.
  const int right_q = robot.actuated_joint(1).name == "turn_right" ? 1 : 2;
  EXPECT_EQ(robot.jacobian(q, robot.link_index("left")).col(right_q).norm(), 0.0);
}

}  // namespace
}  // namespace servosim::robot
