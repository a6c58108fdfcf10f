#include "servosim/output/sweep_plots.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <system_error>
#include <utility>

#include <plplot.h>

#include "plot_helpers.hpp"
#include "plot_process.hpp"
#include "plplot_stream.hpp"

namespace servosim::output {

using detail::axes;
using detail::color;
using detail::draw_series;
using detail::kMaxPlotted;
using detail::kNaN;
using detail::kVpBottom;
using detail::kVpLeft;
using detail::kVpTop;
using detail::legend;
using detail::LegendEntry;
using detail::mark;
using detail::plain;
using detail::PlotStream;
using detail::Range;
using detail::start_page;
using Warnings = std::vector<std::string>;

std::size_t SweepBins::index(double v) const {
  if (!std::isfinite(v) || centers.empty()) return centers.size();
  if (distinct) {
    const auto it = std::lower_bound(centers.begin(), centers.end(), v);
    return it != centers.end() && *it == v ? static_cast<std::size_t>(it - centers.begin()) : centers.size();
  }
  if (v < edges.front() || v > edges.back()) return centers.size();
  // The bin whose [edge, next edge) holds v; the last one is closed.
  const auto it = std::upper_bound(edges.begin(), edges.end(), v);
  const auto i = static_cast<std::size_t>(it - edges.begin());
  return std::min(i == 0 ? 0 : i - 1, centers.size() - 1);
}

SweepBins sweep_bins(const std::vector<double>& values) {
  std::vector<double> sorted;
  for (double v : values)
    if (std::isfinite(v)) sorted.push_back(v);
  std::sort(sorted.begin(), sorted.end());
  sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
  SweepBins bins;
  if (sorted.size() <= SweepBins::kMaxDistinct) {
    bins.centers = std::move(sorted);
    return bins;
  }
  bins.distinct = false;
  const double lo = sorted.front(), hi = sorted.back();
  const double width = (hi - lo) / SweepBins::kEqualBins;
  for (std::size_t i = 0; i <= SweepBins::kEqualBins; ++i)
    bins.edges.push_back(i == SweepBins::kEqualBins ? hi : lo + width * static_cast<double>(i));
  for (std::size_t i = 0; i < SweepBins::kEqualBins; ++i) bins.centers.push_back(0.5 * (bins.edges[i] + bins.edges[i + 1]));
  return bins;
}

namespace {

// A finite value the plots can draw (kMaxPlotted, plot_helpers.hpp).
bool drawable(double v) { return std::isfinite(v) && std::abs(v) <= kMaxPlotted; }

std::vector<double> column_values(const SweepTable& table, std::size_t column) {
  std::vector<double> out;
  out.reserve(table.rows.size());
  for (const SweepRow& r : table.rows) {
    const double v = column < r.varied.size() ? r.varied[column] : kNaN;
    out.push_back(drawable(v) ? v : kNaN);
  }
  return out;
}

std::size_t distinct_finite(const std::vector<double>& values) {
  std::vector<double> v;
  for (double x : values)
    if (std::isfinite(x)) v.push_back(x);
  std::sort(v.begin(), v.end());
  return static_cast<std::size_t>(std::unique(v.begin(), v.end()) - v.begin());
}

// The outcomes a run stops with (the host's stop reasons), in the order they
// are stacked, with a color each that stays the same from sweep to sweep:
// green for success, red for the local minimum, gray for running out of
// iterations. Other outcomes follow, sorted by name, in the colors left.
struct KnownOutcome {
  const char* name;
  int series;
};
constexpr KnownOutcome kKnownOutcomes[] = {
    {"converged", 2},      {"local_minimum", 3}, {"singular_task", 4},  {"feature_lost", 1},
    {"diverged", 5},       {"joint_limit", 9},   {"max_iterations", 7}, {"max_time", 8},
    {"plugin_error", 6},   {"internal_error", 0},
};
constexpr const char* kConverged = "converged";

// Symbols for the scenes' curves, drawn by pango as the run plots' marks are;
// hollow, so that the marks of scenes with the same rate stay visible.
constexpr const char* kSceneMarks[] = {"○", "□", "△", "◇", "▽", "☆"};
constexpr int kNumSceneMarks = sizeof(kSceneMarks) / sizeof(kSceneMarks[0]);

// More scenes than this: the outcomes plot draws them all in one panel.
constexpr std::size_t kMaxOutcomePanels = 8;

// Everything the three plots count, once.
struct Tally {
  std::vector<std::string> scenes;    // in the order of their first row
  std::vector<std::string> outcomes;  // present in the table, stacking order
  std::vector<int> outcome_colors;
  bool by_column = false;  // else one bar per scene
  std::string column;      // its name, when by_column
  SweepBins bins;
  // counts[scene][bin][outcome]; one bin when !by_column.
  std::vector<std::vector<std::vector<std::size_t>>> counts;
  std::vector<std::vector<double>> converged_iterations;  // per scene
  std::vector<std::size_t> samples;                       // per scene, counted in `counts`
  std::size_t left_out = 0;  // rows with no drawable value of the column

