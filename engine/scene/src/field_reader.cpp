#include "field_reader.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <utility>

#include "echo.hpp"
#include "scene_file.hpp"
#include "servosim/scene/limits.hpp"
#include "servosim/scene/suggest.hpp"

namespace servosim::scene::detail {

std::string child_path(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string index_path(const std::string& path, std::size_t index) {
  return path + "[" + std::to_string(index) + "]";
}

std::string describe(const YamlNode& node) {
  switch (node.kind) {
    case YamlNode::Kind::Null: return "nothing";
    case YamlNode::Kind::Scalar:
      return node.plain ? echoed(node.scalar) : "the quoted string \"" + printable(node.scalar) + "\"";
    case YamlNode::Kind::Sequence: return "a list";
    case YamlNode::Kind::Map: return "a map";
  }
  return "?";
}

void fail(const SourceMark& mark, const std::string& path, const std::string& detail) {
  throw SceneError(mark, path, detail);
}

void fail_expected(const YamlNode& node, const std::string& path, const std::string& expected) {
  fail(node.mark, path, "expected " + expected + ", got " + describe(node));
}

namespace {

// A key's case is a typo like any other ("FX" for "fx").
std::size_t key_distance(const std::string& a, const std::string& b) {
  return edit_distance(a, b, LetterCase::Ignored);
}

std::string quoted_list(const std::vector<std::string>& names, const std::string& last_separator) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += i + 1 == names.size() ? last_separator : ", ";
    out += "'" + names[i] + "'";
  }
  return out;
}

}  // namespace

std::string suggest_key(const std::string& key, const std::vector<std::string>& allowed) {
  // Nothing near a key this long: no edit distance is computed on it.
  constexpr std::size_t kLongest = 64;
  if (key.size() > kLongest) return allowed.empty() ? "no keys are allowed here" : "expected one of " + quoted_list(allowed, ", ");
  const std::size_t threshold = key.size() <= 3 ? 1 : key.size() <= 8 ? 2 : 3;
  std::size_t best = std::numeric_limits<std::size_t>::max();
  for (const std::string& candidate : allowed) best = std::min(best, key_distance(key, candidate));
  std::vector<std::string> near;
  for (const std::string& candidate : allowed) {
    const bool close = best <= threshold && key_distance(key, candidate) == best;
    const bool prefix = key.size() >= 3 && candidate.rfind(key, 0) == 0;
    if (close || prefix) near.push_back(candidate);
  }
  if (!near.empty()) return "did you mean " + quoted_list(near, " or ") + "?";
  if (allowed.empty()) return "no keys are allowed here";
  return "expected one of " + quoted_list(allowed, ", ");
}

MapView::MapView(const YamlNode& node, std::string path, std::vector<std::string> allowed)
    : node_(node), path_(std::move(path)) {
  if (node.kind != YamlNode::Kind::Map) fail_expected(node, path_, "a map");
  for (const YamlEntry& entry : node.entries) {
    if (std::find(allowed.begin(), allowed.end(), entry.key) != allowed.end()) continue;
    fail(entry.key_mark, path_of(entry.key), "unknown key " + echoed(entry.key) + "; " + suggest_key(entry.key, allowed));
  }
}

const YamlEntry* MapView::entry(const std::string& key) const { return node_.find(key); }

const YamlNode* MapView::find(const std::string& key) const {
  const YamlEntry* e = node_.find(key);
  return e == nullptr ? nullptr : &e->value;
}

const YamlNode& MapView::require(const std::string& key) const {
  const YamlNode* value = find(key);
  if (value == nullptr) fail(node_.mark, path_of(key), "missing required key '" + key + "'");
  return *value;
}

const std::vector<YamlNode>& read_list(const YamlNode& node, const std::string& path, const std::string& expected) {
  if (node.kind != YamlNode::Kind::Sequence) fail_expected(node, path, expected);
  return node.items;
}

std::string read_string(const YamlNode& node, const std::string& path) {
  if (node.kind != YamlNode::Kind::Scalar || node.scalar.empty()) fail_expected(node, path, "a non-empty string");
  return node.scalar;
}

std::string read_name(const YamlNode& node, const std::string& path) {
  const std::string name = read_string(node, path);
  const auto word = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  bool ok = word(name.front());
  for (char c : name) ok = ok && (word(c) || c == '-' || c == '.');
  if (!ok) fail_expected(node, path, "a name of letters, digits, '_', '-' and '.' starting with a letter, digit or '_'");
  if (name.size() > static_cast<std::size_t>(limits::kMaxNameLength))
    fail_expected(node, path, "a name of at most " + std::to_string(limits::kMaxNameLength) + " characters (this one has " +
                                  std::to_string(name.size()) + ")");
  return name;
}

