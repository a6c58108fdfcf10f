// The fixed content of a world, built once from a scene and shared by every
// run of it (the model half of docs/design.md's model/data split): the frames
// in their update order, each body's shape with its mesh file already read.
// A World (world.hpp) is one run's state over it.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "servosim/math/types.hpp"
#include "servosim/robot/robot_model.hpp"
#include "servosim/scene/scene.hpp"

namespace servosim::world {

// The triangles of a mesh file, read once (assimp), scaled, in the body frame.
struct MeshData {
  std::string file;
  std::vector<Vector3> vertices;  // 3 per triangle
};

// A sample's initial pose that its robot cannot reach within its joint limits.
struct Unreachable : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class WorldModel {
 public:
  // Frames, in this order: the bodies, the robots' links ("<robot>.<link>"),
  // the cameras, the scene's frames, and "world". Robot errors (a URDF, a
  // link, a pose the arm cannot reach) are scene::SceneErrors at their line. Throws std::runtime_error naming the body and the file when a
  // mesh cannot be read or holds no triangle, std::invalid_argument for a
  // mount or relative_to that names no earlier frame.
  explicit WorldModel(const scene::Scene& scene);

  // This model with the run-time values of `scene` (this model's scene as a
  // sweep's sample varies it): the free and mounted cameras' initial poses
  // and the frames they carry; a camera on a robot at a new initial pose, its
  // arm's q_initial solved again (inverse kinematics from q_desired; throws
  // Unreachable when no q within the limits reaches it); the controller's
  // kinematic and hand-eye models. Meshes and URDF models shared, nothing
  // read again.
  WorldModel variant(const scene::Scene& scene) const;

  struct FrameSpec {
    std::string name;
    enum class Kind { Body, Link, Camera, Frame, World } kind = Kind::Body;
    Pose wMf_initial = Pose::Identity();
    Pose wMf_desired = Pose::Identity();  // cameras: their desired pose
    Vector3 linear_velocity = Vector3::Zero();   // bodies: scripted, world axes
    Vector3 angular_velocity = Vector3::Zero();  // bodies: world axes, about the body origin
    scene::Shape shape;                          // bodies
    std::shared_ptr<const MeshData> mesh;        // bodies with a mesh shape
    int carrier = -1;                            // mounted: the carrier's index (always earlier)
    Pose bMf = Pose::Identity();
    Pose model_bMf = Pose::Identity();           // the controller's model of bMf (a camera's hand-eye pose; = bMf)
    int desired_relative_to = -1;                // a camera's desired pose kept relative to this body
    Pose oMf_desired = Pose::Identity();
    int robot = -1, link = -1;  // a robot's link: its robot and link index
    bool own_desired = false;   // a camera on a robot: its desired pose is the scene's, not the carrier's
    Pose wMf_requested = Pose::Identity();  // a camera on a robot: the scene's initial pose (its arm's q_initial solved for it)
  };

  // A robot of the scene: its model (read once from its URDF), its base in
  // the world, and the joint positions it starts from and would reach the
  // controlled camera's desired pose with (inverse kinematics), if it carries
  // that camera.
  struct RobotSpec {
    std::string name;
    std::shared_ptr<const robot::RobotModel> model;
    // The controller's model of it (scene::Robot::kinematic_model): the
    // model itself, or a copy with its links scaled; its joints read q + joint_offsets.
    std::shared_ptr<const robot::RobotModel> controller_model;
    robot::VectorX joint_offsets;  // dof() values
    bool kinematic_error = false;  // controller_model or joint_offsets differ from the truth
    Pose wMb = Pose::Identity();
    robot::VectorX q_initial, q_desired;
    int first_link_frame = -1;  // the frames of its links, in link order
    // Per link, per <collision> element: its mesh's triangles (null: not a mesh).
    std::vector<std::vector<std::shared_ptr<const MeshData>>> collision_meshes;
    scene::Robot::Actuation actuation = scene::Robot::Actuation::Kinematic;
  };
  const std::vector<RobotSpec>& robots() const { return robots_; }

  const std::vector<FrameSpec>& frames() const { return frames_; }
  int frame_index(const std::string& name) const;
  double physics_step() const { return physics_step_; }

 private:
  void add_robot(const scene::Scene& scene, std::size_t index);
  void set_controller_model(RobotSpec& r, const scene::Robot& spec, std::size_t index) const;
  // Link frames (and what they carry) at robot r's q_initial.
  void place_links(int robot);

  std::vector<FrameSpec> frames_;
  std::vector<RobotSpec> robots_;
  double physics_step_ = 0.001;
};

}  // namespace servosim::world
