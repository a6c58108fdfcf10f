// A sweep's outputs (docs/sweeps.md): results.csv, one row per sample, and
// summary.json, the outcomes' rates with 95 % intervals per base scene (per
// control law). Numbers are written in their shortest round-trip form, so
// that the same rows give the same bytes, and a merge of shards gives the
// bytes of the whole.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace servosim::output {

// The files of a sweep's output directory.
namespace sweep_files {
inline constexpr const char* results = "results.csv";
inline constexpr const char* summary = "summary.json";
}  // namespace sweep_files

// One sample's run.
struct SweepRow {
  std::size_t sample = 0;
  std::string scene;            // the base scene's name (the control law compared)
  std::vector<std::string> params;  // the varied plugin parameters' values, SweepTable::param_columns' order
  std::vector<double> varied;   // the sweep's varied values, SweepTable::varied_columns' order
  std::uint64_t seed = 0;       // the run's scene seed
  std::string outcome;          // the run's stop reason: converged, local_minimum, feature_lost, ...
  std::int64_t iterations = 0;
  double final_error_norm = 0, final_translation_error_m = 0, final_rotation_error_deg = 0;
  double path_length_m = 0;      // the controlled camera's path, summed over the iterations
  double rotation_path_deg = 0;  // its rotation, summed likewise
  double peak_linear_speed = 0;  // max |v| commanded, m/s
  double peak_angular_speed = 0; // max |omega| commanded, rad/s
  // The log's stability_min_eig (the smallest eigenvalue of the symmetric
  // part of D L_s, [6.81]): at the first iteration, and its least over the run
  // (NaN when the controller gives no D or a sensor no exact L_s).
  double stability_min_eig_initial = 0, stability_min_eig_least = 0;
};

struct SweepTable {
  std::vector<std::string> param_columns;  // "<owner>.<key>": text columns, always with a dot
  std::vector<std::string> varied_columns;
  std::vector<SweepRow> rows;  // in sample order
};

// The law a row ran: its scene's name, followed by its plugin parameters'
// values when some vary ("square_ibvs [combination=mean, depth=desired]";
// the parameter's key alone unless two owners share it). The summary and
// the plots compare these.
std::string law_of(const SweepTable& table, const SweepRow& row);

// results.csv: sample, scene, the parameter columns, the varied columns, seed, outcome, iterations,
// final errors, path lengths, peak speeds, the stability product's least
// eigenvalue at the start and over the run; one row per sample.
std::string format_results_csv(const SweepTable& table);
// Reads what format_results_csv wrote (for `servosim merge`); `file` names
// it in errors (std::runtime_error "results.csv:3: expected 17 fields, got 4").
SweepTable parse_results_csv(const std::string& text, const std::string& file);

// The outcomes of the rows, per scene and over all: counts and rates with a
// Wilson 95 % interval; iterations of the converged runs. `samples_total`
// is the sweep's size (more than rows.size() for one shard's summary),
// `shard` "i/N" or empty.
struct SweepInfo {
  std::string name;
  std::uint64_t seed = 0;
  std::size_t samples_total = 0;
  std::string shard;
};
std::string format_sweep_summary_json(const SweepTable& table, const SweepInfo& info);
// The SweepInfo of a summary.json that format_sweep_summary_json wrote;
// std::runtime_error naming `file` when it is not one.
SweepInfo read_sweep_info(const std::string& json_text, const std::string& file);

// The Wilson score interval of k successes in n trials at 95 % (z = 1.96):
// {low, high}; {0, 1} for n = 0.
struct Interval {
  double low = 0, high = 1;
};
Interval wilson_interval(std::size_t k, std::size_t n);

}  // namespace servosim::output