namespace {

// The decimal exponent of the number `text` (digits, '.', 'e'): whether a
// value from_chars could not represent was too large (>= 0) or too small.
long decimal_magnitude(const std::string& text) {
  std::size_t i = 0;
  long before_point = 0, leading_zeros = 0;
  bool nonzero = false;
  for (; i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])); ++i)
    if (nonzero || text[i] != '0') {
      nonzero = true;
      ++before_point;
    }
  if (i < text.size() && text[i] == '.')
    for (++i; i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])); ++i) {
      if (nonzero) continue;
      if (text[i] == '0') ++leading_zeros;
      else nonzero = true;
    }
  long exponent = 0;
  if (i < text.size() && (text[i] == 'e' || text[i] == 'E')) {
    const char* first = text.data() + i + 1;
    if (first < text.data() + text.size() && *first == '+') ++first;
    const auto [ptr, ec] = std::from_chars(first, text.data() + text.size(), exponent);
    if (ec == std::errc::result_out_of_range) exponent = *first == '-' ? std::numeric_limits<long>::min() / 2
                                                                       : std::numeric_limits<long>::max() / 2;
    (void)ptr;
  }
  return (before_point > 0 ? before_point - 1 : -(leading_zeros + 1)) + exponent;
}

// "which is out of range (...)" for a number parsed as `value`.
std::string out_of_range(const YamlNode& node, double value) {
  const bool too_small = value == 0.0 || std::abs(value) < std::numeric_limits<double>::min();
  return "expected a" + std::string(too_small ? " number" : " finite number") + ", got " + describe(node) +
         ", which is out of range (" +
         (too_small ? "nonzero, but closer to 0 than 2.2e-308; write 0 for zero" : "beyond +-1.8e308") + ")";
}

}  // namespace

ParsedNumber parse_number_text(const YamlNode& node) {
  ParsedNumber out;
  if (node.kind != YamlNode::Kind::Scalar || !node.plain) return out;
  std::string text = node.scalar;
  double sign = 1.0;
  if (!text.empty() && (text.front() == '+' || text.front() == '-')) {
    sign = text.front() == '-' ? -1.0 : 1.0;
    text.erase(0, 1);
  }
  out.status = ParsedNumber::Status::Number;
  if (text == ".inf" || text == ".Inf" || text == ".INF") {
    out.value = sign * std::numeric_limits<double>::infinity();
    return out;
  }
  if (text == ".nan" || text == ".NaN" || text == ".NAN") {
    out.value = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  out.status = ParsedNumber::Status::NotANumber;
  if (text.empty() || text.front() == '+' || text.front() == '-') return out;
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value, std::chars_format::general);
  if (ptr != end) return out;
  if (ec == std::errc::result_out_of_range) {
    out.status = ParsedNumber::Status::OutOfRange;
    out.value = decimal_magnitude(text) >= 0 ? sign * std::numeric_limits<double>::infinity() : 0.0;
    return out;
  }
  if (ec != std::errc()) return out;
  out.value = sign * value;
  // A subnormal: nonzero, below the normal range; it has lost digits.
  out.status = value != 0.0 && std::abs(value) < std::numeric_limits<double>::min() ? ParsedNumber::Status::OutOfRange
                                                                                      : ParsedNumber::Status::Number;
  return out;
}

std::optional<double> parse_number(const YamlNode& node) {
  const ParsedNumber parsed = parse_number_text(node);
  if (parsed.status == ParsedNumber::Status::NotANumber) return std::nullopt;
  return parsed.value;
}

double read_number(const YamlNode& node, const std::string& path) {
  const ParsedNumber parsed = parse_number_text(node);
  if (parsed.status == ParsedNumber::Status::NotANumber) fail_expected(node, path, "a number");
  if (parsed.status == ParsedNumber::Status::OutOfRange) fail(node.mark, path, out_of_range(node, parsed.value));
  if (!std::isfinite(parsed.value)) fail_expected(node, path, "a finite number");
  return parsed.value;
}

double read_positive(const YamlNode& node, const std::string& path) {
  const double value = read_number(node, path);
  if (!(value > 0.0)) fail_expected(node, path, "a number > 0");
  return value;
}

