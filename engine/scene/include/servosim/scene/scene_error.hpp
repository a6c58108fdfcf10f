// The error a user's scene file causes. what() reads
//   scenes/x.yaml:12:5: controller.gain: expected a number or a map {adaptive: ...}, got 'fast'
// (file:line:column, the key path, then what was expected and what was found);
// programs read the parts apart with mark(), key() and detail().
#pragma once

#include <stdexcept>
#include <string>

#include "servosim/scene/scene.hpp"

namespace servosim::scene {

class SceneError : public std::runtime_error {
 public:
  // key: the dotted path of the offending key, "cameras[0].intrinsics.fx";
  // empty where the error concerns a whole file.
  SceneError(SourceMark mark, std::string key, std::string detail);

  const SourceMark& mark() const noexcept { return mark_; }
  const std::string& key() const noexcept { return key_; }
  const std::string& detail() const noexcept { return detail_; }

 private:
  SourceMark mark_;
  std::string key_;
  std::string detail_;
};

}  // namespace servosim::scene
