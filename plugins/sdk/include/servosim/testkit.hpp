// The plugin author's test kit: test a built plugin through its C ABI, as the
// host drives it, without the host. Header-only; link servosim::testkit (the
// SDK and libdl). Independent of any test framework: the functions return
// results and throw std::runtime_error on misuse, a GoogleTest (or any) test
// asserts on them. docs/plugins.md, "Testing a plugin", walks through it.
//
//   servosim::testkit::FakeHost host;                    // frames, targets, cameras you choose
//   host.set_camera("camera", {800, 800, 320, 240, 640, 480});
//   host.place("target", Pose::Identity());
//   host.current["camera"] = wMc;  host.desired["camera"] = wMc_star;
//   host.set_target("square", SERVOSIM_GEOMETRY_POINTS, {...}, 0.0, "target");
//   const servosim_plugin& plugin = servosim::testkit::load_plugin("build/plugins/my_sensor.so");
//   servosim::testkit::SensorUnderTest sensor(plugin, host, {{"target", "square"}});
//   const auto m = sensor.measure();                     // s, L_hat, L_true, valid, status
//   const auto check = servosim::testkit::check_jacobian(sensor, host);
//   EXPECT_TRUE(check.L_hat.within(1e-6)) << check.report();
#pragma once

#include <dlfcn.h>

#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "servosim/jacobian_check.hpp"
#include "servosim/math/se3.hpp"
#include "servosim/math/types.hpp"
#include "servosim/plugin_abi.h"
#include "servosim/sdk.hpp"

namespace servosim::testkit {

using Params = std::vector<std::pair<std::string, std::string>>;

// The host services over plain maps, with the host's contract: a frame or
// camera named NULL is `own_frame`; an unknown frame, target or camera gives
// SERVOSIM_BAD_PARAMETER; so does a bad ray. The tables stay at a fixed
// address: do not copy or move a FakeHost while an instance uses it.
class FakeHost {
 public:
  struct Target {
    int32_t kind = SERVOSIM_GEOMETRY_POINTS;  // servosim_geometry_kind
    std::vector<Vector3> points;              // segments: 2 per segment; sphere: the centre
    double radius = 0.0;
    std::string body = "world";
    uint32_t segmentation_id = 0;
  };
  // A camera's images (ABI 2.3 camera_image), tightly packed, row 0 the top.
  struct Image {
    int width = 0, height = 0;
    std::vector<uint8_t> rgb;         // 3 per pixel
    std::vector<float> depth;         // 1 per pixel
    std::vector<uint32_t> segmentation;  // 1 per pixel
  };
  // The first hit of a ray (origin, unit direction, max distance), or nullopt.
  using RayCaster = std::function<std::optional<sdk::RayHit>(const Vector3&, const Vector3&, double)>;

  FakeHost() {
    table_.struct_size = sizeof(servosim_host);
    table_.abi_version = SERVOSIM_ABI_VERSION;
    table_.context = this;
    table_.time = [](void* c) { return self(c).time; };
    table_.log = [](void* c, int32_t level, const char* message) {
      self(c).logs.push_back(std::to_string(level) + ":" + (message ? message : "(null)"));
    };
    table_.frame_pose = &frame_pose;
    table_.target_geometry = &target_geometry;
    table_.camera_model = &camera_model;
    table_.cast_ray = &cast_ray_service;
    table_.camera_image = &camera_image;
    current["world"] = desired["world"] = Pose::Identity();
  }
  FakeHost(const FakeHost&) = delete;
  FakeHost& operator=(const FakeHost&) = delete;

  const servosim_host* table() const { return &table_; }
  // The table itself, e.g. to shorten struct_size and play a host of an older revision.
  servosim_host& raw() { return table_; }

  double time = 0.0;
  std::string own_frame = "camera";
  std::map<std::string, Pose> current, desired;  // wMf now and at the desired configuration
  std::map<std::string, Target> targets;
  std::map<std::string, sdk::CameraModel> true_cameras, model_cameras;  // no model: the truth
  RayCaster ray_caster;                                                 // empty: nothing is ever hit
  std::map<std::string, Image> current_images, desired_images;          // per camera; none: SERVOSIM_ERROR
  std::vector<std::string> logs;                                        // "<level>:<message>"

