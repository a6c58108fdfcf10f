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
#include "servosim/world/world_model.hpp"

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

// The sweep's grid axes, in results.csv's order (the last varies fastest):
// the plugin parameters, then the numbers that take a grid.
struct GridAxes {
  std::vector<std::size_t> sizes;              // per axis
  std::vector<const scene::Varied*> numeric;   // per axis past the parameters
  std::size_t params = 0;
};

// The numbers a sweep varies, in results.csv's (and the random draws') order.
std::vector<const scene::Varied*> varied_numbers(const scene::Sweep& sw) {
  std::vector<const scene::Varied*> out;
  const auto displacement = [&](const scene::VariedDisplacement& d) {
    out.push_back(&d.angle_deg);
    for (const auto& t : d.translation) out.push_back(&t);
  };
  if (sw.initial_pose.given) displacement(sw.initial_pose);
  if (sw.gain) out.push_back(&*sw.gain);
  if (sw.adaptive_gain) out.insert(out.end(), {&sw.adaptive_gain->l0, &sw.adaptive_gain->linf, &sw.adaptive_gain->slope0});
  if (sw.focal_scale) out.push_back(&*sw.focal_scale);
  if (sw.principal_offset_px) out.push_back(&*sw.principal_offset_px);
  if (sw.hand_eye) displacement(*sw.hand_eye);
  if (sw.link_length_scale) out.push_back(&*sw.link_length_scale);
  if (sw.joint_offset_deg) out.push_back(&*sw.joint_offset_deg);
  return out;
}

GridAxes grid_axes(const scene::Sweep& sw) {
  GridAxes axes;
  for (const auto& p : sw.params) axes.sizes.push_back(p.values.size());
  axes.params = sw.params.size();
  for (const scene::Varied* v : varied_numbers(sw))
    if (v->grid()) {
      axes.sizes.push_back(v->values.size());
      axes.numeric.push_back(v);
    }
  return axes;
}

// A value of the sample: its grid value, a draw, or the fixed value.
double value_of(const scene::Varied& v, const GridAxes& axes, const std::vector<std::size_t>& grid_index,
                SplitMix& rng) {
  for (std::size_t a = 0; a < axes.numeric.size(); ++a)
    if (axes.numeric[a] == &v) return v.values[grid_index[axes.params + a]];
  return v.random() ? draw(v, rng) : v.low;
}

// A direction uniform on the sphere.
Vector3 random_axis(SplitMix& rng) {
  const double z = 2.0 * rng.uniform() - 1.0, phi = 2.0 * kPi * rng.uniform();
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return Vector3(r * std::cos(phi), r * std::sin(phi), z);
}

// The rotation about `axis` by `angle_deg`, then the translation.
Pose displacement(const Vector3& axis, double angle_deg, const Vector3& translation) {
  Pose M = Pose::Identity();
  M.linear() = Eigen::AngleAxisd(angle_deg * kPi / 180.0, axis).toRotationMatrix();
  M.translation() = translation;
  return M;
}

// The robot the controller moves in `scene` (its index), or -1.
int controlled_robot(const scene::Scene& scene) {
  const scene::Camera& c = scene.cameras.front();
  std::string name = c.robot;
  if (c.eye_to_hand) name = c.relative_to.substr(0, c.relative_to.find('.'));
  for (std::size_t i = 0; i < scene.robots.size(); ++i)
    if (!name.empty() && scene.robots[i].name == name) return static_cast<int>(i);
  return -1;
}

// Sets `vp.key` of a plugin's parameters to its value `v`, marked at the
// sweep file's value (and key, for a parameter the scene does not give).
void set_param(std::vector<scene::PluginParam>& params, const scene::VariedParam& vp, std::size_t v) {
  for (scene::PluginParam& p : params)
    if (p.key == vp.key) {
      p.value = vp.values[v];
      p.mark = vp.marks[v];
      p.is_list = false;
      p.items.clear();
      return;
    }
  params.emplace_back(vp.key, vp.values[v], vp.marks[v]);
  params.back().key_mark = vp.mark;
}

}  // namespace

