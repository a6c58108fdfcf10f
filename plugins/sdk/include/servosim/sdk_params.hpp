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
//   integer list "[1, -2, 3]"              brackets required
//   choice       one of the spec's '|'-separated choices, exactly
//
// check_value() applies a whole servosim_param_spec (type, choices, bounds,
// list length); the host checks a scene's values with it before create()
// and the SDK again inside the plugin, so both give the same answer.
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

inline std::optional<std::vector<int64_t>> parse_integer_list(std::string_view text) {
  const auto body = detail::list_body(text);
  if (!body) return std::nullopt;
  std::vector<int64_t> values;
  if (body->empty()) return values;
  std::string_view rest = *body;
  while (true) {
    const std::size_t comma = rest.find(',');
    const auto value = parse_integer(rest.substr(0, comma));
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
    case SERVOSIM_PARAM_INTEGER_LIST: return "a list of integers, e.g. [1, 2]";
    case SERVOSIM_PARAM_CHOICE: return "one of the declared choices";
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
    case SERVOSIM_PARAM_INTEGER_LIST: return parse_integer_list(text).has_value();
    case SERVOSIM_PARAM_CHOICE: return true;  // checked against the spec's choices by check_value()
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

// --- whole specs: choices, bounds, list lengths ----------------------------

// The '|'-separated choices of a SERVOSIM_PARAM_CHOICE spec ("a|b" -> a, b);
// empty for NULL.
inline std::vector<std::string_view> split_choices(const char* choices) {
  std::vector<std::string_view> out;
  if (!choices) return out;
  std::string_view rest(choices);
  while (true) {
    const std::size_t bar = rest.find('|');
    out.push_back(rest.substr(0, bar));
    if (bar == std::string_view::npos) break;
    rest.remove_prefix(bar + 1);
  }
  return out;
}

namespace detail {

inline bool is_numeric_type(int32_t type) {
  return type == SERVOSIM_PARAM_NUMBER || type == SERVOSIM_PARAM_INTEGER || type == SERVOSIM_PARAM_NUMBER_LIST ||
         type == SERVOSIM_PARAM_INTEGER_LIST;
}

inline bool is_list_type(int32_t type) {
  return type == SERVOSIM_PARAM_NUMBER_LIST || type == SERVOSIM_PARAM_STRING_LIST ||
         type == SERVOSIM_PARAM_INTEGER_LIST;
}

// Shortest text of a bound: "0.5", "1e-06", "100".
inline std::string number_text(double v) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);
  return ec == std::errc() ? std::string(buffer, end) : std::string("?");
}

inline bool within(const servosim_param_spec& spec, double v) {
  const int32_t f = spec.flags;
  if (f & SERVOSIM_PARAM_HAS_MIN) {
    if ((f & SERVOSIM_PARAM_MIN_EXCLUSIVE) ? !(v > spec.min_value) : !(v >= spec.min_value)) return false;
  }
  if (f & SERVOSIM_PARAM_HAS_MAX) {
    if ((f & SERVOSIM_PARAM_MAX_EXCLUSIVE) ? !(v < spec.max_value) : !(v <= spec.max_value)) return false;
  }
  return true;
}

}  // namespace detail

// The bounds of a numeric spec in words: "> 0", ">= 0 and <= 1", "" when none.
inline std::string bounds_text(const servosim_param_spec& spec) {
  std::string out;
  const int32_t f = spec.flags;
  if (f & SERVOSIM_PARAM_HAS_MIN)
    out += std::string((f & SERVOSIM_PARAM_MIN_EXCLUSIVE) ? "> " : ">= ") + detail::number_text(spec.min_value);
  if (f & SERVOSIM_PARAM_HAS_MAX)
    out += std::string(out.empty() ? "" : " and ") + ((f & SERVOSIM_PARAM_MAX_EXCLUSIVE) ? "< " : "<= ") +
           detail::number_text(spec.max_value);
  return out;
}

// The list length of a list spec in words: "6 items", "2 to 4 items", "at least 1 item", "".
inline std::string items_text(const servosim_param_spec& spec) {
  const int32_t lo = spec.min_items, hi = spec.max_items;
  const auto items = [](int32_t n) { return std::to_string(n) + (n == 1 ? " item" : " items"); };
  if (lo > 0 && hi > 0) return lo == hi ? items(lo) : std::to_string(lo) + " to " + items(hi);
  if (lo > 0) return "at least " + items(lo);
  if (hi > 0) return "at most " + items(hi);
  return "";
}

// Everything a value must be, in words, for messages and listings:
// "a number > 0", "one of: current, desired, mean", "a list of 6 numbers".
inline std::string constraint_text(const servosim_param_spec& spec) {
  if (spec.type == SERVOSIM_PARAM_CHOICE) {
    std::string out = "one of: ";
    const auto choices = split_choices(spec.choices);
    for (std::size_t i = 0; i < choices.size(); ++i) out += (i ? ", " : "") + std::string(choices[i]);
    return out;
  }
  const std::string bounds = bounds_text(spec);
  if (!detail::is_list_type(spec.type)) return std::string(expected_form(spec.type)) + (bounds.empty() ? "" : " " + bounds);
  const char* noun = spec.type == SERVOSIM_PARAM_NUMBER_LIST    ? "numbers"
                     : spec.type == SERVOSIM_PARAM_INTEGER_LIST ? "integers"
                                                                : "strings";
  const int32_t lo = spec.min_items, hi = spec.max_items;
  std::string count;
  if (lo > 0 && hi > 0) count = lo == hi ? std::to_string(lo) + " " : std::to_string(lo) + " to " + std::to_string(hi) + " ";
  else if (lo > 0) count = "at least " + std::to_string(lo) + " ";
  else if (hi > 0) count = "at most " + std::to_string(hi) + " ";
  std::string out = count.empty() ? std::string(expected_form(spec.type)) : "a list of " + count + noun + " [a, b, ...]";
  if (!bounds.empty()) out += " (each " + bounds + ")";
  return out;
}

