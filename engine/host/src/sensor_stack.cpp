#include "servosim/host/sensor_stack.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <tuple>

#include "servosim/host/plant.hpp"
#include "servosim/loader/plugin_error.hpp"
#include "servosim/math/linalg.hpp"
#include "servosim/math/se3.hpp"
#include "servosim/math/twist_transform.hpp"
#include "servosim/world/world.hpp"

namespace servosim::host {

namespace {

constexpr const char* kTwistColumns[6] = {"v_x", "v_y", "v_z", "w_x", "w_y", "w_z"};

std::string at(const scene::SourceMark& mark) {
  const std::string m = loader::format_mark(mark);
  return m.empty() ? "" : m + ": ";
}

servosim_sensor_output output_of(SensorSlot& slot, double* s, double* L_hat, bool want_true) {
  servosim_sensor_output out{};
  out.struct_size = sizeof out;
  out.k = slot.k;
  out.s = s;
  out.L_hat = L_hat;
  out.L_true = want_true ? slot.L_true.data() : nullptr;
  out.valid = slot.valid.data();
  out.has_L_true = 0;
  return out;
}

servosim_measure_request request(int32_t at, int32_t purpose, int64_t iteration, double time) {
  servosim_measure_request r{};
  r.struct_size = sizeof r;
  r.at = at;
  r.purpose = purpose;
  r.iteration = iteration;
  r.time = time;
  return r;
}

}  // namespace

double wrap_angle(double d, double period) {
  if (period <= 0.0) return d;
  d = std::fmod(d, period);
  if (d > 0.5 * period) d -= period;
  if (d <= -0.5 * period) d += period;
  return d;
}

std::string first_non_finite(const std::string& sensor, const char* buffer, const double* values, int rows, int cols,
                             const std::vector<std::string>& row_names) {
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const double v = values[r * cols + c];
      if (std::isfinite(v)) continue;
      std::ostringstream os;
      os << "sensor '" << sensor << "' returned a non-finite value in " << buffer << ": feature "
         << (r < static_cast<int>(row_names.size()) ? row_names[static_cast<std::size_t>(r)] : "?") << " (row " << r
         << ")";
      if (cols == 6) os << ", column " << kTwistColumns[c];
      os << " (" << v << ")";
      return os.str();
    }
  }
  return "";
}

SensorStack::SensorStack(const Model& model, const world::World& world, const ServiceWorld& services,
                         const Plant& plant, uint64_t seed)
    : world_(world), plant_(plant), control_frame_(plant.control_frame()) {
  const scene::Scene& scene = model.scene();
  for (std::size_t i = 0; i < scene.sensors.size(); ++i) {
    const scene::Sensor& spec = scene.sensors[i];
    const ResolvedPlugin& rp = model.sensor_plugins()[i];
    SensorSlot slot;
    slot.spec = &spec;
    slot.label = model.sensor_label(i);
    slot.primary = spec.role == scene::Sensor::Role::Primary;
    slot.frame = world.frame_index(spec.frame);
    const std::string where = at(spec.mark) + slot.label + ": ";
    if (slot.frame < 0) throw SetupError(where + "unknown frame '" + spec.frame + "'");
    slot.services = std::make_unique<InstanceServices>(services, slot.frame, spec.frame);
    try {
      slot.instance.emplace(rp.plugin, slot.services->table(), spec.name, rp.params, instance_seed(seed, spec.name),
                            spec.frame);
      slot.k = slot.instance->dimension();
      slot.rows = slot.instance->feature_rows();
    } catch (const loader::PluginError& e) {
      throw SetupError(where + e.what());
    }
    if (slot.k <= 0) throw SetupError(where + "plugin '" + spec.plugin + "' has no features");
    for (const auto& row : slot.rows) slot.names.push_back(spec.name + "_" + row.name);
    slot.s = slot.s_star = VectorX::Zero(slot.k);
    slot.L_hat = slot.L_true = slot.L_star = RowMajorL::Zero(slot.k, 6);
    slot.valid.assign(static_cast<std::size_t>(slot.k), 1);
    (slot.primary ? k_ : k2_) += slot.k;
    slots_.push_back(std::move(slot));
  }
  s_ = s_star_ = e_ = VectorX::Zero(k_);
  s2_ = VectorX::Zero(k2_);
  L_hat_ = L_star_ = L_true_ = RowMajorL::Zero(k_, 6);
  L2_ = RowMajorL::Zero(k2_, 6);
  joint_space_ = !plant.joint_names().empty();
  if (joint_space_) {
    J_s_ = J_s_star_ = RowMajorJ::Zero(k_, plant.dof());
    J2_ = RowMajorJ::Zero(k2_, plant.dof());
  }
  valid_.assign(static_cast<std::size_t>(k_), 1);
}

