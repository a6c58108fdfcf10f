// The text forms of plugin parameters (servosim_param_type), parsed one way
// for everyone: the SDK inside a plugin and the host's loader, which checks a
// scene's values before create(). Header-only, locale-independent.
//
//   number       "0.5", "-1e-3"            finite doubles
//   integer      "3", "-12"                64-bit, no fraction, no exponent
//   bool         true/false, yes/no, on/off, 1/0 (any case)
//   string       any text, as given
//   number list  "[1, 2.5, 3]", "[]"       brackets required
//   string list  "[a, 'b c', \"d, e\"]"     brackets required; items may be quoted
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "servosim/abi_names.hpp"
#include "servosim/plugin_abi.h"

namespace servosim::sdk {

namespace detail {

inline std::string_view trim(std::string_view text) {
  const auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
  while (!text.empty() && is_space(text.front())) text.remove_prefix(1);
  while (!text.empty() && is_space(text.back())) text.remove_suffix(1);
  return text;
}

inline char lower(char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; }

inline bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (lower(a[i]) != lower(b[i])) return false;
  return true;
}

// The inside of "[ ... ]", or nullopt when the brackets are missing.
inline std::optional<std::string_view> list_body(std::string_view text) {
  text = trim(text);
  if (text.size() < 2 || text.front() != '[' || text.back() != ']') return std::nullopt;
  return trim(text.substr(1, text.size() - 2));
}

}  // namespace detail

inline std::optional<double> parse_number(std::string_view text) {
  text = detail::trim(text);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return std::nullopt;
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

inline std::optional<int64_t> parse_integer(std::string_view text) {
  text = detail::trim(text);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return std::nullopt;
  int64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

inline std::optional<bool> parse_bool(std::string_view text) {
  text = detail::trim(text);
  for (const char* t : {"true", "yes", "on", "1"})
    if (detail::iequals(text, t)) return true;
  for (const char* f : {"false", "no", "off", "0"})
    if (detail::iequals(text, f)) return false;
  return std::nullopt;
}

inline std::optional<std::vector<double>> parse_number_list(std::string_view text) {
  const auto body = detail::list_body(text);
  if (!body) return std::nullopt;
  std::vector<double> values;
  if (body->empty()) return values;
  std::string_view rest = *body;
  while (true) {
    const std::size_t comma = rest.find(',');
    const auto value = parse_number(rest.substr(0, comma));
    if (!value) return std::nullopt;
    values.push_back(*value);
    if (comma == std::string_view::npos) break;
    rest.remove_prefix(comma + 1);
  }
  return values;
}

inline std::optional<std::vector<std::string>> parse_string_list(std::string_view text) {
  const auto body = detail::list_body(text);
  if (!body) return std::nullopt;
  std::vector<std::string> values;
  if (body->empty()) return values;
  std::string_view rest = *body;
  while (true) {
    rest = detail::trim(rest);
    std::string item;
    if (!rest.empty() && (rest.front() == '\'' || rest.front() == '"')) {
      const char quote = rest.front();
      const std::size_t close = rest.find(quote, 1);
      if (close == std::string_view::npos) return std::nullopt;
      item = std::string(rest.substr(1, close - 1));
      rest = detail::trim(rest.substr(close + 1));
      if (!rest.empty() && rest.front() != ',') return std::nullopt;
    } else {
      const std::size_t comma = rest.find(',');
      item = std::string(detail::trim(rest.substr(0, comma)));
      if (item.empty()) return std::nullopt;
      rest = comma == std::string_view::npos ? std::string_view() : rest.substr(comma);
    }
    values.push_back(std::move(item));
    if (rest.empty()) break;
    rest.remove_prefix(1);  // the comma
    if (detail::trim(rest).empty()) return std::nullopt;  // "[a, ]"
  }
  return values;
}

// "a number", "an integer", ...: what a value of `type` must look like.
inline const char* expected_form(int32_t type) {
  switch (type) {
    case SERVOSIM_PARAM_NUMBER: return "a number";
    case SERVOSIM_PARAM_INTEGER: return "an integer";
    case SERVOSIM_PARAM_BOOL: return "a bool (true/false)";
    case SERVOSIM_PARAM_STRING: return "a string";
    case SERVOSIM_PARAM_NUMBER_LIST: return "a list of numbers, e.g. [1, 2.5]";
    case SERVOSIM_PARAM_STRING_LIST: return "a list of strings, e.g. [a, b]";
    default: return "a value of an unknown type";
  }
}

// True when `text` is a valid value of `type`.
inline bool is_valid_value(int32_t type, std::string_view text) {
  switch (type) {
    case SERVOSIM_PARAM_NUMBER: return parse_number(text).has_value();
    case SERVOSIM_PARAM_INTEGER: return parse_integer(text).has_value();
    case SERVOSIM_PARAM_BOOL: return parse_bool(text).has_value();
    case SERVOSIM_PARAM_STRING: return true;
    case SERVOSIM_PARAM_NUMBER_LIST: return parse_number_list(text).has_value();
    case SERVOSIM_PARAM_STRING_LIST: return parse_string_list(text).has_value();
    default: return false;
  }
}

// Plugin and parameter names: [a-z0-9_]+.
inline bool is_valid_name(std::string_view name) {
  if (name.empty()) return false;
  for (char c : name)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  return true;
}

// Parameter names: [A-Za-z_][A-Za-z0-9_]*.
inline bool is_valid_param_name(std::string_view name) {
  if (name.empty() || (name.front() >= '0' && name.front() <= '9')) return false;
  for (char c : name)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_')) return false;
  return true;
}

}  // namespace servosim::sdk
