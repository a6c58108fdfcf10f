// The C++ SDK over the plugin ABI (servosim/plugin_abi.h). A plugin author
// writes one class and one macro:
//
//   class MySensor : public servosim::sdk::Sensor {
//    public:
//     explicit MySensor(const servosim::sdk::Context& ctx);
//     int dimension() const override;
//     std::string feature_name(int row) const override;
//     void measure(servosim::sdk::At at, servosim::sdk::SensorOutput& out) override;
//   };
//   SERVOSIM_SENSOR_PLUGIN(MySensor, "my_sensor", "1.0", "what it does",
//                          SERVOSIM_PARAM_NUMBER("gain", "0.5", "the gain"),
//                          SERVOSIM_PARAM_STRING("target", SERVOSIM_REQUIRED, "target name"));
//
// and the same with servosim::sdk::Controller / SERVOSIM_CONTROLLER_PLUGIN.
// The macro defines the descriptor and the extern "C" entry point; its
// trampolines catch every exception (STYLE.md rule 7): servosim::sdk::Error
// gives its own status, std::invalid_argument gives SERVOSIM_BAD_PARAMETER,
// anything else SERVOSIM_ERROR, each with its message in last_error.
//
// Header-only. Build plugins with -fvisibility=hidden (servosim_add_plugin
// does) so that the entry point is the library's only exported symbol.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "servosim/abi_names.hpp"
#include "servosim/math/types.hpp"
#include "servosim/plugin_abi.h"
#include "servosim/sdk_params.hpp"

namespace servosim::sdk {

enum class At : int32_t { Current = SERVOSIM_AT_CURRENT, Desired = SERVOSIM_AT_DESIRED };

enum class LogLevel : int32_t {
  Debug = SERVOSIM_LOG_DEBUG,
  Info = SERVOSIM_LOG_INFO,
  Warning = SERVOSIM_LOG_WARNING,
  Error = SERVOSIM_LOG_ERROR
};

enum class GeometryKind : int32_t {
  Points = SERVOSIM_GEOMETRY_POINTS,
  Segments = SERVOSIM_GEOMETRY_SEGMENTS,
  Polygon = SERVOSIM_GEOMETRY_POLYGON,
  Sphere = SERVOSIM_GEOMETRY_SPHERE
};

// Throw from a plugin to choose the status the host sees:
//   throw servosim::sdk::Error(SERVOSIM_FEATURE_LOST, "point 3 left the image");
class Error : public std::runtime_error {
 public:
  Error(servosim_status status, const std::string& message) : std::runtime_error(message), status_(status) {}
  servosim_status status() const noexcept { return status_; }

 private:
  servosim_status status_;
};

// A target's tagged geometry, copied out of the host: points in the frame of
// `body` (segments: 2 points each; sphere: 1 centre point and radius).
struct TargetGeometry {
  GeometryKind kind = GeometryKind::Points;
  std::vector<Vector3> points;
  double radius = 0.0;
  std::string body;
};

struct CameraModel {
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;  // pixels
  int width = 0, height = 0;                      // pixels
};

struct RayHit {
  double distance = 0.0;
  Vector3 normal = Vector3::Zero();
};

// What a plugin instance is given: its parameters, typed, with the declared
// defaults filled in and checked once at creation; and the host's services
// with C++ types. The SDK keeps the Context alive, at a fixed address, for the
// whole life of the instance: keeping a reference to it is fine.
class Context {
 public:
  using Value = std::variant<double, int64_t, bool, std::string, std::vector<double>, std::vector<std::string>>;

  // Throws Error(SERVOSIM_BAD_PARAMETER) naming the parameter, the expected
  // type and the value for an unknown key, a duplicate, a missing required
  // parameter or a value of the wrong type. host may be NULL (no services).
  Context(const servosim_host* host, std::string plugin_name, std::string instance_name,
          const servosim_param_spec* specs, int32_t spec_count, const servosim_param* params, int32_t param_count);

  const std::string& plugin_name() const { return plugin_name_; }
  const std::string& instance_name() const { return instance_name_; }

  // Typed parameters. Reading an undeclared key, or a key with another
  // type than declared, is a bug of the plugin: Error(SERVOSIM_ERROR).
  // number() also reads integer parameters.
  double number(const std::string& key) const;
  int64_t integer(const std::string& key) const;
  bool boolean(const std::string& key) const;
  const std::string& string(const std::string& key) const;
  const std::vector<double>& numbers(const std::string& key) const;
  const std::vector<std::string>& strings(const std::string& key) const;
  // True when the scene gave the parameter, false when it has its default.
  bool given(const std::string& key) const;

