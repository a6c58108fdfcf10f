#include "servosim/host/analysis.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "servosim/host/diagnostics.hpp"
#include "servosim/math/linalg.hpp"
#include "servosim/math/se3.hpp"
#include "servosim/math/theta_u.hpp"
#include "servosim/math/twist_transform.hpp"
#include "servosim/output/log_columns.hpp"
#include "servosim/output/run_log.hpp"
#include "simulation_impl.hpp"

namespace servosim::host {

// The run's state, for analyze() (simulation.hpp names it a friend).
struct AnalysisAccess {
  static Simulation::Impl& impl(Simulation& sim) { return *sim.impl_; }
  static const Simulation::Impl& impl(const Simulation& sim) { return *sim.impl_; }
};

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

MatrixSummary summarize(const MatrixX& L) {
  MatrixSummary m;
  m.given = true;
  m.L = L;
  m.singular_values = singular_values(L);
  const RankAndCondition rc = task_rank_and_condition(L);
  m.rank = rc.rank;
  m.cond = rc.cond;
  return m;
}

std::vector<std::string> primary_names(const SensorStack& stack) {
  std::vector<std::string> names;
  for (const SensorSlot& slot : stack.slots())
    if (slot.primary) names.insert(names.end(), slot.names.begin(), slot.names.end());
  return names;
}

// The controller's D at the measured task, with the input a run gives it
// (Simulation::Impl::call_controller, as an iteration calls it); its command
// is not applied.
void control_matrix(Simulation::Impl& impl, std::int64_t iteration, ConfigurationAnalysis& c) {
  SensorStack& sensors = impl.sensors;
  const double lambda = impl.scene.controller.gain.at(sensors.e().norm());
  impl.D.setZero();
  servosim_controller_output out{};
  const servosim_status st = impl.call_controller(lambda, iteration < 0 ? 0 : iteration, out);
  const RowMajorD& D = impl.D;
  if (st != SERVOSIM_OK) {
    c.controller_problem = std::string(st == SERVOSIM_SINGULAR ? "the controller finds the task singular here"
                                                               : "the controller fails here") +
                           ": " + impl.controller->last_error();
    return;
  }
  if (out.has_D == 0) {
    c.controller_problem = "the controller '" + impl.scene.controller.plugin + "' gives no control matrix D";
    return;
  }
  if (!D.allFinite()) {
    c.controller_problem = "the controller's control matrix D is not finite here";
    return;
  }
  c.has_D = true;
  c.D = D;
  c.logged_stability = impl.stability(D);
}

// The first three points of each camera_points sensor's target (>= 3 points), in its camera's frame.
void cylinders(const Simulation::Impl& impl, ConfigurationAnalysis& c) {
  for (const SensorSlot& slot : impl.sensors.slots()) {
    if (!slot.primary || slot.spec->plugin != "camera_points") continue;
    std::string target_name;
    for (const scene::PluginParam& p : slot.spec->params)
      if (p.key == "target") target_name = p.value;
    for (const scene::Target& t : impl.scene.targets) {
      if (t.name != target_name || t.kind != scene::Target::Kind::Points || t.points.size() < 3) continue;
      const Pose cMb = inverse(impl.world.wMf(slot.frame)) * impl.world.wMf(impl.world.frame_index(t.body));
      c.cylinders.push_back(
          {slot.label, t.name, three_point_singularity(cMb * t.points[0], cMb * t.points[1], cMb * t.points[2])});
    }
  }
}

ConfigurationAnalysis analyze_here(Simulation::Impl& impl, const AnalysisPose& at, int point_frame,
                                   const Vector3& point) {
  ConfigurationAnalysis c;
  c.at = at;
  SensorStack& sensors = impl.sensors;
  if (auto stopped = sensors.measure(at.iteration < 0 ? 0 : at.iteration, impl.time)) {
    c.problem = "cannot measure here (" + stopped->reason + "): " + stopped->message;
    return c;
  }
  c.names = primary_names(sensors);
  c.s = sensors.s();
  c.s_star = sensors.s_star();
  c.L_hat = summarize(sensors.L_hat());
  c.L_hat_star = sensors.L_star();
  if (sensors.has_L_true()) c.L_true = summarize(sensors.L_true());

  // Ker L at P [6.87]: L_P = L_c cVp [6.6], p the point in the control frame (its axes kept, as [6.89]).
  const Pose wMc = impl.plant.control_pose();
  const Pose wMp = impl.world.wMf(point_frame);
  c.point_c = inverse(wMc) * (wMp * point);
  Pose cMp = Pose::Identity();
  cMp.translation() = c.point_c;
  c.kernel_of = c.L_true.given ? "L_true" : "L_hat";
  const MatrixX L_P = (c.L_true.given ? c.L_true.L : c.L_hat.L) * twist_transform(cMp);
  c.link = virtual_link(L_P);
  c.kernel_echelon = echelon_basis(c.link.kernel);
  c.centre_point = inverse(wMp) * (wMc * (c.point_c + c.link.centre));

  control_matrix(impl, at.iteration, c);
  StabilityInputs in;
  if (c.has_D) in.C = c.D;
  in.L_hat = c.L_hat.L;
  in.L_hat_star = c.L_hat_star;
  if (c.L_true.given) in.L_true = c.L_true.L;
  c.stability = stability_conditions(in);
  cylinders(impl, c);
  return c;
}

// ---- text

std::string num(double v, int precision = 6) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", precision, std::abs(v) < 1e-14 ? 0.0 : v);
  return buf;
}

