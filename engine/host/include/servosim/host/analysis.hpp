// `servosim analyze`: the task at a configuration, as the chapter analyses
// it (docs/analyze.md): s, s*, the stacked L-hat and L_true with their rank,
// singular values and condition number; the virtual link Ker L [6.87] at a
// chosen point [6.6] and its name in Fig. 6.20; the stability products of
// [6.66], [6.68], [6.81], [6.83] for the scene's law and its model errors;
// the three-point singularity cylinder (Fig. 6.9) of each camera_points
// sensor. Everything in the control frame, as the controller sees it.
//
// At the initial and the desired configuration and at any other pose of the
// control frame (a run's log.csv, poses_from_log()): the plant is placed
// there, every sensor measures as in a run, the controller computes its
// control matrix D once (its command is not applied), and the plant is put
// back. The world is not stepped: moving targets stay where they start.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "servosim/math/types.hpp"
#include "servosim/vs/stability_conditions.hpp"
#include "servosim/vs/three_point_singularity.hpp"
#include "servosim/vs/virtual_link.hpp"

namespace servosim::host {

class Simulation;

// An error a user causes (a log that is not a run's of this scene), in our words.
struct AnalysisError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Where the task is analysed: the control frame's pose in the world.
struct AnalysisPose {
  std::string label;          // "initial", "desired", "iteration 12"
  std::int64_t iteration = -1;  // the log's iteration; -1: not from a log
  Pose wMc = Pose::Identity();
};

// One stacked matrix (k x 6, control frame).
struct MatrixSummary {
  bool given = false;
  MatrixX L;
  Eigen::VectorXd singular_values;  // of L as it is, largest first
  // By the project's singularity test, task_rank_and_condition(): rows scaled to unit norm.
  int rank = 0;
  double cond = std::numeric_limits<double>::infinity();
};

struct CylinderReport {
  std::string sensor;  // "sensors[0] (p)"
  std::string target;
  ThreePointSingularity singularity;  // of the target's points 0, 1, 2 in the sensor's camera frame
};

struct ConfigurationAnalysis {
  AnalysisPose at;
  std::string problem;  // a measure failed here: only `at` and this are set
  std::vector<std::string> names;  // feature names, as log.csv's s_<name>
  VectorX s, s_star;
  MatrixSummary L_hat, L_true;
  MatrixX L_hat_star;  // the model at s* (the law [6.77]-[6.79])
  // The kernel: of L_true when every sensor gives it, else of L-hat, at the
  // point P, twists in the control frame's axes.
  std::string kernel_of;      // "L_true" or "L_hat"
  Vector3 point_c = Vector3::Zero();  // P in the control frame
  VirtualLink link;           // centre: Q - P in the control frame's axes
  Vector3 centre_point = Vector3::Zero();  // Q in the point's frame (analysis report's point_frame)
  MatrixX kernel_echelon;     // the kernel in the chapter's form ([6.89], [6.106])
  // The controller's control matrix D (v = -lambda D e), the C of [6.66].
  bool has_D = false;
  MatrixX D;
  std::string controller_problem;  // why there is no D
  std::vector<StabilityCondition> stability;
  // D L_true, as log.csv's stability_min_eig reports it (diagnostics.hpp); NaN without D or L_true.
  double logged_stability = std::numeric_limits<double>::quiet_NaN();
  std::vector<CylinderReport> cylinders;
};

struct AnalysisReport {
  std::string scene;          // its name
  std::string control_frame;  // the frame whose twist the controller commands
  std::string point_frame;    // where the point's coordinates are: a target's body, or the control frame
  Vector3 point = Vector3::Zero();
  std::vector<ConfigurationAnalysis> configurations;  // initial, desired, then the logged poses
};

// The control frame's poses logged in a run's log.csv (cam_x..cam_tuz, per
// row, with its iteration). Throws AnalysisError naming the file when it
// cannot be read, lacks a column, or is not a log of `sim`'s scene (its
// features' s_<name> columns).
std::vector<AnalysisPose> poses_from_log(const std::string& path, const Simulation& sim);

// Analyses `sim` (freshly built, not stepped) at the initial and the desired
// configuration, then at each of `along`. `at`: the point P, in the body
// frame of the scene's first target (the control frame if it has none);
// default its origin.
AnalysisReport analyze(Simulation& sim, const std::optional<Vector3>& at = std::nullopt,
                       const std::vector<AnalysisPose>& along = {});

// For a reader: the initial and desired configurations in full, the logged
// ones a line each.
std::string format_analysis(const AnalysisReport& report);

// The whole report as JSON (docs/analyze.md lists the keys).
std::string analysis_json(const AnalysisReport& report);

}  // namespace servosim::host