  // Host services. A failing service throws Error with the host's status.
  // An empty frame or camera name means this instance's own (a sensor's
  // `camera` in the scene).
  double time() const;
  void log(LogLevel level, const std::string& message) const;
  Pose frame_pose(const std::string& frame, At at = At::Current) const;  // wMf
  TargetGeometry target_geometry(const std::string& target) const;
  CameraModel camera_model(const std::string& camera = {}) const;       // the controller's model
  CameraModel true_camera_model(const std::string& camera = {}) const;  // the world's truth
  // The first hit along the unit `direction` from `origin` (world frame), or
  // nullopt when nothing is hit within max_distance.
  std::optional<RayHit> cast_ray(const Vector3& origin, const Vector3& direction, double max_distance) const;

  // The raw services, for what the SDK does not wrap. May be NULL.
  const servosim_host* host() const { return host_; }

 private:
  struct Entry {
    int32_t type = 0;
    Value value;
    bool given = false;
  };
  const Entry& entry(const std::string& key, int32_t wanted) const;
  const servosim_host& services(const char* service, bool present) const;
  [[noreturn]] void service_failed(const std::string& call, int32_t status) const;
  CameraModel camera(const std::string& camera, int32_t truth) const;

  const servosim_host* host_;
  std::string plugin_name_;
  std::string instance_name_;
  std::map<std::string, Entry> params_;
};

// The host's buffers for one measurement, as Eigen views (row-major k x 6).
// Before measure() runs the SDK sets s, L_hat (and L_true) to zero and every
// valid flag to 1: a sensor clears the flags of rows it could not measure.
struct SensorOutput {
  using Vector = Eigen::Map<Eigen::VectorXd>;
  using Matrix = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>>;
  using Flags = Eigen::Map<Eigen::Matrix<uint8_t, Eigen::Dynamic, 1>>;

  explicit SensorOutput(servosim_sensor_output& raw)
      : k(raw.k),
        s(raw.s, raw.k),
        L_hat(raw.L_hat, raw.k, 6),
        L_true(raw.L_true, raw.L_true ? raw.k : 0, 6),
        valid(raw.valid, raw.k) {}

  int k;
  Vector s;
  Matrix L_hat;
  Matrix L_true;  // 0 rows when the host does not ask for it
  Flags valid;

  bool wants_L_true() const { return L_true.rows() == k && k > 0; }
  void set_valid(int row, bool is_valid) { valid(row) = is_valid ? 1 : 0; }
};

// The controller's inputs as read-only Eigen views; see servosim_controller_input.
struct ControllerInput {
  using Vector = Eigen::Map<const Eigen::VectorXd>;
  using Matrix = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>>;
  using Flags = Eigen::Map<const Eigen::Matrix<uint8_t, Eigen::Dynamic, 1>>;

  explicit ControllerInput(const servosim_controller_input& in)
      : k(in.k),
        s(in.s, in.k),
        s_star(in.s_star, in.k),
        e(in.e, in.k),
        L_hat(in.L_hat, in.k, 6),
        L_star(in.L_star, in.k, 6),
        valid(in.valid, in.k),
        k2(in.k2),
        s2(in.s2, in.k2),
        L2(in.L2, in.k2, 6),
        lambda(in.lambda),
        time(in.time),
        dt(in.dt),
        iteration(in.iteration),
        v_applied(in.v_applied ? in.v_applied : zeros()),
        raw(in) {}

  int k;
  Vector s, s_star, e;   // k
  Matrix L_hat, L_star;  // k x 6, control frame
  Flags valid;           // k
  int k2;
  Vector s2;  // k2
  Matrix L2;  // k2 x 6
  double lambda;
  double time;
  double dt;
  int64_t iteration;
  Eigen::Map<const Vector6> v_applied;
  const servosim_controller_input& raw;

 private:
  static const double* zeros() {
    static const double z[6] = {0, 0, 0, 0, 0, 0};
    return z;
  }
};

// The controller's outputs: the twist v (zero before compute() runs) and,
// optionally, the combination matrix C (6 x k) through set_C().
class ControllerOutput {
 public:
  ControllerOutput(servosim_controller_output& raw, int k) : v(raw.v), raw_(raw), k_(k) {}