  // A frame that is the same now and at the desired configuration.
  void place(const std::string& frame, const Pose& wMf) { current[frame] = desired[frame] = wMf; }
  void set_target(const std::string& name, int32_t kind, const std::vector<Vector3>& points, double radius = 0.0,
                  const std::string& body = "world") {
    targets[name] = Target{kind, points, radius, body};
  }
  void set_camera(const std::string& name, const sdk::CameraModel& truth) {
    true_cameras[name] = truth;
    model_cameras.erase(name);
  }
  void set_camera(const std::string& name, const sdk::CameraModel& truth, const sdk::CameraModel& model) {
    true_cameras[name] = truth;
    model_cameras[name] = model;
  }

 private:
  static FakeHost& self(void* c) { return *static_cast<FakeHost*>(c); }

  static servosim_status frame_pose(void* c, const char* frame, int32_t at, double out[12]) {
    FakeHost& h = self(c);
    if (!out || (at != SERVOSIM_AT_CURRENT && at != SERVOSIM_AT_DESIRED)) return SERVOSIM_BAD_PARAMETER;
    const auto& frames = at == SERVOSIM_AT_DESIRED ? h.desired : h.current;
    const auto it = frames.find(frame ? std::string(frame) : h.own_frame);
    if (it == frames.end()) return SERVOSIM_BAD_PARAMETER;
    for (int r = 0; r < 3; ++r) {
      for (int col = 0; col < 3; ++col) out[4 * r + col] = it->second.linear()(r, col);
      out[4 * r + 3] = it->second.translation()(r);
    }
    return SERVOSIM_OK;
  }

  static servosim_status target_geometry(void* c, const char* name, servosim_geometry* out) {
    FakeHost& h = self(c);
    const auto it = name ? h.targets.find(name) : h.targets.end();
    if (it == h.targets.end() || !out) return SERVOSIM_BAD_PARAMETER;
    const Target& t = it->second;
    h.xyz_.clear();  // valid until the plugin's call returns, as the ABI says
    for (const Vector3& p : t.points) h.xyz_.insert(h.xyz_.end(), {p.x(), p.y(), p.z()});
    const int32_t n = static_cast<int32_t>(t.points.size());
    servosim_geometry g{};
    g.struct_size = sizeof g;
    g.kind = t.kind;
    g.count = t.kind == SERVOSIM_GEOMETRY_SEGMENTS ? n / 2 : n;
    g.xyz = h.xyz_.empty() ? nullptr : h.xyz_.data();
    g.radius = t.radius;
    g.body = t.body.c_str();
    g.segmentation_id = t.segmentation_id;
    write_fitting(g, out);
    return SERVOSIM_OK;
  }

  static servosim_status camera_model(void* c, const char* camera, int32_t truth, servosim_camera_model* out) {
    FakeHost& h = self(c);
    if (!out) return SERVOSIM_BAD_PARAMETER;
    const std::string name = camera ? camera : h.own_frame;
    const auto t = h.true_cameras.find(name);
    if (t == h.true_cameras.end()) return SERVOSIM_BAD_PARAMETER;
    const auto m = h.model_cameras.find(name);
    const sdk::CameraModel& K = truth || m == h.model_cameras.end() ? t->second : m->second;
    servosim_camera_model cm{};
    cm.struct_size = sizeof cm;
    cm.width = K.width;
    cm.height = K.height;
    cm.fx = K.fx;
    cm.fy = K.fy;
    cm.cx = K.cx;
    cm.cy = K.cy;
    for (int i = 0; i < 5; ++i) cm.distortion[i] = K.distortion[static_cast<std::size_t>(i)];
    write_fitting(cm, out);
    return SERVOSIM_OK;
  }