// What the sensor observes (the frames of the targets it asked for while
// measuring s*) and how the plant moves the pair.
void SensorStack::resolve_motion(SensorSlot& slot, const std::string& where) {
  using Motion = SensorSlot::Motion;
  const std::vector<std::string>& observed = slot.services->observed();
  int moved = 0;
  for (const std::string& name : observed) {
    const int f = world_.frame_index(name);
    if (f >= 0 && plant_.moves(f)) {
      ++moved;
      if (slot.object < 0) slot.object = f;
    }
  }
  if (moved > 0 && moved != static_cast<int>(observed.size()))
    throw SetupError(where + "it observes targets of which some are moved by the controlled " +
                     (joint_space_ ? "robot" : "camera") + " and some are not: give it one target");
  const std::string& controlled = world_.frame_name(control_frame_);
  const bool sensor_moves = plant_.moves(slot.frame), object_moves = slot.object >= 0;
  const auto kind = world_.frame_spec(slot.frame).kind;
  using Kind = world::WorldModel::FrameSpec::Kind;
  const std::string what = std::string(kind == Kind::Camera ? "camera" : kind == Kind::Body ? "body" : "frame") +
                           " '" + slot.spec->frame + "'";
  if (!sensor_moves && !object_moves)
    throw SetupError(where + what + " does not move with the controlled " + (joint_space_ ? "frame" : "camera") +
                     " '" + controlled + "', nor does what it observes" +
                     (observed.empty() ? "" : " ('" + observed.front() + "')") +
                     ": the command cannot change its features. Put the sensor on '" + controlled +
                     "' (or on a camera or frame mounted on it), or make it observe a target that the " +
                     (joint_space_ ? "robot" : "camera") + " carries (eye-to-hand, [6.9]-[6.11])");
  if (sensor_moves && object_moves && plant_.moves_rigidly_with_control(slot.frame) &&
      plant_.moves_rigidly_with_control(slot.object))
    throw SetupError(where + what + " and what it observes ('" + world_.frame_name(slot.object) +
                     "') move together, rigidly: its features cannot change");
  if (sensor_moves && !object_moves && plant_.moves_rigidly_with_control(slot.frame))
    slot.motion = Motion::Sensor;
  else if (!sensor_moves && plant_.moves_rigidly_with_control(slot.object))
    slot.motion = Motion::Object;
  else
    slot.motion = Motion::General;
}

void SensorStack::measure_desired(Plant& plant, double time) {
  const Eigen::VectorXd initial = plant.save();
  const Pose wMc_desired = world_.wMf_desired(plant.control_frame());
  for (auto& slot : slots_) {
    const std::string where = at(slot.spec->mark) + slot.label + ": ";
    const bool learned = slot.spec->desired == scene::Sensor::Desired::Learned;
    if (learned) plant.place(wMc_desired);
    servosim_sensor_output out = output_of(slot, slot.s_star.data(), slot.L_star.data(), false);
    const servosim_measure_request req =
        request(learned ? SERVOSIM_AT_CURRENT : SERVOSIM_AT_DESIRED, SERVOSIM_FOR_S_STAR, -1, time);
    const servosim_status st = slot.instance->measure(req, out);
    if (learned) plant.restore(initial);
    if (st != SERVOSIM_OK)
      throw SetupError(where + "cannot measure its desired features: " + slot.instance->last_error());
    for (int r = 0; r < slot.k; ++r)
      if (!slot.valid[static_cast<std::size_t>(r)])
        throw SetupError(where + "feature " + slot.names[static_cast<std::size_t>(r)] +
                         " is not visible at the desired pose");
    for (const auto& [buffer, values, cols] :
         {std::make_tuple("s*", slot.s_star.data(), 1), std::make_tuple("L-hat*", slot.L_star.data(), 6)}) {
      const std::string bad = first_non_finite(slot.spec->name, buffer, values, slot.k, cols, slot.names);
      if (!bad.empty()) throw SetupError(where + bad + " at the desired pose");
    }
    resolve_motion(slot, where);
  }
}

servosim_status SensorStack::measure_slot(std::size_t i, int32_t at, int32_t purpose, int64_t iteration, double time,
                                          bool want_true) {
  SensorSlot& slot = slots_.at(i);
  servosim_sensor_output out = output_of(slot, slot.s.data(), slot.L_hat.data(), want_true);
  const servosim_status st = slot.instance->measure(request(at, purpose, iteration, time), out);
  slot.has_L_true = want_true && out.has_L_true != 0;
  return st;
}

