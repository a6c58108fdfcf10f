// The camera in the hand of the 6-R arm (scenes/arm_ibvs_square.yaml). In
// the kinematic actuation: the run converges; the joints follow q <- q + q_dot dt
// exactly, inside their limits; q_dot moves the camera with the twist the
// controller asked for (J q_dot = v); the camera's path relative to the
// square is the free-flying camera's of square_ibvs_mean.yaml, to the
// difference between a constant joint rate and a constant camera twist over
// a period. In the dynamic actuation (the scene as shipped) it converges
// too, the motors lagging the commands a little. And a pose the arm cannot
// reach is refused at its line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <fstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include "run_servosim.hpp"
#include "servo_run.hpp"
#include "servosim/host/model.hpp"
#include "servosim/host/plant.hpp"
#include "servosim/host/simulation.hpp"
#include "servosim/math/theta_u.hpp"
#include "servosim/math/twist_transform.hpp"
#include "servosim/scene/scene_error.hpp"
#include "servosim/output/log_columns.hpp"
#include "servosim/robot/urdf.hpp"
#include "servosim/scene/scene_loader.hpp"
#include "servosim/world/world.hpp"

namespace servosim {
namespace {

const std::string kScenes = std::string(SERVOSIM_SOURCE_DIR) + "/scenes/";

using test::run_scene;
using ArmRun = test::ServoRun;

// cMo of every iteration: the camera relative to the square.
std::vector<Pose> cMo_of(const ArmRun& r) {
  const Pose wMo = r.scene.find_body("target")->wMb;
  std::vector<Pose> out;
  for (const Pose& wMc : r.wMc) out.push_back(wMc.inverse() * wMo);
  return out;
}

class ArmIbvs : public ::testing::Test {
 protected:
  static scene::Scene with(scene::Robot::Actuation actuation) {
    scene::Scene s = scene::load_scene(kScenes + "arm_ibvs_square.yaml");
    s.robots[0].actuation = actuation;
    return s;
  }
  static void SetUpTestSuite() {
    arm_ = new ArmRun(run_scene(with(scene::Robot::Actuation::Kinematic)));
    dynamic_ = new ArmRun(run_scene(with(scene::Robot::Actuation::Dynamic)));
    free_ = new ArmRun(run_scene(scene::load_scene(kScenes + "square_ibvs_mean.yaml")));
  }
  static void TearDownTestSuite() {
    delete arm_;
    delete dynamic_;
    delete free_;
  }
  static ArmRun* arm_;      // kinematic actuation
  static ArmRun* dynamic_;  // the scene as shipped: Bullet's motors under gravity
  static ArmRun* free_;
};
ArmRun* ArmIbvs::arm_ = nullptr;
ArmRun* ArmIbvs::dynamic_ = nullptr;
ArmRun* ArmIbvs::free_ = nullptr;

TEST_F(ArmIbvs, Converges) {
  const output::Summary& s = arm_->result.summary;
  ASSERT_TRUE(s.converged) << s.reason << ": " << s.message;
  EXPECT_LT(s.final_translation_error_m, 1e-5);
  EXPECT_LT(s.final_rotation_error_deg, 1e-3);
  // The summary's arm events: far from singular, no limit reached.
  const auto sigma = arm_->result.log.column("J_sigma_min");
  EXPECT_EQ(s.extra.at("arm_sigma_min"), output::ExtraValue(*std::min_element(sigma.begin(), sigma.end())));
  EXPECT_EQ(s.extra.at("arm_damped_iterations"), output::ExtraValue(0.0));
  EXPECT_EQ(s.extra.at("arm_joint_limit_stops"), output::ExtraValue(0.0));
  EXPECT_EQ(free_->result.summary.extra.count("arm_sigma_min"), 0u);
}

TEST_F(ArmIbvs, JointsFollowTheirVelocitiesExactlyWithinTheLimits) {
  const output::RunLog& log = arm_->result.log;
  const robot::RobotModel robot = robot::load_urdf(arm_->scene.robots[0].urdf_file);
  const double dt = arm_->scene.timing.control_period;
  ASSERT_GT(log.num_rows(), 10u);
  for (int i = 0; i < robot.dof(); ++i) {
    const std::string name = robot.actuated_joint(i).name;
    const auto q = log.column("q_" + name);
    const auto q_dot = log.column("qdot_" + name);
    for (std::size_t k = 0; k + 1 < q.size(); ++k) {
      EXPECT_NEAR(q[k + 1], q[k] + dt * q_dot[k], 1e-15 * std::max(1.0, std::abs(q[k]))) << name << ", row " << k;
      EXPECT_GE(q[k], robot.lower_limits()(i));
      EXPECT_LE(q[k], robot.upper_limits()(i));
    }
  }
}

// J(q) q_dot = v: the joint velocities give the camera the twist the
// controller commanded (the arm is far from singular here: no damping), and
// the logged sigma_min is J's smallest singular value, recomputed here from
// the logged q with Eigen's SVD.
TEST_F(ArmIbvs, JointVelocitiesGiveTheCommandedTwist) {
  const output::RunLog& log = arm_->result.log;
  const robot::RobotModel robot = robot::load_urdf(arm_->scene.robots[0].urdf_file);
  const scene::Camera& camera = arm_->scene.cameras[0];
  const int link = robot.link_index(camera.robot_link);
  for (std::size_t k = 0; k < log.num_rows(); k += 37) {
    robot::VectorX q(robot.dof()), q_dot(robot.dof());
    for (int i = 0; i < robot.dof(); ++i) {
      q(i) = log.at(k, "q_" + robot.actuated_joint(i).name);
      q_dot(i) = log.at(k, "qdot_" + robot.actuated_joint(i).name);
    }
    Vector6 v;
    for (int i = 0; i < 6; ++i) v(i) = log.at(k, output::columns::twist[i]);
    const robot::Matrix6X J = robot.jacobian(q, link, camera.bMc, robot::Expressed::Frame);
    EXPECT_LT((J * q_dot - v).norm(), 1e-12 * std::max(1.0, v.norm())) << "row " << k;
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J);
    EXPECT_NEAR(log.at(k, "J_sigma_min"), svd.singularValues()(5), 1e-12) << "row " << k;
    EXPECT_GT(log.at(k, "J_sigma_min"), 0.1);
  }
}

// The same task as the free-flying camera's: the camera takes the same path
// relative to the square, up to the difference between a joint rate held
// constant over a period and a camera twist held constant (second order per
// period, so first order over a run): measured 2026-12-16, 0.67 mm and
// 0.13 deg at most at dt = 40 ms, and four times less at dt = 10 ms.
struct PathDifference {
  double translation = 0.0, rotation_deg = 0.0;
};

PathDifference path_difference(const ArmRun& run_a, const ArmRun& run_b) {
  PathDifference d;
  const std::vector<Pose> a = cMo_of(run_a), b = cMo_of(run_b);
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k) {
    d.translation = std::max(d.translation, (a[k].translation() - b[k].translation()).norm());
    d.rotation_deg = std::max(d.rotation_deg, theta_u_from_rotation(a[k].linear() * b[k].linear().transpose())
                                                      .norm() * 180.0 / M_PI);
  }
  return d;
}