  Eigen::Map<Vector6> v;

  template <typename Derived>
  void set_C(const Eigen::MatrixBase<Derived>& C) {
    if (C.rows() != 6 || C.cols() != k_)
      throw Error(SERVOSIM_ERROR, "set_C: C must be 6 x " + std::to_string(k_) + ", got " +
                                      std::to_string(C.rows()) + " x " + std::to_string(C.cols()));
    if (!raw_.C && k_ > 0) throw Error(SERVOSIM_ERROR, "set_C: the host gave no buffer for C");
    Eigen::Map<Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor>>(raw_.C, 6, k_) = C;
    raw_.has_C = 1;
  }
  bool has_C() const { return raw_.has_C != 0; }

 private:
  servosim_controller_output& raw_;
  int k_;
};

// Base classes. A subclass needs a constructor T(const Context&); throw from
// it (Error, std::invalid_argument, ...) to refuse creation with a message.
class Sensor {
 public:
  virtual ~Sensor() = default;
  virtual int dimension() const = 0;                     // k, fixed once created
  virtual std::string feature_name(int row) const = 0;  // 0 <= row < k
  // 2*pi for a row that is an angle, pi for an orientation modulo pi, 0 for
  // an ordinary value: the host wraps s - s* into (-period/2, period/2].
  virtual double feature_period(int /*row*/) const { return 0.0; }
  // s and L at `at` (At::Desired: s* and L at s*). Throw
  // Error(SERVOSIM_FEATURE_LOST, ...) when nothing can be measured.
  virtual void measure(At at, SensorOutput& out) = 0;
};

class Controller {
 public:
  virtual ~Controller() = default;
  virtual void compute(const ControllerInput& in, ControllerOutput& out) = 0;
};

// ---------------------------------------------------------------------------
// Context

inline Context::Context(const servosim_host* host, std::string plugin_name, std::string instance_name,
                        const servosim_param_spec* specs, int32_t spec_count, const servosim_param* params,
                        int32_t param_count)
    : host_(host), plugin_name_(std::move(plugin_name)), instance_name_(std::move(instance_name)) {
  const std::string who = "plugin '" + plugin_name_ + "'";
  if (spec_count < 0 || (spec_count > 0 && !specs)) throw Error(SERVOSIM_ERROR, who + ": invalid parameter specs");
  if (param_count < 0 || (param_count > 0 && !params))
    throw Error(SERVOSIM_ERROR, who + ": invalid parameter array (count " + std::to_string(param_count) + ")");

  std::string declared;
  for (int32_t i = 0; i < spec_count; ++i) {
    if (!specs[i].name) throw Error(SERVOSIM_ERROR, who + ": parameter spec " + std::to_string(i) + " has no name");
    declared += (i ? ", " : "") + std::string(specs[i].name);
  }
  const auto find_spec = [&](const char* key) -> const servosim_param_spec* {
    for (int32_t i = 0; i < spec_count; ++i)
      if (std::strcmp(specs[i].name, key) == 0) return &specs[i];
    return nullptr;
  };

  std::map<std::string, const char*> given;
  for (int32_t i = 0; i < param_count; ++i) {
    if (!params[i].key || !params[i].value)
      throw Error(SERVOSIM_BAD_PARAMETER, who + ": parameter " + std::to_string(i) + " has a NULL key or value");
    if (!find_spec(params[i].key))
      throw Error(SERVOSIM_BAD_PARAMETER, "unknown parameter '" + std::string(params[i].key) + "' of " + who +
                                              (spec_count ? "; it takes: " + declared : "; it takes none"));
    if (!given.emplace(params[i].key, params[i].value).second)
      throw Error(SERVOSIM_BAD_PARAMETER, "parameter '" + std::string(params[i].key) + "' of " + who + " is given twice");
  }

  for (int32_t i = 0; i < spec_count; ++i) {
    const servosim_param_spec& spec = specs[i];
    const std::string name = spec.name;
    const auto it = given.find(name);
    const bool is_given = it != given.end();
    if (!is_given && !spec.default_value)
      throw Error(SERVOSIM_BAD_PARAMETER, "missing required parameter '" + name + "' (" +
                                              param_type_name(spec.type) + ") of " + who);
    const std::string text = is_given ? it->second : spec.default_value;
    const auto bad = [&]() -> Error {
      if (!is_given)  // the plugin's own declaration is wrong
        return Error(SERVOSIM_ERROR, "parameter '" + name + "' of " + who + ": its default '" + text + "' is not " +
                                         expected_form(spec.type));
      return Error(SERVOSIM_BAD_PARAMETER, "parameter '" + name + "' of " + who + ": expected " +
                                               expected_form(spec.type) + ", got '" + text + "'");
    };
    Entry e;
    e.type = spec.type;
    e.given = is_given;
    switch (spec.type) {
      case SERVOSIM_PARAM_NUMBER: {
        const auto v = parse_number(text);
        if (!v) throw bad();
        e.value = *v;
        break;
      }
      case SERVOSIM_PARAM_INTEGER: {
        const auto v = parse_integer(text);
        if (!v) throw bad();
        e.value = *v;
        break;
      }
      case SERVOSIM_PARAM_BOOL: {
        const auto v = parse_bool(text);
        if (!v) throw bad();
        e.value = *v;
        break;
      }
      case SERVOSIM_PARAM_STRING: e.value = text; break;
      case SERVOSIM_PARAM_NUMBER_LIST: {
        auto v = parse_number_list(text);
        if (!v) throw bad();
        e.value = std::move(*v);
        break;
      }
      case SERVOSIM_PARAM_STRING_LIST: {
        auto v = parse_string_list(text);
        if (!v) throw bad();
        e.value = std::move(*v);
        break;
      }
      default:
        throw Error(SERVOSIM_ERROR, "parameter '" + name + "' of " + who + " has an unknown type " +
                                        std::to_string(spec.type));
    }
    params_.emplace(name, std::move(e));
  }
}

inline const Context::Entry& Context::entry(const std::string& key, int32_t wanted) const {
  const auto it = params_.find(key);
  if (it == params_.end())
    throw Error(SERVOSIM_ERROR, "plugin '" + plugin_name_ + "' reads parameter '" + key + "', which it does not declare");
  const bool ok = it->second.type == wanted ||
                  (wanted == SERVOSIM_PARAM_NUMBER && it->second.type == SERVOSIM_PARAM_INTEGER);
  if (!ok)
    throw Error(SERVOSIM_ERROR, "plugin '" + plugin_name_ + "' reads parameter '" + key + "' (declared " +
                                    param_type_name(it->second.type) + ") as " + param_type_name(wanted));
  return it->second;
}

inline double Context::number(const std::string& key) const {
  const Entry& e = entry(key, SERVOSIM_PARAM_NUMBER);
  if (e.type == SERVOSIM_PARAM_INTEGER) return static_cast<double>(std::get<int64_t>(e.value));
  return std::get<double>(e.value);
}
inline int64_t Context::integer(const std::string& key) const {
  return std::get<int64_t>(entry(key, SERVOSIM_PARAM_INTEGER).value);
}
inline bool Context::boolean(const std::string& key) const {
  return std::get<bool>(entry(key, SERVOSIM_PARAM_BOOL).value);
}
inline const std::string& Context::string(const std::string& key) const {
  return std::get<std::string>(entry(key, SERVOSIM_PARAM_STRING).value);
}
inline const std::vector<double>& Context::numbers(const std::string& key) const {
  return std::get<std::vector<double>>(entry(key, SERVOSIM_PARAM_NUMBER_LIST).value);
}
inline const std::vector<std::string>& Context::strings(const std::string& key) const {
  return std::get<std::vector<std::string>>(entry(key, SERVOSIM_PARAM_STRING_LIST).value);
}
inline bool Context::given(const std::string& key) const {
  const auto it = params_.find(key);
  if (it == params_.end())
    throw Error(SERVOSIM_ERROR, "plugin '" + plugin_name_ + "' reads parameter '" + key + "', which it does not declare");
  return it->second.given;
}

inline const servosim_host& Context::services(const char* service, bool present) const {
  if (!host_ || !present)
    throw Error(SERVOSIM_ERROR, "plugin '" + plugin_name_ + "': the host offers no '" + service + "' service");
  return *host_;
}

inline void Context::service_failed(const std::string& call, int32_t status) const {
  const auto s = (status == SERVOSIM_OK) ? SERVOSIM_ERROR : static_cast<servosim_status>(status);
  throw Error(s, "plugin '" + plugin_name_ + "', instance '" + instance_name_ + "': host service " + call +
                     " failed (" + status_name(status) + ")");
}

inline double Context::time() const {
  const servosim_host& h = services("time", host_ && host_->time);
  return h.time(h.context);
}

inline void Context::log(LogLevel level, const std::string& message) const {
  if (host_ && host_->log) host_->log(host_->context, static_cast<int32_t>(level), message.c_str());
}

inline Pose Context::frame_pose(const std::string& frame, At at) const {
  const servosim_host& h = services("frame_pose", host_ && host_->frame_pose);
  double m[12];
  const int32_t status = h.frame_pose(h.context, frame.empty() ? nullptr : frame.c_str(), static_cast<int32_t>(at), m);
  if (status != SERVOSIM_OK)
    service_failed("frame_pose(" + (frame.empty() ? std::string("own frame") : "'" + frame + "'") +
                       (at == At::Desired ? ", desired)" : ", current)"),
                   status);
  Pose wMf = Pose::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) wMf.linear()(r, c) = m[4 * r + c];
    wMf.translation()(r) = m[4 * r + 3];
  }
  return wMf;
}