  std::size_t num_bins() const { return by_column ? bins.centers.size() : 1; }
  std::size_t in_bin(std::size_t s, std::size_t b) const {
    std::size_t n = 0;
    for (std::size_t k : counts[s][b]) n += k;
    return n;
  }
  std::size_t converged_in_bin(std::size_t s, std::size_t b) const {
    const auto it = std::find(outcomes.begin(), outcomes.end(), kConverged);
    return it == outcomes.end() ? 0 : counts[s][b][static_cast<std::size_t>(it - outcomes.begin())];
  }
};

Tally tally(const SweepTable& table, std::size_t column) {
  Tally t;
  std::map<std::string, std::size_t> scene_index;
  std::vector<std::size_t> scene_of(table.rows.size());
  std::vector<std::string> names;
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    const SweepRow& r = table.rows[i];
    const std::string law = law_of(table, r);  // a scene with its varied plugin parameters
    const auto [it, fresh] = scene_index.emplace(law, t.scenes.size());
    if (fresh) t.scenes.push_back(law);
    scene_of[i] = it->second;
    if (std::find(names.begin(), names.end(), r.outcome) == names.end()) names.push_back(r.outcome);
  }
  // Laws of one scene that differ by their parameters only: named by the
  // parameters ("combination=mean, depth=current"), the legend kept short.
  const bool one_scene = std::all_of(table.rows.begin(), table.rows.end(),
                                     [&](const SweepRow& r) { return r.scene == table.rows.front().scene; });
  if (one_scene && !table.param_columns.empty() && !table.rows.empty())
    for (std::string& name : t.scenes) {
      const std::size_t prefix = table.rows.front().scene.size() + 2;  // "<scene> ["
      if (name.size() > prefix) name = name.substr(prefix, name.size() - prefix - 1);
    }
  for (const KnownOutcome& k : kKnownOutcomes)
    if (std::find(names.begin(), names.end(), k.name) != names.end()) {
      t.outcomes.emplace_back(k.name);
      t.outcome_colors.push_back(PlotStream::series(k.series));
    }
  std::vector<std::string> others;
  for (const std::string& n : names) {
    const bool known = std::any_of(std::begin(kKnownOutcomes), std::end(kKnownOutcomes),
                                   [&](const KnownOutcome& k) { return n == k.name; });
    if (!known) others.push_back(n);
  }
  std::sort(others.begin(), others.end());
  // Their colors: the series colors no present outcome has, then all of them again.
  std::vector<int> free_colors;
  for (int i = 0; i < detail::kNumSeries; ++i) {
    const int c = PlotStream::series(i);
    if (std::find(t.outcome_colors.begin(), t.outcome_colors.end(), c) == t.outcome_colors.end())
      free_colors.push_back(c);
  }
  for (int i = 0; i < detail::kNumSeries; ++i) free_colors.push_back(PlotStream::series(i));
  for (std::size_t i = 0; i < others.size(); ++i) {
    t.outcomes.push_back(others[i]);
    t.outcome_colors.push_back(free_colors[i % free_colors.size()]);
  }

  std::vector<double> values;
  if (column < table.varied_columns.size()) {
    values = column_values(table, column);
    t.by_column = distinct_finite(values) >= 2;
  }
  if (t.by_column) {
    t.column = table.varied_columns[column];
    t.bins = sweep_bins(values);
  }
  const std::size_t num_scenes = t.scenes.size();
  t.counts.assign(num_scenes, std::vector<std::vector<std::size_t>>(t.num_bins(),
                                                                   std::vector<std::size_t>(t.outcomes.size(), 0)));
  t.converged_iterations.assign(num_scenes, {});
  t.samples.assign(num_scenes, 0);
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    const SweepRow& r = table.rows[i];
    const std::size_t s = scene_of[i];
    if (r.outcome == kConverged) t.converged_iterations[s].push_back(static_cast<double>(r.iterations));
    const std::size_t b = t.by_column ? t.bins.index(values[i]) : 0;
    if (b >= t.num_bins()) {
      ++t.left_out;
      continue;
    }
    const auto o = static_cast<std::size_t>(std::find(t.outcomes.begin(), t.outcomes.end(), r.outcome) -
                                            t.outcomes.begin());
    ++t.counts[s][b][o];
    ++t.samples[s];
  }
  return t;
}

std::string titled(const SweepPlotSpec& spec, const std::string& what) {
  return spec.title.empty() ? what : plain(spec.title) + ": " + what;
}

