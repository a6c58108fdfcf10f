#include "servosim/host/simulation.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "servosim/math/linalg.hpp"
#include "servosim/math/se3.hpp"
#include "servosim/math/theta_u.hpp"
#include "servosim/math/twist_transform.hpp"
#include "servosim/output/log_columns.hpp"
#include "servosim/world/world.hpp"

namespace servosim::host {

namespace {

using RowMajorL = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>;
using RowMajorC = Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor>;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Relative singular-value threshold below which the stacked L-hat is rank
// deficient: the task is singular (e.g. three aligned points).
constexpr double kSingularTolerance = 1e-8;
// Below this ratio lambda_min / lambda_max of L^T L the eigenvalues are too
// inaccurate (absolute error ~ eps lambda_max) and the SVD is computed.
constexpr double kSvdFallbackRatio = 1e-10;
// A local minimum [6.80], [6.85]: the commanded twist vanishes relative to the
// error, |v| < kKernelRatio * lambda * |e|, for kKernelStreak iterations.
constexpr double kKernelRatio = 1e-6;
constexpr int kKernelStreak = 5;

// A plugin instance, destroyed with its owner.
struct Instance {
  const servosim_plugin* plugin = nullptr;
  void* self = nullptr;
  std::string name;

  Instance() = default;
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;
  Instance(Instance&& o) noexcept : plugin(o.plugin), self(o.self), name(std::move(o.name)) { o.self = nullptr; }
  ~Instance() {
    if (self != nullptr) plugin->destroy(self);
  }
  std::string last_error() const {
    const char* m = plugin->last_error != nullptr ? plugin->last_error(self) : nullptr;
    return (m != nullptr && *m != '\0') ? m : "(the plugin gave no message)";
  }
};

// The services as one plugin instance sees them: its own table, whose
// context knows the instance's frame (NULL frame/camera names mean it).
struct InstanceHost {
  servosim_host table{};
  Simulation::Impl* impl = nullptr;
  int frame = -1;
  std::string camera;
};

struct SensorSlot {
  const scene::Sensor* spec = nullptr;
  std::unique_ptr<InstanceHost> host;  // stable address: the plugin keeps a pointer
  Instance instance;
  int k = 0;
  int frame = -1;
  std::vector<std::string> names;
  std::vector<double> period;
  VectorX s, s_star;
  RowMajorL L_hat, L_true, L_star;
  std::vector<uint8_t> valid;
};

// Wraps an angle difference into (-period/2, period/2].
double wrap(double d, double period) {
  if (period <= 0.0) return d;
  d = std::fmod(d, period);
  if (d > 0.5 * period) d -= period;
  if (d <= -0.5 * period) d += period;
  return d;
}

void to_3x4(const Pose& M, double out[12]) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out[4 * r + c] = M.linear()(r, c);
    out[4 * r + 3] = M.translation()(r);
  }
}

}  // namespace

struct Simulation::Impl {
  scene::Scene scene;
  world::World world;
  std::vector<SensorSlot> sensors;
  std::unique_ptr<InstanceHost> controller_host;
  Instance controller;
  int control_frame = -1;  // the free-flying camera the controller moves

  int k = 0, k2 = 0;
  VectorX s, s_star, e, s2;
  RowMajorL L_hat, L_star, L_true, L2;
  std::vector<uint8_t> valid;
  bool have_true = true;  // every sensor gives L_true: stability diagnostics possible
  RowMajorC C;
  Eigen::SelfAdjointEigenSolver<Matrix6> eig_LtL;
  Vector6 v = Vector6::Zero();
  Vector6 v_applied = Vector6::Zero();
  long iteration = 0;
  int kernel_streak = 0;
  long converged_since = -1;  // first iteration of the current streak with |e| < stop.error_norm
  RunResult result;

