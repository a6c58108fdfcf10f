#include "servosim/loader/plugin_registry.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <sstream>
#include <system_error>

#include "servosim/abi_names.hpp"
#include "servosim/loader/plugin_error.hpp"
#include "servosim/scene/suggest.hpp"
#include "servosim/sdk_params.hpp"

#ifndef SERVOSIM_BUILD_DIR
#define SERVOSIM_BUILD_DIR ""
#endif
#ifndef SERVOSIM_BUILD_PLUGIN_DIR
#define SERVOSIM_BUILD_PLUGIN_DIR ""
#endif
#ifndef SERVOSIM_INSTALL_PLUGIN_DIR
#define SERVOSIM_INSTALL_PLUGIN_DIR ""
#endif

namespace fs = std::filesystem;

namespace servosim::loader {

namespace {

std::string absolute_path(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::absolute(path, ec);
  if (ec) return path;
  return p.lexically_normal().string();
}

// A path with symlinks resolved where it exists: the key for "same directory".
std::string identity(const std::string& path) {
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(path, ec);
  return ec ? path : p.string();
}

bool is_inside(const fs::path& file, const fs::path& dir) {
  const auto f = file.lexically_normal();
  const auto d = dir.lexically_normal();
  auto fi = f.begin();
  for (auto di = d.begin(); di != d.end(); ++di, ++fi) {
    if (di->empty()) continue;  // trailing separator
    if (fi == f.end() || *fi != *di) return false;
  }
  return true;
}

fs::path running_executable() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe;
}

std::string join(const std::vector<std::string>& items, const char* separator) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? separator : "") + items[i];
  return out;
}

// "camera_points.so" and "libcamera_points.so" both name plugin "camera_points".
bool file_names_plugin(const std::string& file, const std::string& name) {
  const std::string stem = fs::path(file).stem().string();
  return stem == name || stem == "lib" + name;
}

std::string quoted(const char* text) { return text ? "'" + std::string(text) + "'" : std::string("NULL"); }

}  // namespace

const ParamInfo* Plugin::find_param(const std::string& key) const {
  for (const ParamInfo& p : params)
    if (p.name == key) return &p;
  return nullptr;
}

std::string check_descriptor(const servosim_plugin* d) {
  if (!d) return "the entry point returned no descriptor (NULL)";
  if (reinterpret_cast<std::uintptr_t>(d) % alignof(servosim_plugin) != 0)
    return "the descriptor is misaligned (address " + std::to_string(reinterpret_cast<std::uintptr_t>(d)) + ")";
  if (d->abi_version != SERVOSIM_ABI_VERSION)
    return "ABI version " + std::to_string(d->abi_version) + ", the host's is " +
           std::to_string(SERVOSIM_ABI_VERSION) + " (rebuild the plugin against this servosim)";
  if (d->struct_size != sizeof(servosim_plugin))
    return "descriptor struct_size " + std::to_string(d->struct_size) + " bytes, the host's is " +
           std::to_string(sizeof(servosim_plugin)) + " (built against a different plugin_abi.h)";

  std::vector<std::string> problems;
  if (!d->name || !sdk::is_valid_name(d->name))
    problems.push_back("invalid plugin name " + quoted(d->name) + " (must match [a-z0-9_]+)");
  if (d->kind != SERVOSIM_KIND_SENSOR && d->kind != SERVOSIM_KIND_CONTROLLER)
    problems.push_back("unknown kind " + std::to_string(d->kind) + " (1: sensor, 2: controller)");
  if (!d->version) problems.push_back("no version (NULL)");
  if (!d->create) problems.push_back("missing create()");
  if (!d->destroy) problems.push_back("missing destroy()");
  if (!d->last_error) problems.push_back("missing last_error()");
  if (d->kind == SERVOSIM_KIND_SENSOR) {
    if (!d->sensor.dimension) problems.push_back("sensor without dimension()");
    if (!d->sensor.feature_name) problems.push_back("sensor without feature_name()");
    if (!d->sensor.measure) problems.push_back("sensor without measure()");
  }
  if (d->kind == SERVOSIM_KIND_CONTROLLER && !d->controller.compute)
    problems.push_back("controller without compute()");

  if (d->param_count < 0 || (d->param_count > 0 && !d->params)) {
    problems.push_back("invalid parameter table (param_count " + std::to_string(d->param_count) + ")");
  } else {
    std::set<std::string> seen;
    for (int32_t i = 0; i < d->param_count; ++i) {
      const servosim_param_spec& p = d->params[i];
      const std::string label = "parameter " + std::to_string(i) + " " + quoted(p.name);
      if (!p.name || !sdk::is_valid_param_name(p.name)) {
        problems.push_back(label + ": invalid name (must match [A-Za-z_][A-Za-z0-9_]*)");
        continue;
      }
      if (!seen.insert(p.name).second) problems.push_back(label + ": declared twice");
      if (!sdk::is_known_param_type(p.type)) {
        problems.push_back(label + ": unknown type " + std::to_string(p.type));
        continue;
      }
      if (p.default_value && !sdk::is_valid_value(p.type, p.default_value))
        problems.push_back(label + ": default '" + p.default_value + "' is not " + sdk::expected_form(p.type));
    }
  }
  if (problems.empty()) return "";
  return "invalid descriptor: " + join(problems, "; ");
}

