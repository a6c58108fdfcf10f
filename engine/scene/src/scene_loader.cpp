#include "servosim/scene/scene_loader.hpp"

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>
#include <system_error>

#include "echo.hpp"
#include "field_reader.hpp"
#include "scene_file.hpp"
#include "servosim/math/se3.hpp"
#include "servosim/scene/limits.hpp"
#include "servosim/scene/pose_spec.hpp"
#include "yaml_tree.hpp"

namespace servosim::scene {

namespace {

namespace fs = std::filesystem;
using detail::child_path;
using detail::describe;
using detail::fail;
using detail::format_bound;
using detail::kEchoPathChars;
using detail::printable;
using detail::echoed;
using detail::read_number_in;
using detail::read_positive_in;
using detail::read_vector3_in;
using detail::fail_expected;
using detail::index_path;
using detail::MapView;
using detail::read_bool;
using detail::read_integer;
using detail::read_list;
using detail::read_name;
using detail::read_file_name;
using detail::resolve_path;
using detail::read_number;
using detail::read_positive;
using detail::read_string;
using detail::read_vector3;
using detail::YamlEntry;
using detail::YamlNode;

std::string format_number(double value) {
  std::ostringstream os;
  os.precision(12);
  os << value;
  return os.str();
}

// Names in one namespace (bodies and cameras share the frame names).
class NameSet {
 public:
  explicit NameSet(std::string what) : what_(std::move(what)) {}
  void add(const std::string& name, const YamlNode& node, const std::string& path) {
    const auto [where, inserted] = seen_.emplace(name, node.mark);
    if (!inserted) fail(node.mark, path, "duplicate " + what_ + " name " + echoed(name) + " (first at " + where->second.str() + ")");
  }