SweepRunner::SweepRunner(scene::Sweep sweep, const std::vector<std::string>& plugin_dirs) : sweep_(std::move(sweep)) {
  const auto refuse = [&](const scene::SourceMark& mark, const std::string& key, const scene::Scene& scene,
                          std::size_t i, const std::string& why) {
    throw scene::SceneError(mark, key, "scene '" + scene.name + "' (" + sweep_.scenes[i] + "): " + why);
  };
  for (std::size_t i = 0; i < sweep_.scenes.size(); ++i) {
    scene::Scene scene = scene::load_scene(sweep_.scenes[i]);
    const scene::Camera& c = scene.cameras.front();
    if (sweep_.initial_pose.given && (c.eye_to_hand || !c.mount.empty()))
      refuse(sweep_.initial_pose.mark, "initial_pose", scene, i,
             "its controlled camera '" + c.name + "' is fixed" + (c.eye_to_hand ? " (eye-to-hand)" : "") +
                 "; a sweep varies the initial pose of a free camera or of a camera in an arm's hand");
    const int robot = controlled_robot(scene);
    if (sweep_.hand_eye && c.robot.empty())
      refuse(sweep_.hand_eye->mark, "model_errors.hand_eye", scene, i,
             "its controlled camera '" + c.name + "' is not in an arm's hand: there is no hand-eye pose to get wrong");
    for (const auto& [given, key] : {std::make_pair(sweep_.link_length_scale ? &sweep_.link_length_scale->mark : nullptr,
                                                    "model_errors.link_length_scale"),
                                     std::make_pair(sweep_.joint_offset_deg ? &sweep_.joint_offset_deg->mark : nullptr,
                                                    "model_errors.joint_offset_deg")})
      if (given != nullptr && robot < 0)
        refuse(*given, key, scene, i, "the controller moves no arm: there is no kinematic model to get wrong");
    for (const scene::VariedParam& p : sweep_.params) {
      bool found = p.owner == "controller";
      for (const scene::Sensor& sensor : scene.sensors) found = found || sensor.name == p.owner;
      if (!found) {
        std::string names = "controller";
        for (const scene::Sensor& sensor : scene.sensors) names += ", " + sensor.name;
        refuse(p.mark, "params." + p.column(), scene, i,
               "'" + p.owner + "' is neither 'controller' nor one of its sensors (" + names + ")");
      }
    }
    // about: target: the first target's body origin in the desired camera frame.
    Vector3 centre = Vector3::Zero();
    if (sweep_.initial_pose.about_target) {
      const scene::Body* body = scene.targets.empty() ? nullptr : scene.find_body(scene.targets.front().body);
      if (body == nullptr)
        refuse(sweep_.initial_pose.mark, "initial_pose.about", scene, i,
               "it has no target on a body to turn about (about: target)");
      centre = (c.wMc_desired.inverse() * body->wMb).translation();
    }
    rotation_centre_.push_back(centre);
    robot_.push_back(robot);
    models_.push_back(make_model(std::move(scene), plugin_dirs));
    if (robot >= 0 && sweep_.joint_offset_deg) {
      const robot::RobotModel& arm = *models_.back()->world().robots()[static_cast<std::size_t>(robot)].model;
      std::vector<bool> revolute;
      for (int j = 0; j < arm.dof(); ++j) revolute.push_back(arm.actuated_joint(j).type != robot::JointType::Prismatic);
      if (i > 0 && revolute.size() != revolute_.size())
        refuse(sweep_.joint_offset_deg->mark, "model_errors.joint_offset_deg", models_.back()->scene(), i,
               "its arm has " + std::to_string(revolute.size()) + " joints, the first scene's " +
                   std::to_string(revolute_.size()) + ": joint offsets need arms of one size");
      revolute_ = revolute;
    }
  }
  // Every parameter value on every scene, checked by its plugin now (its
  // message at the sweep file's line), not sample after sample.
  for (std::size_t i = 0; i < models_.size(); ++i)
    for (std::size_t p = 0; p < sweep_.params.size(); ++p)
      for (std::size_t v = 0; v < sweep_.params[p].values.size(); ++v) {
        scene::Scene scene = models_[i]->scene();
        const scene::VariedParam& vp = sweep_.params[p];
        auto& params = vp.owner == "controller" ? scene.controller.params
                                                : std::find_if(scene.sensors.begin(), scene.sensors.end(),
                                                               [&](const scene::Sensor& s) { return s.name == vp.owner; })
                                                      ->params;
        set_param(params, vp, v);
        Model check(*models_[i], std::move(scene));
      }

  for (const auto& p : sweep_.params) param_columns_.push_back(p.column());
  const auto displacement_columns = [&](const scene::VariedDisplacement& d, const std::string& prefix) {
    columns_.push_back(prefix + "angle_deg");
    if (d.random_axis) columns_.insert(columns_.end(), {prefix + "axis_x", prefix + "axis_y", prefix + "axis_z"});
    columns_.insert(columns_.end(), {prefix + "tx", prefix + "ty", prefix + "tz"});
  };
  if (sweep_.initial_pose.given) displacement_columns(sweep_.initial_pose, "");
  if (sweep_.gain) columns_.push_back("gain");
  if (sweep_.adaptive_gain) columns_.insert(columns_.end(), {"gain_l0", "gain_linf", "gain_slope0"});
  if (sweep_.focal_scale) columns_.push_back("focal_scale");
  if (sweep_.principal_offset_px) columns_.push_back("principal_offset_px");
  if (sweep_.hand_eye) displacement_columns(*sweep_.hand_eye, "hand_eye_");
  if (sweep_.link_length_scale) columns_.push_back("link_length_scale");
  if (sweep_.joint_offset_deg)
    for (std::size_t j = 0; j < revolute_.size(); ++j) columns_.push_back("joint_offset_deg_" + std::to_string(j));
}