inline TargetGeometry Context::target_geometry(const std::string& target) const {
  const servosim_host& h = services("target_geometry", host_ && host_->target_geometry);
  servosim_geometry g{};
  const std::string call = "target_geometry('" + target + "')";
  const int32_t status = h.target_geometry(h.context, target.c_str(), &g);
  if (status != SERVOSIM_OK) service_failed(call, status);
  TargetGeometry out;
  int32_t points = g.count;
  switch (g.kind) {
    case SERVOSIM_GEOMETRY_POINTS:
    case SERVOSIM_GEOMETRY_POLYGON: break;
    case SERVOSIM_GEOMETRY_SEGMENTS: points = 2 * g.count; break;
    case SERVOSIM_GEOMETRY_SPHERE: points = 1; break;
    default: throw Error(SERVOSIM_ERROR, "host service " + call + " gave an unknown kind " + std::to_string(g.kind));
  }
  if (g.count < 0 || (points > 0 && !g.xyz))
    throw Error(SERVOSIM_ERROR, "host service " + call + " gave an invalid point array");
  out.kind = static_cast<GeometryKind>(g.kind);
  out.points.reserve(static_cast<std::size_t>(points));
  for (int32_t i = 0; i < points; ++i) out.points.emplace_back(g.xyz[3 * i], g.xyz[3 * i + 1], g.xyz[3 * i + 2]);
  out.radius = g.radius;
  out.body = g.body ? g.body : "";
  return out;
}

