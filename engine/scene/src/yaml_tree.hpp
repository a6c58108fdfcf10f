// Private to engine/scene: a YAML tree whose every node knows the file, line
// and column it was written at. yaml-cpp's Marks carry no file name, and a
// scene merges several files (include:), so the loader copies yaml-cpp's tree
// into this one before merging and validating.
#pragma once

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
// Null node. Throws SceneError on a syntax error, more than one document,
// duplicate or non-scalar keys, or absurd nesting / alias expansion.
YamlNode parse_yaml(const std::string& text, const std::string& file);

// Merges `over` into `base`: maps merge key by key, recursively; anything
// else in `over` replaces what `base` had, except that an empty value (null)
// in `over` removes the key from `base` (a null with nothing to remove stays,
// for validation to refuse).
void merge_into(YamlNode& base, const YamlNode& over);

// Parses `text` (the contents of `file`) and resolves its top-level
// `include:` key, recursively: included files are merged in order, then this
// file's own keys over them; the include key is removed. A missing file or a
// cycle is a SceneError at the include entry.
YamlNode load_tree(const std::string& text, const std::string& file);

}  // namespace servosim::scene::detail