SweepRunner::~SweepRunner() = default;

std::size_t SweepRunner::draws_per_scene() const {
  std::size_t n = static_cast<std::size_t>(sweep_.samples);
  for (const std::size_t size : grid_axes(sweep_).sizes) n *= size;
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
  const GridAxes axes = grid_axes(sweep_);
  std::vector<std::size_t> grid_index(axes.sizes.size());
  std::size_t point = s.draw / static_cast<std::size_t>(sweep_.samples);
  for (std::size_t a = axes.sizes.size(); a-- > 0;) {
    grid_index[a] = point % axes.sizes[a];
    point /= axes.sizes[a];
  }
  s.params.assign(grid_index.begin(), grid_index.begin() + static_cast<std::ptrdiff_t>(axes.params));
  // The random stream of this draw, the same on every scene: the draws in a fixed order.
  SplitMix rng{sweep_.seed * 0x100000001b3ull ^ (0x5851f42d4c957f2dull + s.draw)};
  rng.next();
  const auto value = [&](const scene::Varied& v) { return value_of(v, axes, grid_index, rng); };
  const auto& ip = sweep_.initial_pose;
  if (ip.given) {
    s.axis = ip.random_axis ? random_axis(rng) : ip.axis;
    s.angle_deg = value(ip.angle_deg);
    for (int k = 0; k < 3; ++k) s.translation[k] = value(ip.translation[k]);
  }
  if (sweep_.gain) s.gain = value(*sweep_.gain);
  if (const auto& g = sweep_.adaptive_gain) {
    s.gain_l0 = value(g->l0);
    s.gain_linf = value(g->linf);
    s.gain_slope0 = value(g->slope0);
  }
  if (sweep_.focal_scale) s.focal_scale = value(*sweep_.focal_scale);
  if (sweep_.principal_offset_px) s.principal_offset_px = value(*sweep_.principal_offset_px);
  if (const auto& he = sweep_.hand_eye) {
    s.hand_eye_axis = he->random_axis ? random_axis(rng) : he->axis;
    s.hand_eye_angle_deg = value(he->angle_deg);
    for (int k = 0; k < 3; ++k) s.hand_eye_translation[k] = value(he->translation[k]);
  }
  if (sweep_.link_length_scale) s.link_length_scale = value(*sweep_.link_length_scale);
  if (const auto& jo = sweep_.joint_offset_deg) {  // a draw per joint when random, else one value for all
    const double shared = value(*jo);
    for (std::size_t j = 0; j < revolute_.size(); ++j)
      s.joint_offset_deg.push_back(!revolute_[j] ? 0.0 : j == 0 || !jo->random() ? shared : draw(*jo, rng));
  }
  const std::uint64_t noise = rng.next();
  s.seed = sweep_.noise_seeds ? static_cast<unsigned>(noise) : models_[s.scene]->scene().seed;
  return s;
}

