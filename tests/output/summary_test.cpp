#include "servosim/output/summary.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "test_files.hpp"

namespace servosim::output {
namespace {

std::string temp_path(const std::string& name) { return test::temp_path("summary_test", name); }
using test::read_file;

Summary sample() {
  Summary s;
  s.converged = true;
  s.reason = stop_reason::converged;
  s.message = "|e| = 9.1e-07 < 1e-06";
  s.iterations = 431;
  s.time_s = 17.24;
  s.final_error_norm = 9.1e-7;
  s.final_translation_error_m = 1.5e-8;
  s.final_rotation_error_deg = 2.0e-6;
  s.scene = "four_points";
  s.seed = 42;
  s.controller = "task_regulator";
  s.sensors = {"points", "pose3d"};
  s.extra["lambda0"] = 0.5;
  s.extra["rank_drops"] = 3;
  s.extra["mode"] = "ideal";
  s.extra["saturated"] = false;
  s.extra["unknown"] = std::numeric_limits<double>::quiet_NaN();
  return s;
}

TEST(Summary, JsonFieldsInFixedOrder) {
  const std::string text = summary_to_json(sample());
  const auto j = nlohmann::ordered_json::parse(text);
  std::vector<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.push_back(k);
  const std::vector<std::string> expected = {"format",
                                             "version",
                                             "converged",
                                             "reason",
                                             "message",
                                             "iterations",
                                             "time_s",
                                             "final_error_norm",
                                             "final_translation_error_m",
                                             "final_rotation_error_deg",
                                             "scene",
                                             "seed",
                                             "plugins",
                                             "extra"};
  EXPECT_EQ(keys, expected);
  EXPECT_EQ(j["converged"], true);
  EXPECT_EQ(j["reason"], "converged");
  EXPECT_EQ(j["iterations"], 431);
  EXPECT_EQ(j["time_s"].get<double>(), 17.24);
  EXPECT_EQ(j["final_error_norm"].get<double>(), 9.1e-7);
  EXPECT_EQ(j["final_rotation_error_deg"].get<double>(), 2.0e-6);
  EXPECT_EQ(j["seed"], 42u);
  EXPECT_EQ(j["plugins"]["controller"], "task_regulator");
  EXPECT_EQ(j["plugins"]["sensors"], (nlohmann::ordered_json{"points", "pose3d"}));
  EXPECT_EQ(j["extra"]["rank_drops"], 3);
  EXPECT_TRUE(j["extra"]["rank_drops"].is_number_integer());
  EXPECT_EQ(j["extra"]["mode"], "ideal");
  EXPECT_EQ(j["extra"]["saturated"], false);
  EXPECT_TRUE(j["extra"]["unknown"].is_null());
  // extra is sorted by key
  std::vector<std::string> extra_keys;
  for (const auto& [k, v] : j["extra"].items()) extra_keys.push_back(k);
  EXPECT_EQ(extra_keys, (std::vector<std::string>{"lambda0", "mode", "rank_drops", "saturated", "unknown"}));
}

TEST(Summary, WritesSameBytesAndReadsBack) {
  const Summary s = sample();
  const std::string a = temp_path("a.json"), b = temp_path("b.json");
  write_summary_json(s, a);
  write_summary_json(s, b);
  EXPECT_EQ(read_file(a), read_file(b));
  const Summary back = read_summary_json(a);
  EXPECT_EQ(back, s);
  EXPECT_EQ(back.sensors, s.sensors);
  EXPECT_TRUE(std::holds_alternative<std::int64_t>(back.extra.at("rank_drops").value()));
  EXPECT_TRUE(std::isnan(std::get<double>(back.extra.at("unknown").value())));
}

TEST(Summary, UnknownNumbersAreNull) {
  Summary s;
  s.reason = stop_reason::plugin_error;
  s.message = "points: feature 3 left the image";
  const auto j = nlohmann::json::parse(summary_to_json(s));
  EXPECT_EQ(j["converged"], false);
  EXPECT_TRUE(j["final_error_norm"].is_null());
  EXPECT_TRUE(j["time_s"].is_null());
  EXPECT_EQ(j["message"], "points: feature 3 left the image");
  EXPECT_EQ(parse_summary_json(summary_to_json(s)), s);
}

TEST(Summary, RejectsEmptyReasonAndBadFiles) {
  Summary s;
  EXPECT_THROW(summary_to_json(s), std::invalid_argument);
  EXPECT_THROW(parse_summary_json("{", "x.json"), std::runtime_error);
  EXPECT_THROW(parse_summary_json("[]", "x.json"), std::runtime_error);
  s.reason = stop_reason::max_iterations;
  auto j = nlohmann::json::parse(summary_to_json(s));
  j.erase("iterations");
  try {
    parse_summary_json(j.dump(), "run/summary.json");
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("run/summary.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'iterations'"), std::string::npos) << e.what();
  }
  j = nlohmann::json::parse(summary_to_json(s));
  j["version"] = 99;
  EXPECT_THROW(parse_summary_json(j.dump()), std::runtime_error);
  EXPECT_THROW(write_summary_json(s, "/nonexistent-dir/summary.json"), std::runtime_error);
}

}  // namespace
}  // namespace servosim::output
