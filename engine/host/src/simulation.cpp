// The loop of docs/design.md "One control iteration": the stages live in
// their own files (sensor_stack, diagnostics, stop_rules, plant,
// host_services); this one creates the run's state and calls them in order.
#include "servosim/host/simulation.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

#include "servosim/host/diagnostics.hpp"
#include "servosim/loader/plugin_error.hpp"
#include "simulation_impl.hpp"
#include "servosim/math/linalg.hpp"
#include "servosim/math/theta_u.hpp"
#include "servosim/output/log_columns.hpp"
#include "servosim/output/summary.hpp"

namespace servosim::host {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string at(const scene::SourceMark& mark) {
  const std::string m = loader::format_mark(mark);
  return m.empty() ? "" : m + ": ";
}

}  // namespace


Simulation::Impl::Impl(std::shared_ptr<const Model> m)
    : model(std::move(m)),
      scene(model->scene()),
      world(model->world()),
      images(scene, world),
      plant_owner(make_plant(world, world.frame_index(model->control_frame()))),
      plant(*plant_owner),
      services(make_services()),
      sensors(*model, world, services, plant, scene.seed),
      stop_rules(scene.stop, scene.timing.control_period) {
  create_controller();
  sensors.measure_desired(plant, time);
  make_log();
  const scene::Gain& g = scene.controller.gain;
  gain.struct_size = sizeof gain;
  gain.kind = !g.adaptive ? SERVOSIM_GAIN_CONSTANT : g.on_velocity ? SERVOSIM_GAIN_ADAPTIVE_VELOCITY
                                                                   : SERVOSIM_GAIN_ADAPTIVE_ERROR;
  gain.constant = g.constant;
  gain.at_zero = g.l0;
  gain.at_infinity = g.linf;
  gain.slope_at_zero = g.slope0;
}

ServiceWorld Simulation::Impl::make_services() {
  ServiceWorld w;
  w.scene = &scene;
  w.world = &world;
  w.time = &time;
  w.messages = &result.messages;
  w.dropped_messages = &result.dropped_messages;
  w.images = &images;
  return w;
}

void Simulation::Impl::create_controller() {
  const scene::Controller& spec = scene.controller;
  const ResolvedPlugin& rp = model->controller_plugin();
  controller_services =
      std::make_unique<InstanceServices>(services, world.frame_index(model->controlled_camera().name),
                                         model->controlled_camera().name);
  try {
    controller.emplace(rp.plugin, controller_services->table(), "controller", rp.params,
                       instance_seed(scene.seed, "controller"), model->controlled_camera().name);
  } catch (const loader::PluginError& e) {
    throw SetupError(at(spec.mark) + "controller: " + e.what());
  }
  D = RowMajorD::Zero(6, sensors.k());
  q_dot = q_dot_applied = Eigen::VectorXd::Zero(plant.dof());
  J_rows = plant.model_jacobian();
  if (sensors.joint_space()) {
    q_min = plant.lower_limits();
    q_max = plant.upper_limits();
  }
}

double Simulation::Impl::stability(const RowMajorD& D) const {
  if (!sensors.has_L_true()) return kNaN;
  if (!plant.has_model_error()) return stability_min_eig(D, sensors.L_true());
  // J_rows: the model's J-hat of this iteration, as call_controller passed it (an arm is always in joint space).
  return stability_min_eig(RowMajorD(plant.jacobian() * pseudo_inverse(J_rows) * D), sensors.L_true());
}