TEST_F(ArmIbvs, CameraPathIsTheFreeFlyingCamerasOfTheSameTask) {
  ASSERT_TRUE(free_->result.summary.converged);
  EXPECT_NEAR(static_cast<double>(arm_->wMc.size()), static_cast<double>(free_->wMc.size()), 1.0);
  const PathDifference d = path_difference(*arm_, *free_);
  std::cout << "arm vs free-flying camera, dt = 40 ms: " << d.translation * 1e3 << " mm, " << d.rotation_deg
            << " deg at most\n";
  EXPECT_LT(d.translation, 1e-3);
  EXPECT_LT(d.rotation_deg, 0.2);
  // First order in dt: a quarter of the period, a quarter of the difference.
  const auto finer = [](const std::string& file) {
    scene::Scene s = scene::load_scene(kScenes + file);
    for (auto& r : s.robots) r.actuation = scene::Robot::Actuation::Kinematic;
    s.timing.control_period = 0.01;
    s.stop.max_iterations = 4 * s.stop.max_iterations;
    return run_scene(s);
  };
  const PathDifference f = path_difference(finer("arm_ibvs_square.yaml"), finer("square_ibvs_mean.yaml"));
  std::cout << "dt = 10 ms: " << f.translation * 1e3 << " mm, " << f.rotation_deg << " deg\n";
  EXPECT_NEAR(f.translation / d.translation, 0.25, 0.08);
  EXPECT_NEAR(f.rotation_deg / d.rotation_deg, 0.25, 0.08);
}

