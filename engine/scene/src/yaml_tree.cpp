#include "yaml_tree.hpp"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/exceptions.h>
#include <yaml-cpp/mark.h>
#include <yaml-cpp/parser.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <new>
#include <sstream>
#include <system_error>
#include <unordered_map>

#include "echo.hpp"
#include "scene_file.hpp"
#include "servosim/scene/limits.hpp"
#include "servosim/scene/scene_error.hpp"

namespace servosim::scene::detail {

namespace fs = std::filesystem;

const YamlEntry* YamlNode::find(const std::string& key) const {
  for (const YamlEntry& entry : entries)
    if (entry.key == key) return &entry;
  return nullptr;
}

namespace {

// What one scene (a file and its includes) may make us build and read.
struct Budget {
  long nodes = 0;
  int files = 0;
  std::uintmax_t bytes = 0;
};

SourceMark to_mark(const YAML::Mark& m, const std::string& file) {
  SourceMark mark;
  mark.file = file;
  if (!m.is_null() && m.line >= 0 && m.column >= 0) {
    mark.line = m.line + 1;
    mark.column = m.column + 1;
  }
  return mark;
}

// Where the text ends: the place of an error yaml-cpp could not place.
SourceMark end_mark(const std::string& text, const std::string& file) {
  SourceMark mark{file, 1, 1};
  for (char c : text) {
    if (c == '\n') {
      ++mark.line;
      mark.column = 1;
    } else {
      ++mark.column;
    }
  }
  return mark;
}

bool starts_with(const std::string& text, const char* prefix) { return text.rfind(prefix, 0) == 0; }

// yaml-cpp's message (ErrorMsg in yaml-cpp/exceptions.h) in our words; its
// own text never reaches a user.
std::string syntax_words(const std::string& msg) {
  namespace E = YAML::ErrorMsg;
  struct Words {
    const char* theirs;
    const char* ours;
  };
  static const Words exact[] = {
      {E::END_OF_MAP, "a map ends where it cannot (check the indentation)"},
      {E::END_OF_MAP_FLOW, "a '{' map is not closed by '}'"},
      {E::END_OF_SEQ, "a list ends where it cannot (check the indentation)"},
      {E::END_OF_SEQ_FLOW, "a '[' list is not closed by ']'"},
      {E::MULTIPLE_TAGS, "two tags on one value"},
      {E::MULTIPLE_ANCHORS, "two anchors (&name) on one value"},
      {E::MULTIPLE_ALIASES, "two aliases (*name) on one value"},
      {E::ALIAS_CONTENT, "an alias (*name) cannot have a value or a tag of its own"},
      {E::INVALID_HEX, "a bad hexadecimal digit in an escape sequence"},
      {E::UNKNOWN_TOKEN, "a character that cannot start anything here"},
      {E::DOC_IN_SCALAR, "a document marker (--- or ...) inside a value"},
      {E::EOF_IN_SCALAR, "the file ends inside a quoted value (a closing quote is missing)"},
      {E::CHAR_IN_SCALAR, "a character that a value without quotes cannot hold here (quote the value)"},
      {E::TAB_IN_INDENTATION, "a tab in the indentation (indent with spaces)"},
      {E::FLOW_END, "a closing ']' or '}' without its opening bracket"},
      {E::BLOCK_ENTRY, "a list entry '- ' where none can be (check the indentation)"},
      {E::MAP_KEY, "a map key where none can be (check the indentation)"},
      {E::MAP_VALUE, "a ':' where no map value can be (check the indentation; quote a value holding ': '; a key "
                     "is at most 1024 characters)"},
      {E::ALIAS_NOT_FOUND, "a '*' without an alias name after it"},
      {E::ANCHOR_NOT_FOUND, "a '&' without an anchor name after it"},
      {E::CHAR_IN_ALIAS, "a character that an alias name cannot hold"},
      {E::CHAR_IN_ANCHOR, "a character that an anchor name cannot hold"},
      {E::ZERO_INDENT_IN_BLOCK, "a block value ('|' or '>') with an indentation of 0"},
      {E::CHAR_IN_BLOCK, "an unexpected character in a block value ('|' or '>')"},
      {E::AMBIGUOUS_ANCHOR, "one anchor name for several values"},
      {E::UNKNOWN_ANCHOR, "an alias (*name) with no anchor (&name) before it"},
      {E::UNEXPECTED_END_SEQ, "a list ends where none was open"},
      {E::UNEXPECTED_END_MAP, "a map ends where none was open"},
      {E::SINGLE_QUOTED_CHAR, "a character that a single-quoted value cannot hold"},
      {E::INVALID_ANCHOR, "an invalid anchor (&name)"},
      {E::INVALID_ALIAS, "an invalid alias (*name)"},
      {E::YAML_DIRECTIVE_ARGS, "a %YAML directive without exactly one version"},
      {E::YAML_MAJOR_VERSION, "a %YAML directive of an unsupported version"},
      {E::REPEATED_YAML_DIRECTIVE, "a second %YAML directive"},
      {E::TAG_DIRECTIVE_ARGS, "a %TAG directive without exactly a handle and a prefix"},
      {E::REPEATED_TAG_DIRECTIVE, "a second %TAG directive for one handle"},
      {E::CHAR_IN_TAG_HANDLE, "a character that a tag handle cannot hold"},
      {E::TAG_WITH_NO_SUFFIX, "a tag handle without a suffix"},
      {E::END_OF_VERBATIM_TAG, "a verbatim tag (!<...>) without its closing '>'"},
      {E::INVALID_TAG, "an invalid tag"},
  };
  for (const Words& w : exact)
    if (msg == w.theirs) return w.ours;
  if (starts_with(msg, E::INVALID_ESCAPE)) return "an unknown escape sequence in a double-quoted value";
  if (starts_with(msg, E::INVALID_UNICODE)) return "an escape sequence that names no Unicode character";
  if (starts_with(msg, E::YAML_VERSION)) return "a %YAML directive with a malformed version";
  return "the text is not valid YAML here";
}

[[noreturn]] void too_many_nodes(const SourceMark& mark) {
  throw SceneError(mark, "",
                   "more than " + std::to_string(limits::kMaxYamlNodes) +
                       " YAML values in the scene (an alias expanding too far?)");
}

[[noreturn]] void too_deep(const SourceMark& mark, const std::string& path = "") {
  throw SceneError(mark, path, "lists and maps nested deeper than " + std::to_string(limits::kMaxNesting) + " levels");
}

// Thrown by DocumentProbe to stop the parser at a second document.
struct SecondDocument {
  YAML::Mark mark;
};

// Parses on to the first value of a second document, and stops there.
class DocumentProbe final : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { throw SecondDocument{mark}; }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { throw SecondDocument{mark}; }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t, const std::string&) override {
    throw SecondDocument{mark};
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    throw SecondDocument{mark};
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    throw SecondDocument{mark};
  }
  void OnMapEnd() override {}
};

