#include "servosim/host/jacobian_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "servosim/math/se3.hpp"
#include "simulation_impl.hpp"

namespace servosim::host {

namespace {

const char* configuration_name(CheckedAt at) { return at == CheckedAt::Initial ? "initial pose" : "desired pose"; }

// A perturbed measure that failed: ends the check of one sensor at one configuration.
struct MeasureFailed {
  std::string message;
};

std::string status_message(servosim_status st, const std::string& plugin_message) {
  const char* what = st == SERVOSIM_FEATURE_LOST ? "feature lost" : "error";
  return std::string(what) + (plugin_message.empty() ? "" : ": " + plugin_message);
}

// The rows of `all` that were checked.
jacobian::Comparison keep_rows(const jacobian::Comparison& all, const std::vector<uint8_t>& checked) {
  jacobian::Comparison out;
  for (const jacobian::RowError& r : all.rows)
    if (checked[static_cast<std::size_t>(r.row)]) out.rows.push_back(r);
  return out;
}

bool all_finite(const Eigen::MatrixXd& L, const std::vector<uint8_t>& checked) {
  for (Eigen::Index r = 0; r < L.rows(); ++r)
    if (checked[static_cast<std::size_t>(r)] && !L.row(r).allFinite()) return false;
  return true;
}

// Where the first non-finite value of a checked row of M is (sensor_stack.hpp's message).
std::string non_finite(const SensorSlot& slot, const char* buffer, Eigen::MatrixXd M,
                       const std::vector<uint8_t>& checked) {
  for (Eigen::Index r = 0; r < M.rows(); ++r)
    if (!checked[static_cast<std::size_t>(r)]) M.row(r).setZero();
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = M;
  return first_non_finite(slot.spec->name, buffer, rows.data(), static_cast<int>(M.rows()),
                          static_cast<int>(M.cols()), slot.names);
}

// One sensor, with the plant's control frame where it is now (and put back there after each perturbation).
SensorCheck check_one(Simulation::Impl& impl, std::size_t i, CheckedAt at, const JacobianOptions& options) {
  SensorStack& stack = impl.sensors;
  const SensorSlot& slot = stack.slots()[i];
  const int k = slot.k;
  SensorCheck c;
  c.sensor = i;
  c.label = slot.label;
  c.plugin = slot.spec->plugin;
  c.frame = impl.world.frame_name(slot.frame);
  c.names = slot.names;
  c.at = at;

  // A sensor that measures from rendered pixels has no derivative at h:
  // its s moves in steps of the pixels' quantization (docs/design.md, "Rendering").
  for (const scene::PluginParam& p : slot.spec->params)
    if (p.key == "mode" && p.value == "rendered") {
      std::ostringstream os;
      os << "measured from rendered pixels (mode: rendered): its finite differences at h = " << options.step
         << " are the pixels' quantization, not L; check the scene in mode: ideal";
      c.problem = os.str();
      return c;
    }
  const auto measure = [&]() {
    return stack.measure_slot(i, SERVOSIM_AT_CURRENT, SERVOSIM_FOR_S, -1, impl.time, true);
  };
  const servosim_status st = measure();
  if (st != SERVOSIM_OK) {
    c.problem = "cannot measure: " + status_message(st, slot.instance->last_error());
    return c;
  }
  c.s = slot.s;
  c.L_hat.given = true;
  c.L_hat.L = slot.L_hat;
  c.L_true.given = slot.has_L_true;
  if (c.L_true.given) c.L_true.L = slot.L_true;
  std::vector<uint8_t> checked(slot.valid.begin(), slot.valid.end());
  if (!all_finite(c.s, checked)) {
    c.problem = non_finite(slot, "s", c.s, checked);
    return c;
  }

  // s with the sensor frame at oMs exp(xi) relative to what it observes.
  // A sensor moved with the control frame: the control frame at
  // wMc' = wMc cMs exp(xi) sMc, cMs constant (the sensor's camera is the
  // controlled one or carried by it). An object moved with it, the sensor
  // still (eye-to-hand): the object at wMs exp(-xi) sMo, so the control frame
  // at wMc' = wMs exp(-xi) sMc.
  if (slot.motion == SensorSlot::Motion::General) {
    c.problem = "the sensor's frame and what it observes move otherwise than rigidly with the control frame: "
                "their relative motion cannot be set through it";
    return c;
  }
  const bool moves_object = slot.motion == SensorSlot::Motion::Object;
  const Pose wMc = impl.plant.control_pose();
  const Pose wMs = impl.world.wMf(slot.frame);
  const Eigen::VectorXd state = impl.plant.save();
  const bool own = slot.frame == impl.plant.control_frame();
  const Pose cMs = own ? Pose::Identity() : inverse(wMc) * wMs;
  const Pose sMc = inverse(cMs);
  int perturbation = 0;
  const auto s_at = [&](const Vector6& xi) {
    const int column = perturbation / 2;
    const char sign = perturbation % 2 == 0 ? '+' : '-';
    ++perturbation;
    impl.plant.place(moves_object ? Pose(wMs * se3_exp(-xi) * sMc)
                     : own        ? Pose(wMc * se3_exp(xi))
                                  : Pose(wMc * cMs * se3_exp(xi) * sMc));
    const servosim_status pst = measure();
    impl.plant.restore(state);
    if (pst != SERVOSIM_OK) {
      std::ostringstream os;
      os << "cannot measure with the sensor frame moved by " << sign << "h along " << jacobian::twist_name(column)
         << " (h = " << options.step << "): " << status_message(pst, slot.instance->last_error());
      throw MeasureFailed{os.str()};
    }
    for (int r = 0; r < k; ++r)
      if (!slot.valid[static_cast<std::size_t>(r)]) checked[static_cast<std::size_t>(r)] = 0;
    return Eigen::VectorXd(slot.s);
  };
  std::vector<double> periods;
  for (const auto& row : slot.rows) periods.push_back(row.period);
  try {
    c.numeric = jacobian::central_differences(s_at, k, periods, options.step);
  } catch (const MeasureFailed& e) {
    c.problem = e.message;
    return c;
  }

  for (int r = 0; r < k; ++r)
    if (!checked[static_cast<std::size_t>(r)]) c.unchecked_rows.push_back(r);
  if (c.unchecked_rows.size() == static_cast<std::size_t>(k)) {
    c.problem = "no feature is valid here";
    return c;
  }
  if (!all_finite(c.numeric, checked)) {
    c.problem = "s is not finite at a perturbed pose";
    return c;
  }

  // L_true is the exact matrix; L-hat the model, judged only without L_true.
  c.L_true.judged = c.L_true.given;
  c.L_hat.judged = !c.L_true.given;
  bool pass = true;
  for (MatrixCheck* m : {&c.L_hat, &c.L_true}) {
    if (!m->given) continue;
    m->compare = keep_rows(jacobian::compare(m->L, c.numeric, options.floor), checked);
    m->within = all_finite(m->L, checked) && m->compare.within(options.tolerance);
    if (m->judged) pass = m->within;
    if (m->judged && !all_finite(m->L, checked)) {
      c.problem = non_finite(slot, m == &c.L_true ? "L_true" : "L_hat", m->L, checked);
    }
  }
  c.outcome = pass ? CheckOutcome::Pass : CheckOutcome::Fail;
  return c;
}

// The worst checked row; compare.rows must not be empty. A NaN error is the worst.
const jacobian::RowError& worst(const jacobian::Comparison& c) {
  for (const jacobian::RowError& r : c.rows)
    if (std::isnan(r.error)) return r;
  return c.worst();
}

std::string number(double v, int precision = 6) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*g", precision, v);
  return buf;
}

void print_matrix(std::ostream& os, const char* title, const Eigen::MatrixXd& L,
                  const std::vector<std::string>& names) {
  std::size_t width = 0;
  for (const auto& n : names) width = std::max(width, n.size());
  os << "      " << title << ":\n      " << std::string(width, ' ');
  for (int j = 0; j < 6; ++j) {
    char buf[32];
    std::snprintf(buf, sizeof buf, " %13s", jacobian::twist_name(j));
    os << buf;
  }
  os << "\n";
  for (Eigen::Index r = 0; r < L.rows(); ++r) {
    const std::string& n = names[static_cast<std::size_t>(r)];
    os << "      " << n << std::string(width - n.size(), ' ');
    for (int j = 0; j < 6; ++j) {
      char buf[32];
      std::snprintf(buf, sizeof buf, " %13.6e", L(r, j));
      os << buf;
    }
    os << "\n";
  }
}

}  // namespace

