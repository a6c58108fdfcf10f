// PNG plots of a run, in the style of the chapter's Figures 6.11-6.21
// (docs/outputs.md "Plots"). PLplot's cairo PNG driver draws them in a child
// process, so that nothing PLplot or its libraries do (exit, crash, print)
// reaches the caller: a plot that fails is reported, never fatal.
#pragma once

#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "servosim/math/types.hpp"
#include "servosim/output/log_columns.hpp"
#include "servosim/output/run_log.hpp"

namespace servosim::output {

// File names written by write_plots() into its directory.
namespace plot_files {
// The first image view's; the others' are image_trajectory_files().
inline constexpr const char* image_trajectories = "image_trajectories.png";
inline constexpr const char* velocity = "velocity.png";
inline constexpr const char* error = "error.png";
inline constexpr const char* camera_trajectory = "camera_trajectory.png";
inline constexpr const char* features = "features.png";
inline constexpr const char* joints = "joints.png";
}  // namespace plot_files

// One image point of plot (a): its trajectory and its desired position.
struct ImagePoint {
  std::string label;  // written next to the initial position, e.g. "1"
  std::string x_column, y_column;
  // Desired position: from columns when they are named (the last row's value
  // is marked; a desired position that moves is also drawn dashed), else
  // from the two values (NaN: none is marked).
  std::string x_desired_column, y_desired_column;
  double x_desired = std::numeric_limits<double>::quiet_NaN();
  double y_desired = std::numeric_limits<double>::quiet_NaN();
};

// The point whose coordinates are the feature components x_name, y_name:
// columns s_<x_name>, s_<y_name>, desired sstar_<x_name>, sstar_<y_name>.
ImagePoint image_point_from_features(std::string label, const std::string& x_name, const std::string& y_name);

// One image line of plot (a), x cos(theta) + y sin(theta) = rho [6.27] in
// the view's units: drawn at its first and last finite positions in the log
// and at its desired position (the last row's).
struct ImageLine {
  std::string label;  // written at the initial line, e.g. "1"
  std::string rho_column, theta_column;
  std::string rho_desired_column, theta_desired_column;  // may both be empty: no desired line
};

// The line whose (rho, theta) are the feature components rho_name,
// theta_name: columns s_<..> and sstar_<..>.
ImageLine image_line_from_features(std::string label, const std::string& rho_name, const std::string& theta_name);

// A rectangle of the image plane (normalized or pixels, as the view's units).
struct ImageArea {
  double x_min = 0, x_max = 0, y_min = 0, y_max = 0;
};

enum class ImageUnits {
  normalized,  // x = X/Z, y = Y/Z [6.11]
  pixels,      // u, v
};

// One camera's image for plot (a): its points and lines, their units and the
// image's border. One PNG per view.
struct ImageView {
  std::string camera;              // the camera's name: in the title, and in the file name from the second view on
  std::vector<ImagePoint> points;  // at least one point or one line
  ImageUnits units = ImageUnits::normalized;
  std::optional<ImageArea> area;   // the image's border, drawn in gray and always in view (min < max)
  std::vector<ImageLine> lines;    // drawn clipped to the plot's window; a view with lines needs its area
};

// The file names of the views' image-trajectory plots, in order:
// "image_trajectories.png" for the first, "image_trajectories_<camera>.png"
// for each further one, the camera's name kept to [A-Za-z0-9_-] (other
// characters become '_', at most 64 of them) and made unique with
// "_<view number>" when two names meet or a name is empty.
std::vector<std::string> image_trajectory_files(const std::vector<ImageView>& views);

struct PlotSpec {
  std::string title;  // prefixed to every plot's title ("<title>: image trajectories"); may be empty
  int width_px = 900, height_px = 700;

  // Abscissa of the time plots (b), (c), (e).
  std::string abscissa_column = columns::iteration;
  std::string abscissa_label = "iteration";

  // (a) image_trajectories*.png: one per view (none when there is no view).
  // The y axis points down, as in images.
  bool image_trajectories = true;
  std::vector<ImageView> image_views;

  // (b) velocity.png: the commanded twist (v, omega), logged in m/s and rad/s.
  bool velocity = true;
  std::array<std::string, 6> twist_columns = {columns::twist[0], columns::twist[1], columns::twist[2],
                                              columns::twist[3], columns::twist[4], columns::twist[5]};
  bool chapter_units = true;  // plot v in cm/s and omega in deg/s, as the chapter; else m/s and rad/s

  // (c) error.png: |e| on a log scale (values <= 0 are left out).
  bool error = true;
  std::string error_column = columns::error_norm;
  std::string error_label = "|s - s*|";

  // (d) camera_trajectory.png: the camera origin in 3-D, in cm, in frame r.
  bool camera_trajectory = true;
  std::array<std::string, 3> camera_position_columns = {columns::camera_position[0], columns::camera_position[1],
                                                        columns::camera_position[2]};
  Pose wMr = Pose::Identity();  // the plot's frame r in the world; e.g. wMc* for the chapter's Rc*
  std::string frame_name = "world";  // r's name for the axis labels, e.g. "c*"

  // (e) features.png: each feature component over the iterations.
  bool features = true;
  std::vector<std::string> feature_columns;  // empty: every column named s_*

  // (f) joints.png, for a run of an arm: each joint's position within its
  // limits, its commanded and achieved velocity, and the smallest singular
  // value of J (columns q_<name>, qdot_<name>, qdot_achieved_<name>,
  // J_sigma_min). No joint: no plot.
  struct Joint {
    std::string name;
    double lower = 0.0, upper = 0.0;  // position limits; infinite for a continuous joint
  };
  bool joints = true;
  std::vector<Joint> arm_joints;
};

// Something to say about one plot file.
struct PlotIssue {
  std::string path;     // the file
  std::string message;  // one line for a human, naming the plot and the file: "write_plots: the velocity plot ..."
};

struct PlotResult {
  std::vector<std::string> written;  // the paths written, in the order (a)..(e)
  std::vector<PlotIssue> failures;   // the plots not written, in the same order
  std::vector<PlotIssue> warnings;   // about plots written: nothing to draw, values left out, text PLplot printed
  bool complete() const { return failures.empty(); }
};

// Writes the enabled plots into `dir` (created if missing). Each file is
// written whole or not at all: a plot that fails (PLplot's errors, even its
// exit(), a crash or a hang of its libraries, a file that cannot be written)
// is in `failures` and leaves no file of its name (one from an earlier run is
// removed); the other plots are still drawn. Nothing is printed.
// Throws std::invalid_argument, before drawing anything, if the spec is wrong:
// the log has no rows, an enabled plot names a column the log lacks (the
// message names the plot and the column), a view has no point or a bad area,
// the size is outside 100..10000 px. Safe to call from several threads.
[[nodiscard]] PlotResult write_plots(const RunLog& log, const PlotSpec& spec, const std::string& dir);

}  // namespace servosim::output
