// Private to engine/scene: typed reads of YamlNodes that throw SceneError
// naming the node's mark, its key path ("cameras[0].intrinsics.fx"), what was
// expected and what was found.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "servosim/math/types.hpp"
#include "servosim/scene/scene_error.hpp"
#include "yaml_tree.hpp"

namespace servosim::scene::detail {

// "a.b" / "a[3]" / "b" at the top level.
std::string child_path(const std::string& path, const std::string& key);
std::string index_path(const std::string& path, std::size_t index);

// How a node reads in a message: 'text', a list, a map, nothing.
std::string describe(const YamlNode& node);

[[noreturn]] void fail(const SourceMark& mark, const std::string& path, const std::string& detail);
// "expected <expected>, got <describe(node)>".
[[noreturn]] void fail_expected(const YamlNode& node, const std::string& path, const std::string& expected);

// Suggestions for a misspelled key: " (did you mean 'fx'?)", or the list of
// allowed keys when nothing is near.
std::string suggest_key(const std::string& key, const std::vector<std::string>& allowed);

// A map whose keys were checked against an allowed list on construction
// (first unknown key in file order is the error).
class MapView {
 public:
  MapView(const YamlNode& node, std::string path, std::vector<std::string> allowed);

  const YamlNode* find(const std::string& key) const;
  const YamlEntry* entry(const std::string& key) const;
  // Throws "missing required key" at the map's mark.
  const YamlNode& require(const std::string& key) const;
  std::string path_of(const std::string& key) const { return child_path(path_, key); }
  const std::string& path() const { return path_; }
  const YamlNode& node() const { return node_; }

 private:
  const YamlNode& node_;
  std::string path_;
};

// A list (empty allowed).
const std::vector<YamlNode>& read_list(const YamlNode& node, const std::string& path, const std::string& expected);

std::string read_string(const YamlNode& node, const std::string& path);
// A name of a body, target, camera or sensor: [A-Za-z0-9_][A-Za-z0-9_.-]*.
std::string read_name(const YamlNode& node, const std::string& path);
// Numbers are finite and in the doubles' normal range (0 included): a value
// that overflows or underflows when parsed is refused as out of range.
double read_number(const YamlNode& node, const std::string& path);
double read_positive(const YamlNode& node, const std::string& path);  // > 0
// In [low, high]; `unit` follows the range in the message ("m", "deg", "").
double read_number_in(const YamlNode& node, const std::string& path, double low, double high, const std::string& unit);
// > 0 (refused as "expected a number > 0" otherwise), then in [low, high].
double read_positive_in(const YamlNode& node, const std::string& path, double low, double high,
                        const std::string& unit);
long read_integer(const YamlNode& node, const std::string& path, long min, long max);
bool read_bool(const YamlNode& node, const std::string& path);
Vector3 read_vector3(const YamlNode& node, const std::string& path);
// Each component in [-bound, bound].
Vector3 read_vector3_in(const YamlNode& node, const std::string& path, double bound, const std::string& unit);

// A path written in a scene file, made absolute against the directory of the
// file that wrote it (the node's mark knows which, across includes).
std::string resolve_path(const YamlNode& node, const std::string& written);
// A file a scene or sweep names (a mesh, a URDF, a scene): the path as
// written, resolved against the writing file's directory, checked to be a
// regular file within `max_bytes` (never opened here); `what` names it in
// messages ("mesh file"). Returns the absolute path.
std::string read_file_name(const YamlNode& node, const std::string& path, std::uintmax_t max_bytes,
                           const std::string& what);

// A bound as messages write it: 1e6, 0.04, 174.533.
std::string format_bound(double value);

// Parsing only, no throw: a plain scalar as a double (YAML's .inf / .nan
// spellings included; non-finite values come back as such). A number out of
// the doubles' normal range comes back as OutOfRange.
struct ParsedNumber {
  enum class Status { Number, NotANumber, OutOfRange };
  Status status = Status::NotANumber;
  double value = 0.0;
};
ParsedNumber parse_number_text(const YamlNode& node);
// Number or OutOfRange: the text is a number (whether it fits or not).
std::optional<double> parse_number(const YamlNode& node);

}  // namespace servosim::scene::detail