  static servosim_status cast_ray_service(void* c, const servosim_ray* ray, servosim_ray_hit* out) {
    FakeHost& h = self(c);
    if (!ray || !out) return SERVOSIM_BAD_PARAMETER;
    const Vector3 o(ray->origin[0], ray->origin[1], ray->origin[2]);
    const Vector3 d(ray->direction[0], ray->direction[1], ray->direction[2]);
    if (!o.allFinite() || !d.allFinite() || !(d.norm() > 0.0) || !std::isfinite(ray->max_distance) ||
        !(ray->max_distance > 0.0))
      return SERVOSIM_BAD_PARAMETER;
    const auto hit = h.ray_caster ? h.ray_caster(o, d.normalized(), ray->max_distance) : std::nullopt;
    if (!hit || hit->distance > ray->max_distance) return SERVOSIM_FEATURE_LOST;
    servosim_ray_hit r{};
    r.struct_size = sizeof r;
    r.distance = hit->distance;
    for (int i = 0; i < 3; ++i) r.normal[i] = hit->normal(i);
    write_fitting(r, out);
    return SERVOSIM_OK;
  }

  static servosim_status camera_image(void* c, const char* camera, int32_t at, servosim_camera_image* out) {
    FakeHost& h = self(c);
    if (!out || (at != SERVOSIM_AT_CURRENT && at != SERVOSIM_AT_DESIRED)) return SERVOSIM_BAD_PARAMETER;
    const std::string name = camera ? camera : h.own_frame;
    if (h.true_cameras.find(name) == h.true_cameras.end()) return SERVOSIM_BAD_PARAMETER;
    const auto& images = at == SERVOSIM_AT_DESIRED ? h.desired_images : h.current_images;
    const auto it = images.find(name);
    if (it == images.end()) return SERVOSIM_ERROR;
    const Image& im = it->second;
    const auto n = static_cast<std::size_t>(im.width) * static_cast<std::size_t>(im.height);
    if (im.rgb.size() != 3 * n || im.depth.size() != n || im.segmentation.size() != n) return SERVOSIM_ERROR;
    servosim_camera_image r{};
    r.struct_size = sizeof r;
    r.width = im.width;
    r.height = im.height;
    r.colour_format = SERVOSIM_PIXEL_RGB8;
    r.colour = im.rgb.data();
    r.colour_stride = 3 * im.width;
    r.depth_format = SERVOSIM_PIXEL_DEPTH_F32;
    r.depth = im.depth.data();
    r.depth_stride = static_cast<int64_t>(sizeof(float)) * im.width;
    r.segmentation_format = SERVOSIM_PIXEL_ID_U32;
    r.segmentation = im.segmentation.data();
    r.segmentation_stride = static_cast<int64_t>(sizeof(uint32_t)) * im.width;
    write_fitting(r, out);
    return SERVOSIM_OK;
  }

  template <typename T>
  static void write_fitting(const T& value, T* out) {
    const uint32_t size = out->struct_size;
    std::memcpy(static_cast<void*>(out), &value, std::min<std::size_t>(size, sizeof(T)));
    out->struct_size = size;
  }

