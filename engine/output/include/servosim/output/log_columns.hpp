// The columns of log.csv, in order, as docs/outputs.md lists them. The run
// loop builds its RunLog from standard_columns() so that the file, the plots'
// defaults and the doc agree; a test checks the doc names every one.
#pragma once

#include <string>
#include <vector>

#include "servosim/output/run_log.hpp"

namespace servosim::output::columns {

inline constexpr const char* iteration = "iteration";
inline constexpr const char* time = "time";
inline constexpr const char* error_norm = "error_norm";
inline constexpr const char* lambda = "lambda";
// Commanded twist of the control frame (v, omega), m/s and rad/s.
inline constexpr const char* twist[6] = {"v_x", "v_y", "v_z", "w_x", "w_y", "w_z"};
// Camera pose in the world: position (m), then theta*u (rad).
inline constexpr const char* camera_position[3] = {"cam_x", "cam_y", "cam_z"};
inline constexpr const char* camera_theta_u[3] = {"cam_tux", "cam_tuy", "cam_tuz"};
inline constexpr const char* rank = "rank";
inline constexpr const char* cond = "cond";
inline constexpr const char* stability_min_eig = "stability_min_eig";

// Per feature component <name>: its value, desired value, error.
inline std::string s(const std::string& name) { return "s_" + name; }
inline std::string s_star(const std::string& name) { return "sstar_" + name; }
inline std::string e(const std::string& name) { return "e_" + name; }

}  // namespace servosim::output::columns

namespace servosim::output {

// iteration, time, error_norm, lambda, v_x..w_z, cam_x..cam_tuz, then
// s_<name>, sstar_<name>, e_<name> for each feature component in order, then
// rank, cond, stability_min_eig. `iteration` and `rank` are integer columns.
// Throws std::invalid_argument on a duplicate or malformed feature name.
std::vector<Column> standard_columns(const std::vector<std::string>& feature_names);

}  // namespace servosim::output