// "" when `text` is a valid value of `spec`, else what is wrong with it, e.g.
// "expected one of: current, desired, mean; got 'curent' (did you mean ...)"
// is left to the caller: this says "expected <constraint_text>, got '<text>'"
// or, for a list, which item is out of bounds.
inline std::string check_value(const servosim_param_spec& spec, std::string_view text) {
  const std::string got = ", got '" + std::string(text) + "'";
  if (!is_valid_value(spec.type, text)) return "expected " + constraint_text(spec) + got;
  const auto out_of_bounds = [&](double v, std::size_t item, bool list) -> std::string {
    if (detail::within(spec, v)) return "";
    return list ? "item " + std::to_string(item) + " (" + detail::number_text(v) + ") must be " + bounds_text(spec) +
                      got
                : "expected " + constraint_text(spec) + got;
  };
  const auto count_ok = [&](std::size_t n) {
    return !(spec.min_items > 0 && n < static_cast<std::size_t>(spec.min_items)) &&
           !(spec.max_items > 0 && n > static_cast<std::size_t>(spec.max_items));
  };
  const auto wrong_count = [&](std::size_t n) {
    return "expected " + constraint_text(spec) + ", got " + std::to_string(n) + (n == 1 ? " item" : " items");
  };
  switch (spec.type) {
    case SERVOSIM_PARAM_NUMBER: return out_of_bounds(*parse_number(text), 0, false);
    case SERVOSIM_PARAM_INTEGER: return out_of_bounds(static_cast<double>(*parse_integer(text)), 0, false);
    case SERVOSIM_PARAM_CHOICE:
      for (const std::string_view c : split_choices(spec.choices))
        if (detail::trim(text) == c) return "";
      return "expected " + constraint_text(spec) + got;
    case SERVOSIM_PARAM_NUMBER_LIST: {
      const auto values = *parse_number_list(text);
      if (!count_ok(values.size())) return wrong_count(values.size());
      for (std::size_t i = 0; i < values.size(); ++i)
        if (auto p = out_of_bounds(values[i], i, true); !p.empty()) return p;
      return "";
    }
    case SERVOSIM_PARAM_INTEGER_LIST: {
      const auto values = *parse_integer_list(text);
      if (!count_ok(values.size())) return wrong_count(values.size());
      for (std::size_t i = 0; i < values.size(); ++i)
        if (auto p = out_of_bounds(static_cast<double>(values[i]), i, true); !p.empty()) return p;
      return "";
    }
    case SERVOSIM_PARAM_STRING_LIST: {
      const auto n = parse_string_list(text)->size();
      return count_ok(n) ? "" : wrong_count(n);
    }
    default: return "";
  }
}

// The problems of a declaration (not of a scene's value), "" when none: an
// unknown type, a choice spec without choices or with an empty or repeated
// choice, bounds on a type that has none, min > max, list lengths on a
// non-list, a default that check_value() refuses.
inline std::string check_spec(const servosim_param_spec& spec) {
  if (!is_known_param_type(spec.type)) return "unknown type " + std::to_string(spec.type);
  std::string problems;
  const auto add = [&](const std::string& p) { problems += (problems.empty() ? "" : "; ") + p; };
  if (spec.type == SERVOSIM_PARAM_CHOICE) {
    const auto choices = split_choices(spec.choices);
    if (!spec.choices || choices.empty()) add("a choice parameter without choices");
    for (std::size_t i = 0; i < choices.size(); ++i) {
      if (choices[i].empty() || detail::trim(choices[i]) != choices[i])
        add("choice " + std::to_string(i) + " is empty or has spaces around it");
      for (std::size_t j = 0; j < i; ++j)
        if (choices[j] == choices[i]) add("choice '" + std::string(choices[i]) + "' is declared twice");
    }
  } else if (spec.choices) {
    add("choices given for a " + std::string(param_type_name(spec.type)) + " parameter");
  }
  if (spec.flags & ~int32_t{15}) add("unknown flags " + std::to_string(spec.flags));
  if ((spec.flags & (SERVOSIM_PARAM_HAS_MIN | SERVOSIM_PARAM_HAS_MAX)) && !detail::is_numeric_type(spec.type))
    add("bounds on a " + std::string(param_type_name(spec.type)) + " parameter");
  if (((spec.flags & SERVOSIM_PARAM_HAS_MIN) && !std::isfinite(spec.min_value)) ||
      ((spec.flags & SERVOSIM_PARAM_HAS_MAX) && !std::isfinite(spec.max_value)))
    add("a bound is not finite");
  if ((spec.flags & SERVOSIM_PARAM_HAS_MIN) && (spec.flags & SERVOSIM_PARAM_HAS_MAX) &&
      spec.min_value > spec.max_value)
    add("min " + detail::number_text(spec.min_value) + " > max " + detail::number_text(spec.max_value));
  if ((spec.min_items != 0 || spec.max_items != 0) && !detail::is_list_type(spec.type))
    add("a list length on a " + std::string(param_type_name(spec.type)) + " parameter");
  if (spec.min_items < 0 || spec.max_items < 0 || (spec.max_items > 0 && spec.min_items > spec.max_items))
    add("invalid list length " + std::to_string(spec.min_items) + ".." + std::to_string(spec.max_items));
  if (problems.empty() && spec.default_value) {
    const std::string p = check_value(spec, spec.default_value);
    if (!p.empty()) add("default: " + p);
  }
  return problems;
}

}  // namespace servosim::sdk