  servosim_host table_{};
  std::vector<double> xyz_;
};

// A plugin library, loaded once per process (RTLD_LOCAL, as the host does),
// its descriptor and tables read by the ABI's size rule. Throws
// std::runtime_error saying why a library is not a usable plugin.
inline const servosim_plugin& load_plugin(const std::string& path) {
  struct Loaded {
    servosim_plugin descriptor{};
    servosim_sensor_api sensor{};
    servosim_controller_api controller{};
  };
  static std::map<std::string, std::unique_ptr<Loaded>> loaded;
  if (const auto it = loaded.find(path); it != loaded.end()) return it->second->descriptor;
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) throw std::runtime_error("testkit: cannot load " + path + ": " + dlerror());
  void* symbol = dlsym(handle, SERVOSIM_ENTRY_POINT);
  if (!symbol) throw std::runtime_error("testkit: " + path + " has no entry point " SERVOSIM_ENTRY_POINT);
  const servosim_plugin* d = reinterpret_cast<servosim_plugin_entry_fn>(symbol)(SERVOSIM_ABI_VERSION);
  if (!d) throw std::runtime_error("testkit: " + path + ": the entry point returned NULL");
  if (d->abi_version != SERVOSIM_ABI_VERSION)
    throw std::runtime_error("testkit: " + path + ": ABI version " + std::to_string(d->abi_version));
  auto copy = [&](const auto* in, std::size_t min_size, auto& out, const char* what) {
    if (!in || in->struct_size < min_size || in->struct_size > sizeof(out))
      throw std::runtime_error("testkit: " + path + ": " + what + " missing or of an unknown size");
    std::memcpy(static_cast<void*>(&out), in, in->struct_size);
  };
  auto l = std::make_unique<Loaded>();
  copy(d, SERVOSIM_PLUGIN_SIZE_2_0, l->descriptor, "descriptor");
  if (l->descriptor.kind == SERVOSIM_KIND_SENSOR) {
    copy(l->descriptor.sensor, SERVOSIM_SENSOR_API_SIZE_2_0, l->sensor, "sensor table");
    l->descriptor.sensor = &l->sensor;
  } else {
    copy(l->descriptor.controller, SERVOSIM_CONTROLLER_API_SIZE_2_0, l->controller, "controller table");
    l->descriptor.controller = &l->controller;
  }
  return loaded.emplace(path, std::move(l)).first->second->descriptor;
}

// What create() said.
struct CreateResult {
  servosim_status status = SERVOSIM_OK;
  std::string error;
};

// What one row of s is (servosim_feature_info), copied.
struct Row {
  std::string name;
  double period = 0.0;
  int32_t kind = SERVOSIM_FEATURE_GENERIC;
  int32_t point = 0;
  int32_t units = SERVOSIM_IMAGE_NORMALIZED;
  int32_t line = 0;
};

// One measure().
struct Measurement {
  servosim_status status = SERVOSIM_ERROR;
  std::string error;  // last_error when status != OK
  Eigen::VectorXd s;
  Eigen::MatrixXd L_hat, L_true;  // L_true: when asked for
  bool has_L_true = false;        // the plugin declared it gave L_true
  std::vector<uint8_t> valid;

  bool ok() const { return status == SERVOSIM_OK; }
  bool all_valid() const {
    for (uint8_t v : valid)
      if (v != 1) return false;
    return true;
  }
};

namespace detail {

inline CreateResult create(const servosim_plugin& plugin, const FakeHost& host, const Params& params, void** self,
                           const std::string& name, uint64_t seed) {
  std::vector<servosim_param> raw;
  for (const auto& [key, value] : params)
    raw.push_back(servosim_param{static_cast<uint32_t>(sizeof(servosim_param)), key.c_str(), value.c_str(), 1});
  servosim_create_info info{};
  info.struct_size = sizeof info;
  info.host = host.table();
  info.instance_name = name.c_str();
  info.params = raw.empty() ? nullptr : raw.data();
  info.param_count = static_cast<int32_t>(raw.size());
  info.seed = seed;
  info.frame = host.own_frame.c_str();
  char error[1024] = "";
  CreateResult r;
  r.status = plugin.create(&info, self, error, sizeof error);
  r.error = error;
  return r;
}

}  // namespace detail

// Parameters the way the host gives them: every declared one, the defaults
// filled in where `params` does not name it (the host does this before
// create(); a plugin's SDK accepts either).
inline Params with_defaults(const servosim_plugin& plugin, Params params) {
  for (int32_t i = 0; i < plugin.param_count; ++i) {
    const servosim_param_spec& spec = *SERVOSIM_ELEMENT(servosim_param_spec, plugin.params, i);
    bool given = false;
    for (const auto& p : params) given = given || p.first == spec.name;
    if (!given && spec.default_value) params.emplace_back(spec.name, spec.default_value);
  }
  return params;
}

