// The Scene model's own helpers: SourceMark::str, Gain::at, find_*, SceneError.
#include "servosim/scene/scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "servosim/scene/scene_error.hpp"

namespace servosim::scene {
namespace {

TEST(SourceMark, PrintsFileLineColumn) {
  EXPECT_EQ((SourceMark{"scenes/x.yaml", 12, 5}.str()), "scenes/x.yaml:12:5");
  EXPECT_EQ((SourceMark{"scenes/x.yaml", 0, 0}.str()), "scenes/x.yaml");
}

TEST(SceneError, KeepsItsPartsAndComposesWhat) {
  const SceneError e(SourceMark{"scenes/x.yaml", 12, 5}, "controller.gain",
                     "expected a number or a map {adaptive: ...}, got 'fast'");
  EXPECT_STREQ(e.what(), "scenes/x.yaml:12:5: controller.gain: expected a number or a map {adaptive: ...}, got 'fast'");
  EXPECT_EQ(e.mark().line, 12);
  EXPECT_EQ(e.mark().column, 5);
  EXPECT_EQ(e.key(), "controller.gain");
  EXPECT_EQ(e.detail(), "expected a number or a map {adaptive: ...}, got 'fast'");
  const SceneError whole_file(SourceMark{"a.yaml", 0, 0}, "", "no such file");
  EXPECT_STREQ(whole_file.what(), "a.yaml: no such file");
  const std::runtime_error& base = e;  // catchable as a runtime_error
  EXPECT_NE(std::string(base.what()).find("controller.gain"), std::string::npos);
}

TEST(SceneError, IncludeNotesFollowOnePerLineAtMostNineShown) {
  const SceneError e(SourceMark{"common/w.yaml", 3, 5}, "seed", "expected an integer",
                     {SourceMark{"b.yaml", 1, 10}, SourceMark{"top.yaml", 2, 10}});
  EXPECT_STREQ(e.what(), "common/w.yaml:3:5: seed: expected an integer\n  included from b.yaml:1:10\n"
                         "  included from top.yaml:2:10");
  std::vector<SourceMark> chain;
  for (int i = 0; i < 15; ++i) chain.push_back(SourceMark{"f" + std::to_string(i) + ".yaml", 1, 10});
  const std::string long_chain = SceneError(SourceMark{"x.yaml", 1, 1}, "", "d", chain).what();
  EXPECT_NE(long_chain.find("included from f7.yaml:1:10\n  ... (6 more)\n  included from f14.yaml:1:10"),
            std::string::npos)
      << long_chain;
  EXPECT_EQ(long_chain.find("f8.yaml"), std::string::npos);
}

TEST(SceneError, WhatANodeHoldsIsEscapedInEveryPart) {
  // Whatever reaches a SceneError, its message prints as text: control
  // characters (but the detail's newlines) and bytes that are not UTF-8 as
  // \xNN, the key path cut.
  const SceneError e(SourceMark{"a\x1b[31m.yaml", 1, 2}, "k\x01" + std::string(300, 'k'), "got '\xff\t'");
  const std::string what = e.what();
  EXPECT_EQ(what.rfind("a\\x1B[31m.yaml:1:2: k\\x01kkk", 0), 0u) << what;
  EXPECT_NE(what.find("...: got '\\xFF\\x09'"), std::string::npos) << what;
  EXPECT_EQ(e.detail(), "got '\\xFF\\x09'");
  EXPECT_LT(e.key().size(), 200u);
}

TEST(Gain, ConstantIgnoresTheError) {
  Gain g;
  g.constant = 0.7;
  EXPECT_EQ(g.at(0.0), 0.7);
  EXPECT_EQ(g.at(123.0), 0.7);
}

TEST(Gain, AdaptiveHasItsLimitsAndInitialSlope) {
  Gain g;
  g.adaptive = true;
  g.l0 = 4.0;
  g.linf = 0.4;
  g.slope0 = 30.0;
  EXPECT_NEAR(g.at(0.0), 4.0, 1e-15);     // lambda(0) = l0
  EXPECT_NEAR(g.at(1e3), 0.4, 1e-12);     // lambda(inf) = linf
  const double h = 1e-7;                  // lambda'(0) = -slope0
  EXPECT_NEAR((g.at(h) - g.at(0.0)) / h, -30.0, 1e-4);
  // The formula of docs/scene-format.md at one point, written out.
  EXPECT_NEAR(g.at(0.05), 3.6 * std::exp(-30.0 * 0.05 / 3.6) + 0.4, 1e-15);
  // Decreasing in |e|.
  EXPECT_GT(g.at(0.01), g.at(0.02));
}

TEST(Scene, FindsByName) {
  Scene s;
  s.bodies.push_back(Body{});
  s.bodies.back().name = "a";
  s.bodies.push_back(Body{});
  s.bodies.back().name = "b";
  s.targets.push_back(Target{});
  s.targets.back().name = "t";
  s.cameras.push_back(Camera{});
  s.cameras.back().name = "c";
  s.sensors.push_back(Sensor{});
  s.sensors.back().name = "s";
  ASSERT_NE(s.find_body("b"), nullptr);
  EXPECT_EQ(s.find_body("b"), &s.bodies[1]);
  EXPECT_EQ(s.find_body("c"), nullptr);
  EXPECT_EQ(s.find_target("t"), &s.targets[0]);
  EXPECT_EQ(s.find_target("a"), nullptr);
  EXPECT_EQ(s.find_camera("c"), &s.cameras[0]);
  EXPECT_EQ(s.find_camera("t"), nullptr);
  EXPECT_EQ(s.find_sensor("s"), &s.sensors[0]);
  EXPECT_EQ(s.find_sensor("x"), nullptr);
}

}  // namespace
}  // namespace servosim::scene
