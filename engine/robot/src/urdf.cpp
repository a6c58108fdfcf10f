#include "servosim/robot/urdf.hpp"

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "servosim/scene/files.hpp"
#include "servosim/scene/limits.hpp"

namespace servosim::robot {

namespace {

using scene::SceneError;
using scene::SourceMark;

// ---- the element-by-element check (TinyXML: lines and columns) -------------

class Checker {
 public:
  Checker(std::string file, std::vector<SourceMark> from) : file_(std::move(file)), from_(std::move(from)) {}

  // Everything urdfdom will be asked to read, and what servosim needs beyond
  // it; the links and joints in the file's order.
  void check(const TiXmlDocument& doc) {
    const TiXmlElement* robot = doc.RootElement();
    if (robot == nullptr) fail_at(1, 1, "", "expected a <robot> element, got an empty document");
    if (std::string(robot->Value()) != "robot")
      fail(robot, "", "expected the root element <robot>, got <" + std::string(robot->Value()) + ">");
    name_ = required(robot, "robot", "name");
    for (const TiXmlElement* e = robot->FirstChildElement("link"); e != nullptr; e = e->NextSiblingElement("link"))
      check_link(e);
    if (links_.empty()) fail(robot, "robot '" + name_ + "'", "expected at least one <link>");
    for (const TiXmlElement* e = robot->FirstChildElement("joint"); e != nullptr; e = e->NextSiblingElement("joint"))
      check_joint(e);
    check_tree(robot);
  }

  const std::string& name() const { return name_; }
  const std::vector<std::string>& links() const { return links_; }
  const std::vector<std::string>& joints() const { return joints_; }
  const std::map<std::string, std::string>& mesh_paths() const { return mesh_paths_; }

 private:
  [[noreturn]] void fail_at(int line, int column, const std::string& element, const std::string& detail) const {
    throw SceneError(SourceMark{file_, line, column}, element, detail, from_);
  }
  [[noreturn]] void fail(const TiXmlElement* e, const std::string& element, const std::string& detail) const {
    fail_at(e->Row(), e->Column(), element, detail);
  }

  std::string required(const TiXmlElement* e, const std::string& element, const char* attribute) const {
    const char* value = e->Attribute(attribute);
    if (value == nullptr || *value == '\0')
      fail(e, element, std::string("expected a '") + attribute + "' attribute on <" + e->Value() + ">");
    return value;
  }

  // `count` finite numbers separated by spaces.
  std::vector<double> numbers(const TiXmlElement* e, const std::string& element, const char* attribute, int count,
                              const char* fallback) const {
    const char* text = e->Attribute(attribute);
    if (text == nullptr) text = fallback;
    if (text == nullptr)
      fail(e, element, std::string("expected a '") + attribute + "' attribute on <" + e->Value() + ">");
    std::vector<double> out;
    const char* p = text;
    while (true) {
      while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r') ++p;
      if (*p == '\0') break;
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(p, &end);
      if (end == p || errno == ERANGE || !std::isfinite(v)) {
        out.clear();
        break;
      }
      out.push_back(v);
      p = end;
    }
    if (static_cast<int>(out.size()) != count)
      fail(e, element,
           std::string("expected ") + attribute + "=\"" + (count == 1 ? "a finite number" : std::to_string(count) +
                                                                                                 " finite numbers") +
               "\" on <" + e->Value() + ">, got '" + text + "'");
    return out;
  }

  double number(const TiXmlElement* e, const std::string& element, const char* attribute) const {
    return numbers(e, element, attribute, 1, nullptr)[0];
  }

  void check_origin(const TiXmlElement* parent, const std::string& element) const {
    const TiXmlElement* origin = parent->FirstChildElement("origin");
    if (origin == nullptr) return;
    numbers(origin, element, "xyz", 3, "0 0 0");
    numbers(origin, element, "rpy", 3, "0 0 0");
  }