// One sensor instance over a FakeHost; destroyed with the object.
class SensorUnderTest {
 public:
  // Throws std::runtime_error with the plugin's message if create() refuses.
  SensorUnderTest(const servosim_plugin& plugin, const FakeHost& host, const Params& params,
                  const std::string& name = "sensor", uint64_t seed = 0)
      : plugin_(plugin), host_(host) {
    if (plugin.kind != SERVOSIM_KIND_SENSOR) throw std::runtime_error("testkit: not a sensor plugin");
    const CreateResult r = detail::create(plugin, host, params, &self_, name, seed);
    if (r.status != SERVOSIM_OK) throw std::runtime_error("testkit: create failed: " + r.error);
  }
  ~SensorUnderTest() {
    if (self_) plugin_.destroy(self_);
  }
  SensorUnderTest(const SensorUnderTest&) = delete;
  SensorUnderTest& operator=(const SensorUnderTest&) = delete;

  // create() alone: the status and message of a refusal (an accepted instance is destroyed at once).
  static CreateResult try_create(const servosim_plugin& plugin, const FakeHost& host, const Params& params) {
    void* self = nullptr;
    CreateResult r = detail::create(plugin, host, params, &self, "sensor", 0);
    if (self) plugin.destroy(self);
    return r;
  }

  const servosim_plugin& plugin() const { return plugin_; }
  void* self() const { return self_; }
  int dimension() const { return plugin_.sensor->dimension(self_); }

  // Every row's declaration; throws std::runtime_error if feature_info() fails.
  std::vector<Row> rows() const {
    std::vector<Row> out;
    for (int r = 0; r < dimension(); ++r) {
      servosim_feature_info info{};
      info.struct_size = sizeof info;
      const servosim_status st = plugin_.sensor->feature_info(self_, r, &info);
      if (st != SERVOSIM_OK) throw std::runtime_error("testkit: feature_info(" + std::to_string(r) + ") failed: " + error());
      out.push_back(Row{info.name ? info.name : "(null)", info.period, info.kind, info.point, info.units, info.line});
    }
    return out;
  }
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const Row& r : rows()) out.push_back(r.name);
    return out;
  }
  std::vector<double> periods() const {
    std::vector<double> out;
    for (const Row& r : rows()) out.push_back(r.period);
    return out;
  }

  // measure() into fresh buffers pre-filled with garbage (1e300, valid = 7),
  // so that an entry nobody writes (neither the plugin nor its SDK) shows up.
  // The request carries the host's time and `iteration`.
  Measurement measure(int32_t at = SERVOSIM_AT_CURRENT, bool for_s_star = false, bool want_L_true = true,
                      int64_t iteration = -1) const {
    const int k = dimension();
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>;
    Eigen::VectorXd s = Eigen::VectorXd::Constant(k, 1e300);
    RowMajor L_hat = RowMajor::Constant(k, 6, 1e300), L_true = RowMajor::Constant(k, 6, 1e300);
    Measurement m;
    m.valid.assign(static_cast<std::size_t>(k), 7);
    servosim_sensor_output out{};
    out.struct_size = sizeof out;
    out.k = k;
    out.s = s.data();
    out.L_hat = L_hat.data();
    out.L_true = want_L_true ? L_true.data() : nullptr;
    out.valid = m.valid.data();
    servosim_measure_request request{};
    request.struct_size = sizeof request;
    request.at = at;
    request.purpose = for_s_star ? SERVOSIM_FOR_S_STAR : SERVOSIM_FOR_S;
    request.iteration = iteration;
    request.time = host_.time;
    m.status = plugin_.sensor->measure(self_, &request, &out);
    if (m.status != SERVOSIM_OK) m.error = error();
    m.s = s;
    m.L_hat = L_hat;
    m.has_L_true = out.has_L_true != 0;
    if (want_L_true) m.L_true = L_true;
    return m;
  }

  std::string error() const {
    const char* e = plugin_.last_error(self_);
    return e ? e : "";
  }

 private:
  const servosim_plugin& plugin_;
  const FakeHost& host_;
  void* self_ = nullptr;
};