bool JacobianReport::failed() const {
  return std::any_of(checks.begin(), checks.end(),
                     [](const SensorCheck& c) { return c.outcome == CheckOutcome::Fail; });
}

bool JacobianReport::complete() const {
  return std::all_of(checks.begin(), checks.end(), [](const SensorCheck& c) {
    return c.outcome != CheckOutcome::NotChecked && c.unchecked_rows.empty();
  });
}

JacobianReport check_jacobians(Simulation& sim, const JacobianOptions& options) {
  Simulation::Impl& impl = *sim.impl_;
  JacobianReport report;
  report.options = options;
  const Eigen::VectorXd initial = impl.plant.save();
  const Pose wMc_desired = impl.world.wMf_desired(impl.plant.control_frame());
  const std::size_t n = impl.sensors.slots().size();
  report.checks.resize(2 * n);  // per sensor: initial, then desired
  for (const CheckedAt at : {CheckedAt::Initial, CheckedAt::Desired}) {
    // At the desired pose as when s* is learned: the controlled frame placed there.
    if (at == CheckedAt::Initial)
      impl.plant.restore(initial);
    else
      impl.plant.place(wMc_desired);
    for (std::size_t i = 0; i < n; ++i)
      report.checks[2 * i + (at == CheckedAt::Initial ? 0 : 1)] = check_one(impl, i, at, options);
  }
  impl.plant.restore(initial);
  return report;
}

