#include "servosim/host/sweep.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <thread>

#include <Eigen/Geometry>

#include "servosim/host/simulation.hpp"
#include "servosim/math/theta_u.hpp"
#include "servosim/output/log_columns.hpp"
#include "servosim/scene/scene_error.hpp"
#include "servosim/scene/scene_loader.hpp"

namespace servosim::host {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// splitmix64: the sample's random stream, from the sweep's seed and the draw.
struct SplitMix {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
};

double draw(const scene::Varied& v, SplitMix& rng) { return v.low + (v.high - v.low) * rng.uniform(); }

// The grid axes of the sweep, in results.csv's order.
std::vector<const scene::Varied*> grid_axes(const scene::Sweep& sw) {
  std::vector<const scene::Varied*> axes;
  const auto add = [&](const scene::Varied* v) {
    if (v != nullptr && v->grid()) axes.push_back(v);
  };
  if (sw.initial_pose.given) {
    add(&sw.initial_pose.angle_deg);
    for (const auto& t : sw.initial_pose.translation) add(&t);
  }
  add(sw.gain ? &*sw.gain : nullptr);
  add(sw.focal_scale ? &*sw.focal_scale : nullptr);
  add(sw.principal_offset_px ? &*sw.principal_offset_px : nullptr);
  return axes;
}

// A value of the sample: its grid value, a draw, or the fixed value.
double value_of(const scene::Varied& v, const std::vector<const scene::Varied*>& axes,
                const std::vector<std::size_t>& grid_index, SplitMix& rng) {
  for (std::size_t a = 0; a < axes.size(); ++a)
    if (axes[a] == &v) return v.values[grid_index[a]];
  return v.random() ? draw(v, rng) : v.low;
}

}  // namespace

SweepRunner::SweepRunner(scene::Sweep sweep, const std::vector<std::string>& plugin_dirs) : sweep_(std::move(sweep)) {
  for (std::size_t i = 0; i < sweep_.scenes.size(); ++i) {
    scene::Scene scene = scene::load_scene(sweep_.scenes[i]);
    const scene::Camera& c = scene.cameras.front();
    if (sweep_.initial_pose.given && (!c.robot.empty() || c.eye_to_hand || !c.mount.empty()))
      throw scene::SceneError(sweep_.initial_pose.mark, "initial_pose",
                              "scene '" + scene.name + "' (" + sweep_.scenes[i] + "): its controlled camera '" + c.name +
                                  "' is not free-flying (" +
                                  (!c.robot.empty() ? "it rides robot '" + c.robot + "'" : std::string("it is fixed")) +
                                  "); a sweep varies the initial pose of a free camera only");
    // about: target: the first target's body origin in the desired camera frame.
    Vector3 centre = Vector3::Zero();
    if (sweep_.initial_pose.about_target) {
      const scene::Body* body = scene.targets.empty() ? nullptr : scene.find_body(scene.targets.front().body);
      if (body == nullptr)
        throw scene::SceneError(sweep_.initial_pose.mark, "initial_pose.about",
                                "scene '" + scene.name + "' (" + sweep_.scenes[i] +
                                    ") has no target on a body to turn about (about: target)");
      centre = (c.wMc_desired.inverse() * body->wMb).translation();
    }
    rotation_centre_.push_back(centre);
    models_.push_back(make_model(std::move(scene), plugin_dirs));
  }
  const auto& ip = sweep_.initial_pose;
  if (ip.given) {
    columns_.push_back("angle_deg");
    if (ip.random_axis) columns_.insert(columns_.end(), {"axis_x", "axis_y", "axis_z"});
    columns_.insert(columns_.end(), {"tx", "ty", "tz"});
  }
  if (sweep_.gain) columns_.push_back("gain");
  if (sweep_.focal_scale) columns_.push_back("focal_scale");
  if (sweep_.principal_offset_px) columns_.push_back("principal_offset_px");
}

SweepRunner::~SweepRunner() = default;

std::size_t SweepRunner::draws_per_scene() const {
  std::size_t n = static_cast<std::size_t>(sweep_.samples);
  for (const scene::Varied* a : grid_axes(sweep_)) n *= a->values.size();
  return n;
}

std::size_t SweepRunner::size() const { return sweep_.scenes.size() * draws_per_scene(); }

