#include "triangles.hpp"

#include <cmath>
#include <string>
#include <type_traits>
#include <variant>

#include "servosim/render/renderer.hpp"

namespace servosim::render {
namespace {

// Tessellation: a sphere's facets stray at most r (1 - cos(pi / 64)) ~ 1e-3 r
// from it; discs and cylinders have 128 sides (area short by 4e-4).
constexpr int kSphereStacks = 32;
constexpr int kSphereSlices = 64;
constexpr int kRoundSides = 128;

[[noreturn]] void bad_shape(const Object& object, const std::string& what) {
  throw RenderError("object id " + std::to_string(object.id) + ": " + what);
}

using Uv = Eigen::Vector2d;

// Writes triangles given in the object frame, moved to the camera frame.
class Emitter {
 public:
  Emitter(const Object& object, const Pose& cMo, std::vector<Vertex>& out) : object_(object), cMo_(cMo), out_(out) {}

  void triangle(const Vector3& a, const Vector3& b, const Vector3& c, const Vector3& na, const Vector3& nb,
                const Vector3& nc, const Uv& ta = Uv::Zero(), const Uv& tb = Uv::Zero(), const Uv& tc = Uv::Zero()) {
    vertex(a, na, ta);
    vertex(b, nb, tb);
    vertex(c, nc, tc);
  }
  void triangle(const Vector3& a, const Vector3& b, const Vector3& c, const Vector3& n) { triangle(a, b, c, n, n, n); }
  // Flat, its texture coordinates a function of the object-frame position.
  template <typename UvOf>
  void triangle(const Vector3& a, const Vector3& b, const Vector3& c, const Vector3& n, const UvOf& uv_of) {
    triangle(a, b, c, n, n, n, uv_of(a), uv_of(b), uv_of(c));
  }
  // Flat shaded, its normal from its corners; a degenerate one covers no pixel and is left out.
  void flat_triangle(const Vector3& a, const Vector3& b, const Vector3& c) {
    const Vector3 n = (b - a).cross(c - a);
    if (n.norm() > 0.0) triangle(a, b, c, n.normalized());
  }
  template <typename UvOf>
  void quad(const Vector3& a, const Vector3& b, const Vector3& c, const Vector3& d, const Vector3& n,
            const UvOf& uv_of) {
    triangle(a, b, c, n, uv_of);
    triangle(a, c, d, n, uv_of);
  }

 private:
  void vertex(const Vector3& p_o, const Vector3& n_o, const Uv& uv) {
    const Vector3 p = cMo_ * p_o;
    const Vector3 n = cMo_.linear() * n_o;
    Vertex v{};
    for (int k = 0; k < 3; ++k) {
      v.position[k] = static_cast<float>(p[k]);
      v.normal[k] = static_cast<float>(n[k]);
      v.colour[k] = static_cast<float>(object_.colour[k]);
    }
    v.uv[0] = static_cast<float>(uv.x());
    v.uv[1] = static_cast<float>(uv.y());
    v.id = object_.id;
    out_.push_back(v);
  }