// Builds a YamlNode tree from yaml-cpp's parser events: every node marked,
// every key and scalar checked, aliases expanded by copy within the budget.
class TreeBuilder final : public YAML::EventHandler {
 public:
  TreeBuilder(const std::string& file, Budget& budget) : file_(file), budget_(budget) {}

  bool has_root() const { return has_root_; }
  YamlNode take_root() { return std::move(root_); }

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}

  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    YamlNode node;
    node.mark = mark_of(mark);
    count(1, node.mark);
    add(std::move(node), anchor, 1, 0);
  }

  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    const SourceMark at = mark_of(mark);
    const auto found = anchors_.find(anchor);
    if (found == anchors_.end())
      throw SceneError(at, "", "an alias (*name) inside the value its anchor (&name) names: it would never end");
    const Anchored& a = found->second;
    if (depth() + a.height > limits::kMaxNesting) too_deep(at, path_here(depth()));
    count(a.count, at);
    add(YamlNode(a.node), 0, a.count, a.height);
  }

  void OnScalar(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t anchor,
                const std::string& value) override {
    YamlNode node;
    node.kind = YamlNode::Kind::Scalar;
    node.mark = mark_of(mark);
    count(1, node.mark);
    const bool key = !stack_.empty() && stack_.back().node.kind == YamlNode::Kind::Map && !stack_.back().has_key;
    if (value.size() > limits::kMaxScalarBytes)
      throw SceneError(node.mark, key ? path_here(depth() - 1) : path_here(depth()),
                       std::string("expected ") + (key ? "a key" : "a value") + " of at most " +
                           std::to_string(limits::kMaxScalarBytes) + " bytes, got one of " +
                           std::to_string(value.size()) + ": " + echoed(value));
    const std::size_t bad = find_unprintable(value);
    if (bad != std::string::npos) {
      throw SceneError(node.mark, key ? path_here(depth() - 1) : path_here(depth()),
                       std::string("expected ") + (key ? "a key" : "text") +
                           " without control characters or bytes that are not UTF-8, got " + echoed(value) +
                           " (byte " + std::to_string(bad + 1) + ")");
    }
    node.scalar = value;
    node.plain = tag == "?";
    add(std::move(node), anchor, 1, 0);
  }

  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    open(YamlNode::Kind::Sequence, mark, anchor);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value) override {
    open(YamlNode::Kind::Map, mark, anchor);
  }
  void OnMapEnd() override { close(); }

 private:
  struct Open {
    YamlNode node;
    YAML::anchor_t anchor = 0;
    long count = 1;  // nodes in the subtree, keys included
    int height = 0;  // levels below this node
    bool has_key = false;
    std::string key;
    SourceMark key_mark;
    std::unordered_map<std::string, SourceMark> seen;
  };
  struct Anchored {
    YamlNode node;
    long count = 1;
    int height = 0;
  };

  int depth() const { return static_cast<int>(stack_.size()); }

  // The key path ("cameras[0].intrinsics") of the node the first `levels`
  // open nodes lead to: where an error found while parsing is.
  std::string path_here(int levels) const {
    std::string path;
    for (int i = 0; i < levels && i < depth(); ++i) {
      const Open& o = stack_[static_cast<std::size_t>(i)];
      if (o.node.kind == YamlNode::Kind::Sequence) {
        path += "[" + std::to_string(o.node.items.size()) + "]";
      } else if (o.has_key) {
        path += (path.empty() ? "" : ".") + o.key;
      } else {
        break;  // at a key: the path ends above it
      }
    }
    return path;
  }

  SourceMark mark_of(const YAML::Mark& mark) const {
    SourceMark out = to_mark(mark, file_);
    if (out.line == 0) out = stack_.empty() ? SourceMark{file_, 1, 1} : stack_.back().node.mark;
    return out;
  }

  void count(long nodes, const SourceMark& at) {
    budget_.nodes += nodes;
    if (budget_.nodes > limits::kMaxYamlNodes) too_many_nodes(at);
  }

  void open(YamlNode::Kind kind, const YAML::Mark& mark, YAML::anchor_t anchor) {
    Open o;
    o.node.kind = kind;
    o.node.mark = mark_of(mark);
    if (depth() > limits::kMaxNesting) too_deep(o.node.mark, path_here(depth()));
    count(1, o.node.mark);
    o.anchor = anchor;
    stack_.push_back(std::move(o));
  }

  void close() {
    Open o = std::move(stack_.back());
    stack_.pop_back();
    if (o.has_key) {  // a key without a value event: cannot happen, but would lose the key
      YamlEntry entry{o.key, o.key_mark, YamlNode{}};
      entry.value.mark = o.key_mark;
      o.node.entries.push_back(std::move(entry));
    }
    add(std::move(o.node), o.anchor, o.count, o.height);
  }

  void add(YamlNode node, YAML::anchor_t anchor, long nodes, int height) {
    if (anchor != 0) anchors_[anchor] = Anchored{node, nodes, height};
    if (stack_.empty()) {
      root_ = std::move(node);
      has_root_ = true;
      return;
    }
    Open& parent = stack_.back();
    parent.count += nodes;
    parent.height = std::max(parent.height, height + 1);
    if (parent.node.kind == YamlNode::Kind::Sequence) {
      parent.node.items.push_back(std::move(node));
      return;
    }
    if (!parent.has_key) {
      if (node.kind != YamlNode::Kind::Scalar)
        throw SceneError(node.mark, path_here(depth() - 1), "map keys must be plain strings, got " +
                                            std::string(node.kind == YamlNode::Kind::Null ? "an empty key"
                                                                                          : "a non-scalar key"));
      const auto [where, inserted] = parent.seen.emplace(node.scalar, node.mark);
      if (!inserted) {
        const std::string above = path_here(depth() - 1);
        throw SceneError(node.mark, above.empty() ? node.scalar : above + "." + node.scalar, "duplicate key " + echoed(node.scalar) + " (first at " +
                                            std::to_string(where->second.line) + ":" +
                                            std::to_string(where->second.column) + ")");
      }
      parent.key = std::move(node.scalar);
      parent.key_mark = node.mark;
      parent.has_key = true;
      return;
    }
    YamlEntry entry{std::move(parent.key), parent.key_mark, std::move(node)};
    // An empty value's own mark points past it, often to the next line.
    if (entry.value.kind == YamlNode::Kind::Null) entry.value.mark = entry.key_mark;
    parent.node.entries.push_back(std::move(entry));
    parent.has_key = false;
  }

  const std::string& file_;
  Budget& budget_;
  std::vector<Open> stack_;
  std::unordered_map<YAML::anchor_t, Anchored> anchors_;
  YamlNode root_;
  bool has_root_ = false;
};