std::string vec(const Eigen::VectorXd& x, int precision = 6) {
  std::string out = "(";
  for (Eigen::Index i = 0; i < x.size(); ++i) out += (i ? ", " : "") + num(x(i), precision);
  return out + ")";
}

const char* kTwistNames[6] = {"v_x", "v_y", "v_z", "w_x", "w_y", "w_z"};

void print_matrix(std::ostream& os, const std::string& indent, const MatrixX& M,
                  const std::vector<std::string>& row_names) {
  std::size_t width = 4;
  for (const auto& n : row_names) width = std::max(width, n.size());
  os << indent << std::string(width, ' ');
  for (int j = 0; j < 6; ++j) {
    char buf[32];
    std::snprintf(buf, sizeof buf, " %12s", kTwistNames[j]);
    os << buf;
  }
  os << "\n";
  for (Eigen::Index r = 0; r < M.rows(); ++r) {
    const std::string n = r < static_cast<Eigen::Index>(row_names.size()) ? row_names[static_cast<std::size_t>(r)] : "";
    os << indent << n << std::string(width - n.size(), ' ');
    for (Eigen::Index j = 0; j < M.cols(); ++j) {
      char buf[32];
      std::snprintf(buf, sizeof buf, " %12.5g", std::abs(M(r, j)) < 1e-14 ? 0.0 : M(r, j));
      os << buf;
    }
    os << "\n";
  }
}

// Twists (6 x n) as rows, one per basis vector.
void print_twists(std::ostream& os, const std::string& indent, const MatrixX& B) {
  std::vector<std::string> names;
  for (Eigen::Index j = 0; j < B.cols(); ++j) names.push_back("#" + std::to_string(j + 1));
  print_matrix(os, indent, B.transpose(), names);
}

std::string link_line(const VirtualLink& link) {
  std::ostringstream os;
  os << "N = " << link.N << ", T = " << link.T << ", R = " << link.R << ": " << link_name(link.name);
  if (link.name == LinkName::None) os << " (" << link.reason << ")";
  return os.str();
}

std::string pose_text(const Pose& wMc) {
  const Vector3 tu = theta_u_from_rotation(wMc.linear()) * (180.0 / M_PI);
  return "t = " + vec(wMc.translation()) + " m, theta u = " + vec(tu) + " deg";
}