std::string count_of(std::size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

// The x label of the binned plots: the column, and the bins when they are not its values.
std::string column_label(const Tally& t) {
  return plain(t.column) +
         (t.bins.distinct ? "" : " (" + std::to_string(t.bins.centers.size()) + " equal bins)");
}

void warn_left_out(const Tally& t, Warnings& warnings) {
  if (t.left_out > 0)
    warnings.push_back(count_of(t.left_out, "sample", "samples") + " with no finite value of '" + t.column +
                       "' left out");
}

// 1, 2 or 5 times a power of ten, at least x (> 0).
double nice_step(double x) {
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  for (const double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= x * (1 - 1e-12)) return m * p;
  return 10.0 * p;
}

// UTF-8 code points.
std::size_t chars(const std::string& text) {
  std::size_t n = 0;
  for (const char c : text) n += (static_cast<unsigned char>(c) & 0xC0) != 0x80;
  return n;
}

// The current character height as a fraction of the page's width and height.
struct CharSize {
  double of_width = 0, of_height = 0;
};
CharSize char_size() {
  PLFLT def_mm = 0, ht_mm = 0, x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  plgchr(&def_mm, &ht_mm);
  plgspa(&x0, &x1, &y0, &y1);
  return {ht_mm / std::max(1e-6, x1 - x0), ht_mm / std::max(1e-6, y1 - y0)};
}

// PLplot's sans characters are about 0.72 of their height wide: an estimate
// (PLplot measures no text for a caller), generous so that text fits.
constexpr double kCharWidth = 0.72;

// Where a plot's legend goes: on the right of the plot, or, when its
// texts are long and `may_go_below`, under the plot in up to two columns
// (long scene names would leave the plot a narrow strip). `right` and
// `bottom` are the plot's viewport's edges, as fractions of the page.
struct LegendLayout {
  double right = 0.80, bottom = kVpBottom;
  double text_scale = 0.9;
  bool below = false;
  int columns = 1;
};

LegendLayout layout_legend(const std::vector<LegendEntry>& entries, bool may_go_below) {
  std::size_t longest = 1;
  for (const LegendEntry& e : entries) longest = std::max(longest, chars(e.text));
  const CharSize ht = char_size();
  const auto text = [&](double scale) { return ht.of_width * kCharWidth * scale * static_cast<double>(longest); };
  LegendLayout l;
  // Beside: the offset and symbol column (fractions of the viewport), margins, the text.
  constexpr double kMinRight = 0.62, kMinRightShrunk = 0.55;
  l.right = std::min(0.80, 0.985 - 0.06 - ht.of_width * 2.5 - text(l.text_scale));
  if (l.right >= kMinRight) return l;
  if (!may_go_below) {
    const double room = 0.985 - kMinRightShrunk - 0.06 - 2.5 * ht.of_width;
    l.text_scale = std::clamp(room / text(1.0), 0.55, 0.9);
    l.right = std::max(kMinRightShrunk, 0.985 - 0.06 - ht.of_width * 2.5 - text(l.text_scale));
    return l;
  }
  // Below, across the page.
  l.below = true;
  l.right = 0.95;
  const double width = l.right - kVpLeft;
  const auto column = [&](double scale) { return 0.06 * width + ht.of_width * 2.0 + text(scale); };
  l.columns = entries.size() > 2 ? 2 : 1;
  l.text_scale = 0.9;
  while (l.columns * column(l.text_scale) > width && l.text_scale > 0.7) l.text_scale -= 0.05;
  if (l.columns * column(l.text_scale) > width) {
    l.columns = 1;
    l.text_scale = std::clamp(0.9 * width / column(0.9), 0.55, 0.9);
  }
  const auto rows = static_cast<double>((entries.size() + l.columns - 1) / l.columns);
  const double legend_height = ht.of_height * (l.text_scale * 2.2 * rows + 1.0);
  // Many long names: the plot keeps at least half the page's height.
  l.bottom = std::min(0.03 + legend_height + 4.5 * ht.of_height, 0.45);
  return l;
}

// Draws the legend where `l` says, beside or under the current viewport.
void place_legend(const std::vector<LegendEntry>& entries, const LegendLayout& l) {
  if (!l.below) {
    legend(entries, detail::kOutsideRight, 0.02, 0.0, 1, l.text_scale);
    return;
  }
  PLFLT x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  plgvpd(&x0, &x1, &y0, &y1);
  // Under the x axis' numbers and label.
  const double offset = 4.3 * char_size().of_height / std::max(1e-6, y1 - y0);
  legend(entries, PL_POSITION_BOTTOM | PL_POSITION_OUTSIDE | PL_POSITION_VIEWPORT, 0.0, offset, l.columns,
         l.text_scale);
}

// The title, centred on the page above the top of the plots and shrunk to
// the page's width.
void page_title(const std::string& text, double top = kVpTop) {
  plvpor(0.0, 1.0, kVpBottom, top);
  const double fit = 0.96 / (char_size().of_width * kCharWidth * static_cast<double>(std::max<std::size_t>(chars(text), 1)));
  color(detail::kForeground);
  plschr(0.0, std::clamp(fit, 0.6, 1.25));
  plmtex("t", 2.0, 0.5, 0.5, text.c_str());
  plschr(0.0, 1.0);
}

void fill_rect(double x0, double x1, double y0, double y1, int c) {
  if (!(y1 > y0) || !(x1 > x0)) return;
  const PLFLT xs[4] = {x0, x1, x1, x0}, ys[4] = {y0, y0, y1, y1};
  color(c);
  plpsty(0);
  plfill(4, xs, ys);
}

// A frame line around a bar, in the background color: stacked and grouped
// bars stay apart.
void outline_rect(double x0, double x1, double y0, double y1) {
  if (!(y1 > y0) || !(x1 > x0)) return;
  const PLFLT xs[5] = {x0, x1, x1, x0, x0}, ys[5] = {y0, y0, y1, y1, y0};
  color(detail::kBackground);
  plwidth(1.0);
  plline(5, xs, ys);
}

// The scenes' names under categorical bars at x = 0, 1, ..., shrunk to fit
// each bar's slot.
void scene_labels(const std::vector<std::string>& names, const Range& xw) {
  PLFLT def_mm = 0, ht_mm = 0, vx0 = 0, vx1 = 0, vy0 = 0, vy1 = 0;
  plgchr(&def_mm, &ht_mm);
  plgvpd(&vx0, &vx1, &vy0, &vy1);
  PLFLT sx0 = 0, sx1 = 0, sy0 = 0, sy1 = 0;
  plgspa(&sx0, &sx1, &sy0, &sy1);
  const double slot_mm = (vx1 - vx0) * (sx1 - sx0) / xw.span();
  color(detail::kForeground);
  for (std::size_t s = 0; s < names.size(); ++s) {
    const double scale = std::clamp(
        0.92 * slot_mm / (kCharWidth * ht_mm * static_cast<double>(std::max<std::size_t>(chars(names[s]), 1))), 0.45,
        1.0);
    plschr(0.0, scale);
    const double pos = (static_cast<double>(s) - xw.lo) / xw.span();
    plmtex("b", 1.6 / scale, pos, 0.5, plain(names[s]).c_str());
  }
  plschr(0.0, 1.0);
}

// ----------------------------------------------------------------- plots --

// A translucent polygon in the cmap0 color `c`: its alpha is lowered for
// the fill and restored (the stream is the plot's own).
void fill_translucent(const std::vector<double>& x, const std::vector<double>& y, int c, double alpha) {
  PLINT r = 0, g = 0, b = 0;
  PLFLT a = 1.0;
  plgcol0a(c, &r, &g, &b, &a);
  plscol0a(c, r, g, b, alpha);
  color(c);
  plpsty(0);
  plfill(static_cast<PLINT>(x.size()), x.data(), y.data());
  plscol0a(c, r, g, b, a);
  color(c);
}

// The band between lo and hi over the bins where the rate is finite, one
// polygon per run of such bins (a lone bin: a short bar).
void draw_band(const std::vector<double>& x, const std::vector<double>& rate, const std::vector<double>& lo,
               const std::vector<double>& hi, double lone_half_width, int c, double alpha) {
  const std::size_t n = x.size();
  std::size_t i = 0;
  while (i < n) {
    while (i < n && !std::isfinite(rate[i])) ++i;
    const std::size_t start = i;
    while (i < n && std::isfinite(rate[i])) ++i;
    if (i == start) break;
    std::vector<double> px, py;
    if (i - start == 1) {
      px = {x[start] - lone_half_width, x[start] + lone_half_width, x[start] + lone_half_width,
            x[start] - lone_half_width};
      py = {lo[start], lo[start], hi[start], hi[start]};
    } else {
      for (std::size_t k = start; k < i; ++k) {
        px.push_back(x[k]);
        py.push_back(hi[k]);
      }
      for (std::size_t k = i; k-- > start;) {
        px.push_back(x[k]);
        py.push_back(lo[k]);
      }
    }
    fill_translucent(px, py, c, alpha);
  }
}

// (1) Success rate per bin, one curve per scene, its Wilson 95 % interval
// a translucent band. No varied column: one bar per scene with its interval.
void plot_convergence_domain(const Tally& t, const SweepPlotSpec& spec, const std::string& path, Warnings& warnings) {
  warn_left_out(t, warnings);
  const std::size_t num_scenes = t.scenes.size();
  std::vector<LegendEntry> entries;
  for (std::size_t s = 0; s < num_scenes; ++s) {
    const int c = PlotStream::series(static_cast<int>(s));
    std::size_t converged = 0;
    for (std::size_t b = 0; b < t.num_bins(); ++b) converged += t.converged_in_bin(s, b);
    const std::string text = plain(t.scenes[s]) + " (" + std::to_string(converged) + "/" +
                             std::to_string(t.samples[s]) + ")";
    if (t.by_column)
      entries.push_back({text, c, true, 1, kSceneMarks[s % kNumSceneMarks], 1.0});
    else
      entries.push_back({text, c, false, 1, nullptr, 1.0, true});
  }
  if (t.by_column)
    entries.push_back({"shaded: 95 % interval", detail::kGrid, false, 1, nullptr, 1.0, true});
  else
    entries.push_back({"bars: 95 % interval", detail::kForeground, false});

  PlotStream stream(path, spec.width_px, spec.height_px);
  start_page();
  const LegendLayout fit = layout_legend(entries, true);
  plvpor(kVpLeft, fit.right, fit.bottom, kVpTop);
  const Range yw{-0.04, 1.04};
  if (t.by_column) {
    const std::vector<double>& x = t.bins.centers;
    double gap = x.back() - x.front();
    for (std::size_t b = 1; b < x.size(); ++b) gap = std::min(gap, x[b] - x[b - 1]);
    const Range xw = detail::padded(Range{x.front(), x.back()}, 0.04);
    plwind(xw.lo, xw.hi, yw.lo, yw.hi);
    axes("bcnst", "bcnstv", column_label(t), "success rate (converged)");
    std::vector<std::vector<double>> rates(num_scenes);
    // The bands overlap where the scenes agree: together they stay light.
    const double band_alpha = std::min(0.15, 0.4 / static_cast<double>(num_scenes));
    // Marks no wider than the bins' spacing (a mark is about 1.2 character heights).
    const double spacing = (fit.right - kVpLeft) * gap / xw.span() / char_size().of_width;
    const double mark_scale = std::clamp(spacing / 1.3, 0.45, 1.0);
    for (std::size_t s = 0; s < num_scenes; ++s) {
      std::vector<double> lo, hi;
      for (std::size_t b = 0; b < x.size(); ++b) {
        const std::size_t n = t.in_bin(s, b), k = t.converged_in_bin(s, b);
        rates[s].push_back(n > 0 ? static_cast<double>(k) / static_cast<double>(n) : kNaN);
        const Interval ci = wilson_interval(k, n);
        lo.push_back(ci.low);
        hi.push_back(ci.high);
      }
      draw_band(x, rates[s], lo, hi, 0.25 * gap, PlotStream::series(static_cast<int>(s)), band_alpha);
    }
    // The curves over every band, the marks over every curve.
    for (std::size_t s = 0; s < num_scenes; ++s) {
      color(PlotStream::series(static_cast<int>(s)));
      plwidth(2.5);
      draw_series(x, rates[s]);
    }
    plwidth(1.5);
    for (std::size_t s = 0; s < num_scenes; ++s) {
      color(PlotStream::series(static_cast<int>(s)));
      for (std::size_t b = 0; b < x.size(); ++b) mark(x[b], rates[s][b], kSceneMarks[s % kNumSceneMarks], mark_scale);
    }
  } else {
    const Range xw{-0.6, static_cast<double>(num_scenes) - 0.4};
    plwind(xw.lo, xw.hi, yw.lo, yw.hi);
    color(detail::kGrid);
    plwidth(1.0);
    plbox("", 0.0, 0, "g", 0.0, 0);
    for (std::size_t s = 0; s < num_scenes; ++s) {
      const double x = static_cast<double>(s);
      const std::size_t n = t.in_bin(s, 0), k = t.converged_in_bin(s, 0);
      if (n == 0) continue;
      const double rate = static_cast<double>(k) / static_cast<double>(n);
      fill_rect(x - 0.35, x + 0.35, 0.0, rate, PlotStream::series(static_cast<int>(s)));
      const Interval ci = wilson_interval(k, n);
      const PLFLT xe = x, lo = ci.low, hi = ci.high;
      color(detail::kForeground);
      plwidth(1.5);
      plerry(1, &xe, &lo, &hi);
    }
    color(detail::kForeground);
    plwidth(1.5);
    plbox("bc", 0.0, 0, "bcnstv", 0.0, 0);
    plmtex("l", 5.0, 0.5, 0.5, "success rate (converged)");
    scene_labels(t.scenes, xw);
  }
  place_legend(entries, fit);
  page_title(titled(spec, t.by_column ? "convergence domain: success rate vs " + plain(t.column)
                                      : "success rate per scene"));
  stream.commit();
}

// (2) The iterations of the converged runs: one histogram per scene, their
// bars side by side in each bin.
void plot_iterations(const Tally& t, const SweepPlotSpec& spec, const std::string& path, Warnings& warnings) {
  const std::size_t num_scenes = t.scenes.size();
  Range r;
  for (const auto& its : t.converged_iterations) r.add(its);
  if (!r.valid()) warnings.push_back("no converged run: the plot has axes only");
  // Bins of a whole number of iterations, about 20 of them.
  const double lo = r.valid() ? r.lo : 0.0, hi = r.valid() ? r.hi : 1.0;
  const double width = std::max(1.0, nice_step(std::max(1.0, (hi - lo + 1.0) / 20.0)));
  const double first = std::floor(lo / width) * width;
  const auto num_bins = static_cast<std::size_t>(std::floor((hi - first) / width)) + 1;
  std::vector<std::vector<std::size_t>> counts(num_scenes, std::vector<std::size_t>(num_bins, 0));
  std::size_t top = 1;
  for (std::size_t s = 0; s < num_scenes; ++s)
    for (double v : t.converged_iterations[s]) {
      const auto b = std::min(num_bins - 1, static_cast<std::size_t>(std::floor((v - first) / width)));
      top = std::max(top, ++counts[s][b]);
    }
  std::vector<LegendEntry> entries;
  for (std::size_t s = 0; s < num_scenes; ++s) {
    std::vector<double> its = t.converged_iterations[s];
    std::string text = plain(t.scenes[s]) + ": " + count_of(its.size(), "run", "runs");
    if (!its.empty()) {
      std::sort(its.begin(), its.end());
      const std::size_t m = its.size() / 2;
      const double median = its.size() % 2 ? its[m] : 0.5 * (its[m - 1] + its[m]);
      char buf[32];
      std::snprintf(buf, sizeof buf, "%g", median);
      text += ", median " + std::string(buf);
    }
    entries.push_back({text, PlotStream::series(static_cast<int>(s)), false, 1, nullptr, 1.0, true});
  }

  PlotStream stream(path, spec.width_px, spec.height_px);
  start_page();
  const LegendLayout fit = layout_legend(entries, true);
  const double right = fit.right;
  plvpor(kVpLeft, right, fit.bottom, kVpTop);
  const double x_hi = first + width * static_cast<double>(num_bins);
  const Range xw{first - 0.02 * (x_hi - first), x_hi + 0.02 * (x_hi - first)};
  const Range yw{0.0, static_cast<double>(top) * 1.08};
  plwind(xw.lo, xw.hi, yw.lo, yw.hi);
  color(detail::kGrid);
  plwidth(1.0);
  const double ytick = nice_step(std::max(1.0, static_cast<double>(top) / 6.0));
  plbox("g", 0.0, 0, "g", ytick, 0);
  for (std::size_t b = 0; b < num_bins; ++b) {
    const double x0 = first + width * static_cast<double>(b);
    const double slot = 0.9 * width / static_cast<double>(std::max<std::size_t>(num_scenes, 1));
    for (std::size_t s = 0; s < num_scenes; ++s) {
      if (counts[s][b] == 0) continue;
      const double a = x0 + 0.05 * width + slot * static_cast<double>(s);
      const auto h = static_cast<double>(counts[s][b]);
      fill_rect(a, a + slot, 0.0, h, PlotStream::series(static_cast<int>(s)));
      if (slot / xw.span() * spec.width_px * (right - kVpLeft) > 4.0) outline_rect(a, a + slot, 0.0, h);
    }
  }
  color(detail::kForeground);
  plwidth(1.5);
  plbox("bcnst", 0.0, 0, "bcnstv", ytick, 0);
  plmtex("b", 3.0, 0.5, 0.5, "iterations to converge");
  plmtex("l", 5.0, 0.5, 0.5, "converged runs");
  if (!r.valid()) {
    color(detail::kMuted);
    plptex(0.5 * (xw.lo + xw.hi), 0.5 * (yw.lo + yw.hi), 1.0, 0.0, 0.5, "no converged run");
  }
  place_legend(entries, fit);
  char bins[64];
  std::snprintf(bins, sizeof bins, "bins of %g", width);
  page_title(titled(spec, "iterations of the converged runs" + (r.valid() ? " (" + std::string(bins) + ")" : "")));
  stream.commit();
}

// One panel of (3): a stacked bar of the outcomes' fractions per bin, of
// the scenes in `which` together.
void outcome_bars(const Tally& t, const std::vector<std::size_t>& which, double bar_width) {
  for (std::size_t b = 0; b < t.num_bins(); ++b) {
    std::vector<std::size_t> k(t.outcomes.size(), 0);
    std::size_t n = 0;
    for (std::size_t s : which)
      for (std::size_t o = 0; o < t.outcomes.size(); ++o) {
        k[o] += t.counts[s][b][o];
        n += t.counts[s][b][o];
      }
    if (n == 0) continue;
    const double x = t.by_column ? t.bins.centers[b] : 0.0;
    double y = 0.0;
    for (std::size_t o = 0; o < t.outcomes.size(); ++o) {
      const double f = static_cast<double>(k[o]) / static_cast<double>(n);
      fill_rect(x - 0.5 * bar_width, x + 0.5 * bar_width, y, y + f, t.outcome_colors[o]);
      y += f;
    }
  }
}

// (3) The outcomes' fractions along the column, one panel per scene (all
// together past kMaxOutcomePanels scenes). No varied column: one stacked
// bar per scene.
void plot_outcomes(const Tally& t, const SweepPlotSpec& spec, const std::string& path, Warnings& warnings) {
  warn_left_out(t, warnings);
  const std::size_t num_scenes = t.scenes.size();
  std::vector<LegendEntry> entries;
  for (std::size_t o = t.outcomes.size(); o-- > 0;)  // top of the stack first
    entries.push_back({plain(t.outcomes[o]), t.outcome_colors[o], false, 1, nullptr, 1.0, true});

  PlotStream stream(path, spec.width_px, spec.height_px);
  start_page();
  const LegendLayout fit = layout_legend(entries, false);
  double right = fit.right;
  const Range yw{0.0, 1.0};
  if (!t.by_column) {
    plvpor(kVpLeft, right, kVpBottom, kVpTop);
    const Range xw{-0.6, static_cast<double>(num_scenes) - 0.4};
    plwind(xw.lo, xw.hi, yw.lo, yw.hi);
    for (std::size_t s = 0; s < num_scenes; ++s) {
      const double x = static_cast<double>(s);
      double y = 0.0;
      const std::size_t n = t.in_bin(s, 0);
      for (std::size_t o = 0; o < t.outcomes.size() && n > 0; ++o) {
        const double f = static_cast<double>(t.counts[s][0][o]) / static_cast<double>(n);
        fill_rect(x - 0.35, x + 0.35, y, y + f, t.outcome_colors[o]);
        y += f;
      }
    }
    color(detail::kForeground);
    plwidth(1.5);
    plbox("bc", 0.0, 0, "bcnstv", 0.0, 0);
    plmtex("l", 5.0, 0.5, 0.5, "fraction of the samples");
    scene_labels(t.scenes, xw);
    place_legend(entries, fit);
    page_title(titled(spec, "outcomes per scene"));
    stream.commit();
    return;
  }

  // Panels: scene by scene, in one column up to 3, else two.
  std::vector<std::vector<std::size_t>> panels;
  std::vector<std::string> names;
  if (num_scenes <= kMaxOutcomePanels) {
    for (std::size_t s = 0; s < num_scenes; ++s) {
      panels.push_back({s});
      names.push_back(plain(t.scenes[s]));
    }
  } else {
    panels.emplace_back();
    for (std::size_t s = 0; s < num_scenes; ++s) panels.back().push_back(s);
    names.push_back("all " + std::to_string(num_scenes) + " scenes");
  }
  const std::size_t cols = panels.size() <= 3 ? 1 : 2;
  const std::size_t rows = (panels.size() + cols - 1) / cols;
  // An empty cell at the bottom right holds the legend: the panels take the page's width.
  const double text = rows >= 3 ? 0.8 : 0.9;
  const double ht = char_size().of_height * text;
  const double vgap = 2.6 * ht;  // between rows, for a panel's name
  const double cell_height = (kVpTop - kVpBottom - vgap * static_cast<double>(rows - 1)) / static_cast<double>(rows);
  const double legend_height = char_size().of_height * (fit.text_scale * 2.2 * static_cast<double>(entries.size()) + 1.0);
  const bool legend_in_cell = panels.size() < rows * cols && legend_height < 0.9 * cell_height;
  if (legend_in_cell) right = 0.95;
  const std::vector<double>& x = t.bins.centers;
  double bar = t.bins.distinct ? x.back() - x.front() : 0.92 * (t.bins.edges[1] - t.bins.edges[0]);
  if (t.bins.distinct) {
    for (std::size_t b = 1; b < x.size(); ++b) bar = std::min(bar, x[b] - x[b - 1]);
    bar *= 0.8;
  }
  const Range xw = detail::padded(Range{x.front() - 0.5 * bar, x.back() + 0.5 * bar}, 0.02);
  // The page's margins: below the lowest panels for the x labels.
  const double left = kVpLeft, bottom = kVpBottom, top = kVpTop;
  const double hgap = cols > 1 ? 0.07 : 0.0;
  const double pw = (right - left - hgap * static_cast<double>(cols - 1)) / static_cast<double>(cols);
  const double ph = cell_height;
  const std::string xlabel = column_label(t);
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const std::size_t row = p / cols, col = p % cols;
    const double x0 = left + static_cast<double>(col) * (pw + hgap);
    const double y1 = top - static_cast<double>(row) * (ph + vgap);
    plvpor(x0, x0 + pw, y1 - ph, y1);
    plwind(xw.lo, xw.hi, yw.lo, yw.hi);
    plschr(0.0, text);
    color(detail::kGrid);
    plwidth(1.0);
    plbox("", 0.0, 0, "g", 0.5, 0);
    outcome_bars(t, panels[p], bar);
    // The lowest panel of each column carries the x axis' numbers and label.
    const bool lowest = p + cols >= panels.size();
    color(detail::kForeground);
    plwidth(1.5);
    plbox(lowest ? "bcnst" : "bcst", 0.0, 0, "bcnstv", 0.5, 0);
    if (lowest) plmtex("b", 2.8, 0.5, 0.5, xlabel.c_str());
    if (col == 0) plmtex("l", 3.6, 0.5, 0.5, "fraction");
    plmtex("t", 0.9, 0.5, 0.5, names[p].c_str());
  }
  plschr(0.0, 1.0);
  // The legend in the empty cell or beside the panels; the title over the page.
  if (legend_in_cell) {
    const double x0 = left + pw + hgap;
    plvpor(x0, x0 + pw, bottom, bottom + ph);
    // Centred in height: clear of the x label of the panel above.
    legend(entries, PL_POSITION_LEFT | PL_POSITION_INSIDE | PL_POSITION_VIEWPORT, 0.05, 0.0, 1, fit.text_scale);
  } else {
    plvpor(left, right, bottom, top);
    place_legend(entries, fit);
  }
  page_title(titled(spec, "outcomes vs " + plain(t.column)), top + 0.02);
  stream.commit();
}

}  // namespace

