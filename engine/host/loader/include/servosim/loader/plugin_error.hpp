// The one exception type of the plugin loader: a refused or missing plugin,
// a failed create(), parameters that do not match a plugin's declaration.
// Messages name the file, the field and what was expected.
#pragma once

#include <stdexcept>

namespace servosim::loader {

class PluginError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace servosim::loader