std::string format_jacobian_report(const JacobianReport& report, bool verbose) {
  std::ostringstream os;
  const double tol = report.options.tolerance;
  os << "Each sensor's L against central differences of s under the 6 twists of its own frame\n"
     << "(h = " << number(report.options.step) << ", tolerance " << number(tol)
     << " relative to the row's largest entry).\n";
  std::size_t last_sensor = static_cast<std::size_t>(-1);
  for (const SensorCheck& c : report.checks) {
    if (c.sensor != last_sensor) {
      last_sensor = c.sensor;
      os << "\n" << c.label << ": " << c.plugin << " in frame '" << c.frame << "', features";
      for (const auto& n : c.names) os << " " << n;
      os << "\n";
    }
    const char* verdict = c.outcome == CheckOutcome::Pass   ? "PASS"
                          : c.outcome == CheckOutcome::Fail ? "FAIL"
                                                            : "NOT CHECKED";
    os << "  " << configuration_name(c.at) << ": " << verdict;
    if (c.outcome != CheckOutcome::NotChecked && !c.unchecked_rows.empty())
      os << " on " << c.names.size() - c.unchecked_rows.size() << " of " << c.names.size() << " features";
    os << "\n";
    if (c.outcome == CheckOutcome::NotChecked) {
      os << "    " << c.problem << "\n";
      continue;
    }
    if (!c.unchecked_rows.empty()) {
      os << "    not checked (the plugin marks them invalid here or at a perturbed pose):";
      for (int r : c.unchecked_rows) os << " " << c.names[static_cast<std::size_t>(r)];
      os << "\n";
    }
    if (!c.problem.empty()) os << "    " << c.problem << "\n";
    for (const auto& [name, m] : {std::pair<const char*, const MatrixCheck*>{"L_true", &c.L_true},
                                  std::pair<const char*, const MatrixCheck*>{"L_hat ", &c.L_hat}}) {
      if (!m->given) {
        os << "    " << name << "  -      not given by the plugin: L_hat is judged\n";
        continue;
      }
      const char* tag = !m->judged ? "model" : m->within ? "ok   " : "FAIL ";
      const jacobian::RowError& w = worst(m->compare);
      os << "    " << name << "  " << tag << "  worst " << c.names[static_cast<std::size_t>(w.row)] << " / "
         << jacobian::twist_name(w.column) << ": " << number(w.analytic, 8) << " vs finite difference "
         << number(w.numeric, 8) << ", relative error " << number(w.error, 2) << "\n";
    }
    if (verbose) {
      if (c.L_true.given) print_matrix(os, "L_true", c.L_true.L, c.names);
      print_matrix(os, "L_hat", c.L_hat.L, c.names);
      print_matrix(os, "finite differences", c.numeric, c.names);
    }
  }

  os << "\nL_true, the plugin's exact matrix, must match. L_hat is the controller's model, judged only for a\n"
        "sensor without L_true: depth: desired or constant, or model_intrinsics, make it differ by design.\n"
        "At the desired pose L_hat is measured as s is; the run's L_hat* (measured for s*) may use the\n"
        "desired depth model.\n";

  std::size_t pass = 0, fail = 0, unchecked = 0;
  std::string first_fail;
  for (const SensorCheck& c : report.checks) {
    if (c.outcome == CheckOutcome::Pass && c.unchecked_rows.empty()) ++pass;
    if (c.outcome == CheckOutcome::NotChecked || !c.unchecked_rows.empty()) ++unchecked;
    if (c.outcome != CheckOutcome::Fail) continue;
    ++fail;
    if (!first_fail.empty()) continue;
    const MatrixCheck& m = c.L_true.judged ? c.L_true : c.L_hat;
    const jacobian::RowError& w = worst(m.compare);
    first_fail = c.label + " " + (c.L_true.judged ? "L_true" : "L_hat") + " at the " + configuration_name(c.at) +
                 ", " + c.names[static_cast<std::size_t>(w.row)] + " / " + jacobian::twist_name(w.column) +
                 ", relative error " + number(w.error, 2);
  }
  const std::size_t total = report.checks.size();
  if (fail > 0)
    os << "verdict: FAIL, " << fail << " of " << total << " checks beyond " << number(tol) << " (" << first_fail
       << ")";
  else if (unchecked > 0)
    os << "verdict: INCOMPLETE, " << unchecked << " of " << total
       << " checks could not judge every feature (see above); what was checked is within " << number(tol);
  else
    os << "verdict: PASS, " << total << " of " << total << " checks within " << number(tol);
  os << "\n";
  return os.str();
}

}  // namespace servosim::host
