#include "scene_mutator.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>

namespace servosim::fuzz {

namespace fs = std::filesystem;

std::uint64_t Rng::next() {
  std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

std::size_t Rng::below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(next() % n); }

namespace {

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

template <typename T>
const T& pick(Rng& rng, const std::vector<T>& items) {
  return items[rng.below(items.size())];
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    if (end == std::string::npos) {
      lines.push_back(text.substr(start));
      break;
    }
    lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return lines;
}

std::string join_lines(const std::vector<std::string>& lines) {
  std::string out;
  for (const std::string& l : lines) out += l + "\n";
  return out;
}

// Offsets where a value starts: after ": " or "- " or "[" / ", " inside flow.
std::vector<std::size_t> value_offsets(const std::string& text) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i + 1 < text.size(); ++i) {
    if ((text[i] == ':' || text[i] == '-') && text[i + 1] == ' ') out.push_back(i + 2);
    if (text[i] == '[' || (text[i] == ',' && text[i + 1] == ' ')) out.push_back(text[i] == '[' ? i + 1 : i + 2);
  }
  return out;
}

// The end of the value that starts at `at`: up to ',', ']', '}', '\n' or '#'.
std::size_t value_end(const std::string& text, std::size_t at) {
  std::size_t end = at;
  while (end < text.size() && std::string(",]}\n#").find(text[end]) == std::string::npos) ++end;
  return end;
}

struct NumberSpan {
  std::size_t at, length;
};

std::vector<NumberSpan> numbers(const std::string& text) {
  std::vector<NumberSpan> out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const bool start = std::isdigit(static_cast<unsigned char>(text[i])) &&
                       (i == 0 || std::string(" [,:-").find(text[i - 1]) != std::string::npos);
    if (!start) continue;
    std::size_t from = i > 0 && text[i - 1] == '-' ? i - 1 : i;
    std::size_t end = i;
    while (end < text.size() && (std::isdigit(static_cast<unsigned char>(text[end])) ||
                                 std::string(".eE+-").find(text[end]) != std::string::npos))
      ++end;
    out.push_back({from, end - from});
    i = end;
  }
  return out;
}

// The include targets a file names (`include: x` or `include: [x, y]` on one line).
std::vector<std::string> includes_of(const std::string& text) {
  std::vector<std::string> out;
  for (const std::string& line : split_lines(text)) {
    if (line.rfind("include:", 0) != 0) continue;
    std::string rest = line.substr(8);
    for (char& c : rest)
      if (c == '[' || c == ']' || c == ',') c = ' ';
    std::istringstream words(rest);
    std::string w;
    while (words >> w) out.push_back(w);
  }
  return out;
}

std::string parent_of(const std::string& path) { return fs::path(path).parent_path().string(); }

std::string join(const std::string& dir, const std::string& name) {
  return (fs::path(dir) / name).lexically_normal().string();
}

// Replaces (or adds, first) the top-level include line of `text`.
std::string with_include(const std::string& text, const std::string& value) {
  std::vector<std::string> lines = split_lines(text);
  for (std::string& l : lines)
    if (l.rfind("include:", 0) == 0) {
      l = "include: " + value;
      return join_lines(lines);
    }
  return "include: " + value + "\n" + text;
}

std::string utf16(const std::string& text, bool little_endian, bool bom) {
  std::string out;
  const auto put = [&](unsigned c) {
    if (little_endian) {
      out += static_cast<char>(c & 0xff);
      out += static_cast<char>(c >> 8);
    } else {
      out += static_cast<char>(c >> 8);
      out += static_cast<char>(c & 0xff);
    }
  };
  if (bom) put(0xFEFF);
  for (unsigned char c : text) put(c);  // the scenes are ASCII
  return out;
}

// One mutation of `variant`'s file `target` (a path in variant.files): the
// words that describe it.
using Mutation = std::function<std::string(Rng&, Variant&, const std::string& target)>;

std::string& text_of(Variant& v, const std::string& target) { return v.files.at(target); }

std::string delete_line(Rng& rng, Variant& v, const std::string& target) {
  auto lines = split_lines(text_of(v, target));
  if (lines.empty()) return "delete line (none)";
  const std::size_t i = rng.below(lines.size());
  lines.erase(lines.begin() + static_cast<long>(i));
  text_of(v, target) = join_lines(lines);
  return "delete line " + std::to_string(i + 1);
}

