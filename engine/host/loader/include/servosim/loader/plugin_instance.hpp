// RAII owner of one plugin instance: create() in the constructor, destroy()
// in the destructor. Keeps the plugin's library loaded while it lives.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "servosim/loader/param_validation.hpp"
#include "servosim/loader/plugin_registry.hpp"
#include "servosim/plugin_abi.h"

namespace servosim::loader {

class PluginInstance {
 public:
  // Calls the plugin's create(). `host` must outlive the instance. Throws
  // PluginError "plugin 'x' (file): cannot create instance 'y' (STATUS): <message>".
  PluginInstance(const Plugin& plugin, const servosim_host* host, std::string instance_name, const ParamSet& params);
  ~PluginInstance();
  PluginInstance(PluginInstance&& other) noexcept;
  PluginInstance& operator=(PluginInstance&& other) noexcept;
  PluginInstance(const PluginInstance&) = delete;
  PluginInstance& operator=(const PluginInstance&) = delete;

  const std::string& name() const { return name_; }
  const std::string& plugin_name() const { return plugin_name_; }
  const std::string& file() const { return file_; }
  int32_t kind() const { return descriptor_->kind; }
  const servosim_plugin& descriptor() const { return *descriptor_; }
  void* self() const { return self_; }
  // The plugin's last_error(), "" when none.
  std::string last_error() const;

  // Sensors (throw std::logic_error on a controller). dimension() and
  // feature_names() throw PluginError when the plugin fails.
  int dimension() const;
  std::vector<std::string> feature_names() const;
  // Each row's period (0: not an angle); all 0 when the plugin has no
  // feature_period(). Throws PluginError on a NaN or negative period.
  std::vector<double> feature_periods() const;
  servosim_status measure(int32_t at, servosim_sensor_output& out) const;
  // Controllers (throw std::logic_error on a sensor).
  servosim_status compute(const servosim_controller_input& in, servosim_controller_output& out) const;

  // "plugin 'x', instance 'y': <call> failed (STATUS): <last_error>".
  std::string failure(const std::string& call, servosim_status status) const;
  // Throws PluginError(failure(call, status)) unless status is OK.
  void check(servosim_status status, const std::string& call) const;

 private:
  void require_kind(int32_t kind, const char* call) const;
  void release() noexcept;

  std::shared_ptr<const SharedLibrary> library_;
  const servosim_plugin* descriptor_ = nullptr;
  void* self_ = nullptr;
  std::string name_;
  std::string plugin_name_;
  std::string file_;
};

}  // namespace servosim::loader