void Simulation::Impl::make_log() {
  std::vector<std::string> primary, secondary;
  for (const auto& slot : sensors.slots())
    (slot.primary ? primary : secondary).insert((slot.primary ? primary : secondary).end(), slot.names.begin(),
                                                slot.names.end());
  result.log = output::RunLog(output::standard_columns(primary));
  for (const auto& n : secondary) result.log.add_column("s2_" + n);

  const std::vector<std::string> joints = plant.joint_names();
  for (std::size_t i = 0; i < joints.size(); ++i)
    result.joints.push_back({joints[i], plant.lower_limits()(static_cast<Eigen::Index>(i)),
                             plant.upper_limits()(static_cast<Eigen::Index>(i))});
  for (const auto& j : joints) result.log.add_column("q_" + j);
  for (const auto& j : joints) result.log.add_column("qdot_" + j);
  for (const auto& j : joints) result.log.add_column("qdot_achieved_" + j);
  if (!joints.empty()) {
    result.log.add_column("J_sigma_min");
    result.log.add_column("joints_at_limit", output::ColumnType::integer);
  }
  if (world.robot_count() > 0) result.log.add_column("contacts", output::ColumnType::integer);

  // Image points and lines, as the sensors declared their rows: per camera and units.
  for (const auto& slot : sensors.slots()) {
    if (!slot.primary) continue;
    const auto view_of = [&](const loader::FeatureRow& row) -> CameraImageFeatures& {
      const bool pixels = row.units == SERVOSIM_IMAGE_PIXELS;
      for (auto& v : result.image_features)
        if (v.camera == slot.spec->frame && v.pixels == pixels) return v;
      return result.image_features.emplace_back(CameraImageFeatures{slot.spec->frame, pixels, {}, {}});
    };
    // The partner row of row r: the loader checked that each exists.
    const auto partner = [&](std::size_t r, int32_t kind, bool line) {
      std::size_t p = 0;
      while (!(slot.rows[p].kind == kind &&
               (line ? slot.rows[p].line == slot.rows[r].line : slot.rows[p].point == slot.rows[r].point)))
        ++p;
      return p;
    };
    for (std::size_t r = 0; r < slot.rows.size(); ++r) {
      if (slot.rows[r].kind == SERVOSIM_FEATURE_IMAGE_X)
        view_of(slot.rows[r]).points.emplace_back(slot.names[r], slot.names[partner(r, SERVOSIM_FEATURE_IMAGE_Y, false)]);
      else if (slot.rows[r].kind == SERVOSIM_FEATURE_LINE_RHO)
        view_of(slot.rows[r]).lines.emplace_back(slot.names[r], slot.names[partner(r, SERVOSIM_FEATURE_LINE_THETA, true)]);
    }
  }
  result.summary.scene = scene.name;
  result.summary.seed = scene.seed;
  result.summary.controller = scene.controller.plugin;
  for (const auto& slot : sensors.slots()) result.summary.sensors.push_back(slot.spec->plugin);
}

void Simulation::Impl::stop(const StopRequest& request) {
  auto& sum = result.summary;
  result.finished = true;
  if (!row_kept && !row.empty()) {  // a row-limited log ends with the run's last row
    result.log.append(row.data());
    row_kept = true;
  }
  sum.reason = request.reason;
  sum.converged = request.reason == "converged";
  sum.message = request.message;
  sum.iterations = iteration;
  sum.time_s = time;
  // The control frame's pose error: against its desired pose, or, observed by
  // a fixed cameras[0] (eye-to-hand), against its desired pose in that camera,
  // which may ride on a moving body.
  const scene::Camera& camera = model->controlled_camera();
  const Pose& wMf = plant.control_pose();
  const Pose wMf_star = camera.eye_to_hand ? Pose(world.wMf(world.frame_index(camera.name)) * camera.cMo_desired)
                                           : world.wMf_desired(plant.control_frame());
  sum.final_translation_error_m = (wMf.translation() - wMf_star.translation()).norm();
  sum.final_rotation_error_deg =
      theta_u_from_rotation(wMf_star.linear().transpose() * wMf.linear()).norm() * 180.0 / M_PI;
  if (!result.joints.empty()) {  // the arm's events (docs/outputs.md)
    sum.extra["arm_sigma_min"] = std::isfinite(arm_sigma_min) ? arm_sigma_min : kNaN;
    sum.extra["arm_damped_iterations"] = static_cast<double>(arm_damped_iterations);
    sum.extra["arm_joint_limit_stops"] = static_cast<double>(arm_limit_stops);
    sum.extra["arm_velocity_limited_iterations"] = static_cast<double>(arm_velocity_scaled);
  }
  if (world.robot_count() > 0) sum.extra["arm_contact_iterations"] = static_cast<double>(contact_iterations);
  if (sensors.skipped_rows() > 0) sum.extra["skipped_rows"] = sensors.skipped_rows();
  // A task of lower rank by nature (the planar rest [6.106], a hybrid task):
  // the motions it leaves free at the end, Ker L-hat [6.87], in the control
  // frame, for the reader to check the link the features realise.
  if (iteration > 0) {
    const MatrixX kernel = kernel_basis(MatrixX(sensors.L_hat()));
    if (kernel.cols() > 0) {
      std::ostringstream os;
      os.precision(6);
      for (Eigen::Index j = 0; j < kernel.cols(); ++j) {
        // Each vector's sign fixed by its largest component, for stable logs.
        Eigen::Index largest = 0;
        kernel.col(j).cwiseAbs().maxCoeff(&largest);
        const Vector6 k = kernel.col(j) * (kernel(largest, j) < 0.0 ? -1.0 : 1.0);
        os << (j == 0 ? "[" : ", ") << "[";
        for (int i = 0; i < 6; ++i) os << (i ? ", " : "") << (std::abs(k(i)) < 1e-12 ? 0.0 : k(i));
        os << "]";
      }
      os << "]";
      sum.extra["task_kernel_dimension"] = static_cast<long>(kernel.cols());
      sum.extra["task_kernel"] = os.str();
    }
  }
}