inline CameraModel Context::camera(const std::string& camera, int32_t truth) const {
  const servosim_host& h = services("camera_model", host_ && host_->camera_model);
  servosim_camera_model m{};
  const int32_t status = h.camera_model(h.context, camera.empty() ? nullptr : camera.c_str(), truth, &m);
  if (status != SERVOSIM_OK)
    service_failed(std::string(truth ? "true_camera_model(" : "camera_model(") +
                       (camera.empty() ? std::string("own camera") : "'" + camera + "'") + ")",
                   status);
  return CameraModel{m.fx, m.fy, m.cx, m.cy, m.width, m.height};
}

inline CameraModel Context::camera_model(const std::string& camera_name) const { return camera(camera_name, 0); }
inline CameraModel Context::true_camera_model(const std::string& camera_name) const { return camera(camera_name, 1); }

inline std::optional<RayHit> Context::cast_ray(const Vector3& origin, const Vector3& direction,
                                               double max_distance) const {
  const servosim_host& h = services("cast_ray", host_ && host_->cast_ray);
  const double o[3] = {origin.x(), origin.y(), origin.z()};
  const double d[3] = {direction.x(), direction.y(), direction.z()};
  double n[3] = {0, 0, 0};
  RayHit hit;
  const int32_t status = h.cast_ray(h.context, o, d, max_distance, &hit.distance, n);
  if (status == SERVOSIM_FEATURE_LOST) return std::nullopt;
  if (status != SERVOSIM_OK) service_failed("cast_ray", status);
  hit.normal = Vector3(n[0], n[1], n[2]);
  return hit;
}

// ---------------------------------------------------------------------------
// Trampolines: the C entry points the macros put in the descriptor.