  Impl(const scene::Scene& sc, const PluginResolver& resolve);
  std::unique_ptr<InstanceHost> make_host(int frame, const std::string& camera);
  void create_sensors(const PluginResolver& resolve);
  bool moves_with_control_frame(const std::string& camera) const;
  void create_controller(const PluginResolver& resolve);
  void learn_desired();
  void make_log();
  bool measure(int at);
  void stop(const std::string& reason, const std::string& message);
  bool step();
  double stability_min_eig();
  void rank_and_condition(int& rank, double& cond);
};

// --- host services ------------------------------------------------------

namespace {

InstanceHost& host_of(void* context) { return *static_cast<InstanceHost*>(context); }

servosim_status frame_pose_service(void* ctx, const char* frame, int32_t at, double out[12]) {
  const InstanceHost& h = host_of(ctx);
  const world::World& world = h.impl->world;
  const int i = frame == nullptr ? h.frame : world.frame_index(frame);
  if (i < 0) return SERVOSIM_BAD_PARAMETER;
  to_3x4(at == SERVOSIM_AT_DESIRED ? world.wMf_desired(i) : world.wMf(i), out);
  return SERVOSIM_OK;
}

servosim_status target_geometry_service(void* ctx, const char* name, servosim_geometry* out) {
  if (name == nullptr) return SERVOSIM_BAD_PARAMETER;
  const scene::Target* t = host_of(ctx).impl->scene.find_target(name);
  if (t == nullptr) return SERVOSIM_BAD_PARAMETER;
  using Kind = scene::Target::Kind;
  out->kind = t->kind == Kind::Points     ? SERVOSIM_GEOMETRY_POINTS
              : t->kind == Kind::Segments ? SERVOSIM_GEOMETRY_SEGMENTS
              : t->kind == Kind::Polygon  ? SERVOSIM_GEOMETRY_POLYGON
                                          : SERVOSIM_GEOMETRY_SPHERE;
  const int n = static_cast<int>(t->points.size());
  out->count = t->kind == Kind::Segments ? n / 2 : n;
  out->xyz = t->points.empty() ? nullptr : t->points.front().data();  // Vector3 is 3 packed doubles
  out->radius = t->radius;
  out->body = t->body.c_str();
  return SERVOSIM_OK;
}

servosim_status camera_model_service(void* ctx, const char* name, int32_t truth, servosim_camera_model* out) {
  const InstanceHost& h = host_of(ctx);
  const scene::Camera* c = h.impl->scene.find_camera(name == nullptr ? h.camera : std::string(name));
  if (c == nullptr) return SERVOSIM_BAD_PARAMETER;
  const scene::CameraIntrinsics& K = truth != 0 ? c->intrinsics : c->model_intrinsics;
  *out = {K.fx, K.fy, K.cx, K.cy, K.width, K.height};
  return SERVOSIM_OK;
}

servosim_status cast_ray_service(void* ctx, const double o[3], const double d[3], double max_distance,
                                 double* out_distance, double out_normal[3]) {
  const auto hit =
      host_of(ctx).impl->world.cast_ray(Vector3(o[0], o[1], o[2]), Vector3(d[0], d[1], d[2]), max_distance);
  if (!hit) return SERVOSIM_FEATURE_LOST;
  *out_distance = hit->distance;
  if (out_normal != nullptr)
    for (int i = 0; i < 3; ++i) out_normal[i] = hit->normal(i);
  return SERVOSIM_OK;
}

}  // namespace

std::unique_ptr<InstanceHost> Simulation::Impl::make_host(int frame, const std::string& camera) {
  auto h = std::make_unique<InstanceHost>();
  h->impl = this;
  h->frame = frame;
  h->camera = camera;
  servosim_host& t = h->table;
  t.struct_size = sizeof(servosim_host);
  t.abi_version = SERVOSIM_ABI_VERSION;
  t.context = h.get();
  t.time = [](void* ctx) { return host_of(ctx).impl->world.time(); };
  t.log = [](void* ctx, int32_t level, const char* message) {
    if (level >= SERVOSIM_LOG_WARNING && message != nullptr) host_of(ctx).impl->result.messages.emplace_back(message);
  };
  t.frame_pose = frame_pose_service;
  t.target_geometry = target_geometry_service;
  t.camera_model = camera_model_service;
  t.cast_ray = cast_ray_service;
  return h;
}

