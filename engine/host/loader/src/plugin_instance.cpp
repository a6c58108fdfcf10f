#include "servosim/loader/plugin_instance.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "servosim/abi_names.hpp"
#include "servosim/loader/plugin_error.hpp"

namespace servosim::loader {

PluginInstance::PluginInstance(const Plugin& plugin, const servosim_host* host, std::string instance_name,
                               const ParamSet& params)
    : library_(plugin.library),
      descriptor_(plugin.descriptor),
      name_(std::move(instance_name)),
      plugin_name_(plugin.name),
      file_(plugin.file) {
  if (!descriptor_) throw std::logic_error("PluginInstance: plugin '" + plugin.name + "' has no descriptor");
  const std::vector<servosim_param> abi = params.abi();
  char error[1024] = {0};
  void* self = nullptr;
  const servosim_status status = descriptor_->create(host, name_.c_str(), abi.data(), static_cast<int32_t>(abi.size()),
                                                     &self, error, sizeof(error));
  error[sizeof(error) - 1] = '\0';
  if (status != SERVOSIM_OK) {
    if (self) descriptor_->destroy(self);  // a plugin that failed yet returned an instance
    throw PluginError("plugin '" + plugin_name_ + "' (" + file_ + "): cannot create instance '" + name_ + "' (" +
                      sdk::status_name(status) + "): " + (error[0] ? error : "(no message)"));
  }
  if (!self)
    throw PluginError("plugin '" + plugin_name_ + "' (" + file_ + "): create() of instance '" + name_ +
                      "' returned OK but no instance");
  self_ = self;
}

PluginInstance::~PluginInstance() { release(); }

PluginInstance::PluginInstance(PluginInstance&& other) noexcept
    : library_(std::move(other.library_)),
      descriptor_(other.descriptor_),
      self_(std::exchange(other.self_, nullptr)),
      name_(std::move(other.name_)),
      plugin_name_(std::move(other.plugin_name_)),
      file_(std::move(other.file_)) {}

PluginInstance& PluginInstance::operator=(PluginInstance&& other) noexcept {
  if (this != &other) {
    release();
    library_ = std::move(other.library_);
    descriptor_ = other.descriptor_;
    self_ = std::exchange(other.self_, nullptr);
    name_ = std::move(other.name_);
    plugin_name_ = std::move(other.plugin_name_);
    file_ = std::move(other.file_);
  }
  return *this;
}

void PluginInstance::release() noexcept {
  if (self_ && descriptor_) descriptor_->destroy(self_);
  self_ = nullptr;
  library_.reset();  // after destroy(): the code must stay mapped until then
}

std::string PluginInstance::last_error() const {
  if (!self_) return "";
  const char* e = descriptor_->last_error(self_);
  return e ? e : "";
}

void PluginInstance::require_kind(int32_t kind, const char* call) const {
  if (!self_) throw std::logic_error(std::string(call) + ": moved-from plugin instance '" + name_ + "'");
  if (descriptor_->kind != kind)
    throw std::logic_error(std::string(call) + " called on " + sdk::kind_name(descriptor_->kind) + " plugin '" +
                           plugin_name_ + "'");
}

int PluginInstance::dimension() const {
  require_kind(SERVOSIM_KIND_SENSOR, "dimension");
  const int32_t k = descriptor_->sensor.dimension(self_);
  if (k < 0) throw PluginError(failure("dimension()", SERVOSIM_ERROR));
  return k;
}

std::vector<std::string> PluginInstance::feature_names() const {
  const int k = dimension();
  std::vector<std::string> names;
  names.reserve(static_cast<std::size_t>(k));
  for (int32_t row = 0; row < k; ++row) {
    const char* n = descriptor_->sensor.feature_name(self_, row);
    if (!n) throw PluginError(failure("feature_name(" + std::to_string(row) + ")", SERVOSIM_ERROR));
    names.emplace_back(n);  // copied before the next call invalidates it
  }
  return names;
}

std::vector<double> PluginInstance::feature_periods() const {
  const int k = dimension();
  std::vector<double> periods(static_cast<std::size_t>(k), 0.0);
  if (!descriptor_->sensor.feature_period) return periods;
  for (int32_t row = 0; row < k; ++row) {
    const double p = descriptor_->sensor.feature_period(self_, row);
    if (!(p >= 0.0) || !std::isfinite(p))
      throw PluginError(failure("feature_period(" + std::to_string(row) + ")", SERVOSIM_ERROR));
    periods[static_cast<std::size_t>(row)] = p;
  }
  return periods;
}

servosim_status PluginInstance::measure(int32_t at, servosim_sensor_output& out) const {
  require_kind(SERVOSIM_KIND_SENSOR, "measure");
  return descriptor_->sensor.measure(self_, at, &out);
}

servosim_status PluginInstance::compute(const servosim_controller_input& in, servosim_controller_output& out) const {
  require_kind(SERVOSIM_KIND_CONTROLLER, "compute");
  return descriptor_->controller.compute(self_, &in, &out);
}

std::string PluginInstance::failure(const std::string& call, servosim_status status) const {
  const std::string message = last_error();
  return "plugin '" + plugin_name_ + "', instance '" + name_ + "': " + call + " failed (" +
         sdk::status_name(status) + "): " + (message.empty() ? "(no message)" : message);
}

void PluginInstance::check(servosim_status status, const std::string& call) const {
  if (status != SERVOSIM_OK) throw PluginError(failure(call, status));
}

}  // namespace servosim::loader