 private:
  std::string what_;
  std::map<std::string, SourceMark> seen_;
};

// A reference by name to something already read: `names` in file order.
void require_known(const std::string& name, const std::vector<std::string>& names, const YamlNode& node,
                   const std::string& path, const std::string& what) {
  if (std::find(names.begin(), names.end(), name) != names.end()) return;
  const std::string hint = names.empty() ? "the scene has none" : detail::suggest_key(name, names);
  fail(node.mark, path, echoed(name) + " names no " + what + "; " + hint);
}

// "<robot>.<link>" for a robot of the scene: a link frame, whose link is
// checked against the URDF when the world is built (WorldModel).
bool names_robot_link(const std::string& name, const std::vector<Robot>& robots) {
  for (const Robot& r : robots)
    if (name.size() > r.name.size() + 1 && name.compare(0, r.name.size() + 1, r.name + ".") == 0) return true;
  return false;
}

// As require_known, also accepting a robot's link frame.
void require_frame(const std::string& name, const std::vector<std::string>& names, const std::vector<Robot>& robots,
                   const YamlNode& node, const std::string& path, const std::string& what) {
  if (names_robot_link(name, robots)) return;
  require_known(name, names, node, path, robots.empty() ? what : what + " or robot link '<robot>.<link>'");
}

// A length (> 0) and a point, within the range a scene may mean (limits.hpp).
double read_length(const YamlNode& node, const std::string& path) {
  return read_positive_in(node, path, 0.0, limits::kMaxLength, "m");
}
Vector3 read_point(const YamlNode& node, const std::string& path) {
  return read_vector3_in(node, path, limits::kMaxLength, "m");
}

// ---- poses ------------------------------------------------------------------

Pose read_pose(const YamlNode& node, const std::string& path) {
  std::vector<std::string> allowed{"translation"};
  for (const RotationKey& k : rotation_keys()) allowed.push_back(k.key);
  const MapView map(node, path, allowed);
  PoseSpec spec;
  if (const YamlNode* t = map.find("translation"))
    spec.translation = read_vector3_in(*t, map.path_of("translation"), limits::kMaxLength, "m");
  const YamlEntry* rotation = nullptr;
  for (const YamlEntry& entry : node.entries) {
    if (entry.key == "translation") continue;
    if (rotation != nullptr)
      fail(entry.key_mark, map.path_of(entry.key),
           "a pose takes at most one rotation key, and '" + rotation->key + "' is already given");
    rotation = &entry;
  }
  if (rotation != nullptr) {
    const RotationKey key = *find_rotation_key(rotation->key);  // MapView admitted only these
    spec.form = key.form;
    spec.unit = key.unit;
    const bool degrees = key.unit == AngleUnit::Degrees;
    spec.angles = read_vector3_in(rotation->value, map.path_of(rotation->key),
                                  degrees ? limits::kMaxAngleDeg : limits::kMaxAngleRad, degrees ? "deg" : "rad");
  }
  return pose_from_spec(spec);
}

// ---- world ------------------------------------------------------------------


Shape read_shape(const YamlNode& node, const std::string& path) {
  if (node.kind != YamlNode::Kind::Map) fail_expected(node, path, "a map {type: ...}");
  const YamlEntry* type_entry = node.find("type");
  if (type_entry == nullptr) fail(node.mark, child_path(path, "type"), "missing required key 'type'");
  const std::string type_path = child_path(path, "type");
  const std::string type = read_string(type_entry->value, type_path);
  Shape shape;
  if (type == "plane") {
    const MapView map(node, path, {"type", "normal", "offset"});
    shape.type = Shape::Type::Plane;
    const YamlNode& normal = map.require("normal");
    shape.normal = read_vector3(normal, map.path_of("normal"));
    if (std::abs(shape.normal.norm() - 1.0) > 1e-6)
      fail(normal.mark, map.path_of("normal"),
           "expected a unit vector, got one of norm " + format_number(shape.normal.norm()));
    if (const YamlNode* offset = map.find("offset"))
      shape.offset = read_number_in(*offset, map.path_of("offset"), -limits::kMaxLength, limits::kMaxLength, "m");
  } else if (type == "box") {
    const MapView map(node, path, {"type", "size"});
    shape.type = Shape::Type::Box;
    const YamlNode& size = map.require("size");
    shape.size = read_vector3(size, map.path_of("size"));
    for (std::size_t i = 0; i < 3; ++i)
      read_positive_in(size.items[i], index_path(map.path_of("size"), i), 0.0, limits::kMaxLength, "m");
  } else if (type == "sphere") {
    const MapView map(node, path, {"type", "radius"});
    shape.type = Shape::Type::Sphere;
    shape.radius = read_length(map.require("radius"), map.path_of("radius"));
  } else if (type == "cylinder") {
    const MapView map(node, path, {"type", "radius", "height"});
    shape.type = Shape::Type::Cylinder;
    shape.radius = read_length(map.require("radius"), map.path_of("radius"));
    shape.height = read_length(map.require("height"), map.path_of("height"));
  } else if (type == "mesh") {
    const MapView map(node, path, {"type", "file", "scale"});
    shape.type = Shape::Type::Mesh;
    const YamlNode& file = map.require("file");
    shape.mesh_file = read_file_name(file, map.path_of("file"), limits::kMaxMeshFileBytes, "mesh file");
    shape.mesh_mark = file.mark;
    if (const YamlNode* scale = map.find("scale"))
      shape.scale = read_positive_in(*scale, map.path_of("scale"), 0.0, limits::kMaxMeshScale, "");
  } else {
    fail_expected(type_entry->value, type_path, "one of 'plane', 'box', 'sphere', 'cylinder', 'mesh'");
  }
  return shape;
}

// An RGB colour, each component in [0, 1].
Vector3 read_colour(const YamlNode& node, const std::string& path) {
  const Vector3 colour = read_vector3(node, path);
  for (std::size_t i = 0; i < 3; ++i) read_number_in(node.items[i], index_path(path, i), 0.0, 1.0, "");
  return colour;
}

// colour, or a texture (an image file, checked here, decoded by the
// renderer) on a shape that takes one, and texture_size on a plane or a box.
void read_appearance(Body& body, const MapView& map) {
  const YamlEntry* colour = map.entry("colour");
  const YamlEntry* texture = map.entry("texture");
  const YamlEntry* size = map.entry("texture_size");
  if (colour != nullptr && texture != nullptr) {
    const YamlEntry* second = colour > texture ? colour : texture;  // later in file order
    fail(second->key_mark, map.path_of(second->key),
         "expected one of 'colour' or 'texture' (the image's pixels are the surface's colour), got both");
  }
  if (colour != nullptr) {
    if (body.shape.type == Shape::Type::None)
      fail(colour->key_mark, map.path_of("colour"), "a body with no shape is not drawn: it takes no 'colour'");
    body.colour = read_colour(colour->value, map.path_of("colour"));
  }
  if (texture != nullptr) {
    const Shape::Type type = body.shape.type;
    if (type == Shape::Type::None || type == Shape::Type::Mesh)
      fail(texture->key_mark, map.path_of("texture"),
           std::string("expected a texture on a plane, box, sphere or cylinder, got one on ") +
               (type == Shape::Type::None ? "a body with no shape" : "a mesh (meshes are drawn untextured)"));
    body.texture = read_file_name(texture->value, map.path_of("texture"), limits::kMaxTextureFileBytes,
                                  "texture file");
    body.texture_mark = texture->value.mark;
  }
  if (size != nullptr) {
    if (texture == nullptr)
      fail(size->key_mark, map.path_of("texture_size"), "'texture_size' needs a 'texture' on the same body");
    const Shape::Type type = body.shape.type;
    if (type != Shape::Type::Plane && type != Shape::Type::Box)
      fail(size->key_mark, map.path_of("texture_size"),
           "expected 'texture_size' on a plane or a box (a sphere's or a cylinder's texture is wrapped around it "
           "once)");
    body.texture_size = read_number_in(size->value, map.path_of("texture_size"), 0.0, limits::kMaxLength, "m");
  }
}

Body read_body(const YamlNode& node, const std::string& path) {
  const MapView map(node, path, {"name", "pose", "shape", "motion", "colour", "texture", "texture_size"});
  Body body;
  body.mark = node.mark;
  const YamlNode& name = map.require("name");
  body.name = read_name(name, map.path_of("name"));
  if (body.name == "world") fail(name.mark, map.path_of("name"), "'world' is reserved for the world frame");
  if (const YamlNode* pose = map.find("pose")) body.wMb = read_pose(*pose, map.path_of("pose"));
  if (const YamlNode* shape = map.find("shape")) body.shape = read_shape(*shape, map.path_of("shape"));
  if (const YamlNode* motion = map.find("motion")) {
    const MapView m(*motion, map.path_of("motion"), {"linear", "angular"});
    if (const YamlNode* v = m.find("linear"))
      body.linear_velocity = read_vector3_in(*v, m.path_of("linear"), limits::kMaxLinearSpeed, "m/s");
    if (const YamlNode* w = m.find("angular"))
      body.angular_velocity = read_vector3_in(*w, m.path_of("angular"), limits::kMaxAngularSpeed, "rad/s");
  }
  read_appearance(body, map);
  return body;
}

// ---- targets ----------------------------------------------------------------

void check_polygon(const YamlNode& list, const std::vector<Vector3>& vertices, const std::string& path) {
  const Eigen::Index n = static_cast<Eigen::Index>(vertices.size());
  Vector3 centroid = Vector3::Zero();
  for (const Vector3& v : vertices) centroid += v;
  centroid /= static_cast<double>(n);
  Eigen::MatrixXd centred(n, 3);
  double extent = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    centred.row(i) = (vertices[static_cast<std::size_t>(i)] - centroid).transpose();
    extent = std::max(extent, centred.row(i).norm());
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred, Eigen::ComputeFullV);
  const Vector3 sigma = svd.singularValues();
  if (!(sigma[1] > 1e-9 * sigma[0]))
    fail(list.mark, path, "expected vertices spanning a plane, got vertices that are all on one line");
  const Vector3 normal = svd.matrixV().col(2);
  const double tolerance = 1e-6 * extent;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double off = std::abs(centred.row(i).dot(normal.transpose()));
    if (off > tolerance)
      fail(list.items[static_cast<std::size_t>(i)].mark, index_path(path, static_cast<std::size_t>(i)),
           "expected coplanar vertices, this one is " + format_number(off) +
               " m off the plane of best fit (tolerance " + format_number(tolerance) + " m)");
  }
}

// ---- robots -------------------------------------------------------------------

// One value per joint, as `key` (rad or m) or `key`_deg (deg or m): into
// `out` in rad or m. Returns the entry read, null when neither is given.
const YamlEntry* read_joint_values(const MapView& map, const std::string& key, const std::string& what,
                                   std::vector<double>& out) {
  const YamlEntry* rad = map.entry(key);
  const YamlEntry* deg = map.entry(key + "_deg");
  if (rad != nullptr && deg != nullptr)
    fail(deg->key_mark, map.path_of(key + "_deg"), "expected one of '" + key + "' or '" + key + "_deg', got both");
  const YamlEntry* given = rad != nullptr ? rad : deg;
  if (given == nullptr) return nullptr;
  const std::string path = map.path_of(given->key);
  const auto& items = read_list(given->value, path, "a list of " + what + " (rad or m; _deg: deg or m)");
  for (std::size_t i = 0; i < items.size(); ++i) {
    const double bound = deg ? limits::kMaxAngleDeg : limits::kMaxAngleRad;
    const double v = read_number_in(items[i], index_path(path, i), -bound, bound, deg ? "deg" : "rad");
    out.push_back(deg ? v * M_PI / 180.0 : v);
  }
  return given;
}

