#include "yaml_tree.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <system_error>

#include "servosim/scene/scene_error.hpp"

namespace servosim::scene::detail {

namespace fs = std::filesystem;

const YamlEntry* YamlNode::find(const std::string& key) const {
  for (const YamlEntry& entry : entries)
    if (entry.key == key) return &entry;
  return nullptr;
}

namespace {

// A scene nests a handful of levels; these bound what a hostile file
// (deep nesting, an alias bomb, a self-referencing alias) can make us build.
constexpr int kMaxDepth = 64;
constexpr long kMaxNodes = 250'000;

SourceMark to_mark(const YAML::Mark& m, const std::string& file) {
  SourceMark mark;
  mark.file = file;
  if (!m.is_null()) {
    mark.line = m.line + 1;
    mark.column = m.column + 1;
  }
  return mark;
}

struct Converter {
  const std::string& file;
  long nodes = 0;

  YamlNode convert(const YAML::Node& in, int depth) {
    YamlNode out;
    out.mark = to_mark(in.Mark(), file);
    if (depth > kMaxDepth)
      throw SceneError(out.mark, "", "nesting deeper than " + std::to_string(kMaxDepth) + " levels");
    if (++nodes > kMaxNodes)
      throw SceneError(out.mark, "", "more than " + std::to_string(kMaxNodes) + " YAML nodes (alias expansion?)");
    switch (in.Type()) {
      case YAML::NodeType::Undefined:
      case YAML::NodeType::Null: out.kind = YamlNode::Kind::Null; break;
      case YAML::NodeType::Scalar:
        out.kind = YamlNode::Kind::Scalar;
        out.scalar = in.Scalar();
        out.plain = in.Tag() == "?";
        break;
      case YAML::NodeType::Sequence:
        out.kind = YamlNode::Kind::Sequence;
        out.items.reserve(in.size());
        for (const YAML::Node& item : in) out.items.push_back(convert(item, depth + 1));
        break;
      case YAML::NodeType::Map: {
        out.kind = YamlNode::Kind::Map;
        std::map<std::string, SourceMark> seen;
        for (auto it = in.begin(); it != in.end(); ++it) {
          const SourceMark key_mark = to_mark(it->first.Mark(), file);
          if (!it->first.IsScalar())
            throw SceneError(key_mark, "", "map keys must be plain strings, got a non-scalar key");
          const std::string key = it->first.Scalar();
          const auto [where, inserted] = seen.emplace(key, key_mark);
          if (!inserted)
            throw SceneError(key_mark, "", "duplicate key '" + key + "' (first at " +
                                               std::to_string(where->second.line) + ":" +
                                               std::to_string(where->second.column) + ")");
          YamlEntry entry{key, key_mark, convert(it->second, depth + 1)};
          // An empty value's own mark points past it, often to the next line.
          if (entry.value.kind == YamlNode::Kind::Null) entry.value.mark = key_mark;
          out.entries.push_back(std::move(entry));
        }
        break;
      }
    }
    return out;
  }
};

std::string describe_kind(const YamlNode& node) {
  switch (node.kind) {
    case YamlNode::Kind::Null: return "nothing";
    case YamlNode::Kind::Scalar: return "'" + node.scalar + "'";
    case YamlNode::Kind::Sequence: return "a list";
    case YamlNode::Kind::Map: return "a map";
  }
  return "?";
}

struct Frame {
  std::string identity;  // canonical path, for cycle detection
  std::string display;   // the path as error messages show it
};

std::string identity_of(const std::string& display) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(display, ec);
  if (ec) return display;
  const fs::path canonical = fs::weakly_canonical(absolute, ec);
  return ec ? absolute.lexically_normal().string() : canonical.string();
}

YamlNode load_recursive(const std::string& text, const std::string& display, std::vector<Frame>& chain) {
  YamlNode root = parse_yaml(text, display);
  if (root.kind != YamlNode::Kind::Map) {
    const std::string what = root.kind == YamlNode::Kind::Null ? "an empty file" : describe_kind(root);
    throw SceneError(root.mark, "", "expected a map of scene keys at the top level, got " + what);
  }
  const YamlEntry* include = root.find("include");
  if (include == nullptr) return root;

  std::vector<const YamlNode*> names;
  const YamlNode& value = include->value;
  const std::string expected = "expected a file name or a list of file names";
  if (value.kind == YamlNode::Kind::Scalar) {
    names.push_back(&value);
  } else if (value.kind == YamlNode::Kind::Sequence) {
    for (const YamlNode& item : value.items) names.push_back(&item);
  } else {
    throw SceneError(value.mark, "include", expected + ", got " + describe_kind(value));
  }

  const auto key_of = [&](std::size_t i) {
    return value.kind == YamlNode::Kind::Sequence ? "include[" + std::to_string(i) + "]" : std::string("include");
  };
  // The whole list is checked before any file is read: a malformed entry is
  // reported as such, not as the failure to read an earlier one.
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i]->kind != YamlNode::Kind::Scalar || names[i]->scalar.empty())
      throw SceneError(names[i]->mark, key_of(i), "expected a file name, got " + describe_kind(*names[i]));

  YamlNode merged;
  merged.kind = YamlNode::Kind::Map;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const YamlNode& name = *names[i];
    const std::string key = key_of(i);
    const fs::path written(name.scalar);
    const std::string child =
        written.is_absolute() ? written.lexically_normal().string()
                              : (fs::path(display).parent_path() / written).lexically_normal().string();
    const std::string identity = identity_of(child);
    for (std::size_t k = 0; k < chain.size(); ++k) {
      if (chain[k].identity != identity) continue;
      std::string cycle;
      for (std::size_t j = k; j < chain.size(); ++j) cycle += chain[j].display + " -> ";
      throw SceneError(name.mark, key, "include cycle: " + cycle + child);
    }
    std::error_code ec;
    if (!fs::is_regular_file(child, ec))
      throw SceneError(name.mark, key, "cannot read included file '" + name.scalar + "' (looked for " +
                                           identity + "): no such file");
    std::ifstream in(child, std::ios::binary);
    std::ostringstream contents;
    contents << in.rdbuf();
    if (!in.good() && !in.eof())
      throw SceneError(name.mark, key, "cannot read included file '" + name.scalar + "' (" + identity + ")");
    chain.push_back({identity, child});
    YamlNode sub = load_recursive(contents.str(), child, chain);
    chain.pop_back();
    merge_into(merged, sub);
  }
  for (auto it = root.entries.begin(); it != root.entries.end(); ++it) {
    if (it->key == "include") {
      root.entries.erase(it);
      break;
    }
  }
  merge_into(merged, root);
  return merged;
}

}  // namespace