void Simulation::Impl::log_row() {
  if (stream != nullptr) stream->append(row.data());
  row_kept = result.log.offer(row.data());
}

bool Simulation::Impl::step() {
  if (result.finished) return false;
  try {
    return iterate();
  } catch (const std::bad_alloc&) {
    stop({"internal_error", "out of memory at iteration " + std::to_string(iteration)});
  } catch (const std::exception& e) {  // a bug of servosim's: stop cleanly, say where
    stop({"internal_error", "internal error at iteration " + std::to_string(iteration) + ": " + e.what()});
  }
  return false;
}

servosim_status Simulation::Impl::call_controller(double lambda, std::int64_t at_iteration,
                                                  servosim_controller_output& out) {
  servosim_controller_input in{};
  in.struct_size = sizeof in;
  in.k = sensors.k();
  in.s = sensors.s().data();
  in.s_star = sensors.s_star().data();
  in.e = sensors.e().data();
  in.L_hat = sensors.L_hat().data();
  in.L_star = sensors.L_star().data();
  in.valid = sensors.valid().data();
  in.k2 = sensors.k2();
  in.s2 = sensors.s2().data();
  in.L2 = sensors.L2().data();
  in.lambda = lambda;
  in.time = time;
  in.dt = scene.timing.control_period;
  in.iteration = at_iteration;
  in.v_applied = v_applied.data();
  in.gain = &gain;
  // The plant's joint space (ABI 2.2); for the free camera J = I, J_s = L_hat.
  const bool arm = sensors.joint_space();
  if (arm) J_rows = plant.model_jacobian();  // the free camera's stays I6 (set once): no work in its loop
  const Eigen::VectorXd q = arm ? plant.joint_positions() : Eigen::VectorXd();
  in.plant = arm ? SERVOSIM_PLANT_ARM : SERVOSIM_PLANT_FREE_CAMERA;
  in.n = plant.dof();
  in.J_s = arm ? sensors.J_s().data() : in.L_hat;
  in.J_s_star = arm ? sensors.J_s_star().data() : in.L_star;
  in.J = J_rows.data();
  in.q = arm ? q.data() : nullptr;
  in.q_dot_applied = q_dot_applied.data();
  in.q_min = arm ? q_min.data() : nullptr;
  in.q_max = arm ? q_max.data() : nullptr;
  in.J2 = arm ? sensors.J2().data() : in.L2;
  out = servosim_controller_output{};
  out.struct_size = sizeof out;
  out.D = D.data();
  out.has_D = 0;
  out.rank = -1;
  out.cond = kNaN;
  out.lambda = kNaN;
  out.q_dot = q_dot.data();
  out.has_q_dot = 0;
  return controller->compute(in, out);
}

