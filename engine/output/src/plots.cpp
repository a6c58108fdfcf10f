#include "servosim/output/plots.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <set>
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
using detail::kOutsideRight;
using detail::kVpBottom;
using detail::kVpLeft;
using detail::kVpRight;
using detail::kVpTop;
using detail::legend;
using detail::LegendEntry;
using detail::listed;
using detail::mark;
using detail::padded;
using detail::plain;
using detail::PlotStream;
using detail::Range;
using detail::start_page;
using detail::title;
using Warnings = std::vector<std::string>;

ImagePoint image_point_from_features(std::string label, const std::string& x_name, const std::string& y_name) {
  ImagePoint p;
  p.label = std::move(label);
  p.x_column = columns::s(x_name);
  p.y_column = columns::s(y_name);
  p.x_desired_column = columns::s_star(x_name);
  p.y_desired_column = columns::s_star(y_name);
  return p;
}

ImageLine image_line_from_features(std::string label, const std::string& rho_name, const std::string& theta_name) {
  ImageLine l;
  l.label = std::move(label);
  l.rho_column = columns::s(rho_name);
  l.theta_column = columns::s(theta_name);
  l.rho_desired_column = columns::s_star(rho_name);
  l.theta_desired_column = columns::s_star(theta_name);
  return l;
}