Robot read_robot(const YamlNode& node, const std::string& path) {
  const MapView map(node, path,
                    {"name", "urdf", "base", "actuation", "q_initial", "q_initial_deg", "kinematic_model"});
  Robot robot;
  robot.mark = node.mark;
  const YamlNode& name = map.require("name");
  robot.name = read_name(name, map.path_of("name"));
  if (robot.name == "world") fail(name.mark, map.path_of("name"), "'world' is reserved for the world frame");
  const YamlNode& urdf = map.require("urdf");
  robot.urdf_file = read_file_name(urdf, map.path_of("urdf"), limits::kMaxUrdfFileBytes, "robot description (URDF)");
  robot.urdf_mark = urdf.mark;
  if (const YamlNode* base = map.find("base")) robot.wMb = read_pose(*base, map.path_of("base"));
  if (const YamlNode* actuation = map.find("actuation")) {
    const std::string text = read_string(*actuation, map.path_of("actuation"));
    if (text == "kinematic")
      robot.actuation = Robot::Actuation::Kinematic;
    else if (text == "dynamic")
      robot.actuation = Robot::Actuation::Dynamic;
    else
      fail_expected(*actuation, map.path_of("actuation"),
                    "'dynamic' (Bullet's joint velocity motors under gravity) or 'kinematic' (q <- q + q_dot dt)");
  }
  if (const YamlEntry* q = read_joint_values(map, "q_initial", "joint positions", robot.q_initial))
    robot.q_mark = q->value.mark;
  // The controller's model of the kinematics (the joint count is checked
  // against the URDF when the world is built).
  if (const YamlNode* km = map.find("kinematic_model")) {
    const std::string kpath = map.path_of("kinematic_model");
    const MapView k(*km, kpath, {"length_scale", "joint_offsets", "joint_offsets_deg"});
    robot.kinematic_mark = km->mark;
    if (const YamlNode* v = k.find("length_scale"))
      robot.length_scale = read_number_in(*v, k.path_of("length_scale"), 1e-3, 1e3, "");
    read_joint_values(k, "joint_offsets", "joint offsets, one per joint", robot.joint_offsets);
  }
  return robot;
}

Target read_target(const YamlNode& node, const std::string& path, const std::vector<std::string>& bodies,
                   const std::vector<Robot>& robots) {
  const MapView map(node, path, {"name", "body", "points", "segments", "polygon", "sphere", "appearance"});
  Target target;
  target.mark = node.mark;
  target.name = read_name(map.require("name"), map.path_of("name"));
  const YamlNode& body = map.require("body");
  target.body = read_name(body, map.path_of("body"));
  target.body_mark = body.mark;
  require_frame(target.body, bodies, robots, body, map.path_of("body"), "body");
  if (const YamlNode* appearance = map.find("appearance")) {
    const MapView a(*appearance, map.path_of("appearance"), {"colour", "dot_radius", "strip_width"});
    if (const YamlNode* v = a.find("colour")) target.appearance.colour = read_colour(*v, a.path_of("colour"));
    if (const YamlNode* v = a.find("dot_radius")) target.appearance.dot_radius = read_length(*v, a.path_of("dot_radius"));
    if (const YamlNode* v = a.find("strip_width"))
      target.appearance.strip_width = read_length(*v, a.path_of("strip_width"));
  }

  const YamlEntry* geometry = nullptr;
  for (const YamlEntry& entry : node.entries) {
    if (entry.key == "name" || entry.key == "body" || entry.key == "appearance") continue;
    if (geometry != nullptr)
      fail(entry.key_mark, map.path_of(entry.key),
           "a target takes exactly one geometry key, and '" + geometry->key + "' is already given");
    geometry = &entry;
  }
  if (geometry == nullptr)
    fail(node.mark, path, "missing the geometry: expected one of 'points', 'segments', 'polygon', 'sphere'");

  const YamlNode& value = geometry->value;
  const std::string gpath = map.path_of(geometry->key);
  if (geometry->key == "points") {
    target.kind = Target::Kind::Points;
    const auto& items = read_list(value, gpath, "a list of points [[x, y, z], ...]");
    if (items.empty()) fail_expected(value, gpath, "at least one point");
    for (std::size_t i = 0; i < items.size(); ++i) target.points.push_back(read_point(items[i], index_path(gpath, i)));
  } else if (geometry->key == "segments") {
    target.kind = Target::Kind::Segments;
    const auto& items = read_list(value, gpath, "a list of segments [[[x, y, z], [x, y, z]], ...]");
    if (items.empty()) fail(value.mark, gpath, "expected at least one segment, got an empty list");
    for (std::size_t i = 0; i < items.size(); ++i) {
      const std::string spath = index_path(gpath, i);
      const auto& ends = read_list(items[i], spath, "a segment [[x, y, z], [x, y, z]]");
      if (ends.size() != 2)
        fail(items[i].mark, spath, "expected a segment of 2 end points, got " + std::to_string(ends.size()));
      const Vector3 a = read_point(ends[0], index_path(spath, 0));
      const Vector3 b = read_point(ends[1], index_path(spath, 1));
      if (a == b) fail(items[i].mark, spath, "expected two distinct end points, got the same point twice");
      target.points.push_back(a);
      target.points.push_back(b);
    }
  } else if (geometry->key == "polygon") {
    target.kind = Target::Kind::Polygon;
    const auto& items = read_list(value, gpath, "a list of vertices [[x, y, z], ...]");
    if (items.size() < 3)
      fail(value.mark, gpath, "expected at least 3 vertices, got " + std::to_string(items.size()));
    for (std::size_t i = 0; i < items.size(); ++i) target.points.push_back(read_point(items[i], index_path(gpath, i)));
    check_polygon(value, target.points, gpath);
  } else {  // sphere
    target.kind = Target::Kind::Sphere;
    const MapView sphere(value, gpath, {"center", "radius"});
    target.points.push_back(read_point(sphere.require("center"), sphere.path_of("center")));
    target.radius = read_length(sphere.require("radius"), sphere.path_of("radius"));
  }
  return target;
}

// ---- cameras ----------------------------------------------------------------

constexpr long kMaxImageSide = 65536;