std::optional<StopRequest> SensorStack::measure(int64_t iteration, double time) {
  int row = 0, row2 = 0;
  has_true_ = true;
  const Pose& wMc = world_.wMf(control_frame_);
  const servosim_measure_request req = request(SERVOSIM_AT_CURRENT, SERVOSIM_FOR_S, iteration, time);
  Eigen::Matrix<double, 6, Eigen::Dynamic> J_plant;  // the arm's J as the controller models it, for J_s
  if (joint_space_) J_plant = plant_.model_jacobian();
  Eigen::Matrix<double, Eigen::Dynamic, 6> J_pinv;    // J+, when a sensor needs it
  for (auto& slot : slots_) {
    const std::string& name = slot.spec->name;
    servosim_sensor_output out = output_of(slot, slot.s.data(), slot.L_hat.data(), slot.primary);
    std::fill(slot.valid.begin(), slot.valid.end(), uint8_t{1});
    const servosim_status st = slot.instance->measure(req, out);
    if (st == SERVOSIM_FEATURE_LOST) return StopRequest{"feature_lost", "sensor '" + name + "': " + slot.instance->last_error()};
    if (st != SERVOSIM_OK) return StopRequest{"plugin_error", "sensor '" + name + "': " + slot.instance->last_error()};
    slot.has_L_true = slot.primary && out.has_L_true != 0;
    int invalid = 0;
    for (int r = 0; r < slot.k; ++r) {
      if (slot.valid[static_cast<std::size_t>(r)]) continue;
      if (slot.spec->invalid_rows == scene::Sensor::InvalidRows::Stop)
        return StopRequest{"feature_lost", "sensor '" + name + "': feature " + slot.names[static_cast<std::size_t>(r)] +
                                               " is no longer measured"};
      // invalid_rows: skip: the row is out of this iteration's task (e = 0,
      // a zero row of L), whatever the plugin left in it.
      ++invalid;
      slot.s(r) = slot.s_star(r);
      slot.L_hat.row(r).setZero();
      if (slot.has_L_true) slot.L_true.row(r).setZero();
    }
    if (invalid == slot.k)
      return StopRequest{"feature_lost", "sensor '" + name + "': none of its " + std::to_string(slot.k) +
                                             " features is measured"};
    skipped_rows_ += invalid;
    for (const auto& [buffer, values, cols, checked] :
         {std::make_tuple("s", slot.s.data(), 1, true), std::make_tuple("L_hat", slot.L_hat.data(), 6, true),
          std::make_tuple("L_true", slot.L_true.data(), 6, slot.has_L_true)}) {
      if (!checked) continue;
      const std::string bad = first_non_finite(name, buffer, values, slot.k, cols, slot.names);
      if (!bad.empty()) {
        std::ostringstream os;
        os << bad << " at iteration " << iteration;
        return StopRequest{"plugin_error", os.str()};
      }
    }
    // Into the control frame, L_c = L M (M: the control frame's twist ->
    // the relative twist of the sensor, docs/design.md "The task Jacobian"):
    // M = sVc [6.6] for a sensor moved with the control frame, -sVc for one
    // observing an object moved with it [6.9], (J_S - sVo J_O) J+ otherwise.
    Matrix6 M = Matrix6::Identity();
    Eigen::Matrix<double, 6, Eigen::Dynamic> K;  // General: J_S - sVo J_O
    if (slot.motion == SensorSlot::Motion::General) {
      K = plant_.frame_jacobian(slot.frame);
      if (slot.object >= 0)
        K.noalias() -= twist_transform(inverse(world_.wMf(slot.frame)) * world_.wMf(slot.object)) *
                       plant_.frame_jacobian(slot.object);
      if (J_pinv.rows() == 0) J_pinv = pseudo_inverse(plant_.model_jacobian());
      M = K * J_pinv;
    } else if (slot.frame != control_frame_) {
      M = twist_transform(inverse(world_.wMf(slot.frame)) * wMc);
      if (slot.motion == SensorSlot::Motion::Object) M = -M;
    }
    // J_s = L M J, or L K when the sensor moves otherwise.
    const auto joint_rows = [&](const RowMajorL& L_c, const RowMajorL& L_s, RowMajorJ& J, int first) {
      if (!joint_space_) return;
      if (slot.motion == SensorSlot::Motion::General)
        J.middleRows(first, slot.k).noalias() = L_s * K;
      else
        J.middleRows(first, slot.k).noalias() = L_c.middleRows(first, slot.k) * J_plant;
    };
    if (slot.primary) {
      has_true_ = has_true_ && slot.has_L_true;
      s_.segment(row, slot.k) = slot.s;
      s_star_.segment(row, slot.k) = slot.s_star;
      L_hat_.middleRows(row, slot.k).noalias() = slot.L_hat * M;
      L_star_.middleRows(row, slot.k).noalias() = slot.L_star * M;
      if (slot.has_L_true) L_true_.middleRows(row, slot.k).noalias() = slot.L_true * M;
      joint_rows(L_hat_, slot.L_hat, J_s_, row);
      joint_rows(L_star_, slot.L_star, J_s_star_, row);
      for (int r = 0; r < slot.k; ++r) {
        e_(row + r) = wrap_angle(slot.s(r) - slot.s_star(r), slot.rows[static_cast<std::size_t>(r)].period);
        valid_[static_cast<std::size_t>(row + r)] = slot.valid[static_cast<std::size_t>(r)];
      }
      row += slot.k;
    } else {
      s2_.segment(row2, slot.k) = slot.s;
      L2_.middleRows(row2, slot.k).noalias() = slot.L_hat * M;
      joint_rows(L2_, slot.L_hat, J2_, row2);
      row2 += slot.k;
    }
  }
  return std::nullopt;
}

}  // namespace servosim::host
