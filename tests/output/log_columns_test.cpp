#include "servosim/output/log_columns.hpp"

#include <gtest/gtest.h>

#include <string>

#include "read_file.hpp"

namespace servosim::output {
namespace {

std::vector<std::string> names(const std::vector<Column>& cols) {
  std::vector<std::string> out;
  for (const Column& c : cols) out.push_back(c.name);
  return out;
}

TEST(LogColumns, StandardLayout) {
  const std::vector<Column> cols = standard_columns({"x1", "y1"});
  const std::vector<std::string> expected = {
      "iteration", "time",    "error_norm", "lambda",   "v_x",     "v_y",     "v_z",
      "w_x",       "w_y",     "w_z",        "cam_x",    "cam_y",   "cam_z",   "cam_tux",
      "cam_tuy",   "cam_tuz", "s_x1",       "sstar_x1", "e_x1",    "s_y1",    "sstar_y1",
      "e_y1",      "rank",    "cond",       "stability_min_eig"};
  EXPECT_EQ(names(cols), expected);
  for (const Column& c : cols) {
    const bool integer = c.name == "iteration" || c.name == "rank";
    EXPECT_EQ(c.type, integer ? ColumnType::integer : ColumnType::real) << c.name;
  }
  EXPECT_EQ(RunLog(cols).num_columns(), expected.size());
}

TEST(LogColumns, RejectsDuplicateFeatureNames) {
  EXPECT_THROW(standard_columns({"x1", "x1"}), std::invalid_argument);
  EXPECT_THROW(standard_columns({"bad name"}), std::invalid_argument);
}

// docs/outputs.md names every column the layout has.
TEST(LogColumns, DocumentedInOutputsMd) {
  const std::string doc = test::read_file(std::string(SERVOSIM_DOCS_DIR) + "/outputs.md");
  ASSERT_FALSE(doc.empty()) << "cannot read docs/outputs.md";
  for (const Column& c : standard_columns({})) EXPECT_NE(doc.find("`" + c.name + "`"), std::string::npos) << c.name;
  for (const char* pattern : {"`s_<name>`", "`sstar_<name>`", "`e_<name>`"})
    EXPECT_NE(doc.find(pattern), std::string::npos) << pattern;
}

}  // namespace
}  // namespace servosim::output