// The shipped scene, dynamic actuation: the motors track the commands with a
// lag (the achieved mean joint velocity differs from the command, a little),
// and the task converges as the kinematic arm's does, on a nearby path
// (measured 2026-12-16; printed).
TEST_F(ArmIbvs, DynamicArmConvergesAndItsMotorsLagALittle) {
  ASSERT_EQ(scene::load_scene(kScenes + "arm_ibvs_square.yaml").robots[0].actuation, scene::Robot::Actuation::Dynamic);
  const output::Summary& s = dynamic_->result.summary;
  ASSERT_TRUE(s.converged) << s.reason << ": " << s.message;
  EXPECT_LT(s.final_translation_error_m, 1e-5);
  const output::RunLog& log = dynamic_->result.log;
  const output::RunLog& ideal = arm_->result.log;
  const robot::RobotModel robot = robot::load_urdf(dynamic_->scene.robots[0].urdf_file);
  double lag = 0.0, largest = 0.0, ideal_lag = 0.0;
  for (int i = 0; i < robot.dof(); ++i) {
    const std::string j = robot.actuated_joint(i).name;
    const auto command = log.column("qdot_" + j), achieved = log.column("qdot_achieved_" + j);
    const auto ideal_command = ideal.column("qdot_" + j), ideal_achieved = ideal.column("qdot_achieved_" + j);
    EXPECT_TRUE(std::isnan(achieved.front()));
    for (std::size_t k = 1; k < command.size(); ++k) {
      lag = std::max(lag, std::abs(achieved[k] - command[k - 1]));
      largest = std::max(largest, std::abs(command[k - 1]));
    }
    for (std::size_t k = 1; k < ideal_command.size(); ++k)
      ideal_lag = std::max(ideal_lag, std::abs(ideal_achieved[k] - ideal_command[k - 1]));
  }
  const PathDifference d = path_difference(*dynamic_, *arm_);
  std::cout << "dynamic arm: " << dynamic_->wMc.size() - 1 << " iterations (kinematic " << arm_->wMc.size() - 1
            << "); largest |achieved - commanded q_dot| " << lag << " rad/s of commands up to " << largest
            << "; camera path " << d.translation * 1e3 << " mm, " << d.rotation_deg << " deg from the kinematic arm's\n";
  EXPECT_LT(ideal_lag, 1e-12);   // kinematic: exactly the command
  EXPECT_GT(lag, 1e-9);          // dynamic: not exactly (the motors' servo leaves ~3e-7 rad/s)
  EXPECT_LT(lag, 0.05 * largest);
  EXPECT_LT(d.translation, 5e-3);
}

