#include "servosim/world/world.hpp"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <btBulletCollisionCommon.h>
#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "servosim/math/se3.hpp"
#include "servosim/math/theta_u.hpp"

namespace servosim::world {

namespace {

btTransform to_bullet(const Pose& M) {
  const Matrix3& R = M.linear();
  btMatrix3x3 basis(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2));
  const Vector3& t = M.translation();
  return btTransform(basis, btVector3(t.x(), t.y(), t.z()));
}

btVector3 to_bullet(const Vector3& v) { return btVector3(v.x(), v.y(), v.z()); }

// Spheres and cylinders are cast in closed form: on curved surfaces Bullet's
// convex ray cast (btSubsimplexConvexCast, float64) stops early and returns
// the normal of its last simplex, up to ~1e-4 m and ~1e-2 rad off
// (tests/world). It agrees to ~1e-11 on flat faces (boxes) and is exact on
// triangles (planes, meshes).
bool exact_ray_shape(const scene::Shape& shape) {
  return shape.type == scene::Shape::Type::Sphere || shape.type == scene::Shape::Type::Cylinder;
}

struct LocalHit {
  double t;
  Vector3 normal;
};

// Where the ray o + t d (|d| = 1, t >= 0, body frame) enters the solid, with
// its outward normal; nothing when it misses or starts inside (as Bullet does
// for its convex shapes).
std::optional<LocalHit> exact_ray_cast(const scene::Shape& shape, const Vector3& o, const Vector3& d) {
  if (shape.type == scene::Shape::Type::Sphere) {
    const double r = shape.radius, b = o.dot(d), disc = b * b - (o.squaredNorm() - r * r);
    if (disc < 0.0) return std::nullopt;
    const double t = -b - std::sqrt(disc);
    if (t < 0.0) return std::nullopt;
    return LocalHit{t, (o + t * d) / r};
  }
  // Cylinder, axis z: the ray's interval inside the slab |z| <= h/2 meets its
  // interval inside the infinite tube x^2 + y^2 <= r^2; it enters at the later entry.
  const double r = shape.radius, h = 0.5 * shape.height;
  double t_in = -std::numeric_limits<double>::infinity(), t_out = std::numeric_limits<double>::infinity();
  Vector3 n_in = Vector3::Zero();
  if (d.z() != 0.0) {
    const double t1 = (-h - o.z()) / d.z(), t2 = (h - o.z()) / d.z();
    t_in = std::min(t1, t2);
    t_out = std::max(t1, t2);
    n_in = Vector3(0.0, 0.0, d.z() > 0.0 ? -1.0 : 1.0);
  } else if (std::abs(o.z()) > h) {
    return std::nullopt;
  }
  const double a = d.x() * d.x() + d.y() * d.y(), c = o.x() * o.x() + o.y() * o.y() - r * r;
  if (a > 0.0) {
    const double b = o.x() * d.x() + o.y() * d.y(), disc = b * b - a * c;
    if (disc < 0.0) return std::nullopt;
    const double s1 = (-b - std::sqrt(disc)) / a, s2 = (-b + std::sqrt(disc)) / a;
    if (s1 > t_in) {
      t_in = s1;
      const Vector3 p = o + s1 * d;
      n_in = Vector3(p.x(), p.y(), 0.0) / r;
    }
    t_out = std::min(t_out, s2);
  } else if (c > 0.0) {
    return std::nullopt;
  }
  if (t_in > t_out || t_in < 0.0) return std::nullopt;
  return LocalHit{t_in, n_in};
}

}  // namespace

struct World::Frame {
  std::string name;
  Pose wMf = Pose::Identity();
  Pose wMf_desired = Pose::Identity();
  bool camera = false;
  Vector3 linear_velocity = Vector3::Zero();   // scripted, world frame
  Vector3 angular_velocity = Vector3::Zero();  // scripted, world axes, about the frame origin
  scene::Shape shape;                          // bodies
  btCollisionObject* object = nullptr;         // owned by Bullet below, may be null
  // A mounted camera follows its carrier (a body or an earlier camera):
  // wMf = wM(carrier) bMf, now and at the desired configuration.
  int carrier = -1;
  Pose bMf = Pose::Identity();
  // A camera whose desired pose is given relative to a body keeps it relative:
  // wMf_desired = wM(body) oMf_desired, so it follows a moving target.
  int desired_relative_to = -1;
  Pose oMf_desired = Pose::Identity();
};

