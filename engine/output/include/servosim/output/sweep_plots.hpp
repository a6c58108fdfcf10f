// PNG plots of a sweep's results (docs/sweep-plots.md): the convergence
// domain of each control law, the iterations its converged runs took, and
// the failure modes along a varied column. Drawn like a run's plots
// (plots.hpp): PLplot in a child process, one PNG per plot, each written
// whole or not at all.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "servosim/output/plots.hpp"
#include "servosim/output/sweep_results.hpp"

namespace servosim::output {

// File names written by write_sweep_plots() into its directory.
namespace sweep_plot_files {
inline constexpr const char* convergence_domain = "convergence_domain.png";
inline constexpr const char* iterations = "iterations.png";
inline constexpr const char* outcomes = "outcomes.png";
}  // namespace sweep_plot_files

// How the samples are grouped along a varied column: one bin per distinct
// value when there are at most kMaxDistinct of them, else kEqualBins bins
// of equal width from the smallest value to the largest.
struct SweepBins {
  static constexpr std::size_t kMaxDistinct = 50;
  static constexpr std::size_t kEqualBins = 20;

  bool distinct = true;         // one bin per distinct value
  std::vector<double> centers;  // each bin's abscissa: its value, or its middle; increasing
  std::vector<double> edges;    // equal bins: centers.size() + 1 edges, the last bin closed; distinct: empty
  // The bin holding v; centers.size() for a value outside every bin (NaN,
  // or one not among the values the bins were made from).
  std::size_t index(double v) const;
};

// The bins of `values` (non-finite values are ignored; none left: no bin).
SweepBins sweep_bins(const std::vector<double>& values);

struct SweepPlotSpec {
  std::string title;  // prefixed to every plot's title ("<title>: convergence domain"); may be empty
  int width_px = 900, height_px = 700;
  // The varied column of the convergence domain and outcomes plots; empty:
  // the first of the table's varied columns that takes more than one value.
  // When the column takes fewer than two values (or none varies), these
  // plots draw one bar per scene instead.
  std::string column;
  bool convergence_domain = true;  // convergence_domain.png: success rate per bin, per scene, Wilson 95 %
  bool iterations = true;          // iterations.png: histogram of the converged runs' iterations, per scene
  bool outcomes = true;            // outcomes.png: the outcomes' fractions per bin, one panel per scene
};

// The varied column the plots of `table` are drawn against, as
// SweepPlotSpec::column says: an index into table.varied_columns, or
// table.varied_columns.size() when none varies (one bar per scene).
// Throws std::invalid_argument when spec.column names no varied column.
std::size_t sweep_plot_column(const SweepTable& table, const SweepPlotSpec& spec);

// Writes the enabled plots into `dir` (created if missing), as write_plots()
// does: each file whole or not at all, a failed plot in `failures` with no
// file of its name left, nothing printed. Scenes appear in the order of
// their first row. A table with no rows draws nothing: each enabled plot
// gets a warning and any file of its name from an earlier sweep is removed.
// Throws std::invalid_argument, before drawing anything, when the size is
// outside 100..10000 px or spec.column is not a varied column of the table.
// Safe to call from several threads.
[[nodiscard]] PlotResult write_sweep_plots(const SweepTable& table, const SweepPlotSpec& spec,
                                           const std::string& dir);

}  // namespace servosim::output