namespace detail {

constexpr bool same_text(const char* a, const char* b) {
  return *a == *b && (*a == '\0' || same_text(a + 1, b + 1));
}

inline void set_message(std::string& target, const char* message) noexcept {
  try {
    target = message;
  } catch (...) {
    target.clear();
  }
}

// Runs f; turns any exception into a status and a message.
template <typename F>
servosim_status guarded(std::string& message, F&& f) noexcept {
  try {
    f();
    message.clear();
    return SERVOSIM_OK;
  } catch (const Error& e) {
    set_message(message, e.what());
    const int32_t s = e.status();
    return (s > SERVOSIM_OK && s <= SERVOSIM_SINGULAR) ? e.status() : SERVOSIM_ERROR;
  } catch (const std::invalid_argument& e) {
    set_message(message, e.what());
    return SERVOSIM_BAD_PARAMETER;
  } catch (const std::exception& e) {
    set_message(message, e.what());
    return SERVOSIM_ERROR;
  } catch (...) {
    set_message(message, "unknown exception (not derived from std::exception)");
    return SERVOSIM_ERROR;
  }
}

inline void write_error(char* buffer, size_t size, const std::string& message) noexcept {
  if (!buffer || size == 0) return;
  const size_t n = message.size() < size - 1 ? message.size() : size - 1;
  std::memcpy(buffer, message.data(), n);
  buffer[n] = '\0';
}

inline void check_host(const servosim_host* host, const char* plugin) {
  const std::string who = "plugin '" + std::string(plugin) + "'";
  if (!host) throw Error(SERVOSIM_ERROR, who + ": create() got no host services");
  if (host->abi_version != SERVOSIM_ABI_VERSION)
    throw Error(SERVOSIM_ERROR, who + ": host ABI version " + std::to_string(host->abi_version) +
                                    ", the plugin was built for " + std::to_string(SERVOSIM_ABI_VERSION));
  if (host->struct_size < sizeof(servosim_host))
    throw Error(SERVOSIM_ERROR, who + ": host services struct is " + std::to_string(host->struct_size) +
                                    " bytes, the plugin needs " + std::to_string(sizeof(servosim_host)));
}

template <typename Info>
struct Instance {
  explicit Instance(Context c) : context(std::move(c)) {}
  Context context;  // declared before object: outlives it
  std::unique_ptr<typename Info::Type> object;
  std::string last_error;
  std::string name_buffer;
};

template <typename Info>
Instance<Info>* instance(void* self) {
  return static_cast<Instance<Info>*>(self);
}

template <typename Info>
servosim_status create(const servosim_host* host, const char* instance_name, const servosim_param* params,
                       int32_t param_count, void** out_self, char* error, size_t error_size) noexcept {
  std::string message;
  const servosim_status status = guarded(message, [&] {
    if (!out_self) throw Error(SERVOSIM_ERROR, "create: out_self is NULL");
    *out_self = nullptr;
    check_host(host, Info::name);
    auto made = std::make_unique<Instance<Info>>(Context(host, Info::name, instance_name ? instance_name : "",
                                                         Info::specs, Info::spec_count, params, param_count));
    made->object = std::make_unique<typename Info::Type>(static_cast<const Context&>(made->context));
    *out_self = made.release();
  });
  if (status != SERVOSIM_OK) write_error(error, error_size, message);
  return status;
}

template <typename Info>
void destroy(void* self) noexcept {
  delete instance<Info>(self);
}

template <typename Info>
const char* last_error(void* self) noexcept {
  return self ? instance<Info>(self)->last_error.c_str() : "last_error: NULL instance";
}

template <typename Info>
int32_t dimension(void* self) noexcept {
  if (!self) return -1;
  auto* in = instance<Info>(self);
  int32_t k = -1;
  const servosim_status status = guarded(in->last_error, [&] {
    const int d = in->object->dimension();
    if (d < 0) throw Error(SERVOSIM_ERROR, "dimension() returned " + std::to_string(d));
    k = d;
  });
  return status == SERVOSIM_OK ? k : -1;
}

template <typename Info>
const char* feature_name(void* self, int32_t row) noexcept {
  if (!self) return nullptr;
  auto* in = instance<Info>(self);
  const servosim_status status = guarded(in->last_error, [&] {
    const int k = in->object->dimension();
    if (row < 0 || row >= k)
      throw Error(SERVOSIM_ERROR, "feature_name: row " + std::to_string(row) + " out of range [0, " +
                                      std::to_string(k) + ")");
    in->name_buffer = in->object->feature_name(row);
  });
  return status == SERVOSIM_OK ? in->name_buffer.c_str() : nullptr;
}

template <typename Info>
double feature_period(void* self, int32_t row) noexcept {
  const double failed = std::numeric_limits<double>::quiet_NaN();
  if (!self) return failed;
  auto* in = instance<Info>(self);
  double period = failed;
  const servosim_status status = guarded(in->last_error, [&] {
    const int k = in->object->dimension();
    if (row < 0 || row >= k)
      throw Error(SERVOSIM_ERROR, "feature_period: row " + std::to_string(row) + " out of range [0, " +
                                      std::to_string(k) + ")");
    const double p = in->object->feature_period(row);
    if (!(p >= 0.0) || !std::isfinite(p))
      throw Error(SERVOSIM_ERROR, "feature_period(" + std::to_string(row) + ") returned " + std::to_string(p) +
                                      ", expected a finite value >= 0");
    period = p;
  });
  return status == SERVOSIM_OK ? period : failed;
}

template <typename Info>
servosim_status measure(void* self, int32_t at, servosim_sensor_output* out) noexcept {
  if (!self) return SERVOSIM_ERROR;
  auto* in = instance<Info>(self);
  return guarded(in->last_error, [&] {
    if (!out) throw Error(SERVOSIM_ERROR, "measure: output is NULL");
    if (at != SERVOSIM_AT_CURRENT && at != SERVOSIM_AT_DESIRED)
      throw Error(SERVOSIM_ERROR, "measure: unknown 'at' " + std::to_string(at));
    const int k = in->object->dimension();
    if (out->k != k)
      throw Error(SERVOSIM_ERROR, "measure: the host's buffers hold k = " + std::to_string(out->k) +
                                      " rows, the sensor's dimension is " + std::to_string(k));
    if (k > 0 && (!out->s || !out->L_hat || !out->valid))
      throw Error(SERVOSIM_ERROR, "measure: the host gave a NULL s, L_hat or valid buffer");
    SensorOutput view(*out);
    view.s.setZero();
    view.L_hat.setZero();
    view.L_true.setZero();
    view.valid.setOnes();
    in->object->measure(static_cast<At>(at), view);
  });
}

template <typename Info>
servosim_status compute(void* self, const servosim_controller_input* input, servosim_controller_output* out) noexcept {
  if (!self) return SERVOSIM_ERROR;
  auto* in = instance<Info>(self);
  return guarded(in->last_error, [&] {
    if (!input || !out) throw Error(SERVOSIM_ERROR, "compute: input or output is NULL");
    const servosim_controller_input& i = *input;
    if (i.k < 0 || i.k2 < 0)
      throw Error(SERVOSIM_ERROR, "compute: negative sizes k = " + std::to_string(i.k) + ", k2 = " +
                                      std::to_string(i.k2));
    const std::pair<const void*, const char*> required[] = {{i.s, "s"},         {i.s_star, "s_star"},
                                                            {i.e, "e"},         {i.L_hat, "L_hat"},
                                                            {i.L_star, "L_star"}, {i.valid, "valid"}};
    if (i.k > 0)
      for (const auto& [p, name] : required)
        if (!p) throw Error(SERVOSIM_ERROR, std::string("compute: the host gave a NULL ") + name);
    if (i.k2 > 0 && (!i.s2 || !i.L2)) throw Error(SERVOSIM_ERROR, "compute: the host gave a NULL s2 or L2");
    for (double& v : out->v) v = 0.0;
    out->has_C = 0;
    const ControllerInput view(i);
    ControllerOutput result(*out, i.k);
    in->object->compute(view, result);
  });
}

template <typename Info>
servosim_plugin make_descriptor(const char* version, const char* description) {
  using T = typename Info::Type;
  static_assert(std::is_base_of_v<Sensor, T> != std::is_base_of_v<Controller, T>,
                "a servosim plugin class derives from exactly one of servosim::sdk::Sensor, servosim::sdk::Controller");
  static_assert(std::is_constructible_v<T, const Context&>,
                "a servosim plugin class needs a constructor T(const servosim::sdk::Context&)");
  servosim_plugin d{};  // optional callbacks stay NULL
  d.struct_size = sizeof(servosim_plugin);
  d.abi_version = SERVOSIM_ABI_VERSION;
  d.name = Info::name;
  d.version = version;
  d.description = description;
  d.params = Info::spec_count > 0 ? Info::specs : nullptr;
  d.param_count = Info::spec_count;
  d.create = &create<Info>;
  d.destroy = &destroy<Info>;
  d.last_error = &last_error<Info>;
  if constexpr (std::is_base_of_v<Sensor, T>) {
    d.kind = SERVOSIM_KIND_SENSOR;
    d.sensor.dimension = &dimension<Info>;
    d.sensor.feature_name = &feature_name<Info>;
    d.sensor.feature_period = &feature_period<Info>;
    d.sensor.measure = &measure<Info>;
  } else {
    d.kind = SERVOSIM_KIND_CONTROLLER;
    d.controller.compute = &compute<Info>;
  }
  return d;
}

}  // namespace detail
}  // namespace servosim::sdk