std::size_t sweep_plot_column(const SweepTable& table, const SweepPlotSpec& spec) {
  const std::vector<std::string>& names = table.varied_columns;
  if (!spec.column.empty()) {
    const auto it = std::find(names.begin(), names.end(), spec.column);
    if (it == names.end()) {
      std::string known;
      for (const std::string& n : names) known += (known.empty() ? "'" : ", '") + n + "'";
      throw std::invalid_argument("write_sweep_plots: SweepPlotSpec::column '" + spec.column +
                                  "' is not a varied column of the sweep (" +
                                  (known.empty() ? std::string("it has none") : "expected one of " + known) + ")");
    }
    return static_cast<std::size_t>(it - names.begin());
  }
  for (std::size_t c = 0; c < names.size(); ++c)
    if (distinct_finite(column_values(table, c)) >= 2) return c;
  return names.size();
}

PlotResult write_sweep_plots(const SweepTable& table, const SweepPlotSpec& spec, const std::string& dir) {
  const std::unique_lock<std::mutex> turn = detail::serialize_for_sanitizer();
  if (spec.width_px < 100 || spec.height_px < 100 || spec.width_px > 10000 || spec.height_px > 10000)
    throw std::invalid_argument("write_sweep_plots: plot size " + std::to_string(spec.width_px) + "x" +
                                std::to_string(spec.height_px) + " px must be within 100..10000 on each side");
  const std::size_t column = sweep_plot_column(table, spec);

  const std::filesystem::path base(dir);
  auto target = [&](const std::string& name) { return (base / name).string(); };
  struct Plot {
    bool enabled;
    const char* file;
    const char* what;
    void (*draw)(const Tally&, const SweepPlotSpec&, const std::string&, Warnings&);
  };
  const Plot plots[] = {
      {spec.convergence_domain, sweep_plot_files::convergence_domain, "convergence domain plot",
       plot_convergence_domain},
      {spec.iterations, sweep_plot_files::iterations, "iterations plot", plot_iterations},
      {spec.outcomes, sweep_plot_files::outcomes, "outcomes plot", plot_outcomes},
  };

  PlotResult result;
  if (table.rows.empty()) {
    for (const Plot& p : plots) {
      if (!p.enabled) continue;
      const std::string path = target(p.file);
      std::error_code ec;
      std::filesystem::remove(path, ec);  // an earlier sweep's plot would not be this one's
      result.warnings.push_back({path, "write_sweep_plots: the " + std::string(p.what) + " ('" + path +
                                           "') was not drawn: the sweep has no samples"});
    }
    return result;
  }

  // The jobs run in a child process, on its copy of the tally and the spec.
  const Tally t = tally(table, column);
  std::vector<detail::PlotJob> jobs;
  for (const Plot& p : plots)
    if (p.enabled)
      jobs.push_back({target(p.file), p.what,
                      [&t, &spec, draw = p.draw](const std::string& path, Warnings& w) { draw(t, spec, path, w); }});

  return detail::run_plots_into(dir, jobs, "write_sweep_plots");
}

}  // namespace servosim::output
