#include "servosim/world/world_model.hpp"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "servosim/scene/scene_error.hpp"

namespace servosim::world {

namespace {

// A mesh that cannot be used is the scene's error, at the shape's `file:`
// value (key: its path), said in our words (assimp's own text is not shown).
std::shared_ptr<const MeshData> read_mesh(const scene::Shape& shape, const std::string& key,
                                          const std::string& body_name) {
  const std::string shown = "'" + shape.mesh_file + "' (body '" + body_name + "')";
  Assimp::Importer importer;
  const std::string extension = std::filesystem::path(shape.mesh_file).extension().string();
  if (extension.empty() || !importer.IsExtensionSupported(extension))
    throw scene::SceneError(shape.mesh_mark, key,
                            "expected a mesh file of a format servosim reads (by its extension: .obj, .stl, .ply, "
                            ".dae, .gltf, .glb, .off, .3ds, ...), got " + shown);
  const aiScene* ai = importer.ReadFile(shape.mesh_file, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
  if (ai == nullptr)
    throw scene::SceneError(shape.mesh_mark, key,
                            "expected a mesh file, got " + shown + ", which cannot be read as a " + extension +
                                " mesh (truncated or not of that format?)");
  if (ai->mNumMeshes == 0)
    throw scene::SceneError(shape.mesh_mark, key, "expected a mesh file with triangles, got " + shown +
                                                      ", which holds no mesh");
  auto mesh = std::make_shared<MeshData>();
  mesh->file = shape.mesh_file;
  for (unsigned m = 0; m < ai->mNumMeshes; ++m) {
    const aiMesh* am = ai->mMeshes[m];
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;
      for (int k = 0; k < 3; ++k) {
        const aiVector3D& p = am->mVertices[face.mIndices[k]];
        mesh->vertices.emplace_back(shape.scale * Vector3(p.x, p.y, p.z));
      }
    }
  }
  // Bullet cannot build a tree over no triangles (it crashes).
  if (mesh->vertices.empty())
    throw scene::SceneError(shape.mesh_mark, key, "expected a mesh file with triangles, got " + shown +
                                                      ", which has no triangles (only points or lines)");
  return mesh;
}

}  // namespace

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
    if (b.shape.type == scene::Shape::Type::Mesh) f.mesh = read_mesh(b.shape, "world.bodies[" + std::to_string(i) + "].shape.file", b.name);
    frames_.push_back(std::move(f));
  }
  for (const auto& c : scene.cameras) {
    FrameSpec f;
    f.name = c.name;
    f.kind = Kind::Camera;
    f.wMf_initial = c.wMc_initial;
    f.wMf_desired = c.wMc_desired;
    if (!c.mount.empty()) {
      f.carrier = frame_index(c.mount);  // bodies and earlier cameras are in place
      if (f.carrier < 0) throw std::invalid_argument("camera '" + c.name + "': unknown mount '" + c.mount + "'");
      f.bMf = c.bMc;
    } else if (!c.relative_to.empty()) {
      f.desired_relative_to = frame_index(c.relative_to);
      if (f.desired_relative_to < 0)
        throw std::invalid_argument("camera '" + c.name + "': unknown relative_to body '" + c.relative_to + "'");
      f.oMf_desired = frames_[static_cast<std::size_t>(f.desired_relative_to)].wMf_initial.inverse(Eigen::Isometry) *
                      c.wMc_desired;
    }
    frames_.push_back(std::move(f));
  }
  for (const auto& fr : scene.frames) {
    FrameSpec f;
    f.name = fr.name;
    f.kind = Kind::Frame;
    f.carrier = frame_index(fr.mount);  // bodies, cameras, earlier frames
    if (f.carrier < 0) throw std::invalid_argument("frame '" + fr.name + "': unknown mount '" + fr.mount + "'");
    f.bMf = fr.bMf;
    const FrameSpec& c = frames_[static_cast<std::size_t>(f.carrier)];
    f.wMf_initial = c.wMf_initial * f.bMf;
    f.wMf_desired = c.wMf_desired * f.bMf;
    frames_.push_back(std::move(f));
  }
  FrameSpec world;
  world.name = "world";
  world.kind = Kind::World;
  frames_.push_back(std::move(world));
}

int WorldModel::frame_index(const std::string& name) const {
  for (std::size_t i = 0; i < frames_.size(); ++i)
    if (frames_[i].name == name) return static_cast<int>(i);
  return -1;
}

}  // namespace servosim::world