// Central differences of s under motions of `frame` (default: the host's
// own frame) along each twist generator, wMf <- wMf exp(+-h xi_j), angle
// rows wrapped by their periods: the numerical twin of L. The frame is put
// back afterwards. Throws std::runtime_error when a perturbed measure fails.
inline Eigen::MatrixXd finite_difference_L(const SensorUnderTest& sensor, FakeHost& host, double h = 1e-6,
                                           const std::string& frame = {}) {
  const std::string f = frame.empty() ? host.own_frame : frame;
  const Pose wMf = host.current.at(f);
  const auto s_at = [&](const Vector6& xi) {
    host.current[f] = wMf * se3_exp(xi);
    const Measurement m = sensor.measure(SERVOSIM_AT_CURRENT, false, false);
    host.current[f] = wMf;
    if (!m.ok()) throw std::runtime_error("testkit: measure failed at a perturbed pose: " + m.error);
    return m.s;
  };
  return jacobian::central_differences(s_at, sensor.dimension(), sensor.periods(), h);
}

// L_hat and L_true at the host's configuration against finite_difference_L.
struct JacobianCheck {
  Measurement measured;
  Eigen::MatrixXd numeric;
  jacobian::Comparison L_hat, L_true;  // L_true: rows empty when the plugin gives none

  // The worst rows, for a failure message.
  std::string report() const {
    std::ostringstream os;
    const auto show = [&](const char* name, const jacobian::Comparison& c) {
      if (c.rows.empty()) {
        os << name << ": not given\n";
        return;
      }
      const jacobian::RowError& w = c.worst();
      os << name << ": worst row " << w.row << ", column " << jacobian::twist_name(w.column) << ": analytic "
         << w.analytic << ", finite differences " << w.numeric << " (relative error " << w.error << ")\n";
    };
    show("L_hat", L_hat);
    show("L_true", L_true);
    os << "L_hat:\n" << measured.L_hat << "\nfinite differences:\n" << numeric << "\n";
    return os.str();
  }
};

inline JacobianCheck check_jacobian(const SensorUnderTest& sensor, FakeHost& host, double h = 1e-6,
                                    double floor = 1e-6) {
  JacobianCheck c;
  c.measured = sensor.measure();
  if (!c.measured.ok()) throw std::runtime_error("testkit: measure failed: " + c.measured.error);
  c.numeric = finite_difference_L(sensor, host, h);
  c.L_hat = jacobian::compare(c.measured.L_hat, c.numeric, floor);
  if (c.measured.has_L_true) c.L_true = jacobian::compare(c.measured.L_true, c.numeric, floor);
  return c;
}

// What a controller call carries besides s, s*, L-hat, L-hat* and lambda, as
// the host fills it.
struct ControllerCall {
  double dt = 0.04;
  double time = 0.0;
  int64_t iteration = 0;
  Vector6 v_applied = Vector6::Zero();  // the twist applied over the previous period
  Eigen::VectorXd s2;                   // secondary features (k2), may be empty
  Eigen::MatrixXd L2;                   // k2 x 6
  std::optional<servosim_gain> gain;    // the scene's gain law (none: the input has no law, only lambda)

  // The plant (ABI 2.2). SERVOSIM_PLANT_FREE_CAMERA: the fields below are not
  // read, the input is the host's for the free-flying camera (n = 6, J = I6,
  // J_s = L-hat, J_s_star = L-hat*, J2 = L2, q_dot_applied = v_applied, no q
  // nor limits). SERVOSIM_PLANT_ARM: an arm of n joints, J required; an empty
  // field takes the value given after it.
  int32_t plant = SERVOSIM_PLANT_FREE_CAMERA;
  int n = 0;                      // 0: the columns of J (else it must be them)
  Eigen::MatrixXd J;              // 6 x n: the control frame's twist per unit q_dot
  Eigen::MatrixXd J_s, J_s_star;  // k x n: L-hat J, L-hat* J (eye-in-hand at the control frame [6.5])
  Eigen::MatrixXd J2;             // k2 x n: L2 J
  Eigen::VectorXd q;              // n: zero
  Eigen::VectorXd q_dot_applied;  // n: zero (the first iteration)
  Eigen::VectorXd q_min, q_max;   // n: -inf, +inf (continuous joints)
};

