#include "sweep_command.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstdio>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <thread>

#include "output_dir.hpp"
#include "sweep_mpi.hpp"
#include "servosim/host/sweep.hpp"
#include "servosim/output/file_io.hpp"
#include "servosim/output/sweep_plots.hpp"
#include "servosim/output/sweep_results.hpp"
#include "servosim/scene/files.hpp"
#include "servosim/scene/sweep.hpp"

namespace servosim::cli {
namespace {

constexpr int kDone = 0;
constexpr int kBadInput = 2;
constexpr int kOutputFailed = 4;
constexpr int kInterruptedBase = 128;
constexpr std::uintmax_t kMaxResultsBytes = 1u << 30;

// "12 s", "3 min 05 s", "2 h 10 min".
std::string duration(double seconds) {
  char text[32];
  const long s = static_cast<long>(seconds + 0.5);
  if (s < 60)
    std::snprintf(text, sizeof text, "%ld s", s);
  else if (s < 3600)
    std::snprintf(text, sizeof text, "%ld min %02ld s", s / 60, s % 60);
  else
    std::snprintf(text, sizeof text, "%ld h %02ld min", s / 3600, (s / 60) % 60);
  return text;
}

// A progress bar with an ETA on a terminal; a line every tenth otherwise.
class Progress {
 public:
  Progress(bool quiet, std::size_t total) : quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0), total_(total) {}
  void operator()(std::size_t done, std::size_t total) {
    if (quiet_) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double eta = done > 0 ? elapsed * static_cast<double>(total - done) / static_cast<double>(done) : 0.0;
    const int tenth = static_cast<int>(10 * done / std::max<std::size_t>(1, total));
    if (tty_) {
      constexpr int kWidth = 30;
      const int filled = static_cast<int>(kWidth * done / std::max<std::size_t>(1, total));
      std::fprintf(stderr, "\r  [%-*s] %zu / %zu samples, %s, ETA %s   ", kWidth, std::string(filled, '#').c_str(), done,
                   total, duration(elapsed).c_str(), duration(eta).c_str());
    } else if (tenth > last_tenth_) {
      std::fprintf(stderr, "  %zu / %zu samples (%d %%), %s, ETA %s\n", done, total, tenth * 10,
                   duration(elapsed).c_str(), duration(eta).c_str());
    }
    last_tenth_ = tenth;
    std::fflush(stderr);
  }
  void finish() {
    if (!quiet_ && tty_) std::fprintf(stderr, "\r%100s\r", "");
  }
  std::size_t total() const { return total_; }