std::vector<std::string> image_trajectory_files(const std::vector<ImageView>& views) {
  std::vector<std::string> names;
  std::set<std::string> taken;
  for (std::size_t i = 0; i < views.size(); ++i) {
    if (i == 0) {
      names.emplace_back(plot_files::image_trajectories);
      taken.insert(names.back());
      continue;
    }
    std::string camera;
    for (char c : views[i].camera) {
      if (camera.size() == 64) break;
      const bool ok =
          (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
      camera += ok ? c : '_';
    }
    std::string name = "image_trajectories_" + camera;
    if (camera.empty() || taken.count(name + ".png")) name += (camera.empty() ? "" : "_") + std::to_string(i + 1);
    while (taken.count(name + ".png")) name += "_" + std::to_string(i + 1);
    names.push_back(name + ".png");
    taken.insert(names.back());
  }
  return names;
}

namespace {

constexpr double kPi = 3.14159265358979323846;

// Markers (UTF-8, drawn by pango through the cairo driver).
constexpr const char* kInitialMark = "●";
constexpr const char* kDesiredMark = "✚";
constexpr const char* kEndMark = "■";

// --------------------------------------------------------------- data --

// A column to plot: values beyond kMaxPlotted become NaN, counted in `huge`.
std::vector<double> plotted(const RunLog& log, const std::string& column, std::size_t& huge) {
  std::vector<double> v = log.column(column);
  for (double& x : v)
    if (std::isfinite(x) && std::abs(x) > kMaxPlotted) {
      x = kNaN;
      ++huge;
    }
  return v;
}

void warn_huge(Warnings& warnings, std::size_t huge) {
  if (huge > 0)
    warnings.push_back(std::to_string(huge) + (huge == 1 ? " value" : " values") +
                       " beyond +-1e150 left out (drawn as gaps)");
}

std::string titled(const PlotSpec& spec, const std::string& what) {
  return spec.title.empty() ? what : plain(spec.title) + ": " + what;
}

void require_column(const RunLog& log, const std::string& name, const char* plot, const char* field) {
  if (!log.has(name))
    throw std::invalid_argument(std::string("write_plots: ") + plot + ": the log has no column '" + name +
                                "' (PlotSpec::" + field + ")");
}

// ------------------------------------------------------------- drawing --

// Long runs: thinning keeps what a pixel can show and costs PLplot and cairo
// far less than drawing every sample.

// Time series: per x bucket (about a pixel column), the first, smallest,
// largest and last samples, in their order, so the drawn envelope is the same.
// Non-finite samples stay as breaks.
void thin_series(std::vector<double>& x, std::vector<double>& y, int buckets, double x_lo, double x_hi) {
  const std::size_t n = std::min(x.size(), y.size());
  if (n <= static_cast<std::size_t>(4 * buckets) || !(x_hi > x_lo)) return;
  auto bucket = [&](double v) { return static_cast<long>(std::floor((v - x_lo) / (x_hi - x_lo) * buckets)); };
  auto finite = [&](std::size_t i) { return std::isfinite(x[i]) && std::isfinite(y[i]); };
  std::vector<double> tx, ty;
  std::size_t i = 0;
  while (i < n) {
    if (!finite(i)) {
      if (tx.empty() || std::isfinite(tx.back())) {
        tx.push_back(kNaN);
        ty.push_back(kNaN);
      }
      ++i;
      continue;
    }
    const long b = bucket(x[i]);
    std::size_t lo = i, hi = i, j = i;
    for (; j < n && finite(j) && bucket(x[j]) == b; ++j) {
      if (y[j] < y[lo]) lo = j;
      if (y[j] > y[hi]) hi = j;
    }
    std::size_t keep[4] = {i, lo, hi, j - 1};
    std::sort(keep, keep + 4);
    for (int k = 0; k < 4; ++k)
      if (k == 0 || keep[k] != keep[k - 1]) {
        tx.push_back(x[keep[k]]);
        ty.push_back(y[keep[k]]);
      }
    i = j;
  }
  x.swap(tx);
  y.swap(ty);
}

// Paths: drops points within `tol` (per axis, in the axis' units scaled by
// `scale`) of the last kept one; keeps the ends of every finite run.
void thin_path(std::vector<std::vector<double>*> axes, const std::vector<double>& tol) {
  const std::size_t n = axes[0]->size();
  if (n < 2000) return;
  auto finite = [&](std::size_t i) {
    for (auto* a : axes)
      if (!std::isfinite((*a)[i])) return false;
    return true;
  };
  std::vector<std::vector<double>> out(axes.size());
  std::size_t last = n;  // last kept index of the current run, n: none
  for (std::size_t i = 0; i < n; ++i) {
    const bool ok = finite(i);
    const bool run_end = ok && (i + 1 == n || !finite(i + 1));
    bool keep = !ok || last == n || run_end;
    if (!keep)
      for (std::size_t k = 0; k < axes.size(); ++k)
        if (std::abs((*axes[k])[i] - (*axes[k])[last]) > tol[k]) keep = true;
    if (!keep) continue;
    for (std::size_t k = 0; k < axes.size(); ++k) out[k].push_back((*axes[k])[i]);
    last = ok ? i : n;
  }
  for (std::size_t k = 0; k < axes.size(); ++k) axes[k]->swap(out[k]);
}

// Pixel columns of the time plots' viewport.
int plot_columns(const PlotSpec& spec, double viewport_fraction) {
  return std::max(50, static_cast<int>(spec.width_px * viewport_fraction));
}

// The image line x cos(theta) + y sin(theta) = rho [6.27] clipped to the
// window (Liang-Barsky) and drawn with the current pen; returns a point for
// its label (a tenth of the way in from one end), none when the line misses
// the window.
std::optional<std::pair<double, double>> draw_image_line(double rho, double theta, const Range& xw, const Range& yw) {
  const double nx = std::cos(theta), ny = std::sin(theta);
  const double ox = rho * nx, oy = rho * ny, dx = -ny, dy = nx;  // x(t) = o + t d
  double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
  const auto clip = [&](double o, double d, const Range& w) {
    if (std::abs(d) < 1e-15) return o >= w.lo && o <= w.hi;
    double a = (w.lo - o) / d, b = (w.hi - o) / d;
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    return true;
  };
  if (!clip(ox, dx, xw) || !clip(oy, dy, yw) || !(t0 < t1)) return std::nullopt;
  const PLFLT xs[2] = {ox + t0 * dx, ox + t1 * dx}, ys[2] = {oy + t0 * dy, oy + t1 * dy};
  plline(2, xs, ys);
  const double t = t0 + 0.1 * (t1 - t0);
  return std::make_pair(ox + t * dx, oy + t * dy);
}

// --------------------------------------------------------------- plots --

void plot_image_trajectories(const RunLog& log, const PlotSpec& spec, const ImageView& view, const std::string& path,
                             Warnings& warnings) {
  struct Track {
    std::vector<double> x, y, xd, yd;
    double x_star = kNaN, y_star = kNaN;
    bool desired_moves = false;
  };
  std::vector<Track> tracks;
  std::vector<std::string> never_seen;
  std::size_t huge = 0;
  Range xr, yr;
  for (const ImagePoint& p : view.points) {
    Track t;
    t.x = plotted(log, p.x_column, huge);
    t.y = plotted(log, p.y_column, huge);
    if (!p.x_desired_column.empty()) {
      t.xd = plotted(log, p.x_desired_column, huge);
      t.yd = plotted(log, p.y_desired_column, huge);
      t.x_star = t.xd.back();
      t.y_star = t.yd.back();
      Range dx, dy;
      dx.add(t.xd);
      dy.add(t.yd);
      const double scale = std::max({1e-12, xr.valid() ? xr.span() : 0.0, std::abs(t.x_star)});
      t.desired_moves = (dx.valid() && dx.span() > 1e-9 * scale) || (dy.valid() && dy.span() > 1e-9 * scale);
      xr.add(t.xd);
      yr.add(t.yd);
    } else {
      t.x_star = std::abs(p.x_desired) <= kMaxPlotted ? p.x_desired : kNaN;
      t.y_star = std::abs(p.y_desired) <= kMaxPlotted ? p.y_desired : kNaN;
      xr.add(t.x_star);
      yr.add(t.y_star);
    }
    bool seen = false;
    for (std::size_t k = 0; k < t.x.size() && !seen; ++k) seen = std::isfinite(t.x[k]) && std::isfinite(t.y[k]);
    if (!seen) never_seen.push_back(p.label.empty() ? p.x_column : p.label);
    xr.add(t.x);
    yr.add(t.y);
    tracks.push_back(std::move(t));
  }
  if (view.area) {
    xr.add(view.area->x_min);
    xr.add(view.area->x_max);
    yr.add(view.area->y_min);
    yr.add(view.area->y_max);
  }
  warn_huge(warnings, huge);
  if (!never_seen.empty())
    warnings.push_back("no finite position of point" + std::string(never_seen.size() > 1 ? "s " : " ") +
                       listed(never_seen) + " to draw");
  // Equal scales on both axes, as in an image.
  Range xw = padded(xr, 0.06), yw = padded(yr, 0.06);
  const double half = 0.5 * std::max(xw.span(), yw.span());
  if (xw.span() < yw.span() * 0.25) {  // a degenerate shape: widen the narrow side
    const double c = 0.5 * (xw.lo + xw.hi);
    xw = Range{c - half * 0.25, c + half * 0.25};
  }
  if (yw.span() < xw.span() * 0.25) {
    const double c = 0.5 * (yw.lo + yw.hi);
    yw = Range{c - half * 0.25, c + half * 0.25};
  }

  // A quarter of a pixel, in data units (the viewport spans at least 70% of the page's smaller side).
  const double tol = 0.25 * std::max(xw.span(), yw.span()) / (0.7 * std::min(spec.width_px, spec.height_px));
  for (Track& t : tracks) {
    thin_path({&t.x, &t.y}, {tol, tol});
    if (!t.xd.empty()) thin_path({&t.xd, &t.yd}, {tol, tol});
  }

  PlotStream stream(path, spec.width_px, spec.height_px);
  start_page();
  plvpas(kVpLeft, kVpRight, kVpBottom, kVpTop, yw.span() / xw.span());
  plwind(xw.lo, xw.hi, yw.hi, yw.lo);  // y grows downwards
  const bool pixels = view.units == ImageUnits::pixels;
  const std::string unit = pixels ? "(px)" : "(normalized)";
  axes("bcnst", "bcnstv", (pixels ? "u " : "x ") + unit, (pixels ? "v " : "y ") + unit);

  if (view.area) {
    const ImageArea& a = *view.area;
    const PLFLT fx[5] = {a.x_min, a.x_max, a.x_max, a.x_min, a.x_min};
    const PLFLT fy[5] = {a.y_min, a.y_min, a.y_max, a.y_max, a.y_min};
    color(detail::kMuted);
    plwidth(2.0);
    plline(5, fx, fy);
  }

  std::vector<LegendEntry> entries;
  // The lines: initial (dashed), final (solid), desired (dotted, foreground),
  // in the point series' colours after the points'.
  bool any_line = false;
  for (std::size_t i = 0; i < view.lines.size(); ++i) {
    const ImageLine& l = view.lines[i];
    const int c = PlotStream::series(static_cast<int>(view.points.size() + i));
    std::size_t huge_line = 0;
    const std::vector<double> rho = plotted(log, l.rho_column, huge_line), theta = plotted(log, l.theta_column, huge_line);
    std::optional<std::size_t> first, last;
    for (std::size_t k = 0; k < rho.size(); ++k)
      if (std::isfinite(rho[k]) && std::isfinite(theta[k])) {
        if (!first) first = k;
        last = k;
      }
    const std::string name = l.label.empty() ? "line " + std::to_string(i + 1)
                             : l.label.find_first_not_of("0123456789") == std::string::npos ? "line " + l.label
                                                                                             : plain(l.label);
    if (!first) {
      warnings.push_back("no finite position of " + name + " to draw");
      continue;
    }
    any_line = true;
    color(c);
    pllsty(2);
    plwidth(1.5);
    const auto p0 = draw_image_line(rho[*first], theta[*first], xw, yw);
    pllsty(1);
    plwidth(2.5);
    draw_image_line(rho[*last], theta[*last], xw, yw);
    if (p0 && !l.label.empty()) {
      color(detail::kForeground);
      plptex(p0->first, p0->second, 1.0, 0.0, 0.0, plain(l.label).c_str());
    }
    if (!l.rho_desired_column.empty()) {
      const std::vector<double> rd = plotted(log, l.rho_desired_column, huge_line),
                                td = plotted(log, l.theta_desired_column, huge_line);
      if (!rd.empty() && std::isfinite(rd.back()) && std::isfinite(td.back())) {
        color(detail::kForeground);
        pllsty(3);
        plwidth(1.5);
        draw_image_line(rd.back(), td.back(), xw, yw);
        pllsty(1);
      }
    }
    entries.push_back({name, c});
  }
  for (std::size_t i = 0; i < tracks.size(); ++i) {
    const Track& t = tracks[i];
    const int c = PlotStream::series(static_cast<int>(i));
    if (t.desired_moves) {
      color(c);
      pllsty(2);
      plwidth(1.0);
      draw_series(t.xd, t.yd);
      pllsty(1);
    }
    color(c);
    plwidth(2.5);
    draw_series(t.x, t.y);
    const std::string& label = view.points[i].label;
    const bool number = !label.empty() && label.find_first_not_of("0123456789") == std::string::npos;
    entries.push_back({label.empty() ? "point " + std::to_string(i + 1) : number ? "point " + label : plain(label), c});
  }
  // Marks on top of every line.
  for (std::size_t i = 0; i < tracks.size(); ++i) {
    const Track& t = tracks[i];
    const int c = PlotStream::series(static_cast<int>(i));
    // first finite position
    for (std::size_t k = 0; k < t.x.size(); ++k) {
      if (std::isfinite(t.x[k]) && std::isfinite(t.y[k])) {
        color(c);
        mark(t.x[k], t.y[k], kInitialMark, 1.3);
        const std::string& label = view.points[i].label;
        if (!label.empty()) {
          color(detail::kForeground);
          // Offset the label by a fraction of the window, up and to the right.
          const double dx = 0.018 * xw.span(), dy = 0.018 * yw.span();
          plptex(t.x[k] + dx, t.y[k] - dy, 1.0, 0.0, 0.0, plain(label).c_str());
        }
        break;
      }
    }
    color(detail::kForeground);
    mark(t.x_star, t.y_star, kDesiredMark, 1.2);
  }
  if (!tracks.empty()) {
    entries.push_back({"initial", detail::kMuted, false, 1, kInitialMark, 1.3});
    entries.push_back({"desired", detail::kForeground, false, 1, kDesiredMark, 1.2});
  }
  if (any_line) {  // " line" only when the points' marks are in the legend too
    const std::string of = tracks.empty() ? "" : " line";
    entries.push_back({"initial" + of, detail::kMuted, true, 2});
    entries.push_back({"final" + of, detail::kMuted, true, 1});
    entries.push_back({"desired" + of, detail::kForeground, true, 3});
  }
  legend(entries, kOutsideRight, 0.02, 0.0);
  {
    // The title centred on the page, at the plot's top: with a camera's name it is long.
    PLFLT x0 = 0, x1 = 0, y0 = 0, y1 = 0;
    plgvpd(&x0, &x1, &y0, &y1);
    plvpor(0.0, 1.0, y0, y1);
  }
  title(titled(spec, view.camera.empty() ? "image trajectories"
                                         : "image trajectories, camera '" + plain(view.camera) + "'"));
  stream.commit();
}

void plot_velocity(const RunLog& log, const PlotSpec& spec, const std::string& path, Warnings& warnings) {
  std::size_t huge = 0;
  const std::vector<double> x = plotted(log, spec.abscissa_column, huge);
  const double v_scale = spec.chapter_units ? 100.0 : 1.0;
  const double w_scale = spec.chapter_units ? 180.0 / kPi : 1.0;
  std::vector<std::vector<double>> ys;
  Range xr, yr;
  xr.add(x);
  for (int k = 0; k < 6; ++k) {
    std::vector<double> y = plotted(log, spec.twist_columns[k], huge);
    const double scale = k < 3 ? v_scale : w_scale;
    for (double& v : y) v *= scale;
    yr.add(y);
    ys.push_back(std::move(y));
  }
  warn_huge(warnings, huge);
  if (!yr.valid() || !xr.valid())
    warnings.push_back("no finite value of the twist columns to draw: the plot has axes only");
  yr.add(0.0);
  const Range xw = padded(xr, 0.0), yw = padded(yr, 0.05);

  PlotStream stream(path, spec.width_px, spec.height_px);
  start_page();
  plvpor(kVpLeft, kVpRight, kVpBottom, kVpTop);
  plwind(xw.lo, xw.hi, yw.lo, yw.hi);
  axes("bcnst", "bcnstv", plain(spec.abscissa_label),
       spec.chapter_units ? "v (cm/s),  #gw (deg/s)" : "v (m/s),  #gw (rad/s)");
  color(detail::kMuted);
  plwidth(1.0);
  const PLFLT zx[2] = {xw.lo, xw.hi}, zy[2] = {0.0, 0.0};
  plline(2, zx, zy);

  static const char* const kNames[6] = {"v#dx#u", "v#dy#u", "v#dz#u", "#gw#dx#u", "#gw#dy#u", "#gw#dz#u"};
  std::vector<LegendEntry> entries;
  for (int k = 0; k < 6; ++k) {
    const int c = PlotStream::series(k);
    color(c);
    plwidth(2.5);
    std::vector<double> xs = x;
    thin_series(xs, ys[k], plot_columns(spec, kVpRight - kVpLeft), xw.lo, xw.hi);
    draw_series(xs, ys[k]);
    entries.push_back({kNames[k], c});
  }
  pllsty(1);
  legend(entries, kOutsideRight, 0.02, 0.0);
  title(titled(spec, spec.chapter_units ? "camera velocity (cm/s, deg/s)" : "camera velocity (m/s, rad/s)"));
  stream.commit();
}

void plot_error(const RunLog& log, const PlotSpec& spec, const std::string& path, Warnings& warnings) {
  std::size_t huge = 0;
  const std::vector<double> x = plotted(log, spec.abscissa_column, huge);
  std::vector<double> y = plotted(log, spec.error_column, huge);
  Range xr, yr;
  xr.add(x);
  for (double& v : y) {
    v = (std::isfinite(v) && v > 0.0) ? std::log10(v) : kNaN;
    yr.add(v);
  }
  warn_huge(warnings, huge);
  const bool any = yr.valid() && xr.valid();
  if (!any) warnings.push_back("no positive finite value of '" + spec.error_column + "' to draw on a log scale");
  Range yw;
  if (any) {
    yw = Range{std::floor(yr.lo), std::ceil(yr.hi)};
    if (yw.hi - yw.lo < 1.0) yw.hi = yw.lo + 1.0;
  } else {
    yw = Range{-1.0, 1.0};
  }
  const Range xw = padded(xr, 0.0);

  PlotStream stream(path, spec.width_px, spec.height_px);
  start_page();
  plvpor(kVpLeft, kVpRight + 0.08, kVpBottom, kVpTop);
  plwind(xw.lo, xw.hi, yw.lo, yw.hi);
  // PLplot ticks a log axis at every decade; label at most ~8 of them.
  const int decades = static_cast<int>(std::lround(yw.hi - yw.lo));
  const int every = std::max(1, (decades + 7) / 8);
  color(detail::kGrid);
  plwidth(1.0);
  plbox("g", 0.0, 0, "g", 0.0, 0);
  color(detail::kForeground);
  plbox("bcnst", 0.0, 0, "bcstl", 0.0, 0);
  for (int d = static_cast<int>(yw.lo); d <= static_cast<int>(yw.hi); ++d) {
    if (d % every != 0) continue;
    const std::string label = d == 0 ? "1" : "10#u" + std::to_string(d) + "#d";
    plmtex("lv", 0.7, (d - yw.lo) / (yw.hi - yw.lo), 1.0, label.c_str());
  }
  plmtex("b", 3.0, 0.5, 0.5, plain(spec.abscissa_label).c_str());
  plmtex("l", 5.0, 0.5, 0.5, plain(spec.error_label).c_str());
  if (any) {
    color(PlotStream::series(0));
    plwidth(2.5);
    std::vector<double> xs = x;
    thin_series(xs, y, plot_columns(spec, kVpRight + 0.08 - kVpLeft), xw.lo, xw.hi);
    draw_series(xs, y);
  } else {
    color(detail::kMuted);
    plptex(0.5 * (xw.lo + xw.hi), 0.0, 1.0, 0.0, 0.5, "no positive value to plot");
  }
  title(titled(spec, "error norm (log scale)"));
  stream.commit();
}

void plot_camera_trajectory(const RunLog& log, const PlotSpec& spec, const std::string& path, Warnings& warnings) {
  std::size_t huge = 0;
  const std::vector<double> wx = plotted(log, spec.camera_position_columns[0], huge);
  const std::vector<double> wy = plotted(log, spec.camera_position_columns[1], huge);
  const std::vector<double> wz = plotted(log, spec.camera_position_columns[2], huge);
  warn_huge(warnings, huge);
  const Pose rMw = spec.wMr.inverse();
  const std::size_t n = wx.size();
  std::vector<double> x(n), y(n), z(n);
  Range xr, yr, zr;
  for (std::size_t i = 0; i < n; ++i) {
    const Vector3 p = rMw * Vector3(wx[i], wy[i], wz[i]) * 100.0;  // cm
    x[i] = p.x();
    y[i] = p.y();
    z[i] = p.z();
    xr.add(x[i]);
    yr.add(y[i]);
    zr.add(z[i]);
  }
  // A cube: the same scale on the three axes, so the path keeps its shape.
  // A path too short to measure (or none) gets a 1 cm cube.
  double side = 0.0, magnitude = 1.0;
  for (const Range* r : {&xr, &yr, &zr})
    if (r->valid()) {
      side = std::max(side, r->span());
      magnitude = std::max({magnitude, std::abs(r->lo), std::abs(r->hi)});
    }
  side = side > 1e-12 * magnitude ? side * 1.1 : 1.0;
  if (!(xr.valid() && yr.valid() && zr.valid()))
    warnings.push_back("no finite camera position to draw: the plot has axes only");
  auto cube = [side](const Range& r) {
    const double c = r.valid() ? 0.5 * (r.lo + r.hi) : 0.0;
    return Range{c - 0.5 * side, c + 0.5 * side};
  };
  const Range xw = cube(xr), yw = cube(yr), zw = cube(zr);
  {
    const double tol = side / 4000.0;
    thin_path({&x, &y, &z}, {tol, tol, tol});
  }
  const std::size_t n_drawn = x.size();

  PlotStream stream(path, spec.width_px, spec.height_px);
  start_page();
  plvpor(0.0, 0.86, 0.0, 0.92);  // room at the bottom right for the legend
  plwind(-0.95, 0.95, -0.72, 1.12);
  plw3d(1.0, 1.0, 1.0, xw.lo, xw.hi, yw.lo, yw.hi, zw.lo, zw.hi, 28.0, 38.0);
  color(detail::kForeground);
  plwidth(1.0);
  plschr(0.0, 0.85);
  const std::string f = plain(spec.frame_name);
  const std::string xl = "x (cm)", yl = "y (cm)", zl = "z (cm)";
  plbox3("bnstu", xl.c_str(), 0.0, 0, "bnstu", yl.c_str(), 0.0, 0, "bnstu", zl.c_str(), 0.0, 0);
  plschr(0.0, 1.0);

  // Draws a 3-D polyline, broken where a coordinate is not finite.
  auto line3 = [n = n_drawn](const std::vector<double>& px, const std::vector<double>& py,
                             const std::vector<double>& pz) {
    for (std::size_t i = 0, start = 0; i <= n; ++i) {
      const bool ok = i < n && std::isfinite(px[i]) && std::isfinite(py[i]) && std::isfinite(pz[i]);
      if (ok) continue;
      if (i - start >= 2)
        plline3(static_cast<PLINT>(i - start), px.data() + start, py.data() + start, pz.data() + start);
      start = i + 1;
    }
  };
  // The floor z = zmin with its outline and the path's shadow, to read depth.
  {
    const PLFLT fx[5] = {xw.lo, xw.hi, xw.hi, xw.lo, xw.lo};
    const PLFLT fy[5] = {yw.lo, yw.lo, yw.hi, yw.hi, yw.lo};
    const PLFLT fz[5] = {zw.lo, zw.lo, zw.lo, zw.lo, zw.lo};
    color(detail::kGrid);
    plwidth(1.0);
    plline3(5, fx, fy, fz);
  }
  const std::vector<double> floor_z(n_drawn, zw.lo);
  color(detail::kMuted);
  plwidth(1.0);
  pllsty(2);
  line3(x, y, floor_z);
  pllsty(1);
  // Start and end: the first and last finite positions, with drop lines to the floor.
  std::size_t first = n_drawn, last = n_drawn;
  for (std::size_t i = 0; i < n_drawn; ++i)
    if (std::isfinite(x[i]) && std::isfinite(y[i]) && std::isfinite(z[i])) {
      if (first == n_drawn) first = i;
      last = i;
    }
  if (first < n_drawn) {
    color(detail::kGrid);
    for (const std::size_t i : {first, last}) {
      const PLFLT dx[2] = {x[i], x[i]}, dy[2] = {y[i], y[i]}, dz[2] = {z[i], zw.lo};
      plline3(2, dx, dy, dz);
    }
  }
  color(PlotStream::series(0));
  plwidth(2.5);
  line3(x, y, z);
  if (first < n_drawn) {
    plschr(0.0, 1.4);
    color(PlotStream::series(2));
    plstring3(1, &x[first], &y[first], &z[first], kInitialMark);
    color(PlotStream::series(3));
    plstring3(1, &x[last], &y[last], &z[last], kEndMark);
    plschr(0.0, 1.0);
  }
  std::vector<LegendEntry> entries = {
      {"camera origin", PlotStream::series(0)},
      {"start", PlotStream::series(2), false, 1, kInitialMark, 1.4},
      {"end", PlotStream::series(3), false, 1, kEndMark, 1.4},
      {"shadow on the floor", detail::kMuted, true, 2},
  };
  // Bottom right: below the view of the box, where the path never goes.
  legend(entries, PL_POSITION_RIGHT | PL_POSITION_BOTTOM | PL_POSITION_INSIDE | PL_POSITION_SUBPAGE, 0.02, 0.02);
  plvpor(0.0, 1.0, 0.0, 0.92);  // the title centred on the page, not on the narrowed box
  title(titled(spec, "camera trajectory in frame " + f + " (cm)"));
  stream.commit();
}

std::vector<std::string> feature_columns(const RunLog& log, const PlotSpec& spec) {
  if (!spec.feature_columns.empty()) return spec.feature_columns;
  std::vector<std::string> out;
  for (const Column& c : log.columns())
    if (c.name.rfind("s_", 0) == 0) out.push_back(c.name);
  return out;
}

void plot_features(const RunLog& log, const PlotSpec& spec, const std::vector<std::string>& names,
                   const std::string& path, Warnings& warnings) {
  std::size_t huge = 0;
  const std::vector<double> x = plotted(log, spec.abscissa_column, huge);
  std::vector<std::vector<double>> ys;
  std::vector<std::string> empty;
  Range xr, yr;
  xr.add(x);
  for (const std::string& name : names) {
    ys.push_back(plotted(log, name, huge));
    Range r;
    r.add(ys.back());
    if (!r.valid()) empty.push_back(name);
    yr.add(r);
  }
  warn_huge(warnings, huge);
  if (!empty.empty())
    warnings.push_back("no finite value of " + listed(empty) + " to draw" +
                       (empty.size() == names.size() ? ": the plot has axes only" : ""));
  const Range xw = padded(xr, 0.0), yw = padded(yr, 0.05);

  PlotStream stream(path, spec.width_px, spec.height_px);
  start_page();
  plvpor(kVpLeft, kVpRight, kVpBottom, kVpTop);
  plwind(xw.lo, xw.hi, yw.lo, yw.hi);
  axes("bcnst", "bcnstv", plain(spec.abscissa_label), "s#di#u");
  std::vector<LegendEntry> entries;
  for (std::size_t k = 0; k < names.size(); ++k) {
    const int c = PlotStream::series(static_cast<int>(k));
    // Past the palette, lines change style too.
    const int style = 1 + static_cast<int>(k / detail::kNumSeries) % 8;
    color(c);
    pllsty(style);
    plwidth(2.5);
    std::vector<double> xs = x;
    thin_series(xs, ys[k], plot_columns(spec, kVpRight - kVpLeft), xw.lo, xw.hi);
    draw_series(xs, ys[k]);
    const std::string& name = names[k];
    entries.push_back({plain(name.rfind("s_", 0) == 0 ? name.substr(2) : name), c, true, style});
  }
  pllsty(1);
  const int cols = static_cast<int>((names.size() + 23) / 24);
  legend(entries, kOutsideRight, 0.02, 0.0, cols);
  title(titled(spec, "features"));
  stream.commit();
}

void check_view(const RunLog& log, const ImageView& view, std::size_t index) {
  const std::string which = "image_trajectories: view " + std::to_string(index) + " (camera '" + view.camera + "')";
  if (view.points.empty() && view.lines.empty())
    throw std::invalid_argument("write_plots: " + which + " has no image point or line");
  if (!view.lines.empty() && !view.area)
    throw std::invalid_argument("write_plots: " + which + " has lines but no area (the image's border)");
  for (const ImageLine& l : view.lines) {
    require_column(log, l.rho_column, which.c_str(), "image_views[].lines[].rho_column");
    require_column(log, l.theta_column, which.c_str(), "image_views[].lines[].theta_column");
    if (l.rho_desired_column.empty() != l.theta_desired_column.empty())
      throw std::invalid_argument("write_plots: " + which + ": line '" + l.label + "' names one desired column of two");
    if (!l.rho_desired_column.empty()) {
      require_column(log, l.rho_desired_column, which.c_str(), "image_views[].lines[].rho_desired_column");
      require_column(log, l.theta_desired_column, which.c_str(), "image_views[].lines[].theta_desired_column");
    }
  }
  for (const ImagePoint& p : view.points) {
    require_column(log, p.x_column, which.c_str(), "image_views[].points[].x_column");
    require_column(log, p.y_column, which.c_str(), "image_views[].points[].y_column");
    if (p.x_desired_column.empty() != p.y_desired_column.empty())
      throw std::invalid_argument("write_plots: " + which + ": point '" + p.label +
                                  "' names one desired column of two");
    if (!p.x_desired_column.empty()) {
      require_column(log, p.x_desired_column, which.c_str(), "image_views[].points[].x_desired_column");
      require_column(log, p.y_desired_column, which.c_str(), "image_views[].points[].y_desired_column");
    }
  }
  if (view.area) {
    const ImageArea& a = *view.area;
    bool finite = true;
    for (const double v : {a.x_min, a.x_max, a.y_min, a.y_max}) finite = finite && std::abs(v) <= kMaxPlotted;
    if (!(finite && a.x_min < a.x_max && a.y_min < a.y_max))
      throw std::invalid_argument("write_plots: " + which + ": the area must be finite with min < max on both axes");
  }
}

}  // namespace

// (f) Three panels over the iterations: the joints' positions as fractions
// of their ranges (0 and 1 are the limits, drawn), commanded (solid) and
// achieved (dashed) velocities, and sigma_min(J) on a log scale.
void plot_joints(const RunLog& log, const PlotSpec& spec, const std::string& path, Warnings& warnings) {
  std::size_t huge = 0;
  const std::vector<double> x = plotted(log, spec.abscissa_column, huge);
  Range xr;
  xr.add(x);
  const Range xw = padded(xr, 0.0);
  const std::size_t n = spec.arm_joints.size();
  std::vector<std::vector<double>> position(n), command(n), achieved(n);
  Range pr, vr;
  pr.add(0.0);
  pr.add(1.0);
  for (std::size_t j = 0; j < n; ++j) {
    const PlotSpec::Joint& joint = spec.arm_joints[j];
    const bool limited = std::isfinite(joint.lower) && std::isfinite(joint.upper) && joint.upper > joint.lower;
    position[j] = plotted(log, "q_" + joint.name, huge);
    for (double& q : position[j]) q = limited ? (q - joint.lower) / (joint.upper - joint.lower) : kNaN;
    command[j] = plotted(log, "qdot_" + joint.name, huge);
    achieved[j] = plotted(log, "qdot_achieved_" + joint.name, huge);
    pr.add(position[j]);
    vr.add(command[j]);
    vr.add(achieved[j]);
  }
  std::vector<double> sigma = plotted(log, "J_sigma_min", huge);
  Range sr;
  for (double& v : sigma) {
    v = std::isfinite(v) && v > 0.0 ? std::log10(v) : kNaN;
    sr.add(v);
  }
  warn_huge(warnings, huge);
  if (!vr.valid()) vr = Range{-1.0, 1.0};
  vr.add(0.0);
  Range sw = sr.valid() ? Range{std::floor(sr.lo), std::ceil(sr.hi)} : Range{-3.0, 0.0};
  if (sw.hi - sw.lo < 1.0) sw.hi = sw.lo + 1.0;

  PlotStream stream(path, spec.width_px, static_cast<int>(spec.height_px * 1.4));
  start_page();
  // Narrower than the other plots: three y labels on the left, the legends on
  // the right.
  constexpr double kLeft = 0.15, kRight = 0.76;
  const int buckets = plot_columns(spec, kRight - kLeft);
  const auto panel = [&](double bottom, double top, const Range& yw, const char* ylabel, bool last) {
    plvpor(kLeft, kRight, bottom, top);
    plwind(xw.lo, xw.hi, yw.lo, yw.hi);
    axes(last ? "bcnst" : "bcst", "bcnstv", last ? plain(spec.abscissa_label) : "", ylabel);
  };
  // Positions, with the limits.
  const Range pw = padded(pr, 0.04);
  panel(0.69, 0.93, pw, "q (0, 1: its limits)", false);
  color(detail::kMuted);
  plwidth(1.5);
  pllsty(2);
  for (const double limit : {0.0, 1.0}) {
    const PLFLT lx[2] = {xw.lo, xw.hi}, ly[2] = {limit, limit};
    plline(2, lx, ly);
  }
  pllsty(1);
  std::vector<LegendEntry> entries;
  for (std::size_t j = 0; j < n; ++j) {
    const int c = PlotStream::series(static_cast<int>(j));
    color(c);
    plwidth(2.5);
    std::vector<double> xs = x, ys = position[j];
    thin_series(xs, ys, buckets, xw.lo, xw.hi);
    draw_series(xs, ys);
    entries.push_back({plain(spec.arm_joints[j].name), c});
  }
  legend(entries, kOutsideRight, 0.02, 0.0);
  // Velocities: commanded solid, achieved dashed.
  panel(0.38, 0.62, padded(vr, 0.05), "q_dot (rad/s)", false);
  for (std::size_t j = 0; j < n; ++j) {
    color(PlotStream::series(static_cast<int>(j)));
    plwidth(2.0);
    for (const auto* series : {&command[j], &achieved[j]}) {
      pllsty(series == &command[j] ? 1 : 2);
      std::vector<double> xs = x, ys = *series;
      thin_series(xs, ys, buckets, xw.lo, xw.hi);
      draw_series(xs, ys);
    }
  }
  pllsty(1);
  legend({{"commanded", detail::kForeground, true, 1}, {"achieved", detail::kForeground, true, 2}}, kOutsideRight, 0.02,
         0.0);
  // sigma_min of J, log scale.
  panel(0.07, 0.31, sw, "log#d10#u #gs#dmin#u(J)", true);
  if (sr.valid()) {
    color(PlotStream::series(0));
    plwidth(2.5);
    std::vector<double> xs = x;
    thin_series(xs, sigma, buckets, xw.lo, xw.hi);
    draw_series(xs, sigma);
  }
  plvpor(kLeft, kRight, 0.69, 0.93);
  title(titled(spec, "arm joints"));
  stream.commit();
}

PlotResult write_plots(const RunLog& log, const PlotSpec& spec, const std::string& dir) {
  const std::unique_lock<std::mutex> turn = detail::serialize_for_sanitizer();
  if (log.empty()) throw std::invalid_argument("write_plots: the log has no rows");
  if (spec.width_px < 100 || spec.height_px < 100 || spec.width_px > 10000 || spec.height_px > 10000)
    throw std::invalid_argument("write_plots: plot size " + std::to_string(spec.width_px) + "x" +
                                std::to_string(spec.height_px) + " px must be within 100..10000 on each side");

  // Check every column first: nothing is drawn for a bad spec.
  const bool want_image = spec.image_trajectories && !spec.image_views.empty();
  const bool timed = spec.velocity || spec.error || spec.features;
  if (timed) require_column(log, spec.abscissa_column, "time plots", "abscissa_column");
  if (want_image)
    for (std::size_t v = 0; v < spec.image_views.size(); ++v) check_view(log, spec.image_views[v], v);
  if (spec.velocity)
    for (const std::string& c : spec.twist_columns) require_column(log, c, "velocity", "twist_columns");
  if (spec.error) require_column(log, spec.error_column, "error", "error_column");
  if (spec.camera_trajectory)
    for (const std::string& c : spec.camera_position_columns)
      require_column(log, c, "camera_trajectory", "camera_position_columns");
  const bool want_joints = spec.joints && !spec.arm_joints.empty();
  if (want_joints) {
    if (timed == false) require_column(log, spec.abscissa_column, "joints", "abscissa_column");
    for (const PlotSpec::Joint& j : spec.arm_joints)
      for (const std::string& c : {"q_" + j.name, "qdot_" + j.name, "qdot_achieved_" + j.name})
        require_column(log, c, "joints", "arm_joints");
    require_column(log, "J_sigma_min", "joints", "arm_joints");
  }
  std::vector<std::string> features;
  if (spec.features) {
    features = feature_columns(log, spec);
    if (features.empty())
      throw std::invalid_argument(
          "write_plots: features: the log has no s_* column; name PlotSpec::feature_columns or set features = false");
    for (const std::string& c : features) require_column(log, c, "features", "feature_columns");
  }

  // The jobs run in a child process, on its copy of log, spec and features.
  const std::filesystem::path base(dir);
  auto target = [&](const std::string& name) { return (base / name).string(); };
  std::vector<detail::PlotJob> jobs;
  if (want_image) {
    const std::vector<std::string> files = image_trajectory_files(spec.image_views);
    for (std::size_t v = 0; v < spec.image_views.size(); ++v) {
      const ImageView& view = spec.image_views[v];
      const std::string of_camera = view.camera.empty() ? std::string() : " of camera '" + view.camera + "'";
      jobs.push_back({target(files[v]), "image trajectories plot" + of_camera,
                      [&log, &spec, &view](const std::string& path, Warnings& w) {
                        plot_image_trajectories(log, spec, view, path, w);
                      }});
    }
  }
  if (spec.velocity)
    jobs.push_back({target(plot_files::velocity), "velocity plot",
                    [&](const std::string& path, Warnings& w) { plot_velocity(log, spec, path, w); }});
  if (spec.error)
    jobs.push_back({target(plot_files::error), "error plot",
                    [&](const std::string& path, Warnings& w) { plot_error(log, spec, path, w); }});
  if (spec.camera_trajectory)
    jobs.push_back({target(plot_files::camera_trajectory), "camera trajectory plot",
                    [&](const std::string& path, Warnings& w) { plot_camera_trajectory(log, spec, path, w); }});
  if (spec.features)
    jobs.push_back({target(plot_files::features), "features plot",
                    [&](const std::string& path, Warnings& w) { plot_features(log, spec, features, path, w); }});
  if (want_joints)
    jobs.push_back({target(plot_files::joints), "joints plot",
                    [&](const std::string& path, Warnings& w) { plot_joints(log, spec, path, w); }});

  return detail::run_plots_into(dir, jobs, "write_plots");
}

}  // namespace servosim::output
