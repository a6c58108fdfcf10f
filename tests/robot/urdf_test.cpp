// URDF errors in our words: each names the file, line and column, and the
// element, says what was expected, and nothing of urdfdom's, TinyXML's or
// console_bridge's own text reaches the message or the terminal.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "servosim/robot/urdf.hpp"

namespace servosim::robot {
namespace {

namespace fs = std::filesystem;

const char* const kInertial =
    R"(<inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>)";

// A two-link robot; `joint` is the joint element's body, `extra` more elements.
std::string robot_with(const std::string& joint_type, const std::string& joint_body, const std::string& extra = "") {
  return std::string("<robot name=\"r\">\n") +                              // line 1
         "  <link name=\"base\"/>\n" +                                       // line 2
         "  <link name=\"arm\">" + kInertial + "</link>\n" +                 // line 3
         "  <joint name=\"j\" type=\"" + joint_type + "\">\n" +              // line 4
         joint_body +                                                        // line 5...
         "  </joint>\n" + extra + "</robot>\n";
}

const std::string kGoodJoint =
    "    <parent link=\"base\"/><child link=\"arm\"/>\n"
    "    <limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"1\"/>\n";

std::string error_of(const std::string& xml) {
  try {
    parse_urdf(xml, "robots/r.urdf");
  } catch (const scene::SceneError& e) {
    return e.what();
  }
  return "";
}

struct ErrorCase {
  const char* name;
  std::string xml;
  const char* location;  // "robots/r.urdf:L:C: element: "
  const char* expect;    // in the detail
};

class UrdfError : public ::testing::TestWithParam<ErrorCase> {};

TEST_P(UrdfError, NamesFileLineElementAndExpectation) {
  const ErrorCase& c = GetParam();
  ::testing::internal::CaptureStderr();
  const std::string what = error_of(c.xml);
  const std::string printed = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(what.rfind(c.location, 0), 0u) << what;
  EXPECT_NE(what.find(c.expect), std::string::npos) << what;
  EXPECT_EQ(printed, "") << "a library printed on the terminal";
  for (const char* library : {"TiXml", "TinyXML", "Error reading", "urdfdom", "console_bridge", "Failed to",
                              "std::", "Error document empty"})
    EXPECT_EQ(what.find(library), std::string::npos) << what;
}

INSTANTIATE_TEST_SUITE_P(
    Elements, UrdfError,
    ::testing::Values(
        ErrorCase{"XmlSyntax", "<robot name=\"r\">\n  <link name=\"base\">\n</robot>\n", "robots/r.urdf:",
                  "XML syntax error"},
        ErrorCase{"NotARobot", "<model name=\"r\"/>\n", "robots/r.urdf:1:1: ", "expected the root element <robot>"},
        ErrorCase{"Floating", robot_with("floating", kGoodJoint), "robots/r.urdf:4:3: joint 'j': ",
                  "an arm on a fixed base), got 'floating'"},
        ErrorCase{"UnknownType", robot_with("hinge", kGoodJoint), "robots/r.urdf:4:3: joint 'j': ",
                  "expected type revolute, continuous, prismatic or fixed, got 'hinge'"},
        ErrorCase{"UnknownParent",
                  robot_with("revolute", "    <parent link=\"bsae\"/><child link=\"arm\"/>\n"
                                         "    <limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"1\"/>\n"),
                  "robots/r.urdf:5:5: joint 'j': ", "the parent link 'bsae' is not a <link> of this robot"},
        ErrorCase{"NoLimit", robot_with("revolute", "    <parent link=\"base\"/><child link=\"arm\"/>\n"),
                  "robots/r.urdf:4:3: joint 'j': ", "expected a <limit lower=... upper=... effort=... velocity=.../>"},
        ErrorCase{"LowerAboveUpper",
                  robot_with("revolute", "    <parent link=\"base\"/><child link=\"arm\"/>\n"
                                         "    <limit lower=\"1\" upper=\"-1\" effort=\"10\" velocity=\"1\"/>\n"),
                  "robots/r.urdf:6:5: joint 'j': ", "expected lower <= upper"},
        ErrorCase{"NoVelocity",
                  robot_with("continuous", "    <parent link=\"base\"/><child link=\"arm\"/>\n"
                                           "    <limit effort=\"10\"/>\n"),
                  "robots/r.urdf:6:5: joint 'j': ", "expected a 'velocity' attribute on <limit>"},
        ErrorCase{"ZeroAxis", robot_with("revolute", kGoodJoint + "    <axis xyz=\"0 0 0\"/>\n"),
                  "robots/r.urdf:7:5: joint 'j': ", "expected a non-zero axis xyz"},
        ErrorCase{"BadNumber",
                  robot_with("revolute", kGoodJoint + "    <origin xyz=\"0 0 0.1cm\"/>\n"),
                  "robots/r.urdf:7:5: joint 'j': ", "expected xyz=\"3 finite numbers\" on <origin>, got '0 0 0.1cm'"},
        ErrorCase{"MovingLinkWithoutMass",
                  "<robot name=\"r\">\n  <link name=\"base\"/>\n  <link name=\"arm\"/>\n"
                  "  <joint name=\"j\" type=\"continuous\"><parent link=\"base\"/><child link=\"arm\"/>"
                  "<limit effort=\"1\" velocity=\"1\"/></joint>\n</robot>\n",
                  "robots/r.urdf:4:3: joint 'j': ", "its child link 'arm' has no <inertial> with a mass"},
        ErrorCase{"NegativeMass",
                  "<robot name=\"r\">\n  <link name=\"base\">\n    <inertial><mass value=\"-2\"/></inertial>\n"
                  "  </link>\n</robot>\n",
                  "robots/r.urdf:3:15: link 'base': ", "expected a mass > 0 kg, got '-2'"},
        ErrorCase{"ImpossibleInertia",
                  "<robot name=\"r\">\n  <link name=\"base\">\n    <inertial><mass value=\"2\"/>\n"
                  "      <inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"5\"/></inertial>\n"
                  "  </link>\n</robot>\n",
                  "robots/r.urdf:4:7: link 'base': ", "expected the inertia of a rigid body"},
        ErrorCase{"DuplicateLink",
                  "<robot name=\"r\">\n  <link name=\"base\"/>\n  <link name=\"base\"/>\n</robot>\n",
                  "robots/r.urdf:3:3: link 'base': ", "a second link named 'base'"},
        ErrorCase{"TwoRoots", std::string("<robot name=\"r\">\n  <link name=\"a\"/>\n  <link name=\"b\"/>\n</robot>\n"),
                  "robots/r.urdf:3:3: link 'b': ", "expected one root link, got 'a' and 'b'"},
        ErrorCase{"TwoParents",
                  robot_with("revolute", kGoodJoint,
                             "  <joint name=\"k\" type=\"fixed\"><parent link=\"base\"/><child link=\"arm\"/></joint>\n"),
                  "robots/r.urdf:8:", "link 'arm' is already the child of joint 'j'"},
        ErrorCase{"PackageMesh",
                  "<robot name=\"r\">\n  <link name=\"base\">\n    <collision><geometry>\n"
                  "      <mesh filename=\"package://arm/meshes/base.stl\"/>\n"
                  "    </geometry></collision>\n  </link>\n</robot>\n",
                  "robots/r.urdf:4:7: link 'base': ", "package:// names a ROS package"},
        ErrorCase{"MissingMesh",
                  "<robot name=\"r\">\n  <link name=\"base\">\n    <collision><geometry>\n"
                  "      <mesh filename=\"meshes/no_such.stl\"/>\n"
                  "    </geometry></collision>\n  </link>\n</robot>\n",
                  "robots/r.urdf:4:7: link 'base': ", "cannot use the mesh file 'meshes/no_such.stl': no such file"},
        ErrorCase{"TwoShapes",
                  "<robot name=\"r\">\n  <link name=\"base\">\n    <collision><geometry>\n"
                  "      <box size=\"1 1 1\"/><sphere radius=\"1\"/>\n"
                  "    </geometry></collision>\n  </link>\n</robot>\n",
                  "robots/r.urdf:3:16: link 'base': ", "expected exactly one of <box>, <cylinder>, <sphere>, <mesh>"},
        ErrorCase{"FlatBox",
                  "<robot name=\"r\">\n  <link name=\"base\">\n    <visual><geometry><box size=\"1 0 1\"/></geometry>"
                  "</visual>\n  </link>\n</robot>\n",
                  "robots/r.urdf:3:23: link 'base': ", "expected size > 0 on <box>, got '1 0 1'"}),
    [](const ::testing::TestParamInfo<ErrorCase>& param_info) { return std::string(param_info.param.name); });

TEST(UrdfFile, AFileThatCannotBeReadIsSaidSoAtTheSceneEntry) {
  const fs::path dir = fs::path(testing::TempDir()) / ("servosim_urdf_" + std::to_string(::getpid()));
  fs::create_directories(dir / "a_directory.urdf");
  const scene::SourceMark entry{"scenes/arm.yaml", 7, 11};
  for (const auto& [path, expect] : {std::pair{dir / "missing.urdf", "no such file"},
                                     std::pair{dir / "a_directory.urdf", "it is a directory"}}) {
    try {
      load_urdf(path.string(), {entry});
      ADD_FAILURE() << "loaded " << path;
    } catch (const scene::SceneError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind("scenes/arm.yaml:7:11: cannot read the robot description '" + path.string() + "': ", 0), 0u)
          << what;
      EXPECT_NE(what.find(expect), std::string::npos) << what;
    }
  }
  // An error inside the file is marked there, and says which scene entry led to it.
  std::ofstream(dir / "bad.urdf") << "<robot name=\"r\">\n  <link name=\"a\"/>\n  <link name=\"a\"/>\n</robot>\n";
  try {
    load_urdf((dir / "bad.urdf").string(), {entry});
    ADD_FAILURE() << "loaded bad.urdf";
  } catch (const scene::SceneError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "bad.urdf").string() +
                                         ":3:3: link 'a': a second link named 'a'\n  included from scenes/arm.yaml:7:11");
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace servosim::robot
