// Drawing helpers shared by the PNG plots of a run (plots.cpp) and of a sweep
// (sweep_plots.cpp). Internal to engine/output; used only inside a plotting
// child, on the current PlotStream (plplot_stream.hpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <plplot.h>

#include <filesystem>
#include <system_error>

#include "plot_process.hpp"
#include "plplot_stream.hpp"
#include "servosim/output/plots.hpp"

namespace servosim::output::detail {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Larger magnitudes are left out of the plots (with a warning): PLplot's axes
// and ticks overflow near the end of the double range, and no value that
// large means anything on a plot.
inline constexpr double kMaxPlotted = 1e150;

// --------------------------------------------------------------- data --

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  void add(const std::vector<double>& vs) {
    for (double v : vs) add(v);
  }
  void add(const Range& r) {
    add(r.lo);
    add(r.hi);
  }
  bool valid() const { return lo <= hi; }
  double span() const { return hi - lo; }
};

// A range with margins, never empty or of zero width.
inline Range padded(Range r, double fraction = 0.05) {
  if (!r.valid()) return Range{-1.0, 1.0};
  double span = r.span();
  if (span <= 1e-12 * std::max(1.0, std::abs(r.lo))) {
    const double half = std::max(std::abs(r.lo) * 0.1, 1e-3);
    return Range{r.lo - half, r.hi + half};
  }
  return Range{r.lo - fraction * span, r.hi + fraction * span};
}

// "'a', 'b', 'c' and 2 more"
inline std::string listed(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size() && i < 4; ++i) out += (i ? ", '" : "'") + names[i] + "'";
  if (names.size() > 4) out += " and " + std::to_string(names.size() - 4) + " more";
  return out;
}

// Text for PLplot: '#' starts an escape there.
inline std::string plain(const std::string& s) {
  std::string out;
  for (char c : s) {
    out += c;
    if (c == '#') out += '#';
  }
  return out;
}

// ------------------------------------------------------------- drawing --

inline void color(int index) { plcol0(index); }

// Draws y(x) as lines, broken where a value is not finite.
inline void draw_series(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = std::min(x.size(), y.size());
  std::size_t i = 0;
  while (i < n) {
    while (i < n && !(std::isfinite(x[i]) && std::isfinite(y[i]))) ++i;
    const std::size_t start = i;
    while (i < n && std::isfinite(x[i]) && std::isfinite(y[i])) ++i;
    const auto count = static_cast<PLINT>(i - start);
    if (count >= 2)
      plline(count, x.data() + start, y.data() + start);
    else if (count == 1)
      plstring(1, x.data() + start, y.data() + start, "·");
  }
}

inline void mark(double x, double y, const char* symbol, double scale = 1.0) {
  if (!std::isfinite(x) || !std::isfinite(y)) return;
  plschr(0.0, scale);
  plstring(1, &x, &y, symbol);
  plschr(0.0, 1.0);
}

// Page layout shared by the 2-D plots: a viewport leaving room on the right
// for the legend.
inline constexpr double kVpLeft = 0.10, kVpRight = 0.80, kVpBottom = 0.11, kVpTop = 0.90;

inline void start_page() {
  pladv(0);
  plschr(0.0, 1.0);
}

inline void title(const std::string& text) {
  color(kForeground);
  plschr(0.0, 1.25);
  plmtex("t", 2.0, 0.5, 0.5, text.c_str());
  plschr(0.0, 1.0);
}

// Grid in light gray, then the frame, ticks and labels in black.
inline void axes(const char* xopt, const char* yopt, const std::string& xlabel, const std::string& ylabel) {
  color(kGrid);
  pllsty(1);
  plwidth(1.0);
  plbox("g", 0.0, 0, "g", 0.0, 0);
  color(kForeground);
  plbox(xopt, 0.0, 0, yopt, 0.0, 0);
  plmtex("b", 3.0, 0.5, 0.5, xlabel.c_str());
  plmtex("l", 5.0, 0.5, 0.5, ylabel.c_str());
  plwidth(1.5);
}