void format_full(std::ostream& os, const AnalysisReport& r, const ConfigurationAnalysis& c) {
  os << "\n== " << c.at.label << " configuration: control frame '" << r.control_frame << "' at "
     << pose_text(c.at.wMc) << " in the world\n";
  if (!c.problem.empty()) {
    os << "  " << c.problem << "\n";
    return;
  }
  os << "  features (k = " << c.s.size() << "):\n";
  for (std::size_t i = 0; i < c.names.size(); ++i)
    os << "    " << c.names[i] << "  s = " << num(c.s(static_cast<Eigen::Index>(i)), 8)
       << "  s* = " << num(c.s_star(static_cast<Eigen::Index>(i)), 8) << "\n";
  for (const auto& [name, m] : {std::pair<const char*, const MatrixSummary*>{"L_hat", &c.L_hat},
                                std::pair<const char*, const MatrixSummary*>{"L_true", &c.L_true}}) {
    if (!m->given) {
      os << "  " << name << ": not given (a sensor gives no exact L_true)\n";
      continue;
    }
    os << "  " << name << " (control frame): rank " << m->rank << ", condition number " << num(m->cond)
       << " (rows scaled to unit norm), singular values " << vec(m->singular_values) << "\n";
    print_matrix(os, "    ", m->L, c.names);
  }
  const VirtualLink& k = c.link;
  os << "  virtual link: Ker " << c.kernel_of << " [6.87] at P = " << vec(r.point) << " in " << r.point_frame
     << " (" << vec(c.point_c) << " in the control frame), twists in the control frame's axes:\n";
  os << "    " << link_line(k) << "\n";
  if (k.N > 0) {
    os << "    basis (reduced row-echelon form):\n";
    print_twists(os, "      ", c.kernel_echelon);
    os << "    pure translations (Ker and omega = 0): " << k.T << "\n";
    if (k.T > 0) print_twists(os, "      ", echelon_basis(k.translations));
    os << "    pure rotations about axes through P (Ker and v = 0): " << k.rotations.cols() << "\n";
    if (k.rotations.cols() > 0) print_twists(os, "      ", echelon_basis(k.rotations));
    if (k.R > 0) {
      if (k.has_centre)
        os << "    the rotations' common point (nearest P, modulo the translations): " << vec(c.centre_point)
           << " in " << r.point_frame << "\n";
      else
        os << "    no common point of the rotations (residual " << num(k.centre_residual) << ")\n";
    }
  }
  os << "  stability, C = the controller's D";
  if (!c.has_D) os << " (none: " << c.controller_problem << ")";
  os << ", L = L_true, L_hat the model:\n";
  for (const StabilityCondition& s : c.stability) {
    os << "    " << s.equation << " " << s.product << ": ";
    if (!s.applicable)
      os << "not applicable: " << s.reason << "\n";
    else
      os << "smallest eigenvalue of the symmetric part " << num(s.min_eigenvalue) << ": "
         << (s.holds ? "> 0, the sufficient condition holds" : "<= 0, the sufficient condition does not hold")
         << "\n";
  }
  if (!std::isnan(c.logged_stability))
    os << "    as log.csv's stability_min_eig (D L_true or L_true D): " << num(c.logged_stability) << "\n";
  for (const CylinderReport& cy : c.cylinders) {
    const ThreePointSingularity& t = cy.singularity;
    os << "  singularity cylinder (Fig. 6.9) of " << cy.sensor << ", target '" << cy.target << "' points 0, 1, 2: ";
    if (!t.defined) {
      os << "the three points are aligned: no cylinder\n";
      continue;
    }
    os << "C is " << num(t.distance) << " m from it (" << num(t.axis_distance) << " m from its axis, radius "
       << num(t.radius) << " m); image points aligned: "
       << (!t.in_front ? "not judged (a point is behind the camera)" : t.aligned_in_image ? "yes" : "no") << "\n";
  }
}

// ---- JSON

using Json = nlohmann::ordered_json;

Json number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json vector_json(const Eigen::VectorXd& x) {
  Json a = Json::array();
  for (Eigen::Index i = 0; i < x.size(); ++i) a.push_back(number(x(i)));
  return a;
}

Json rows_json(const MatrixX& M) {
  Json a = Json::array();
  for (Eigen::Index r = 0; r < M.rows(); ++r) a.push_back(vector_json(M.row(r).transpose()));
  return a;
}

Json summary_json(const MatrixSummary& m) {
  if (!m.given) return nullptr;
  return Json{{"rows", rows_json(m.L)},
              {"rank", m.rank},
              {"singular_values", vector_json(m.singular_values)},
              {"condition_number", number(m.cond)}};
}

