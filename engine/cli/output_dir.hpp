// The output directory of `servosim run` (docs/outputs.md, "How outputs are
// written"): checked before the run starts, locked so that a second run into
// it refuses at once, and emptied of an earlier run's outputs, so that
// nothing stale ever stands beside what this run writes.
#pragma once

#include <stdexcept>
#include <string>

namespace servosim::cli {

// The directory cannot be used; the message is in our words and exit code 2.
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class OutputDir {
 public:
  // Creates `path` (and its parents) if needed, checks it is a writable
  // directory, takes its lock (DIR/.servosim.lock, flock: released when this
  // process ends, whatever ends it) and removes the files an earlier run or sweep
  // wrote there (log.csv, results.csv, summary.json, the plots, partial files). Throws
  // OutputError: an empty name, a path that is a file, not writable, too long,
  // or a directory in use by another run.
  explicit OutputDir(const std::string& path);
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
  int lock_fd_ = -1;
};

}  // namespace servosim::cli