// A command that would carry a joint past its limit stops it there, and the
// plant says how many it stopped.
TEST(ArmPlant, AKinematicJointStopsAtItsLimit) {
  scene::Scene scene = scene::load_scene(kScenes + "arm_ibvs_square.yaml");
  scene.robots[0].actuation = scene::Robot::Actuation::Kinematic;
  world::World world(scene);
  host::ArmPlant arm(world, 0, world.frame_index("camera"));
  const double upper = world.robot(0).model->upper_limits()(0);
  Eigen::VectorXd q_dot = Eigen::VectorXd::Zero(arm.dof());
  q_dot(0) = 200.0;  // 8 rad in one period
  ASSERT_TRUE(arm.apply(q_dot, 0.04));
  EXPECT_EQ(arm.joints_at_limit(), 1);
  EXPECT_EQ(arm.joint_positions()(0), upper);
  q_dot(0) = -1.0;
  ASSERT_TRUE(arm.apply(q_dot, 0.04));
  EXPECT_EQ(arm.joints_at_limit(), 0);
  EXPECT_NEAR(arm.joint_positions()(0), upper - 0.04, 1e-15);
  // The camera rides on the link the kinematics say.
  const auto& r = world.robot(0);
  const int link = r.model->link_index("tool0");
  EXPECT_TRUE(arm.control_pose().isApprox(r.wMb * r.model->link_pose(arm.joint_positions(), link) *
                                              scene.cameras[0].bMc,
                                          1e-14));
}

// The controller's model of the arm (kinematic_model, a hand-eye
// model_pose): J-hat, on which the command q_dot = J-hat+ v is built,
// against independent constructions of what it must be.
TEST(ArmPlant, TheModelJacobianCarriesTheHandEyeAndKinematicErrors) {
  scene::Scene base = scene::load_scene(kScenes + "arm_ibvs_square.yaml");
  base.robots[0].actuation = scene::Robot::Actuation::Kinematic;
  robot::VectorX q(6);
  q << 0.2, -0.4, 1.1, 0.3, 0.9, -0.5;
  const auto plant_of = [&](const scene::Scene& scene) {
    auto world = std::make_unique<world::World>(scene);
    world->set_robot_q(0, q);
    return world;
  };
  {  // no error: J-hat is J
    const auto world = plant_of(base);
    const host::ArmPlant arm(*world, 0, world->frame_index("camera"));
    EXPECT_FALSE(arm.has_model_error());
    EXPECT_EQ(arm.model_jacobian(), arm.jacobian());
  }
  {  // hand-eye: the model's camera frame c' = c E, so J-hat = c'Vc J [6.6] with c'Mc = E^-1
    scene::Scene scene = base;
    Pose E = Pose::Identity();
    E.linear() = (Eigen::AngleAxisd(0.35, Vector3::UnitZ()) * Eigen::AngleAxisd(0.09, Vector3::UnitX())).toRotationMatrix();
    E.translation() = Vector3(0.01, -0.02, 0.005);
    scene.cameras[0].model_bMc = scene.cameras[0].bMc * E;
    const auto world = plant_of(scene);
    const host::ArmPlant arm(*world, 0, world->frame_index("camera"));
    ASSERT_TRUE(arm.has_model_error());
    const Matrix6 cpVc = twist_transform(E.inverse());
    EXPECT_LT((arm.model_jacobian() - cpVc * arm.jacobian()).norm(), 1e-12);
    // The command is the model's: J-hat q_dot = v, J q_dot != v.
    const Vector6 w = (Vector6() << 0.01, -0.02, 0.03, 0.1, -0.05, 0.2).finished();
    EXPECT_LT((arm.model_jacobian() * arm.command_for(w) - w).norm(), 1e-12);
    EXPECT_GT((arm.jacobian() * arm.command_for(w) - w).norm(), 1e-3);
  }
  {  // joint offsets: the true arm's J at the joints as the model reads them, q + offsets
    scene::Scene scene = base;
    scene.robots[0].joint_offsets = {0.01, -0.02, 0.015, 0.0, 0.03, -0.01};
    const auto world = plant_of(scene);
    const host::ArmPlant arm(*world, 0, world->frame_index("camera"));
    ASSERT_TRUE(arm.has_model_error());
    const robot::RobotModel urdf = robot::load_urdf(scene.robots[0].urdf_file);
    const robot::VectorX read = q + Eigen::Map<const robot::VectorX>(scene.robots[0].joint_offsets.data(), 6);
    const auto expected =
        urdf.jacobian(read, urdf.link_index("tool0"), scene.cameras[0].bMc, robot::Expressed::Frame);
    EXPECT_LT((arm.model_jacobian() - expected).norm(), 1e-14);
  }
  {  // lengths: an arm s times larger, its camera offset too, moves its camera s times
     // faster for the same joint rates and turns it alike (similar geometry)
    scene::Scene scene = base;
    const double s = 1.3;
    scene.robots[0].length_scale = s;
    scene.cameras[0].model_bMc.translation() *= s;
    const auto world = plant_of(scene);
    const host::ArmPlant arm(*world, 0, world->frame_index("camera"));
    ASSERT_TRUE(arm.has_model_error());
    const auto J = arm.jacobian();
    const auto Jm = arm.model_jacobian();
    EXPECT_LT((Jm.topRows(3) - s * J.topRows(3)).norm(), 1e-12);
    EXPECT_LT((Jm.bottomRows(3) - J.bottomRows(3)).norm(), 1e-12);
    EXPECT_GT(J.topRows(3).norm(), 0.1);
  }
  // A kinematic model with the wrong number of joints is refused at its line.
  scene::Scene bad = base;
  bad.robots[0].joint_offsets = {0.1, 0.2};
  bad.robots[0].kinematic_mark = scene::SourceMark{"arm.yaml", 7, 5};
  try {
    world::World world(bad);
    ADD_FAILURE() << "accepted";
  } catch (const scene::SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("arm.yaml:7:5: robots[0].kinematic_model.joint_offsets: expected 6 joint offsets"),
              std::string::npos)
        << e.what();
  }
}