struct LegendEntry {
  std::string text;
  int color = kForeground;
  bool line = true;
  int line_style = 1;
  const char* symbol = nullptr;  // drawn instead of / on the line
  double symbol_scale = 1.0;
  bool box = false;  // a filled box of the color (a bar's), before the line and symbol
};

inline void legend(const std::vector<LegendEntry>& entries, PLINT position, double x = 0.0, double y = 0.0,
                   int columns = 1, double text_scale = 0.9) {
  if (entries.empty()) return;
  const auto n = static_cast<PLINT>(entries.size());
  std::vector<PLINT> opt(n), text_colors(n), line_colors(n), line_styles(n), symbol_colors(n), symbol_numbers(n);
  std::vector<PLINT> box_colors(n), box_patterns(n);
  std::vector<PLFLT> line_widths(n), symbol_scales(n), box_scales(n), box_line_widths(n);
  std::vector<const char*> texts(n), symbols(n);
  bool any_box = false;
  for (PLINT i = 0; i < n; ++i) {
    const LegendEntry& e = entries[i];
    opt[i] = (e.line ? PL_LEGEND_LINE : 0) | (e.symbol ? PL_LEGEND_SYMBOL : 0) | (e.box ? PL_LEGEND_COLOR_BOX : 0);
    if (opt[i] == 0) opt[i] = PL_LEGEND_NONE;
    any_box = any_box || e.box;
    text_colors[i] = kForeground;
    texts[i] = e.text.c_str();
    line_colors[i] = e.color;
    line_styles[i] = e.line_style;
    line_widths[i] = 2.0;
    symbol_colors[i] = e.color;
    symbol_scales[i] = e.symbol_scale;
    symbol_numbers[i] = 1;
    symbols[i] = e.symbol ? e.symbol : "";
    box_colors[i] = e.color;
    box_patterns[i] = 0;  // solid
    box_scales[i] = 0.8;
    box_line_widths[i] = 1.0;
  }
  const PLINT rows = (n + columns - 1) / columns;
  PLFLT width = 0, height = 0;
  pllegend(&width, &height, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX, position, x, y, 0.06, kBackground,
           kMuted, 1, rows, columns, n, opt.data(), 0.8, text_scale, 2.2, 0.0, text_colors.data(), texts.data(),
           any_box ? box_colors.data() : nullptr, any_box ? box_patterns.data() : nullptr,
           any_box ? box_scales.data() : nullptr, any_box ? box_line_widths.data() : nullptr, line_colors.data(),
           line_styles.data(), line_widths.data(), symbol_colors.data(), symbol_scales.data(), symbol_numbers.data(),
           symbols.data());
}

inline const PLINT kOutsideRight = PL_POSITION_RIGHT | PL_POSITION_OUTSIDE | PL_POSITION_VIEWPORT;

// Runs the plot jobs (run_plot_jobs: in a child process) into `dir`,
// created if missing, as a PlotResult; `who` starts the messages
// ("write_plots").
inline PlotResult run_plots_into(const std::string& dir, const std::vector<PlotJob>& jobs, const std::string& who) {
  PlotResult result;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    for (const PlotJob& job : jobs)
      result.failures.push_back({job.path, who + ": the " + job.what + " ('" + job.path +
                                               "') was not written: cannot create the folder '" + dir +
                                               "': " + ec.message()});
    return result;
  }
  const std::vector<PlotOutcome> outcomes = run_plot_jobs(jobs);
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const PlotOutcome& o = outcomes[i];
    if (o.written)
      result.written.push_back(jobs[i].path);
    else
      result.failures.push_back({jobs[i].path, o.error});
    for (const std::string& w : o.warnings) result.warnings.push_back({jobs[i].path, w});
  }
  return result;
}

}  // namespace servosim::output::detail