// `defaults` given: keys may be left out and take its values (model_intrinsics).
CameraIntrinsics read_intrinsics(const YamlNode& node, const std::string& path, const CameraIntrinsics* defaults) {
  const MapView map(node, path, {"fx", "fy", "cx", "cy", "width", "height", "distortion"});
  CameraIntrinsics k = defaults != nullptr ? *defaults : CameraIntrinsics{};
  const auto value = [&](const std::string& key) -> const YamlNode* {
    return defaults != nullptr ? map.find(key) : &map.require(key);
  };
  const auto focal = [&](const YamlNode& v, const std::string& key) {
    return read_positive_in(v, map.path_of(key), 0.0, limits::kMaxFocalPixels, "px");
  };
  const auto principal = [&](const YamlNode& v, const std::string& key) {
    return read_number_in(v, map.path_of(key), -limits::kMaxPrincipalPixels, limits::kMaxPrincipalPixels, "px");
  };
  if (const YamlNode* v = value("fx")) k.fx = focal(*v, "fx");
  if (const YamlNode* v = value("fy")) k.fy = focal(*v, "fy");
  if (const YamlNode* v = value("cx")) k.cx = principal(*v, "cx");
  if (const YamlNode* v = value("cy")) k.cy = principal(*v, "cy");
  if (const YamlNode* v = value("width")) k.width = static_cast<int>(read_integer(*v, map.path_of("width"), 1, kMaxImageSide));
  if (const YamlNode* v = value("height")) k.height = static_cast<int>(read_integer(*v, map.path_of("height"), 1, kMaxImageSide));
  if (const YamlNode* v = map.find("distortion")) {
    const std::string dpath = map.path_of("distortion");
    const std::string expected = "a list [k1, k2], [k1, k2, p1, p2] or [k1, k2, p1, p2, k3] (Brown's model, OpenCV's order)";
    const auto& items = read_list(*v, dpath, expected);
    if (items.size() != 2 && items.size() != 4 && items.size() != 5)
      fail(v->mark, dpath, "expected " + expected + ", got " + std::to_string(items.size()) + " numbers");
    k.distortion = {};  // the ones left out are 0
    for (std::size_t i = 0; i < items.size(); ++i)
      k.distortion[i] = read_number_in(items[i], index_path(dpath, i), -limits::kMaxDistortion,
                                       limits::kMaxDistortion, "");
  }
  return k;
}

// near and far (m), each optional, 0 < near < far.
void read_clip(Camera& camera, const MapView& map) {
  const YamlEntry* near = map.entry("near");
  const YamlEntry* far = map.entry("far");
  if (near != nullptr) camera.near = read_length(near->value, map.path_of("near"));
  if (far != nullptr) camera.far = read_length(far->value, map.path_of("far"));
  if (camera.near < camera.far) return;
  const YamlEntry& where = far != nullptr ? *far : *near;  // one was given: the defaults are in order
  fail(where.value.mark, map.path_of(where.key),
       "expected near < far, got near = " + format_number(camera.near) + " m and far = " + format_number(camera.far) +
           " m");
}

// A camera fixed to a body or carried by an earlier camera (e.g. a second
// camera on the controlled one): mount {body, pose: bMc}. Its pose follows
// from its carrier's, so it takes none of the free camera's pose keys.
void read_mount(Camera& camera, const MapView& map, std::size_t index, const std::vector<Body>& bodies,
                const std::vector<std::string>& body_names, const std::vector<Camera>& earlier,
                const std::vector<Robot>& robots) {
  const YamlEntry& mount_entry = *map.entry("mount");
  const std::string mpath = map.path_of("mount");
  // cameras[0] fixed: eye-to-hand, the robot carries what it observes.
  const YamlEntry* relative = map.entry("relative_to");
  camera.eye_to_hand = index == 0;
  if (index == 0 && relative == nullptr)
    fail(mount_entry.key_mark, mpath,
         "expected cameras[0], the camera the controller moves, to be free (initial and desired poses) or on a "
         "robot, or, fixed by a mount, to observe a frame a robot carries (eye-to-hand: 'relative_to: "
         "<robot>.<link>' with 'desired_cMo'); put other mounted cameras after it");
  for (const char* key : {"relative_to", "initial_cMo", "initial_wMc", "desired_cMo", "desired_wMc"}) {
    const YamlEntry* other = map.entry(key);
    if (other == nullptr) continue;
    const std::string k = key;
    if (index == 0 && k != "initial_wMc" && k != "desired_wMc") continue;
    fail(other->key_mark, map.path_of(key),
         index == 0 ? "a fixed cameras[0] takes the poses of what it observes, '" + k.substr(0, k.find('_')) +
                          "_cMo', not its own (wMc = wMb bMc)"
                    : "a mounted camera takes no '" + k + "': its pose is the mount's (wMc = wMb bMc)");
  }
  if (index == 0) {
    camera.relative_to = read_name(relative->value, map.path_of("relative_to"));
    if (!names_robot_link(camera.relative_to, robots))
      fail(relative->value.mark, map.path_of("relative_to"),
           "expected, for a fixed cameras[0] (eye-to-hand), a robot's link '<robot>.<link>' carrying what it "
           "observes, got " + echoed(camera.relative_to));
    camera.relative_mark = relative->value.mark;
    const YamlEntry* desired = map.entry("desired_cMo");
    if (desired == nullptr)
      fail(map.node().mark, map.path_of("desired_cMo"),
           "missing required pose: give 'desired_cMo', the desired pose of " + echoed(camera.relative_to) +
               " in the camera");
    camera.cMo_desired = read_pose(desired->value, map.path_of("desired_cMo"));
    camera.desired_mark = desired->value.mark;
    camera.initial_given = false;
    if (const YamlEntry* initial = map.entry("initial_cMo")) {
      camera.cMo_initial = read_pose(initial->value, map.path_of("initial_cMo"));
      camera.initial_mark = initial->value.mark;
      camera.initial_given = true;
    }
    for (const auto& [pose, entry] : {std::make_pair(&camera.cMo_desired, desired),
                                      std::make_pair(&camera.cMo_initial, map.entry("initial_cMo"))})
      if (entry != nullptr && !(pose->translation().z() > 0.0))
        fail(entry->value.mark, map.path_of(entry->key),
             "expected the origin of " + echoed(camera.relative_to) +
                 " in front of the camera (Z > 0 in the camera frame), got Z = " +
                 format_number(pose->translation().z()));
  }
  const MapView mount(mount_entry.value, mpath, {"body", "pose"});
  const YamlNode& body = mount.require("body");
  camera.mount = read_name(body, mount.path_of("body"));
  std::vector<std::string> carriers = body_names;
  for (const Camera& c : earlier) carriers.push_back(c.name);
  require_known(camera.mount, carriers, body, mount.path_of("body"), "body or earlier camera");
  camera.bMc = read_pose(mount.require("pose"), mount.path_of("pose"));
  for (const Camera& c : earlier)
    if (c.name == camera.mount) {
      camera.wMc_initial = c.wMc_initial * camera.bMc;
      camera.wMc_desired = c.wMc_desired * camera.bMc;
    }
  // On a body with a scripted motion the camera rides along (the world moves
  // it with its carrier): these are its poses at the start.
  for (const Body& b : bodies)
    if (b.name == camera.mount) camera.wMc_initial = camera.wMc_desired = b.wMb * camera.bMc;
}