struct World::Bullet {
  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher{&configuration};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &configuration};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btTriangleMesh>> meshes;
  std::vector<std::unique_ptr<btRigidBody>> bodies;

  ~Bullet() {
    for (auto& body : bodies) world.removeRigidBody(body.get());
  }

  btCollisionShape* make_shape(const scene::Shape& shape, const std::string& body_name) {
    using Type = scene::Shape::Type;
    std::unique_ptr<btCollisionShape> s;
    switch (shape.type) {
      case Type::None:
        return nullptr;
      case Type::Plane:
        s = std::make_unique<btStaticPlaneShape>(to_bullet(shape.normal.normalized()), shape.offset);
        break;
      case Type::Box:
        s = std::make_unique<btBoxShape>(to_bullet(0.5 * shape.size));
        break;
      case Type::Sphere:
        s = std::make_unique<btSphereShape>(shape.radius);
        break;
      case Type::Cylinder:
        s = std::make_unique<btCylinderShapeZ>(btVector3(shape.radius, shape.radius, 0.5 * shape.height));
        break;
      case Type::Mesh:
        s = load_mesh(shape, body_name);
        break;
    }
    shapes.push_back(std::move(s));
    return shapes.back().get();
  }

  std::unique_ptr<btCollisionShape> load_mesh(const scene::Shape& shape, const std::string& body_name) {
    Assimp::Importer importer;
    const aiScene* ai = importer.ReadFile(shape.mesh_file, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
    if (ai == nullptr || ai->mNumMeshes == 0) {
      const std::string why = ai == nullptr ? importer.GetErrorString() : "it holds no mesh";
      throw std::runtime_error("body '" + body_name + "': cannot load mesh '" + shape.mesh_file + "': " + why);
    }
    auto mesh = std::make_unique<btTriangleMesh>();
    for (unsigned m = 0; m < ai->mNumMeshes; ++m) {
      const aiMesh* am = ai->mMeshes[m];
      for (unsigned f = 0; f < am->mNumFaces; ++f) {
        const aiFace& face = am->mFaces[f];
        if (face.mNumIndices != 3) continue;
        btVector3 v[3];
        for (int k = 0; k < 3; ++k) {
          const aiVector3D& p = am->mVertices[face.mIndices[k]];
          v[k] = btVector3(p.x, p.y, p.z) * shape.scale;
        }
        mesh->addTriangle(v[0], v[1], v[2]);
      }
    }
    // Bullet cannot build a tree over no triangles (it crashes).
    if (mesh->getNumTriangles() == 0)
      throw std::runtime_error("body '" + body_name + "': mesh '" + shape.mesh_file + "' has no triangles");
    auto s = std::make_unique<btBvhTriangleMeshShape>(mesh.get(), true);
    meshes.push_back(std::move(mesh));
    return s;
  }

  btRigidBody* add_kinematic(btCollisionShape* shape, const Pose& wMb, bool collides) {
    btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, shape, btVector3(0, 0, 0));
    info.m_startWorldTransform = to_bullet(wMb);
    auto body = std::make_unique<btRigidBody>(info);
    body->setCollisionFlags(body->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
    body->setActivationState(DISABLE_DEACTIVATION);
    if (collides) {
      world.addRigidBody(body.get());
    } else {
      world.addRigidBody(body.get(), 0, 0);  // a frame only: never hit by rays or contacts
    }
    bodies.push_back(std::move(body));
    return bodies.back().get();
  }
};

World::World(const scene::Scene& scene) : bullet_(std::make_unique<Bullet>()), physics_step_(scene.timing.physics_step) {
  bullet_->world.setGravity(btVector3(0, 0, -9.81));
  static btEmptyShape empty_shape;  // stateless, shared by frame-only bodies
  for (const auto& b : scene.bodies) {
    Frame f;
    f.name = b.name;
    f.wMf = f.wMf_desired = b.wMb;
    f.linear_velocity = b.linear_velocity;
    f.angular_velocity = b.angular_velocity;
    f.shape = b.shape;
    btCollisionShape* shape = bullet_->make_shape(b.shape, b.name);
    f.object = bullet_->add_kinematic(shape ? shape : &empty_shape, b.wMb, shape != nullptr);
    f.object->setUserIndex(frame_count());  // its frame, for cast_ray
    frames_.push_back(std::move(f));
  }
  for (const auto& c : scene.cameras) {
    Frame f;
    f.name = c.name;
    f.camera = true;
    f.wMf = c.wMc_initial;
    f.wMf_desired = c.wMc_desired;
    if (!c.mount.empty()) {
      f.carrier = frame_index(c.mount);  // bodies and earlier cameras are in place
      if (f.carrier < 0) throw std::invalid_argument("camera '" + c.name + "': unknown mount '" + c.mount + "'");
      f.bMf = c.bMc;
    } else if (!c.relative_to.empty()) {
      f.desired_relative_to = frame_index(c.relative_to);
      if (f.desired_relative_to < 0)
        throw std::invalid_argument("camera '" + c.name + "': unknown relative_to body '" + c.relative_to + "'");
      f.oMf_desired = frames_[f.desired_relative_to].wMf.inverse(Eigen::Isometry) * c.wMc_desired;
    }
    f.object = bullet_->add_kinematic(&empty_shape, c.wMc_initial, false);
    frames_.push_back(std::move(f));
  }
  Frame world_frame;
  world_frame.name = "world";
  frames_.push_back(std::move(world_frame));
  bullet_->world.updateAabbs();
}