// Near a singular configuration (the wrist straight: joints 4 and 6
// aligned) the resolved q_dot stays bounded: the smallest direction's gain
// is sigma_min / s0^2 < 1 / s0, not 1 / sigma_min; away from it, J q_dot = v
// exactly.
TEST(ArmPlant, NearASingularityTheJointVelocitiesStayBounded) {
  scene::Scene scene = scene::load_scene(kScenes + "arm_ibvs_square.yaml");
  scene.robots[0].actuation = scene::Robot::Actuation::Kinematic;
  world::World world(scene);
  host::ArmPlant arm(world, 0, world.frame_index("camera"));
  robot::VectorX q(6);
  q << 0.1, 0.3, 1.2, 0.2, 1e-7, -0.3;
  world.set_robot_q(0, q);
  ASSERT_LT(arm.jacobian_sigma_min(), 1e-6);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(arm.jacobian(), Eigen::ComputeFullU);
  const Vector6 v = svd.matrixU().col(5);  // the direction J can hardly give
  EXPECT_LT(arm.command_for(v).norm(), 1.0 / host::ArmPlant::kSingularSigma);
  EXPECT_GT(arm.command_for(v).norm(), 0.0);
  q(4) = 1.0;  // wrist bent: regular
  world.set_robot_q(0, q);
  ASSERT_GT(arm.jacobian_sigma_min(), host::ArmPlant::kSingularSigma);
  const Vector6 w = (Vector6() << 0.01, -0.02, 0.03, 0.1, -0.05, 0.2).finished();
  EXPECT_LT((arm.jacobian() * arm.command_for(w) - w).norm(), 1e-12);
}