// A camera on a robot's link: robot {name, link, pose: lMc}. Only the
// controlled camera, cameras[0], may be (eye-in-hand). Its desired pose is the
// scene's; its initial pose, if given, is the one the arm's q is solved for.
bool read_on_robot(Camera& camera, const MapView& map, std::size_t index, const std::vector<Robot>& robots) {
  const YamlEntry* entry = map.entry("robot");
  if (entry == nullptr) return false;
  const std::string rpath = map.path_of("robot");
  if (index != 0)
    fail(entry->key_mark, rpath,
         "expected the robot's camera to be cameras[0], the camera the controller moves (other cameras on a robot "
         "are not supported yet)");
  const MapView on(entry->value, rpath, {"name", "link", "pose", "model_pose"});
  const YamlNode& name = on.require("name");
  camera.robot = read_name(name, on.path_of("name"));
  std::vector<std::string> names;
  for (const Robot& r : robots) names.push_back(r.name);
  require_known(camera.robot, names, name, on.path_of("name"), "robot");
  // The link is checked against the URDF when the world is built.
  camera.robot_link = read_name(on.require("link"), on.path_of("link"));
  if (const YamlNode* pose = on.find("pose")) camera.bMc = read_pose(*pose, on.path_of("pose"));
  // The controller's hand-eye calibration: default the true pose.
  camera.model_bMc = camera.bMc;
  if (const YamlNode* pose = on.find("model_pose")) camera.model_bMc = read_pose(*pose, on.path_of("model_pose"));
  return true;
}

Camera read_camera(const YamlNode& node, const std::string& path, std::size_t index, const std::vector<Body>& bodies,
                   const std::vector<std::string>& body_names, const std::vector<Camera>& earlier,
                   const std::vector<Robot>& robots) {
  const MapView map(node, path,
                    {"name", "intrinsics", "model_intrinsics", "near", "far", "mount", "robot", "relative_to",
                     "initial_cMo", "initial_wMc", "desired_cMo", "desired_wMc"});
  Camera camera;
  camera.mark = node.mark;
  const YamlNode& name = map.require("name");
  camera.name = read_name(name, map.path_of("name"));
  if (camera.name == "world") fail(name.mark, map.path_of("name"), "'world' is reserved for the world frame");
  camera.intrinsics = read_intrinsics(map.require("intrinsics"), map.path_of("intrinsics"), nullptr);
  camera.model_intrinsics = camera.intrinsics;
  if (const YamlNode* model = map.find("model_intrinsics"))
    camera.model_intrinsics = read_intrinsics(*model, map.path_of("model_intrinsics"), &camera.intrinsics);
  read_clip(camera, map);
  if (map.find("mount") != nullptr) {
    if (const YamlEntry* robot = map.entry("robot"))
      fail(robot->key_mark, map.path_of("robot"), "expected one of 'mount' or 'robot', got both");
    read_mount(camera, map, index, bodies, body_names, earlier, robots);
    return camera;
  }
  const bool on_robot = read_on_robot(camera, map, index, robots);

  Pose wMo = Pose::Identity();
  std::string origin = "the world frame";
  if (const YamlNode* relative = map.find("relative_to")) {
    camera.relative_to = read_name(*relative, map.path_of("relative_to"));
    require_known(camera.relative_to, body_names, *relative, map.path_of("relative_to"), "body");
    for (const Body& body : bodies)
      if (body.name == camera.relative_to) wMo = body.wMb;
    origin = "body " + echoed(camera.relative_to);
  }

  for (const std::string which : {"initial", "desired"}) {
    const std::string cMo_key = which + "_cMo", wMc_key = which + "_wMc";
    const YamlEntry* cMo_entry = map.entry(cMo_key);
    const YamlEntry* wMc_entry = map.entry(wMc_key);
    if (cMo_entry != nullptr && wMc_entry != nullptr) {
      const YamlEntry* second = cMo_entry > wMc_entry ? cMo_entry : wMc_entry;  // later in file order
      fail(second->key_mark, map.path_of(second->key),
           "expected one of '" + cMo_key + "' or '" + wMc_key + "', got both");
    }
    if (cMo_entry == nullptr && wMc_entry == nullptr) {
      if (on_robot && which == std::string("initial")) {  // the arm's q_initial places it
        camera.initial_given = false;
        continue;
      }
      fail(node.mark, map.path_of(cMo_key),
           "missing required pose: give '" + cMo_key + "' or '" + wMc_key + "' (or a 'mount')");
    }
    const YamlEntry& entry = cMo_entry != nullptr ? *cMo_entry : *wMc_entry;
    (which == std::string("initial") ? camera.initial_mark : camera.desired_mark) = entry.value.mark;
    const std::string pose_path = map.path_of(entry.key);
    const Pose given = read_pose(entry.value, pose_path);
    Pose wMc;
    Pose cMo;
    if (cMo_entry != nullptr) {
      cMo = given;
      wMc = wMo * inverse(cMo);
    } else {
      wMc = given;
      cMo = inverse(wMc) * wMo;
    }
    // Without relative_to, a wMc pose says nothing about what the camera faces.
    const bool check = cMo_entry != nullptr || !camera.relative_to.empty();
    if (check && !(cMo.translation().z() > 0.0))
      fail(entry.value.mark, pose_path,
           "expected the origin of " + origin + " in front of the camera (Z > 0 in the camera frame), got Z = " +
               format_number(cMo.translation().z()));
    (which == std::string("initial") ? camera.wMc_initial : camera.wMc_desired) = wMc;
  }
  return camera;
}

// ---- plugins ----------------------------------------------------------------

