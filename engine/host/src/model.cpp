#include "servosim/host/model.hpp"

#include "servosim/loader/plugin_error.hpp"
#include "servosim/scene/scene_error.hpp"
#include "servosim/world/world_model.hpp"

namespace servosim::host {

namespace {

std::string at(const scene::SourceMark& mark) {
  const std::string m = loader::format_mark(mark);
  return m.empty() ? "" : m + ": ";
}

// `params` checked against `plugin`'s declaration, the defaults filled in;
// `field` and `description` name them in messages ("sensors[0]", "sensor 'points'").
loader::ParamSet validated(const loader::Plugin& plugin, const std::vector<scene::PluginParam>& params,
                           const scene::SourceMark& mark, const std::string& field, const std::string& description) {
  try {
    loader::ParamOwner owner;
    owner.field = field;
    owner.description = description;
    owner.mark = mark;
    return loader::validate_params(plugin, params, owner);
  } catch (const loader::PluginError& e) {  // already names the parameter's file:line:col
    throw SetupError(e.what());
  }
}

// The plugin `name` of `kind` with the entry's parameters validated.
// `label` names the entry in messages ("sensors[0] (points)", "controller").
ResolvedPlugin resolve(const loader::PluginRegistry& registry, const std::string& name, servosim_kind kind,
                       const std::vector<scene::PluginParam>& params, const scene::SourceMark& mark,
                       const std::string& label, const std::string& field, const std::string& description) {
  ResolvedPlugin out;
  try {
    out.plugin = registry.get(name, kind);
  } catch (const loader::PluginError& e) {  // points at the plugin name
    throw SetupError(at(mark) + label + ": " + e.what());
  }
  out.params = validated(out.plugin, params, mark, field, description);
  return out;
}

// The same parameters, as written (their marks aside).
bool same_params(const std::vector<scene::PluginParam>& a, const std::vector<scene::PluginParam>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].key != b[i].key || a[i].value != b[i].value || a[i].is_list != b[i].is_list || a[i].items != b[i].items)
      return false;
  return true;
}

// The parameters of an entry of a variant, validated again by the base's
// plugin when they differ from the base's (a sweep varies them).
ResolvedPlugin revalidate(const ResolvedPlugin& base, const std::vector<scene::PluginParam>& base_params,
                          const std::vector<scene::PluginParam>& params, const scene::SourceMark& mark,
                          const std::string& field, const std::string& description) {
  if (same_params(base_params, params)) return base;
  return {base.plugin, validated(base.plugin, params, mark, field, description)};
}

}  // namespace

Model::Model(scene::Scene scene, const loader::PluginRegistry& registry) : scene_(std::move(scene)) {
  if (scene_.cameras.empty()) throw SetupError(scene_.file + ": the scene has no camera to control");
  bool primary = false;
  for (std::size_t i = 0; i < scene_.sensors.size(); ++i) {
    const scene::Sensor& spec = scene_.sensors[i];
    const std::string where = at(spec.mark) + sensor_label(i) + ": ";
    if (scene_.find_camera(spec.frame) == nullptr && scene_.find_body(spec.frame) == nullptr &&
        scene_.find_frame(spec.frame) == nullptr)
      throw SetupError(where + "unknown frame '" + spec.frame + "'");
    sensors_.push_back(resolve(registry, spec.plugin, SERVOSIM_KIND_SENSOR, spec.params, spec.plugin_mark,
                               sensor_label(i), "sensors[" + std::to_string(i) + "]", "sensor '" + spec.name + "'"));
    primary = primary || spec.role == scene::Sensor::Role::Primary;
  }
  if (!primary) throw SetupError(scene_.file + ": no primary sensor: nothing to regulate");
  try {
    world_ = std::make_shared<const world::WorldModel>(scene_);
  } catch (const scene::SceneError&) {  // a mesh that cannot be used: marked at the shape's `file:`
    throw;
  } catch (const std::exception& e) {
    throw SetupError(scene_.file + ": " + e.what());
  }
  const scene::Controller& c = scene_.controller;
  controller_ = resolve(registry, c.plugin, SERVOSIM_KIND_CONTROLLER, c.params, c.plugin_mark, "controller",
                        "controller", "the controller");
}

Model::Model(const Model& base, scene::Scene varied)
    : scene_(std::move(varied)), world_(std::make_shared<const world::WorldModel>(base.world().variant(scene_))) {
  for (std::size_t i = 0; i < scene_.sensors.size(); ++i) {
    const scene::Sensor& spec = scene_.sensors[i];
    sensors_.push_back(revalidate(base.sensors_.at(i), base.scene_.sensors.at(i).params, spec.params, spec.mark,
                                  "sensors[" + std::to_string(i) + "]", "sensor '" + spec.name + "'"));
  }
  controller_ = revalidate(base.controller_, base.scene_.controller.params, scene_.controller.params,
                           scene_.controller.mark, "controller", "the controller");
}

std::string Model::sensor_label(std::size_t i) const {
  return "sensors[" + std::to_string(i) + "] (" + scene_.sensors.at(i).name + ")";
}

uint64_t instance_seed(uint64_t scene_seed, const std::string& instance_name) {
  uint64_t h = 1469598103934665603ull;  // FNV-1a offset basis
  for (const unsigned char c : instance_name) {
    h ^= c;
    h *= 1099511628211ull;  // FNV prime
  }
  uint64_t z = scene_seed ^ h;  // splitmix64 finalizer
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

loader::PluginRegistry registry_for(const scene::Scene& scene, const std::vector<std::string>& extra_dirs) {
  // The scene's own directory is searched only when its plugin_path names it
  // (a library beside a downloaded scene is not trusted for being there).
  std::vector<std::string> first = extra_dirs;
  first.insert(first.end(), scene.plugin_path.begin(), scene.plugin_path.end());
  std::vector<std::string> names;
  for (const auto& s : scene.sensors) names.push_back(s.plugin);
  names.push_back(scene.controller.plugin);
  return loader::PluginRegistry::for_names(loader::PluginRegistry::default_search_path(first), names);
}

std::shared_ptr<const Model> make_model(scene::Scene scene, const std::vector<std::string>& extra_dirs) {
  const loader::PluginRegistry registry = registry_for(scene, extra_dirs);
  return std::make_shared<const Model>(std::move(scene), registry);
}

}  // namespace servosim::host