scene::Scene SweepRunner::scene_of(const SweepSample& s) const {
  scene::Scene scene = models_[s.scene]->scene();
  for (std::size_t p = 0; p < sweep_.params.size(); ++p) {
    const scene::VariedParam& vp = sweep_.params[p];
    std::vector<scene::PluginParam>* params = &scene.controller.params;
    for (scene::Sensor& sensor : scene.sensors)
      if (vp.owner != "controller" && sensor.name == vp.owner) params = &sensor.params;
    set_param(*params, vp, s.params[p]);
  }
  scene::Camera& c = scene.cameras.front();
  const int robot = robot_[s.scene];
  if (sweep_.initial_pose.given) {
    // c*Mc: R(axis, angle) about the centre (the camera's, or the target's
    // body origin P: x -> R (x - P) + P), then t: the initial pose relative to the desired one.
    Pose cdMc = displacement(s.axis, s.angle_deg, s.translation);
    const Vector3 P = sweep_.initial_pose.about_target ? rotation_centre_[s.scene] : Vector3::Zero();
    cdMc.translation() += P - cdMc.linear() * P;
    c.wMc_initial = c.wMc_desired * cdMc;
    if (!c.robot.empty()) {  // the arm's q_initial is solved for it (WorldModel::variant)
      c.initial_given = true;
      scene.robots[static_cast<std::size_t>(robot)].q_initial.clear();
    }
    for (auto& other : scene.cameras)  // cameras carried by a camera move with it (carriers come first)
      if (!other.mount.empty())
        if (const scene::Camera* carrier = scene.find_camera(other.mount))
          other.wMc_initial = carrier->wMc_initial * other.bMc;
  }
  if (sweep_.gain) {
    scene.controller.gain.adaptive = false;
    scene.controller.gain.constant = s.gain;
  }
  if (sweep_.adaptive_gain) {
    scene.controller.gain.adaptive = true;
    scene.controller.gain.l0 = s.gain_l0;
    scene.controller.gain.linf = s.gain_linf;
    scene.controller.gain.slope0 = s.gain_slope0;
  }
  for (auto& cam : scene.cameras) {
    if (sweep_.focal_scale) {
      cam.model_intrinsics.fx = cam.intrinsics.fx * s.focal_scale;
      cam.model_intrinsics.fy = cam.intrinsics.fy * s.focal_scale;
    }
    if (sweep_.principal_offset_px) {
      cam.model_intrinsics.cx = cam.intrinsics.cx + s.principal_offset_px;
      cam.model_intrinsics.cy = cam.intrinsics.cy + s.principal_offset_px;
    }
  }
  // The hand-eye model: bMc E, E in the camera's frame.
  if (sweep_.hand_eye) c.model_bMc = c.bMc * displacement(s.hand_eye_axis, s.hand_eye_angle_deg, s.hand_eye_translation);
  if (robot >= 0) {
    scene::Robot& r = scene.robots[static_cast<std::size_t>(robot)];
    if (sweep_.link_length_scale) r.length_scale = s.link_length_scale;
    if (sweep_.joint_offset_deg) {
      r.joint_offsets.clear();
      for (const double d : s.joint_offset_deg) r.joint_offsets.push_back(d * kPi / 180.0);
    }
  }
  scene.seed = static_cast<unsigned>(s.seed);
  if (sweep_.max_iterations) scene.stop.max_iterations = *sweep_.max_iterations;
  return scene;
}

std::vector<double> SweepRunner::varied_values(const SweepSample& s) const {
  std::vector<double> v;
  const auto displacement_values = [&](bool random, double angle, const Vector3& axis, const Vector3& t) {
    v.push_back(angle);
    if (random) v.insert(v.end(), {axis.x(), axis.y(), axis.z()});
    v.insert(v.end(), {t.x(), t.y(), t.z()});
  };
  if (sweep_.initial_pose.given) displacement_values(sweep_.initial_pose.random_axis, s.angle_deg, s.axis, s.translation);
  if (sweep_.gain) v.push_back(s.gain);
  if (sweep_.adaptive_gain) v.insert(v.end(), {s.gain_l0, s.gain_linf, s.gain_slope0});
  if (sweep_.focal_scale) v.push_back(s.focal_scale);
  if (sweep_.principal_offset_px) v.push_back(s.principal_offset_px);
  if (sweep_.hand_eye)
    displacement_values(sweep_.hand_eye->random_axis, s.hand_eye_angle_deg, s.hand_eye_axis, s.hand_eye_translation);
  if (sweep_.link_length_scale) v.push_back(s.link_length_scale);
  v.insert(v.end(), s.joint_offset_deg.begin(), s.joint_offset_deg.end());
  return v;
}

output::SweepRow SweepRunner::run(std::size_t index, const std::atomic<int>* interrupt) const {
  const SweepSample s = sample(index);
  output::SweepRow row;
  row.sample = index;
  row.scene = models_[s.scene]->scene().name;
  for (std::size_t p = 0; p < sweep_.params.size(); ++p) row.params.push_back(sweep_.params[p].values[s.params[p]]);
  row.varied = varied_values(s);
  row.seed = s.seed;
  const RunResult* result = nullptr;
  std::unique_ptr<Simulation> sim;
  try {
    auto model = std::make_shared<const Model>(*models_[s.scene], scene_of(s));
    sim = std::make_unique<Simulation>(model);
    result = &sim->run({}, interrupt);
  } catch (const std::runtime_error& e) {
    // The arm cannot start there (world::Unreachable), or a plugin refused
    // this sample's variant (SetupError, PluginError: e.g. s* not measurable).
    row.outcome = dynamic_cast<const world::Unreachable*>(&e) != nullptr ? "unreachable" : "setup_error";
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
  // Stopped short with a joint held at its limit: the limit is why.
  if ((row.outcome == "max_iterations" || row.outcome == "max_time" || row.outcome == "local_minimum") && n > 0 &&
      log.has("joints_at_limit") && log.at(n - 1, "joints_at_limit") > 0)
    row.outcome = "joint_limit";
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