// --- set-up ----------------------------------------------------------------

Simulation::Impl::Impl(const scene::Scene& sc, const PluginResolver& resolve) : scene(sc), world(scene) {
  if (scene.cameras.empty()) throw SetupError(scene.file + ": the scene has no camera to control");
  control_frame = world.frame_index(scene.cameras.front().name);
  create_sensors(resolve);
  create_controller(resolve);
  learn_desired();
  make_log();
}

// The camera is the controlled one, or carried by it (through mounts): its
// twist is the control frame's moved by a constant [6.6].
bool Simulation::Impl::moves_with_control_frame(const std::string& camera) const {
  std::string name = camera;
  for (std::size_t hops = 0; hops <= scene.cameras.size(); ++hops) {
    if (name == scene.cameras.front().name) return true;
    const scene::Camera* c = scene.find_camera(name);
    if (c == nullptr || c->mount.empty()) return false;
    name = c->mount;
  }
  return false;
}

void Simulation::Impl::create_sensors(const PluginResolver& resolve) {
  for (std::size_t i = 0; i < scene.sensors.size(); ++i) {
    const scene::Sensor& spec = scene.sensors[i];
    const std::string where = "sensors[" + std::to_string(i) + "] (" + spec.name + ")";
    const ResolvedPlugin rp = resolve(spec.plugin, SERVOSIM_KIND_SENSOR, spec.params, spec.plugin_mark, where);
    std::vector<servosim_param> params;
    for (const auto& [key, value] : rp.params) params.push_back({key.c_str(), value.c_str()});
    SensorSlot slot;
    slot.spec = &scene.sensors[i];
    slot.frame = world.frame_index(spec.camera);
    if (slot.frame < 0) throw SetupError(spec.mark.str() + ": " + where + ": unknown camera '" + spec.camera + "'");
    if (!moves_with_control_frame(spec.camera))
      throw SetupError(spec.mark.str() + ": " + where + ": camera '" + spec.camera +
                       "' does not move with the controlled camera '" + scene.cameras.front().name +
                       "' (a fixed, eye-to-hand camera [6.9]-[6.11] is not supported yet): put the sensor on '" +
                       scene.cameras.front().name + "' or on a camera mounted on it (mount: {body: " +
                       scene.cameras.front().name + ", ...})");
    slot.host = make_host(slot.frame, spec.camera);
    slot.instance.plugin = rp.descriptor;
    slot.instance.name = spec.name;
    char error[1024] = "";
    const servosim_status st = rp.descriptor->create(&slot.host->table, spec.name.c_str(), params.data(),
                                                     static_cast<int32_t>(params.size()), &slot.instance.self, error,
                                                     sizeof error);
    if (st != SERVOSIM_OK || slot.instance.self == nullptr) {
      slot.instance.self = nullptr;
      throw SetupError(spec.mark.str() + ": " + where + ": plugin '" + spec.plugin + "' refused the sensor: " +
                       (error[0] != '\0' ? error : "(no message)"));
    }
    const servosim_sensor_api& api = rp.descriptor->sensor;
    slot.k = api.dimension(slot.instance.self);
    if (slot.k <= 0) throw SetupError(spec.mark.str() + ": " + where + ": plugin '" + spec.plugin + "' has no features");
    for (int r = 0; r < slot.k; ++r) {
      const char* n = api.feature_name != nullptr ? api.feature_name(slot.instance.self, r) : nullptr;
      slot.names.push_back(spec.name + "_" + (n != nullptr ? std::string(n) : std::to_string(r)));
      slot.period.push_back(api.feature_period != nullptr ? api.feature_period(slot.instance.self, r) : 0.0);
    }
    slot.s = slot.s_star = VectorX::Zero(slot.k);
    slot.L_hat = slot.L_true = slot.L_star = RowMajorL::Zero(slot.k, 6);
    slot.valid.assign(slot.k, 1);
    (spec.role == scene::Sensor::Role::Primary ? k : k2) += slot.k;
    sensors.push_back(std::move(slot));
  }
  if (k == 0) throw SetupError(scene.file + ": no primary sensor: nothing to regulate");
  s = s_star = e = VectorX::Zero(k);
  s2 = VectorX::Zero(k2);
  L_hat = L_star = L_true = RowMajorL::Zero(k, 6);
  L2 = RowMajorL::Zero(k2, 6);
  valid.assign(k, 1);
  C = RowMajorC::Zero(6, k);
}