// ---------------------------------------------------------------------------
// Registration macros.

// A parameter spec: SERVOSIM_PARAM_<TYPE>(name, default text or SERVOSIM_REQUIRED, doc).
#define SERVOSIM_REQUIRED nullptr
#define SERVOSIM_PARAM_NUMBER(name, default_value, doc) \
  ::servosim_param_spec { name, ::SERVOSIM_PARAM_NUMBER, default_value, doc }
#define SERVOSIM_PARAM_INTEGER(name, default_value, doc) \
  ::servosim_param_spec { name, ::SERVOSIM_PARAM_INTEGER, default_value, doc }
#define SERVOSIM_PARAM_BOOL(name, default_value, doc) \
  ::servosim_param_spec { name, ::SERVOSIM_PARAM_BOOL, default_value, doc }
#define SERVOSIM_PARAM_STRING(name, default_value, doc) \
  ::servosim_param_spec { name, ::SERVOSIM_PARAM_STRING, default_value, doc }
#define SERVOSIM_PARAM_NUMBER_LIST(name, default_value, doc) \
  ::servosim_param_spec { name, ::SERVOSIM_PARAM_NUMBER_LIST, default_value, doc }
#define SERVOSIM_PARAM_STRING_LIST(name, default_value, doc) \
  ::servosim_param_spec { name, ::SERVOSIM_PARAM_STRING_LIST, default_value, doc }