bool Simulation::Impl::iterate() {
  const double dt = scene.timing.control_period;
  if (auto stopped = sensors.measure(iteration, time)) {
    stop(*stopped);
    return false;
  }
  const int k = sensors.k();
  const double error_norm = sensors.e().norm();
  result.summary.final_error_norm = error_norm;
  const double lambda = scene.controller.gain.at(error_norm);

  // --- control
  const Eigen::VectorXd q = sensors.joint_space() ? plant.joint_positions() : Eigen::VectorXd();  // before the motion
  servosim_controller_output out{};
  const servosim_status st = call_controller(lambda, iteration, out);
  if (st != SERVOSIM_OK) {
    stop({st == SERVOSIM_SINGULAR ? "singular_task" : "plugin_error", "controller: " + controller->last_error()});
    return false;
  }
  // A joint-space command is applied as it is (its twist logged); a twist is
  // resolved by the plant (q_dot = J+ v, damped near a singularity).
  const bool joint_command = out.has_q_dot != 0;
  v = joint_command ? Vector6(J_rows * q_dot) : Vector6(Eigen::Map<const Vector6>(out.v));
  const double applied_lambda = std::isfinite(out.lambda) ? out.lambda : lambda;
  if (!v.allFinite() || (joint_command && !q_dot.allFinite())) {
    std::ostringstream os;
    os << "controller '" << scene.controller.plugin << "' returned a non-finite "
       << (joint_command ? "joint velocity" : "velocity") << " at iteration " << iteration << ": "
       << (joint_command ? "q_dot" : "v") << " = (" << (joint_command ? Eigen::VectorXd(q_dot) : Eigen::VectorXd(v)).transpose()
       << ")";
    stop({"plugin_error", os.str()});
    return false;
  }

  // --- diagnostics: the controller's rank and cond of the matrix its law
  // uses, else those of the stacked L-hat (by the same threshold).
  int rank = out.rank;
  double cond = out.cond;
  if (rank < 0) {
    const RankAndCondition rc = task_rank_and_condition(sensors.L_hat());
    rank = rc.rank;
    cond = rc.cond;
  }
  const double stability = out.has_D != 0 ? this->stability(D) : kNaN;

  // --- log
  const Pose& wMc = plant.control_pose();
  const Vector3 tu = theta_u_from_rotation(wMc.linear());
  row.assign(result.log.num_columns(), kNaN);
  int c = 0;
  row[c++] = static_cast<double>(iteration);
  row[c++] = time;
  row[c++] = error_norm;
  row[c++] = applied_lambda;
  for (int i = 0; i < 6; ++i) row[c++] = v(i);
  for (int i = 0; i < 3; ++i) row[c++] = wMc.translation()(i);
  for (int i = 0; i < 3; ++i) row[c++] = tu(i);
  for (int i = 0; i < k; ++i) {  // s_<name>, sstar_<name>, e_<name> per component, as standard_columns()
    const bool measured = sensors.valid()[static_cast<std::size_t>(i)] != 0;  // else skipped: no reading
    row[c++] = measured ? sensors.s()(i) : kNaN;
    row[c++] = sensors.s_star()(i);
    row[c++] = measured ? sensors.e()(i) : kNaN;
  }
  row[c++] = rank;
  row[c++] = cond;
  row[c++] = stability;
  for (int i = 0; i < sensors.k2(); ++i) row[c++] = sensors.s2()(i);
  // The arm: q at the iteration's start, the joint velocities it is commanded
  // over the period, the smallest singular value of its Jacobian.
  bool scaled = false;
  const Eigen::VectorXd command = plant.bounded(joint_command ? q_dot : plant.command_for(v), &scaled);
  arm_velocity_scaled += scaled ? 1 : 0;
  if (!result.joints.empty()) {  // an arm (make_log named its joints; q is its joints now)
    for (Eigen::Index i = 0; i < q.size(); ++i) row[c++] = q(i);
    for (Eigen::Index i = 0; i < command.size(); ++i) row[c++] = command(i);
    // The mean joint velocity the last period achieved (the dynamic arm's
    // motors lag the command, the kinematic arm's equals it): (q - q_prev) / dt.
    for (Eigen::Index i = 0; i < q.size(); ++i)
      row[c++] = q_previous.size() == q.size() ? (q(i) - q_previous(i)) / dt : kNaN;
    q_previous = q;
    const double sigma_min = plant.jacobian_sigma_min();
    row[c++] = sigma_min;
    row[c++] = plant.joints_at_limit();
    arm_sigma_min = std::min(arm_sigma_min, sigma_min);
    arm_damped_iterations += sigma_min < ArmPlant::kSingularSigma ? 1 : 0;
    arm_limit_stops += plant.joints_at_limit();
  }
  // Contacts of the robots' links with the world's bodies, as the iteration
  // starts (the log's `contacts`; stop.on_collision ends the run on one).
  std::vector<world::Contact> contacts;
  if (world.robot_count() > 0) {
    contacts = world.contacts();
    row[c++] = static_cast<double>(contacts.size());
    contact_iterations += contacts.empty() ? 0 : 1;
  }
  log_row();

  // --- stop checks, then the motion
  std::optional<StopRequest> stopped;
  if (scene.stop.on_collision && !contacts.empty()) {
    const world::Contact& first = contacts.front();
    std::ostringstream os;
    os << "robot '" << first.robot << "' link '" << first.link << "' touches body '" << first.body << "' at iteration "
       << iteration << " (depth " << first.depth << " m at (" << first.point_world.transpose() << ") m"
       << (contacts.size() > 1 ? ", and " + std::to_string(contacts.size() - 1) + " more contact(s)" : "") << ")";
    stopped = StopRequest{output::stop_reason::collision, os.str()};
  } else {
    stopped = stop_rules.after_control(iteration, error_norm, v.norm(), applied_lambda);
  }
  if (observer) observer(iteration, stopped.has_value());
  if (stopped) {
    stop(*stopped);
    return false;
  }
  if (!plant.apply(command, dt)) {
    std::ostringstream os;
    os << "the camera's pose would not be finite after iteration " << iteration << " (|v| = " << v.norm()
       << ", lambda = " << applied_lambda << "): the task diverged";
    stop({"diverged", os.str()});
    return false;
  }
  world.step(dt);
  v_applied = v;
  q_dot_applied = command;
  ++iteration;
  time = static_cast<double>(iteration) * dt;
  if (auto after_motion = stop_rules.after_motion(iteration)) {
    stop(*after_motion);
    return false;
  }
  return true;
}

