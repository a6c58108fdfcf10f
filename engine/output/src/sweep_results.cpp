#include "servosim/output/sweep_results.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace servosim::output {
namespace {

// The fixed columns after the varied ones.
const char* const kTail[] = {"seed", "outcome", "iterations", "final_error_norm", "final_translation_error_m",
                             "final_rotation_error_deg", "path_length_m", "rotation_path_deg", "peak_linear_speed",
                             "peak_angular_speed", "stability_min_eig_initial", "stability_min_eig_least"};
constexpr std::size_t kTailCount = sizeof kTail / sizeof kTail[0];

// The shortest text that reads back as the same double; nan, inf, -inf.
std::string number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, result.ptr);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

}  // namespace

std::string law_of(const SweepTable& table, const SweepRow& row) {
  if (table.param_columns.empty()) return row.scene;
  std::string out = row.scene + " [";
  for (std::size_t i = 0; i < table.param_columns.size(); ++i) {
    const std::string& column = table.param_columns[i];
    std::string key = column.substr(column.find('.') + 1);
    for (std::size_t j = 0; j < table.param_columns.size(); ++j)
      if (j != i && table.param_columns[j].substr(table.param_columns[j].find('.') + 1) == key) key = column;
    out += (i > 0 ? ", " : "") + key + "=" + (i < row.params.size() ? row.params[i] : std::string("?"));
  }
  return out + "]";
}

std::string format_results_csv(const SweepTable& table) {
  std::string out = "sample,scene";
  for (const auto& c : table.param_columns) out += "," + c;
  for (const auto& c : table.varied_columns) out += "," + c;
  for (const char* c : kTail) out += std::string(",") + c;
  out += "\n";
  for (const SweepRow& r : table.rows) {
    if (r.params.size() != table.param_columns.size())
      throw std::invalid_argument("format_results_csv: sample " + std::to_string(r.sample) + " has " +
                                  std::to_string(r.params.size()) + " parameter values for " +
                                  std::to_string(table.param_columns.size()) + " columns");
    if (r.varied.size() != table.varied_columns.size())
      throw std::invalid_argument("format_results_csv: sample " + std::to_string(r.sample) + " has " +
                                  std::to_string(r.varied.size()) + " varied values for " +
                                  std::to_string(table.varied_columns.size()) + " columns");
    out += std::to_string(r.sample) + "," + r.scene;
    for (const std::string& v : r.params) out += "," + v;
    for (double v : r.varied) out += "," + number(v);
    out += "," + std::to_string(r.seed) + "," + r.outcome + "," + std::to_string(r.iterations);
    for (double v : {r.final_error_norm, r.final_translation_error_m, r.final_rotation_error_deg, r.path_length_m,
                     r.rotation_path_deg, r.peak_linear_speed, r.peak_angular_speed, r.stability_min_eig_initial,
                     r.stability_min_eig_least})
      out += "," + number(v);
    out += "\n";
  }
  return out;
}

SweepTable parse_results_csv(const std::string& text, const std::string& file) {
  SweepTable table;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  const auto bad = [&](const std::string& why) { return std::runtime_error(file + ":" + std::to_string(line_no) + ": " + why); };
  if (!std::getline(in, line)) throw std::runtime_error(file + ": empty, expected the header of a sweep's results.csv");
  ++line_no;
  const std::vector<std::string> header = split(line);
  if (header.size() < 2 + kTailCount || header[0] != "sample" || header[1] != "scene")
    throw bad("not the header of a sweep's results.csv (sample,scene,...)");
  // The parameter columns (named <owner>.<key>) first, then the numbers.
  std::size_t params = 0;
  while (2 + params < header.size() - kTailCount && header[2 + params].find('.') != std::string::npos) ++params;
  const std::size_t varied = header.size() - 2 - kTailCount - params;
  const std::size_t first_varied = 2 + params;
  for (std::size_t i = 0; i < kTailCount; ++i)
    if (header[first_varied + varied + i] != kTail[i])
      throw bad("expected the column '" + std::string(kTail[i]) + "', got '" + header[first_varied + varied + i] + "'");
  table.param_columns.assign(header.begin() + 2, header.begin() + static_cast<std::ptrdiff_t>(first_varied));
  table.varied_columns.assign(header.begin() + static_cast<std::ptrdiff_t>(first_varied),
                              header.begin() + static_cast<std::ptrdiff_t>(first_varied + varied));
  const auto real = [&](const std::string& field, const std::string& column) {
    char* end = nullptr;
    const double v = std::strtod(field.c_str(), &end);
    if (field.empty() || end != field.c_str() + field.size()) throw bad(column + ": expected a number, got '" + field + "'");
    return v;
  };
  const auto whole = [&](const std::string& field, const std::string& column) {
    unsigned long long v = 0;
    const auto r = std::from_chars(field.data(), field.data() + field.size(), v);
    if (field.empty() || r.ec != std::errc() || r.ptr != field.data() + field.size())
      throw bad(column + ": expected a whole number, got '" + field + "'");
    return v;
  };
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    const std::vector<std::string> f = split(line);
    if (f.size() != header.size())
      throw bad("expected " + std::to_string(header.size()) + " fields, got " + std::to_string(f.size()));
    SweepRow r;
    r.sample = static_cast<std::size_t>(whole(f[0], "sample"));
    r.scene = f[1];
    for (std::size_t i = 0; i < params; ++i) r.params.push_back(f[2 + i]);
    for (std::size_t i = 0; i < varied; ++i) r.varied.push_back(real(f[first_varied + i], header[first_varied + i]));
    std::size_t k = first_varied + varied;
    r.seed = whole(f[k++], "seed");
    r.outcome = f[k++];
    r.iterations = static_cast<std::int64_t>(whole(f[k++], "iterations"));
    for (double* v : {&r.final_error_norm, &r.final_translation_error_m, &r.final_rotation_error_deg, &r.path_length_m,
                      &r.rotation_path_deg, &r.peak_linear_speed, &r.peak_angular_speed, &r.stability_min_eig_initial,
                      &r.stability_min_eig_least}) {
      *v = real(f[k], header[k]);
      ++k;
    }
    table.rows.push_back(std::move(r));
  }
  return table;
}