void Simulation::Impl::create_controller(const PluginResolver& resolve) {
  const scene::Controller& spec = scene.controller;
  const ResolvedPlugin rp = resolve(spec.plugin, SERVOSIM_KIND_CONTROLLER, spec.params, spec.plugin_mark, "controller");
  std::vector<servosim_param> params;
  for (const auto& [key, value] : rp.params) params.push_back({key.c_str(), value.c_str()});
  controller.plugin = rp.descriptor;
  controller.name = spec.plugin;
  controller_host = make_host(control_frame, scene.cameras.front().name);
  char error[1024] = "";
  const servosim_status st = rp.descriptor->create(&controller_host->table, "controller", params.data(),
                                                   static_cast<int32_t>(params.size()), &controller.self, error,
                                                   sizeof error);
  if (st != SERVOSIM_OK || controller.self == nullptr) {
    controller.self = nullptr;
    throw SetupError(spec.mark.str() + ": controller: plugin '" + spec.plugin +
                     "' refused the scene: " + (error[0] != '\0' ? error : "(no message)"));
  }
}

// s* and L at s*, per sensor: computed from the desired pose, or learned by
// placing the camera there and measuring exactly as during the run [6.3.1].
void Simulation::Impl::learn_desired() {
  const Pose wMc_initial = world.wMf(control_frame);
  for (auto& slot : sensors) {
    const bool learned = slot.spec->desired == scene::Sensor::Desired::Learned;
    if (learned) world.set_camera_pose(control_frame, world.wMf_desired(control_frame));
    servosim_sensor_output out{slot.k, slot.s_star.data(), slot.L_star.data(), nullptr, slot.valid.data()};
    const servosim_status st =
        slot.instance.plugin->sensor.measure(slot.instance.self, learned ? SERVOSIM_AT_CURRENT : SERVOSIM_AT_DESIRED, &out);
    if (learned) world.set_camera_pose(control_frame, wMc_initial);
    if (st != SERVOSIM_OK)
      throw SetupError(slot.spec->mark.str() + ": sensor '" + slot.spec->name +
                       "' cannot measure its desired features: " + slot.instance.last_error());
    for (int r = 0; r < slot.k; ++r)
      if (!slot.valid[r])
        throw SetupError(slot.spec->mark.str() + ": sensor '" + slot.spec->name + "': feature " + slot.names[r] +
                         " is not visible at the desired pose");
    if (!slot.s_star.allFinite() || !slot.L_star.allFinite())
      throw SetupError("sensor '" + slot.spec->name + "' returned non-finite desired features");
  }
}