YamlNode parse_yaml(const std::string& text, const std::string& file) {
  std::vector<YAML::Node> documents;
  try {
    documents = YAML::LoadAll(text);
  } catch (const YAML::Exception& e) {
    throw SceneError(to_mark(e.mark, file), "", "YAML syntax error: " + e.msg);
  }
  if (documents.empty()) {
    YamlNode empty;
    empty.mark.file = file;
    return empty;
  }
  if (documents.size() > 1)
    throw SceneError(to_mark(documents[1].Mark(), file), "",
                     "a scene file holds one YAML document, this one has " + std::to_string(documents.size()));
  Converter converter{file};
  YamlNode root = converter.convert(documents[0], 0);
  if (root.kind == YamlNode::Kind::Null) root.mark = SourceMark{file, 0, 0};
  return root;
}

void merge_into(YamlNode& base, const YamlNode& over) {
  if (base.kind != YamlNode::Kind::Map || over.kind != YamlNode::Kind::Map) {
    base = over;
    return;
  }
  for (const YamlEntry& entry : over.entries) {
    auto existing = std::find_if(base.entries.begin(), base.entries.end(),
                                 [&](const YamlEntry& candidate) { return candidate.key == entry.key; });
    if (existing == base.entries.end()) {
      base.entries.push_back(entry);
    } else if (entry.value.kind == YamlNode::Kind::Null) {
      base.entries.erase(existing);  // `key: ~` over an included key removes it
    } else {
      existing->key_mark = entry.key_mark;
      merge_into(existing->value, entry.value);
    }
  }
  base.mark = over.mark;
}

YamlNode load_tree(const std::string& text, const std::string& file) {
  std::vector<Frame> chain{{identity_of(file), file}};
  return load_recursive(text, file, chain);
}

}  // namespace servosim::scene::detail