std::vector<std::string> PluginRegistry::default_search_path(const std::vector<std::string>& first) {
  std::vector<std::string> candidates = first;
  if (const char* env = std::getenv("SERVOSIM_PLUGIN_PATH")) {
    std::string entry;
    std::istringstream in(env);
    while (std::getline(in, entry, ':'))
      if (!entry.empty()) candidates.push_back(entry);
  }
  const fs::path exe = running_executable();
  const std::string build_dir = SERVOSIM_BUILD_DIR;
  if (!build_dir.empty() && !exe.empty() && is_inside(exe, build_dir))
    candidates.push_back(SERVOSIM_BUILD_PLUGIN_DIR);
  if (!exe.empty()) candidates.push_back((exe.parent_path() / ".." / "lib" / "servosim" / "plugins").string());
  candidates.push_back(SERVOSIM_INSTALL_PLUGIN_DIR);

  std::vector<std::string> path;
  std::set<std::string> seen;
  for (const std::string& c : candidates) {
    if (c.empty()) continue;
    const std::string dir = absolute_path(c);
    if (seen.insert(identity(dir)).second) path.push_back(dir);
  }
  return path;
}

PluginRegistry::PluginRegistry(std::vector<std::string> search_path) : search_path_(std::move(search_path)) {
  for (const std::string& dir : search_path_) scan_directory(dir);
}

void PluginRegistry::scan_directory(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  std::vector<std::string> files;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code type_ec;
    if (it->path().extension() == ".so" && it->is_regular_file(type_ec)) files.push_back(it->path().string());
  }
  if (ec) {
    refuse(dir, "", "cannot read the directory: " + ec.message());
    return;
  }
  std::sort(files.begin(), files.end());
  for (const std::string& f : files) load_file(f);
}

void PluginRegistry::refuse(const std::string& file, const std::string& name, const std::string& reason) {
  refusals_.push_back(Refusal{file, name, reason});
}