// s* learned by putting the arm's camera at the desired pose (inverse
// kinematics) is the computed s*, and the arm is put back exactly.
TEST(ArmPlant, LearnedDesiredFeaturesAreTheComputedOnes) {
  scene::Scene scene = scene::load_scene(kScenes + "arm_ibvs_square.yaml");
  const host::Simulation computed(host::make_model(scene));
  scene.sensors[0].desired = scene::Sensor::Desired::Learned;
  const host::Simulation learned(host::make_model(scene));
  ASSERT_EQ(learned.s_star().size(), computed.s_star().size());
  EXPECT_LT((learned.s_star() - computed.s_star()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(learned.wMc().matrix(), computed.wMc().matrix());
}

// A run of the arm draws its joints (positions within the limits, commanded
// and achieved velocities, sigma_min of J); a free-flying camera's has none.
TEST(ArmScene, ARunDrawsTheJointsPlot) {
  const std::filesystem::path out = std::filesystem::path(testing::TempDir()) / "servosim_arm_plots";
  std::filesystem::remove_all(out);
  for (const auto& [scene, joints] : {std::pair{"arm_ibvs_square.yaml", true}, std::pair{"square_ibvs_mean.yaml", false}}) {
    const test::CommandResult r = test::servosim("run -q " + kScenes + scene + " --out " + (out / scene).string());
    ASSERT_EQ(r.code, 0) << r.output;
    const std::filesystem::path png = out / scene / "joints.png";
    EXPECT_EQ(std::filesystem::exists(png), joints) << png;
    if (joints) {
      std::ifstream in(png, std::ios::binary);
      char magic[8] = {};
      in.read(magic, 8);
      EXPECT_EQ(std::string(magic + 1, 3), "PNG");
      EXPECT_GT(std::filesystem::file_size(png), 20000u);  // three panels drawn, not an empty page
    }
  }
  std::filesystem::remove_all(out);
}

// The robots section's errors, each at its line in our words: a pose the
// arm cannot reach, a link or robot the scene names wrongly, q_initial.
TEST(ArmScene, RobotErrorsAreMarkedAtTheirLine) {
  const std::string base = R"(robots:
  - name: arm
    urdf: ../../../assets/robots/servosim_arm6.urdf
    actuation: kinematic
world:
  bodies:
    - name: target
      pose: {translation: [0.5, 0, -0.35], rpy_deg: [180, 0, 0]}
targets:
  - {name: square, body: target, points: [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]]}
cameras:
  - name: camera
    intrinsics: {fx: 800, fy: 800, cx: 320, cy: 240, width: 640, height: 480}
    robot: {name: arm, link: tool0, pose: {rpy_deg: [0, 0, 180]}}
    relative_to: target
    desired_cMo: {translation: [0, 0, 0.75]}
sensors:
  - {name: p, plugin: camera_points, camera: camera, params: {target: square}}
controller: {plugin: regulator, gain: 0.5}
)";
  const std::string file = std::string(SERVOSIM_TEST_SCENES) + "/arm_errors.yaml";
  const auto edited = [&](std::initializer_list<std::pair<const char*, const char*>> edits) {
    std::string text = base;
    for (const auto& [from, to] : edits) text.replace(text.find(from), std::string(from).size(), to);
    return text;
  };
  ASSERT_NO_THROW(host::make_model(scene::load_scene_from_string(base, file)));
  // The controller's models of the arm, read as written (offsets in rad).
  const scene::Scene with_models = scene::load_scene_from_string(
      edited({{"actuation: kinematic", "actuation: kinematic\n    kinematic_model: {length_scale: 1.1, joint_offsets_deg: [1, 0, 0, 0, 0, -2]}"},
              {"pose: {rpy_deg: [0, 0, 180]}}", "pose: {rpy_deg: [0, 0, 180]}, model_pose: {translation: [0, 0.01, 0]}}"}}),
      file);
  EXPECT_EQ(with_models.robots[0].length_scale, 1.1);
  EXPECT_EQ(with_models.robots[0].joint_offsets, (std::vector<double>{M_PI / 180.0, 0, 0, 0, 0, -2.0 * M_PI / 180.0}));
  EXPECT_TRUE(with_models.robots[0].has_kinematic_error());
  EXPECT_TRUE(with_models.cameras[0].model_bMc.translation().isApprox(Vector3(0, 0.01, 0), 1e-15));
  EXPECT_EQ(with_models.cameras[0].model_bMc.linear(), Matrix3::Identity()) << "a whole pose, not one relative to `pose`";
  EXPECT_FALSE(scene::load_scene_from_string(base, file).robots[0].has_kinematic_error());
  EXPECT_EQ(scene::load_scene_from_string(base, file).cameras[0].model_bMc.matrix(),
            scene::load_scene_from_string(base, file).cameras[0].bMc.matrix())
      << "model_pose defaults to the true pose";
  // q_initial alone: accepted, the camera's initial pose follows from it.
  EXPECT_NO_THROW(host::make_model(scene::load_scene_from_string(
      edited({{"actuation: kinematic", "actuation: kinematic\n    q_initial: [0, 0, 0, 0, 0, 0]"}}), file)));

  const char* const kAfterActuation = "actuation: kinematic";
  struct Case {
    std::string text;
    const char* location;  // file:line:col: key
    const char* expect;    // in the detail
  };
  const Case cases[] = {
      {edited({{"translation: [0.5, 0, -0.35]", "translation: [3.0, 0, 0]"}}), ":16:18: cameras[0].desired",
       "robot 'arm' cannot put camera 'camera' at this pose within its joint limits"},
      {edited({{"link: tool0", "link: hand"}}), ":12:5: cameras[0].robot.link",
       "'hand' names no link of robot 'arm'"},
      {edited({{"robot: {name: arm,", "robot: {name: arms,"}}), ":14:19: cameras[0].robot.name",
       "'arms' names no robot"},
      {edited({{kAfterActuation, "actuation: hydraulic"}}), ":4:16: robots[0].actuation",
       "expected 'dynamic' (Bullet's joint velocity motors under gravity) or 'kinematic'"},
      {edited({{kAfterActuation, "actuation: kinematic\n    q_initial: [0, 0]"}}), ":5:16: robots[0].q_initial",
       "expected 6 joint positions"},
      {edited({{kAfterActuation, "actuation: kinematic\n    q_initial: [0, 3, 0, 0, 0, 0]"}}),
       ":5:16: robots[0].q_initial[1]", "expected a position within the limits of joint 'joint2', [-2.09"},
      {edited({{kAfterActuation, "actuation: kinematic\n    q_initial: [0, 0.5, 1.5, 0, 1, 0]"},
               {"    desired_cMo:", "    initial_cMo: {translation: [0, 0, 0.9]}\n    desired_cMo:"}}),
       ":17:18: cameras[0].initial", "expected either the camera's initial pose or the q_initial of robot 'arm'"},
      {edited({{"urdf: ../../../assets/robots/servosim_arm6.urdf", "urdf: nowhere.urdf"}}), ":3:11: robots[0].urdf",
       "no robot description (URDF) 'nowhere.urdf'"},
      {edited({{kAfterActuation, "actuation: kinematic\n    kinematic_model: {joint_offsets_deg: [1, 2]}"}}),
       ":5:22: robots[0].kinematic_model.joint_offsets", "expected 6 joint offsets (robot 'arm' has 6 joints), got 2"},
      {edited({{kAfterActuation, "actuation: kinematic\n    kinematic_model: {length_scale: 0}"}}),
       ":5:37: robots[0].kinematic_model.length_scale", "expected a number in [0.001, 1e3], got '0'"},
      {edited({{kAfterActuation,
                "actuation: kinematic\n    kinematic_model: {joint_offsets: [0, 0, 0, 0, 0, 0], joint_offsets_deg: [0]}"}}),
       ":5:58: robots[0].kinematic_model.joint_offsets_deg", "expected one of 'joint_offsets' or 'joint_offsets_deg'"},
      {edited({{"pose: {rpy_deg: [0, 0, 180]}}", "pose: {rpy_deg: [0, 0, 180]}, model_pose: {rpy: [0, 0, 3]}}"}}),
       ":14:80: cameras[0].robot.model_pose.rpy", "unknown key 'rpy'"},
  };
  for (const Case& c : cases) {
    try {
      host::make_model(scene::load_scene_from_string(c.text, file));
      ADD_FAILURE() << "accepted:\n" << c.text;
    } catch (const scene::SceneError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(file + c.location + ": ", 0), 0u) << what;
      EXPECT_NE(what.find(c.expect), std::string::npos) << what;
    }
  }
}

}  // namespace
}  // namespace servosim