std::string duplicate_or_swap_lines(Rng& rng, Variant& v, const std::string& target) {
  auto lines = split_lines(text_of(v, target));
  if (lines.size() < 2) return "swap lines (too few)";
  const std::size_t i = rng.below(lines.size()), j = rng.below(lines.size());
  std::string what;
  if (rng.percent(50)) {
    lines.insert(lines.begin() + static_cast<long>(j), lines[i]);
    what = "duplicate line " + std::to_string(i + 1) + " before line " + std::to_string(j + 1);
  } else {
    std::swap(lines[i], lines[j]);
    what = "swap lines " + std::to_string(i + 1) + " and " + std::to_string(j + 1);
  }
  text_of(v, target) = join_lines(lines);
  return what;
}

std::string swap_type(Rng& rng, Variant& v, const std::string& target) {
  std::string& text = text_of(v, target);
  const auto offsets = value_offsets(text);
  if (offsets.empty()) return "swap type (no value)";
  const std::size_t at = pick(rng, offsets);
  const std::size_t end = value_end(text, at);
  static const std::vector<std::string> replacements = {
      "x", "[1, 2, 3]", "{a: 1}", "", "~", "[]", "{}", "[[1, [2]]]", "\"quoted\"", "'single'", "true",
      "-", "{type: box}", "[x, y, z]", "!!str 5", "|\n  block\n", "? a", "null", "0x1F", "1_000", "yes"};
  const std::string& r = pick(rng, replacements);
  text.replace(at, end - at, r);
  return "value at byte " + std::to_string(at) + " -> '" + r + "'";
}

std::string extreme_number(Rng& rng, Variant& v, const std::string& target) {
  std::string& text = text_of(v, target);
  const auto spans = numbers(text);
  if (spans.empty()) return "extreme number (none)";
  static const std::vector<std::string> extremes = {
      "1e308", "-1e308", "1e-400", "-1e-400", "1e400", "4.9e-324", "1e-310", "nan", ".nan", "inf", "-.inf",
      ".inf", "99999999999999999999999", "-99999999999999999999999", "-1", "-3000", "0", "-0", "1e6",
      "1000001", "1e-7", "1e4", "10001", "175", "2.5", "50", "1e15", "9223372036854775808", "4294967296",
      "0.0000001", "1e+308", "1.7976931348623157e308", "2.2250738585072014e-308", "1" + std::string(400, '0'),
      "0." + std::string(400, '0') + "1"};
  const std::string& r = pick(rng, extremes);
  const bool all = rng.percent(20);
  std::size_t replaced = 0;
  for (auto it = spans.rbegin(); it != spans.rend(); ++it) {
    if (!all && replaced > 0) break;
    const NumberSpan& s = all ? *it : spans[rng.below(spans.size())];
    text.replace(s.at, s.length, r);
    ++replaced;
  }
  return std::string(all ? "every number" : "a number") + " -> " + r.substr(0, 30);
}

std::string truncate(Rng& rng, Variant& v, const std::string& target) {
  std::string& text = text_of(v, target);
  const std::size_t at = rng.below(text.size() + 1);
  text.resize(at);
  return "truncate at byte " + std::to_string(at);
}