// SERVOSIM_SENSOR_PLUGIN(Class, "name", "version", "description", params...);
// SERVOSIM_CONTROLLER_PLUGIN(Class, "name", "version", "description", params...);
// At file scope, once per library. The parameter list may be empty.
#define SERVOSIM_SENSOR_PLUGIN(...) SERVOSIM_SDK_DEFINE_PLUGIN_(Sensor, __VA_ARGS__, SERVOSIM_SDK_PARAM_END_)
#define SERVOSIM_CONTROLLER_PLUGIN(...) SERVOSIM_SDK_DEFINE_PLUGIN_(Controller, __VA_ARGS__, SERVOSIM_SDK_PARAM_END_)

#define SERVOSIM_SDK_PARAM_END_ \
  ::servosim_param_spec { nullptr, 0, nullptr, nullptr }

#define SERVOSIM_SDK_DEFINE_PLUGIN_(Base, Class, plugin_name, plugin_version, plugin_description, ...)           \
  namespace {                                                                                                  \
  struct ServosimSdkPluginInfo_ {                                                                              \
    using Type = Class;                                                                                        \
    static constexpr const char* name = plugin_name;                                                           \
    static constexpr ::servosim_param_spec specs[] = {__VA_ARGS__};                                            \
    static constexpr int32_t spec_count = static_cast<int32_t>(sizeof(specs) / sizeof(specs[0])) - 1;         \
  };                                                                                                           \
  static_assert(std::is_base_of_v<::servosim::sdk::Base, Class>,                                               \
                #Class " must derive from servosim::sdk::" #Base);                                             \
  static_assert(::servosim::sdk::detail::same_text(SERVOSIM_ENTRY_POINT, "servosim_plugin_entry"),             \
                "the entry point's name changed in plugin_abi.h");                                             \
  }                                                                                                            \
  extern "C" SERVOSIM_PLUGIN_EXPORT const ::servosim_plugin* servosim_plugin_entry(uint32_t) {                 \
    static const ::servosim_plugin descriptor =                                                                \
        ::servosim::sdk::detail::make_descriptor<ServosimSdkPluginInfo_>(plugin_version, plugin_description); \
    return &descriptor;                                                                                        \
  }                                                                                                            \
  static_assert(true, "")
