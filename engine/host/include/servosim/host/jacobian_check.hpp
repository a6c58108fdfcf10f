// `servosim check --jacobian`: every sensor's interaction matrices against
// central differences of its own s, at the initial and at the desired
// configuration, on a user's scene. The differences are
// those of the shared core, servosim/jacobian_check.hpp (the plugin test kit
// uses the same one): s under the six twist generators of the sensor's own
// frame, wMs <- wMs exp(+-h xi_j), since a sensor's L multiplies that frame's
// twist, expressed in it (plugin_abi.h).
//
// What decides: L_true, when the plugin gives it, is the exact matrix and
// must match within the tolerance. L-hat is the controller's model (depth:
// desired or constant, model_intrinsics): its deviation is reported, and it
// decides only for a sensor that gives no L_true.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <string>
#include <vector>

#include "servosim/jacobian_check.hpp"
#include "servosim/math/types.hpp"

namespace servosim::host {

class Simulation;

struct JacobianOptions {
  double tolerance = 1e-5;  // largest relative error per row (jacobian::compare)
  double floor = 1e-6;      // compare's floor: rows smaller than this are compared absolutely
  double step = 1e-6;       // h of the central differences, m and rad
};

// Where a sensor is checked: the plant's pose when the Simulation was built,
// or the controlled frame's desired pose (as when s* is learned).
enum class CheckedAt { Initial, Desired };

// How one check ended.
enum class CheckOutcome {
  Pass,        // the judged matrix matches on every checked row
  Fail,        // a judged row is beyond the tolerance (or not finite)
  NotChecked,  // the measure failed, or no row was valid: no Jacobian to judge
};

// One matrix against the differences, on the rows that were checked.
struct MatrixCheck {
  bool given = false;            // L_true: the plugin gave it; L-hat: always
  bool judged = false;           // it decides the outcome
  Eigen::MatrixXd L;             // k x 6, as the plugin gave it
  jacobian::Comparison compare;  // checked rows only (RowError::row is the row of s)
  bool within = false;           // every checked row within the tolerance
};

// One sensor at one configuration.
struct SensorCheck {
  std::size_t sensor = 0;          // index in the scene
  std::string label;               // "sensors[0] (p)"
  std::string plugin;              // "camera_points"
  std::string frame;               // the sensor's frame, "camera"
  std::vector<std::string> names;  // feature names, "<sensor>_<row>"
  CheckedAt at = CheckedAt::Initial;
  CheckOutcome outcome = CheckOutcome::NotChecked;
  std::string problem;             // why it is NotChecked (or what is not finite), "" otherwise
  std::vector<int> unchecked_rows; // invalid at the configuration or at a perturbed pose
  Eigen::VectorXd s;               // k
  Eigen::MatrixXd numeric;         // k x 6 central differences
  MatrixCheck L_hat, L_true;
};

struct JacobianReport {
  JacobianOptions options;
  std::vector<SensorCheck> checks;  // per sensor: initial, then desired

  bool failed() const;    // some check is Fail
  bool complete() const;  // no check is NotChecked and no row went unchecked
};

// Checks every sensor of `sim`, a freshly built Simulation that has not
// stepped, at the initial and at the desired configuration. The plant is put
// back at its pose afterwards; the world is not stepped. Sensors of every
// role are checked, with L_true asked for.
JacobianReport check_jacobians(Simulation& sim, const JacobianOptions& options = {});

// The report for a reader: per sensor and configuration its features, the
// worst row of L_true and of L-hat (feature, twist column, analytic value,
// difference, relative error) and PASS / FAIL; then a one-line verdict.
// `verbose` adds the full matrices.
std::string format_jacobian_report(const JacobianReport& report, bool verbose = false);

}  // namespace servosim::host