void Simulation::Impl::make_log() {
  std::vector<std::string> primary, secondary;
  for (const auto& slot : sensors)
    (slot.spec->role == scene::Sensor::Role::Primary ? primary : secondary)
        .insert((slot.spec->role == scene::Sensor::Role::Primary ? primary : secondary).end(), slot.names.begin(),
                slot.names.end());
  result.log = output::RunLog(output::standard_columns(primary));
  for (const auto& n : secondary) result.log.add_column("s2_" + n);

  // Image points for the plot: feature pairs named <prefix>x<N> / <prefix>y<N>.
  for (const auto& n : primary) {
    const auto p = n.rfind("_x");
    if (p == std::string::npos) continue;
    const std::string partner = n.substr(0, p) + "_y" + n.substr(p + 2);
    if (std::find(primary.begin(), primary.end(), partner) != primary.end())
      result.image_point_features.emplace_back(n, partner);
  }
  result.log.reserve(static_cast<std::size_t>(std::min<long>(scene.stop.max_iterations, 1000000)) + 1);
  result.summary.scene = scene.name;
  result.summary.seed = scene.seed;
  result.summary.controller = scene.controller.plugin;
  for (const auto& slot : sensors) result.summary.sensors.push_back(slot.spec->plugin);
}

// --- the loop ------------------------------------------------------------

bool Simulation::Impl::measure(int at) {
  int row = 0, row2 = 0;
  have_true = true;
  const Pose& wMc = world.wMf(control_frame);
  for (auto& slot : sensors) {
    servosim_sensor_output out{slot.k, slot.s.data(), slot.L_hat.data(), slot.L_true.data(), slot.valid.data()};
    slot.L_true(0, 0) = kNaN;  // stays NaN if the plugin gives no exact matrix
    const servosim_status st = slot.instance.plugin->sensor.measure(slot.instance.self, at, &out);
    if (st == SERVOSIM_FEATURE_LOST) {
      stop("feature_lost", "sensor '" + slot.spec->name + "': " + slot.instance.last_error());
      return false;
    }
    if (st != SERVOSIM_OK) {
      stop("plugin_error", "sensor '" + slot.spec->name + "': " + slot.instance.last_error());
      return false;
    }
    for (int r = 0; r < slot.k; ++r) {
      if (!slot.valid[r]) {
        stop("feature_lost", "sensor '" + slot.spec->name + "': feature " + slot.names[r] + " is no longer measured");
        return false;
      }
    }
    if (!slot.s.allFinite() || !slot.L_hat.allFinite()) {
      stop("plugin_error", "sensor '" + slot.spec->name + "' returned a non-finite value in s or L_hat");
      return false;
    }
    have_true = have_true && slot.L_true.allFinite();
    // Into the control frame [6.6]: L_c = L_s sVc.
    Matrix6 sVc = Matrix6::Identity();
    if (slot.frame != control_frame) sVc = twist_transform(inverse(world.wMf(slot.frame)) * wMc);
    if (slot.spec->role == scene::Sensor::Role::Primary) {
      s.segment(row, slot.k) = slot.s;
      s_star.segment(row, slot.k) = slot.s_star;
      L_hat.middleRows(row, slot.k).noalias() = slot.L_hat * sVc;
      L_star.middleRows(row, slot.k).noalias() = slot.L_star * sVc;
      if (have_true) L_true.middleRows(row, slot.k).noalias() = slot.L_true * sVc;
      for (int r = 0; r < slot.k; ++r) e(row + r) = wrap(slot.s(r) - slot.s_star(r), slot.period[r]);
      row += slot.k;
    } else {
      s2.segment(row2, slot.k) = slot.s;
      L2.middleRows(row2, slot.k).noalias() = slot.L_hat * sVc;
      row2 += slot.k;
    }
  }
  return true;
}

