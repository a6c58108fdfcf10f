#include "servosim/output/log_columns.hpp"

namespace servosim::output {

std::vector<Column> standard_columns(const std::vector<std::string>& feature_names) {
  std::vector<Column> out;
  out.push_back({columns::iteration, ColumnType::integer});
  out.push_back({columns::time, ColumnType::real});
  out.push_back({columns::error_norm, ColumnType::real});
  out.push_back({columns::lambda, ColumnType::real});
  for (const char* name : columns::twist) out.push_back({name, ColumnType::real});
  for (const char* name : columns::camera_position) out.push_back({name, ColumnType::real});
  for (const char* name : columns::camera_theta_u) out.push_back({name, ColumnType::real});
  for (const std::string& f : feature_names) {
    out.push_back({columns::s(f), ColumnType::real});
    out.push_back({columns::s_star(f), ColumnType::real});
    out.push_back({columns::e(f), ColumnType::real});
  }
  out.push_back({columns::rank, ColumnType::integer});
  out.push_back({columns::cond, ColumnType::real});
  out.push_back({columns::stability_min_eig, ColumnType::real});
  RunLog check(out);  // throws on a duplicate or malformed name
  return out;
}

}  // namespace servosim::output