  const Object& object_;
  const Pose& cMo_;
  std::vector<Vertex>& out_;
};

// Two unit vectors completing the unit n to a right-handed basis.
void plane_basis(const Vector3& n, Vector3& e1, Vector3& e2) {
  e1 = (std::abs(n.x()) < 0.9 ? Vector3::UnitX() : Vector3::UnitY()).cross(n).normalized();
  e2 = n.cross(e1);
}

// Metres one copy of the texture spans; `whole` when it spans the face.
double texture_span(const Object& object, double whole) {
  return object.texture != nullptr && object.texture->size > 0.0 ? object.texture->size : whole;
}

// Each face upright as seen from outside: up +z on the side faces, +y on the
// top and bottom, right = up x n; a copy centred on the face.
void emit(const Box& box, Emitter& out, const Object& object) {
  const Vector3 h = 0.5 * box.size;
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    for (const double s : {-1.0, 1.0}) {
      Vector3 n = Vector3::Zero(), eb = Vector3::Zero(), ec = Vector3::Zero();
      n[a] = s;
      eb[b] = h[b];
      ec[c] = h[c];
      const Vector3 centre = s * h[a] * Vector3::Unit(a);
      const Vector3 up = a == 2 ? Vector3::UnitY() : Vector3::UnitZ();
      const Vector3 right = up.cross(n);
      const double span_right = texture_span(object, right.cwiseAbs().dot(box.size));
      const double span_up = texture_span(object, up.cwiseAbs().dot(box.size));
      const auto uv_of = [&](const Vector3& p) {
        return Uv((p - centre).dot(right) / span_right + 0.5, 0.5 - (p - centre).dot(up) / span_up);
      };
      out.quad(centre - eb - ec, centre + eb - ec, centre + eb + ec, centre - eb + ec, n, uv_of);
    }
  }
}

void emit(const Sphere& sphere, Emitter& out) {
  const double pi = M_PI;
  auto unit = [&](int stack, int slice) {
    const double theta = pi * stack / kSphereStacks, phi = 2.0 * pi * slice / kSphereSlices;
    return Vector3(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
  };
  const double r = sphere.radius;
  for (int i = 0; i < kSphereStacks; ++i) {
    for (int j = 0; j < kSphereSlices; ++j) {
      const Vector3 a = unit(i, j), b = unit(i + 1, j), c = unit(i + 1, j + 1), d = unit(i, j + 1);
      // Equirectangular: u the longitude, v the colatitude.
      const Uv ta(double(j) / kSphereSlices, double(i) / kSphereStacks);
      const Uv tb(double(j) / kSphereSlices, double(i + 1) / kSphereStacks);
      const Uv tc(double(j + 1) / kSphereSlices, double(i + 1) / kSphereStacks);
      const Uv td(double(j + 1) / kSphereSlices, double(i) / kSphereStacks);
      if (i + 1 < kSphereStacks) out.triangle(r * a, r * b, r * c, a, b, c, ta, tb, tc);  // the other is degenerate at a pole
      if (i > 0) out.triangle(r * a, r * c, r * d, a, c, d, ta, tc, td);
    }
  }
}

void emit(const Cylinder& cylinder, Emitter& out) {
  const double r = cylinder.radius, h = 0.5 * cylinder.height;
  for (int j = 0; j < kRoundSides; ++j) {
    const double p0 = 2.0 * M_PI * j / kRoundSides, p1 = 2.0 * M_PI * (j + 1) / kRoundSides;
    const Vector3 n0(std::cos(p0), std::sin(p0), 0.0), n1(std::cos(p1), std::sin(p1), 0.0);
    const Vector3 lo0 = r * n0 - h * Vector3::UnitZ(), lo1 = r * n1 - h * Vector3::UnitZ();
    const Vector3 hi0 = r * n0 + h * Vector3::UnitZ(), hi1 = r * n1 + h * Vector3::UnitZ();
    // Wrapped around: u the angle, v from the top down; the caps show the image's inscribed disc.
    const double s0 = double(j) / kRoundSides, s1 = double(j + 1) / kRoundSides;
    out.triangle(lo0, lo1, hi1, n0, n1, n1, Uv(s0, 1.0), Uv(s1, 1.0), Uv(s1, 0.0));
    out.triangle(lo0, hi1, hi0, n0, n1, n0, Uv(s0, 1.0), Uv(s1, 0.0), Uv(s0, 0.0));
    const auto cap = [&](const Vector3& p) { return Uv(0.5 + p.x() / (2.0 * r), 0.5 - p.y() / (2.0 * r)); };
    out.triangle(-h * Vector3::UnitZ(), lo1, lo0, -Vector3::UnitZ(), cap);
    out.triangle(h * Vector3::UnitZ(), hi0, hi1, Vector3::UnitZ(), cap);
  }
}

// Columns along +x, rows down along -y: upright seen from +z; a copy centred on o.
void emit(const Plane& plane, Emitter& out, const Object& object) {
  const double s = plane.half_size;
  const double span = texture_span(object, 2.0 * s);
  const auto uv_of = [&](const Vector3& p) { return Uv(p.x() / span + 0.5, 0.5 - p.y() / span); };
  out.quad(Vector3(-s, -s, 0), Vector3(s, -s, 0), Vector3(s, s, 0), Vector3(-s, s, 0), Vector3::UnitZ(), uv_of);
}

void emit(const TriangleMesh& mesh, Emitter& out, const Object& object) {
  const std::size_t n = mesh.vertices.size();
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (const std::uint32_t i : mesh.triangles[t]) {
      if (i >= n)
        bad_shape(object, "mesh triangle " + std::to_string(t) + " names vertex " + std::to_string(i) + " of " +
                              std::to_string(n));
    }
    const auto& tri = mesh.triangles[t];
    out.flat_triangle(mesh.vertices[tri[0]], mesh.vertices[tri[1]], mesh.vertices[tri[2]]);
  }
}

void emit(const Disc& disc, Emitter& out, const Object& object) {
  if (!(disc.radius > 0.0) || !(disc.normal.norm() > 0.0))
    bad_shape(object, "a disc needs a positive radius and a non-zero normal");
  const Vector3 n = disc.normal.normalized();
  Vector3 e1, e2;
  plane_basis(n, e1, e2);
  for (int j = 0; j < kRoundSides; ++j) {
    const double p0 = 2.0 * M_PI * j / kRoundSides, p1 = 2.0 * M_PI * (j + 1) / kRoundSides;
    out.triangle(disc.centre, disc.centre + disc.radius * (std::cos(p0) * e1 + std::sin(p0) * e2),
                 disc.centre + disc.radius * (std::cos(p1) * e1 + std::sin(p1) * e2), n);
  }
}

// Ear clipping in the polygon's plane: any simple polygon, convex or not.
void emit(const Polygon& polygon, Emitter& out, const Object& object) {
  const auto& P = polygon.vertices;
  const std::size_t n = P.size();
  if (n < 3) bad_shape(object, "a polygon needs at least 3 vertices");
  Vector3 normal = Vector3::Zero();  // Newell's: twice the area vector, whatever the winding
  for (std::size_t i = 0; i < n; ++i) normal += P[i].cross(P[(i + 1) % n]);
  if (!(normal.norm() > 0.0)) bad_shape(object, "a polygon needs a non-zero area");
  normal.normalize();
  Vector3 e1, e2;
  plane_basis(normal, e1, e2);  // counter-clockwise about normal in (e1, e2)
  std::vector<Eigen::Vector2d> q(n);
  for (std::size_t i = 0; i < n; ++i) q[i] = Eigen::Vector2d(P[i].dot(e1), P[i].dot(e2));
  auto cross = [&](std::size_t a, std::size_t b, std::size_t c) {
    const Eigen::Vector2d ab = q[b] - q[a], bc = q[c] - q[b];
    return ab.x() * bc.y() - ab.y() * bc.x();
  };
  // Ear clipping needs a simple polygon: no two edges that are not neighbours may meet.
  auto side = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
    const Eigen::Vector2d ab = b - a, ap = p - a;
    return ab.x() * ap.y() - ab.y() * ap.x();
  };
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;
      const auto &a = q[i], &b = q[(i + 1) % n], &c = q[j], &d = q[(j + 1) % n];
      if (side(a, b, c) * side(a, b, d) <= 0.0 && side(c, d, a) * side(c, d, b) <= 0.0)
        bad_shape(object, "the polygon is not simple (edges " + std::to_string(i) + " and " + std::to_string(j) +
                              " meet): it cannot be filled");
    }
  }
  std::vector<std::size_t> ring(n);
  for (std::size_t i = 0; i < n; ++i) ring[i] = i;
  while (ring.size() >= 3) {
    bool clipped = false;
    for (std::size_t k = 0; k < ring.size() && !clipped; ++k) {
      const std::size_t a = ring[(k + ring.size() - 1) % ring.size()], b = ring[k], c = ring[(k + 1) % ring.size()];
      const double turn = cross(a, b, c);
      if (turn < 0.0) continue;  // reflex
      bool ear = true;
      for (const std::size_t p : ring) {
        if (p == a || p == b || p == c) continue;
        if (cross(a, b, p) >= 0.0 && cross(b, c, p) >= 0.0 && cross(c, a, p) >= 0.0) {
          ear = false;
          break;
        }
      }
      if (!ear) continue;
      if (turn > 0.0) out.triangle(P[a], P[b], P[c], normal);  // a straight corner adds no area
      ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(k));
      clipped = true;
    }
    if (!clipped) bad_shape(object, "the polygon could not be filled (nearly touching edges?)");
  }
}

}  // namespace