// Rank and 2-norm condition number of L_hat. The singular values are the
// square roots of the eigenvalues of L^T L (a 6x6 symmetric problem, ~4x
// cheaper than the SVD of L); that loses accuracy for sigma_min below
// ~1e-5 sigma_max, so there the SVD decides.
void Simulation::Impl::rank_and_condition(int& rank, double& cond) {
  const Matrix6 LtL = L_hat.transpose() * L_hat;
  eig_LtL.compute(LtL, Eigen::EigenvaluesOnly);
  const auto& lambda = eig_LtL.eigenvalues();  // ascending
  const int n = std::min(k, 6);
  const double lmin = lambda(6 - n), lmax = lambda(5);
  if (lmax > 0.0 && lmin > kSvdFallbackRatio * lmax) {
    rank = n;  // the min(k, 6) nonzero eigenvalues are lambda(6 - n) .. lambda(5)
    cond = std::sqrt(lmax / lmin);
    return;
  }
  rank = servosim::rank(L_hat, kSingularTolerance);  // the rare, near-singular case: SVD
  cond = condition_number(L_hat);
}

double Simulation::Impl::stability_min_eig() {
  // The law as applied is v = -lambda D (s - s*), D = the controller's C. Then
  // ds/dt = -lambda L_s D (s - s*): the error decreases when the product is
  // positive definite, judged by the smallest eigenvalue of its symmetric
  // part. k >= 6: D L_s (6 x 6), [6.79] / [6.81] (for C = I, D = L-hat^-1 and
  // D L_s is similar to the L_s L-hat^-1 of [6.66]); k < 6: L_s D (k x k).
  if (!have_true) return kNaN;
  if (k >= 6) {
    const Matrix6 M = C * L_true;
    Eigen::SelfAdjointEigenSolver<Matrix6> eig(0.5 * (M + M.transpose()), Eigen::EigenvaluesOnly);
    return eig.eigenvalues()(0);
  }
  const MatrixX M = L_true * C;
  Eigen::SelfAdjointEigenSolver<MatrixX> eig(0.5 * (M + M.transpose()), Eigen::EigenvaluesOnly);
  return eig.eigenvalues()(0);
}

void Simulation::Impl::stop(const std::string& reason, const std::string& message) {
  auto& sum = result.summary;
  result.finished = true;
  sum.reason = reason;
  sum.converged = reason == "converged";
  sum.message = message;
  sum.iterations = iteration;
  sum.time_s = world.time();
  const Pose& wMc = world.wMf(control_frame);
  const Pose& wMc_star = world.wMf_desired(control_frame);
  sum.final_translation_error_m = (wMc.translation() - wMc_star.translation()).norm();
  sum.final_rotation_error_deg =
      theta_u_from_rotation(wMc_star.linear().transpose() * wMc.linear()).norm() * 180.0 / M_PI;
}

