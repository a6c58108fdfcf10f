// The plugins found on a search path, loaded and checked once.
//
// Every shared library (*.so) in each directory of the search path is
// loaded, in path order and, within a directory, in file-name order. A
// library is refused, with a message naming the file and the reason, when it
// cannot be loaded, has no entry point, returns no descriptor, was built for
// another ABI version or descriptor size, has an invalid descriptor (no
// create/destroy/last_error, unknown kind, a sensor without measure, a bad
// name or parameter spec), or declares a plugin name already loaded from an
// earlier file (the earlier one stays; both files are named). Refusals are
// collected, not thrown: a bad library on the path stops only the runs that
// ask for it.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "servosim/loader/shared_library.hpp"
#include "servosim/plugin_abi.h"

namespace servosim::loader {

// A parameter a plugin declares.
struct ParamInfo {
  std::string name;
  int32_t type = 0;                          // servosim_param_type
  std::optional<std::string> default_value;  // nullopt: required
  std::string doc;
};

// A loaded, checked plugin. `library` keeps its code mapped for as long as
// this Plugin or any instance of it lives.
struct Plugin {
  std::string name;
  int32_t kind = 0;  // servosim_kind
  std::string version;
  std::string description;
  std::vector<ParamInfo> params;
  std::string file;  // absolute path of the library
  const servosim_plugin* descriptor = nullptr;
  std::shared_ptr<const SharedLibrary> library;

  const ParamInfo* find_param(const std::string& key) const;
};

// A library that was not accepted.
struct Refusal {
  std::string file;
  std::string name;  // the plugin's name when the descriptor could be read, else ""
  std::string reason;
  std::string message() const { return file + ": " + reason; }
};

class PluginRegistry {
 public:
  // The search path, in order: `first` (the scene's plugin_path and the
  // scene's directory, as the caller gives them), each entry of the
  // colon-separated SERVOSIM_PLUGIN_PATH, the build tree's plugin directory
  // (only when the running program lives in that build tree), then the
  // install directory (<exe>/../lib/servosim/plugins and the configured
  // <prefix>/lib/servosim/plugins). Relative entries are made absolute from
  // the working directory; duplicates are dropped.
  static std::vector<std::string> default_search_path(const std::vector<std::string>& first = {});

  // Scans the directories (not recursively). Missing directories are kept
  // in search_path() and skipped.
  explicit PluginRegistry(std::vector<std::string> search_path);
  // Empty registry; add files with load_file().
  PluginRegistry() = default;

  // Loads one library file; a refusal is recorded, not thrown.
  void load_file(const std::string& path);

  const std::vector<std::string>& search_path() const { return search_path_; }
  const std::vector<Refusal>& refusals() const { return refusals_; }
  // Every accepted plugin, by name.
  std::vector<const Plugin*> plugins() const;
  const Plugin* find(const std::string& name) const;

  // The plugin `name`. Throws PluginError: when it was refused, with the
  // file and the reason; when it is unknown, listing the search path and
  // the known names; when kind is given and differs.
  const Plugin& get(const std::string& name) const;
  const Plugin& get(const std::string& name, int32_t kind) const;

 private:
  void scan_directory(const std::string& dir);
  void refuse(const std::string& file, const std::string& name, const std::string& reason);

  std::vector<std::string> search_path_;
  std::map<std::string, Plugin> plugins_;
  std::vector<Refusal> refusals_;
};

// The problems of a descriptor, "" when there are none. Reads struct_size
// and abi_version before anything else (they are the ABI's first fields).
std::string check_descriptor(const servosim_plugin* descriptor);

}  // namespace servosim::loader