// A scalar inside a re-emitted flow sequence, quoted where YAML would not
// read it back as the same plain scalar. The plugins' parser
// (servosim/sdk_params.hpp) takes an item up to its closing quote, with no
// escapes: the quote is one the item does not hold.
std::string flow_item(const YamlNode& item, const std::string& path) {
  const std::string& text = item.scalar;
  const bool special = text.empty() || text.find_first_of(",[]{}:#\"'\n\t&*!|>%@`") != std::string::npos ||
                       text.front() == ' ' || text.back() == ' ' || text.front() == '-' || text.front() == '?';
  const bool numeric_dash = text.size() > 1 && text.front() == '-' && detail::parse_number(item).has_value();
  if (item.plain && (!special || numeric_dash)) return text;
  if (text.find('"') == std::string::npos) return "\"" + text + "\"";
  if (text.find('\'') == std::string::npos) return "'" + text + "'";
  fail(item.mark, path, "expected a list item with at most one kind of quote (' or \"), got both");
}

std::vector<PluginParam> read_params(const YamlNode& node, const std::string& path) {
  if (node.kind != YamlNode::Kind::Map) fail_expected(node, path, "a map of plugin parameters");
  const std::string expected = "a scalar or a list of scalars";
  std::vector<PluginParam> params;
  for (const YamlEntry& entry : node.entries) {
    const std::string ppath = child_path(path, entry.key);
    PluginParam param;
    param.key = entry.key;
    param.key_mark = entry.key_mark;
    param.mark = entry.value.mark;
    const YamlNode& value = entry.value;
    if (value.kind == YamlNode::Kind::Scalar) {
      param.value = value.scalar;
    } else if (value.kind == YamlNode::Kind::Sequence) {
      param.is_list = true;
      param.value = "[";
      for (std::size_t i = 0; i < value.items.size(); ++i) {
        const YamlNode& item = value.items[i];
        if (item.kind != YamlNode::Kind::Scalar)
          fail_expected(item, index_path(ppath, i), "a scalar (params take lists of scalars only)");
        param.items.push_back(item.scalar);
        param.value += (i > 0 ? ", " : "") + flow_item(item, index_path(ppath, i));
      }
      param.value += "]";
    } else if (value.kind == YamlNode::Kind::Map) {
      fail(value.mark, ppath, "expected " + expected + ", got a map (nested maps in params are not supported yet)");
    } else {
      fail_expected(value, ppath, expected);
    }
    params.push_back(std::move(param));
  }
  return params;
}

// A frame of the scene's `frames:` section: {name, mount: {body, pose}}, its
// carrier a body, a camera or an earlier frame.
Frame read_frame(const YamlNode& node, const std::string& path, const std::vector<std::string>& carriers,
                 const std::vector<Robot>& robots) {
  const MapView map(node, path, {"name", "mount"});
  Frame frame;
  frame.mark = node.mark;
  frame.name = read_name(map.require("name"), map.path_of("name"));
  const MapView mount(map.require("mount"), map.path_of("mount"), {"body", "pose"});
  const YamlNode& body = mount.require("body");
  frame.mount = read_name(body, mount.path_of("body"));
  require_frame(frame.mount, carriers, robots, body, mount.path_of("body"), "body, camera or earlier frame");
  frame.mount_mark = body.mark;
  if (const YamlNode* pose = mount.find("pose")) frame.bMf = read_pose(*pose, mount.path_of("pose"));
  return frame;
}

// `camera` names a camera; `frame` any frame (camera, frame, body): exactly one.
Sensor read_sensor(const YamlNode& node, const std::string& path, const std::vector<std::string>& cameras,
                   const std::vector<std::string>& frames) {
  const MapView map(node, path, {"name", "plugin", "camera", "frame", "role", "desired", "invalid_rows", "params"});
  Sensor sensor;
  sensor.mark = node.mark;
  sensor.name = read_name(map.require("name"), map.path_of("name"));
  const YamlNode& plugin = map.require("plugin");
  sensor.plugin = read_name(plugin, map.path_of("plugin"));
  sensor.plugin_mark = plugin.mark;
  const YamlNode* camera = map.find("camera");
  const YamlNode* frame = map.find("frame");
  if (camera != nullptr && frame != nullptr)
    fail(map.entry("frame")->key_mark, map.path_of("frame"),
         "expected one of 'camera' (a camera) and 'frame' (any frame), got both");
  if (camera != nullptr) {
    sensor.frame = read_name(*camera, map.path_of("camera"));
    require_known(sensor.frame, cameras, *camera, map.path_of("camera"), "camera");
  } else if (frame != nullptr) {
    sensor.frame = read_name(*frame, map.path_of("frame"));
    require_known(sensor.frame, frames, *frame, map.path_of("frame"), "frame (camera, frame or body)");
  } else {
    map.require("camera");  // the usual case: its message names the key
  }
  if (const YamlNode* role = map.find("role")) {
    const std::string text = role->kind == YamlNode::Kind::Scalar ? role->scalar : "";
    if (text == "primary") sensor.role = Sensor::Role::Primary;
    else if (text == "secondary") sensor.role = Sensor::Role::Secondary;
    else fail_expected(*role, map.path_of("role"), "'primary' or 'secondary'");
  }
  if (const YamlNode* desired = map.find("desired")) {
    const std::string text = desired->kind == YamlNode::Kind::Scalar ? desired->scalar : "";
    if (text == "computed") sensor.desired = Sensor::Desired::Computed;
    else if (text == "learned") sensor.desired = Sensor::Desired::Learned;
    else fail_expected(*desired, map.path_of("desired"), "'computed' or 'learned'");
  }
  if (const YamlNode* invalid = map.find("invalid_rows")) {
    const std::string text = invalid->kind == YamlNode::Kind::Scalar ? invalid->scalar : "";
    if (text == "stop") sensor.invalid_rows = Sensor::InvalidRows::Stop;
    else if (text == "skip") sensor.invalid_rows = Sensor::InvalidRows::Skip;
    else fail_expected(*invalid, map.path_of("invalid_rows"), "'stop' or 'skip'");
  }
  if (const YamlNode* params = map.find("params")) sensor.params = read_params(*params, map.path_of("params"));
  return sensor;
}

