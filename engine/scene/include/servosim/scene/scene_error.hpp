// The error a user's scene file causes. what() reads
//   scenes/x.yaml:12:5: controller.gain: expected a number or a map {adaptive: ...}, got 'fast'
// (file:line:column, the key path, then what was expected and what was found);
// programs read the parts apart with mark(), key() and detail(). An error in
// an included file adds, one line each, the include entries that led to it,
// innermost first:
//   common/world.yaml:3:13: world.bodies[0].name: expected a name ..., got '1 2'
//     included from scenes/x.yaml:1:10
// Text the file wrote is echoed escaped (\xNN for bytes that do not print)
// and cut to a bounded length.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "servosim/scene/scene.hpp"

namespace servosim::scene {

class SceneError : public std::runtime_error {
 public:
  // key: the dotted path of the offending key, "cameras[0].intrinsics.fx";
  // empty where the error concerns a whole file. included_from: the marks of
  // the include entries through which the mark's file was loaded, innermost
  // first (empty for the top-level file).
  SceneError(SourceMark mark, std::string key, std::string detail, std::vector<SourceMark> included_from = {});

  const SourceMark& mark() const noexcept { return mark_; }
  const std::string& key() const noexcept { return key_; }
  const std::string& detail() const noexcept { return detail_; }
  const std::vector<SourceMark>& included_from() const noexcept { return included_from_; }

 private:
  SourceMark mark_;
  std::string key_;
  std::string detail_;
  std::vector<SourceMark> included_from_;
};

}  // namespace servosim::scene