YamlNode parse_document(const std::string& text, const std::string& file, Budget& budget) {
  std::istringstream in(text);
  TreeBuilder builder(file, budget);
  try {
    YAML::Parser parser(in);
    if (!parser.HandleNextDocument(builder) || !builder.has_root()) {
      YamlNode empty;
      empty.mark = SourceMark{file, 1, 1};
      return empty;
    }
    try {
      DocumentProbe probe;
      parser.HandleNextDocument(probe);
    } catch (const SecondDocument& second) {
      throw SceneError(to_mark(second.mark, file), "",
                       "a scene file holds one YAML document, and a second one starts here");
    }
  } catch (const SceneError&) {
    throw;
  } catch (const YAML::DeepRecursion& e) {
    too_deep(e.mark.is_null() ? end_mark(text, file) : to_mark(e.mark, file));
  } catch (const YAML::Exception& e) {
    const SourceMark mark = e.mark.is_null() ? end_mark(text, file) : to_mark(e.mark, file);
    throw SceneError(mark, "", "YAML syntax error: " + syntax_words(e.msg));
  } catch (const std::bad_alloc&) {
    throw SceneError(SourceMark{file, 1, 1}, "", "not enough memory to read the file");
  } catch (const std::exception&) {
    throw SceneError(SourceMark{file, 1, 1}, "", "YAML syntax error: the file cannot be read as YAML");
  }
  YamlNode root = builder.take_root();
  if (root.kind == YamlNode::Kind::Null) root.mark = SourceMark{file, 1, 1};  // "~" alone: an empty file
  return root;
}

