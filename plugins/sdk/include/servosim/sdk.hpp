// The C++ SDK over the plugin ABI (servosim/plugin_abi.h). A plugin author
// writes one class and one macro:
//
//   class MySensor : public servosim::sdk::Sensor {
//    public:
//     explicit MySensor(const servosim::sdk::Context& ctx);
//     int dimension() const override;
//     std::string feature_name(int row) const override;
//     void measure(const servosim::sdk::Request& request, servosim::sdk::SensorOutput& out) override;
//   };
//   SERVOSIM_SENSOR_PLUGIN(MySensor, "my_sensor", "1.0", "what it does",
//                          SERVOSIM_PARAM_NUMBER("gain", "0.5", "the gain").above(0.0),
//                          SERVOSIM_PARAM_CHOICE("mode", "fast", "fast|exact", "how to measure"),
//                          SERVOSIM_PARAM_STRING("target", SERVOSIM_REQUIRED, "target name"));
//
// and the same with servosim::sdk::Controller / SERVOSIM_CONTROLLER_PLUGIN.
// The macro defines the descriptor and the extern "C" entry point. Its
// trampolines catch every exception, since none may cross the ABI
// (docs/plugins.md, "Errors"):
//   servosim::sdk::Error           its own status;
//   std::invalid_argument          SERVOSIM_BAD_PARAMETER while the instance
//                                  is created (the scene's fault), SERVOSIM_ERROR
//                                  in every later call;
//   anything else                  SERVOSIM_ERROR;
// each with its message in last_error.
//
// Header-only. Build plugins with -fvisibility=hidden (servosim_add_plugin
// does) so that the entry point is the library's only exported symbol.
#pragma once

#include <Eigen/Core>

#include <array>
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

enum class FeatureKind : int32_t {
  Generic = SERVOSIM_FEATURE_GENERIC,
  ImageX = SERVOSIM_FEATURE_IMAGE_X,
  ImageY = SERVOSIM_FEATURE_IMAGE_Y,
  LineRho = SERVOSIM_FEATURE_LINE_RHO,     // ABI 2.4
  LineTheta = SERVOSIM_FEATURE_LINE_THETA  // ABI 2.4
};

enum class ImageUnits : int32_t { Normalized = SERVOSIM_IMAGE_NORMALIZED, Pixels = SERVOSIM_IMAGE_PIXELS };

// Throw from a plugin to choose the status the host sees:
//   throw servosim::sdk::Error(SERVOSIM_FEATURE_LOST, "point 3 left the image");
class Error : public std::runtime_error {
 public:
  Error(servosim_status status, const std::string& message) : std::runtime_error(message), status_(status) {}
  servosim_status status() const noexcept { return status_; }

 private:
  servosim_status status_;
};

// A parameter declaration for the registration macros, built at compile
// time: SERVOSIM_PARAM_NUMBER("gain", "0.5", "doc").above(0.0).below(10.0),
// SERVOSIM_PARAM_NUMBER_LIST("v", "[0, 0, 0]", "doc").items(3). The host
// checks a scene's value against all of it (type, choices, bounds, length)
// before create(), at the value's line.
class ParamSpec {
 public:
  constexpr ParamSpec(int32_t type, const char* name, const char* default_value, const char* doc,
                      const char* choices = nullptr)
      : spec_{static_cast<uint32_t>(sizeof(servosim_param_spec)), type, name, default_value, doc, choices, 0, 0, 0,
              0.0, 0.0} {}
  constexpr ParamSpec min(double v) const { return bound(SERVOSIM_PARAM_HAS_MIN, v, true); }    // >= v
  constexpr ParamSpec above(double v) const {                                                    // > v
    return bound(SERVOSIM_PARAM_HAS_MIN | SERVOSIM_PARAM_MIN_EXCLUSIVE, v, true);
  }
  constexpr ParamSpec max(double v) const { return bound(SERVOSIM_PARAM_HAS_MAX, v, false); }   // <= v
  constexpr ParamSpec below(double v) const {                                                    // < v
    return bound(SERVOSIM_PARAM_HAS_MAX | SERVOSIM_PARAM_MAX_EXCLUSIVE, v, false);
  }
  constexpr ParamSpec items(int32_t n) const { return items(n, n); }  // lists: exactly n items
  constexpr ParamSpec items(int32_t at_least, int32_t at_most) const {
    ParamSpec p = *this;
    p.spec_.min_items = at_least;
    p.spec_.max_items = at_most;
    return p;
  }
  constexpr operator servosim_param_spec() const { return spec_; }  // NOLINT: used in the macros' arrays

 private:
  constexpr ParamSpec bound(int32_t flags, double v, bool lower) const {
    ParamSpec p = *this;
    const int32_t mask = lower ? (SERVOSIM_PARAM_HAS_MIN | SERVOSIM_PARAM_MIN_EXCLUSIVE)
                               : (SERVOSIM_PARAM_HAS_MAX | SERVOSIM_PARAM_MAX_EXCLUSIVE);
    p.spec_.flags = (p.spec_.flags & ~mask) | flags;
    (lower ? p.spec_.min_value : p.spec_.max_value) = v;
    return p;
  }
  servosim_param_spec spec_;
};

// A target's tagged geometry, copied out of the host: points in the frame of
// `body` (segments: 2 points each; sphere: 1 centre point and radius).
struct TargetGeometry {
  GeometryKind kind = GeometryKind::Points;
  std::vector<Vector3> points;
  double radius = 0.0;
  std::string body;
  std::uint32_t segmentation_id = 0;  // its first mark's id in segmentation images (0: a 2.2 host)
};

