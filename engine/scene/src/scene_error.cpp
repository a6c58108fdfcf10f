#include "servosim/scene/scene_error.hpp"

#include <utility>

namespace servosim::scene {

namespace {

std::string compose_message(const SourceMark& mark, const std::string& key, const std::string& detail) {
  std::string out = mark.str() + ": ";
  if (!key.empty()) out += key + ": ";
  return out + detail;
}

}  // namespace

SceneError::SceneError(SourceMark mark, std::string key, std::string detail)
    : std::runtime_error(compose_message(mark, key, detail)),
      mark_(std::move(mark)),
      key_(std::move(key)),
      detail_(std::move(detail)) {}

}  // namespace servosim::scene
