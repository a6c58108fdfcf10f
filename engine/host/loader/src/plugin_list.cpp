#include "servosim/loader/plugin_list.hpp"

#include <algorithm>
#include <filesystem>
#include <system_error>

#include "servosim/abi_names.hpp"
#include "servosim/sdk_params.hpp"

namespace servosim::loader {

namespace {

std::string pad(const std::string& text, std::size_t width) {
  return text.size() >= width ? text : text + std::string(width - text.size(), ' ');
}

}  // namespace

std::string format_plugin(const Plugin& plugin) {
  std::string out = plugin.name + " (" + sdk::kind_name(plugin.kind) + ", version " + plugin.version + ")\n";
  if (!plugin.description.empty()) out += "  " + plugin.description + "\n";
  out += "  file: " + plugin.file + "\n";
  if (plugin.params.empty()) {
    out += "  parameters: none\n";
    return out;
  }
  std::size_t name_w = 0, type_w = 0, default_w = 0;
  std::vector<std::string> defaults;
  for (const ParamInfo& p : plugin.params) {
    defaults.push_back(p.default_value ? "= \"" + *p.default_value + "\"" : "required");
    name_w = std::max(name_w, p.name.size());
    type_w = std::max(type_w, std::string(sdk::param_type_name(p.type)).size());
    default_w = std::max(default_w, defaults.back().size());
  }
  out += "  parameters:\n";
  for (std::size_t i = 0; i < plugin.params.size(); ++i) {
    const ParamInfo& p = plugin.params[i];
    std::string doc = p.doc;
    // What the host checks beyond the type: the choices, bounds, list length.
    const servosim_param_spec spec = p.spec();
    std::string rule;
    if (p.type == SERVOSIM_PARAM_CHOICE) {
      rule = sdk::constraint_text(spec);
    } else {
      rule = sdk::items_text(spec);
      const std::string bounds = sdk::bounds_text(spec);
      if (!bounds.empty()) rule += (rule.empty() ? "" : ", ") + std::string(rule.empty() ? "" : "each ") + bounds;
    }
    if (!rule.empty()) doc += (doc.empty() ? "" : " ") + std::string("[") + rule + "]";
    std::string line = "    " + pad(p.name, name_w) + "  " + pad(sdk::param_type_name(p.type), type_w) + "  " +
                       (doc.empty() ? defaults[i] : pad(defaults[i], default_w) + "  " + doc);
    out += line + "\n";
  }
  return out;
}

std::string format_plugin_list(const PluginRegistry& registry) {
  std::string out;
  const auto plugins = registry.plugins();
  if (plugins.empty()) out += "no plugins found\n";
  for (const Plugin* p : plugins) out += format_plugin(*p) + "\n";
  out += "search path:\n";
  if (registry.search_path().empty()) out += "  (empty)\n";
  for (const std::string& dir : registry.search_path()) {
    std::error_code ec;
    out += "  " + dir + (std::filesystem::is_directory(dir, ec) ? "" : " (missing)") + "\n";
  }
  if (!registry.refusals().empty()) {
    out += "refused libraries:\n";
    for (const Refusal& r : registry.refusals()) out += "  " + r.message() + "\n";
  }
  return out;
}

}  // namespace servosim::loader
