// What the renderer needs from a scene (docs/scene-format.md): the cameras'
// lens distortion and near / far planes, the bodies' colour and texture, the
// targets' appearance; their defaults, good values and every refusal with its
// mark, key path and expectation.
#include "servosim/scene/scene_loader.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "scene_test_util.hpp"

namespace servosim::scene {
namespace {

using testing::load_error;
using testing::position_of;
using testing::TempDir;

// The smallest valid scene with a shaped body; each case edits one line of it.
const char* const kBase = R"(world:
  bodies:
    - name: target
      shape: {type: box, size: [0.3, 0.3, 0.01]}
targets:
  - name: square
    body: target
    points: [[0, 0, 0]]
cameras:
  - name: camera
    intrinsics: {fx: 800, fy: 800, cx: 320, cy: 240, width: 640, height: 480}
    relative_to: target
    initial_cMo: {translation: [0, 0, 1]}
    desired_cMo: {translation: [0, 0, 0.5]}
sensors:
  - name: points
    plugin: camera_points
    camera: camera
controller:
  plugin: regulator
  gain: 0.5
)";

Scene load(const std::string& text) { return load_scene_from_string(text, "scenes/good.yaml"); }

std::string edit(const std::string& from, const std::string& to) {
  std::string text = kBase;
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' not in the base scene";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

const std::string kIntrinsics = "height: 480}";
const std::string kBody = "size: [0.3, 0.3, 0.01]}\n";
const std::string kTarget = "points: [[0, 0, 0]]\n";
const std::string kCamera = "    relative_to: target\n";

TEST(SceneAppearance, DefaultsAreNoDistortionTheClipPlanesAndTheDocumentedColours) {
  const Scene s = load_scene_from_string(kBase, "scenes/base.yaml");
  const Camera& c = s.cameras[0];
  for (const double k : c.intrinsics.distortion) EXPECT_EQ(k, 0.0);
  for (const double k : c.model_intrinsics.distortion) EXPECT_EQ(k, 0.0);
  EXPECT_EQ(c.near, 0.01);
  EXPECT_EQ(c.far, 100.0);
  EXPECT_EQ(s.bodies[0].colour, Vector3(0.75, 0.75, 0.72));
  EXPECT_TRUE(s.bodies[0].texture.empty());
  EXPECT_EQ(s.bodies[0].texture_size, 0.0);
  EXPECT_EQ(s.targets[0].appearance.colour, Vector3::Constant(0.05));
  EXPECT_EQ(s.targets[0].appearance.dot_radius, 0.01);
  EXPECT_EQ(s.targets[0].appearance.strip_width, 0.01);
}

TEST(SceneAppearance, DistortionTakesTwoFourOrFiveNumbersTheRestZero) {
  const struct {
    std::string list;
    std::array<double, 5> expected;
  } cases[] = {
      {"[-0.2, 0.05]", {-0.2, 0.05, 0, 0, 0}},
      {"[-0.2, 0.05, 1e-3, -5e-4]", {-0.2, 0.05, 1e-3, -5e-4, 0}},
      {"[-0.2, 0.05, 1e-3, -5e-4, 0.01]", {-0.2, 0.05, 1e-3, -5e-4, 0.01}},
  };
  for (const auto& c : cases) {
    const Scene s = load(edit(kIntrinsics, "height: 480, distortion: " + c.list + "}"));
    EXPECT_EQ(s.cameras[0].intrinsics.distortion, c.expected) << c.list;
    // model_intrinsics absent: the same, distortion included.
    EXPECT_EQ(s.cameras[0].model_intrinsics.distortion, c.expected) << c.list;
  }
}

TEST(SceneAppearance, ModelIntrinsicsTakeTheirOwnDistortionOrInheritIt) {
  const std::string with = edit(kIntrinsics, "height: 480, distortion: [-0.2, 0.05]}");
  std::string text = with;
  text.replace(text.find(kCamera), kCamera.size(), "    model_intrinsics: {fx: 810}\n" + kCamera);
  Scene s = load(text);
  EXPECT_EQ(s.cameras[0].model_intrinsics.fx, 810.0);
  EXPECT_EQ(s.cameras[0].model_intrinsics.distortion, (std::array<double, 5>{-0.2, 0.05, 0, 0, 0}));
  text = with;
  text.replace(text.find(kCamera), kCamera.size(), "    model_intrinsics: {distortion: [0, 0]}\n" + kCamera);
  s = load(text);
  EXPECT_EQ(s.cameras[0].intrinsics.distortion, (std::array<double, 5>{-0.2, 0.05, 0, 0, 0}));
  EXPECT_EQ(s.cameras[0].model_intrinsics.distortion, (std::array<double, 5>{}));  // a perfect lens assumed
}

TEST(SceneAppearance, NearAndFarAreRead) {
  const Scene s = load(edit(kCamera, kCamera + "    near: 0.05\n    far: 12\n"));
  EXPECT_EQ(s.cameras[0].near, 0.05);
  EXPECT_EQ(s.cameras[0].far, 12.0);
  // A mounted camera takes them too.
  std::string text = kBase;  // a mounted camera after cameras[0]
  text.replace(text.find("sensors:"), 0,
               "  - name: side\n    intrinsics: {fx: 500, fy: 500, cx: 160, cy: 120, width: 320, height: 240}\n"
               "    far: 3.5\n    mount: {body: camera, pose: {translation: [0.1, 0, 0]}}\n");
  const Scene m = load(text);
  EXPECT_EQ(m.cameras[1].far, 3.5);
  EXPECT_EQ(m.cameras[1].near, 0.01);
}

TEST(SceneAppearance, BodyColourTextureAndTextureSizeAreRead) {
  TempDir dir;
  dir.write("scenes/images/poster.png", "not decoded by the loader");
  std::string text = edit(kBody, kBody + "      texture: images/poster.png\n      texture_size: 0.1\n");
  text.replace(text.find("    - name: target\n"), 0,
               "    - name: ball\n      shape: {type: sphere, radius: 0.05}\n      colour: [0.9, 0.1, 0]\n");
  const Scene s = load_scene(dir.write("scenes/s.yaml", text));
  EXPECT_EQ(s.bodies[0].colour, Vector3(0.9, 0.1, 0.0));
  EXPECT_TRUE(s.bodies[0].texture.empty());
  EXPECT_EQ(s.bodies[1].texture, (dir.path() / "scenes/images/poster.png").lexically_normal().string());
  EXPECT_EQ(s.bodies[1].texture_size, 0.1);
  const auto mark = position_of(text, "images/poster.png");
  EXPECT_EQ(s.bodies[1].texture_mark.line, mark.line);
  EXPECT_EQ(s.bodies[1].texture_mark.column, mark.column);
}

TEST(SceneAppearance, TargetAppearanceIsRead) {
  const Scene s = load(
      edit(kTarget, kTarget + "    appearance: {colour: [1, 0.5, 0], dot_radius: 0.004, strip_width: 0.002}\n"));
  EXPECT_EQ(s.targets[0].appearance.colour, Vector3(1.0, 0.5, 0.0));
  EXPECT_EQ(s.targets[0].appearance.dot_radius, 0.004);
  EXPECT_EQ(s.targets[0].appearance.strip_width, 0.002);
  // Partly given: the rest keeps its default.
  const Scene p = load(edit(kTarget, kTarget + "    appearance: {dot_radius: 0.02}\n"));
  EXPECT_EQ(p.targets[0].appearance.dot_radius, 0.02);
  EXPECT_EQ(p.targets[0].appearance.colour, Vector3::Constant(0.05));
}

// One refusal: `from` replaced by `to` in the base scene; the mark at the
// `at`-th `anchor` of the edited text, the key path and the expectation.
struct Refusal {
  const char* name;
  std::string from, to;
  const char* key;
  const char* expect;
  const char* anchor;
  int at = 0;
};

class SceneAppearanceRefusal : public ::testing::TestWithParam<Refusal> {};

TEST_P(SceneAppearanceRefusal, NamesFileLineColumnKeyAndExpectation) {
  const Refusal& c = GetParam();
  const std::string text = edit(c.from, c.to);
  const SceneError e = load_error(text, "scenes/bad.yaml");
  const testing::LineColumn where = position_of(text, c.anchor, c.at);
  EXPECT_EQ(e.mark().file, "scenes/bad.yaml");
  EXPECT_EQ(e.mark().line, where.line) << e.what();
  EXPECT_EQ(e.mark().column, where.column) << e.what();
  EXPECT_EQ(e.key(), c.key) << e.what();
  EXPECT_NE(e.detail().find(c.expect), std::string::npos) << "detail lacks '" << c.expect << "': " << e.what();
  const std::string prefix = "scenes/bad.yaml:" + std::to_string(where.line) + ":" + std::to_string(where.column) +
                             ": " + c.key + ": ";
  EXPECT_EQ(std::string(e.what()).rfind(prefix, 0), 0u) << e.what();
}

const Refusal kRefusals[] = {
    // Distortion.
    {"DistortionThreeNumbers", kIntrinsics, "height: 480, distortion: [0.1, 0.2, 0.3]}", "cameras[0].intrinsics.distortion",
     "expected a list [k1, k2], [k1, k2, p1, p2] or [k1, k2, p1, p2, k3] (Brown's model, OpenCV's order), got 3 numbers",
     "[0.1, 0.2, 0.3]"},
    {"DistortionSixNumbers", kIntrinsics, "height: 480, distortion: [0, 0, 0, 0, 0, 0]}",
     "cameras[0].intrinsics.distortion", "got 6 numbers", "[0, 0, 0, 0, 0, 0]"},
    {"DistortionScalar", kIntrinsics, "height: 480, distortion: 0.1}", "cameras[0].intrinsics.distortion",
     "expected a list [k1, k2]", "0.1}"},
    {"DistortionNotFinite", kIntrinsics, "height: 480, distortion: [-0.2, .inf]}",
     "cameras[0].intrinsics.distortion[1]", "expected", ".inf"},
    {"DistortionWord", kIntrinsics, "height: 480, distortion: [-0.2, k2]}", "cameras[0].intrinsics.distortion[1]",
     "expected a number, got 'k2'", "k2]"},
    {"DistortionHuge", kIntrinsics, "height: 480, distortion: [-0.2, 2e6]}", "cameras[0].intrinsics.distortion[1]",
     "expected a number in [-1e6, 1e6]", "2e6"},
    {"ModelDistortionBad", kCamera, "    model_intrinsics: {distortion: [1]}\n" + kCamera,
     "cameras[0].model_intrinsics.distortion", "got 1 numbers", "[1]"},
    {"DistortionMisspelled", kIntrinsics, "height: 480, distorsion: [0, 0]}", "cameras[0].intrinsics.distorsion",
     "did you mean 'distortion'?", "distorsion"},
    // Near and far.
    {"NearZero", kCamera, kCamera + "    near: 0\n", "cameras[0].near", "expected a number > 0, got '0'", "0\n"},
    {"FarNegative", kCamera, kCamera + "    far: -3\n", "cameras[0].far", "expected a number > 0, got '-3'", "-3"},
    {"NearBeyondFar", kCamera, kCamera + "    near: 2\n    far: 1\n", "cameras[0].far",
     "expected near < far, got near = 2 m and far = 1 m", "1\n    initial_cMo"},
    {"NearBeyondTheDefaultFar", kCamera, kCamera + "    near: 200\n", "cameras[0].near",
     "expected near < far, got near = 200 m and far = 100 m", "200"},
    {"FarBelowTheDefaultNear", kCamera, kCamera + "    far: 0.005\n", "cameras[0].far",
     "expected near < far, got near = 0.01 m and far = 0.005 m", "0.005"},
    {"NearWord", kCamera, kCamera + "    near: close\n", "cameras[0].near", "expected a number", "close"},
    // Body colour and texture.
    {"ColourOutOfRange", kBody, kBody + "      colour: [0.5, 1.5, 0]\n", "world.bodies[0].colour[1]",
     "expected a number in [0, 1]", "1.5"},
    {"ColourTwoNumbers", kBody, kBody + "      colour: [0.5, 1]\n", "world.bodies[0].colour",
     "expected a list of 3 numbers", "[0.5, 1]"},
    {"ColourMisspelled", kBody, kBody + "      color: [0.5, 0.5, 0.5]\n", "world.bodies[0].color",
     "did you mean 'colour'?", "color"},
    {"ColourOnAShapelessBody", "    - name: target\n", "    - name: marker\n      colour: [1, 1, 1]\n    - name: target\n",
     "world.bodies[0].colour", "a body with no shape is not drawn", "colour"},
    {"MissingTexture", kBody, kBody + "      texture: nowhere.png\n", "world.bodies[0].texture",
     "no texture file 'nowhere.png'", "nowhere.png"},
    {"TextureAndColour", kBody, kBody + "      colour: [1, 1, 1]\n      texture: nowhere.png\n",
     "world.bodies[0].texture", "expected one of 'colour' or 'texture'", "texture"},
    {"TextureOnAMesh", "{type: box, size: [0.3, 0.3, 0.01]}", "{type: mesh, file: nowhere.obj}\n      texture: t.png",
     "world.bodies[0].shape.file", "no mesh file", "nowhere.obj"},
    {"TextureOnAShapelessBody", "    - name: target\n", "    - name: marker\n      texture: t.png\n    - name: target\n",
     "world.bodies[0].texture", "expected a texture on a plane, box, sphere or cylinder, got one on a body with no shape",
     "texture"},
    {"TextureSizeWithoutTexture", kBody, kBody + "      texture_size: 0.1\n", "world.bodies[0].texture_size",
     "'texture_size' needs a 'texture' on the same body", "texture_size"},
    {"TextureNotAString", kBody, kBody + "      texture: [a.png]\n", "world.bodies[0].texture", "expected",
     "[a.png]"},
    // Target appearance.
    {"AppearanceColourNegative", kTarget, kTarget + "    appearance: {colour: [0, -0.1, 0]}\n",
     "targets[0].appearance.colour[1]", "expected a number in [0, 1]", "-0.1"},
    {"AppearanceDotRadiusZero", kTarget, kTarget + "    appearance: {dot_radius: 0}\n",
     "targets[0].appearance.dot_radius", "expected a number > 0, got '0'", "0}"},
    {"AppearanceStripWidthNegative", kTarget, kTarget + "    appearance: {strip_width: -0.01}\n",
     "targets[0].appearance.strip_width", "expected a number > 0", "-0.01"},
    {"AppearanceUnknownKey", kTarget, kTarget + "    appearance: {radius: 0.01}\n", "targets[0].appearance.radius",
     "unknown key 'radius'", "radius"},
    {"AppearanceNotAMap", kTarget, kTarget + "    appearance: dark\n", "targets[0].appearance", "expected a map",
     "dark"},
};

INSTANTIATE_TEST_SUITE_P(EachClass, SceneAppearanceRefusal, ::testing::ValuesIn(kRefusals),
                         [](const ::testing::TestParamInfo<Refusal>& param_info) { return std::string(param_info.param.name); });

// A texture the loader checks like a mesh: it must exist and be a regular
// file, but it is not decoded (the renderer does that).
TEST(SceneAppearance, TextureIsCheckedLikeAMeshAndSaysWhatWasLookedFor) {
  TempDir dir;
  std::filesystem::create_directories(dir.path() / "scenes/folder.png");
  const std::string text = edit(kBody, kBody + "      texture: folder.png\n");
  try {
    load_scene(dir.write("scenes/s.yaml", text));
    FAIL() << "a directory was taken as a texture";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.key(), "world.bodies[0].texture");
    EXPECT_NE(e.detail().find("cannot read texture file 'folder.png'"), std::string::npos) << e.what();
    EXPECT_NE(e.detail().find("it is a directory, expected a file"), std::string::npos) << e.what();
  }
}

// texture_size applies to planes and boxes; on a sphere it is refused, not ignored.
TEST(SceneAppearance, TextureSizeOnARoundShapeIsRefused) {
  TempDir dir;
  dir.write("scenes/t.png", "x");
  const std::string text =
      edit("{type: box, size: [0.3, 0.3, 0.01]}\n", "{type: sphere, radius: 0.1}\n      texture: t.png\n      texture_size: 0.1\n");
  try {
    load_scene(dir.write("scenes/s.yaml", text));
    FAIL() << "texture_size on a sphere was taken";
  } catch (const SceneError& e) {
    const auto where = position_of(text, "texture_size");
    EXPECT_EQ(e.mark().line, where.line) << e.what();
    EXPECT_EQ(e.mark().column, where.column) << e.what();
    EXPECT_EQ(e.key(), "world.bodies[0].texture_size");
    EXPECT_NE(e.detail().find("expected 'texture_size' on a plane or a box"), std::string::npos) << e.what();
  }
  // And a texture on a mesh is refused at its key (the mesh itself found).
  dir.write("scenes/m.obj", "# mesh\n");
  const std::string mesh = edit("{type: box, size: [0.3, 0.3, 0.01]}\n", "{type: mesh, file: m.obj}\n      texture: t.png\n");
  try {
    load_scene(dir.write("scenes/s.yaml", mesh));
    FAIL() << "a texture on a mesh was taken";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.key(), "world.bodies[0].texture");
    EXPECT_NE(e.detail().find("got one on a mesh (meshes are drawn untextured)"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace servosim::scene
