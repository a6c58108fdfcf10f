// Private to engine/scene: a YAML tree whose every node knows the file, line
// and column it was written at. yaml-cpp's Marks carry no file name, and a
// scene merges several files (include:), so the loader builds this tree from
// yaml-cpp's parser events before merging and validating.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "servosim/scene/scene.hpp"

namespace servosim::scene::detail {

struct YamlEntry;

struct YamlNode {
  enum class Kind { Null, Scalar, Sequence, Map };
  Kind kind = Kind::Null;
  std::string scalar;
  bool plain = true;               // scalar written unquoted and untagged: may read as a number or a bool
  std::vector<YamlNode> items;     // sequence, file order
  std::vector<YamlEntry> entries;  // map, file order; keys unique
  SourceMark mark;

  const YamlEntry* find(const std::string& key) const;
};

struct YamlEntry {
  std::string key;
  SourceMark key_mark;
  YamlNode value;
};

// Parses one YAML document; `file` names it in marks. An empty document is a
// Null node marked at 1:1. Throws SceneError, in our words and never
// yaml-cpp's, on a syntax error, more than one document, duplicate or
// non-scalar keys, a key or scalar holding a control character or bytes that
// are not UTF-8, or absurd nesting / alias expansion (servosim/scene/limits.hpp).
YamlNode parse_yaml(const std::string& text, const std::string& file);

// Merges `over` into `base`: maps merge key by key, recursively; anything
// else in `over` replaces what `base` had, except that an empty value (null)
// in `over` removes the key from `base` (a null with nothing to remove stays,
// for validation to refuse).
void merge_into(YamlNode& base, const YamlNode& over);

// For each included file (as marks name it), the include entries through
// which it was loaded, innermost first: what SceneError::included_from()
// shows for an error found in that file after the merge.
using IncludeOrigins = std::map<std::string, std::vector<SourceMark>>;

// Parses `text` (the contents of `file`) and resolves its top-level
// `include:` key, recursively: included files are merged in order, then this
// file's own keys over them; the include key is removed. A file that cannot
// be read (missing, not a regular file, too large), a cycle or a chain too
// deep is a SceneError at the include entry; an error inside an included file
// names the chain of include entries. `origins`, when given, receives the
// chains of every file loaded.
YamlNode load_tree(const std::string& text, const std::string& file, IncludeOrigins* origins = nullptr);

}  // namespace servosim::scene::detail
