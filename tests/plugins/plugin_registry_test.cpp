// Finding, checking and refusing plugin libraries (servosim/loader/plugin_registry.hpp).
#include "servosim/loader/plugin_registry.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "fixtures.hpp"
#include "servosim/loader/abi_struct.hpp"
#include "servosim/loader/plugin_error.hpp"

namespace servosim::loader {
namespace {

using test::fixture_dir;
using test::fixture_file;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::string get_error(const PluginRegistry& registry, const std::string& name) {
  try {
    registry.get(name);
  } catch (const PluginError& e) {
    return e.what();
  }
  ADD_FAILURE() << "get('" << name << "') did not throw";
  return "";
}

// A fresh directory, removed at scope exit.
struct TempDir {
  explicit TempDir(const std::string& tag)
      : path(std::filesystem::temp_directory_path() /
             ("servosim_registry_" + tag + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
  std::filesystem::path path;
};

TEST(PluginRegistry, AcceptsAGoodSensorAndReadsItsDescriptor) {
  const PluginRegistry registry({fixture_dir("good_sensor")});
  EXPECT_TRUE(registry.refusals().empty());
  const Plugin& p = registry.get("good_sensor");
  EXPECT_EQ(p.kind, SERVOSIM_KIND_SENSOR);
  EXPECT_EQ(p.version, "2.1");
  EXPECT_EQ(p.description, "a fixture sensor of every parameter type");
  EXPECT_EQ(p.file, fixture_file("good_sensor"));
  ASSERT_EQ(p.params.size(), 7u);
  EXPECT_EQ(p.params[0].name, "gain");
  EXPECT_EQ(p.params[0].type, SERVOSIM_PARAM_NUMBER);
  EXPECT_EQ(p.params[0].default_value, std::optional<std::string>("0.5"));
  EXPECT_EQ(p.params[0].doc, "scale of s");
  EXPECT_EQ(p.params[6].name, "target");
  EXPECT_FALSE(p.params[6].default_value.has_value());  // required
  EXPECT_EQ(p.find_param("count")->type, SERVOSIM_PARAM_INTEGER);
  EXPECT_EQ(p.find_param("nope"), nullptr);
  EXPECT_EQ(&registry.get("good_sensor", SERVOSIM_KIND_SENSOR), &p);
}

TEST(PluginRegistry, AcceptsAPlainCPlugin) {
  const PluginRegistry registry({fixture_dir("c_sensor")});
  EXPECT_TRUE(registry.refusals().empty());
  EXPECT_EQ(registry.get("c_sensor").description, "a plain C sensor");
}

struct RefusalCase {
  const char* fixture;
  const char* reason;
};

class Refusals : public ::testing::TestWithParam<RefusalCase> {};

TEST_P(Refusals, NameTheFileAndTheReason) {
  const RefusalCase c = GetParam();
  const PluginRegistry registry({fixture_dir(c.fixture)});
  EXPECT_TRUE(registry.plugins().empty());
  ASSERT_EQ(registry.refusals().size(), 1u);
  const Refusal& r = registry.refusals()[0];
  EXPECT_EQ(r.file, fixture_file(c.fixture));
  EXPECT_TRUE(contains(r.reason, c.reason)) << r.reason;
  EXPECT_EQ(r.message(), r.file + ": " + r.reason);
  // Asking for it gives that reason (matched by name, or by file name when
  // the descriptor could not be trusted).
  const std::string e = get_error(registry, c.fixture);
  EXPECT_TRUE(contains(e, "plugin '" + std::string(c.fixture) + "' was refused")) << e;
  EXPECT_TRUE(contains(e, fixture_file(c.fixture))) << e;
  EXPECT_TRUE(contains(e, c.reason)) << e;
}

INSTANTIATE_TEST_SUITE_P(
    Fixtures, Refusals,
    ::testing::Values(
        RefusalCase{"no_entry_point", "no entry point 'servosim_plugin_entry'"},
        RefusalCase{"bad_abi_version", "ABI version 99, the host's is 2"},
        RefusalCase{"bad_struct_size", "smaller than ABI revision 2.0's"},
        RefusalCase{"newer_descriptor", "the plugin was built against a newer plugin_abi.h (update servosim)"},
        RefusalCase{"newer_sensor_table", "sensor table of "},
        RefusalCase{"null_descriptor", "the entry point returned no descriptor"},
        RefusalCase{"missing_measure", "sensor without measure()"},
        RefusalCase{"unknown_kind", "unknown kind 7"},
        RefusalCase{"bad_default", "parameter 0 'value': default: expected a number, got 'abc'"},
        RefusalCase{"choice_without_choices", "parameter 0 'value': a choice parameter without choices"},
        RefusalCase{"missing_destroy", "missing destroy()"}),
    [](const auto& param_info) { return std::string(param_info.param.fixture); });

TEST(PluginRegistry, RefusesAnInvalidName) {
  const PluginRegistry registry({fixture_dir("bad_name")});
  ASSERT_EQ(registry.refusals().size(), 1u);
  EXPECT_TRUE(contains(registry.refusals()[0].reason, "invalid plugin name 'Bad-Name' (must match [a-z0-9_]+)"));
  EXPECT_TRUE(contains(get_error(registry, "bad_name"), "invalid plugin name"));  // by file name
}

TEST(PluginRegistry, StructSizeMessagesGiveBothSizes) {
  const PluginRegistry small({fixture_dir("bad_struct_size")});
  ASSERT_EQ(small.refusals().size(), 1u);
  EXPECT_TRUE(contains(small.refusals()[0].reason,
                       "descriptor of " + std::to_string(sizeof(servosim_plugin) - 8) +
                           " bytes, smaller than ABI revision 2.0's " + std::to_string(SERVOSIM_PLUGIN_SIZE_2_0)))
      << small.refusals()[0].reason;
  const PluginRegistry large({fixture_dir("newer_descriptor")});
  ASSERT_EQ(large.refusals().size(), 1u);
  EXPECT_TRUE(contains(large.refusals()[0].reason,
                       "descriptor of " + std::to_string(sizeof(servosim_plugin) + 8) +
                           " bytes, larger than this servosim's " + std::to_string(sizeof(servosim_plugin))))
      << large.refusals()[0].reason;
}

// The size rule of plugin_abi.h on a struct of this test's own, as a later
// revision would grow one: revision "2.0" has a and b, "2.1" appends c. A
// 2.0 writer's struct is read by a 2.1 reader with c zero; a 2.1 writer's by
// a 2.0 reader is refused.
struct Rev21 {
  uint32_t struct_size;
  int32_t a;
  double b;
  const char* c;  // added in "2.1": absent (NULL) when an older writer made the struct
};
struct Rev20 {
  uint32_t struct_size;
  int32_t a;
  double b;
};
constexpr std::size_t kRev20Size = SERVOSIM_FIELD_END(Rev21, b);

TEST(AbiSizeRule, AnOlderRevisionIsReadWithItsNewFieldsZero) {
  static_assert(sizeof(Rev20) == kRev20Size, "the older struct is the newer one's prefix");
  const Rev20 old{static_cast<uint32_t>(sizeof(Rev20)), 7, 2.5};
  Rev21 read{};
  read.c = "garbage";
  EXPECT_EQ(accept_struct(reinterpret_cast<const Rev21*>(&old), kRev20Size, read, "thing"), "");
  EXPECT_EQ(read.a, 7);
  EXPECT_EQ(read.b, 2.5);
  EXPECT_EQ(read.c, nullptr);
  EXPECT_TRUE(SERVOSIM_HAS_FIELD(&read, Rev21, b));
  EXPECT_FALSE(SERVOSIM_HAS_FIELD(&read, Rev21, c));

  const Rev21 same{static_cast<uint32_t>(sizeof(Rev21)), 1, 0.5, "c"};
  EXPECT_EQ(accept_struct(&same, kRev20Size, read, "thing"), "");
  EXPECT_STREQ(read.c, "c");
  EXPECT_TRUE(SERVOSIM_HAS_FIELD(&read, Rev21, c));
}

TEST(AbiSizeRule, ANewerOrTruncatedStructIsRefused) {
  const Rev21 newer{static_cast<uint32_t>(sizeof(Rev21)), 1, 0.5, "c"};
  Rev20 reader{};
  const std::string why = accept_struct(reinterpret_cast<const Rev20*>(&newer), kRev20Size, reader, "thing");
  EXPECT_TRUE(contains(why, "thing of " + std::to_string(sizeof(Rev21)) + " bytes, larger than this servosim's " +
                                std::to_string(sizeof(Rev20))))
      << why;
  EXPECT_EQ(reader.a, 0);  // nothing copied
  const Rev21 truncated{8, 1, 0.5, nullptr};
  Rev21 r{};
  EXPECT_TRUE(contains(accept_struct(&truncated, kRev20Size, r, "thing"), "smaller than ABI revision 2.0's"));
  EXPECT_TRUE(contains(accept_struct(static_cast<const Rev21*>(nullptr), kRev20Size, r, "thing"), "thing is NULL"));
}

TEST(PluginRegistry, DuplicateNameKeepsTheFirstAndNamesBothFiles) {
  const PluginRegistry registry({fixture_dir("duplicate")});
  const Plugin& p = registry.get("duplicate");
  EXPECT_EQ(p.version, "a");
  EXPECT_EQ(p.file, fixture_dir("duplicate") + "/duplicate_a.so");
  ASSERT_EQ(registry.refusals().size(), 1u);
  const Refusal& r = registry.refusals()[0];
  EXPECT_EQ(r.file, fixture_dir("duplicate") + "/duplicate_b.so");
  EXPECT_EQ(r.name, "duplicate");
  EXPECT_TRUE(contains(r.reason, "duplicate plugin name 'duplicate': already loaded from " +
                                     fixture_dir("duplicate") + "/duplicate_a.so"))
      << r.reason;
}

TEST(PluginRegistry, EarlierDirectoriesWin) {
  // duplicate/ first, then a directory holding a copy of duplicate_b alone.
  TempDir later("later");
  std::filesystem::copy_file(fixture_dir("duplicate") + "/duplicate_b.so", later.path / "duplicate_b.so");
  const PluginRegistry registry({later.path.string(), fixture_dir("duplicate")});
  EXPECT_EQ(registry.get("duplicate").version, "b");
  EXPECT_EQ(registry.refusals().size(), 2u);  // duplicate_a and duplicate_b of duplicate/
}

TEST(PluginRegistry, ABadLibraryElsewhereDoesNotStopTheOthers) {
  const PluginRegistry registry({fixture_dir("good_sensor"), fixture_dir("bad_abi_version"),
                                 fixture_dir("no_entry_point"), fixture_dir("good_controller")});
  EXPECT_EQ(registry.plugins().size(), 2u);
  EXPECT_EQ(registry.refusals().size(), 2u);
  EXPECT_NO_THROW(registry.get("good_sensor", SERVOSIM_KIND_SENSOR));
  EXPECT_NO_THROW(registry.get("good_controller", SERVOSIM_KIND_CONTROLLER));
}

TEST(PluginRegistry, UnknownNameListsSearchPathAndKnownNames) {
  const std::string missing = fixture_dir("does_not_exist");
  const PluginRegistry registry({fixture_dir("good_sensor"), missing, fixture_dir("bad_abi_version")});
  const std::string e = get_error(registry, "camera_pointz");
  EXPECT_TRUE(contains(e, "no plugin named 'camera_pointz'")) << e;
  EXPECT_TRUE(contains(e, "searched: " + fixture_dir("good_sensor") + ", " + missing + " (missing), " +
                              fixture_dir("bad_abi_version")))
      << e;
  EXPECT_TRUE(contains(e, "known plugins: good_sensor")) << e;
  EXPECT_TRUE(contains(e, "refused libraries:\n    " + fixture_file("bad_abi_version") + ": ABI version 99")) << e;
  EXPECT_TRUE(contains(e, "SERVOSIM_PLUGIN_PATH")) << e;
}

TEST(PluginRegistry, MisspelledNameSuggestsTheNearestKnownOne) {
  const PluginRegistry registry({fixture_dir("good_sensor"), fixture_dir("good_controller")});
  EXPECT_TRUE(contains(get_error(registry, "good_sensr"), "(did you mean 'good_sensor'?)"));
  EXPECT_TRUE(contains(get_error(registry, "good_controler"), "(did you mean 'good_controller'?)"));
  // Nothing close: no suggestion.
  EXPECT_FALSE(contains(get_error(registry, "zzz"), "did you mean"));
}

TEST(PluginRegistry, WrongKindIsAnError) {
  const PluginRegistry registry({fixture_dir("good_sensor")});
  try {
    registry.get("good_sensor", SERVOSIM_KIND_CONTROLLER);
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_TRUE(contains(e.what(), "is a sensor, not a controller")) << e.what();
  }
}

TEST(PluginRegistry, NonLibrariesAreRefusedAndOtherFilesIgnored) {
  TempDir dir("junk");
  std::ofstream(dir.path / "junk.so") << "not a library";
  std::ofstream(dir.path / "notes.txt") << "ignored: not *.so";
  std::filesystem::create_directory(dir.path / "sub.so");  // a directory: ignored
  const PluginRegistry registry({dir.path.string()});
  ASSERT_EQ(registry.refusals().size(), 1u);
  EXPECT_EQ(registry.refusals()[0].file, (dir.path / "junk.so").string());
  EXPECT_TRUE(contains(registry.refusals()[0].reason, "cannot load")) << registry.refusals()[0].reason;
}

TEST(PluginRegistry, LoadFileAddsOneLibrary) {
  PluginRegistry registry;
  registry.load_file(fixture_file("good_controller"));
  registry.load_file(fixture_file("good_controller"));  // the same file again: a duplicate
  EXPECT_EQ(registry.plugins().size(), 1u);
  EXPECT_EQ(registry.refusals().size(), 1u);
}

class PluginPath : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const char* old = std::getenv("SERVOSIM_PLUGIN_PATH")) saved_ = old;
  }
  void TearDown() override {
    if (saved_)
      setenv("SERVOSIM_PLUGIN_PATH", saved_->c_str(), 1);
    else
      unsetenv("SERVOSIM_PLUGIN_PATH");
  }
  std::optional<std::string> saved_;
};

TEST_F(PluginPath, OrderIsCallerThenEnvironmentThenBuildThenInstall) {
  const std::string env = fixture_dir("good_controller") + "::" + fixture_dir("throwing_sensor") + ":";
  setenv("SERVOSIM_PLUGIN_PATH", env.c_str(), 1);
  const auto path = PluginRegistry::default_search_path({fixture_dir("good_sensor"), fixture_dir("good_sensor")});
  ASSERT_GE(path.size(), 5u);
  EXPECT_EQ(path[0], fixture_dir("good_sensor"));  // duplicates dropped
  EXPECT_EQ(path[1], fixture_dir("good_controller"));  // empty entries skipped
  EXPECT_EQ(path[2], fixture_dir("throwing_sensor"));
  EXPECT_EQ(path[3], SERVOSIM_TEST_BUILD_PLUGIN_DIR);  // this test runs from the build tree
  EXPECT_EQ(path.back(), SERVOSIM_TEST_INSTALL_PLUGIN_DIR);
}

TEST_F(PluginPath, PluginsAreFoundThroughTheEnvironment) {
  setenv("SERVOSIM_PLUGIN_PATH", (fixture_dir("good_controller") + ":" + fixture_dir("c_sensor")).c_str(), 1);
  const PluginRegistry registry(PluginRegistry::default_search_path());
  EXPECT_EQ(registry.get("good_controller").file, fixture_file("good_controller"));
  EXPECT_EQ(registry.get("c_sensor").file, fixture_file("c_sensor"));
  unsetenv("SERVOSIM_PLUGIN_PATH");
  const PluginRegistry without(PluginRegistry::default_search_path());
  EXPECT_EQ(without.find("good_controller"), nullptr);
}

TEST_F(PluginPath, RelativeEntriesAreMadeAbsolute) {
  setenv("SERVOSIM_PLUGIN_PATH", "relative/dir", 1);
  const auto path = PluginRegistry::default_search_path();
  ASSERT_FALSE(path.empty());
  EXPECT_EQ(path[0], (std::filesystem::current_path() / "relative/dir").string());
}

TEST(ReadDescriptor, NullAndWrongVersionsAreNamed) {
  PluginCode code;
  EXPECT_EQ(read_descriptor(nullptr, code), "the entry point returned no descriptor (NULL)");
  servosim_plugin d{};
  d.struct_size = sizeof(servosim_plugin);
  d.abi_version = SERVOSIM_ABI_VERSION;
  const std::string all = read_descriptor(&d, code);
  for (const char* part : {"invalid plugin name NULL", "unknown kind 0", "no version", "missing create()",
                           "missing destroy()", "missing last_error()"})
    EXPECT_TRUE(contains(all, part)) << all;
  d.kind = SERVOSIM_KIND_SENSOR;
  EXPECT_TRUE(contains(read_descriptor(&d, code), "sensor table is NULL"));
}

// Declarations the host refuses before any scene uses them.
TEST(ReadDescriptor, ParameterSpecsAreChecked) {
  const auto problems = [](servosim_param_spec spec) {
    servosim_plugin d{};
    d.struct_size = sizeof d;
    d.abi_version = SERVOSIM_ABI_VERSION;
    PluginCode code;
    d.params = &spec;
    d.param_count = 1;
    return read_descriptor(&d, code);
  };
  servosim_param_spec base{};
  base.struct_size = sizeof base;
  base.type = SERVOSIM_PARAM_NUMBER;
  base.name = "gain";
  base.default_value = "1";
  EXPECT_FALSE(contains(problems(base), "parameter 0"));
  servosim_param_spec s = base;
  s.flags = SERVOSIM_PARAM_HAS_MIN;
  s.min_value = 2.0;
  EXPECT_TRUE(contains(problems(s), "parameter 0 'gain': default: expected a number >= 2, got '1'"));
  s = base;
  s.flags = SERVOSIM_PARAM_HAS_MIN | SERVOSIM_PARAM_HAS_MAX;
  s.min_value = 1.0;
  s.max_value = 0.0;
  EXPECT_TRUE(contains(problems(s), "min 1 > max 0"));
  s = base;
  s.type = SERVOSIM_PARAM_CHOICE;
  s.choices = "a|b|a";
  s.default_value = "a";
  EXPECT_TRUE(contains(problems(s), "choice 'a' is declared twice"));
  s.choices = "a|b";
  s.default_value = "c";
  EXPECT_TRUE(contains(problems(s), "default: expected one of: a, b, got 'c'"));
  s = base;
  s.min_items = 2;
  EXPECT_TRUE(contains(problems(s), "a list length on a number parameter"));
  s = base;
  s.type = SERVOSIM_PARAM_STRING;
  s.flags = SERVOSIM_PARAM_HAS_MAX;
  EXPECT_TRUE(contains(problems(s), "bounds on a string parameter"));
  s = base;
  s.struct_size = 8;
  EXPECT_TRUE(contains(problems(s), "parameter 0 spec of 8 bytes, smaller than ABI revision 2.0's"));
}

}  // namespace
}  // namespace servosim::loader
