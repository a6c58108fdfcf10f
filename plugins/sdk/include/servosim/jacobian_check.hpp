// Checking an interaction matrix against finite differences of its features:
// the one implementation behind `servosim check --jacobian` and the plugin
// test kit (servosim/testkit.hpp). Header-only, Eigen and servosim's math types.
//
//   column j of L ~ (s(M exp(+h xi_j)) - s(M exp(-h xi_j))) / 2h
//
// where M is the pose of the sensor's frame and xi_j the j-th twist generator
// (v_x, v_y, v_z, w_x, w_y, w_z) in that frame: L multiplies the sensor
// frame's own twist (plugin_abi.h). The difference of a row that is an angle
// is wrapped by its period first. The error is O(h^2) plus rounding O(eps / h).
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "servosim/math/types.hpp"

namespace servosim::jacobian {

// Twist column names, in order.
inline const char* twist_name(int j) {
  static const char* const names[6] = {"v_x", "v_y", "v_z", "w_x", "w_y", "w_z"};
  return j >= 0 && j < 6 ? names[j] : "?";
}

// d wrapped into (-period/2, period/2]; period <= 0: d.
inline double wrap(double d, double period) {
  if (!(period > 0.0)) return d;
  d = std::fmod(d, period);
  if (d > 0.5 * period) d -= period;
  if (d <= -0.5 * period) d += period;
  return d;
}

// The k x 6 central differences. s_at(xi) measures s with the sensor frame
// moved by exp(xi) in its own frame (xi = +-h e_j) and returns it (k values);
// periods: one per row (0: not an angle), or empty.
template <typename MeasureAt>
Eigen::MatrixXd central_differences(MeasureAt&& s_at, int k, const std::vector<double>& periods, double h) {
  Eigen::MatrixXd L(k, 6);
  for (int j = 0; j < 6; ++j) {
    const Vector6 xi = h * Vector6::Unit(j);
    const Eigen::VectorXd plus = s_at(xi);
    const Eigen::VectorXd minus = s_at(Vector6(-xi));
    for (int r = 0; r < k; ++r) {
      const double period = r < static_cast<int>(periods.size()) ? periods[static_cast<std::size_t>(r)] : 0.0;
      L(r, j) = wrap(plus(r) - minus(r), period) / (2.0 * h);
    }
  }
  return L;
}

// The worst entry of one row, relative to the row's size.
struct RowError {
  int row = -1;
  int column = -1;        // 0..5, twist_name()
  double analytic = 0.0;  // L(row, column)
  double numeric = 0.0;   // the difference's
  double error = 0.0;     // |analytic - numeric| / scale
  double scale = 0.0;     // max(|L row|_inf, |difference row|_inf, floor)
};

struct Comparison {
  std::vector<RowError> rows;  // one per row
  // The row with the largest relative error (rows must not be empty).
  const RowError& worst() const {
    return *std::max_element(rows.begin(), rows.end(),
                             [](const RowError& a, const RowError& b) { return a.error < b.error; });
  }
  bool within(double tol) const {
    for (const RowError& r : rows)
      if (!(r.error <= tol)) return false;  // a NaN fails
    return true;
  }
};

// Row by row: the largest |analytic - numeric| over the row's columns (the
// columns both matrices have),
// relative to max(|analytic row|_inf, |numeric row|_inf, floor). `floor`
// keeps rows that are (nearly) zero from dividing by zero: errors there are
// absolute, in the units of the features.
inline Comparison compare(const Eigen::MatrixXd& analytic, const Eigen::MatrixXd& numeric, double floor = 1e-6) {
  Comparison out;
  const Eigen::Index k = std::min(analytic.rows(), numeric.rows());
  const Eigen::Index cols = std::min(analytic.cols(), numeric.cols());
  for (Eigen::Index r = 0; r < k; ++r) {
    RowError e;
    e.row = static_cast<int>(r);
    e.scale = std::max({analytic.row(r).cwiseAbs().maxCoeff(), numeric.row(r).cwiseAbs().maxCoeff(), floor});
    e.error = -1.0;
    for (Eigen::Index c = 0; c < cols; ++c) {
      const double d = std::abs(analytic(r, c) - numeric(r, c)) / e.scale;
      if (d > e.error || std::isnan(d)) {
        e.error = std::isnan(d) ? std::numeric_limits<double>::quiet_NaN() : d;
        e.column = static_cast<int>(c);
        e.analytic = analytic(r, c);
        e.numeric = numeric(r, c);
        if (std::isnan(d)) break;
      }
    }
    out.rows.push_back(e);
  }
  return out;
}

}  // namespace servosim::jacobian