Json configuration_json(const ConfigurationAnalysis& c) {
  Json j;
  j["label"] = c.at.label;
  j["iteration"] = c.at.iteration >= 0 ? Json(c.at.iteration) : Json(nullptr);
  j["wMc"] = {{"translation", vector_json(c.at.wMc.translation())},
              {"theta_u", vector_json(theta_u_from_rotation(c.at.wMc.linear()))}};
  j["problem"] = c.problem.empty() ? Json(nullptr) : Json(c.problem);
  if (!c.problem.empty()) return j;
  j["features"] = c.names;
  j["s"] = vector_json(c.s);
  j["s_star"] = vector_json(c.s_star);
  j["L_hat"] = summary_json(c.L_hat);
  j["L_true"] = summary_json(c.L_true);
  j["L_hat_star"] = rows_json(c.L_hat_star);
  const VirtualLink& k = c.link;
  j["kernel"] = {{"of", c.kernel_of},
                 {"point_in_control_frame", vector_json(c.point_c)},
                 {"N", k.N},
                 {"T", k.T},
                 {"R", k.R},
                 {"link", link_name(k.name)},
                 {"reason", k.name == LinkName::None ? Json(k.reason) : Json(nullptr)},
                 {"basis", rows_json(c.kernel_echelon.transpose())},
                 {"orthonormal_basis", rows_json(k.kernel.transpose())},
                 {"translations", rows_json(k.translations.transpose())},
                 {"rotations", rows_json(k.rotations.transpose())},
                 {"rotation_centre", k.R > 0 && k.has_centre ? vector_json(c.centre_point) : Json(nullptr)},
                 {"rotation_centre_residual", k.R > 0 ? number(k.centre_residual) : Json(nullptr)}};
  j["control_matrix"] = {{"given", c.has_D},
                         {"D", c.has_D ? rows_json(c.D) : Json(nullptr)},
                         {"problem", c.has_D ? Json(nullptr) : Json(c.controller_problem)}};
  Json st = Json::array();
  for (const StabilityCondition& s : c.stability)
    st.push_back({{"equation", s.equation},
                  {"product", s.product},
                  {"applicable", s.applicable},
                  {"reason", s.applicable ? Json(nullptr) : Json(s.reason)},
                  {"min_eigenvalue", s.applicable ? number(s.min_eigenvalue) : Json(nullptr)},
                  {"holds", s.applicable ? Json(s.holds) : Json(nullptr)}});
  j["stability"] = st;
  j["logged_stability_min_eig"] = number(c.logged_stability);
  Json cy = Json::array();
  for (const CylinderReport& x : c.cylinders) {
    const ThreePointSingularity& t = x.singularity;
    cy.push_back({{"sensor", x.sensor},
                  {"target", x.target},
                  {"points", {0, 1, 2}},
                  {"defined", t.defined},
                  {"distance", t.defined ? number(t.distance) : Json(nullptr)},
                  {"axis_distance", t.defined ? number(t.axis_distance) : Json(nullptr)},
                  {"radius", t.defined ? number(t.radius) : Json(nullptr)},
                  {"plane_distance", t.defined ? number(t.plane_distance) : Json(nullptr)},
                  {"aligned_in_image", t.in_front ? Json(t.aligned_in_image) : Json(nullptr)},
                  {"image_alignment", t.in_front ? number(t.image_alignment) : Json(nullptr)}});
  }
  j["singularity_cylinder"] = cy;
  return j;
}

}  // namespace

std::vector<AnalysisPose> poses_from_log(const std::string& path, const Simulation& sim) {
  const Simulation::Impl& impl = AnalysisAccess::impl(sim);
  output::RunLog log;
  try {
    log = output::read_csv(path, {output::columns::iteration});
  } catch (const std::exception& e) {  // read_csv speaks our words: the file, the line, the column
    throw AnalysisError(std::string("--along: ") + e.what());
  }
  namespace col = output::columns;
  std::vector<std::string> needed = {col::iteration};
  for (const char* c : col::camera_position) needed.emplace_back(c);
  for (const char* c : col::camera_theta_u) needed.emplace_back(c);
  for (const std::string& n : primary_names(impl.sensors)) needed.push_back(col::s(n));
  for (const std::string& n : needed)
    if (!log.find(n))
      throw AnalysisError("--along '" + path + "': no column '" + n + "': expected the log.csv of a run of scene '" +
                          impl.scene.name + "' (docs/outputs.md)");
  std::vector<AnalysisPose> poses;
  for (std::size_t r = 0; r < log.num_rows(); ++r) {
    Vector3 t, tu;
    for (int i = 0; i < 3; ++i) {
      t(i) = log.at(r, col::camera_position[i]);
      tu(i) = log.at(r, col::camera_theta_u[i]);
    }
    const double it = log.at(r, col::iteration);
    if (!t.allFinite() || !tu.allFinite() || !std::isfinite(it))
      throw AnalysisError("--along '" + path + "': row " + std::to_string(r + 1) +
                          " has no finite pose (cam_x..cam_tuz) or iteration");
    AnalysisPose p;
    p.iteration = static_cast<std::int64_t>(it);
    p.label = "iteration " + std::to_string(p.iteration);
    p.wMc = pose_from_translation_theta_u(t, tu);
    poses.push_back(p);
  }
  return poses;
}