struct CameraModel {
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;  // pixels
  int width = 0, height = 0;                      // pixels
  std::array<double, 5> distortion{};             // Brown (k1, k2, p1, p2, k3); zeros: pinhole (ABI 2.3)
};

// A camera's rendered images (ABI 2.3, servosim_camera_image): views into the
// host's buffers, valid until the plugin's call that asked returns. Row 0 is
// the top; pixel (i, j) is centred on (u, v) = (i, j).
struct CameraImage {
  int width = 0, height = 0;
  const std::uint8_t* colour = nullptr;  // RGB8
  std::size_t colour_stride = 0;         // bytes
  const float* depth = nullptr;          // Z, m; +inf where nothing is seen
  std::size_t depth_stride = 0;          // bytes
  const std::uint32_t* segmentation = nullptr;
  std::size_t segmentation_stride = 0;   // bytes

  const std::uint8_t* rgb_at(int u, int v) const { return colour + static_cast<std::size_t>(v) * colour_stride + 3 * u; }
  float depth_at(int u, int v) const {
    return *reinterpret_cast<const float*>(reinterpret_cast<const char*>(depth) + static_cast<std::size_t>(v) * depth_stride +
                                           sizeof(float) * u);
  }
  std::uint32_t id_at(int u, int v) const {
    return *reinterpret_cast<const std::uint32_t*>(reinterpret_cast<const char*>(segmentation) +
                                                   static_cast<std::size_t>(v) * segmentation_stride +
                                                   sizeof(std::uint32_t) * u);
  }
};

struct RayHit {
  double distance = 0.0;
  Vector3 normal = Vector3::Zero();
};

// What a plugin instance is given: its parameters, typed, with the declared
// defaults filled in and checked once at creation; its seed; and the host's
// services with C++ types. The SDK keeps the Context alive, at a fixed
// address, for the whole life of the instance: keeping a reference to it is
// fine.
class Context {
 public:
  using Value = std::variant<double, int64_t, bool, std::string, std::vector<double>, std::vector<std::string>,
                             std::vector<int64_t>>;

  // Throws Error(SERVOSIM_BAD_PARAMETER) naming the parameter and what was
  // expected for an unknown key, a duplicate, a missing required parameter
  // or a value that its declaration refuses (sdk::check_value). host may be
  // NULL (no services). params are walked by their struct_size.
  Context(const servosim_host* host, std::string plugin_name, std::string instance_name,
          const servosim_param_spec* specs, int32_t spec_count, const servosim_param* params, int32_t param_count,
          uint64_t seed = 0, std::string frame_name = {});

  const std::string& plugin_name() const { return plugin_name_; }
  const std::string& instance_name() const { return instance_name_; }
  // The instance's own frame (servosim_create_info::frame), for messages.
  const std::string& frame_name() const { return frame_name_; }
  // This instance's seed (servosim_create_info::seed): seed every random
  // generator with it, so that the scene's seed decides every draw.
  uint64_t seed() const { return seed_; }

  // Typed parameters. Reading an undeclared key, or a key with another
  // type than declared, is a bug of the plugin: Error(SERVOSIM_ERROR).
  // number() also reads integer parameters; string() also reads a choice.
  double number(const std::string& key) const;
  int64_t integer(const std::string& key) const;
  bool boolean(const std::string& key) const;
  const std::string& string(const std::string& key) const;
  const std::vector<double>& numbers(const std::string& key) const;
  const std::vector<std::string>& strings(const std::string& key) const;
  const std::vector<int64_t>& integers(const std::string& key) const;
  // A choice parameter: the index of the chosen value in the declared
  // "a|b|c" (0 for a), and its text.
  int choice(const std::string& key) const;
  // True when the scene gave the parameter, false when it has its default.
  bool given(const std::string& key) const;

  // Host services. A failing or absent service throws Error with the host's
  // status. An empty frame or camera name means this instance's own (a
  // sensor's frame in the scene).
  double time() const;
  void log(LogLevel level, const std::string& message) const;
  Pose frame_pose(const std::string& frame, At at = At::Current) const;  // wMf
  TargetGeometry target_geometry(const std::string& target) const;
  CameraModel camera_model(const std::string& camera = {}) const;       // the controller's model
  CameraModel true_camera_model(const std::string& camera = {}) const;  // the world's truth
  // The first hit along `direction` (world frame, any non-zero length) from
  // `origin`, or nullopt when nothing is hit within max_distance.
  std::optional<RayHit> cast_ray(const Vector3& origin, const Vector3& direction, double max_distance) const;
  // A camera's images at the current or the desired configuration (ABI 2.3);
  // Error(SERVOSIM_ERROR) naming the reason when the host has no such service
  // or cannot render.
  CameraImage camera_image(const std::string& camera = {}, At at = At::Current) const;

  // The raw services, for what the SDK does not wrap. May be NULL.
  const servosim_host* host() const { return host_; }

 private:
  struct Entry {
    int32_t type = 0;
    Value value;
    bool given = false;
    int choice = -1;
  };
  const Entry& entry(const std::string& key, int32_t wanted) const;
  template <typename F>
  F service(F servosim_host::*member, std::size_t end, const char* name) const;
  [[noreturn]] void service_failed(const std::string& call, int32_t status) const;
  CameraModel camera(const std::string& camera, int32_t truth) const;

  const servosim_host* host_;
  std::string plugin_name_;
  std::string instance_name_;
  std::string frame_name_;
  uint64_t seed_;
  std::map<std::string, Entry> params_;
};

