#include "field_reader.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <utility>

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
    case YamlNode::Kind::Scalar: return node.plain ? "'" + node.scalar + "'" : "the quoted string \"" + node.scalar + "\"";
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
    fail(entry.key_mark, path_of(entry.key), "unknown key '" + entry.key + "'; " + suggest_key(entry.key, allowed));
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
  return name;
}

std::optional<double> parse_number(const YamlNode& node) {
  if (node.kind != YamlNode::Kind::Scalar || !node.plain) return std::nullopt;
  std::string text = node.scalar;
  double sign = 1.0;
  if (!text.empty() && (text.front() == '+' || text.front() == '-')) {
    sign = text.front() == '-' ? -1.0 : 1.0;
    text.erase(0, 1);
  }
  if (text == ".inf" || text == ".Inf" || text == ".INF") return sign * std::numeric_limits<double>::infinity();
  if (text == ".nan" || text == ".NaN" || text == ".NAN") return std::numeric_limits<double>::quiet_NaN();
  if (text.empty() || text.front() == '+' || text.front() == '-') return std::nullopt;
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value, std::chars_format::general);
  if (ptr != end) return std::nullopt;
  if (ec == std::errc::result_out_of_range) return std::numeric_limits<double>::quiet_NaN();
  if (ec != std::errc()) return std::nullopt;
  return sign * value;
}

double read_number(const YamlNode& node, const std::string& path) {
  const std::optional<double> value = parse_number(node);
  if (!value) fail_expected(node, path, "a number");
  if (!std::isfinite(*value)) fail_expected(node, path, "a finite number");
  return *value;
}

double read_positive(const YamlNode& node, const std::string& path) {
  const double value = read_number(node, path);
  if (!(value > 0.0)) fail_expected(node, path, "a number > 0");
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

}  // namespace servosim::scene::detail
