// The plugins found on a search path, loaded and checked once.
//
// Two ways to fill it (docs/scene-format.md, "Plugins: search order and
// trust"):
//  - for_names(): what a run does. Only the plugins a scene names are loaded:
//    plugin <name> is the first regular file <name>.so or lib<name>.so in
//    path order, and it must declare that name. No other library is opened.
//  - the scanning constructor: what `servosim plugins` does. Every shared
//    library (*.so) in each directory of the search path is loaded, in path
//    order and, within a directory, in file-name order; with `probe`, each is
//    first loaded in a child process, and one that crashes or hangs there is
//    refused without being loaded into this process.
// A
// library is refused, with a message naming the file and the reason, when it
// cannot be loaded, has no entry point, returns no descriptor, was built for
// another ABI version, has a descriptor or table of a size the host cannot
// read (plugin_abi.h, "Versions and sizes": from revision 2.0's size up to the
// host's), has an invalid descriptor (no create/destroy/last_error, unknown
// kind, a sensor without measure, a bad name or parameter spec), or declares
// a plugin name already loaded from an earlier file (the earlier one stays;
// both files are named). Refusals are collected, not thrown: a bad library on
// the path stops only the runs that ask for it.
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

// A parameter a plugin declares, copied out of the library.
struct ParamInfo {
  std::string name;
  int32_t type = 0;                          // servosim_param_type
  std::optional<std::string> default_value;  // nullopt: required
  std::string doc;
  std::string choices;  // SERVOSIM_PARAM_CHOICE: "a|b|c"
  int32_t flags = 0;    // servosim_param_flags
  int32_t min_items = 0, max_items = 0;
  double min_value = 0.0, max_value = 0.0;

  // The declaration as the ABI struct, its strings pointing into this ParamInfo
  // (valid while it lives unchanged): for sdk::check_value() and listings.
  servosim_param_spec spec() const;
};

// A plugin's code, its tables read by the size rule (abi_struct.hpp): a
// host-sized, zero-extended copy of the descriptor and of its sensor or
// controller table, and the library that keeps them mapped. Shared by a
// Plugin and every instance of it, so that the library is unloaded only
// after the last instance's destroy().
struct PluginCode {
  PluginCode() = default;
  PluginCode(const PluginCode&) = delete;  // descriptor points into it
  PluginCode& operator=(const PluginCode&) = delete;

  std::shared_ptr<const SharedLibrary> library;
  servosim_plugin descriptor{};  // descriptor.sensor / .controller point at the copies below
  servosim_sensor_api sensor{};
  servosim_controller_api controller{};
};

// A loaded, checked plugin.
struct Plugin {
  std::string name;
  int32_t kind = 0;  // servosim_kind
  std::string version;
  std::string description;
  std::vector<ParamInfo> params;
  std::string file;  // absolute path of the library
  std::shared_ptr<const PluginCode> code;

  const servosim_plugin& descriptor() const { return code->descriptor; }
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
  explicit PluginRegistry(std::vector<std::string> search_path, bool probe = false);
  // Loads the plugins `names` only (duplicates ignored).
  static PluginRegistry for_names(std::vector<std::string> search_path, const std::vector<std::string>& names);
  // Empty registry; add files with load_file().
  PluginRegistry() = default;

  // Loads one library file; a refusal is recorded, not thrown. With
  // `expected`, a library declaring another name is refused.
  void load_file(const std::string& path, const std::string& expected = {});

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
  void scan_directory(const std::string& dir, bool probe);
  void refuse(const std::string& file, const std::string& name, const std::string& reason);

  std::vector<std::string> search_path_;
  // for_names(): plugin names of the *.so files in the search path, listed
  // but not loaded, for "did you mean" and the list of what exists.
  std::vector<std::string> available_;
  bool by_name_ = false;
  std::map<std::string, Plugin> plugins_;
  std::vector<Refusal> refusals_;
};

// Loads `file` in a child process as the registry would (dlopen, entry point,
// descriptor) and says how that went: "" when the child finished (accepted or
// refused: the parent then loads it to know which), else why it must not be
// loaded here ("loading it crashed the probe (signal 11, Segmentation fault)",
// "loading it did not finish within 10 s").
std::string probe_library(const std::string& file, int timeout_seconds = 10);

// Reads a plugin's descriptor and tables by the ABI's size rule into `out`
// and checks them. Returns "" or the problems. Reads struct_size and
// abi_version before anything else (they are the ABI's first fields in
// every version).
std::string read_descriptor(const servosim_plugin* descriptor, PluginCode& out);

}  // namespace servosim::loader
