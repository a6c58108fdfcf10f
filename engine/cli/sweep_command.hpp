// `servosim sweep SWEEP.yaml` and `servosim merge` (docs/sweeps.md): a
// sweep's samples on every core (or one shard of them), results.csv,
// summary.json and the plots in the output directory; merge joins the shards' outputs into
// the whole sweep's, byte for byte what one process would have written.
#pragma once

#include <atomic>
#include <string>
#include <vector>

namespace servosim::cli {

struct SweepOptions {
  std::string file;
  std::string out;  // empty: out/sweeps/<sweep name>
  int workers = 0;  // 0: every core
  std::string shard;  // "i/N" (0 <= i < N): the samples with index % N == i
  bool quiet = false;
  bool no_plots = false;
  std::vector<std::string> plugin_path;
};

// Exit codes as `servosim run`: 0 every sample ran (whatever its outcome),
// 2 bad input, 4 an output could not be written, 128 + signal interrupted
// (the samples that ran are written). Throws SceneError / SetupError /
// OutputError for main to report.
int sweep_command(const SweepOptions& options, const std::atomic<int>* interrupt);

struct MergeOptions {
  std::vector<std::string> shard_dirs;
  std::string out;
  bool quiet = false;
  bool no_plots = false;
};
int merge_command(const MergeOptions& options);

// "i/N" -> (i, N); false when malformed or i >= N.
bool parse_shard(const std::string& text, int& index, int& count);

}  // namespace servosim::cli
