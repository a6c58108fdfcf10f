// Every message of the loader in our words, with a mark (docs/scene-format.md,
// "Errors"): yaml-cpp's texts never surface, values are echoed escaped and
// cut, an empty file is marked at 1:1, and an error in an included file names
// the include entries that led to it. (Regressions of the scene fuzzer's
// findings: "YAML syntax error: bad file" for deep nesting, yaml-cpp's
// "unknown escape character: " with the raw byte after it, a 14 000-character
// message echoing a long value, a raw newline in a message, an empty file
// with no line, an error in an included file with no way back to the scene.)
#include "servosim/scene/scene_loader.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "scene_test_util.hpp"

namespace servosim::scene {
namespace {

using testing::load_error;
using testing::position_of;
using testing::TempDir;

std::string normal(const std::filesystem::path& p) { return p.lexically_normal().string(); }

// yaml-cpp's own words (yaml-cpp/exceptions.h), none of which may reach a user.
const std::vector<std::string> kYamlCppWords = {
    "yaml-cpp",          "bad file",       "end of map not found", "end of sequence",    "illegal map value",
    "unknown escape character", "invalid unicode", "illegal character",   "unknown token",      "illegal EOF",
    "bad conversion",    "invalid node",   "illegal tab",          "alias not found",    "the referenced anchor",
    "illegal flow end",  "illegal block",  "bad character found",  "max depth",          "cannot assign",
};

void expect_our_words(const SceneError& e) {
  const std::string what = e.what();
  for (const std::string& w : kYamlCppWords) EXPECT_EQ(what.find(w), std::string::npos) << "'" << w << "' in: " << what;
  for (char c : what) EXPECT_FALSE(static_cast<unsigned char>(c) < 0x20 && c != '\n') << "a raw control byte: " << what;
  EXPECT_GT(e.mark().line, 0) << what;
  EXPECT_GT(e.mark().column, 0) << what;
}

TEST(SceneMessages, SyntaxErrorsAreMarkedAndSaidInOurWords) {
  const struct {
    std::string yaml, words;
  } cases[] = {
      {"targets: [1, 2\n", "a '[' list is not closed by ']'"},
      {"targets: {a: 1\n", "a '{' map is not closed by '}'"},
      {"targets: ]\n", "a closing ']' or '}' without its opening bracket"},
      {"a: \"\\q\"\n", "an unknown escape sequence in a double-quoted value"},
      {"a: \"\\uD800\"\n", "an escape sequence that names no Unicode character"},
      {"a: \"\\x4G\"\n", "a bad hexadecimal digit in an escape sequence"},
      {"a:\n\t- 1\n", "YAML syntax error"},
      {"a: b: c\n", "a ':' where no map value can be"},
      {"a: *nowhere\n", "an alias (*name) with no anchor (&name) before it"},
      {"a: |0\n  x\n", "a block value ('|' or '>') with an indentation of 0"},
      {"- a\nb: 1\n", "a scene file holds one YAML document, and a second one starts here"},
      {"a: 1\n- b\n", "YAML syntax error"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.yaml);
    const SceneError e = load_error(c.yaml, "scenes/syntax.yaml");
    expect_our_words(e);
    EXPECT_NE(e.detail().find(c.words), std::string::npos) << e.what();
  }
}

TEST(SceneMessages, DeepNestingIsRefusedAsSuchAtAnyDepth) {
  // yaml-cpp's own guard (2000 levels) said "bad file"; ours stops at 64.
  for (const std::size_t n : {65u, 2000u, 5000u, 100000u}) {
    SCOPED_TRACE(n);
    const std::string yaml = "targets: " + std::string(n, '[') + std::string(n, ']') + "\n";
    const SceneError e = load_error(yaml, "scenes/deep.yaml");
    expect_our_words(e);
    EXPECT_EQ(e.detail(), "lists and maps nested deeper than 64 levels");
    EXPECT_EQ(e.mark().line, 1);
    EXPECT_EQ(e.mark().column, 10 + 64);  // the 65th '['
    EXPECT_EQ(e.key().rfind("targets[0][0][0][0]", 0), 0u) << e.key();  // the path down to it, cut
  }
  std::string unclosed = "targets: " + std::string(3000, '{');
  expect_our_words(load_error(unclosed, "scenes/deep.yaml"));
}

TEST(SceneMessages, EchoedValuesAreEscapedAndCut) {
  // A long unknown key: its echo is cut after 80 characters.
  const std::string key(300, 'k');
  const SceneError e = load_error(key + ": 1\n", "scenes/long.yaml");
  expect_our_words(e);
  EXPECT_NE(e.detail().find("unknown key '" + std::string(80, 'k') + "...'"), std::string::npos) << e.what();
  EXPECT_LT(std::string(e.what()).size(), 500u) << e.what();

  // Bytes that are not UTF-8, and control characters: \xNN, at their node.
  const SceneError bytes = load_error("name: ab\xff\xfe" "cd\n", "scenes/bytes.yaml");
  expect_our_words(bytes);
  EXPECT_EQ(bytes.key(), "name");
  EXPECT_NE(bytes.detail().find("got 'ab\\xFF\\xFEcd' (byte 3)"), std::string::npos) << bytes.what();
  const SceneError tab = load_error("targets: [\"a\\tb\"]\n", "scenes/tab.yaml");
  expect_our_words(tab);
  EXPECT_EQ(tab.key(), "targets[0]");
  EXPECT_NE(tab.detail().find("'a\\x09b'"), std::string::npos) << tab.what();
  const SceneError newline = load_error("targets: [\"a\\nb\"]\n", "scenes/newline.yaml");
  expect_our_words(newline);
  EXPECT_EQ(std::string(newline.what()).find('\n'), std::string::npos) << newline.what();
  // A key with a stray byte, in a nested map.
  const SceneError bad_key = load_error("stop:\n  max_\x01iterations: 3\n", "scenes/key.yaml");
  expect_our_words(bad_key);
  EXPECT_EQ(bad_key.key(), "stop");
  EXPECT_NE(bad_key.detail().find("expected a key without control characters"), std::string::npos) << bad_key.what();
  // Valid UTF-8 is shown as written.
  const SceneError accent = load_error("targets: [caf\xc3\xa9]\n", "scenes/utf8.yaml");
  EXPECT_NE(accent.detail().find("got 'caf\xc3\xa9'"), std::string::npos) << accent.what();
}

TEST(SceneMessages, AnEmptyFileIsMarkedAtItsFirstLine) {
  for (const char* text : {"", "# only a comment\n", "\n\n", "---\n", "~\n"}) {
    SCOPED_TRACE(text);
    const SceneError e = load_error(text, "scenes/empty.yaml");
    EXPECT_EQ(e.mark().line, 1);
    EXPECT_EQ(e.mark().column, 1);
    EXPECT_NE(e.detail().find("expected a map of scene keys at the top level, got "), std::string::npos) << e.what();
  }
}

TEST(SceneMessages, AnErrorInAnIncludedFileNamesTheIncludeChain) {
  TempDir dir;
  const std::string world = "world:\n  bodies:\n    - name: a b\n";
  dir.write("common/world.yaml", world);
  dir.write("common/base.yaml", "include: world.yaml\nseed: 3\n");
  const std::string top_text = "name: top\ninclude: common/base.yaml\n";
  const std::string top = (dir.path() / "top.yaml").string();

  // Found when validating the merged tree (the body's name).
  const SceneError e = load_error(top_text, top);
  EXPECT_EQ(e.mark().file, normal(dir.path() / "common/world.yaml"));
  EXPECT_EQ(e.mark().line, 3);
  EXPECT_EQ(e.key(), "world.bodies[0].name");
  ASSERT_EQ(e.included_from().size(), 2u);
  EXPECT_EQ(e.included_from()[0].file, normal(dir.path() / "common/base.yaml"));
  EXPECT_EQ(e.included_from()[0].line, 1);
  EXPECT_EQ(e.included_from()[0].column, 10);
  EXPECT_EQ(e.included_from()[1].file, top);
  EXPECT_EQ(e.included_from()[1].line, 2);
  EXPECT_EQ(std::string(e.what()), e.mark().str() + ": world.bodies[0].name: " + e.detail() + "\n  included from " +
                                       e.included_from()[0].str() + "\n  included from " + top + ":2:10");

  // Found when parsing the included file.
  dir.write("common/world.yaml", "world: [1, 2\n");
  const SceneError syntax = load_error(top_text, top);
  expect_our_words(syntax);
  EXPECT_EQ(syntax.mark().file, normal(dir.path() / "common/world.yaml"));
  EXPECT_EQ(syntax.included_from().size(), 2u) << syntax.what();

  // Found at an include entry of the included file.
  dir.write("common/base.yaml", "seed: 3\ninclude: [world.yaml, gone.yaml]\n");
  dir.write("common/world.yaml", world);
  const SceneError missing = load_error(top_text, top);
  EXPECT_EQ(missing.mark().file, normal(dir.path() / "common/base.yaml"));
  EXPECT_EQ(missing.key(), "include[1]");
  ASSERT_EQ(missing.included_from().size(), 1u) << missing.what();
  EXPECT_EQ(missing.included_from()[0].file, top);

  // An error in the top file has no include lines.
  const SceneError own = load_error("name: top\nseed: x\n", top);
  EXPECT_TRUE(own.included_from().empty());
  EXPECT_EQ(std::string(own.what()).find('\n'), std::string::npos);
}

TEST(SceneMessages, OtherEncodingsAndLineEndsRead) {
  const std::string scene = "seed: 4\ntargets: []\nsensors: []\n";
  const auto seed_error = [](const std::string& text) {
    const SceneError e = load_error(text, "scenes/enc.yaml");
    return e.key();  // every variant reads as far as the empty sensors list
  };
  EXPECT_EQ(seed_error(scene), "sensors");
  EXPECT_EQ(seed_error("\xEF\xBB\xBF" + scene), "sensors");  // UTF-8 BOM
  std::string crlf;
  for (char c : scene) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  EXPECT_EQ(seed_error(crlf), "sensors");
  std::string utf16 = "\xFF\xFE";  // UTF-16LE with its BOM
  for (char c : scene) utf16 += std::string(1, c) + '\0';
  EXPECT_EQ(seed_error(utf16), "sensors");
  // A NUL byte in a value is a control character like any other.
  const SceneError nul = load_error(std::string("seed: 4\0x\n", 10), "scenes/nul.yaml");
  expect_our_words(nul);
}

TEST(SceneMessages, AliasesAreExpandedWithinBounds) {
  const SceneError self = load_error("a: &x [1, *x]\n", "scenes/alias.yaml");
  expect_our_words(self);
  EXPECT_NE(self.detail().find("inside the value its anchor"), std::string::npos) << self.what();
  const SceneError second = load_error("seed: 1\n---\nseed: 2\n", "scenes/two.yaml");
  EXPECT_EQ(second.mark().line, 3);
  EXPECT_NE(second.detail().find("one YAML document"), std::string::npos);
  // An alias used where it fits is the value it names.
  const Scene s = load_scene_from_string(
      "world: {bodies: [{name: b, pose: &p {translation: [0, 0, 0]}}, {name: c, pose: *p}]}\n"
      "targets: [{name: t, body: b, points: [[0, 0, 0]]}]\n"
      "cameras: [{name: cam, intrinsics: {fx: 1, fy: 1, cx: 0, cy: 0, width: 1, height: 1},\n"
      "           initial_wMc: {}, desired_wMc: {}}]\n"
      "sensors: [{name: s, plugin: p, camera: cam}]\ncontroller: {plugin: r, gain: 0.5}\n",
      "scenes/alias.yaml");
  EXPECT_EQ(s.bodies.size(), 2u);
}

}  // namespace
}  // namespace servosim::scene