SweepSample SweepRunner::sample(std::size_t index) const {
  if (index >= size())
    throw std::out_of_range("sweep sample " + std::to_string(index) + " of " + std::to_string(size()));
  SweepSample s;
  s.index = index;
  s.scene = index / draws_per_scene();
  s.draw = index % draws_per_scene();
  // The grid point (the last axis fastest), then the random draw.
  const auto axes = grid_axes(sweep_);
  std::vector<std::size_t> grid_index(axes.size());
  std::size_t point = s.draw / static_cast<std::size_t>(sweep_.samples);
  for (std::size_t a = axes.size(); a-- > 0;) {
    grid_index[a] = point % axes[a]->values.size();
    point /= axes[a]->values.size();
  }
  // The random stream of this draw, the same on every scene: the draws in a fixed order.
  SplitMix rng{sweep_.seed * 0x100000001b3ull ^ (0x5851f42d4c957f2dull + s.draw)};
  rng.next();
  const auto& ip = sweep_.initial_pose;
  if (ip.given) {
    if (ip.random_axis) {  // uniform on the sphere
      const double z = 2.0 * rng.uniform() - 1.0, phi = 2.0 * kPi * rng.uniform();
      const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
      s.axis = Vector3(r * std::cos(phi), r * std::sin(phi), z);
    } else {
      s.axis = ip.axis;
    }
    s.angle_deg = value_of(ip.angle_deg, axes, grid_index, rng);
    for (int k = 0; k < 3; ++k) s.translation[k] = value_of(ip.translation[k], axes, grid_index, rng);
  }
  if (sweep_.gain) s.gain = value_of(*sweep_.gain, axes, grid_index, rng);
  if (sweep_.focal_scale) s.focal_scale = value_of(*sweep_.focal_scale, axes, grid_index, rng);
  if (sweep_.principal_offset_px) s.principal_offset_px = value_of(*sweep_.principal_offset_px, axes, grid_index, rng);
  const std::uint64_t noise = rng.next();
  s.seed = sweep_.noise_seeds ? static_cast<unsigned>(noise) : models_[s.scene]->scene().seed;
  return s;
}

scene::Scene SweepRunner::scene_of(const SweepSample& s) const {
  scene::Scene scene = models_[s.scene]->scene();
  if (sweep_.initial_pose.given) {
    // c*Mc: R(axis, angle) about the centre (the camera's, or the target's
    // body origin P: x -> R (x - P) + P), then t: the initial pose relative to the desired one.
    scene::Camera& c = scene.cameras.front();
    Pose cdMc = Pose::Identity();
    cdMc.linear() = Eigen::AngleAxisd(s.angle_deg * kPi / 180.0, s.axis).toRotationMatrix();
    const Vector3 P = sweep_.initial_pose.about_target ? rotation_centre_[s.scene] : Vector3::Zero();
    cdMc.translation() = P - cdMc.linear() * P + s.translation;
    c.wMc_initial = c.wMc_desired * cdMc;
    for (auto& other : scene.cameras)  // cameras carried by a camera move with it (carriers come first)
      if (!other.mount.empty())
        if (const scene::Camera* carrier = scene.find_camera(other.mount))
          other.wMc_initial = carrier->wMc_initial * other.bMc;
  }
  if (sweep_.gain) {
    scene.controller.gain.adaptive = false;
    scene.controller.gain.constant = s.gain;
  }
  for (auto& c : scene.cameras) {
    if (sweep_.focal_scale) {
      c.model_intrinsics.fx = c.intrinsics.fx * s.focal_scale;
      c.model_intrinsics.fy = c.intrinsics.fy * s.focal_scale;
    }
    if (sweep_.principal_offset_px) {
      c.model_intrinsics.cx = c.intrinsics.cx + s.principal_offset_px;
      c.model_intrinsics.cy = c.intrinsics.cy + s.principal_offset_px;
    }
  }
  scene.seed = static_cast<unsigned>(s.seed);
  if (sweep_.max_iterations) scene.stop.max_iterations = *sweep_.max_iterations;
  return scene;
}

std::vector<double> SweepRunner::varied_values(const SweepSample& s) const {
  std::vector<double> v;
  if (sweep_.initial_pose.given) {
    v.push_back(s.angle_deg);
    if (sweep_.initial_pose.random_axis) v.insert(v.end(), {s.axis.x(), s.axis.y(), s.axis.z()});
    v.insert(v.end(), {s.translation.x(), s.translation.y(), s.translation.z()});
  }
  if (sweep_.gain) v.push_back(s.gain);
  if (sweep_.focal_scale) v.push_back(s.focal_scale);
  if (sweep_.principal_offset_px) v.push_back(s.principal_offset_px);
  return v;
}

