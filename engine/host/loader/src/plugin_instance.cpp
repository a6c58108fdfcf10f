#include "servosim/loader/plugin_instance.hpp"

#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

#include "servosim/abi_names.hpp"
#include "servosim/loader/plugin_error.hpp"

namespace servosim::loader {

bool is_valid_feature_name(const std::string& name) {
  if (name.empty()) return false;
  for (char c : name)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_')) return false;
  return true;
}

PluginInstance::PluginInstance(const Plugin& plugin, const servosim_host* host, std::string instance_name,
                               const ParamSet& params, uint64_t seed, const std::string& frame)
    : code_(plugin.code), name_(std::move(instance_name)), plugin_name_(plugin.name), file_(plugin.file) {
  if (!code_) throw std::logic_error("PluginInstance: plugin '" + plugin.name + "' has no code");
  const std::vector<servosim_param> abi = params.abi();
  servosim_create_info info{};
  info.struct_size = sizeof info;
  info.host = host;
  info.instance_name = name_.c_str();
  info.params = abi.empty() ? nullptr : abi.data();
  info.param_count = static_cast<int32_t>(abi.size());
  info.seed = seed;
  info.frame = frame.c_str();
  char error[1024] = {0};
  void* self = nullptr;
  const servosim_status status = code_->descriptor.create(&info, &self, error, sizeof(error));
  error[sizeof(error) - 1] = '\0';
  if (status != SERVOSIM_OK) {
    if (self) code_->descriptor.destroy(self);  // a plugin that failed yet returned an instance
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
    : code_(std::move(other.code_)),
      self_(std::exchange(other.self_, nullptr)),
      name_(std::move(other.name_)),
      plugin_name_(std::move(other.plugin_name_)),
      file_(std::move(other.file_)) {}

PluginInstance& PluginInstance::operator=(PluginInstance&& other) noexcept {
  if (this != &other) {
    release();
    code_ = std::move(other.code_);
    self_ = std::exchange(other.self_, nullptr);
    name_ = std::move(other.name_);
    plugin_name_ = std::move(other.plugin_name_);
    file_ = std::move(other.file_);
  }
  return *this;
}

void PluginInstance::release() noexcept {
  if (self_ && code_) code_->descriptor.destroy(self_);
  self_ = nullptr;
  code_.reset();  // after destroy(): the code must stay mapped until then
}

std::string PluginInstance::last_error() const {
  if (!self_) return "";
  const char* e = code_->descriptor.last_error(self_);
  return e ? e : "";
}

void PluginInstance::require_kind(int32_t kind, const char* call) const {
  if (!self_) throw std::logic_error(std::string(call) + ": moved-from plugin instance '" + name_ + "'");
  if (code_->descriptor.kind != kind)
    throw std::logic_error(std::string(call) + " called on " + sdk::kind_name(code_->descriptor.kind) +
                           " plugin '" + plugin_name_ + "'");
}

int PluginInstance::dimension() const {
  require_kind(SERVOSIM_KIND_SENSOR, "dimension");
  const int32_t k = code_->sensor.dimension(self_);
  if (k < 0) throw PluginError(failure("dimension()", SERVOSIM_ERROR));
  return k;
}

std::vector<FeatureRow> PluginInstance::feature_rows() const {
  const int k = dimension();
  std::vector<FeatureRow> rows;
  rows.reserve(static_cast<std::size_t>(k));
  const auto bad = [&](int32_t row, const std::string& why) {
    return PluginError("plugin '" + plugin_name_ + "', instance '" + name_ + "': feature_info(" +
                       std::to_string(row) + ") " + why);
  };
  for (int32_t row = 0; row < k; ++row) {
    servosim_feature_info info{};
    info.struct_size = sizeof info;
    const servosim_status status = code_->sensor.feature_info(self_, row, &info);
    if (status != SERVOSIM_OK) throw PluginError(failure("feature_info(" + std::to_string(row) + ")", status));
    FeatureRow r;
    if (!info.name) throw bad(row, "gave no name (NULL)");
    r.name = info.name;  // copied before the next call invalidates it
    if (!is_valid_feature_name(r.name))
      throw bad(row, "gave the name '" + r.name + "', expected [A-Za-z0-9_]+ (it names log columns)");
    if (!(info.period >= 0.0) || !std::isfinite(info.period))
      throw bad(row, "gave the period " + std::to_string(info.period) + ", expected a finite value >= 0");
    r.period = info.period;
    r.kind = info.kind;
    r.point = info.point;
    r.units = info.units;
    r.line = info.line;  // 0 from a 2.3 plugin (zeroed above), which declares no line kind
    const bool is_point = r.kind == SERVOSIM_FEATURE_IMAGE_X || r.kind == SERVOSIM_FEATURE_IMAGE_Y;
    const bool is_line = r.kind == SERVOSIM_FEATURE_LINE_RHO || r.kind == SERVOSIM_FEATURE_LINE_THETA;
    if (r.kind != SERVOSIM_FEATURE_GENERIC && !is_point && !is_line)
      throw bad(row, "gave the unknown kind " + std::to_string(r.kind));
    if (is_point && r.point < 0) throw bad(row, "declared an image coordinate without its point index");
    if (is_line && r.line < 0) throw bad(row, "declared an image line's row without its line index");
    if ((is_point || is_line) && r.units != SERVOSIM_IMAGE_NORMALIZED && r.units != SERVOSIM_IMAGE_PIXELS)
      throw bad(row, "gave the unknown image units " + std::to_string(r.units));
    rows.push_back(std::move(r));
  }
  // Every image point has exactly one x and one y row, every image line one
  // rho and one theta row, both in the same units.
  struct Pair {
    int32_t first, second;  // the two kinds
    const char* what;       // "image point"
    const char *first_name, *second_name;
  };
  for (const Pair& pair : {Pair{SERVOSIM_FEATURE_IMAGE_X, SERVOSIM_FEATURE_IMAGE_Y, "image point", "x", "y"},
                           Pair{SERVOSIM_FEATURE_LINE_RHO, SERVOSIM_FEATURE_LINE_THETA, "image line", "rho", "theta"}}) {
    std::map<int, std::pair<int, int>> members;  // index -> (first row, second row)
    for (int row = 0; row < k; ++row) {
      const FeatureRow& r = rows[static_cast<std::size_t>(row)];
      if (r.kind != pair.first && r.kind != pair.second) continue;
      const int index = pair.first == SERVOSIM_FEATURE_LINE_RHO ? r.line : r.point;
      auto& [a, b] = members.try_emplace(index, -1, -1).first->second;
      int& slot = r.kind == pair.first ? a : b;
      if (slot >= 0)
        throw bad(row, "declared a second " + std::string(r.kind == pair.first ? pair.first_name : pair.second_name) +
                           " of " + pair.what + " " + std::to_string(index));
      slot = row;
    }
    for (const auto& [index, ab] : members) {
      if (ab.first < 0 || ab.second < 0)
        throw bad(ab.first < 0 ? ab.second : ab.first, "declared " + std::string(pair.what) + " " +
                                                           std::to_string(index) + " without its " +
                                                           (ab.first < 0 ? pair.first_name : pair.second_name));
      if (rows[static_cast<std::size_t>(ab.first)].units != rows[static_cast<std::size_t>(ab.second)].units)
        throw bad(ab.second, "declared " + std::string(pair.what) + " " + std::to_string(index) + " with " +
                                 pair.first_name + " and " + pair.second_name + " in different units");
    }
  }
  return rows;
}

servosim_status PluginInstance::measure(const servosim_measure_request& request, servosim_sensor_output& out) const {
  require_kind(SERVOSIM_KIND_SENSOR, "measure");
  return code_->sensor.measure(self_, &request, &out);
}

servosim_status PluginInstance::compute(const servosim_controller_input& in, servosim_controller_output& out) const {
  require_kind(SERVOSIM_KIND_CONTROLLER, "compute");
  return code_->controller.compute(self_, &in, &out);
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