// --- public face ---------------------------------------------------------

Simulation::Simulation(std::shared_ptr<const Model> model) : impl_(std::make_unique<Impl>(std::move(model))) {}
Simulation::Simulation(const scene::Scene& scene, const loader::PluginRegistry& registry)
    : Simulation(std::make_shared<const Model>(scene, registry)) {}
Simulation::~Simulation() = default;

bool Simulation::step() { return impl_->step(); }

const RunResult& Simulation::run(const std::function<void(const RunResult&)>& progress,
                                 const std::atomic<int>* interrupt) {
  auto last = std::chrono::steady_clock::now();
  while (impl_->step()) {
    if (interrupt != nullptr && interrupt->load(std::memory_order_relaxed) != 0) {
      interrupt_now("interrupted by signal " + std::to_string(interrupt->load()));
      break;
    }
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

void Simulation::interrupt_now(const std::string& message) {
  if (impl_->result.finished) return;
  impl_->stop({"interrupted", message + " after " + std::to_string(impl_->iteration) + " iterations"});
}

void Simulation::stream_rows_to(output::LogStream* stream, std::size_t keep_rows) {
  impl_->stream = stream;
  impl_->result.log.set_row_limit(keep_rows);
}

void Simulation::on_iteration(std::function<void(std::int64_t iteration, bool last)> observer) {
  impl_->observer = std::move(observer);
}
CameraImages& Simulation::camera_images() { return impl_->images; }
const std::vector<double>& Simulation::last_row() const { return impl_->row; }

const RunResult& Simulation::result() const { return impl_->result; }
const VectorX& Simulation::s() const { return impl_->sensors.s(); }
const VectorX& Simulation::s_star() const { return impl_->sensors.s_star(); }
const Pose& Simulation::wMc() const { return impl_->plant.control_pose(); }
const scene::Scene& Simulation::scene() const { return impl_->scene; }
const Model& Simulation::model() const { return *impl_->model; }

}  // namespace servosim::host