Gain read_gain(const YamlNode& node, const std::string& path) {
  Gain gain;
  if (node.kind != YamlNode::Kind::Map) {
    if (!detail::parse_number(node)) fail_expected(node, path, "a number or a map {adaptive: {l0, linf, slope0, of}}");
    gain.constant = read_positive(node, path);
    return gain;
  }
  const MapView map(node, path, {"adaptive"});
  const YamlNode& adaptive = map.require("adaptive");
  const MapView a(adaptive, map.path_of("adaptive"), {"l0", "linf", "slope0", "of"});
  gain.adaptive = true;
  const YamlNode& l0 = a.require("l0");
  gain.l0 = read_positive(l0, a.path_of("l0"));
  gain.linf = read_positive(a.require("linf"), a.path_of("linf"));
  gain.slope0 = read_positive(a.require("slope0"), a.path_of("slope0"));
  if (const YamlNode* of = a.find("of")) {
    const std::string text = read_string(*of, a.path_of("of"));
    if (text == "velocity") gain.on_velocity = true;
    else if (text != "error")
      fail_expected(*of, a.path_of("of"),
                    "'error' (lambda of |s - s*|) or 'velocity' (lambda of |D (s - s*)|_inf, as ViSP's vpServo)");
  }
  if (!(gain.l0 > gain.linf))
    fail(l0.mark, a.path_of("l0"),
         "expected l0 = lambda(0) > linf = lambda(inf), got l0 = " + format_number(gain.l0) +
             " and linf = " + format_number(gain.linf));
  return gain;
}

// The largest gain times the control period, below kMaxGainTimesPeriod: the
// gain and the period may come from two files, the mark is the gain's.
void check_gain_against_period(const YamlNode& controller, const Gain& gain, const Timing& timing) {
  const YamlEntry* gain_entry = controller.find("gain");
  if (gain_entry == nullptr) return;
  const YamlNode* where = &gain_entry->value;
  std::string path = "controller.gain";
  std::string name = "lambda";
  if (gain.adaptive) {
    const YamlNode& adaptive = where->find("adaptive")->value;  // read_gain required both
    where = &adaptive.find("l0")->value;
    path += ".adaptive.l0";
    name = "l0 = lambda(0)";
  }
  const double lambda = gain.adaptive ? gain.l0 : gain.constant;
  const double product = lambda * timing.control_period;
  if (product < limits::kMaxGainTimesPeriod) return;
  fail(where->mark, path,
       "expected " + name + " * control_period < " + format_bound(limits::kMaxGainTimesPeriod) +
           " (beyond it the discrete loop e(k+1) = (1 - lambda dt) e(k) cannot converge, even with C L = I), got " +
           name + " = " + format_number(lambda) + " and control_period = " + format_number(timing.control_period) +
           " s (product " + format_number(product) + ")");
}

Controller read_controller(const YamlNode& node, const std::string& path) {
  const MapView map(node, path, {"plugin", "params", "gain"});
  Controller controller;
  controller.mark = node.mark;
  const YamlNode& plugin = map.require("plugin");
  controller.plugin = read_name(plugin, map.path_of("plugin"));
  controller.plugin_mark = plugin.mark;
  if (const YamlNode* params = map.find("params")) controller.params = read_params(*params, map.path_of("params"));
  controller.gain = read_gain(map.require("gain"), map.path_of("gain"));
  return controller;
}

// ---- timing, stop, output -----------------------------------------------------

Timing read_timing(const YamlNode& node, const std::string& path) {
  const MapView map(node, path, {"control_period", "physics_step"});
  Timing timing;
  const YamlNode* control = map.find("control_period");
  const YamlNode* physics = map.find("physics_step");
  if (control != nullptr)
    timing.control_period = read_positive_in(*control, map.path_of("control_period"), limits::kMinPeriod,
                                             limits::kMaxControlPeriod, "s");
  if (physics != nullptr)
    timing.physics_step = read_positive_in(*physics, map.path_of("physics_step"), limits::kMinPeriod,
                                           limits::kMaxControlPeriod, "s");
  const double ratio = timing.control_period / timing.physics_step;
  const double steps = std::round(ratio);
  if (!(steps >= 1.0) || std::abs(ratio - steps) > 1e-9 * ratio || steps > static_cast<double>(std::numeric_limits<long>::max())) {
    const YamlNode& where = physics != nullptr ? *physics : control != nullptr ? *control : node;
    const std::string key = physics != nullptr || control == nullptr ? "physics_step" : "control_period";
    fail(where.mark, map.path_of(key),
         "expected a physics_step that divides control_period, got physics_step = " +
             format_number(timing.physics_step) + " and control_period = " + format_number(timing.control_period) +
             " (ratio " + format_number(ratio) + ")");
  }
  return timing;
}

Stop read_stop(const YamlNode& node, const std::string& path) {
  const MapView map(node, path, {"error_norm", "max_iterations", "max_time", "at_convergence", "on_collision"});
  Stop stop;
  if (const YamlNode* v = map.find("at_convergence"))
    stop.at_convergence = read_bool(*v, map.path_of("at_convergence"));
  if (const YamlNode* v = map.find("on_collision")) stop.on_collision = read_bool(*v, map.path_of("on_collision"));
  if (const YamlNode* v = map.find("error_norm")) stop.error_norm = read_positive(*v, map.path_of("error_norm"));
  if (const YamlNode* v = map.find("max_iterations"))
    stop.max_iterations = read_integer(*v, map.path_of("max_iterations"), 1, limits::kMaxIterations);
  if (const YamlNode* v = map.find("max_time"))
    stop.max_time = read_positive_in(*v, map.path_of("max_time"), 0.0, limits::kMaxTime, "s");
  return stop;
}

Output read_output(const YamlNode& node, const std::string& path) {
  const MapView map(node, path, {"log", "plots"});
  Output output;
  if (const YamlNode* v = map.find("log")) output.log = read_bool(*v, map.path_of("log"));
  if (const YamlNode* v = map.find("plots")) output.plots = read_bool(*v, map.path_of("plots"));
  return output;
}

// ---- the whole scene ----------------------------------------------------------

// The scene's name also names its default output folder, out/<name>: it is
// one folder name, free text otherwise (plot titles).
std::string read_scene_name(const YamlNode& node) {
  const std::string name = read_string(node, "name");
  if (name.size() > static_cast<std::size_t>(limits::kMaxNameLength))
    fail_expected(node, "name", "a name of at most " + std::to_string(limits::kMaxNameLength) +
                                    " characters (this one has " + std::to_string(name.size()) + ")");
  if (name == "." || name == ".." || name.find_first_of("/\\") != std::string::npos)
    fail_expected(node, "name", "a name that can be a folder name (it names the default output folder out/<name>): "
                                "no '/' or '\\', not '.' or '..'");
  return name;
}

