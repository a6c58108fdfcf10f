#include "servosim/loader/plugin_registry.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <sstream>
#include <system_error>

#include "servosim/abi_names.hpp"
#include "servosim/loader/abi_struct.hpp"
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

servosim_param_spec ParamInfo::spec() const {
  servosim_param_spec s{};
  s.struct_size = sizeof s;
  s.type = type;
  s.name = name.c_str();
  s.default_value = default_value ? default_value->c_str() : nullptr;
  s.doc = doc.c_str();
  s.choices = type == SERVOSIM_PARAM_CHOICE ? choices.c_str() : nullptr;
  s.flags = flags;
  s.min_items = min_items;
  s.max_items = max_items;
  s.min_value = min_value;
  s.max_value = max_value;
  return s;
}

std::string read_descriptor(const servosim_plugin* d, PluginCode& out) {
  if (!d) return "the entry point returned no descriptor (NULL)";
  if (reinterpret_cast<std::uintptr_t>(d) % alignof(servosim_plugin) != 0)
    return "the descriptor is misaligned (address " + std::to_string(reinterpret_cast<std::uintptr_t>(d)) + ")";
  if (d->abi_version != SERVOSIM_ABI_VERSION)
    return "ABI version " + std::to_string(d->abi_version) + ", the host's is " +
           std::to_string(SERVOSIM_ABI_VERSION) + " (rebuild the plugin against this servosim)";
  if (std::string p = accept_struct(d, SERVOSIM_PLUGIN_SIZE_2_0, out.descriptor, "descriptor"); !p.empty()) return p;
  const servosim_plugin& c = out.descriptor;

  std::vector<std::string> problems;
  if (!c.name || !sdk::is_valid_name(c.name))
    problems.push_back("invalid plugin name " + quoted(c.name) + " (must match [a-z0-9_]+)");
  if (c.kind != SERVOSIM_KIND_SENSOR && c.kind != SERVOSIM_KIND_CONTROLLER)
    problems.push_back("unknown kind " + std::to_string(c.kind) + " (1: sensor, 2: controller)");
  if (!c.version) problems.push_back("no version (NULL)");
  if (!c.create) problems.push_back("missing create()");
  if (!c.destroy) problems.push_back("missing destroy()");
  if (!c.last_error) problems.push_back("missing last_error()");
  if (c.kind == SERVOSIM_KIND_SENSOR) {
    if (std::string p = accept_struct(c.sensor, SERVOSIM_SENSOR_API_SIZE_2_0, out.sensor, "sensor table"); !p.empty()) {
      problems.push_back(p);
    } else {
      if (!out.sensor.dimension) problems.push_back("sensor without dimension()");
      if (!out.sensor.feature_info) problems.push_back("sensor without feature_info()");
      if (!out.sensor.measure) problems.push_back("sensor without measure()");
    }
    if (c.controller) problems.push_back("a sensor with a controller table");
  }
  if (c.kind == SERVOSIM_KIND_CONTROLLER) {
    if (std::string p = accept_struct(c.controller, SERVOSIM_CONTROLLER_API_SIZE_2_0, out.controller, "controller table");
        !p.empty()) {
      problems.push_back(p);
    } else if (!out.controller.compute) {
      problems.push_back("controller without compute()");
    }
    if (c.sensor) problems.push_back("a controller with a sensor table");
  }
  out.descriptor.sensor = c.kind == SERVOSIM_KIND_SENSOR ? &out.sensor : nullptr;
  out.descriptor.controller = c.kind == SERVOSIM_KIND_CONTROLLER ? &out.controller : nullptr;

  if (c.param_count < 0 || (c.param_count > 0 && !c.params)) {
    problems.push_back("invalid parameter table (param_count " + std::to_string(c.param_count) + ")");
  } else if (c.param_count > 0) {
    std::set<std::string> seen;
    const uint32_t stride = c.params->struct_size;  // every spec has the first one's size
    for (int32_t i = 0; i < c.param_count; ++i) {
      servosim_param_spec p{};
      const servosim_param_spec* raw = SERVOSIM_ELEMENT(servosim_param_spec, c.params, i);
      std::string why = raw->struct_size != stride ? "its struct_size " + std::to_string(raw->struct_size) +
                                                         " differs from the first spec's " + std::to_string(stride)
                                                   : accept_struct(raw, SERVOSIM_PARAM_SPEC_SIZE_2_0, p, "spec");
      const std::string label = "parameter " + std::to_string(i) + " " + (why.empty() ? quoted(p.name) : "");
      if (!why.empty()) {
        problems.push_back(label + why);
        break;  // the stride cannot be trusted any further
      }
      if (!p.name || !sdk::is_valid_param_name(p.name)) {
        problems.push_back(label + ": invalid name (must match [A-Za-z_][A-Za-z0-9_]*)");
        continue;
      }
      if (!seen.insert(p.name).second) problems.push_back(label + ": declared twice");
      if (const std::string spec_problem = sdk::check_spec(p); !spec_problem.empty())
        problems.push_back(label + ": " + spec_problem);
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

PluginRegistry::PluginRegistry(std::vector<std::string> search_path, bool probe)
    : search_path_(std::move(search_path)) {
  for (const std::string& dir : search_path_) scan_directory(dir, probe);
}

PluginRegistry PluginRegistry::for_names(std::vector<std::string> search_path, const std::vector<std::string>& names) {
  PluginRegistry r;
  r.search_path_ = std::move(search_path);
  r.by_name_ = true;
  std::set<std::string> stems;
  for (const std::string& dir : r.search_path_) {
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
      if (it->path().extension() != ".so") continue;
      std::string stem = it->path().stem().string();
      if (stem.rfind("lib", 0) == 0) stem.erase(0, 3);
      stems.insert(stem);
    }
  }
  r.available_.assign(stems.begin(), stems.end());
  std::set<std::string> done;
  for (const std::string& name : names) {
    if (!done.insert(name).second || !sdk::is_valid_name(name)) continue;
    for (const std::string& dir : r.search_path_) {
      bool found = false;
      for (const std::string& file : {name + ".so", "lib" + name + ".so"}) {
        const fs::path candidate = fs::path(dir) / file;
        std::error_code ec;
        if (!fs::is_regular_file(candidate, ec)) continue;  // a directory, a FIFO, a device: not a library
        r.load_file(candidate.string(), name);
        found = true;
        break;
      }
      if (found) break;
    }
  }
  return r;
}

void PluginRegistry::scan_directory(const std::string& dir, bool probe) {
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
  for (const std::string& f : files) {
    if (probe) {
      if (const std::string why = probe_library(f); !why.empty()) {
        refuse(absolute_path(f), "", why);
        continue;
      }
    }
    load_file(f);
  }
}

void PluginRegistry::refuse(const std::string& file, const std::string& name, const std::string& reason) {
  refusals_.push_back(Refusal{file, name, reason});
}

void PluginRegistry::load_file(const std::string& path, const std::string& expected) {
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
  auto code = std::make_shared<PluginCode>();
  const std::string problem = read_descriptor(d, *code);
  if (!problem.empty()) {
    // The name is trusted only once the version and size are right.
    const bool readable = code->descriptor.struct_size != 0 && code->descriptor.abi_version == SERVOSIM_ABI_VERSION;
    refuse(file, readable && code->descriptor.name ? code->descriptor.name : "", problem);
    return;
  }
  const servosim_plugin& c = code->descriptor;
  if (!expected.empty() && expected != c.name) {
    refuse(file, expected,
           "the file of plugin '" + expected + "' declares the plugin '" + std::string(c.name) + "' (rename the file "
           "or the plugin)");
    return;
  }
  if (const auto it = plugins_.find(c.name); it != plugins_.end()) {
    refuse(file, c.name,
           "duplicate plugin name '" + std::string(c.name) + "': already loaded from " + it->second.file +
               " (this file is ignored)");
    return;
  }

  Plugin p;
  p.name = c.name;
  p.kind = c.kind;
  p.version = c.version;
  p.description = c.description ? c.description : "";
  for (int32_t i = 0; i < c.param_count; ++i) {
    servosim_param_spec s{};
    accept_struct(SERVOSIM_ELEMENT(servosim_param_spec, c.params, i), SERVOSIM_PARAM_SPEC_SIZE_2_0, s, "spec");
    ParamInfo info;
    info.name = s.name;
    info.type = s.type;
    if (s.default_value) info.default_value = s.default_value;
    info.doc = s.doc ? s.doc : "";
    info.choices = s.choices ? s.choices : "";
    info.flags = s.flags;
    info.min_items = s.min_items;
    info.max_items = s.max_items;
    info.min_value = s.min_value;
    info.max_value = s.max_value;
    p.params.push_back(std::move(info));
  }
  p.file = file;
  code->library = std::move(library);
  p.code = std::move(code);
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
  std::vector<std::string> known = available_;  // by name: the libraries present, not loaded
  if (!by_name_)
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
                        (nearest.empty() ? std::string() : " (did you mean '" + nearest + "'?)") +
                        (by_name_ ? "\n  looked for " + name + ".so and lib" + name + ".so in: " : "\n  searched: ") +
                        (dirs.empty() ? std::string("(empty search path)") : join(dirs, ", ")) +
                        (by_name_ ? "\n  plugin libraries there: " : "\n  known plugins: ") +
                        (known.empty() ? std::string("(none)") : join(known, ", "));
  if (!refusals_.empty()) {
    std::vector<std::string> refused;
    for (const Refusal& r : refusals_) refused.push_back(r.message());
    message += "\n  refused libraries:\n    " + join(refused, "\n    ");
  }
  message += "\n  (add a directory with --plugin-path, the scene's plugin_path or SERVOSIM_PLUGIN_PATH)";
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