output::SweepRow SweepRunner::run(std::size_t index, const std::atomic<int>* interrupt) const {
  const SweepSample s = sample(index);
  output::SweepRow row;
  row.sample = index;
  row.scene = models_[s.scene]->scene().name;
  row.varied = varied_values(s);
  row.seed = s.seed;
  auto model = std::make_shared<const Model>(*models_[s.scene], scene_of(s));
  const RunResult* result = nullptr;
  std::unique_ptr<Simulation> sim;
  try {
    sim = std::make_unique<Simulation>(model);
    result = &sim->run({}, interrupt);
  } catch (const std::runtime_error&) {  // SetupError, PluginError: this sample's variant refused (e.g. s* not measurable)
    row.outcome = "setup_error";
    row.final_error_norm = row.final_translation_error_m = row.final_rotation_error_deg = kNaN;
    row.stability_min_eig_initial = row.stability_min_eig_least = kNaN;
    return row;
  }
  const output::Summary& sum = result->summary;
  row.outcome = sum.reason;
  row.iterations = sum.iterations;
  row.final_error_norm = sum.final_error_norm;
  row.final_translation_error_m = sum.final_translation_error_m;
  row.final_rotation_error_deg = sum.final_rotation_error_deg;
  // Path lengths and peak speeds from the log (every row: nothing streamed).
  const output::RunLog& log = result->log;
  namespace col = output::columns;
  std::vector<std::vector<double>> p, tu, v, w;
  for (int k = 0; k < 3; ++k) {
    p.push_back(log.column(col::camera_position[k]));
    tu.push_back(log.column(col::camera_theta_u[k]));
    v.push_back(log.column(col::twist[k]));
    w.push_back(log.column(col::twist[3 + k]));
  }
  const std::size_t n = log.num_rows();
  const std::vector<double> stability = log.column(col::stability_min_eig);
  row.stability_min_eig_initial = n > 0 ? stability[0] : kNaN;
  row.stability_min_eig_least = kNaN;  // the least finite value: NaN when none is
  for (const double e : stability)
    if (std::isfinite(e) && !(row.stability_min_eig_least <= e)) row.stability_min_eig_least = e;
  Matrix3 previous = Matrix3::Identity();
  for (std::size_t i = 0; i < n; ++i) {
    const Vector3 pos(p[0][i], p[1][i], p[2][i]);
    const Matrix3 R = rotation_from_theta_u(Vector3(tu[0][i], tu[1][i], tu[2][i]));
    if (i > 0) {
      const Vector3 before(p[0][i - 1], p[1][i - 1], p[2][i - 1]);
      row.path_length_m += (pos - before).norm();
      row.rotation_path_deg += theta_u_from_rotation(previous.transpose() * R).norm() * 180.0 / kPi;
    }
    previous = R;
    row.peak_linear_speed = std::max(row.peak_linear_speed, Vector3(v[0][i], v[1][i], v[2][i]).norm());
    row.peak_angular_speed = std::max(row.peak_angular_speed, Vector3(w[0][i], w[1][i], w[2][i]).norm());
  }
  return row;
}

std::vector<output::SweepRow> run_samples(const SweepRunner& runner, const std::vector<std::size_t>& indices,
                                          int workers, const std::function<void(std::size_t, std::size_t)>& progress,
                                          const std::atomic<int>* interrupt) {
  std::vector<output::SweepRow> rows(indices.size());
  std::vector<char> ran(indices.size(), 0);
  if (workers <= 0) workers = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  workers = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(workers), std::max<std::size_t>(1, indices.size())));
  std::atomic<std::size_t> next{0};
  std::size_t done = 0;
  std::mutex mutex;
  std::exception_ptr failure;
  const auto work = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= indices.size() || (interrupt != nullptr && interrupt->load() != 0)) return;
      try {
        rows[i] = runner.run(indices[i], interrupt);
        ran[i] = 1;
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mutex);
        if (!failure) failure = std::current_exception();
        next = indices.size();  // the others stop after their sample
        return;
      }
      const std::lock_guard<std::mutex> lock(mutex);
      ++done;
      if (progress) progress(done, indices.size());
    }
  };
  std::vector<std::thread> threads;
  for (int t = 1; t < workers; ++t) threads.emplace_back(work);
  work();
  for (auto& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);
  std::vector<output::SweepRow> out;
  out.reserve(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (ran[i]) out.push_back(std::move(rows[i]));
  return out;
}

}  // namespace servosim::host
