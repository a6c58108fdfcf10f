#include "servosim/world/world_model.hpp"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <cmath>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

#include "servosim/robot/urdf.hpp"
#include "servosim/scene/scene_error.hpp"

namespace servosim::world {

namespace {

// A mesh that cannot be used is the scene's error at `mark` (a body's
// `file:` value, a robot's `urdf:` value; key: its path), said in our words
// (assimp's own text is not shown). `shown` names the file and its owner.
std::shared_ptr<const MeshData> read_mesh(const std::string& file, const Vector3& scale, const scene::SourceMark& mark,
                                          const std::string& key, const std::string& shown) {
  Assimp::Importer importer;
  const std::string extension = std::filesystem::path(file).extension().string();
  if (extension.empty() || !importer.IsExtensionSupported(extension))
    throw scene::SceneError(mark, key,
                            "expected a mesh file of a format servosim reads (by its extension: .obj, .stl, .ply, "
                            ".dae, .gltf, .glb, .off, .3ds, ...), got " + shown);
  const aiScene* ai = importer.ReadFile(file, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
  if (ai == nullptr)
    throw scene::SceneError(mark, key,
                            "expected a mesh file, got " + shown + ", which cannot be read as a " + extension +
                                " mesh (truncated or not of that format?)");
  if (ai->mNumMeshes == 0)
    throw scene::SceneError(mark, key, "expected a mesh file with triangles, got " + shown + ", which holds no mesh");
  auto mesh = std::make_shared<MeshData>();
  mesh->file = file;
  for (unsigned m = 0; m < ai->mNumMeshes; ++m) {
    const aiMesh* am = ai->mMeshes[m];
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;
      for (int k = 0; k < 3; ++k) {
        const aiVector3D& p = am->mVertices[face.mIndices[k]];
        mesh->vertices.emplace_back(scale.cwiseProduct(Vector3(p.x, p.y, p.z)));
      }
    }
  }
  // Bullet cannot build a tree over no triangles (it crashes).
  if (mesh->vertices.empty())
    throw scene::SceneError(mark, key, "expected a mesh file with triangles, got " + shown +
                                           ", which has no triangles (only points or lines)");
  return mesh;
}

// A q within the joint limits that puts frame f (lMf on `link`) at wMf, by
// damped least squares from `first_seed`, then from deterministic seeds
// spread inside the limits (the iteration converges from some postures only).
std::optional<robot::VectorX> solve_posture(const robot::RobotModel& model, const Pose& wMb, int link, const Pose& lMf,
                                            const Pose& wMf, const robot::VectorX& first_seed) {
  const int n = model.dof();
  const robot::VectorX lower = model.lower_limits(), upper = model.upper_limits();
  const Pose bMf = wMb.inverse(Eigen::Isometry) * wMf;
  std::vector<robot::VectorX> seeds{first_seed};
  for (int k = 1; k <= 32; ++k) {
    robot::VectorX seed(n);
    for (int i = 0; i < n; ++i) {
      const double lo = std::isfinite(lower(i)) ? lower(i) : -M_PI, hi = std::isfinite(upper(i)) ? upper(i) : M_PI;
      seed(i) = lo + (hi - lo) * (0.5 + 0.35 * std::sin(1.7 * k + 2.3 * i));
    }
    seeds.push_back(seed);
  }
  for (const auto& seed : seeds)
    if (auto q = model.inverse_kinematics(bMf, link, lMf, seed, 1e-10)) return q;
  return std::nullopt;
}

}  // namespace

void WorldModel::set_controller_model(RobotSpec& r, const scene::Robot& spec, std::size_t index) const {
  const int n = r.model->dof();
  if (!spec.joint_offsets.empty() && static_cast<int>(spec.joint_offsets.size()) != n)
    throw scene::SceneError(spec.kinematic_mark, "robots[" + std::to_string(index) + "].kinematic_model.joint_offsets",
                            "expected " + std::to_string(n) + " joint offsets (robot '" + spec.name + "' has " +
                                std::to_string(n) + " joints), got " + std::to_string(spec.joint_offsets.size()));
  r.joint_offsets = spec.joint_offsets.empty() ? robot::VectorX::Zero(n)
                                               : robot::VectorX(Eigen::Map<const robot::VectorX>(spec.joint_offsets.data(), n));
  r.kinematic_error = spec.has_kinematic_error();
  if (spec.length_scale == 1.0) {
    r.controller_model = r.model;
  } else {  // the links' lengths: every joint origin's translation scaled
    std::vector<robot::Joint> joints = r.model->joints();
    for (robot::Joint& j : joints) j.pMj.translation() *= spec.length_scale;
    r.controller_model = std::make_shared<const robot::RobotModel>(r.model->name(), r.model->links(), std::move(joints));
  }
}

void WorldModel::place_links(int robot) {
  const RobotSpec& r = robots_[static_cast<std::size_t>(robot)];
  const std::vector<Pose> bMl = r.model->link_poses(r.q_initial);
  for (std::size_t l = 0; l < bMl.size(); ++l)
    frames_[static_cast<std::size_t>(r.first_link_frame) + l].wMf_initial = r.wMb * bMl[l];
}

WorldModel WorldModel::variant(const scene::Scene& scene) const {
  WorldModel out = *this;
  for (RobotSpec& r : out.robots_)
    for (std::size_t i = 0; i < scene.robots.size(); ++i)
      if (scene.robots[i].name == r.name) out.set_controller_model(r, scene.robots[i], i);
  for (FrameSpec& f : out.frames_) {
    if (f.kind == FrameSpec::Kind::Camera) {
      const scene::Camera* c = scene.find_camera(f.name);
      if (c == nullptr) continue;
      if (!f.own_desired) {  // not on a robot's link
        f.wMf_initial = c->wMc_initial;
        continue;
      }
      f.model_bMf = c->model_bMc;
      if (!c->initial_given || c->wMc_initial.matrix() == f.wMf_requested.matrix()) continue;
      // A new start for the camera in the hand: its arm's q_initial solved
      // again, from the posture it ends in.
      const FrameSpec& link = out.frames_[static_cast<std::size_t>(f.carrier)];
      RobotSpec& r = out.robots_[static_cast<std::size_t>(link.robot)];
      const auto q = solve_posture(*r.model, r.wMb, link.link, f.bMf, c->wMc_initial, r.q_desired);
      if (!q)
        throw Unreachable("robot '" + r.name + "' cannot put camera '" + c->name +
                          "' at this initial pose within its joint limits (inverse kinematics found no solution)");
      r.q_initial = *q;
      out.place_links(link.robot);
      f.wMf_requested = c->wMc_initial;
      f.wMf_initial = out.frames_[static_cast<std::size_t>(f.carrier)].wMf_initial * f.bMf;
    } else if (f.kind == FrameSpec::Kind::Frame) {  // carriers come first
      f.wMf_initial = out.frames_[static_cast<std::size_t>(f.carrier)].wMf_initial * f.bMf;
    }
  }
  return out;
}

WorldModel::WorldModel(const scene::Scene& scene) : physics_step_(scene.timing.physics_step) {
  using Kind = FrameSpec::Kind;
  for (std::size_t i = 0; i < scene.bodies.size(); ++i) {
    const scene::Body& b = scene.bodies[i];
    FrameSpec f;
    f.name = b.name;
    f.kind = Kind::Body;
    f.wMf_initial = f.wMf_desired = b.wMb;
    f.linear_velocity = b.linear_velocity;
    f.angular_velocity = b.angular_velocity;
    f.shape = b.shape;
    if (b.shape.type == scene::Shape::Type::Mesh)
      f.mesh = read_mesh(b.shape.mesh_file, Vector3::Constant(b.shape.scale), b.shape.mesh_mark,
                         "world.bodies[" + std::to_string(i) + "].shape.file",
                         "'" + b.shape.mesh_file + "' (body '" + b.name + "')");
    frames_.push_back(std::move(f));
  }
  for (std::size_t r = 0; r < scene.robots.size(); ++r) add_robot(scene, r);
  for (const auto& c : scene.cameras) {
    FrameSpec f;
    f.name = c.name;
    f.kind = Kind::Camera;
    f.wMf_initial = c.wMc_initial;
    f.wMf_desired = c.wMc_desired;
    if (!c.robot.empty()) {  // eye-in-hand: carried by its link, the desired pose the scene's
      f.carrier = frame_index(c.robot + "." + c.robot_link);
      f.bMf = c.bMc;
      f.model_bMf = c.model_bMc;
      f.own_desired = true;
      f.wMf_requested = c.wMc_initial;
      f.wMf_initial = frames_[static_cast<std::size_t>(f.carrier)].wMf_initial * f.bMf;
      if (!c.relative_to.empty()) {
        f.desired_relative_to = frame_index(c.relative_to);
        f.oMf_desired = frames_[static_cast<std::size_t>(f.desired_relative_to)].wMf_initial.inverse(Eigen::Isometry) *
                        c.wMc_desired;
      }
    } else if (!c.mount.empty()) {
      f.carrier = frame_index(c.mount);  // bodies and earlier cameras are in place
      if (f.carrier < 0) throw std::invalid_argument("camera '" + c.name + "': unknown mount '" + c.mount + "'");
      f.bMf = f.model_bMf = c.bMc;
    } else if (!c.relative_to.empty()) {
      f.desired_relative_to = frame_index(c.relative_to);
      if (f.desired_relative_to < 0)
        throw std::invalid_argument("camera '" + c.name + "': unknown relative_to body '" + c.relative_to + "'");
      f.oMf_desired = frames_[static_cast<std::size_t>(f.desired_relative_to)].wMf_initial.inverse(Eigen::Isometry) *
                      c.wMc_desired;
    }
    frames_.push_back(std::move(f));
  }
  for (std::size_t fi = 0; fi < scene.frames.size(); ++fi) {
    const scene::Frame& fr = scene.frames[fi];
    FrameSpec f;
    f.name = fr.name;
    f.kind = Kind::Frame;
    f.carrier = frame_index(fr.mount);  // bodies, robot links, cameras, earlier frames
    if (f.carrier < 0)
      throw scene::SceneError(fr.mount_mark, "frames[" + std::to_string(fi) + "].mount.body",
                              "'" + fr.mount + "' names no link of its robot (a frame's mount)");
    f.bMf = f.model_bMf = fr.bMf;
    const FrameSpec& c = frames_[static_cast<std::size_t>(f.carrier)];
    f.wMf_initial = c.wMf_initial * f.bMf;
    f.wMf_desired = c.wMf_desired * f.bMf;
    frames_.push_back(std::move(f));
  }
  for (std::size_t i = 0; i < scene.targets.size(); ++i)  // a target on a robot's link: the link must exist
    if (frame_index(scene.targets[i].body) < 0)
      throw scene::SceneError(scene.targets[i].body_mark, "targets[" + std::to_string(i) + "].body",
                              "'" + scene.targets[i].body + "' names no link of its robot");
  FrameSpec world;
  world.name = "world";
  world.kind = Kind::World;
  frames_.push_back(std::move(world));
}

// A robot: its URDF read (errors marked in it, "included from" the scene's
// `urdf` value), its link frames, and its initial q: the scene's, or solved
// for the initial pose of the camera it carries (inverse kinematics), or
// zeros; and the q that puts that camera at its desired pose, which must
// exist within the joint limits.
void WorldModel::add_robot(const scene::Scene& scene, std::size_t index) {
  using Kind = FrameSpec::Kind;
  const scene::Robot& spec = scene.robots[index];
  const std::string path = "robots[" + std::to_string(index) + "]";
  RobotSpec r;
  r.name = spec.name;
  r.model = std::make_shared<const robot::RobotModel>(robot::load_urdf(spec.urdf_file, {spec.urdf_mark}));
  r.wMb = spec.wMb;
  r.actuation = spec.actuation;
  set_controller_model(r, spec, index);
  const robot::RobotModel& model = *r.model;
  const robot::VectorX lower = model.lower_limits(), upper = model.upper_limits();
  const int n = model.dof();

  // The frame the robot places: the camera in its hand (eye-in-hand), or the
  // link a fixed cameras[0] observes (eye-to-hand); its link, its pose lMf
  // there, and its desired and initial world poses.
  const scene::Camera* camera = nullptr;
  int camera_link = -1;
  Pose lMf = Pose::Identity(), wMf_desired = Pose::Identity(), wMf_initial = Pose::Identity();
  std::string placed;  // for messages
  const auto link_named = [&](const std::string& link, const scene::SourceMark& mark, const std::string& key) {
    const int l = model.link_index(link);
    if (l >= 0) return l;
    std::string links;
    for (const auto& li : model.links()) links += (links.empty() ? "" : ", ") + li.name;
    throw scene::SceneError(mark, key,
                            "'" + link + "' names no link of robot '" + spec.name + "' (its links: " + links + ")");
  };
  for (const auto& c : scene.cameras)
    if (c.robot == spec.name) {
      camera = &c;
      camera_link = link_named(c.robot_link, c.mark, "cameras[0].robot.link");
      lMf = c.bMc;
      wMf_desired = c.wMc_desired;
      wMf_initial = c.wMc_initial;
      placed = "camera '" + c.name + "'";
    }
  if (!scene.cameras.empty() && scene.cameras.front().eye_to_hand &&
      scene.cameras.front().relative_to.rfind(spec.name + ".", 0) == 0) {
    const scene::Camera& c = scene.cameras.front();
    camera = &c;
    camera_link = link_named(c.relative_to.substr(spec.name.size() + 1), c.relative_mark, "cameras[0].relative_to");
    wMf_desired = c.wMc_desired * c.cMo_desired;  // the camera is fixed: wMc_desired = wMc_initial = wMb bMc
    wMf_initial = c.wMc_initial * c.cMo_initial;
    placed = "link '" + c.relative_to + "' where camera '" + c.name + "' should see it";
  }
  if (!spec.q_initial.empty()) {
    if (static_cast<int>(spec.q_initial.size()) != n)
      throw scene::SceneError(spec.q_mark, path + ".q_initial",
                              "expected " + std::to_string(n) + " joint positions (robot '" + spec.name + "' has " +
                                  std::to_string(n) + " joints), got " + std::to_string(spec.q_initial.size()));
    r.q_initial = Eigen::Map<const robot::VectorX>(spec.q_initial.data(), n);
    for (int i = 0; i < n; ++i)
      if (!(r.q_initial(i) >= lower(i) && r.q_initial(i) <= upper(i)))
        throw scene::SceneError(spec.q_mark, path + ".q_initial[" + std::to_string(i) + "]",
                                "expected a position within the limits of joint '" + model.actuated_joint(i).name +
                                    "', [" +
                                    std::to_string(lower(i)) + ", " + std::to_string(upper(i)) + "], got " +
                                    std::to_string(r.q_initial(i)));
  }
  const auto solve = [&](const Pose& wMc, const robot::VectorX& first_seed) {
    return solve_posture(model, r.wMb, camera_link, lMf, wMc, first_seed);
  };
  // The desired configuration first (from seeds spread over the joint
  // ranges), then the initial one from it: the arm starts in the posture it
  // ends in, not across a limit from it.
  const robot::VectorX zeros = robot::VectorX::Zero(n).cwiseMax(lower).cwiseMin(upper);
  if (camera != nullptr) {
    const auto q = solve(wMf_desired, r.q_initial.size() == n ? r.q_initial : zeros);
    if (!q)
      throw scene::SceneError(camera->desired_mark, "cameras[0].desired",
                              "robot '" + spec.name + "' cannot put " + placed +
                                  " at this pose within its joint limits (inverse kinematics found no solution)");
    r.q_desired = *q;
  }
  if (r.q_initial.size() == 0) {
    r.q_initial = zeros;
    if (camera != nullptr && camera->initial_given) {
      const auto q = solve(wMf_initial, r.q_desired);
      if (!q)
        throw scene::SceneError(camera->initial_mark, "cameras[0].initial",
                                "robot '" + spec.name + "' cannot put " + placed +
                                    " at this pose within its joint limits (inverse kinematics found no solution)");
      r.q_initial = *q;
    }
  } else if (camera != nullptr && camera->initial_given) {
    throw scene::SceneError(camera->initial_mark, "cameras[0].initial",
                            "expected either the camera's initial pose or the q_initial of robot '" + spec.name +
                                "', got both");
  }

  // Collision meshes, read once like the bodies'; the URDF checked their
  // files, so a mesh assimp cannot read is marked at the scene's `urdf` value.
  r.collision_meshes.resize(model.links().size());
  for (std::size_t l = 0; l < model.links().size(); ++l)
    for (const robot::Geometry& g : model.links()[l].collisions)
      r.collision_meshes[l].push_back(
          g.kind != robot::Geometry::Kind::Mesh
              ? nullptr
              : read_mesh(g.mesh_file, g.mesh_scale, spec.urdf_mark, path + ".urdf",
                          "'" + g.mesh_file + "' (robot '" + spec.name + "', link '" + model.links()[l].name +
                              "', <collision>)"));

  r.first_link_frame = static_cast<int>(frames_.size());
  const std::vector<Pose> bMl = model.link_poses(r.q_initial);
  // The desired configuration: the robot at q_desired (as it starts, when it
  // places nothing).
  const std::vector<Pose> bMl_desired = r.q_desired.size() == n ? model.link_poses(r.q_desired) : bMl;
  for (std::size_t l = 0; l < model.links().size(); ++l) {
    FrameSpec f;
    f.name = spec.name + "." + model.links()[l].name;
    f.kind = Kind::Link;
    f.robot = static_cast<int>(robots_.size());
    f.link = static_cast<int>(l);
    f.wMf_initial = r.wMb * bMl[l];
    f.wMf_desired = r.wMb * bMl_desired[l];
    frames_.push_back(std::move(f));
  }
  robots_.push_back(std::move(r));
}

int WorldModel::frame_index(const std::string& name) const {
  for (std::size_t i = 0; i < frames_.size(); ++i)
    if (frames_[i].name == name) return static_cast<int>(i);
  return -1;
}

}  // namespace servosim::world
