#include "servosim/scene/scene_error.hpp"

#include <utility>

#include "echo.hpp"

namespace servosim::scene {

namespace {

// A key path: the keys in it are the file's; a detail: its values are echoed
// cut already, this bounds the whole.
constexpr std::size_t kKeyChars = 160;
constexpr std::size_t kDetailChars = 2000;
constexpr std::size_t kShownIncludes = 8;

std::string compose_message(const SourceMark& mark, const std::string& key, const std::string& detail,
                            const std::vector<SourceMark>& included_from) {
  std::string out = mark.str() + ": ";
  if (!key.empty()) out += key + ": ";
  out += detail;
  for (std::size_t i = 0; i < included_from.size(); ++i) {
    if (i == kShownIncludes && included_from.size() > kShownIncludes + 1) {
      out += "\n  ... (" + std::to_string(included_from.size() - kShownIncludes - 1) + " more)";
      i = included_from.size() - 1;
    }
    out += "\n  included from " + included_from[i].str();
  }
  return out;
}

}  // namespace

SceneError::SceneError(SourceMark mark, std::string key, std::string detail, std::vector<SourceMark> included_from)
    : std::runtime_error(compose_message(mark, detail::printable(key, kKeyChars),
                                         detail::printable(detail, kDetailChars, true), included_from)),
      mark_(std::move(mark)),
      key_(detail::printable(key, kKeyChars)),
      detail_(detail::printable(detail, kDetailChars, true)),
      included_from_(std::move(included_from)) {}

}  // namespace servosim::scene