bool is_decal(const Geometry& geometry) {
  return std::holds_alternative<Disc>(geometry) || std::holds_alternative<Polygon>(geometry);
}

bool is_textured(const Object& object) {
  return object.texture != nullptr && !is_decal(object.geometry) &&
         !std::holds_alternative<TriangleMesh>(object.geometry);
}

TextureWrap texture_wrap(const Object& object) {
  if (std::holds_alternative<Sphere>(object.geometry) || std::holds_alternative<Cylinder>(object.geometry))
    return {true, false};
  const bool tiled = object.texture != nullptr && object.texture->size > 0.0;
  return {tiled, tiled};
}

void append_triangles(const Object& object, const Pose& cMo, std::vector<Vertex>& out) {
  if (is_textured(object)) {
    const Texture& t = *object.texture;
    if (t.width <= 0 || t.height <= 0 ||
        t.rgb.size() != static_cast<std::size_t>(t.width) * static_cast<std::size_t>(t.height) * 3)
      bad_shape(object, "its texture needs width x height x 3 bytes of RGB (" + std::to_string(t.width) + " x " +
                            std::to_string(t.height) + ", " + std::to_string(t.rgb.size()) + " bytes)");
    if (!(std::isfinite(t.size) && t.size >= 0.0)) bad_shape(object, "its texture's size must be finite and >= 0 m");
  }
  Emitter emitter(object, cMo, out);
  std::visit(
      [&](const auto& shape) {
        using T = std::decay_t<decltype(shape)>;
        if constexpr (std::is_same_v<T, Sphere> || std::is_same_v<T, Cylinder>)
          emit(shape, emitter);
        else
          emit(shape, emitter, object);
      },
      object.geometry);
}

}  // namespace servosim::render