std::string format_bound(double value) {
  // 1e4, not 10000: a power of ten (or a small multiple) reads better so.
  if (std::abs(value) >= 1000.0) {
    const int exponent = static_cast<int>(std::floor(std::log10(std::abs(value))));
    const double mantissa = value / std::pow(10.0, exponent);
    if (std::abs(mantissa - std::round(mantissa)) < 1e-9)
      return std::to_string(static_cast<long>(std::round(mantissa))) + "e" + std::to_string(exponent);
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", value);
  std::string out = buf;
  const std::size_t e = out.find('e');
  if (e == std::string::npos) return out;
  std::string exponent = out.substr(e + 1);
  const bool negative = exponent.front() == '-';
  if (exponent.front() == '-' || exponent.front() == '+') exponent.erase(0, 1);
  while (exponent.size() > 1 && exponent.front() == '0') exponent.erase(0, 1);
  return out.substr(0, e) + "e" + (negative ? "-" : "") + exponent;
}

namespace {

// "[low, high]", or "(0, high]" for a positive number.
std::string range_text(double low, double high, const std::string& unit, bool positive = false) {
  const bool open = positive && low == 0.0;
  return std::string("a number in ") + (open ? "(" : "[") + format_bound(low) + ", " + format_bound(high) + "]" +
         (unit.empty() ? "" : " " + unit);
}

}  // namespace

double read_number_in(const YamlNode& node, const std::string& path, double low, double high, const std::string& unit) {
  const double value = read_number(node, path);
  if (!(value >= low && value <= high)) fail_expected(node, path, range_text(low, high, unit));
  return value;
}

double read_positive_in(const YamlNode& node, const std::string& path, double low, double high,
                        const std::string& unit) {
  const double value = read_positive(node, path);
  if (!(value >= low && value <= high)) fail_expected(node, path, range_text(low, high, unit, true));
  return value;
}

long read_integer(const YamlNode& node, const std::string& path, long min, long max) {
  const std::string range = max == std::numeric_limits<long>::max()
                                ? "an integer >= " + std::to_string(min)
                                : "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  if (node.kind != YamlNode::Kind::Scalar || !node.plain) fail_expected(node, path, range);
  std::string_view text = node.scalar;
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  long value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ptr != end || ec != std::errc() || value < min || value > max) fail_expected(node, path, range);
  return value;
}

bool read_bool(const YamlNode& node, const std::string& path) {
  if (node.kind == YamlNode::Kind::Scalar && node.plain) {
    const std::string& t = node.scalar;
    if (t == "true" || t == "True" || t == "TRUE") return true;
    if (t == "false" || t == "False" || t == "FALSE") return false;
  }
  fail_expected(node, path, "true or false");
}

Vector3 read_vector3(const YamlNode& node, const std::string& path) {
  if (node.kind != YamlNode::Kind::Sequence) fail_expected(node, path, "a list of 3 numbers [x, y, z]");
  if (node.items.size() != 3)
    fail(node.mark, path, "expected a list of 3 numbers [x, y, z], got " + std::to_string(node.items.size()) +
                              (node.items.size() == 1 ? " element" : " elements"));
  Vector3 v;
  for (std::size_t i = 0; i < 3; ++i) v[static_cast<Eigen::Index>(i)] = read_number(node.items[i], index_path(path, i));
  return v;
}

Vector3 read_vector3_in(const YamlNode& node, const std::string& path, double bound, const std::string& unit) {
  const Vector3 v = read_vector3(node, path);
  for (std::size_t i = 0; i < 3; ++i)
    if (!(std::abs(v[static_cast<Eigen::Index>(i)]) <= bound))
      fail_expected(node.items[i], index_path(path, i), range_text(-bound, bound, unit));
  return v;
}

std::string resolve_path(const YamlNode& node, const std::string& written) {
  namespace fs = std::filesystem;
  const fs::path path(written);
  if (path.is_absolute()) return path.lexically_normal().string();
  std::error_code ec;
  const fs::path file = fs::absolute(node.mark.file, ec);
  return (file.parent_path() / path).lexically_normal().string();
}

std::string read_file_name(const YamlNode& node, const std::string& path, std::uintmax_t max_bytes,
                           const std::string& what) {
  const std::string written = read_string(node, path);
  if (const auto problem = path_problem(written))
    fail(node.mark, path, "expected a file name, got " + echoed(written) + ": " + *problem);
  const std::string resolved = resolve_path(node, written);
  const FileCheck check = check_regular_file(resolved, max_bytes, "a " + what);
  if (check.problem == "no such file")
    fail(node.mark, path,
         "no " + what + " " + echoed(written, kEchoPathChars) + " (looked for " + printable(resolved, kEchoPathChars) +
             ")");
  if (!check.problem.empty())
    fail(node.mark, path,
         "cannot read " + what + " " + echoed(written, kEchoPathChars) + " (looked for " +
             printable(resolved, kEchoPathChars) + "): " + check.problem);
  return resolved;
}

}  // namespace servosim::scene::detail