Interval wilson_interval(std::size_t k, std::size_t n) {
  if (n == 0) return {};
  constexpr double z = 1.959963984540054;  // the 97.5 % quantile of the normal law
  const double nn = static_cast<double>(n), p = static_cast<double>(k) / nn, z2 = z * z;
  const double centre = (p + z2 / (2 * nn)) / (1 + z2 / nn);
  const double half = z * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn)) / (1 + z2 / nn);
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

std::string format_sweep_summary_json(const SweepTable& table, const SweepInfo& info) {
  using nlohmann::ordered_json;
  // Per scene (in the order first met) and over all.
  struct Tally {
    std::size_t n = 0;
    std::map<std::string, std::size_t> outcomes;
    std::vector<double> converged_iterations;
  };
  std::vector<std::string> order;
  std::map<std::string, Tally> per_scene;
  Tally all;
  for (const SweepRow& r : table.rows) {
    const std::string law = law_of(table, r);
    if (per_scene.find(law) == per_scene.end()) order.push_back(law);
    for (Tally* t : {&per_scene[law], &all}) {
      ++t->n;
      ++t->outcomes[r.outcome];
      if (r.outcome == "converged") t->converged_iterations.push_back(static_cast<double>(r.iterations));
    }
  }
  const auto describe = [](const Tally& t) {
    ordered_json j;
    j["samples"] = t.n;
    ordered_json outcomes = ordered_json::object();
    for (const auto& [name, k] : t.outcomes) {  // sorted by name
      const Interval ci = wilson_interval(k, t.n);
      outcomes[name] = {{"count", k}, {"rate", static_cast<double>(k) / static_cast<double>(t.n)},
                        {"ci95", {ci.low, ci.high}}};
    }
    if (t.outcomes.find("converged") == t.outcomes.end()) {
      const Interval ci = wilson_interval(0, t.n);
      outcomes["converged"] = {{"count", 0}, {"rate", 0.0}, {"ci95", {ci.low, ci.high}}};
    }
    j["outcomes"] = outcomes;
    if (!t.converged_iterations.empty()) {
      std::vector<double> it = t.converged_iterations;
      std::sort(it.begin(), it.end());
      double sum = 0;
      for (double v : it) sum += v;
      j["converged_iterations"] = {{"mean", sum / static_cast<double>(it.size())},
                                   {"median", it.size() % 2 ? it[it.size() / 2]
                                                            : 0.5 * (it[it.size() / 2 - 1] + it[it.size() / 2])},
                                   {"max", it.back()}};
    }
    return j;
  };
  ordered_json j;
  j["format_version"] = 1;
  j["sweep"] = info.name;
  j["seed"] = info.seed;
  j["samples_total"] = info.samples_total;
  j["samples"] = table.rows.size();
  if (!info.shard.empty()) j["shard"] = info.shard;
  if (!table.param_columns.empty()) j["params"] = table.param_columns;
  j["varied"] = table.varied_columns;
  ordered_json scenes = ordered_json::object();
  for (const auto& name : order) scenes[name] = describe(per_scene[name]);
  j["per_scene"] = scenes;
  j["all"] = describe(all);
  return j.dump(2) + "\n";
}

SweepInfo read_sweep_info(const std::string& json_text, const std::string& file) {
  const nlohmann::json j = nlohmann::json::parse(json_text, nullptr, false);
  const auto bad = [&](const std::string& why) {
    return std::runtime_error(file + ": not a sweep's summary.json (" + why + ")");
  };
  if (j.is_discarded() || !j.is_object()) throw bad("not JSON");
  SweepInfo info;
  const auto get = [&](const char* key) -> const nlohmann::json& {
    if (!j.contains(key)) throw bad(std::string("no '") + key + "'");
    return j.at(key);
  };
  if (!get("sweep").is_string() || !get("seed").is_number_unsigned() || !get("samples_total").is_number_unsigned())
    throw bad("'sweep', 'seed' or 'samples_total' of the wrong type");
  info.name = j.at("sweep").get<std::string>();
  info.seed = j.at("seed").get<std::uint64_t>();
  info.samples_total = j.at("samples_total").get<std::size_t>();
  if (j.contains("shard") && j.at("shard").is_string()) info.shard = j.at("shard").get<std::string>();
  return info;
}

}  // namespace servosim::output
