// What the scene fuzz tests assert about a message, in one place: the text a
// user may see from `servosim check` and the SceneError the loader throws.
#pragma once

#include <cstddef>
#include <regex>
#include <string>
#include <vector>

namespace servosim::fuzz {

// Library text that must never reach a user: each is a leak of an exception
// or a report that our words should have replaced.
inline const std::vector<std::string>& forbidden_patterns() {
  static const std::vector<std::string> patterns = {
      "yaml-cpp",        "bad file",         "bad conversion",  "std::",          "what()",
      "terminate called", "basic_string",    "filesystem error", "PLPLOT",        "bad_alloc",
      "invalid node",    "operator[]",       "AddressSanitizer", "LeakSanitizer", "runtime error:",
      "Segmentation fault", "core dumped",   "vector::",        "stoi",           "stod",
  };
  return patterns;
}

// Bytes a message must not hold: control characters but '\n', and bytes
// that are not UTF-8 (a file's bytes echoed raw). Returns the offset or npos.
inline std::size_t find_raw_byte(const std::string& text) {
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\n') continue;
    if (c < 0x20 || c == 0x7f) return i;
    if (c < 0x80) continue;
    std::size_t n = c >= 0xF0 && c <= 0xF4 ? 4 : c >= 0xE0 ? 3 : c >= 0xC2 && c <= 0xDF ? 2 : 0;
    if (n == 0 || i + n > text.size()) return i;
    for (std::size_t k = 1; k < n; ++k)
      if ((static_cast<unsigned char>(text[i + k]) & 0xC0) != 0x80) return i;
    i += n - 1;
  }
  return std::string::npos;
}

inline std::string first_line(const std::string& text) { return text.substr(0, text.find('\n')); }

// A location "FILE:LINE:COL: " at the start of `line`.
inline bool starts_with_location(const std::string& line) {
  static const std::regex location(R"(^[^\n]+?:[0-9]+:[0-9]+: )");
  return std::regex_search(line, location);
}

// `sensors[0] (sensors[0] (p))`, or one location twice in a row: a message
// wrapped twice by two layers that each added where it was. `input`: the
// file's text, where a match written by the file itself is no finding.
inline bool has_doubled_location(const std::string& line, const std::string& input = "") {
  static const std::regex label(R"(([A-Za-z_]+\[[0-9]+\]) \(\1)");
  // Whole tokens only: a key the file wrote may look like "ml:8:5".
  static const std::regex mark(R"((?:^| )(\S+:[0-9]+:[0-9]+): (?:.* )?\1: )");
  for (const std::regex* r : {&label, &mark}) {
    std::smatch m;
    if (std::regex_search(line, m, *r) && (input.empty() || input.find(m[1].str()) == std::string::npos)) return true;
  }
  return false;
}

// The problems of a `servosim check` output with exit code `code`;
// `variant_paths`: text that shows the output names a file of the variant;
// `input`: the scene's text (a forbidden pattern the file wrote itself, and
// that a message echoes, is no finding).
inline std::vector<std::string> output_problems(const std::string& output, int code,
                                                const std::vector<std::string>& variant_paths,
                                                const std::string& input = "") {
  std::vector<std::string> problems;
  for (const std::string& p : forbidden_patterns())
    if (output.find(p) != std::string::npos && input.find(p) == std::string::npos)
      problems.push_back("library text '" + p + "' in the output");
  if (const std::size_t at = find_raw_byte(output); at != std::string::npos)
    problems.push_back("a raw control or non-UTF-8 byte in the output at offset " + std::to_string(at));
  const std::string line = first_line(output);
  if (has_doubled_location(line, input)) problems.push_back("a doubled location in: " + line.substr(0, 300));
  if (line.size() > 1000) problems.push_back("a first line of " + std::to_string(line.size()) + " characters");
  if (code == 0 && output.find(": OK") == std::string::npos) problems.push_back("exit 0 without 'OK'");
  if (code == 2) {
    if (line.rfind("error: ", 0) != 0) problems.push_back("an exit 2 whose output does not start with 'error: '");
    bool names_variant = false;
    for (const std::string& p : variant_paths) names_variant = names_variant || output.find(p) != std::string::npos;
    if (names_variant && !starts_with_location(line.substr(std::min<std::size_t>(7, line.size()))))
      problems.push_back("an exit 2 naming the variant's files without 'error: FILE:LINE:COL: ': " +
                         line.substr(0, 300));
  }
  return problems;
}

// The problems of a SceneError's what() (the loader in process): it always
// has a line (the top file is text, every other file is named by an entry).
inline std::vector<std::string> scene_error_problems(const std::string& what, int line, int column,
                                                     const std::string& input = "") {
  std::vector<std::string> problems = output_problems("error: " + what, 2, {""}, input);
  if (line <= 0 || column <= 0) problems.push_back("a SceneError without a line and column: " + what.substr(0, 300));
  std::size_t start = what.find('\n');
  while (start != std::string::npos) {
    const std::size_t end = what.find('\n', start + 1);
    const std::string note = what.substr(start + 1, end == std::string::npos ? std::string::npos : end - start - 1);
    if (note.rfind("  included from ", 0) != 0 && note.rfind("  ... (", 0) != 0)
      problems.push_back("a line of a SceneError that is not an include note: " + note.substr(0, 200));
    start = end;
  }
  return problems;
}

}  // namespace servosim::fuzz
