#include "servosim/world/world.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <btBulletCollisionCommon.h>
#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "bullet_convert.hpp"
#include "servosim/world/arm_multibody.hpp"
#include "servosim/math/se3.hpp"
#include "servosim/math/theta_u.hpp"

namespace servosim::world {

namespace {

using detail::to_bullet;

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

// The state of one frame; what does not change is in its WorldModel::FrameSpec.
struct World::Frame {
  const WorldModel::FrameSpec* spec = nullptr;
  Pose wMf = Pose::Identity();
  Pose wMf_desired = Pose::Identity();
  btCollisionObject* object = nullptr;  // owned by Bullet below, may be null
};

// A robot in the dynamic actuation: its multibody in the Bullet world, one
// velocity motor per joint (its impulse bounded by the URDF effort limit
// times the physics step) and the joints' position limits as constraints.
constexpr int kSolverIterations = 50;

struct DynamicArm {
  std::unique_ptr<ArmMultiBody> body;
  // Bullet gathers a multibody's constraints (the motors) by the simulation
  // islands of its link colliders: each moving link gets one, a small sphere
  // that neither rays nor contacts see (collision filter 0).
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::vector<std::unique_ptr<btMultiBodyJointMotor>> motors;  // q order
  std::vector<std::unique_ptr<btMultiBodyJointLimitConstraint>> limits;
};

struct World::Bullet {
  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher{&configuration};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  btMultiBodyDynamicsWorld world{&dispatcher, &broadphase, &solver, &configuration};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btTriangleMesh>> meshes;
  std::vector<std::unique_ptr<btRigidBody>> bodies;
  std::vector<DynamicArm> arms;  // per robot; empty body for a kinematic one

  ~Bullet() {
    for (auto& arm : arms) {
      for (auto& m : arm.motors) world.removeMultiBodyConstraint(m.get());
      for (auto& l : arm.limits) world.removeMultiBodyConstraint(l.get());
      for (auto& c : arm.colliders) world.removeCollisionObject(c.get());
      if (arm.body) world.removeMultiBody(&arm.body->body());
    }
    for (auto& body : bodies) world.removeRigidBody(body.get());
  }

  void add_arm(const WorldModel::RobotSpec& r, double physics_step) {
    DynamicArm arm;
    if (r.actuation == scene::Robot::Actuation::Dynamic) {
      arm.body = std::make_unique<ArmMultiBody>(*r.model, r.wMb);
      btMultiBody& mb = arm.body->body();
      mb.setLinearDamping(0.0);  // the URDF's masses and motors alone
      mb.setAngularDamping(0.0);
      mb.setHasSelfCollision(false);
      world.addMultiBody(&mb);
      static btSphereShape marker(0.01);  // stateless, shared
      for (int link = 0; link < mb.getNumLinks(); ++link) {
        auto collider = std::make_unique<btMultiBodyLinkCollider>(&mb, link);
        collider->setCollisionShape(&marker);
        collider->setWorldTransform(mb.getLink(link).m_cachedWorldTransform);
        collider->setActivationState(DISABLE_DEACTIVATION);  // a slow arm still moves
        world.addCollisionObject(collider.get(), 0, 0);
        mb.getLink(link).m_collider = collider.get();
        arm.colliders.push_back(std::move(collider));
      }
      for (int i = 0; i < r.model->dof(); ++i) {
        const robot::Joint& joint = r.model->actuated_joint(i);
        const int link = arm.body->bullet_link_of(i);
        arm.motors.push_back(
            std::make_unique<btMultiBodyJointMotor>(&mb, link, 0.0, joint.limits.effort * physics_step));
        world.addMultiBodyConstraint(arm.motors.back().get());
        if (joint.limits.has_position_limits) {
          arm.limits.push_back(
              std::make_unique<btMultiBodyJointLimitConstraint>(&mb, link, joint.limits.lower, joint.limits.upper));
          world.addMultiBodyConstraint(arm.limits.back().get());
        }
      }
      arm.body->set_positions(r.q_initial);
    }
    arms.push_back(std::move(arm));
  }

  btCollisionShape* make_shape(const WorldModel::FrameSpec& f) {
    using Type = scene::Shape::Type;
    const scene::Shape& shape = f.shape;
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
        s = mesh_shape(*f.mesh);
        break;
    }
    shapes.push_back(std::move(s));
    return shapes.back().get();
  }

