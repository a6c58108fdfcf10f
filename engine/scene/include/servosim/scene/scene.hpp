// The model a scene file fixes (docs/scene-format.md). Immutable once loaded:
// each run owns its mutable state elsewhere (docs/design.md, "The model and the runs").
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "servosim/math/types.hpp"

namespace servosim::scene {

// Where a value came from, for error messages: "scene.yaml:12:5".
struct SourceMark {
  std::string file;
  int line = 0;    // 1-based
  int column = 0;  // 1-based
  std::string str() const;
};

struct Shape {
  enum class Type { None, Plane, Box, Sphere, Cylinder, Mesh };
  Type type = Type::None;
  Vector3 normal = Vector3::UnitZ();  // plane
  double offset = 0.0;                // plane
  Vector3 size = Vector3::Zero();     // box
  double radius = 0.0;                // sphere, cylinder
  double height = 0.0;                // cylinder
  std::string mesh_file;              // mesh, absolute path
  SourceMark mesh_mark;               // mesh: of the `file:` value, where a mesh that cannot be read points
  double scale = 1.0;                 // mesh
};

struct Body {
  std::string name;
  Pose wMb = Pose::Identity();
  Shape shape;
  // Scripted motion, constant: the body's velocity relative to the world, in
  // world axes, turning about the body's own origin (docs/notation.md,
  // "Scripted body motion"): w_t_b(t) = w_t_b(0) + linear_velocity t,
  // wRb(t) = exp([angular_velocity]x t) wRb(0).
  Vector3 linear_velocity = Vector3::Zero();   // m/s, of the body's origin, world axes
  Vector3 angular_velocity = Vector3::Zero();  // rad/s, world axes, about the body's origin
  // How the renderer draws it: a plain colour, or an image painted on it
  // (docs/scene-format.md, "world"; render::Texture says where it goes).
  Vector3 colour = Vector3(0.75, 0.75, 0.72);  // RGB in [0, 1]
  std::string texture;                         // absolute path of a PNG or JPEG, checked but not decoded; empty: none
  SourceMark texture_mark;                     // of the `texture` value: where an image that cannot be decoded points
  double texture_size = 0.0;  // metres one copy of the image spans on a plane or a box face; 0: the whole face
  SourceMark mark;
};

struct Target {
  enum class Kind { Points, Segments, Polygon, Sphere };
  std::string name;
  std::string body;               // frame of the coordinates: a body, or a robot's link "<robot>.<link>"
  SourceMark body_mark;
  Kind kind = Kind::Points;
  std::vector<Vector3> points;    // points / polygon vertices / segment end points (2 per segment) / sphere centre
  double radius = 0.0;            // sphere
  // How the renderer draws the target's marks.
  struct Appearance {
    Vector3 colour = Vector3::Constant(0.05);  // RGB in [0, 1]
    double dot_radius = 0.01;                  // m: the disc drawn at each point
    double strip_width = 0.01;                 // m: the strip drawn along each segment
  } appearance;
  SourceMark mark;
};

struct CameraIntrinsics {
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
  int width = 0, height = 0;
  // Brown's radial-tangential lens distortion, in OpenCV's order and model
  // (servosim/render/distortion.hpp): k1, k2, p1, p2, k3; all zero: none.
  std::array<double, 5> distortion{};
};

// A fixed-base robot arm read from a URDF file (engine/robot), its base at
// wMb in the world. Its links are frames named "<robot>.<link>".
struct Robot {
  enum class Actuation { Kinematic, Dynamic };
  std::string name;
  std::string urdf_file;  // absolute
  SourceMark urdf_mark;   // of the `urdf` value: URDF errors are "included from" here
  Pose wMb = Pose::Identity();
  // dynamic: Bullet's joint velocity motors track q_dot under gravity, within
  // the URDF's effort limits; kinematic: q <- q + q_dot dt exactly (the
  // chapter's ideal simulations).
  Actuation actuation = Actuation::Dynamic;
  std::vector<double> q_initial;  // rad or m; empty: solved for cameras[0]'s initial pose, or zeros
  SourceMark q_mark;
  // The controller's model of the arm's kinematics (`kinematic_model`), which
  // resolves the commanded twist into joint velocities and gives the task
  // Jacobian J_s = L cVn nJn(q) [6.5]: the URDF's joint origins' translations
  // times length_scale (the link lengths), and the joints read off by
  // joint_offsets (q + offsets; rad or m; empty: none). The world moves by the
  // URDF's true kinematics.
  double length_scale = 1.0;
  std::vector<double> joint_offsets;
  SourceMark kinematic_mark;
  bool has_kinematic_error() const;
  SourceMark mark;
};

struct Camera {
  std::string name;
  CameraIntrinsics intrinsics;
  CameraIntrinsics model_intrinsics;  // = intrinsics unless the scene says otherwise
  double near = 0.01, far = 100.0;    // m along the optical axis: the renderer draws nothing outside
  // Resolved to the world frame. A mounted camera has both = wMb * bMc.
  Pose wMc_initial = Pose::Identity();
  Pose wMc_desired = Pose::Identity();
  std::string relative_to;  // the body the scene's cMo poses refer to; empty = world
  // A camera fixed to a (motionless) body, or carried by an earlier camera
  // (rigidly, e.g. a second camera on the controlled one): the carrier's name
  // and the camera's pose in it. Empty for a free camera (cameras[0] is free).
  // A camera carried by a camera has wMc = wMcarrier * bMc, at the initial and
  // the desired configuration.
  std::string mount;
  Pose bMc = Pose::Identity();
  // A camera carried by a robot's link (eye-in-hand): the robot, the link and
  // the camera's pose in it (bMc). Its desired pose is the scene's; its
  // initial pose, when given, is the one the arm's initial q is solved for.
  std::string robot, robot_link;
  // The controller's model of bMc on the robot's link (hand-eye calibration,
  // cVn of [6.5]-[6.6]): `robot.model_pose`, default bMc.
  Pose model_bMc = Pose::Identity();
  // cameras[0] fixed by a mount, observing `relative_to`, a robot's link
  // (eye-to-hand [6.9]-[6.11]): the desired and initial poses of that link's
  // frame in the camera (cMo); the arm's q is solved for them.
  bool eye_to_hand = false;
  Pose cMo_initial = Pose::Identity(), cMo_desired = Pose::Identity();
  SourceMark relative_mark;
  bool initial_given = true;  // false: the arm's q_initial places it
  SourceMark initial_mark, desired_mark;
  SourceMark mark;
};

// A named frame without shape or intrinsics, carried by a body, a camera or an
// earlier frame at a fixed pose: where a sensor that is not a camera sits (a
// rangefinder on the controlled camera, a tool point).
struct Frame {
  std::string name;
  std::string mount;  // the carrier: a body, a camera, an earlier frame or a robot's link "<robot>.<link>"
  Pose bMf = Pose::Identity();
  SourceMark mark, mount_mark;
};

// A plugin parameter as written in the scene: scalars as text, sequences of
// scalars in flow style "[a, b]".
struct PluginParam {
  PluginParam() = default;
  // A scalar parameter (what a command line or a test gives).
  PluginParam(std::string key_text, std::string value_text, SourceMark value_mark = {})
      : key(std::move(key_text)), value(std::move(value_text)), mark(std::move(value_mark)) {}