AnalysisReport analyze(Simulation& sim, const std::optional<Vector3>& at, const std::vector<AnalysisPose>& along) {
  Simulation::Impl& impl = AnalysisAccess::impl(sim);
  AnalysisReport report;
  report.scene = impl.scene.name;
  const int control = impl.plant.control_frame();
  report.control_frame = impl.world.frame_name(control);
  int point_frame = control;
  if (!impl.scene.targets.empty()) {
    const scene::Target& t = impl.scene.targets.front();
    point_frame = impl.world.frame_index(t.body);
    report.point_frame = "the body frame '" + t.body + "' of target '" + t.name + "'";
  } else {
    report.point_frame = "the control frame '" + report.control_frame + "'";
  }
  report.point = at.value_or(Vector3::Zero());

  const Eigen::VectorXd initial = impl.plant.save();
  std::vector<AnalysisPose> poses = {{"initial", -1, impl.plant.control_pose()},
                                     {"desired", -1, impl.world.wMf_desired(control)}};
  poses.insert(poses.end(), along.begin(), along.end());
  for (const AnalysisPose& p : poses) {
    if (&p == &poses.front())
      impl.plant.restore(initial);
    else
      impl.plant.place(p.wMc);
    report.configurations.push_back(analyze_here(impl, p, point_frame, report.point));
  }
  impl.plant.restore(initial);
  return report;
}

std::string format_analysis(const AnalysisReport& r) {
  std::ostringstream os;
  os << "analysis of scene '" << r.scene << "' (docs/analyze.md); twists (v, omega) of the control frame '"
     << r.control_frame << "'\n";
  const std::size_t full = std::min<std::size_t>(2, r.configurations.size());
  for (std::size_t i = 0; i < full; ++i) format_full(os, r, r.configurations[i]);
  if (r.configurations.size() > full) {
    os << "\n== along the log: iteration, rank of L_hat, cond, link, smallest symmetric eigenvalue of [6.66] "
          "[6.68] [6.81] [6.83] (-: not applicable), cylinder distance\n";
    for (std::size_t i = full; i < r.configurations.size(); ++i) {
      const ConfigurationAnalysis& c = r.configurations[i];
      os << "  " << c.at.iteration << ": ";
      if (!c.problem.empty()) {
        os << c.problem << "\n";
        continue;
      }
      os << "rank " << c.L_hat.rank << ", cond " << num(c.L_hat.cond, 4) << ", " << link_line(c.link) << ",";
      for (const StabilityCondition& s : c.stability) os << " " << (s.applicable ? num(s.min_eigenvalue, 4) : "-");
      for (const CylinderReport& cy : c.cylinders)
        os << ", cylinder " << (cy.singularity.defined ? num(cy.singularity.distance, 4) : "-") << " m";
      os << "\n";
    }
  }
  return os.str();
}

std::string analysis_json(const AnalysisReport& r) {
  Json j;
  j["format"] = "servosim-analysis";
  j["version"] = 1;
  j["scene"] = r.scene;
  j["control_frame"] = r.control_frame;
  j["point"] = {{"frame", r.point_frame}, {"coordinates", vector_json(r.point)}};
  j["tolerances"] = {{"rank", kDefaultRankTolerance},
                     {"link", kLinkTolerance},
                     {"image_alignment", kImageAlignmentTolerance}};
  Json cs = Json::array();
  for (const ConfigurationAnalysis& c : r.configurations) cs.push_back(configuration_json(c));
  j["configurations"] = cs;
  return j.dump(2) + "\n";
}

}  // namespace servosim::host
