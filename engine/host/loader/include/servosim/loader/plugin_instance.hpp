// RAII owner of one plugin instance: create() in the constructor, destroy()
// in the destructor. Keeps the plugin's code (its library) loaded while it
// lives, so an instance may outlive the registry that found its plugin.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "servosim/loader/param_validation.hpp"
#include "servosim/loader/plugin_registry.hpp"
#include "servosim/plugin_abi.h"

namespace servosim::loader {

// What one row of a sensor's s is (servosim_feature_info), checked and copied.
struct FeatureRow {
  std::string name;  // [A-Za-z0-9_]+
  double period = 0.0;
  int32_t kind = SERVOSIM_FEATURE_GENERIC;  // servosim_feature_kind
  int point = -1;                           // image point rows: the point's index
  int32_t units = SERVOSIM_IMAGE_NORMALIZED;
  int line = -1;                            // image line rows (ABI 2.4): the line's index
};

class PluginInstance {
 public:
  // Calls the plugin's create() with `params` (every declared parameter),
  // `seed` and the instance's own `frame`. `host` must outlive the instance.
  // Throws PluginError "plugin 'x' (file): cannot create instance 'y' (STATUS): <message>".
  PluginInstance(const Plugin& plugin, const servosim_host* host, std::string instance_name, const ParamSet& params,
                 uint64_t seed = 0, const std::string& frame = {});
  ~PluginInstance();
  PluginInstance(PluginInstance&& other) noexcept;
  PluginInstance& operator=(PluginInstance&& other) noexcept;
  PluginInstance(const PluginInstance&) = delete;
  PluginInstance& operator=(const PluginInstance&) = delete;

  const std::string& name() const { return name_; }
  const std::string& plugin_name() const { return plugin_name_; }
  const std::string& file() const { return file_; }
  int32_t kind() const { return code_->descriptor.kind; }
  const servosim_plugin& descriptor() const { return code_->descriptor; }
  void* self() const { return self_; }
  // The plugin's last_error(), "" when none.
  std::string last_error() const;

  // Sensors (throw std::logic_error on a controller). dimension() and
  // feature_rows() throw PluginError when the plugin fails or declares a
  // row badly (an empty or unusable name, a NaN or negative period, an
  // unknown kind, an image row without its point or partner).
  int dimension() const;
  std::vector<FeatureRow> feature_rows() const;
  servosim_status measure(const servosim_measure_request& request, servosim_sensor_output& out) const;
  // Controllers (throw std::logic_error on a sensor).
  servosim_status compute(const servosim_controller_input& in, servosim_controller_output& out) const;

  // "plugin 'x', instance 'y': <call> failed (STATUS): <last_error>".
  std::string failure(const std::string& call, servosim_status status) const;
  // Throws PluginError(failure(call, status)) unless status is OK.
  void check(servosim_status status, const std::string& call) const;

 private:
  void require_kind(int32_t kind, const char* call) const;
  void release() noexcept;

  std::shared_ptr<const PluginCode> code_;
  void* self_ = nullptr;
  std::string name_;
  std::string plugin_name_;
  std::string file_;
};

// True for a feature or column name the log can carry: [A-Za-z0-9_]+.
bool is_valid_feature_name(const std::string& name);

}  // namespace servosim::loader