  // The mesh's triangles, read once by the WorldModel; the tree is this world's.
  std::unique_ptr<btCollisionShape> mesh_shape(const MeshData& data) {
    auto mesh = std::make_unique<btTriangleMesh>();
    for (std::size_t i = 0; i + 2 < data.vertices.size(); i += 3)
      mesh->addTriangle(to_bullet(data.vertices[i]), to_bullet(data.vertices[i + 1]), to_bullet(data.vertices[i + 2]));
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

World::World(const scene::Scene& scene)
    : owned_model_(std::make_unique<const WorldModel>(scene)), model_(*owned_model_), bullet_(std::make_unique<Bullet>()) {
  build();
}

World::World(const WorldModel& model) : model_(model), bullet_(std::make_unique<Bullet>()) { build(); }

void World::build() {
  using Kind = WorldModel::FrameSpec::Kind;
  bullet_->world.setGravity(btVector3(0, 0, -9.81));
  // An arm's joint motors are coupled through its mass matrix: with Bullet's
  // default 10 solver iterations a slow motor near the goal stalls (tested:
  // tests/world/arm_motors_test.cpp); 50 track to 1e-6.
  bullet_->world.getSolverInfo().m_numIterations = kSolverIterations;
  static btEmptyShape empty_shape;  // stateless, shared by frame-only bodies
  for (const auto& spec : model_.frames()) {
    Frame f;
    f.spec = &spec;
    f.wMf = spec.wMf_initial;
    f.wMf_desired = spec.wMf_desired;
    if (spec.kind == Kind::Body) {
      btCollisionShape* shape = bullet_->make_shape(spec);
      f.object = bullet_->add_kinematic(shape ? shape : &empty_shape, f.wMf, shape != nullptr);
      f.object->setUserIndex(frame_count());  // its frame, for cast_ray
    } else if (spec.kind != Kind::World) {
      f.object = bullet_->add_kinematic(&empty_shape, f.wMf, false);
    }
    frames_.push_back(f);
  }
  for (const auto& r : model_.robots()) {
    q_.push_back(r.q_initial);
    bullet_->add_arm(r, model_.physics_step());
  }
  update_dependents();
  bullet_->world.updateAabbs();
}

const WorldModel::RobotSpec& World::robot(int index) const {
  return model_.robots().at(static_cast<std::size_t>(index));
}

const robot::VectorX& World::robot_q(int index) const { return q_.at(static_cast<std::size_t>(index)); }

void World::set_robot_q(int index, const robot::VectorX& q) {
  const WorldModel::RobotSpec& r = robot(index);
  if (q.size() != r.model->dof())
    throw std::logic_error("set_robot_q: " + std::to_string(q.size()) + " joint positions for robot '" + r.name +
                           "' of " + std::to_string(r.model->dof()));
  if (auto& arm = bullet_->arms[static_cast<std::size_t>(index)]; arm.body) arm.body->set_positions(q);
  move_links(index, q);
}

bool World::robot_is_dynamic(int index) const {
  return bullet_->arms.at(static_cast<std::size_t>(index)).body != nullptr;
}

void World::set_robot_velocity_targets(int index, const robot::VectorX& q_dot) {
  DynamicArm& arm = bullet_->arms.at(static_cast<std::size_t>(index));
  if (!arm.body) throw std::logic_error("set_robot_velocity_targets: robot '" + robot(index).name + "' is kinematic");
  for (std::size_t i = 0; i < arm.motors.size(); ++i) arm.motors[i]->setVelocityTarget(q_dot(static_cast<Eigen::Index>(i)));
}

robot::VectorX World::robot_q_dot(int index) const {
  const DynamicArm& arm = bullet_->arms.at(static_cast<std::size_t>(index));
  if (!arm.body) return robot::VectorX::Zero(robot(index).model->dof());
  return arm.body->velocities();
}

void World::move_links(int index, const robot::VectorX& q) {
  const WorldModel::RobotSpec& r = robot(index);
  q_[static_cast<std::size_t>(index)] = q;
  const std::vector<Pose> bMl = r.model->link_poses(q);
  for (std::size_t l = 0; l < bMl.size(); ++l) {
    const int i = r.first_link_frame + static_cast<int>(l);
    frames_[static_cast<std::size_t>(i)].wMf = frames_[static_cast<std::size_t>(i)].wMf_desired = r.wMb * bMl[l];
    sync_to_bullet(i);
  }
  update_dependents();
}

World::~World() = default;

int World::frame_index(const std::string& name) const { return model_.frame_index(name); }

const std::string& World::frame_name(int index) const { return frames_.at(index).spec->name; }
int World::frame_count() const { return static_cast<int>(frames_.size()); }

const Pose& World::wMf(int frame) const { return frames_.at(frame).wMf; }

const Pose& World::wMf_desired(int frame) const { return frames_.at(frame).wMf_desired; }

void World::set_camera_pose(int frame, const Pose& wMc) {
  Frame& f = frames_.at(frame);
  if (f.spec->kind != WorldModel::FrameSpec::Kind::Camera)
    throw std::logic_error("set_camera_pose: '" + f.spec->name + "' is not a camera");
  if (f.spec->carrier >= 0) throw std::logic_error("set_camera_pose: camera '" + f.spec->name + "' is mounted");
  f.wMf = wMc;
  sync_to_bullet(frame);
  update_dependents();
}

// Frames whose pose follows another's: mounted cameras and frames (carriers
// come first in frame order, so one pass suffices), desired poses kept
// relative to a body, and bodies, whose desired pose is their pose now.
void World::update_dependents() {
  for (int i = 0; i < frame_count(); ++i) {
    Frame& f = frames_[i];
    const WorldModel::FrameSpec& spec = *f.spec;
    if (spec.carrier >= 0) {
      const Frame& c = frames_[spec.carrier];
      f.wMf = c.wMf * spec.bMf;
      if (!spec.own_desired)
        f.wMf_desired = c.wMf_desired * spec.bMf;
      else if (spec.desired_relative_to >= 0)
        f.wMf_desired = frames_[spec.desired_relative_to].wMf * spec.oMf_desired;
      sync_to_bullet(i);
    } else if (spec.desired_relative_to >= 0) {
      f.wMf_desired = frames_[spec.desired_relative_to].wMf * spec.oMf_desired;
    } else if (spec.kind == WorldModel::FrameSpec::Kind::Body) {
      f.wMf_desired = f.wMf;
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
    const WorldModel::FrameSpec& spec = *f.spec;
    if (spec.kind != WorldModel::FrameSpec::Kind::Body ||
        (spec.linear_velocity.isZero(0.0) && spec.angular_velocity.isZero(0.0)))
      continue;
    // docs/notation.md, "Scripted body motion": the origin translates, the axes
    // rotate about it, both velocities in world axes.
    f.wMf.translation() += dt * spec.linear_velocity;
    f.wMf.linear() = rotation_from_theta_u(dt * spec.angular_velocity) * f.wMf.linear();
    sync_to_bullet(i);
    moved = true;
  }
  // Arms in the dynamic actuation: Bullet steps at the physics step, the
  // motors driving the joints toward their velocity targets under gravity;
  // their link frames then follow the joints Bullet reached. Every other body
  // is kinematic (scripted or static): Bullet only needs its bounding volumes
  // refreshed for ray casts.
  const auto& arms = bullet_->arms;
  if (std::any_of(arms.begin(), arms.end(), [](const DynamicArm& a) { return a.body != nullptr; })) {
    const double h = model_.physics_step();
    const long substeps = std::max(1L, std::lround(dt / h));
    for (long k = 0; k < substeps; ++k) bullet_->world.stepSimulation(h, 0, h);  // refreshes every AABB too
    for (std::size_t r = 0; r < arms.size(); ++r)
      if (arms[r].body) move_links(static_cast<int>(r), arms[r].body->positions());
    moved = false;  // move_links updated the dependents
  }
  if (moved) {
    update_dependents();
    bullet_->world.updateAabbs();
  }
  ++steps_;
  time_ = static_cast<double>(steps_) * dt;
}

std::optional<RayHit> World::cast_ray(const Vector3& origin, const Vector3& direction, double max_distance) const {
  // Bullet's broadphase proposes the bodies along the ray; those with a
  // closed-form cast are intersected here and skipped by Bullet.
  struct Callback : btCollisionWorld::ClosestRayResultCallback {
    Callback(const btVector3& from, const btVector3& to) : ClosestRayResultCallback(from, to) {}
    bool needsCollision(btBroadphaseProxy* proxy) const override {
      if (!ClosestRayResultCallback::needsCollision(proxy)) return false;
      const int i = static_cast<const btCollisionObject*>(proxy->m_clientObject)->getUserIndex();
      if (i < 0 || !exact_ray_shape((*frames)[i].spec->shape)) return true;
      const Frame& f = (*frames)[i];
      const auto h = exact_ray_cast(f.spec->shape, f.wMf.inverse() * o, f.wMf.linear().transpose() * d);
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
