#include "servosim/loader/param_validation.hpp"

#include <map>

#include "servosim/abi_names.hpp"
#include "servosim/loader/plugin_error.hpp"
#include "servosim/scene/suggest.hpp"
#include "servosim/sdk_params.hpp"

namespace servosim::loader {

namespace {

std::string at(const scene::SourceMark& mark) {
  const std::string m = format_mark(mark);
  return m.empty() ? "" : m + ": ";
}

}  // namespace

std::string format_mark(const scene::SourceMark& mark) {
  std::string out = mark.file;
  if (mark.line > 0) {
    out += (out.empty() ? "" : ":") + std::to_string(mark.line);
    if (mark.column > 0) out += ":" + std::to_string(mark.column);
  }
  return out;
}

const std::string* ParamSet::find(const std::string& key) const {
  for (const Item& i : items_)
    if (i.key == key) return &i.value;
  return nullptr;
}

std::vector<servosim_param> ParamSet::abi() const {
  std::vector<servosim_param> out;
  out.reserve(items_.size());
  for (const Item& i : items_)
    out.push_back(servosim_param{static_cast<uint32_t>(sizeof(servosim_param)), i.key.c_str(), i.value.c_str(),
                                 i.given ? 1 : 0});
  return out;
}

void ParamSet::add(std::string key, std::string value, bool given) {
  items_.push_back(Item{std::move(key), std::move(value), given});
}

ParamSet validate_params(const Plugin& plugin, const std::vector<scene::PluginParam>& given, const ParamOwner& owner) {
  std::vector<std::string> errors;
  const std::string of_plugin = "plugin '" + plugin.name + "'";

  std::string takes;
  for (const ParamInfo& p : plugin.params) takes += (takes.empty() ? "" : ", ") + p.name;

  std::map<std::string, const scene::PluginParam*> by_key;
  for (const scene::PluginParam& g : given) {
    const std::string field = owner.field + ".params." + g.key;
    const ParamInfo* spec = plugin.find_param(g.key);
    if (!spec) {
      // An unknown key is marked at the key, as the scene loader marks its own.
      const scene::SourceMark& where = g.key_mark.line > 0 ? g.key_mark : g.mark;
      std::string message = at(where) + field + ": unknown parameter of " + of_plugin;
      message += takes.empty() ? "; it takes none" : "; it takes: " + takes;
      const ParamInfo* best = nullptr;
      std::size_t best_distance = 3;  // suggest only close names
      for (const ParamInfo& p : plugin.params) {
        const std::size_t d = scene::edit_distance(g.key, p.name, scene::LetterCase::Sensitive);
        if (d < best_distance) {
          best = &p;
          best_distance = d;
        }
      }
      if (best) message += " (did you mean '" + best->name + "'?)";
      errors.push_back(message);
      continue;
    }
    if (const auto [it, inserted] = by_key.emplace(g.key, &g); !inserted) {
      const std::string first = format_mark(it->second->mark);
      errors.push_back(at(g.mark) + field + ": given twice" + (first.empty() ? "" : " (first at " + first + ")"));
      continue;
    }
    if (const std::string problem = sdk::check_value(spec->spec(), g.value); !problem.empty()) {
      std::string message = at(g.mark) + field + ": " + problem;
      if (spec->type == SERVOSIM_PARAM_CHOICE) {  // a near choice, as for misspelled keys
        std::string best;
        std::size_t best_distance = 3;
        for (const std::string_view c : sdk::split_choices(spec->choices.c_str())) {
          const std::size_t d = scene::edit_distance(g.value, std::string(c), scene::LetterCase::Ignored);
          if (d < best_distance) {
            best = std::string(c);
            best_distance = d;
          }
        }
        if (!best.empty()) message += " (did you mean '" + best + "'?)";
      }
      errors.push_back(message + " (" + of_plugin + ")");
    }
  }

  ParamSet set;
  for (const ParamInfo& p : plugin.params) {
    if (const auto it = by_key.find(p.name); it != by_key.end()) {
      set.add(p.name, it->second->value, true);
    } else if (p.default_value) {
      set.add(p.name, *p.default_value, false);
    } else {
      errors.push_back(at(owner.mark) + owner.field +
                       (owner.description.empty() ? "" : " (" + owner.description + ")") +
                       ": missing required parameter '" + p.name + "' (" + sdk::param_type_name(p.type) +
                       (p.doc.empty() ? "" : ": " + p.doc) + ") of " + of_plugin);
    }
  }

  if (!errors.empty()) {
    std::string message;
    for (const std::string& e : errors) message += (message.empty() ? "" : "\n") + e;
    throw PluginError(message);
  }
  return set;
}

}  // namespace servosim::loader
