// PNG plots of a run, in the style of the chapter's Figures 6.11-6.21
// (docs/outputs.md "Plots"). PLplot's cairo PNG driver draws them; plotting is
// serialized by a process-wide mutex and each plot has its own PLplot stream,
// so no PLplot state leaks between calls and nothing is printed.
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
inline constexpr const char* image_trajectories = "image_trajectories.png";
inline constexpr const char* velocity = "velocity.png";
inline constexpr const char* error = "error.png";
inline constexpr const char* camera_trajectory = "camera_trajectory.png";
inline constexpr const char* features = "features.png";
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

// A rectangle of the image plane (normalized or pixels, as the plot's units).
struct ImageArea {
  double x_min = 0, x_max = 0, y_min = 0, y_max = 0;
};

struct PlotSpec {
  std::string title;  // prefixed to every plot's title ("<title>: image trajectories"); may be empty
  int width_px = 900, height_px = 700;

  // Abscissa of the time plots (b), (c), (e).
  std::string abscissa_column = columns::iteration;
  std::string abscissa_label = "iteration";

  // (a) image_trajectories.png; written only when image_points is not empty.
  // The y axis points down, as in images.
  bool image_trajectories = true;
  std::vector<ImagePoint> image_points;
  bool image_pixels = false;             // units of the columns: pixels, else normalized coordinates
  std::optional<ImageArea> image_area;   // drawn as a frame and always in view (e.g. the image size)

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
};

// Writes the enabled plots into `dir` (created if missing) and returns the
// paths written, in the order (a)..(e). Each file is written whole or not at
// all. Throws std::invalid_argument, before drawing anything, if the log has
// no rows or an enabled plot names a column the log lacks (the message names
// the plot and the column), and std::runtime_error if a file cannot be written.
std::vector<std::string> write_plots(const RunLog& log, const PlotSpec& spec, const std::string& dir);

}  // namespace servosim::output
