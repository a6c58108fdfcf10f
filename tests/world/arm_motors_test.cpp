// The dynamic actuation: the shipped 6-R arm as a Bullet multibody under
// gravity, its joint velocity motors bounded by the URDF effort limits
// (World::step at the physics step).
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "servosim/robot/urdf.hpp"
#include "servosim/world/world.hpp"

namespace servosim::world {
namespace {

const std::string kArm = std::string(SERVOSIM_SOURCE_DIR) + "/assets/robots/servosim_arm6.urdf";

scene::Scene arm_scene(const std::string& urdf, const robot::VectorX& q) {
  scene::Scene s;
  scene::Robot r;
  r.name = "arm";
  r.urdf_file = urdf;
  r.actuation = scene::Robot::Actuation::Dynamic;
  r.q_initial.assign(q.data(), q.data() + q.size());
  s.robots.push_back(r);
  s.timing.physics_step = 0.001;
  return s;
}

robot::VectorX near_goal() {  // the posture scenes/arm_ibvs_square.yaml ends in
  robot::VectorX q(6);
  q << 0, 0.128453989242323, 1.8409692846821564, 0, 1.1729658158786502, 0;
  return q;
}

// Slow, coupled commands near the goal, where too few solver iterations let
// the motors stall (they did: 130 times too slow), are tracked; fast ones too.
TEST(ArmMotors, TrackVelocityCommandsSlowAndFast) {
  World world(arm_scene(kArm, near_goal()));
  ASSERT_TRUE(world.robot_is_dynamic(0));
  for (const double scale : {1e-3, 1.0}) {
    robot::VectorX q_dot = robot::VectorX::Zero(6);
    q_dot << 0.02, -0.021, 0.015, 0.03, -0.38, 0.1;
    q_dot *= scale;
    world.set_robot_velocity_targets(0, q_dot);
    for (int period = 0; period < 3; ++period) {
      const robot::VectorX q0 = world.robot_q(0);
      world.step(0.04);
      const robot::VectorX achieved = (world.robot_q(0) - q0) / 0.04;
      EXPECT_LT((achieved - q_dot).cwiseAbs().maxCoeff(), 1e-3 * q_dot.cwiseAbs().maxCoeff())
          << "scale " << scale << ", period " << period << ": achieved " << achieved.transpose();
    }
  }
}

// Holding still under gravity; and a shoulder whose effort limit is below
// the torque gravity needs cannot hold the arm: it sags.
TEST(ArmMotors, HoldUnderGravityWithinTheirEffortLimits) {
  World world(arm_scene(kArm, near_goal()));
  world.set_robot_velocity_targets(0, robot::VectorX::Zero(6));
  for (int i = 0; i < 25; ++i) world.step(0.04);  // 1 s
  EXPECT_LT((world.robot_q(0) - near_goal()).cwiseAbs().maxCoeff(), 1e-6);

  std::ifstream in(kArm);
  std::stringstream text;
  text << in.rdbuf();
  std::string weak = text.str();
  const std::string shoulder = "velocity=\"2.0\" effort=\"200\"/>\n  </joint>\n  <link name=\"link2\">";
  const std::size_t at = weak.find(shoulder);
  ASSERT_NE(at, std::string::npos);
  weak.replace(at, shoulder.size(), "velocity=\"2.0\" effort=\"0.5\"/>\n  </joint>\n  <link name=\"link2\">");
  const std::string file = testing::TempDir() + "/servosim_weak_arm_" + std::to_string(::getpid()) + ".urdf";
  std::ofstream(file) << weak;
  World weak_world(arm_scene(file, near_goal()));
  weak_world.set_robot_velocity_targets(0, robot::VectorX::Zero(6));
  for (int i = 0; i < 25; ++i) weak_world.step(0.04);
  EXPECT_GT(std::abs(weak_world.robot_q(0)(1) - near_goal()(1)), 0.05) << "a 0.5 N m shoulder held the arm";
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace servosim::world