bool Simulation::Impl::step() {
  if (result.finished) return false;
  const double dt = scene.timing.control_period;
  if (!measure(SERVOSIM_AT_CURRENT)) return false;
  const double error_norm = e.norm();
  result.summary.final_error_norm = error_norm;
  const double lambda = scene.controller.gain.at(error_norm);

  servosim_controller_input in{};
  in.k = k;
  in.s = s.data();
  in.s_star = s_star.data();
  in.e = e.data();
  in.L_hat = L_hat.data();
  in.L_star = L_star.data();
  in.valid = valid.data();
  in.k2 = k2;
  in.s2 = s2.data();
  in.L2 = L2.data();
  in.lambda = lambda;
  in.time = world.time();
  in.dt = dt;
  in.iteration = iteration;
  in.v_applied = v_applied.data();
  servosim_controller_output out{};
  out.C = C.data();
  const servosim_status st = controller.plugin->controller.compute(controller.self, &in, &out);
  if (st != SERVOSIM_OK) {
    stop(st == SERVOSIM_SINGULAR ? "singular_task" : "plugin_error", "controller: " + controller.last_error());
    return false;
  }
  v = Eigen::Map<const Vector6>(out.v);
  if (!v.allFinite()) {
    stop("plugin_error", "controller '" + controller.name + "' returned a non-finite velocity");
    return false;
  }

  int rank = 0;
  double cond = 0.0;
  rank_and_condition(rank, cond);
  const double stability = out.has_C != 0 ? stability_min_eig() : kNaN;

  const Pose& wMc = world.wMf(control_frame);
  const Vector3 tu = theta_u_from_rotation(wMc.linear());
  double* row = result.log.append_row();
  int c = 0;
  row[c++] = static_cast<double>(iteration);
  row[c++] = world.time();
  row[c++] = error_norm;
  row[c++] = lambda;
  for (int i = 0; i < 6; ++i) row[c++] = v(i);
  for (int i = 0; i < 3; ++i) row[c++] = wMc.translation()(i);
  for (int i = 0; i < 3; ++i) row[c++] = tu(i);
  for (int i = 0; i < k; ++i) {  // s_<name>, sstar_<name>, e_<name> per component, as standard_columns()
    row[c++] = s(i);
    row[c++] = s_star(i);
    row[c++] = e(i);
  }
  row[c++] = rank;
  row[c++] = cond;
  row[c++] = stability;
  for (int i = 0; i < k2; ++i) row[c++] = s2(i);

  if (error_norm < scene.stop.error_norm) {
    if (scene.stop.at_convergence) {
      stop("converged", "");
      return false;
    }
    if (converged_since < 0) converged_since = iteration;
  } else {
    converged_since = -1;
  }
  if (rank < std::min(k, 6)) {
    std::ostringstream os;
    os << "L_hat has rank " << rank << " < " << std::min(k, 6) << " (condition number " << cond << ")";
    stop("singular_task", os.str());
    return false;
  }
  kernel_streak = v.norm() < kKernelRatio * lambda * error_norm ? kernel_streak + 1 : 0;
  if (kernel_streak >= kKernelStreak) {
    std::ostringstream os;
    os << "local minimum: |v| = " << v.norm() << " vanishes while |s - s*| = " << error_norm
       << " (s - s* in Ker C)";
    stop("local_minimum", os.str());
    return false;
  }

  // The free-flying camera: wMc <- wMc exp(v dt), in the camera's current frame.
  world.set_camera_pose(control_frame, wMc * se3_exp(v * dt));
  world.step(dt);
  v_applied = v;
  ++iteration;
  const bool out_of_iterations = iteration >= scene.stop.max_iterations;
  if (out_of_iterations || world.time() >= scene.stop.max_time) {
    const std::string limit = out_of_iterations ? std::to_string(scene.stop.max_iterations) + " iterations"
                                                : "the maximum time";
    if (converged_since >= 0) {  // at_convergence: false, and |e| stayed below the threshold
      std::ostringstream os;
      os << "ran for " << limit << "; |s - s*| < " << scene.stop.error_norm << " since iteration " << converged_since;
      stop("converged", os.str());
    } else {
      stop(out_of_iterations ? "max_iterations" : "max_time", "no convergence within " + limit);
    }
    return false;
  }
  return true;
}

// --- public face ---------------------------------------------------------

Simulation::Simulation(const scene::Scene& scene, const PluginResolver& resolve)
    : impl_(std::make_unique<Impl>(scene, resolve)) {}
Simulation::~Simulation() = default;

bool Simulation::step() { return impl_->step(); }

const RunResult& Simulation::run(const std::function<void(const RunResult&)>& progress) {
  auto last = std::chrono::steady_clock::now();
  while (impl_->step()) {
    if (progress && (impl_->iteration & 63) == 0) {
      const auto now = std::chrono::steady_clock::now();
      if (now - last > std::chrono::milliseconds(200)) {
        progress(impl_->result);
        last = now;
      }
    }
  }
  return impl_->result;
}

const RunResult& Simulation::result() const { return impl_->result; }
const VectorX& Simulation::s() const { return impl_->s; }
const VectorX& Simulation::s_star() const { return impl_->s_star; }
const Pose& Simulation::wMc() const { return impl_->world.wMf(impl_->control_frame); }
const scene::Scene& Simulation::scene() const { return impl_->scene; }

}  // namespace servosim::host