std::string describe_kind(const YamlNode& node) {
  switch (node.kind) {
    case YamlNode::Kind::Null: return "nothing";
    case YamlNode::Kind::Scalar: return echoed(node.scalar);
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

std::vector<SourceMark> innermost_first(std::vector<SourceMark> marks) {
  std::reverse(marks.begin(), marks.end());
  return marks;
}

class IncludeLoader {
 public:
  explicit IncludeLoader(IncludeOrigins* origins) : origins_(origins) {}

  YamlNode load(const std::string& text, const std::string& display) {
    try {
      return load_file(text, display);
    } catch (const SceneError& e) {
      // An error in this file: name the include entries that led here.
      if (!e.included_from().empty() || include_marks_.empty() || e.mark().file != display) throw;
      throw SceneError(e.mark(), e.key(), e.detail(), innermost_first(include_marks_));
    }
  }

  std::vector<Frame> chain;

 private:
  YamlNode load_file(const std::string& text, const std::string& display) {
    YamlNode root = parse_document(text, display, budget_);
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
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i]->kind != YamlNode::Kind::Scalar || names[i]->scalar.empty())
        throw SceneError(names[i]->mark, key_of(i), "expected a file name, got " + describe_kind(*names[i]));
      if (const auto problem = path_problem(names[i]->scalar))
        throw SceneError(names[i]->mark, key_of(i),
                         "expected a file name, got " + echoed(names[i]->scalar) + ": " + *problem);
    }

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
      if (chain.size() >= static_cast<std::size_t>(limits::kMaxIncludeDepth))
        throw SceneError(name.mark, key,
                         "includes nested deeper than " + std::to_string(limits::kMaxIncludeDepth) +
                             " files (from " + chain.front().display + ")");
      if (++budget_.files > limits::kMaxIncludedFiles)
        throw SceneError(name.mark, key,
                         "more than " + std::to_string(limits::kMaxIncludedFiles) +
                             " included files in one scene (repeats counted)");
      const FileRead read = read_regular_file(child, limits::kMaxSceneFileBytes, "a scene file");
      if (!read.problem.empty())
        throw SceneError(name.mark, key,
                         "cannot read included file " + echoed(name.scalar, kEchoPathChars) + " (looked for " +
                             printable(identity, kEchoPathChars) + "): " + read.problem);
      budget_.bytes += read.contents.size();
      if (budget_.bytes > limits::kMaxSceneBytes)
        throw SceneError(name.mark, key,
                         "the scene and its includes hold more than " + format_bytes(limits::kMaxSceneBytes));
      chain.push_back({identity, child});
      include_marks_.push_back(name.mark);
      if (origins_ != nullptr) (*origins_)[child] = innermost_first(include_marks_);
      YamlNode sub = load(read.contents, child);
      include_marks_.pop_back();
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

  Budget budget_;
  IncludeOrigins* origins_;
  std::vector<SourceMark> include_marks_;  // the include entries that led to chain.back(), outermost first
};

}  // namespace