  void check_geometry(const TiXmlElement* owner, const std::string& element, bool collision) {
    const TiXmlElement* geometry = owner->FirstChildElement("geometry");
    if (geometry == nullptr) fail(owner, element, std::string("expected a <geometry> in <") + owner->Value() + ">");
    const TiXmlElement* shape = geometry->FirstChildElement();
    if (shape == nullptr || shape->NextSiblingElement() != nullptr)
      fail(geometry, element, "expected exactly one of <box>, <cylinder>, <sphere>, <mesh> in <geometry>");
    const std::string kind = shape->Value();
    const auto positive = [&](const char* attribute, int count) {
      for (double v : numbers(shape, element, attribute, count, nullptr))
        if (!(v > 0.0))
          fail(shape, element,
               std::string("expected ") + attribute + " > 0 on <" + kind + ">, got '" + shape->Attribute(attribute) + "'");
    };
    if (kind == "box") {
      positive("size", 3);
    } else if (kind == "cylinder") {
      positive("radius", 1);
      positive("length", 1);
    } else if (kind == "sphere") {
      positive("radius", 1);
    } else if (kind == "mesh") {
      const std::string written = required(shape, element, "filename");
      if (written.rfind("package://", 0) == 0)
        fail(shape, element,
             "expected a mesh path relative to the URDF file, got '" + written +
                 "' (package:// names a ROS package, which servosim does not look up)");
      if (written.rfind("file://", 0) == 0) fail(shape, element, "expected a plain path, got '" + written + "'");
      if (const auto problem = scene::files::path_problem(written))
        fail(shape, element, "expected a file name, got '" + written + "': " + *problem);
      const std::filesystem::path resolved =
          std::filesystem::path(written).is_absolute() ? std::filesystem::path(written)
                                                       : std::filesystem::path(file_).parent_path() / written;
      if (shape->Attribute("scale") != nullptr) positive("scale", 3);
      if (collision) {
        const std::string path = resolved.lexically_normal().string();
        const scene::files::FileCheck c =
            scene::files::check_regular_file(path, scene::limits::kMaxMeshFileBytes, "a mesh file");
        if (!c.problem.empty()) fail(shape, element, "cannot use the mesh file '" + written + "': " + c.problem);
        mesh_paths_[written] = path;
      }
    } else {
      fail(shape, element, "expected <box>, <cylinder>, <sphere> or <mesh>, got <" + kind + ">");
    }
  }