std::string bad_include(Rng& rng, Variant& v, const std::string& target) {
  std::string& text = text_of(v, target);
  const std::string dir = parent_of(target);
  const std::string own = fs::path(target).filename().string();
  const std::string tag = "fuzz" + std::to_string(v.index);
  const std::vector<std::string> current = includes_of(text);
  const std::string kept = current.empty() ? "" : current.front();
  switch (rng.below(15)) {
    case 0: text = with_include(text, own); return "include itself";
    case 1: text = with_include(text, "./" + own); return "include ./itself";
    case 2: text = with_include(text, tag + "_missing.yaml"); return "include a missing file";
    case 3:
      v.directories.push_back(join(dir, tag + "_dir.yaml"));
      text = with_include(text, tag + "_dir.yaml");
      return "include a directory";
    case 4:
      v.fifos.push_back(join(dir, tag + "_fifo.yaml"));
      text = with_include(text, tag + "_fifo.yaml");
      return "include a FIFO";
    case 5:
      v.sparse_files[join(dir, tag + "_big.yaml")] = std::uintmax_t{1} << 30;
      text = with_include(text, tag + "_big.yaml");
      return "include a 1 GiB sparse file";
    case 6: {
      const std::string device = rng.percent(50) ? "/dev/zero" : "/dev/null";
      text = with_include(text, device);
      return "include " + device;
    }
    case 7: {  // a long chain, ending at what the file included
      const std::size_t n = 3 + rng.below(40);
      for (std::size_t i = 0; i < n; ++i) {
        const std::string next = i + 1 < n ? tag + "_chain" + std::to_string(i + 1) + ".yaml" : "";
        std::string body = next.empty() ? (kept.empty() ? "seed: 1\n" : "include: " + kept + "\n") : "include: " + next + "\n";
        v.files[join(dir, tag + "_chain" + std::to_string(i) + ".yaml")] = body;
      }
      text = with_include(text, tag + "_chain0.yaml");
      return "include a chain of " + std::to_string(n) + " files";
    }
    case 8: {  // a cycle of two
      v.files[join(dir, tag + "_a.yaml")] = "include: " + tag + "_b.yaml\n";
      v.files[join(dir, tag + "_b.yaml")] = "include: [" + tag + "_a.yaml]\n";
      text = with_include(text, tag + "_a.yaml");
      return "include a cycle of two files";
    }
    case 9: {
      static const std::vector<std::string> names = {"\"bad\\x01name.yaml\"", "\"nul\\0byte.yaml\"",
                                                     "\"tab\\tname.yaml\"", "\"new\\nline.yaml\"", "\"\\x7f\""};
      const std::string& name = pick(rng, names);
      text = with_include(text, name);
      return "include a path with a control character " + name;
    }
    case 10: {
      text = with_include(text, std::string(5000 + rng.below(5000), 'p') + ".yaml");
      return "include a very long path";
    }
    case 11: {  // garbage bytes
      std::string junk;
      const std::size_t n = 1 + rng.below(2000);
      for (std::size_t i = 0; i < n; ++i) junk += static_cast<char>(rng.below(256));
      v.files[join(dir, tag + "_junk.yaml")] = junk;
      text = with_include(text, tag + "_junk.yaml");
      return "include a file of random bytes";
    }
    case 12: {  // an exploding diamond: 8 includes of 8 includes of ...
      for (int level = 0; level < 4; ++level) {
        std::string list = "[";
        for (int i = 0; i < 8; ++i) list += (i ? ", " : "") + tag + "_d" + std::to_string(level + 1) + ".yaml";
        v.files[join(dir, tag + "_d" + std::to_string(level) + ".yaml")] = "include: " + list + "]\n";
      }
      v.files[join(dir, tag + "_d4.yaml")] = "seed: 2\n";
      text = with_include(text, tag + "_d0.yaml");
      return "include an exploding diamond (8^4 files)";
    }
    case 13: {
      text = with_include(text, "[" + (kept.empty() ? own : kept) + ", " + tag + "_missing.yaml]");
      return "include a list ending in a missing file";
    }
    default: {
      v.files[join(dir, tag + "_empty.yaml")] = rng.percent(50) ? "" : "- a\n- b\n";
      text = with_include(text, tag + "_empty.yaml");
      return "include an empty or non-map file";
    }
  }
}

std::string encoding(Rng& rng, Variant& v, const std::string& target) {
  std::string& text = text_of(v, target);
  const std::size_t at = rng.below(text.size() + 1);
  switch (rng.below(11)) {
    case 0: text = "\xEF\xBB\xBF" + text; return "UTF-8 BOM";
    case 1: text = utf16(text, true, true); return "UTF-16LE with BOM";
    case 2: text = utf16(text, false, true); return "UTF-16BE with BOM";
    case 3: text = utf16(text, true, false); return "UTF-16LE without BOM";
    case 4: {
      static const std::vector<std::string> bad = {"\xff", "\xc3\x28", "\xed\xa0\x80", "\xf8\x88\x80\x80\x80",
                                                   "\x80", "\xc0\xaf", "\xfe\xfe", "\xc2\x85"};
      text.insert(at, pick(rng, bad));
      return "invalid UTF-8 at byte " + std::to_string(at);
    }
    case 5: text.insert(at, 1, '\0'); return "NUL at byte " + std::to_string(at);
    case 6: {
      std::string crlf;
      for (char c : text) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
      text = crlf;
      return "CRLF line ends";
    }
    case 7: text.insert(at, 1, '\r'); return "lone CR at byte " + std::to_string(at);
    case 8: text.insert(at, 1, '\t'); return "tab at byte " + std::to_string(at);
    case 9: {
      const char c = static_cast<char>(1 + rng.below(31));
      text.insert(at, 1, c);
      return "control byte " + std::to_string(static_cast<int>(c)) + " at byte " + std::to_string(at);
    }
    default: text.insert(at, "\x04\x1b[31m"); return "EOT and an escape sequence at byte " + std::to_string(at);
  }
}

