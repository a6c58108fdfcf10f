// Scene parameters against a plugin's declaration (servosim/loader/param_validation.hpp).
#include "servosim/loader/param_validation.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "servosim/loader/plugin_error.hpp"

namespace servosim::loader {
namespace {

// A plugin as the registry describes it; no library needed here.
Plugin points_plugin() {
  Plugin p;
  p.name = "camera_points";
  p.kind = SERVOSIM_KIND_SENSOR;
  p.params = {
      {"gain", SERVOSIM_PARAM_NUMBER, std::string("0.5"), "scale", ""},
      {"target", SERVOSIM_PARAM_STRING, std::nullopt, "the target's name", ""},
      {"depths", SERVOSIM_PARAM_NUMBER_LIST, std::string("[]"), "", ""},
      {"count", SERVOSIM_PARAM_INTEGER, std::string("4"), "", ""},
  };
  return p;
}

scene::SourceMark mark(int line, int column) { return scene::SourceMark{"scene.yaml", line, column}; }

const ParamOwner kOwner{"sensors[0]", "sensor 'points'", mark(10, 3)};

std::string error_of(const std::vector<scene::PluginParam>& given, const Plugin& plugin = points_plugin()) {
  try {
    validate_params(plugin, given, kOwner);
  } catch (const PluginError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no PluginError";
  return "";
}

TEST(ParamValidation, DefaultsFillInDeclarationOrder) {
  const ParamSet set = validate_params(points_plugin(), {{"target", "square", mark(12, 5)}}, kOwner);
  ASSERT_EQ(set.items().size(), 4u);
  EXPECT_EQ(set.items()[0].key, "gain");
  EXPECT_EQ(set.items()[0].value, "0.5");
  EXPECT_FALSE(set.items()[0].given);
  EXPECT_EQ(set.items()[1].key, "target");
  EXPECT_EQ(set.items()[1].value, "square");
  EXPECT_TRUE(set.items()[1].given);
  EXPECT_EQ(*set.find("count"), "4");
  EXPECT_EQ(set.find("nope"), nullptr);

  const std::vector<servosim_param> abi = set.abi();
  ASSERT_EQ(abi.size(), 4u);
  EXPECT_STREQ(abi[1].key, "target");
  EXPECT_STREQ(abi[1].value, "square");
}

TEST(ParamValidation, GivenValuesOverrideDefaults) {
  const ParamSet set = validate_params(
      points_plugin(), {{"gain", "2", mark(11, 5)}, {"target", "t", mark(12, 5)}, {"depths", "[1, 2]", mark(13, 5)}},
      kOwner);
  EXPECT_EQ(*set.find("gain"), "2");
  EXPECT_EQ(*set.find("depths"), "[1, 2]");
}

TEST(ParamValidation, UnknownKeyGivesMarkFieldAndWhatThePluginTakes) {
  EXPECT_EQ(error_of({{"target", "t", mark(11, 5)}, {"gainn", "1", mark(12, 5)}}),
            "scene.yaml:12:5: sensors[0].params.gainn: unknown parameter of plugin 'camera_points'; "
            "it takes: gain, target, depths, count (did you mean 'gain'?)");
  EXPECT_EQ(error_of({{"target", "t", mark(11, 5)}, {"zzzzzz", "1", mark(12, 5)}}),
            "scene.yaml:12:5: sensors[0].params.zzzzzz: unknown parameter of plugin 'camera_points'; "
            "it takes: gain, target, depths, count");
  Plugin none = points_plugin();
  none.params.clear();
  EXPECT_EQ(error_of({{"x", "1", mark(3, 4)}}, none),
            "scene.yaml:3:4: sensors[0].params.x: unknown parameter of plugin 'camera_points'; it takes none");
}

TEST(ParamValidation, UnknownKeyIsMarkedAtTheKeyWhenTheSceneKnowsIt) {
  // As the scene loader writes it: the value's mark and, apart, the key's.
  scene::PluginParam gainn;
  gainn.key = "gainn";
  gainn.value = "1";
  gainn.mark = mark(12, 12);
  gainn.key_mark = mark(12, 5);
  scene::PluginParam target;
  target.key = "target";
  target.value = "t";
  target.mark = mark(11, 13);
  target.key_mark = mark(11, 5);
  const std::string e = error_of({target, gainn});
  EXPECT_EQ(e.rfind("scene.yaml:12:5: sensors[0].params.gainn: unknown parameter", 0), 0u) << e;
  // A wrong value is still marked at the value.
  scene::PluginParam count;
  count.key = "count";
  count.value = "four";
  count.mark = mark(13, 12);
  count.key_mark = mark(13, 5);
  const std::string w = error_of({target, count});
  EXPECT_EQ(w.rfind("scene.yaml:13:12: sensors[0].params.count: expected an integer", 0), 0u) << w;
}

TEST(ParamValidation, WrongTypeGivesMarkExpectedAndValue) {
  EXPECT_EQ(error_of({{"target", "t", mark(11, 5)}, {"gain", "fast", mark(13, 7)}}),
            "scene.yaml:13:7: sensors[0].params.gain: expected a number, got 'fast' (plugin 'camera_points')");
  EXPECT_EQ(error_of({{"target", "t", mark(11, 5)}, {"count", "4.5", mark(14, 7)}}),
            "scene.yaml:14:7: sensors[0].params.count: expected an integer, got '4.5' (plugin 'camera_points')");
  EXPECT_EQ(error_of({{"target", "t", mark(11, 5)}, {"depths", "1", mark(15, 7)}}),
            "scene.yaml:15:7: sensors[0].params.depths: expected a list of numbers, e.g. [1, 2.5], got '1' "
            "(plugin 'camera_points')");
}

TEST(ParamValidation, MissingRequiredNamesTheOwner) {
  EXPECT_EQ(error_of({}),
            "scene.yaml:10:3: sensors[0] (sensor 'points'): missing required parameter 'target' "
            "(string: the target's name) of plugin 'camera_points'");
}

TEST(ParamValidation, DuplicateKeyGivesBothMarks) {
  EXPECT_EQ(error_of({{"target", "a", mark(11, 5)}, {"target", "b", mark(12, 5)}}),
            "scene.yaml:12:5: sensors[0].params.target: given twice (first at scene.yaml:11:5)");
}

TEST(ParamValidation, EveryProblemIsReportedAtOnce) {
  const std::string e = error_of({{"gainn", "1", mark(11, 5)}, {"count", "x", mark(12, 5)}});
  EXPECT_NE(e.find("sensors[0].params.gainn: unknown"), std::string::npos) << e;
  EXPECT_NE(e.find("sensors[0].params.count: expected an integer"), std::string::npos) << e;
  EXPECT_NE(e.find("missing required parameter 'target'"), std::string::npos) << e;
  EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 2) << e;
}

TEST(ParamValidation, MarksPrintWhatIsKnown) {
  EXPECT_EQ(format_mark(scene::SourceMark{"a.yaml", 3, 4}), "a.yaml:3:4");
  EXPECT_EQ(format_mark(scene::SourceMark{"a.yaml", 3, 0}), "a.yaml:3");
  EXPECT_EQ(format_mark(scene::SourceMark{"a.yaml", 0, 0}), "a.yaml");
  EXPECT_EQ(format_mark(scene::SourceMark{}), "");
  const ParamOwner no_mark{"controller", "the controller", {}};
  try {
    validate_params(points_plugin(), {}, no_mark);
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("controller (the controller): missing required parameter 'target'", 0), 0u)
        << e.what();
  }
}

}  // namespace
}  // namespace servosim::loader
