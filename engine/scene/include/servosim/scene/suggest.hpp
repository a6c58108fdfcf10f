// The edit distance behind "did you mean" in messages about misspelled names:
// the scene reader's keys and names, and the loader's plugin parameters.
#pragma once

#include <algorithm>
#include <cctype>
#include <cstddef>
#include <string>
#include <vector>

namespace servosim::scene {

enum class LetterCase { Sensitive, Ignored };

// Levenshtein distance: the fewest one-character insertions, deletions and
// substitutions that turn a into b. LetterCase::Ignored: letters that differ
// only in (ASCII) case count as equal.
inline std::size_t edit_distance(const std::string& a, const std::string& b, LetterCase letter_case) {
  const auto same = [letter_case](char x, char y) {
    if (letter_case == LetterCase::Sensitive) return x == y;
    return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
  };
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (same(a[i - 1], b[j - 1]) ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace servosim::scene