 private:
  bool quiet_, tty_;
  std::size_t total_;
  int last_tenth_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

// An MPI rank other than 0 says nothing, to the end of the process (its
// errors too, which rank 0 reports for every rank: they all read the same files).
void silence_this_rank() {
  std::cout.rdbuf(nullptr);
  std::cerr.rdbuf(nullptr);
}

// Writes results.csv, summary.json and (unless no_plots) the plots into
// `dir`; the errors in our words (a plot that cannot be drawn is a warning).
std::vector<std::string> write_outputs(const OutputDir& dir, const output::SweepTable& table,
                                       const output::SweepInfo& info, bool no_plots, std::vector<std::string>& written) {
  std::vector<std::string> errors;
  const auto write = [&](const char* name, const std::string& text) {
    try {
      output::write_file_atomically(dir.file(name), text);
      written.push_back(dir.file(name));
    } catch (const std::exception& e) {
      errors.push_back(e.what());
    }
  };
  write(output::sweep_files::results, output::format_results_csv(table));
  write(output::sweep_files::summary, output::format_sweep_summary_json(table, info));
  if (!no_plots && !table.rows.empty()) {
    output::SweepPlotSpec spec;
    spec.title = info.name + (info.shard.empty() ? "" : " (shard " + info.shard + ")");
    try {
      const output::PlotResult plots = output::write_sweep_plots(table, spec, dir.path());
      for (const auto& f : plots.written) written.push_back(f);
      for (const auto& f : plots.failures) std::cerr << "servosim: warning: " << f.message << "\n";
      for (const auto& w : plots.warnings) std::cerr << "servosim: warning: " << w.message << "\n";
    } catch (const std::exception& e) {  // our words: what the table cannot be drawn with
      std::cerr << "servosim: warning: no plots: " << e.what() << "\n";
    }
  }
  return errors;
}

// Per law (a scene with its varied plugin parameters): converged / all, for the closing lines.
void print_rates(const output::SweepTable& table) {
  std::map<std::string, std::pair<std::size_t, std::size_t>> rates;
  std::vector<std::string> order;
  for (const auto& r : table.rows) {
    const std::string law = output::law_of(table, r);
    if (rates.find(law) == rates.end()) order.push_back(law);
    auto& [k, n] = rates[law];
    k += r.outcome == "converged" ? 1 : 0;
    ++n;
  }
  for (const auto& name : order) {
    const auto [k, n] = rates[name];
    const output::Interval ci = output::wilson_interval(k, n);
    std::printf("  %-32s converged %zu / %zu (%.1f %%, 95 %% interval %.1f - %.1f %%)\n", name.c_str(), k, n,
                100.0 * static_cast<double>(k) / static_cast<double>(n), 100.0 * ci.low, 100.0 * ci.high);
  }
}

std::string read_text(const std::string& path, const char* what) {
  const scene::files::FileRead read = scene::files::read_regular_file(path, kMaxResultsBytes, what);
  if (!read.problem.empty()) throw OutputError("cannot read " + std::string(what) + " '" + path + "': " + read.problem);
  return read.contents;
}

}  // namespace

bool parse_shard(const std::string& text, int& index, int& count) {
  const auto slash = text.find('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 == text.size()) return false;
  try {
    std::size_t used = 0;
    index = std::stoi(text.substr(0, slash), &used);
    if (used != slash) return false;
    count = std::stoi(text.substr(slash + 1), &used);
    if (used != text.size() - slash - 1) return false;
  } catch (const std::exception&) {
    return false;
  }
  return count >= 1 && index >= 0 && index < count;
}

int sweep_command(const SweepOptions& opt, const std::atomic<int>* interrupt) {
  // Under mpirun: rank r of K runs every K-th sample and rank 0 writes them
  // all; only rank 0 speaks (the others' text would repeat its own).
  const MpiSession mpi;
  if (mpi.rank() != 0) silence_this_rank();
  const host::SweepRunner runner(scene::load_sweep(opt.file), opt.plugin_path);
  const scene::Sweep& sw = runner.sweep();
  int shard = 0, shards = 1;
  if (!opt.shard.empty() && !parse_shard(opt.shard, shard, shards))
    throw OutputError("--shard: expected i/N with 0 <= i < N (e.g. 0/4), got '" + opt.shard + "'");
  std::vector<std::size_t> indices, mine;  // this shard's, this rank's
  for (std::size_t i = static_cast<std::size_t>(shard); i < runner.size(); i += static_cast<std::size_t>(shards))
    indices.push_back(i);
  for (std::size_t j = static_cast<std::size_t>(mpi.rank()); j < indices.size(); j += static_cast<std::size_t>(mpi.size()))
    mine.push_back(indices[j]);
  // The directory is checked, locked and cleared (by rank 0) before any sample runs.
  std::optional<OutputDir> out;
  std::string out_problem;
  if (mpi.rank() == 0) {
    try {
      out.emplace(opt.out.empty() ? "out/sweeps/" + sw.name : opt.out);
    } catch (const OutputError& e) {
      out_problem = e.what();
    }
  }
  if (mpi.broadcast(out_problem.empty() ? 1 : 0) == 0) {
    if (mpi.rank() == 0) throw OutputError(out_problem);
    return kBadInput;
  }
  int workers = opt.workers;
  if (workers == 0 && mpi.active())  // the node's cores shared among its ranks
    if (const char* local = std::getenv("OMPI_COMM_WORLD_LOCAL_SIZE"); local != nullptr && std::atoi(local) > 0)
      workers = std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / std::atoi(local));
  if (!opt.quiet) {
    std::cout << "servosim: sweep " << sw.name << " (" << opt.file << "): " << runner.size() << " samples ("
              << sw.scenes.size() << " scene(s) x " << runner.draws_per_scene() << ")"
              << (shards > 1 ? ", shard " + opt.shard + ": " + std::to_string(indices.size()) + " of them" : "")
              << (mpi.active() ? ", on " + std::to_string(mpi.size()) + " MPI ranks" : "") << "\n";
    std::cout.flush();
  }
  Progress progress(opt.quiet || mpi.rank() != 0, mine.size());
  const auto started = std::chrono::steady_clock::now();
  output::SweepTable table;
  table.param_columns = runner.param_columns();
  table.varied_columns = runner.varied_columns();
  table.rows = host::run_samples(
      runner, mine, workers, [&](std::size_t done, std::size_t total) { progress(done, total); }, interrupt);
  progress.finish();
  // Rank 0 gathers every rank's rows (as results.csv text: numbers round-trip exactly).
  const std::vector<std::string> parts = mpi.gather(output::format_results_csv(table));
  if (mpi.rank() != 0) return kDone;
  if (mpi.active()) {
    table.rows.clear();
    for (std::size_t r = 0; r < parts.size(); ++r)
      for (auto& row : output::parse_results_csv(parts[r], "rank " + std::to_string(r) + "'s rows").rows)
        table.rows.push_back(std::move(row));
    std::sort(table.rows.begin(), table.rows.end(),
              [](const output::SweepRow& a, const output::SweepRow& b) { return a.sample < b.sample; });
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  output::SweepInfo info{sw.name, sw.seed, runner.size(), shards > 1 ? opt.shard : std::string()};
  std::vector<std::string> written;
  const std::vector<std::string> errors = write_outputs(*out, table, info, opt.no_plots, written);
  const bool signalled = interrupt != nullptr && interrupt->load() != 0;
  const bool interrupted = signalled || table.rows.size() < indices.size();  // (another rank's signal: fewer rows)
  if (!opt.quiet) {
    if (interrupted) std::cout << "interrupted: " << table.rows.size() << " of " << indices.size() << " samples ran\n";
    char rate[128];
    std::snprintf(rate, sizeof rate, "ran %zu samples in %.3f s: %.1f samples/s\n", table.rows.size(), seconds,
                  seconds > 0 ? static_cast<double>(table.rows.size()) / seconds : 0.0);
    std::cout << rate;
    print_rates(table);
    std::cout << "wrote:\n";
    for (const auto& w : written) std::cout << "  " << w << "\n";
  }
  for (const auto& e : errors) std::cerr << "error: " << e << "\n";
  if (!errors.empty()) return kOutputFailed;
  if (interrupted) return kInterruptedBase + (signalled ? interrupt->load() : SIGINT);
  return kDone;
}

int merge_command(const MergeOptions& opt) {
  if (opt.shard_dirs.empty()) throw OutputError("merge: name the shards' output directories");
  output::SweepTable table;
  output::SweepInfo info;
  std::set<std::size_t> seen;
  for (std::size_t d = 0; d < opt.shard_dirs.size(); ++d) {
    const std::string& dir = opt.shard_dirs[d];
    const std::string results = dir + "/" + output::sweep_files::results, summary = dir + "/" + output::sweep_files::summary;
    output::SweepTable part;
    output::SweepInfo part_info;
    try {
      part = output::parse_results_csv(read_text(results, "a sweep's results.csv"), results);
      part_info = output::read_sweep_info(read_text(summary, "a sweep's summary.json"), summary);
    } catch (const OutputError&) {
      throw;
    } catch (const std::runtime_error& e) {  // our words, naming the file and line
      throw OutputError(std::string("merge: ") + e.what());
    }
    if (d == 0) {
      info = part_info;
      table.param_columns = part.param_columns;
      table.varied_columns = part.varied_columns;
    } else if (part_info.name != info.name || part_info.seed != info.seed ||
               part_info.samples_total != info.samples_total || part.varied_columns != table.varied_columns ||
               part.param_columns != table.param_columns) {
      throw OutputError("merge: '" + dir + "' holds another sweep (" + part_info.name + ", seed " +
                        std::to_string(part_info.seed) + ", " + std::to_string(part_info.samples_total) +
                        " samples) than '" + opt.shard_dirs.front() + "' (" + info.name + ", seed " +
                        std::to_string(info.seed) + ", " + std::to_string(info.samples_total) + " samples)");
    }
    for (auto& row : part.rows) {
      if (row.sample >= info.samples_total)
        throw OutputError("merge: " + results + ": sample " + std::to_string(row.sample) + " is beyond the sweep's " +
                          std::to_string(info.samples_total));
      if (!seen.insert(row.sample).second)
        throw OutputError("merge: sample " + std::to_string(row.sample) + " is in two shards (the second: '" + dir +
                          "')");
      table.rows.push_back(std::move(row));
    }
  }
  if (seen.size() != info.samples_total) {
    std::string missing;
    std::size_t count = 0;
    for (std::size_t i = 0; i < info.samples_total; ++i)
      if (seen.count(i) == 0 && count++ < 5) missing += (missing.empty() ? "" : ", ") + std::to_string(i);
    throw OutputError("merge: " + std::to_string(info.samples_total - seen.size()) + " of the sweep's " +
                      std::to_string(info.samples_total) + " samples are in no shard (" + missing +
                      (count > 5 ? ", ..." : "") + "): did every shard finish?");
  }
  std::sort(table.rows.begin(), table.rows.end(),
            [](const output::SweepRow& a, const output::SweepRow& b) { return a.sample < b.sample; });
  info.shard.clear();
  const OutputDir out(opt.out);
  std::vector<std::string> written;
  const std::vector<std::string> errors = write_outputs(out, table, info, opt.no_plots, written);
  if (!opt.quiet) {
    std::cout << "servosim: merged " << opt.shard_dirs.size() << " shard(s) of sweep " << info.name << ": "
              << table.rows.size() << " samples\n";
    print_rates(table);
    std::cout << "wrote:\n";
    for (const auto& w : written) std::cout << "  " << w << "\n";
  }
  for (const auto& e : errors) std::cerr << "error: " << e << "\n";
  return errors.empty() ? kDone : kOutputFailed;
}

}  // namespace servosim::cli