// One controller instance over a FakeHost.
class ControllerUnderTest {
 public:
  ControllerUnderTest(const servosim_plugin& plugin, const FakeHost& host, const Params& params)
      : plugin_(plugin) {
    if (plugin.kind != SERVOSIM_KIND_CONTROLLER) throw std::runtime_error("testkit: not a controller plugin");
    const CreateResult r = detail::create(plugin, host, params, &self_, "controller", 0);
    if (r.status != SERVOSIM_OK) throw std::runtime_error("testkit: create failed: " + r.error);
  }
  ~ControllerUnderTest() {
    if (self_) plugin_.destroy(self_);
  }
  ControllerUnderTest(const ControllerUnderTest&) = delete;
  ControllerUnderTest& operator=(const ControllerUnderTest&) = delete;

  struct Result {
    servosim_status status = SERVOSIM_ERROR;
    std::string error;
    Vector6 v = Vector6::Zero();
    Eigen::MatrixXd D;  // 6 x k when the controller gave it, else empty
    int rank = -1;                                        // -1: not reported
    double cond = std::numeric_limits<double>::quiet_NaN();  // NaN: not reported
    double lambda = std::numeric_limits<double>::quiet_NaN();  // the gain it applied; NaN: not reported
    bool has_q_dot = false;  // the controller commanded joint velocities (then v is not the host's)
    Eigen::VectorXd q_dot;   // n when has_q_dot, else empty
  };

  using Call = ControllerCall;

  // compute() on e = s - s* with L_hat (k x 6) and L_star, gain lambda, the
  // plant and the rest as `call` says. The output's q_dot buffer (n) is
  // always given, as the host gives it.
  Result compute(const Eigen::VectorXd& s, const Eigen::VectorXd& s_star, const Eigen::MatrixXd& L_hat,
                 const Eigen::MatrixXd& L_star, double lambda, const ControllerCall& call = {}) const {
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>;
    const int k = static_cast<int>(s.size());
    const Eigen::VectorXd e = s - s_star;
    // Checked before the k x 6 copies (a debug Eigen asserts on a wrong size).
    if (L_hat.cols() != 6 || L_star.cols() != 6 || L_hat.rows() != k || L_star.rows() != k)
      throw std::runtime_error("testkit: L_hat and L_star need one row per feature and 6 columns");
    if (call.L2.size() != 0 && call.L2.cols() != 6) throw std::runtime_error("testkit: L2 needs 6 columns");
    const RowMajor L = L_hat, Ls = L_star;
    const RowMajor L2 = call.L2.size() == 0 ? RowMajor(0, 6) : RowMajor(call.L2);
    const std::vector<uint8_t> valid(static_cast<std::size_t>(k), 1);
    if (L2.rows() != call.s2.size()) throw std::runtime_error("testkit: L2 needs one row per secondary feature");
    servosim_controller_input in{};
    in.struct_size = sizeof in;
    in.k = k;
    in.s = s.data();
    in.s_star = s_star.data();
    in.e = e.data();
    in.L_hat = L.data();
    in.L_star = Ls.data();
    in.valid = valid.data();
    in.k2 = static_cast<int32_t>(call.s2.size());
    in.s2 = call.s2.data();
    in.L2 = L2.data();
    in.lambda = lambda;
    in.time = call.time;
    in.dt = call.dt;
    in.iteration = call.iteration;
    in.v_applied = call.v_applied.data();
    servosim_gain gain{};
    if (call.gain) {
      gain = *call.gain;
      gain.struct_size = sizeof gain;
      in.gain = &gain;
    }
    const JointSpace joints(call, L_hat, L_star, L2);
    in.plant = call.plant;
    in.n = joints.n;
    if (call.plant == SERVOSIM_PLANT_ARM) {
      in.J_s = joints.J_s.data();
      in.J_s_star = joints.J_s_star.data();
      in.J = joints.J.data();
      in.q = joints.q.data();
      in.q_dot_applied = joints.q_dot_applied.data();
      in.q_min = joints.q_min.data();
      in.q_max = joints.q_max.data();
      in.J2 = joints.J2.data();
    } else {
      in.J_s = in.L_hat;
      in.J_s_star = in.L_star;
      in.J = joints.J.data();
      in.q_dot_applied = in.v_applied;
      in.J2 = in.L2;
    }
    Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor> D(6, k);
    Eigen::VectorXd q_dot = Eigen::VectorXd::Zero(joints.n);
    servosim_controller_output out{};
    out.struct_size = sizeof out;
    out.D = D.data();
    out.rank = -1;
    out.cond = std::numeric_limits<double>::quiet_NaN();
    out.lambda = std::numeric_limits<double>::quiet_NaN();
    out.q_dot = q_dot.data();
    Result r;
    r.status = plugin_.controller->compute(self_, &in, &out);
    if (r.status != SERVOSIM_OK) {
      const char* m = plugin_.last_error(self_);
      r.error = m ? m : "";
    }
    r.v = Eigen::Map<const Vector6>(out.v);
    if (out.has_D) r.D = D;
    r.rank = out.rank;
    r.cond = out.cond;
    r.lambda = out.lambda;
    r.has_q_dot = out.has_q_dot != 0;
    if (r.has_q_dot) r.q_dot = q_dot;
    return r;
  }

