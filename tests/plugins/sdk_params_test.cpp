// The text forms of plugin parameters (servosim/sdk_params.hpp).
#include "servosim/sdk_params.hpp"

#include <gtest/gtest.h>

namespace servosim::sdk {
namespace {

TEST(SdkParams, NumbersAreFiniteDoublesOfTheWholeText) {
  EXPECT_EQ(parse_number("0.5"), 0.5);
  EXPECT_EQ(parse_number(" -1e-3 "), -1e-3);
  EXPECT_EQ(parse_number("+2"), 2.0);
  EXPECT_EQ(parse_number("3"), 3.0);
  for (const char* bad : {"", " ", "abc", "1.0x", "1,5", "nan", "inf", "-inf", "1e999", "0x10", "++1"})
    EXPECT_FALSE(parse_number(bad).has_value()) << bad;
}

TEST(SdkParams, IntegersHaveNoFractionNoExponent) {
  EXPECT_EQ(parse_integer("3"), 3);
  EXPECT_EQ(parse_integer(" -12 "), -12);
  EXPECT_EQ(parse_integer("+7"), 7);
  EXPECT_EQ(parse_integer("9223372036854775807"), INT64_MAX);
  for (const char* bad : {"", "3.0", "1e3", "three", "99999999999999999999", "0x10", "3 4"})
    EXPECT_FALSE(parse_integer(bad).has_value()) << bad;
}

TEST(SdkParams, Bools) {
  for (const char* t : {"true", "True", "TRUE", "yes", "on", "1"}) EXPECT_EQ(parse_bool(t), true) << t;
  for (const char* f : {"false", "False", "no", "off", "0"}) EXPECT_EQ(parse_bool(f), false) << f;
  for (const char* bad : {"", "2", "truee", "y", "nope"}) EXPECT_FALSE(parse_bool(bad).has_value()) << bad;
}

TEST(SdkParams, NumberLists) {
  EXPECT_EQ(parse_number_list("[1, 2.5, 3]"), (std::vector<double>{1, 2.5, 3}));
  EXPECT_EQ(parse_number_list(" [ -1 ] "), (std::vector<double>{-1}));
  EXPECT_EQ(parse_number_list("[]"), (std::vector<double>{}));
  EXPECT_EQ(parse_number_list("[ ]"), (std::vector<double>{}));
  for (const char* bad : {"", "1, 2", "[1, 2", "1, 2]", "[1,,2]", "[1, ]", "[a]", "[1 2]"})
    EXPECT_FALSE(parse_number_list(bad).has_value()) << bad;
}

TEST(SdkParams, StringListsWithQuotes) {
  EXPECT_EQ(parse_string_list("[a, b]"), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(parse_string_list("[ a b , c ]"), (std::vector<std::string>{"a b", "c"}));
  EXPECT_EQ(parse_string_list("['x, y', \"z\"]"), (std::vector<std::string>{"x, y", "z"}));
  EXPECT_EQ(parse_string_list("['']"), (std::vector<std::string>{""}));
  EXPECT_EQ(parse_string_list("[]"), (std::vector<std::string>{}));
  for (const char* bad : {"a, b", "[a,,b]", "[a, ]", "['open]", "['a' b]", "[", "]"})
    EXPECT_FALSE(parse_string_list(bad).has_value()) << bad;
}

TEST(SdkParams, ValidityByType) {
  EXPECT_TRUE(is_valid_value(SERVOSIM_PARAM_NUMBER, "1.5"));
  EXPECT_TRUE(is_valid_value(SERVOSIM_PARAM_NUMBER, "2"));
  EXPECT_FALSE(is_valid_value(SERVOSIM_PARAM_INTEGER, "1.5"));
  EXPECT_TRUE(is_valid_value(SERVOSIM_PARAM_STRING, ""));
  EXPECT_TRUE(is_valid_value(SERVOSIM_PARAM_BOOL, "off"));
  EXPECT_FALSE(is_valid_value(SERVOSIM_PARAM_NUMBER_LIST, "[x]"));
  EXPECT_TRUE(is_valid_value(SERVOSIM_PARAM_STRING_LIST, "[x]"));
  EXPECT_FALSE(is_valid_value(99, "1"));
  EXPECT_STREQ(expected_form(SERVOSIM_PARAM_NUMBER), "a number");
  EXPECT_STREQ(expected_form(SERVOSIM_PARAM_INTEGER), "an integer");
}

TEST(SdkParams, Names) {
  EXPECT_TRUE(is_valid_name("camera_points2"));
  for (const char* bad : {"", "Camera", "camera-points", "a b", "é"}) EXPECT_FALSE(is_valid_name(bad)) << bad;
  EXPECT_TRUE(is_valid_param_name("L_hat_depth"));
  EXPECT_TRUE(is_valid_param_name("_x"));
  for (const char* bad : {"", "2x", "a-b", "a.b"}) EXPECT_FALSE(is_valid_param_name(bad)) << bad;
}

}  // namespace
}  // namespace servosim::sdk