void PluginRegistry::load_file(const std::string& path) {
  const std::string file = absolute_path(path);
  std::shared_ptr<SharedLibrary> library;
  try {
    library = std::make_shared<SharedLibrary>(SharedLibrary::open(file));
  } catch (const PluginError& e) {
    const std::string prefix = file + ": ";
    std::string why = e.what();
    if (why.compare(0, prefix.size(), prefix) == 0) why = why.substr(prefix.size());
    refuse(file, "", why);
    return;
  }
  void* entry = library->symbol(SERVOSIM_ENTRY_POINT);
  if (!entry) {
    refuse(file, "",
           "no entry point '" SERVOSIM_ENTRY_POINT "' (not a servosim plugin, or its registration macro is missing)");
    return;
  }
  const auto entry_fn = reinterpret_cast<servosim_plugin_entry_fn>(entry);
  const servosim_plugin* d = entry_fn(SERVOSIM_ABI_VERSION);
  const std::string problem = check_descriptor(d);
  if (!problem.empty()) {
    // The name is trusted only once version and size are right.
    const bool readable = d && d->abi_version == SERVOSIM_ABI_VERSION && d->struct_size == sizeof(servosim_plugin);
    refuse(file, readable && d->name ? d->name : "", problem);
    return;
  }
  if (const auto it = plugins_.find(d->name); it != plugins_.end()) {
    refuse(file, d->name,
           "duplicate plugin name '" + std::string(d->name) + "': already loaded from " + it->second.file +
               " (this file is ignored)");
    return;
  }

  Plugin p;
  p.name = d->name;
  p.kind = d->kind;
  p.version = d->version;
  p.description = d->description ? d->description : "";
  for (int32_t i = 0; i < d->param_count; ++i) {
    const servosim_param_spec& s = d->params[i];
    ParamInfo info;
    info.name = s.name;
    info.type = s.type;
    if (s.default_value) info.default_value = s.default_value;
    info.doc = s.doc ? s.doc : "";
    p.params.push_back(std::move(info));
  }
  p.file = file;
  p.descriptor = d;
  p.library = std::move(library);
  plugins_.emplace(p.name, std::move(p));
}

std::vector<const Plugin*> PluginRegistry::plugins() const {
  std::vector<const Plugin*> out;
  for (const auto& [name, p] : plugins_) out.push_back(&p);
  return out;
}

const Plugin* PluginRegistry::find(const std::string& name) const {
  const auto it = plugins_.find(name);
  return it == plugins_.end() ? nullptr : &it->second;
}

const Plugin& PluginRegistry::get(const std::string& name) const {
  if (const Plugin* p = find(name)) return *p;

  std::vector<std::string> reasons;
  for (const Refusal& r : refusals_)
    if (r.name == name || (r.name.empty() && file_names_plugin(r.file, name))) reasons.push_back(r.message());
  if (!reasons.empty())
    throw PluginError("plugin '" + name + "' was refused:\n  " + join(reasons, "\n  "));

  std::vector<std::string> dirs;
  for (const std::string& d : search_path_) {
    std::error_code ec;
    dirs.push_back(fs::is_directory(d, ec) ? d : d + " (missing)");
  }
  std::vector<std::string> known;
  for (const auto& [n, p] : plugins_) known.push_back(n);
  // The nearest known name, when it is a plausible misspelling.
  std::string nearest;
  std::size_t best = std::max<std::size_t>(2, name.size() / 3) + 1;
  for (const std::string& n : known) {
    const std::size_t d = scene::edit_distance(name, n, scene::LetterCase::Sensitive);
    if (d < best) {
      best = d;
      nearest = n;
    }
  }
  std::string message = "no plugin named '" + name + "'" +
                        (nearest.empty() ? std::string() : " (did you mean '" + nearest + "'?)") + "\n  searched: " +
                        (dirs.empty() ? std::string("(empty search path)") : join(dirs, ", ")) +
                        "\n  known plugins: " + (known.empty() ? std::string("(none)") : join(known, ", "));
  if (!refusals_.empty()) {
    std::vector<std::string> refused;
    for (const Refusal& r : refusals_) refused.push_back(r.message());
    message += "\n  refused libraries:\n    " + join(refused, "\n    ");
  }
  message += "\n  (add a directory with the scene's plugin_path or SERVOSIM_PLUGIN_PATH)";
  throw PluginError(message);
}

const Plugin& PluginRegistry::get(const std::string& name, int32_t kind) const {
  const Plugin& p = get(name);
  if (p.kind != kind)
    throw PluginError("plugin '" + name + "' (" + p.file + ") is a " + sdk::kind_name(p.kind) + ", not a " +
                      sdk::kind_name(kind));
  return p;
}

}  // namespace servosim::loader