World::~World() = default;

int World::frame_index(const std::string& name) const {
  for (int i = 0; i < frame_count(); ++i)
    if (frames_[i].name == name) return i;
  return -1;
}

const std::string& World::frame_name(int index) const { return frames_.at(index).name; }
int World::frame_count() const { return static_cast<int>(frames_.size()); }

const Pose& World::wMf(int frame) const { return frames_.at(frame).wMf; }

const Pose& World::wMf_desired(int frame) const {
  const Frame& f = frames_.at(frame);
  return f.camera ? f.wMf_desired : f.wMf;
}

void World::set_camera_pose(int frame, const Pose& wMc) {
  Frame& f = frames_.at(frame);
  if (!f.camera) throw std::logic_error("set_camera_pose: '" + f.name + "' is not a camera");
  if (f.carrier >= 0) throw std::logic_error("set_camera_pose: camera '" + f.name + "' is mounted");
  f.wMf = wMc;
  sync_to_bullet(frame);
  update_dependents();
}

// Frames whose pose follows another's: mounted cameras (carriers come first
// in frame order, so one pass suffices) and desired poses kept relative to a
// body.
void World::update_dependents() {
  for (int i = 0; i < frame_count(); ++i) {
    Frame& f = frames_[i];
    if (f.carrier >= 0) {
      const Frame& c = frames_[f.carrier];
      f.wMf = c.wMf * f.bMf;
      f.wMf_desired = (c.camera ? c.wMf_desired : c.wMf) * f.bMf;
      sync_to_bullet(i);
    } else if (f.desired_relative_to >= 0) {
      f.wMf_desired = frames_[f.desired_relative_to].wMf * f.oMf_desired;
    }
  }
}

void World::sync_to_bullet(int frame) {
  Frame& f = frames_[frame];
  if (f.object == nullptr) return;
  const btTransform T = to_bullet(f.wMf);
  f.object->setWorldTransform(T);
  f.object->setInterpolationWorldTransform(T);
}

void World::step(double dt) {
  bool moved = false;
  for (int i = 0; i < frame_count(); ++i) {
    Frame& f = frames_[i];
    if (f.camera || (f.linear_velocity.isZero(0.0) && f.angular_velocity.isZero(0.0))) continue;
    // docs/notation.md, "Scripted body motion": the origin translates, the axes
    // rotate about it, both velocities in world axes.
    f.wMf.translation() += dt * f.linear_velocity;
    f.wMf.linear() = rotation_from_theta_u(dt * f.angular_velocity) * f.wMf.linear();
    sync_to_bullet(i);
    moved = true;
  }
  // Every body is kinematic for now (scripted or static), so Bullet only needs
  // its bounding volumes refreshed for ray casts; dynamic bodies (the
  // manipulator) will step here with stepSimulation at physics_step_.
  if (moved) {
    update_dependents();
    bullet_->world.updateAabbs();
  }
  time_ += dt;
}

std::optional<RayHit> World::cast_ray(const Vector3& origin, const Vector3& direction, double max_distance) const {
  // Bullet's broadphase proposes the bodies along the ray; those with a
  // closed-form cast are intersected here and skipped by Bullet.
  struct Callback : btCollisionWorld::ClosestRayResultCallback {
    Callback(const btVector3& from, const btVector3& to) : ClosestRayResultCallback(from, to) {}
    bool needsCollision(btBroadphaseProxy* proxy) const override {
      if (!ClosestRayResultCallback::needsCollision(proxy)) return false;
      const int i = static_cast<const btCollisionObject*>(proxy->m_clientObject)->getUserIndex();
      if (i < 0 || !exact_ray_shape((*frames)[i].shape)) return true;
      const Frame& f = (*frames)[i];
      const auto h = exact_ray_cast(f.shape, f.wMf.inverse() * o, f.wMf.linear().transpose() * d);
      if (h && h->t <= max_distance && (!exact || h->t < exact->distance))
        exact = RayHit{h->t, f.wMf.linear() * h->normal};
      return false;
    }
    const std::vector<Frame>* frames = nullptr;
    Vector3 o, d;
    double max_distance = 0.0;
    mutable std::optional<RayHit> exact;
  };
  const Vector3 d = direction.normalized();
  const btVector3 from = to_bullet(origin);
  const btVector3 to = to_bullet(origin + max_distance * d);
  Callback hit(from, to);
  hit.frames = &frames_;
  hit.o = origin;
  hit.d = d;
  hit.max_distance = max_distance;
  bullet_->world.rayTest(from, to, hit);
  std::optional<RayHit> out = hit.exact;
  if (hit.hasHit() && (!out || hit.m_closestHitFraction * max_distance < out->distance)) {
    const btVector3& n = hit.m_hitNormalWorld;
    out = RayHit{hit.m_closestHitFraction * max_distance, Vector3(n.x(), n.y(), n.z())};
  }
  return out;
}

}  // namespace servosim::world