// What one row of s is (servosim_feature_info). A sensor whose rows are image
// points or image lines declares it, so that the host draws them (per camera,
// in the right units) without guessing from names. Line rows reach a host
// older than ABI 2.4 as generic rows (it knows no line kind).
struct FeatureInfo {
  std::string name;        // short column name, [A-Za-z0-9_]+
  double period = 0.0;     // 2*pi, pi for angles; 0 otherwise
  FeatureKind kind = FeatureKind::Generic;
  int point = -1;          // ImageX / ImageY: the point's index, shared by its x and y rows
  ImageUnits units = ImageUnits::Normalized;
  int line = -1;           // LineRho / LineTheta: the line's index, shared by its rho and theta rows
};

// The x (or y) row of image point `point`.
inline FeatureInfo image_x(std::string name, int point, ImageUnits units = ImageUnits::Normalized) {
  return FeatureInfo{std::move(name), 0.0, FeatureKind::ImageX, point, units};
}
inline FeatureInfo image_y(std::string name, int point, ImageUnits units = ImageUnits::Normalized) {
  return FeatureInfo{std::move(name), 0.0, FeatureKind::ImageY, point, units};
}
// The rho (or theta) row of image line `line`, x cos(theta) + y sin(theta) =
// rho [6.27]; theta's period is 2 pi for a directed line, pi for an undirected one.
inline FeatureInfo line_rho(std::string name, int line, ImageUnits units = ImageUnits::Normalized) {
  return FeatureInfo{std::move(name), 0.0, FeatureKind::LineRho, -1, units, line};
}
inline FeatureInfo line_theta(std::string name, int line, double period, ImageUnits units = ImageUnits::Normalized) {
  return FeatureInfo{std::move(name), period, FeatureKind::LineTheta, -1, units, line};
}

// What the host asks of one measure() (servosim_measure_request).
struct Request {
  At at = At::Current;  // the configuration whose frames the services report
  bool for_s_star = false;  // measuring s*: at Desired computed from the desired pose; at Current
                            // learned (the host has put the controlled frame at its desired pose)
  int64_t iteration = -1;   // -1 while the run is set up
  double time = 0.0;
};

// The host's buffers for one measurement, as Eigen views (row-major k x 6).
// Before measure() runs the SDK sets s and L_hat to zero and every valid
// flag to 1: a sensor clears the flags of rows it could not measure. Writing
// the exact matrix through L_true() declares that the sensor gives it.
class SensorOutput {
 public:
  using Vector = Eigen::Map<Eigen::VectorXd>;
  using Matrix = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>>;
  using Flags = Eigen::Map<Eigen::Matrix<uint8_t, Eigen::Dynamic, 1>>;

  explicit SensorOutput(servosim_sensor_output& raw)
      : k(raw.k),
        s(raw.s, raw.k),
        L_hat(raw.L_hat, raw.k, 6),
        valid(raw.valid, raw.k),
        L_true_(raw.L_true, raw.L_true ? raw.k : 0, 6),
        raw_(raw) {}

  int k;
  Vector s;
  Matrix L_hat;
  Flags valid;

  // True when the host gave a buffer for the exact matrix (it does not always
  // need it: skip computing it then).
  bool wants_L_true() const { return raw_.L_true != nullptr && k > 0; }
  // The exact interaction matrix (k x 6, zero at first), for the host's
  // stability diagnostics only; calling this declares it given. Throws
  // Error(SERVOSIM_ERROR) unless wants_L_true().
  Matrix& L_true() {
    if (!wants_L_true()) throw Error(SERVOSIM_ERROR, "L_true(): the host gave no buffer (check wants_L_true())");
    if (SERVOSIM_HAS_FIELD(&raw_, servosim_sensor_output, has_L_true)) raw_.has_L_true = 1;
    return L_true_;
  }
  bool has_L_true() const {
    return SERVOSIM_HAS_FIELD(&raw_, servosim_sensor_output, has_L_true) && raw_.has_L_true != 0;
  }
  void set_valid(int row, bool is_valid) { valid(row) = is_valid ? 1 : 0; }

 private:
  Matrix L_true_;
  servosim_sensor_output& raw_;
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
        raw(in),
        n(joint_space() ? in.n : 0),
        J_s(joint_space() ? in.J_s : nullptr, k, n),
        J_s_star(joint_space() ? in.J_s_star : nullptr, k, n),
        J(joint_space() ? in.J : nullptr, 6, n),
        q(joint_space() ? in.q : nullptr, n),
        q_dot_applied(joint_space() ? in.q_dot_applied : nullptr, n),
        q_min(joint_space() ? in.q_min : nullptr, n),
        q_max(joint_space() ? in.q_max : nullptr, n),
        J2(joint_space() ? in.J2 : nullptr, k2, n) {}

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

  // The arm's joint space (ABI 2.2): true when the plant is a robot arm and
  // the host gave its Jacobians; then the views below are set (n joints),
  // else n = 0 and they are empty. For the free-flying camera joint space and
  // twist coincide (J = I): a controller uses L_hat and v.
  bool joint_space() const {
    return SERVOSIM_HAS_FIELD(&raw, servosim_controller_input, J2) && raw.plant == SERVOSIM_PLANT_ARM &&
           raw.n > 0 && raw.J_s != nullptr && raw.J_s_star != nullptr && raw.J != nullptr && raw.q != nullptr &&
           raw.q_dot_applied != nullptr && raw.q_min != nullptr && raw.q_max != nullptr &&
           (raw.k2 == 0 || raw.J2 != nullptr);
  }
  using JointMatrix = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
  int n;
  JointMatrix J_s, J_s_star;  // k x n: s_dot = J_s q_dot
  JointMatrix J;              // 6 x n: the control frame's twist per unit q_dot
  Vector q, q_dot_applied, q_min, q_max;  // n
  JointMatrix J2;             // k2 x n

