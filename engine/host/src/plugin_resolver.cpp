#include "servosim/host/plugin_resolver.hpp"

#include "servosim/loader/param_validation.hpp"
#include "servosim/loader/plugin_error.hpp"

namespace servosim::host {

PluginResolver registry_resolver(const loader::PluginRegistry& registry) {
  return [&registry](const std::string& name, servosim_kind kind, const std::vector<scene::PluginParam>& params,
                     const scene::SourceMark& mark, const std::string& where) {
    const loader::Plugin* plugin = nullptr;
    try {
      plugin = &registry.get(name, kind);
    } catch (const loader::PluginError& e) {  // points at the plugin name
      const std::string at = loader::format_mark(mark);
      throw SetupError((at.empty() ? "" : at + ": ") + where + ": " + e.what());
    }
    try {
      // "sensors[0] (points)" -> field "sensors[0]", description "sensor 'points'".
      loader::ParamOwner owner;
      owner.field = where.substr(0, where.find(' '));
      owner.description = where;
      owner.mark = mark;
      const loader::ParamSet set = loader::validate_params(*plugin, params, owner);
      ResolvedPlugin out;
      out.descriptor = plugin->descriptor;
      for (const auto& item : set.items()) out.params.emplace_back(item.key, item.value);
      return out;
    } catch (const loader::PluginError& e) {  // already names the parameter's file:line:col
      throw SetupError(e.what());
    }
  };
}

loader::PluginRegistry registry_for(const scene::Scene& scene, const std::vector<std::string>& extra_dirs) {
  std::vector<std::string> first = extra_dirs;
  first.insert(first.end(), scene.plugin_path.begin(), scene.plugin_path.end());
  first.push_back(scene.directory);
  return loader::PluginRegistry(loader::PluginRegistry::default_search_path(first));
}

}  // namespace servosim::host