 private:
  using RowMajorX = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  // The joint-space inputs in the ABI's row-major layout, the empty ones
  // filled in as ControllerCall says (the free camera: n = 6, J = I6).
  struct JointSpace {
    int n = 6;
    RowMajorX J = RowMajorX::Identity(6, 6), J_s, J_s_star, J2;
    Eigen::VectorXd q, q_dot_applied, q_min, q_max;

    JointSpace(const ControllerCall& call, const Eigen::MatrixXd& L_hat, const Eigen::MatrixXd& L_star,
               const Eigen::MatrixXd& L2) {
      if (call.plant != SERVOSIM_PLANT_ARM) return;
      n = static_cast<int>(call.J.cols());
      if (call.J.rows() != 6 || n < 1 || (call.n != 0 && call.n != n))
        throw std::runtime_error("testkit: an arm needs J with 6 rows and n >= 1 columns (n = 0 or its columns)");
      const auto given = [&](const Eigen::MatrixXd& M, const Eigen::MatrixXd& fallback, const char* name) {
        if (M.size() == 0) return RowMajorX(fallback * call.J);
        if (M.rows() != fallback.rows() || M.cols() != n)
          throw std::runtime_error(std::string("testkit: ") + name + " needs " + std::to_string(fallback.rows()) +
                                   " x " + std::to_string(n) + " (one row per feature, one column per joint)");
        return RowMajorX(M);
      };
      const auto per_joint = [&](const Eigen::VectorXd& x, double fallback, const char* name) {
        if (x.size() == 0) return Eigen::VectorXd(Eigen::VectorXd::Constant(n, fallback));
        if (x.size() != n) throw std::runtime_error(std::string("testkit: ") + name + " needs one value per joint");
        return x;
      };
      J = call.J;
      J_s = given(call.J_s, L_hat, "J_s");
      J_s_star = given(call.J_s_star, L_star, "J_s_star");
      J2 = given(call.J2, L2, "J2");
      q = per_joint(call.q, 0.0, "q");
      q_dot_applied = per_joint(call.q_dot_applied, 0.0, "q_dot_applied");
      q_min = per_joint(call.q_min, -std::numeric_limits<double>::infinity(), "q_min");
      q_max = per_joint(call.q_max, std::numeric_limits<double>::infinity(), "q_max");
    }
  };

  const servosim_plugin& plugin_;
  void* self_ = nullptr;
};

}  // namespace servosim::testkit