  // The scene's adaptive gain is to be evaluated on the law's own pre-gain
  // velocity, x = |D (s - s*)|_inf (ViSP's vpServo): compute x, then
  // lambda = gain_at(x), and report it with ControllerOutput::set_lambda().
  bool gain_on_velocity() const { return gain_ != nullptr && gain_->kind == SERVOSIM_GAIN_ADAPTIVE_VELOCITY; }
  // The scene's gain law at x (lambda when the host gave no law).
  double gain_at(double x) const {
    if (gain_ == nullptr) return lambda;
    if (gain_->kind == SERVOSIM_GAIN_CONSTANT) return gain_->constant;
    const double span = gain_->at_zero - gain_->at_infinity;
    if (!(span > 0.0)) return gain_->at_infinity;
    return span * std::exp(-gain_->slope_at_zero * x / span) + gain_->at_infinity;
  }

 private:
  const servosim_gain* gain_ = SERVOSIM_HAS_FIELD(&raw, servosim_controller_input, gain) &&
                                       raw.gain != nullptr &&
                                       raw.gain->struct_size >= SERVOSIM_FIELD_END(servosim_gain, slope_at_zero)
                                   ? raw.gain
                                   : nullptr;
  static const double* zeros() {
    static const double z[6] = {0, 0, 0, 0, 0, 0};
    return z;
  }
};

// The controller's outputs: the twist v (zero before compute() runs); the
// control matrix D (6 x k) of the law as applied, v = -lambda D (s - s*),
// through set_D(); and the rank and condition number of the matrix the law
// is built on, through set_rank().
class ControllerOutput {
 public:
  ControllerOutput(servosim_controller_output& raw, int k) : v(raw.v), raw_(raw), k_(k) {}

  Eigen::Map<Vector6> v;

  template <typename Derived>
  void set_D(const Eigen::MatrixBase<Derived>& D) {
    if (D.rows() != 6 || D.cols() != k_)
      throw Error(SERVOSIM_ERROR, "set_D: the control matrix D must be 6 x " + std::to_string(k_) + ", got " +
                                      std::to_string(D.rows()) + " x " + std::to_string(D.cols()));
    if (!SERVOSIM_HAS_FIELD(&raw_, servosim_controller_output, has_D)) return;  // an older host: not wanted
    if (!raw_.D && k_ > 0) throw Error(SERVOSIM_ERROR, "set_D: the host gave no buffer for D");
    Eigen::Map<Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor>>(raw_.D, 6, k_) = D;
    raw_.has_D = 1;
  }
  bool has_D() const { return SERVOSIM_HAS_FIELD(&raw_, servosim_controller_output, has_D) && raw_.has_D != 0; }

  // rank >= 0; cond >= 1 or +inf.
  void set_rank(int rank, double cond) {
    if (!SERVOSIM_HAS_FIELD(&raw_, servosim_controller_output, cond)) return;
    raw_.rank = rank;
    raw_.cond = cond;
  }
  // The gain the law applied (after ControllerInput::gain_at()).
  void set_lambda(double lambda) {
    if (SERVOSIM_HAS_FIELD(&raw_, servosim_controller_output, lambda)) raw_.lambda = lambda;
  }

  // A command in joint velocities (n of ControllerInput, joint_space() only):
  // the host applies it instead of resolving v.
  template <typename Derived>
  void set_q_dot(const Eigen::MatrixBase<Derived>& q_dot, int n) {
    if (!SERVOSIM_HAS_FIELD(&raw_, servosim_controller_output, has_q_dot) || raw_.q_dot == nullptr)
      throw Error(SERVOSIM_ERROR, "set_q_dot: the host takes no joint velocities (check ControllerInput::joint_space())");
    if (q_dot.size() != n)
      throw Error(SERVOSIM_ERROR, "set_q_dot: expected " + std::to_string(n) + " joint velocities, got " +
                                      std::to_string(q_dot.size()));
    Eigen::Map<Eigen::VectorXd>(raw_.q_dot, n) = q_dot;
    raw_.has_q_dot = 1;
  }

 private:
  servosim_controller_output& raw_;
  int k_;
};

// Base classes. A subclass needs a constructor T(const Context&); throw from
// it (Error, std::invalid_argument, ...) to refuse creation with a message.
class Sensor {
 public:
  virtual ~Sensor() = default;
  virtual int dimension() const = 0;  // k, fixed once created
  // A short column name, [A-Za-z0-9_]+ (0 <= row < k); "f<row>" unless
  // overridden. A sensor that overrides feature_info() need not override it.
  virtual std::string feature_name(int row) const { return "f" + std::to_string(row); }
  // 2*pi for a row that is an angle, pi for an orientation modulo pi, 0 for
  // an ordinary value: the host wraps s - s* into (-period/2, period/2].
  virtual double feature_period(int /*row*/) const { return 0.0; }
  // Everything about a row; by default its name and period. Override to
  // declare image points (image_x / image_y) or lines (line_rho / line_theta).
  virtual FeatureInfo feature_info(int row) const {
    FeatureInfo info;
    info.name = feature_name(row);
    info.period = feature_period(row);
    return info;
  }
  // s and L as the request says (request.at, request.for_s_star). Throw
  // Error(SERVOSIM_FEATURE_LOST, ...) when nothing can be measured.
  virtual void measure(const Request& request, SensorOutput& out) = 0;
};