  std::string key;
  std::string value;               // the text above
  SourceMark mark;                 // of the value
  SourceMark key_mark;             // of the key
  bool is_list = false;            // written as a sequence
  std::vector<std::string> items;  // its scalars, as written (is_list only)
};

struct Sensor {
  enum class Role { Primary, Secondary };
  enum class Desired { Computed, Learned };
  std::string name;
  std::string plugin;
  std::string frame;  // the sensor's frame: a camera (key `camera`), or any frame, camera or body (key `frame`)
  Role role = Role::Primary;
  Desired desired = Desired::Computed;
  // A row the sensor reports invalid (a point out of view, a beam with no
  // echo): the run stops (feature_lost), or the row is left out of the task
  // for that iteration (its e and L rows zero, its s logged as NaN).
  enum class InvalidRows { Stop, Skip };
  InvalidRows invalid_rows = InvalidRows::Stop;
  std::vector<PluginParam> params;
  SourceMark mark;         // of the sensor's map
  SourceMark plugin_mark;  // of the plugin name: where "no plugin named ..." points
};

struct Gain {
  bool adaptive = false;
  double constant = 0.5;
  double l0 = 0.0, linf = 0.0, slope0 = 0.0;  // adaptive
  // What the adaptive gain is a function of: |s - s*| (false), or the infinity
  // norm of the law's pre-gain velocity |D (s - s*)|_inf (true, ViSP's vpServo;
  // the controller evaluates it).
  bool on_velocity = false;
  // lambda(x) = (l0 - linf) exp(-slope0 x / (l0 - linf)) + linf, x = |e|
  double at(double error_norm) const;
};

struct Controller {
  std::string plugin;
  std::vector<PluginParam> params;
  Gain gain;
  SourceMark mark;         // of the controller's map
  SourceMark plugin_mark;  // of the plugin name
};

struct Timing {
  double control_period = 0.04;
  double physics_step = 0.001;
  // control_period / physics_step, derived, never stored: the loader checks
  // that it is an integer (within 1e-9 relative).
  long physics_steps_per_control() const;
};

struct Stop {
  double error_norm = 1e-6;
  long max_iterations = 3000;
  double max_time = 1e9;
  // false: keep running after |e| < error_norm (a hybrid task's secondary
  // motion, a tracking steady state) until max_iterations / max_time; the run
  // counts as converged if |e| < error_norm at the end.
  bool at_convergence = true;
  // true: stop (reason `collision`) once a robot's link is in contact with a
  // body of the world (world::World::contacts()).
  bool on_collision = false;
};

struct Output {
  bool log = true;
  bool plots = true;
};

struct Scene {
  std::string name;
  std::string file;       // absolute path of the top-level file
  std::string directory;  // its directory (scene-relative paths resolve here)
  unsigned seed = 0;
  std::vector<Body> bodies;
  std::vector<Robot> robots;
  std::vector<Target> targets;
  std::vector<Camera> cameras;
  std::vector<Frame> frames;
  std::vector<Sensor> sensors;
  Controller controller;
  Timing timing;
  Stop stop;
  Output output;
  std::vector<std::string> plugin_path;  // absolute directories

  const Body* find_body(const std::string& name) const;
  const Robot* find_robot(const std::string& name) const;
  const Target* find_target(const std::string& name) const;
  const Camera* find_camera(const std::string& name) const;
  const Frame* find_frame(const std::string& name) const;
  const Sensor* find_sensor(const std::string& name) const;
};

}  // namespace servosim::scene