std::string deep_nesting(Rng& rng, Variant& v, const std::string& target) {
  std::string& text = text_of(v, target);
  static const std::vector<std::size_t> depths = {10, 63, 64, 65, 100, 1000, 1999, 2000, 2001, 5000, 20000};
  const std::size_t n = pick(rng, depths);
  std::string value;
  switch (rng.below(4)) {
    case 0: value = std::string(n, '[') + std::string(n, ']'); break;
    case 1:
      for (std::size_t i = 0; i < n; ++i) value += "{a: ";
      value += "1" + std::string(n, '}');
      break;
    case 2: value = std::string(n, '['); break;  // never closed
    default: {
      value = "\n";
      for (std::size_t i = 0; i < std::min<std::size_t>(n, 500); ++i) value += std::string(2 * (i + 1), ' ') + "k:\n";
    }
  }
  const auto offsets = value_offsets(text);
  if (offsets.empty() || rng.percent(30)) {
    text += "world: " + value + "\n";
    return "world nested " + std::to_string(n) + " deep";
  }
  const std::size_t at = pick(rng, offsets);
  text.replace(at, value_end(text, at) - at, value);
  return "value at byte " + std::to_string(at) + " nested " + std::to_string(n) + " deep";
}

std::string long_text(Rng& rng, Variant& v, const std::string& target) {
  std::string& text = text_of(v, target);
  static const std::vector<std::size_t> lengths = {81, 200, 10'000, 1'000'000};
  const std::size_t n = pick(rng, lengths);
  switch (rng.below(5)) {
    case 0: text += std::string(n, 'k') + ": 1\n"; return "a key of " + std::to_string(n) + " characters";
    case 1: text = "name: " + std::string(n, 'n') + "\n" + text; return "a name of " + std::to_string(n) + " characters";
    case 2: text += "# " + std::string(n, '#') + "\n"; return "a comment line of " + std::to_string(n) + " characters";
    case 3: {
      const auto offsets = value_offsets(text);
      if (offsets.empty()) return "long value (none)";
      const std::size_t at = pick(rng, offsets);
      text.replace(at, value_end(text, at) - at, std::string(n, rng.percent(50) ? '7' : 'v'));
      return "a value of " + std::to_string(n) + " characters";
    }
    default: {
      std::string list = "[";
      for (std::size_t i = 0; i < std::min<std::size_t>(n, 100'000); ++i) list += "1, ";
      text += "targets: " + list + "1]\n";
      return "a list of " + std::to_string(std::min<std::size_t>(n, 100'000)) + " items";
    }
  }
}

std::string flip_bytes(Rng& rng, Variant& v, const std::string& target) {
  std::string& text = text_of(v, target);
  if (text.empty()) return "flip (empty)";
  const std::size_t n = 1 + rng.below(4);
  std::string what = "bytes";
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t at = rng.below(text.size());
    static const std::string significant = ":[]{},-#&*!|>'\"%@`? \n";
    text[at] = rng.percent(50) ? significant[rng.below(significant.size())] : static_cast<char>(rng.below(256));
    what += " " + std::to_string(at);
  }
  return "flip " + what;
}

std::string yaml_specials(Rng& rng, Variant& v, const std::string& target) {
  std::string& text = text_of(v, target);
  const std::size_t line_start = [&] {
    const auto lines = split_lines(text);
    std::size_t at = 0, k = rng.below(lines.size() + 1);
    for (std::size_t i = 0; i < k && i < lines.size(); ++i) at += lines[i].size() + 1;
    return std::min(at, text.size());
  }();
  static const std::vector<std::string> specials = {
      "---\n", "...\n", "%YAML 1.2\n---\n", "%TAG ! tag:x,2000:\n---\n", "? [a, b]\n: 1\n", "<<: {seed: 3}\n",
      "a: &x [*x]\n", "b: *nowhere\n", "c: !!binary aGVsbG8=\n", "d: !custom 1\n", "&a e: 1\n", "*a : 1\n",
      "x: &a [1, 2]\ny: *a\n", "seed: 1\nseed: 2\n", "\"unterminated: 1\n", "'single: 1\n", "- list\n",
      "z: [1, 2\n", "z: {a: 1\n", "z: ]\n", "z: }\n", "z: \"\\q\"\n", "z: \"\\uD800\"\n", "z: |0\n  x\n"};
  const std::string& s = pick(rng, specials);
  text.insert(line_start, s);
  // An alias bomb now and then.
  if (rng.percent(10)) {
    std::string bomb = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
    for (int i = 1; i <= 9; ++i) {
      bomb += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
      for (int k = 0; k < 10; ++k) bomb += (k ? ", *a" : "*a") + std::to_string(i - 1);
      bomb += "]\n";
    }
    text += bomb;
    return "YAML special " + excerpt(s, 30) + " and an alias bomb";
  }
  return "YAML special " + excerpt(s, 30) + " at byte " + std::to_string(line_start);
}

const char* const kTetrahedron =
    "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n";

// A mesh shape on the target body, its file one of the kinds a loader must
// refuse (or a real one).
std::string mesh_file(Rng& rng, Variant& v, const std::string& target) {
  std::string& text = text_of(v, target);
  const std::string dir = parent_of(target);
  const std::string tag = "fuzz" + std::to_string(v.index);
  std::string file, what;
  switch (rng.below(10)) {
    case 0: file = tag + "_missing.obj"; what = "a missing mesh"; break;
    case 1: file = tag + "_dir.obj"; v.directories.push_back(join(dir, file)); what = "a directory"; break;
    case 2: file = tag + "_fifo.obj"; v.fifos.push_back(join(dir, file)); what = "a FIFO"; break;
    case 3: file = tag + "_big.obj"; v.sparse_files[join(dir, file)] = std::uintmax_t{1} << 30; what = "a 1 GiB mesh"; break;
    case 4: file = "/dev/zero"; what = "/dev/zero"; break;
    case 5: file = "\"bad\\x01mesh.obj\""; what = "a control character"; break;
    case 6: file = tag + "_ok.obj"; v.files[join(dir, file)] = kTetrahedron; what = "a tetrahedron"; break;
    case 7: {
      file = tag + "_junk.obj";
      std::string junk;
      for (std::size_t i = 0, n = 1 + rng.below(3000); i < n; ++i) junk += static_cast<char>(rng.below(256));
      v.files[join(dir, file)] = junk;
      what = "random bytes";
      break;
    }
    case 8: file = tag + "_empty.stl"; v.files[join(dir, file)] = ""; what = "an empty file"; break;
    default: file = tag + "_text.obj"; v.files[join(dir, file)] = "v 1 2\nf 1 2 9\n"; what = "a broken OBJ"; break;
  }
  const std::string shape = "shape: {type: mesh, file: " + file + (rng.percent(30) ? ", scale: 1e7" : "") + "}";
  const std::size_t at = text.find("shape: {");
  if (at != std::string::npos) {
    text.replace(at, text.find('\n', at) - at, shape);
  } else if (text.find("\nworld:") == std::string::npos && text.rfind("world:", 0) != 0) {
    text += "world:\n  bodies:\n    - name: target\n      " + shape + "\n";
  } else {
    return "mesh (no place for it)";
  }
  return "a mesh shape: " + what;
}

// plugin_path naming directories the plugin search must survive.
std::string plugin_dirs(Rng& rng, Variant& v, const std::string& target) {
  std::string& text = text_of(v, target);
  const std::string dir = parent_of(target);
  const std::string tag = "fuzz" + std::to_string(v.index);
  std::string entry = tag + "_plugins", what;
  switch (rng.below(5)) {
    case 0: {
      std::string junk;
      for (std::size_t i = 0, n = 1 + rng.below(3000); i < n; ++i) junk += static_cast<char>(rng.below(256));
      v.files[join(dir, entry + "/junk.so")] = junk;
      v.files[join(dir, entry + "/empty.so")] = "";
      what = "a directory of broken libraries";
      break;
    }
    case 1: what = "a missing directory"; break;
    case 2: v.files[join(dir, entry)] = "not a directory\n"; what = "a file"; break;
    case 3: v.fifos.push_back(join(dir, entry)); what = "a FIFO"; break;
    default: v.directories.push_back(join(dir, entry + "/sub.so")); what = "a directory named like a library"; entry += ""; break;
  }
  if (text.find("plugin_path:") != std::string::npos) return "plugin_path (already there)";
  text += "plugin_path: [" + entry + "]\n";
  return "plugin_path: " + what;
}

const std::vector<std::pair<const char*, Mutation>>& mutations() {
  static const std::vector<std::pair<const char*, Mutation>> all = {
      {"delete", delete_line},   {"lines", duplicate_or_swap_lines}, {"type", swap_type},
      {"number", extreme_number}, {"number", extreme_number},         {"truncate", truncate},
      {"include", bad_include},   {"include", bad_include},           {"encoding", encoding},
      {"nesting", deep_nesting},  {"long", long_text},                {"flip", flip_bytes},
      {"yaml", yaml_specials},   {"mesh", mesh_file},                {"plugins", plugin_dirs},
  };
  return all;
}

}  // namespace

std::vector<SeedScene> load_seed_scenes(const fs::path& source_dir) {
  std::vector<SeedScene> seeds;
  const auto add_dir = [&](const std::string& relative, bool top_level, const char* extension = ".yaml") {
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(source_dir / relative))
      if (entry.is_regular_file() && entry.path().extension() == extension) files.push_back(entry.path());
    std::sort(files.begin(), files.end());  // directory order is not deterministic
    for (const fs::path& f : files)
      seeds.push_back({(fs::path(relative) / f.filename()).string(), read_text(f), top_level});
  };
  add_dir("scenes", true);
  add_dir("scenes/common", false);
  add_dir("tests/host/scenes", true);
  add_dir("assets/robots", false, ".urdf");  // the robots scenes name
  return seeds;
}

Variant make_variant(const std::vector<SeedScene>& seeds, std::uint64_t seed, std::uint64_t index) {
  Rng rng(seed * 0x100000001b3ull ^ (index + 1) * 0x9e3779b97f4a7c15ull);
  Variant v;
  v.index = index;
  std::vector<const SeedScene*> tops;
  for (const SeedScene& s : seeds) {
    v.files[s.path] = s.text;
    if (s.top_level) tops.push_back(&s);
  }
  if (tops.empty()) throw std::runtime_error("no seed scenes");
  const SeedScene& chosen = *tops[rng.below(tops.size())];
  v.scene = chosen.path;
  v.description = "variant " + std::to_string(index) + " of seed " + std::to_string(seed) + ": " + chosen.path;
  const std::size_t count = 1 + rng.below(3);
  for (std::size_t m = 0; m < count; ++m) {
    // Mostly the scene itself; now and then a file it includes (errors deep in a chain).
    std::string target = v.scene;
    if (rng.percent(25)) {
      const auto included = includes_of(v.files[v.scene]);
      if (!included.empty()) {
        const std::string path = join(parent_of(v.scene), included.front());
        if (v.files.count(path) != 0) target = path;
      }
    }
    const auto& [name, mutate] = mutations()[rng.below(mutations().size())];
    v.description += "; " + std::string(name) + (target == v.scene ? "" : " in " + target) + ": " + mutate(rng, v, target);
  }
  return v;
}

// Two mutations of one variant may claim one name (a file, then a directory
// of that name): the first written wins, the later ones are skipped.
void write_variant(const Variant& variant, const fs::path& root) {
  fs::create_directories(root);
  const auto parent_made = [](const fs::path& file) {
    std::error_code ec;
    fs::create_directories(file.parent_path(), ec);
    return !ec && fs::is_directory(file.parent_path(), ec);
  };
  for (const auto& [path, text] : variant.files) {
    const fs::path file = root / path;
    std::error_code ec;
    if (!parent_made(file) || fs::is_directory(file, ec)) continue;
    std::ofstream(file, std::ios::binary) << text;
  }
  for (const std::string& d : variant.directories) {
    std::error_code ec;
    fs::create_directories(root / d, ec);
  }
  for (const std::string& f : variant.fifos) {
    std::error_code ec;
    if (!parent_made(root / f) || fs::exists(root / f, ec)) continue;
    if (::mkfifo((root / f).c_str(), 0600) != 0) throw std::runtime_error("mkfifo failed: " + f);
  }
  for (const auto& [f, size] : variant.sparse_files) {
    std::error_code ec;
    if (!parent_made(root / f) || fs::is_directory(root / f, ec)) continue;
    std::ofstream(root / f, std::ios::binary).close();
    fs::resize_file(root / f, size);  // a hole: no block is written
  }
}

std::string excerpt(const std::string& text, std::size_t max) {
  std::string out;
  for (std::size_t i = 0; i < text.size() && out.size() < max; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\n' || (c >= 0x20 && c < 0x7f)) {
      out += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", c);
      out += buf;
    }
  }
  if (text.size() > max) out += "...";
  return out;
}

}  // namespace servosim::fuzz