class Controller {
 public:
  virtual ~Controller() = default;
  // Throw Error(SERVOSIM_SINGULAR, ...) when the matrix the law is built on is
  // singular by the controller's threshold: the host stops the run.
  virtual void compute(const ControllerInput& in, ControllerOutput& out) = 0;
};

// ---------------------------------------------------------------------------
// Context

inline Context::Context(const servosim_host* host, std::string plugin_name, std::string instance_name,
                        const servosim_param_spec* specs, int32_t spec_count, const servosim_param* params,
                        int32_t param_count, uint64_t seed, std::string frame_name)
    : host_(host),
      plugin_name_(std::move(plugin_name)),
      instance_name_(std::move(instance_name)),
      frame_name_(std::move(frame_name)),
      seed_(seed) {
  const std::string who = "plugin '" + plugin_name_ + "'";
  if (spec_count < 0 || (spec_count > 0 && !specs)) throw Error(SERVOSIM_ERROR, who + ": invalid parameter specs");
  if (param_count < 0 || (param_count > 0 && !params))
    throw Error(SERVOSIM_ERROR, who + ": invalid parameter array (count " + std::to_string(param_count) + ")");
  if (param_count > 0 && params->struct_size < SERVOSIM_FIELD_END(servosim_param, value))
    throw Error(SERVOSIM_ERROR, who + ": parameter array of " + std::to_string(params->struct_size) + "-byte entries");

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

  std::map<std::string, std::pair<const char*, bool>> given;  // key -> (text, from the scene)
  for (int32_t i = 0; i < param_count; ++i) {
    const servosim_param& p = *SERVOSIM_ELEMENT(servosim_param, params, i);
    if (!p.key || !p.value)
      throw Error(SERVOSIM_BAD_PARAMETER, who + ": parameter " + std::to_string(i) + " has a NULL key or value");
    if (!find_spec(p.key))
      throw Error(SERVOSIM_BAD_PARAMETER, "unknown parameter '" + std::string(p.key) + "' of " + who +
                                              (spec_count ? "; it takes: " + declared : "; it takes none"));
    // A host filling in defaults says which values the scene gave.
    const bool from_scene = !SERVOSIM_HAS_FIELD(&p, servosim_param, given) || p.given != 0;
    if (!given.emplace(p.key, std::make_pair(p.value, from_scene)).second)
      throw Error(SERVOSIM_BAD_PARAMETER, "parameter '" + std::string(p.key) + "' of " + who + " is given twice");
  }

  for (int32_t i = 0; i < spec_count; ++i) {
    const servosim_param_spec& spec = specs[i];
    const std::string name = spec.name;
    const auto it = given.find(name);
    const bool present = it != given.end();
    const bool is_given = present && it->second.second;
    if (!present && !spec.default_value)
      throw Error(SERVOSIM_BAD_PARAMETER, "missing required parameter '" + name + "' (" +
                                              param_type_name(spec.type) + ") of " + who);
    const std::string text = present ? it->second.first : spec.default_value;
    if (const std::string problem = check_value(spec, text); !problem.empty()) {
      if (!is_given)  // the plugin's own declaration is wrong
        throw Error(SERVOSIM_ERROR, "parameter '" + name + "' of " + who + ": its default is wrong: " + problem);
      throw Error(SERVOSIM_BAD_PARAMETER, "parameter '" + name + "' of " + who + ": " + problem);
    }
    Entry e;
    e.type = spec.type;
    e.given = is_given;
    switch (spec.type) {
      case SERVOSIM_PARAM_NUMBER: e.value = *parse_number(text); break;
      case SERVOSIM_PARAM_INTEGER: e.value = *parse_integer(text); break;
      case SERVOSIM_PARAM_BOOL: e.value = *parse_bool(text); break;
      case SERVOSIM_PARAM_STRING: e.value = text; break;
      case SERVOSIM_PARAM_NUMBER_LIST: e.value = *parse_number_list(text); break;
      case SERVOSIM_PARAM_STRING_LIST: e.value = *parse_string_list(text); break;
      case SERVOSIM_PARAM_INTEGER_LIST: e.value = *parse_integer_list(text); break;
      case SERVOSIM_PARAM_CHOICE: {
        const std::string chosen(detail::trim(text));
        const auto choices = split_choices(spec.choices);
        for (std::size_t c = 0; c < choices.size(); ++c)
          if (choices[c] == chosen) e.choice = static_cast<int>(c);
        e.value = chosen;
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
  const int32_t type = it->second.type;
  const bool ok = type == wanted || (wanted == SERVOSIM_PARAM_NUMBER && type == SERVOSIM_PARAM_INTEGER) ||
                  (wanted == SERVOSIM_PARAM_STRING && type == SERVOSIM_PARAM_CHOICE);
  if (!ok)
    throw Error(SERVOSIM_ERROR, "plugin '" + plugin_name_ + "' reads parameter '" + key + "' (declared " +
                                    param_type_name(type) + ") as " + param_type_name(wanted));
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
inline const std::vector<int64_t>& Context::integers(const std::string& key) const {
  return std::get<std::vector<int64_t>>(entry(key, SERVOSIM_PARAM_INTEGER_LIST).value);
}
inline int Context::choice(const std::string& key) const { return entry(key, SERVOSIM_PARAM_CHOICE).choice; }
inline bool Context::given(const std::string& key) const {
  const auto it = params_.find(key);
  if (it == params_.end())
    throw Error(SERVOSIM_ERROR, "plugin '" + plugin_name_ + "' reads parameter '" + key + "', which it does not declare");
  return it->second.given;
}

// The service `member` of the host's table, present only when the table is
// long enough to hold it (a host of an older revision lacks the newer ones).
template <typename F>
F Context::service(F servosim_host::*member, std::size_t end, const char* name) const {
  if (!host_ || host_->struct_size < end || !(host_->*member))
    throw Error(SERVOSIM_ERROR, "plugin '" + plugin_name_ + "': the host offers no '" + name + "' service");
  return host_->*member;
}
#define SERVOSIM_SDK_SERVICE_(name) service(&servosim_host::name, SERVOSIM_FIELD_END(servosim_host, name), #name)

inline void Context::service_failed(const std::string& call, int32_t status) const {
  const auto s = (status == SERVOSIM_OK) ? SERVOSIM_ERROR : static_cast<servosim_status>(status);
  throw Error(s, "plugin '" + plugin_name_ + "', instance '" + instance_name_ + "': host service " + call +
                     " failed (" + status_name(status) + ")");
}

inline double Context::time() const { return SERVOSIM_SDK_SERVICE_(time)(host_->context); }

inline void Context::log(LogLevel level, const std::string& message) const {
  if (host_ && host_->struct_size >= SERVOSIM_FIELD_END(servosim_host, log) && host_->log)
    host_->log(host_->context, static_cast<int32_t>(level), message.c_str());
}

inline Pose Context::frame_pose(const std::string& frame, At at) const {
  const auto fn = SERVOSIM_SDK_SERVICE_(frame_pose);
  double m[12];
  const int32_t status = fn(host_->context, frame.empty() ? nullptr : frame.c_str(), static_cast<int32_t>(at), m);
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
  const auto fn = SERVOSIM_SDK_SERVICE_(target_geometry);
  servosim_geometry g{};
  g.struct_size = sizeof(g);
  const std::string call = "target_geometry('" + target + "')";
  const int32_t status = fn(host_->context, target.c_str(), &g);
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
  if (SERVOSIM_HAS_FIELD(&g, servosim_geometry, segmentation_id)) out.segmentation_id = g.segmentation_id;
  return out;
}

inline CameraModel Context::camera(const std::string& camera, int32_t truth) const {
  const auto fn = SERVOSIM_SDK_SERVICE_(camera_model);
  servosim_camera_model m{};
  m.struct_size = sizeof(m);
  const int32_t status = fn(host_->context, camera.empty() ? nullptr : camera.c_str(), truth, &m);
  if (status != SERVOSIM_OK)
    service_failed(std::string(truth ? "true_camera_model(" : "camera_model(") +
                       (camera.empty() ? std::string("own frame") : "'" + camera + "'") + ")",
                   status);
  CameraModel out{m.fx, m.fy, m.cx, m.cy, m.width, m.height, {}};
  if (SERVOSIM_HAS_FIELD(&m, servosim_camera_model, distortion))  // a 2.2 host leaves the zeros
    for (int i = 0; i < 5; ++i) out.distortion[static_cast<std::size_t>(i)] = m.distortion[i];
  return out;
}

inline CameraModel Context::camera_model(const std::string& camera_name) const { return camera(camera_name, 0); }
inline CameraModel Context::true_camera_model(const std::string& camera_name) const { return camera(camera_name, 1); }

inline std::optional<RayHit> Context::cast_ray(const Vector3& origin, const Vector3& direction,
                                               double max_distance) const {
  const auto fn = SERVOSIM_SDK_SERVICE_(cast_ray);
  servosim_ray ray{};
  ray.struct_size = sizeof(ray);
  for (int i = 0; i < 3; ++i) {
    ray.origin[i] = origin(i);
    ray.direction[i] = direction(i);
  }
  ray.max_distance = max_distance;
  servosim_ray_hit h{};
  h.struct_size = sizeof(h);
  const int32_t status = fn(host_->context, &ray, &h);
  if (status == SERVOSIM_FEATURE_LOST) return std::nullopt;
  if (status != SERVOSIM_OK) service_failed("cast_ray", status);
  return RayHit{h.distance, Vector3(h.normal[0], h.normal[1], h.normal[2])};
}

inline CameraImage Context::camera_image(const std::string& camera, At at) const {
  const auto fn = SERVOSIM_SDK_SERVICE_(camera_image);
  servosim_camera_image im{};
  im.struct_size = sizeof(im);
  const int32_t status = fn(host_->context, camera.empty() ? nullptr : camera.c_str(), static_cast<int32_t>(at), &im);
  if (status != SERVOSIM_OK)
    service_failed("camera_image(" + (camera.empty() ? std::string("own frame") : "'" + camera + "'") +
                       (at == At::Desired ? ", desired)" : ", current)"),
                   status);
  if (im.colour_format != SERVOSIM_PIXEL_RGB8 || im.depth_format != SERVOSIM_PIXEL_DEPTH_F32 ||
      im.segmentation_format != SERVOSIM_PIXEL_ID_U32 || !im.colour || !im.depth || !im.segmentation ||
      im.width <= 0 || im.height <= 0)
    throw Error(SERVOSIM_ERROR, "host service camera_image gave images of an unknown format");
  return CameraImage{im.width,
                     im.height,
                     im.colour,
                     static_cast<std::size_t>(im.colour_stride),
                     im.depth,
                     static_cast<std::size_t>(im.depth_stride),
                     im.segmentation,
                     static_cast<std::size_t>(im.segmentation_stride)};
}
#undef SERVOSIM_SDK_SERVICE_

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

// When the exception was thrown: std::invalid_argument means the scene's
// fault (SERVOSIM_BAD_PARAMETER) only while the instance is created.
enum class Phase { Create, Call };

// Runs f; turns any exception into a status and a message.
template <typename F>
servosim_status guarded(std::string& message, Phase phase, F&& f) noexcept {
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
    return phase == Phase::Create ? SERVOSIM_BAD_PARAMETER : SERVOSIM_ERROR;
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
  if (host->struct_size < SERVOSIM_FIELD_END(servosim_host, context))
    throw Error(SERVOSIM_ERROR, who + ": host services struct of " + std::to_string(host->struct_size) + " bytes");
  if (host->abi_version != SERVOSIM_ABI_VERSION)
    throw Error(SERVOSIM_ERROR, who + ": host ABI version " + std::to_string(host->abi_version) +
                                    ", the plugin was built for " + std::to_string(SERVOSIM_ABI_VERSION));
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
servosim_status create(const servosim_create_info* info, void** out_self, char* error, size_t error_size) noexcept {
  std::string message;
  const servosim_status status = guarded(message, Phase::Create, [&] {
    if (!out_self) throw Error(SERVOSIM_ERROR, "create: out_self is NULL");
    *out_self = nullptr;
    if (!info || info->struct_size < SERVOSIM_FIELD_END(servosim_create_info, param_count))
      throw Error(SERVOSIM_ERROR, "create: no or too short servosim_create_info");
    check_host(info->host, Info::name);
    const uint64_t seed = SERVOSIM_HAS_FIELD(info, servosim_create_info, seed) ? info->seed : 0;
    const char* frame = SERVOSIM_HAS_FIELD(info, servosim_create_info, frame) ? info->frame : nullptr;
    auto made = std::make_unique<Instance<Info>>(Context(info->host, Info::name,
                                                         info->instance_name ? info->instance_name : "", Info::specs,
                                                         Info::spec_count, info->params, info->param_count, seed,
                                                         frame ? frame : ""));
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
  const servosim_status status = guarded(in->last_error, Phase::Call, [&] {
    const int d = in->object->dimension();
    if (d < 0) throw Error(SERVOSIM_ERROR, "dimension() returned " + std::to_string(d));
    k = d;
  });
  return status == SERVOSIM_OK ? k : -1;
}

template <typename Info>
servosim_status feature_info(void* self, int32_t row, servosim_feature_info* out) noexcept {
  if (!self) return SERVOSIM_ERROR;
  auto* in = instance<Info>(self);
  return guarded(in->last_error, Phase::Call, [&] {
    if (!out || out->struct_size < SERVOSIM_FIELD_END(servosim_feature_info, name))
      throw Error(SERVOSIM_ERROR, "feature_info: no or too short output struct");
    const int k = in->object->dimension();
    if (row < 0 || row >= k)
      throw Error(SERVOSIM_ERROR, "feature_info: row " + std::to_string(row) + " out of range [0, " +
                                      std::to_string(k) + ")");
    FeatureInfo info = in->object->feature_info(row);
    if (!(info.period >= 0.0) || !std::isfinite(info.period))
      throw Error(SERVOSIM_ERROR, "feature_info(" + std::to_string(row) + "): period " +
                                      std::to_string(info.period) + ", expected a finite value >= 0");
    in->name_buffer = std::move(info.name);
    out->name = in->name_buffer.c_str();
    if (SERVOSIM_HAS_FIELD(out, servosim_feature_info, period)) out->period = info.period;
    const bool is_line = info.kind == FeatureKind::LineRho || info.kind == FeatureKind::LineTheta;
    const bool host_has_lines = SERVOSIM_HAS_FIELD(out, servosim_feature_info, line);
    if (is_line && !host_has_lines) info.kind = FeatureKind::Generic;  // a 2.3 host refuses unknown kinds
    if (SERVOSIM_HAS_FIELD(out, servosim_feature_info, kind)) out->kind = static_cast<int32_t>(info.kind);
    if (SERVOSIM_HAS_FIELD(out, servosim_feature_info, point)) out->point = info.point;
    if (SERVOSIM_HAS_FIELD(out, servosim_feature_info, units)) out->units = static_cast<int32_t>(info.units);
    if (host_has_lines) out->line = info.line;
  });
}

template <typename Info>
servosim_status measure(void* self, const servosim_measure_request* request, servosim_sensor_output* out) noexcept {
  if (!self) return SERVOSIM_ERROR;
  auto* in = instance<Info>(self);
  return guarded(in->last_error, Phase::Call, [&] {
    if (!request || request->struct_size < SERVOSIM_FIELD_END(servosim_measure_request, purpose))
      throw Error(SERVOSIM_ERROR, "measure: no or too short request");
    if (!out || out->struct_size < SERVOSIM_FIELD_END(servosim_sensor_output, valid))
      throw Error(SERVOSIM_ERROR, "measure: no or too short output struct");
    if (request->at != SERVOSIM_AT_CURRENT && request->at != SERVOSIM_AT_DESIRED)
      throw Error(SERVOSIM_ERROR, "measure: unknown 'at' " + std::to_string(request->at));
    const int k = in->object->dimension();
    if (out->k != k)
      throw Error(SERVOSIM_ERROR, "measure: the host's buffers hold k = " + std::to_string(out->k) +
                                      " rows, the sensor's dimension is " + std::to_string(k));
    if (k > 0 && (!out->s || !out->L_hat || !out->valid))
      throw Error(SERVOSIM_ERROR, "measure: the host gave a NULL s, L_hat or valid buffer");
    Request r;
    r.at = static_cast<At>(request->at);
    r.for_s_star = request->purpose == SERVOSIM_FOR_S_STAR;
    if (SERVOSIM_HAS_FIELD(request, servosim_measure_request, iteration)) r.iteration = request->iteration;
    if (SERVOSIM_HAS_FIELD(request, servosim_measure_request, time)) r.time = request->time;
    if (SERVOSIM_HAS_FIELD(out, servosim_sensor_output, has_L_true)) out->has_L_true = 0;
    SensorOutput view(*out);
    view.s.setZero();
    view.L_hat.setZero();
    if (out->L_true) Eigen::Map<Eigen::MatrixXd>(out->L_true, k, 6).setZero();
    view.valid.setOnes();
    in->object->measure(r, view);
  });
}

template <typename Info>
servosim_status compute(void* self, const servosim_controller_input* input, servosim_controller_output* out) noexcept {
  if (!self) return SERVOSIM_ERROR;
  auto* in = instance<Info>(self);
  return guarded(in->last_error, Phase::Call, [&] {
    if (!input || input->struct_size < SERVOSIM_FIELD_END(servosim_controller_input, v_applied))
      throw Error(SERVOSIM_ERROR, "compute: no or too short input struct");
    if (!out || out->struct_size < SERVOSIM_FIELD_END(servosim_controller_output, v))
      throw Error(SERVOSIM_ERROR, "compute: no or too short output struct");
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
    if (SERVOSIM_HAS_FIELD(out, servosim_controller_output, has_D)) out->has_D = 0;
    if (SERVOSIM_HAS_FIELD(out, servosim_controller_output, has_q_dot)) out->has_q_dot = 0;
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
    static const servosim_sensor_api sensor_api{static_cast<uint32_t>(sizeof(servosim_sensor_api)), &dimension<Info>,
                                                &feature_info<Info>, &measure<Info>};
    d.kind = SERVOSIM_KIND_SENSOR;
    d.sensor = &sensor_api;
  } else {
    static const servosim_controller_api controller_api{static_cast<uint32_t>(sizeof(servosim_controller_api)),
                                                        &compute<Info>};
    d.kind = SERVOSIM_KIND_CONTROLLER;
    d.controller = &controller_api;
  }
  return d;
}

}  // namespace detail
}  // namespace servosim::sdk

// ---------------------------------------------------------------------------
// Registration macros.

// A parameter spec: SERVOSIM_PARAM_<TYPE>(name, default text or SERVOSIM_REQUIRED, doc),
// optionally followed by .min(x) .above(x) .max(x) .below(x) (numbers,
// integers, their lists' items) or .items(n) / .items(min, max) (lists).
// SERVOSIM_PARAM_CHOICE(name, default, "a|b|c", doc): exactly one of the choices.
#define SERVOSIM_REQUIRED nullptr
#define SERVOSIM_PARAM_NUMBER(name, default_value, doc) \
  ::servosim::sdk::ParamSpec(::SERVOSIM_PARAM_NUMBER, name, default_value, doc)
#define SERVOSIM_PARAM_INTEGER(name, default_value, doc) \
  ::servosim::sdk::ParamSpec(::SERVOSIM_PARAM_INTEGER, name, default_value, doc)
#define SERVOSIM_PARAM_BOOL(name, default_value, doc) \
  ::servosim::sdk::ParamSpec(::SERVOSIM_PARAM_BOOL, name, default_value, doc)
#define SERVOSIM_PARAM_STRING(name, default_value, doc) \
  ::servosim::sdk::ParamSpec(::SERVOSIM_PARAM_STRING, name, default_value, doc)
#define SERVOSIM_PARAM_NUMBER_LIST(name, default_value, doc) \
  ::servosim::sdk::ParamSpec(::SERVOSIM_PARAM_NUMBER_LIST, name, default_value, doc)
#define SERVOSIM_PARAM_STRING_LIST(name, default_value, doc) \
  ::servosim::sdk::ParamSpec(::SERVOSIM_PARAM_STRING_LIST, name, default_value, doc)
#define SERVOSIM_PARAM_INTEGER_LIST(name, default_value, doc) \
  ::servosim::sdk::ParamSpec(::SERVOSIM_PARAM_INTEGER_LIST, name, default_value, doc)
#define SERVOSIM_PARAM_CHOICE(name, default_value, choices, doc) \
  ::servosim::sdk::ParamSpec(::SERVOSIM_PARAM_CHOICE, name, default_value, doc, choices)

// SERVOSIM_SENSOR_PLUGIN(Class, "name", "version", "description", params...);
// SERVOSIM_CONTROLLER_PLUGIN(Class, "name", "version", "description", params...);
// At file scope, once per library. The parameter list may be empty.
#define SERVOSIM_SENSOR_PLUGIN(...) SERVOSIM_SDK_DEFINE_PLUGIN_(Sensor, __VA_ARGS__, SERVOSIM_SDK_PARAM_END_)
#define SERVOSIM_CONTROLLER_PLUGIN(...) SERVOSIM_SDK_DEFINE_PLUGIN_(Controller, __VA_ARGS__, SERVOSIM_SDK_PARAM_END_)

#define SERVOSIM_SDK_PARAM_END_ \
  ::servosim_param_spec {}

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
