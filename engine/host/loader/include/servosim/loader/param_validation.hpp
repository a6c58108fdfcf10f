// Checks a scene's plugin parameters against what the plugin declares
// (servosim_param_spec) before create(): unknown keys, wrong types, missing
// required parameters are errors with the scene mark; defaults fill the rest.
#pragma once

#include <string>
#include <vector>

#include "servosim/loader/plugin_registry.hpp"
#include "servosim/plugin_abi.h"
#include "servosim/scene/scene.hpp"

namespace servosim::loader {

// Every declared parameter, in declaration order, with the scene's text or
// the default. Owns its text; abi() views it for create().
class ParamSet {
 public:
  struct Item {
    std::string key;
    std::string value;
    bool given = false;  // from the scene (false: the default)
  };

  const std::vector<Item>& items() const { return items_; }
  const std::string* find(const std::string& key) const;
  // Pointers into this set: valid while it lives and is not modified.
  std::vector<servosim_param> abi() const;

  void add(std::string key, std::string value, bool given);

 private:
  std::vector<Item> items_;
};

// Who the parameters belong to, for messages.
struct ParamOwner {
  std::string field;        // "sensors[0]", "controller": messages say "<field>.params.<key>"
  std::string description;  // "sensor 'points'", "the controller"
  scene::SourceMark mark;   // where the owner is written (for a missing parameter)
};

// Throws PluginError listing every problem, one per line:
//   scene.yaml:12:5: sensors[0].params.gainn: unknown parameter of plugin 'x'; it takes: a, b (did you mean 'gain'?)
//   scene.yaml:12:5: sensors[0].params.gain: expected a number, got 'abc' (plugin 'x')
//   scene.yaml:10:3: sensors[0] (sensor 'points'): missing required parameter 'target' (string: doc) of plugin 'x'
ParamSet validate_params(const Plugin& plugin, const std::vector<scene::PluginParam>& given, const ParamOwner& owner);

// "file:line:col" (the parts that are known), "" when the mark is empty.
std::string format_mark(const scene::SourceMark& mark);

}  // namespace servosim::loader
