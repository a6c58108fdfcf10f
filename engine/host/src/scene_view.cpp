#include "servosim/host/scene_view.hpp"

#include <cmath>

#include "servosim/loader/param_validation.hpp"
#include "servosim/render/renderer.hpp"
#include "servosim/render/texture.hpp"
#include "servosim/world/world.hpp"

namespace servosim::host {

namespace {

// Triangles as the world keeps them (3 vertices each) as an indexed mesh.
render::TriangleMesh mesh_of(const std::vector<Vector3>& vertices, const Vector3& scale = Vector3::Ones()) {
  render::TriangleMesh m;
  for (const Vector3& v : vertices) m.vertices.push_back(scale.cwiseProduct(v));
  for (std::uint32_t i = 0; i + 2 < m.vertices.size(); i += 3) m.triangles.push_back({i, i + 1, i + 2});
  return m;
}

// The pose of the plane n . X = d of a body's frame: z along n, origin d n.
Pose plane_frame(const Vector3& normal, double offset) {
  const Vector3 z = normal.normalized();
  const Vector3 x = (std::abs(z.x()) < 0.9 ? Vector3::UnitX() : Vector3::UnitY()).cross(z).normalized();
  Pose M = Pose::Identity();
  M.linear().col(0) = x;
  M.linear().col(1) = z.cross(x);
  M.linear().col(2) = z;
  M.translation() = offset * z;
  return M;
}

const Vector3 kLinkColour(0.95, 0.55, 0.15);

// The number of marks (segmentation ids) a target has.
std::uint32_t mark_count(const scene::Target& t) {
  switch (t.kind) {
    case scene::Target::Kind::Points: return static_cast<std::uint32_t>(t.points.size());
    case scene::Target::Kind::Segments: return static_cast<std::uint32_t>(t.points.size() / 2);
    case scene::Target::Kind::Polygon:
    case scene::Target::Kind::Sphere: return 1;
  }
  return 1;
}

// A body's texture in Textures: its file at its size.
std::string texture_key(const scene::Body& b) { return b.texture + "#" + std::to_string(b.texture_size); }

// A sphere body that is exactly a sphere target on it (a ball that is the
// target): the target's mark is drawn in its place, else the body's own
// surface, drawn first, would hide it.
bool is_a_sphere_target(const scene::Body& b, const scene::Scene& scene) {
  if (b.shape.type != scene::Shape::Type::Sphere) return false;
  for (const scene::Target& t : scene.targets)
    if (t.kind == scene::Target::Kind::Sphere && t.body == b.name && t.points.front().norm() < 1e-9 &&
        std::abs(t.radius - b.shape.radius) < 1e-9)
      return true;
  return false;
}

}  // namespace

std::uint32_t target_segmentation_id(const world::World& world, const scene::Scene& scene, std::size_t target) {
  std::uint32_t id = static_cast<std::uint32_t>(world.frame_count()) + 1;
  for (std::size_t i = 0; i < target && i < scene.targets.size(); ++i) id += mark_count(scene.targets[i]);
  return id;
}

Textures load_textures(const scene::Scene& scene) {
  Textures textures;
  for (const scene::Body& b : scene.bodies) {
    if (b.texture.empty() || textures.count(texture_key(b)) != 0) continue;
    try {
      textures[texture_key(b)] = render::load_texture(b.texture, b.texture_size);
    } catch (const render::RenderError& e) {
      const std::string where = loader::format_mark(b.texture_mark);
      throw render::RenderError((where.empty() ? "" : where + ": ") + "body '" + b.name + "', key 'texture': " + e.what());
    }
  }
  return textures;
}

render::DrawList draw_list(const world::World& world, const scene::Scene& scene, Configuration at,
                           const Textures* textures) {
  using Type = scene::Shape::Type;
  const auto pose = [&](int f) -> const Pose& {
    return at == Configuration::Desired ? world.wMf_desired(f) : world.wMf(f);
  };
  render::DrawList list;
  list.background = Vector3(0.55, 0.65, 0.8);
  list.light.direction = Vector3(0.3, 0.2, -1.0);
  for (const scene::Body& b : scene.bodies) {
    const int f = world.frame_index(b.name);
    render::Object o;
    o.wMo = pose(f);
    o.colour = b.colour;
    o.id = static_cast<std::uint32_t>(f + 1);
    if (textures != nullptr && !b.texture.empty()) {
      const auto it = textures->find(texture_key(b));
      if (it != textures->end()) o.texture = it->second;
    }
    if (is_a_sphere_target(b, scene)) continue;
    switch (b.shape.type) {
      case Type::None: continue;
      case Type::Plane:
        o.geometry = render::Plane{};
        o.wMo = o.wMo * plane_frame(b.shape.normal, b.shape.offset);
        break;
      case Type::Box: o.geometry = render::Box{b.shape.size}; break;
      case Type::Sphere: o.geometry = render::Sphere{b.shape.radius}; break;
      case Type::Cylinder: o.geometry = render::Cylinder{b.shape.radius, b.shape.height}; break;
      case Type::Mesh: o.geometry = mesh_of(world.frame_spec(f).mesh->vertices); break;
    }
    list.objects.push_back(std::move(o));
  }
  // The robots' links, by their collision geometry (what the world collides and casts rays against).
  for (int r = 0; r < world.robot_count(); ++r) {
    const auto& spec = world.robot(r);
    for (std::size_t l = 0; l < spec.model->links().size(); ++l) {
      const int f = spec.first_link_frame + static_cast<int>(l);
      const auto& geometry = spec.model->links()[l].collisions;
      for (std::size_t k = 0; k < geometry.size(); ++k) {
        const robot::Geometry& g = geometry[k];
        render::Object& o = list.objects.emplace_back();
        o.wMo = pose(f) * g.lMg;
        o.colour = kLinkColour;
        o.id = static_cast<std::uint32_t>(f + 1);
        switch (g.kind) {
          case robot::Geometry::Kind::Box: o.geometry = render::Box{g.size}; break;
          case robot::Geometry::Kind::Cylinder: o.geometry = render::Cylinder{g.radius, g.length}; break;
          case robot::Geometry::Kind::Sphere: o.geometry = render::Sphere{g.radius}; break;
          case robot::Geometry::Kind::Mesh: o.geometry = mesh_of(spec.collision_meshes[l][k]->vertices); break;
        }
      }
    }
  }
  // The targets' marks, after the surfaces they are painted on.
  std::uint32_t id = target_segmentation_id(world, scene, 0);
  for (const scene::Target& t : scene.targets) {
    const int f = world.frame_index(t.body);
    const auto add = [&](const render::Geometry& g, std::uint32_t mark) {
      render::Object& o = list.objects.emplace_back();
      o.geometry = g;
      o.wMo = pose(f);
      o.colour = t.appearance.colour;
      o.id = id + mark;
    };
    const double dot_radius = t.appearance.dot_radius, strip_width = t.appearance.strip_width;
    // A point inside its body's box (the square's points on the plate's
    // mid-plane) is painted on both faces it lies between, each seen from its side.
    const scene::Body* body = scene.find_body(t.body);
    const double half = body != nullptr && body->shape.type == scene::Shape::Type::Box ? 0.5 * body->shape.size.z() : 0.0;
    switch (t.kind) {
      case scene::Target::Kind::Points:
        for (std::uint32_t i = 0; i < t.points.size(); ++i) {
          const Vector3& p = t.points[i];
          if (std::abs(p.z()) >= half) {
            add(render::Disc{p, Vector3::UnitZ(), dot_radius}, i);
            continue;
          }
          for (const double z : {-half, half})
            add(render::Disc{Vector3(p.x(), p.y(), z), Vector3::UnitZ(), dot_radius}, i);
        }
        break;
      case scene::Target::Kind::Polygon: {
        // Like a point, a polygon inside its body's box is painted on both faces.
        bool inside = half > 0.0;
        for (const Vector3& p : t.points) inside = inside && std::abs(p.z()) < half;
        if (!inside) {
          add(render::Polygon{t.points}, 0);
          break;
        }
        for (const double z : {-half, half}) {
          render::Polygon face{t.points};
          for (Vector3& p : face.vertices) p.z() = z;
          add(face, 0);
        }
        break;
      }
      case scene::Target::Kind::Sphere: {
        render::Object o;
        o.wMo = pose(f) * Eigen::Translation3d(t.points.front());
        o.colour = t.appearance.colour;
        o.id = id;
        o.geometry = render::Sphere{t.radius};
        list.objects.push_back(std::move(o));
        break;
      }
      case scene::Target::Kind::Segments:
        // A strip along each segment on the plane of the body's z axis (both
        // faces of a plate), as wide as the appearance says.
        for (std::uint32_t i = 0; 2 * i + 1 < t.points.size(); ++i) {
          const Vector3 a = t.points[2 * i], b = t.points[2 * i + 1];
          const Vector3 along = b - a;
          Vector3 across = Vector3::UnitZ().cross(along);
          if (!(across.norm() > 0.0)) continue;  // a segment along z shows no strip on that plane
          across *= 0.5 * strip_width / across.norm();
          const auto strip = [&](double z) {
            const Vector3 dz(0.0, 0.0, z);
            return render::Polygon{{a - across + dz, b - across + dz, b + across + dz, a + across + dz}};
          };
          if (std::abs(a.z()) >= half || std::abs(b.z()) >= half) {
            add(strip(0.0), i);
            continue;
          }
          for (const double z : {-half, half}) add(strip(z - 0.5 * (a.z() + b.z())), i);
        }
        break;
    }
    id += mark_count(t);
  }
  return list;
}

render::PinholeCamera pinhole(const scene::Camera& camera, const Pose& wMc) {
  render::PinholeCamera c;
  c.fx = camera.intrinsics.fx;
  c.fy = camera.intrinsics.fy;
  c.cx = camera.intrinsics.cx;
  c.cy = camera.intrinsics.cy;
  c.width = camera.intrinsics.width;
  c.height = camera.intrinsics.height;
  c.distortion = camera.intrinsics.distortion;
  c.near = camera.near;
  c.far = camera.far;
  c.wMc = wMc;
  return c;
}

}  // namespace servosim::host