  void check_link(const TiXmlElement* e) {
    const std::string name = required(e, "link", "name");
    const std::string element = "link '" + name + "'";
    if (!link_set_.insert(name).second) fail(e, element, "a second link named '" + name + "'");
    links_.push_back(name);
    link_rows_[name] = e;
    if (const TiXmlElement* inertial = e->FirstChildElement("inertial")) {
      check_origin(inertial, element);
      const TiXmlElement* mass = inertial->FirstChildElement("mass");
      if (mass == nullptr) fail(inertial, element, "expected a <mass value=\"...\"/> in <inertial>");
      const double m = number(mass, element, "value");
      if (!(m > 0.0)) fail(mass, element, std::string("expected a mass > 0 kg, got '") + mass->Attribute("value") + "'");
      massive_.insert(name);
      const TiXmlElement* inertia = inertial->FirstChildElement("inertia");
      if (inertia == nullptr) fail(inertial, element, "expected an <inertia ixx=... iyy=... izz=.../> in <inertial>");
      double I[6];
      const char* names[6] = {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"};
      for (int i = 0; i < 6; ++i) I[i] = number(inertia, element, names[i]);
      Eigen::Matrix3d M;
      M << I[0], I[1], I[2], I[1], I[3], I[4], I[2], I[4], I[5];
      const Eigen::Vector3d eig = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(M).eigenvalues();
      // A rigid body's principal moments are positive and obey the triangle
      // inequality (each at most the sum of the other two).
      const double tol = 1e-9 * std::max(1e-12, eig.cwiseAbs().maxCoeff());
      if (!(eig(0) > 0.0) || eig(2) > eig(0) + eig(1) + tol)
        fail(inertia, element,
             "expected the inertia of a rigid body (principal moments > 0, each at most the sum of the others), "
             "got principal moments " + std::to_string(eig(0)) + ", " + std::to_string(eig(1)) + ", " +
                 std::to_string(eig(2)) + " kg m^2");
    }
    for (const TiXmlElement* c = e->FirstChildElement("collision"); c != nullptr;
         c = c->NextSiblingElement("collision")) {
      check_origin(c, element);
      check_geometry(c, element, true);
    }
    for (const TiXmlElement* v = e->FirstChildElement("visual"); v != nullptr; v = v->NextSiblingElement("visual")) {
      check_origin(v, element);
      check_geometry(v, element, false);
    }
  }

  void check_joint(const TiXmlElement* e) {
    const std::string name = required(e, "joint", "name");
    const std::string element = "joint '" + name + "'";
    if (!joint_set_.insert(name).second) fail(e, element, "a second joint named '" + name + "'");
    joints_.push_back(name);
    const std::string type = required(e, element, "type");
    if (type == "floating" || type == "planar")
      fail(e, element,
           "expected type revolute, continuous, prismatic or fixed (an arm on a fixed base), got '" + type + "'");
    if (type != "revolute" && type != "continuous" && type != "prismatic" && type != "fixed")
      fail(e, element, "expected type revolute, continuous, prismatic or fixed, got '" + type + "'");
    const auto link_of = [&](const char* tag) {
      const TiXmlElement* x = e->FirstChildElement(tag);
      if (x == nullptr) fail(e, element, std::string("expected a <") + tag + " link=\"...\"/>");
      const std::string link = required(x, element, "link");
      if (link_set_.count(link) == 0) fail(x, element, std::string("the ") + tag + " link '" + link + "' is not a <link> of this robot");
      return link;
    };
    const std::string parent = link_of("parent");
    const std::string child = link_of("child");
    if (parent == child) fail(e, element, "expected a child link other than its parent, got '" + child + "' twice");
    if (const auto other = child_of_.find(child); other != child_of_.end())
      fail(e->FirstChildElement("child"), element,
           "link '" + child + "' is already the child of joint '" + other->second + "': a link has one parent joint");
    child_of_[child] = name;
    parent_of_[child] = parent;
    check_origin(e, element);
    const bool moving = type != "fixed";
    if (moving && massive_.count(child) == 0)
      fail(e, element,
           "its child link '" + child + "' has no <inertial> with a mass: a link a joint moves needs one (its "
           "dynamics are simulated)");
    if (const TiXmlElement* axis = e->FirstChildElement("axis"); axis != nullptr && moving) {
      const std::vector<double> a = numbers(axis, element, "xyz", 3, "1 0 0");
      if (!(std::hypot(a[0], a[1], a[2]) > 1e-9)) fail(axis, element, "expected a non-zero axis xyz");
    }
    const TiXmlElement* limit = e->FirstChildElement("limit");
    if (type == "revolute" || type == "prismatic") {
      if (limit == nullptr)
        fail(e, element, "expected a <limit lower=... upper=... effort=... velocity=.../> (a " + type +
                             " joint has position limits)");
      const double lower = number(limit, element, "lower");
      const double upper = number(limit, element, "upper");
      if (!(lower <= upper))
        fail(limit, element, "expected lower <= upper, got lower = " + std::to_string(lower) +
                                 " and upper = " + std::to_string(upper));
    }
    if (moving) {
      if (limit == nullptr) fail(e, element, "expected a <limit effort=... velocity=.../>");
      for (const char* attribute : {"effort", "velocity"})
        if (!(number(limit, element, attribute) > 0.0))
          fail(limit, element, std::string("expected ") + attribute + " > 0, got '" + limit->Attribute(attribute) + "'");
    }
  }

  void check_tree(const TiXmlElement* robot) const {
    std::vector<std::string> roots;
    for (const auto& l : links_)
      if (parent_of_.count(l) == 0) roots.push_back(l);
    if (roots.empty()) fail(robot, "robot '" + name_ + "'", "expected one root link, got none (the joints form a cycle)");
    if (roots.size() > 1)
      fail(link_rows_.at(roots[1]), "link '" + roots[1] + "'",
           "expected one root link, got '" + roots[0] + "' and '" + roots[1] + "' (connect them with a joint)");
    for (const auto& l : links_) {  // every link reaches the root
      std::string at = l;
      for (std::size_t steps = 0; parent_of_.count(at) != 0; ++steps) {
        if (steps > links_.size())
          fail(link_rows_.at(l), "link '" + l + "'", "its joints form a cycle: it never reaches the root link");
        at = parent_of_.at(at);
      }
    }
  }

  std::string file_;
  std::vector<SourceMark> from_;
  std::string name_;
  std::vector<std::string> links_, joints_;
  std::set<std::string> link_set_, joint_set_, massive_;
  std::map<std::string, const TiXmlElement*> link_rows_;
  std::map<std::string, std::string> child_of_;   // child link -> its joint
  std::map<std::string, std::string> parent_of_;  // child link -> parent link
  std::map<std::string, std::string> mesh_paths_;  // as written -> resolved
};

// ---- urdfdom's model -> RobotModel --------------------------------------------

Pose to_pose(const urdf::Pose& p) {
  Pose M = Pose::Identity();
  M.translation() = Vector3(p.position.x, p.position.y, p.position.z);
  M.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized().toRotationMatrix();
  return M;
}

Geometry to_geometry(const urdf::Collision& c, const std::map<std::string, std::string>& mesh_paths) {
  Geometry g;
  g.lMg = to_pose(c.origin);
  const urdf::Geometry* geometry = c.geometry.get();
  if (const auto* box = dynamic_cast<const urdf::Box*>(geometry)) {
    g.kind = Geometry::Kind::Box;
    g.size = Vector3(box->dim.x, box->dim.y, box->dim.z);
  } else if (const auto* cylinder = dynamic_cast<const urdf::Cylinder*>(geometry)) {
    g.kind = Geometry::Kind::Cylinder;
    g.radius = cylinder->radius;
    g.length = cylinder->length;
  } else if (const auto* sphere = dynamic_cast<const urdf::Sphere*>(geometry)) {
    g.kind = Geometry::Kind::Sphere;
    g.radius = sphere->radius;
  } else if (const auto* mesh = dynamic_cast<const urdf::Mesh*>(geometry)) {
    g.kind = Geometry::Kind::Mesh;
    g.mesh_file = mesh_paths.at(mesh->filename);
    g.mesh_scale = Vector3(mesh->scale.x, mesh->scale.y, mesh->scale.z);
  }
  return g;
}

JointType to_type(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE: return JointType::Revolute;
    case urdf::Joint::CONTINUOUS: return JointType::Continuous;
    case urdf::Joint::PRISMATIC: return JointType::Prismatic;
    default: return JointType::Fixed;
  }
}

}  // namespace

RobotModel parse_urdf(const std::string& xml, const std::string& file, const std::vector<SourceMark>& included_from) {
  TiXmlDocument doc;
  doc.Parse(xml.c_str(), nullptr, TIXML_ENCODING_UTF8);
  if (doc.Error()) {
    // TinyXML's own description is not shown: it is not ours, and often vague.
    throw SceneError(SourceMark{file, std::max(1, doc.ErrorRow()), std::max(1, doc.ErrorCol())}, "",
                     "XML syntax error: the robot description is not well-formed XML here (a tag not closed, an "
                     "attribute without quotes, a stray '<' or '&'?)",
                     included_from);
  }
  Checker checker(file, included_from);
  checker.check(doc);

  // urdfdom reports through console_bridge, on stderr: never to a user.
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  if (!model)
    throw SceneError(SourceMark{file, doc.RootElement()->Row(), doc.RootElement()->Column()},
                     "robot '" + checker.name() + "'",
                     "expected a robot description urdfdom can read; it refuses this one although every element "
                     "servosim checks is well formed (an element or attribute of a newer URDF?)",
                     included_from);

  std::map<std::string, int> link_index;
  std::vector<Link> links;
  for (const std::string& name : checker.links()) {
    link_index[name] = static_cast<int>(links.size());
    const urdf::LinkConstSharedPtr l = model->getLink(name);
    Link link;
    link.name = name;
    if (l->inertial) {
      link.inertial.mass = l->inertial->mass;
      link.inertial.lMi = to_pose(l->inertial->origin);
      const urdf::Inertial& i = *l->inertial;
      link.inertial.inertia << i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz;
    }
    for (const auto& c : l->collision_array)
      if (c && c->geometry) link.collisions.push_back(to_geometry(*c, checker.mesh_paths()));
    links.push_back(std::move(link));
  }
  std::vector<Joint> joints;
  for (const std::string& name : checker.joints()) {
    const urdf::JointConstSharedPtr j = model->getJoint(name);
    Joint joint;
    joint.name = name;
    joint.type = to_type(j->type);
    joint.parent_link = link_index.at(j->parent_link_name);
    joint.child_link = link_index.at(j->child_link_name);
    joint.pMj = to_pose(j->parent_to_joint_origin_transform);
    joint.axis = Vector3(j->axis.x, j->axis.y, j->axis.z);
    if (j->limits) {
      joint.limits.has_position_limits = joint.type == JointType::Revolute || joint.type == JointType::Prismatic;
      joint.limits.lower = j->limits->lower;
      joint.limits.upper = j->limits->upper;
      joint.limits.velocity = j->limits->velocity;
      joint.limits.effort = j->limits->effort;
    }
    joints.push_back(std::move(joint));
  }
  return RobotModel(checker.name(), std::move(links), std::move(joints));
}

RobotModel load_urdf(const std::string& path, const std::vector<SourceMark>& included_from) {
  const scene::files::FileRead read =
      scene::files::read_regular_file(path, scene::limits::kMaxUrdfFileBytes, "a robot description (URDF)");
  if (!read.problem.empty()) {
    if (!included_from.empty()) {
      std::vector<SourceMark> outer(included_from.begin() + 1, included_from.end());
      throw SceneError(included_from.front(), "", "cannot read the robot description '" + path + "': " + read.problem,
                       outer);
    }
    throw SceneError(SourceMark{path, 0, 0}, "", "cannot read the robot description: " + read.problem);
  }
  return parse_urdf(read.contents, path, included_from);
}

}  // namespace servosim::robot