Scene build_scene(const YamlNode& root, const std::string& file) {
  const MapView map(root, "",
                    {"include", "name", "seed", "world", "robots", "targets", "cameras", "frames", "sensors",
                     "controller", "timing", "stop", "output", "plugin_path"});
  Scene scene;
  std::error_code ec;
  const fs::path absolute = fs::absolute(file, ec).lexically_normal();
  scene.file = absolute.string();
  scene.directory = absolute.parent_path().string();
  scene.name = absolute.stem().string();
  if (const YamlNode* name = map.find("name")) scene.name = read_scene_name(*name);
  if (const YamlNode* seed = map.find("seed"))
    scene.seed = static_cast<unsigned>(read_integer(*seed, "seed", 0, std::numeric_limits<unsigned>::max()));

  // Sections are read in the order of their references (bodies, targets and
  // cameras name bodies, sensors name cameras). A required section that is
  // missing is reported last, so that a mistake written in the file is
  // reported before the absence of something not written yet.
  NameSet frames("frame (body or camera)");
  std::vector<std::string> body_names;
  if (const YamlNode* world = map.find("world")) {
    const MapView w(*world, "world", {"bodies"});
    if (const YamlNode* bodies = w.find("bodies")) {
      const auto& items = read_list(*bodies, "world.bodies", "a list of bodies");
      for (std::size_t i = 0; i < items.size(); ++i) {
        const std::string path = index_path("world.bodies", i);
        scene.bodies.push_back(read_body(items[i], path));
        frames.add(scene.bodies.back().name, items[i].find("name")->value, child_path(path, "name"));
        body_names.push_back(scene.bodies.back().name);
      }
    }
  }

  if (const YamlNode* robots = map.find("robots")) {
    const auto& items = read_list(*robots, "robots", "a list of robots");
    for (std::size_t i = 0; i < items.size(); ++i) {
      const std::string path = index_path("robots", i);
      scene.robots.push_back(read_robot(items[i], path));
      frames.add(scene.robots.back().name, items[i].find("name")->value, child_path(path, "name"));
    }
  }

  if (const YamlNode* targets = map.find("targets")) {
    NameSet names("target");
    const auto& items = read_list(*targets, "targets", "a list of targets");
    for (std::size_t i = 0; i < items.size(); ++i) {
      const std::string path = index_path("targets", i);
      scene.targets.push_back(read_target(items[i], path, body_names, scene.robots));
      names.add(scene.targets.back().name, items[i].find("name")->value, child_path(path, "name"));
    }
  }

  std::vector<std::string> camera_names;
  if (const YamlNode* cameras = map.find("cameras")) {
    const auto& items = read_list(*cameras, "cameras", "a list of cameras");
    for (std::size_t i = 0; i < items.size(); ++i) {
      const std::string path = index_path("cameras", i);
      scene.cameras.push_back(read_camera(items[i], path, i, scene.bodies, body_names, scene.cameras, scene.robots));
      frames.add(scene.cameras.back().name, items[i].find("name")->value, child_path(path, "name"));
      camera_names.push_back(scene.cameras.back().name);
    }
  }

  std::vector<std::string> frame_names = body_names;  // what a sensor's `frame` may name
  frame_names.insert(frame_names.end(), camera_names.begin(), camera_names.end());
  if (const YamlNode* frames_node = map.find("frames")) {
    const auto& items = read_list(*frames_node, "frames", "a list of frames");
    for (std::size_t i = 0; i < items.size(); ++i) {
      const std::string path = index_path("frames", i);
      scene.frames.push_back(read_frame(items[i], path, frame_names, scene.robots));
      frames.add(scene.frames.back().name, items[i].find("name")->value, child_path(path, "name"));
      frame_names.push_back(scene.frames.back().name);
    }
  }

  if (const YamlNode* sensors = map.find("sensors")) {
    NameSet names("sensor");
    const auto& items = read_list(*sensors, "sensors", "a list of sensors");
    if (items.empty()) fail(sensors->mark, "sensors", "expected at least one sensor, got an empty list");
    for (std::size_t i = 0; i < items.size(); ++i) {
      const std::string path = index_path("sensors", i);
      scene.sensors.push_back(read_sensor(items[i], path, camera_names, frame_names));
      names.add(scene.sensors.back().name, items[i].find("name")->value, child_path(path, "name"));
    }
    const bool primary = std::any_of(scene.sensors.begin(), scene.sensors.end(),
                                     [](const Sensor& s) { return s.role == Sensor::Role::Primary; });
    if (!primary)
      fail(sensors->mark, "sensors",
           "expected at least one primary sensor (role: primary, the default), got secondary ones only: nothing to "
           "regulate");
  }

  if (const YamlNode* controller = map.find("controller")) scene.controller = read_controller(*controller, "controller");
  if (const YamlNode* timing = map.find("timing")) scene.timing = read_timing(*timing, "timing");
  if (const YamlNode* controller = map.find("controller"))
    check_gain_against_period(*controller, scene.controller.gain, scene.timing);
  if (const YamlNode* stop = map.find("stop")) scene.stop = read_stop(*stop, "stop");
  if (const YamlNode* output = map.find("output")) scene.output = read_output(*output, "output");

  if (const YamlNode* dirs = map.find("plugin_path")) {
    const auto& items = read_list(*dirs, "plugin_path", "a list of directories");
    for (std::size_t i = 0; i < items.size(); ++i) {
      const std::string path = index_path("plugin_path", i);
      const std::string written = read_string(items[i], path);
      if (const auto problem = detail::path_problem(written))
        fail(items[i].mark, path, "expected a directory name, got " + echoed(written) + ": " + *problem);
      const std::string dir = resolve_path(items[i], written);
      if (!fs::is_directory(dir, ec))
        fail(items[i].mark, path,
             "no directory " + echoed(written, kEchoPathChars) + " (looked for " + printable(dir, kEchoPathChars) + ")");
      scene.plugin_path.push_back(dir);
    }
  }

  for (const char* required : {"targets", "sensors", "controller"}) map.require(required);
  return scene;
}

}  // namespace

Scene load_scene_from_string(const std::string& yaml, const std::string& virtual_path) {
  detail::IncludeOrigins origins;
  const YamlNode root = detail::load_tree(yaml, virtual_path, &origins);
  try {
    return build_scene(root, virtual_path);
  } catch (const SceneError& e) {
    // A value from an included file: name the include entries that brought it.
    const auto found = origins.find(e.mark().file);
    if (!e.included_from().empty() || found == origins.end()) throw;
    throw SceneError(e.mark(), e.key(), e.detail(), found->second);
  }
}

Scene load_scene(const std::string& path) {
  const detail::FileRead read = detail::read_regular_file(path, limits::kMaxSceneFileBytes, "a scene file");
  if (!read.problem.empty())
    throw SceneError(SourceMark{path, 0, 0}, "", "cannot read the scene file: " + read.problem);
  return load_scene_from_string(read.contents, path);
}

}  // namespace servosim::scene