YamlNode parse_yaml(const std::string& text, const std::string& file) {
  Budget budget;
  return parse_document(text, file, budget);
}

void merge_into(YamlNode& base, const YamlNode& over) {
  if (base.kind != YamlNode::Kind::Map || over.kind != YamlNode::Kind::Map) {
    base = over;
    return;
  }
  // Indexed: a merge is linear in the keys, however many a file writes.
  std::unordered_map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < base.entries.size(); ++i) index.emplace(base.entries[i].key, i);
  std::vector<bool> removed(base.entries.size(), false);
  for (const YamlEntry& entry : over.entries) {
    const auto existing = index.find(entry.key);
    if (existing == index.end()) {
      index.emplace(entry.key, base.entries.size());
      base.entries.push_back(entry);
      removed.push_back(false);
    } else if (entry.value.kind == YamlNode::Kind::Null) {
      removed[existing->second] = true;  // `key: ~` over an included key removes it
      index.erase(existing);
    } else {
      YamlEntry& target = base.entries[existing->second];
      target.key_mark = entry.key_mark;
      merge_into(target.value, entry.value);
    }
  }
  std::size_t kept = 0;
  for (std::size_t i = 0; i < base.entries.size(); ++i)
    if (!removed[i]) {
      if (kept != i) base.entries[kept] = std::move(base.entries[i]);
      ++kept;
    }
  base.entries.resize(kept);
  base.mark = over.mark;
}

YamlNode load_tree(const std::string& text, const std::string& file, IncludeOrigins* origins) {
  IncludeLoader loader(origins);
  loader.chain.push_back({identity_of(file), file});
  return loader.load(text, file);
}

}  // namespace servosim::scene::detail
