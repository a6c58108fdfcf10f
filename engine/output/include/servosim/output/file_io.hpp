// Writing a run's files so that nothing is lost and nothing half-written
// stands beside a stale file (docs/outputs.md, "How outputs are written").
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "servosim/output/run_log.hpp"

namespace servosim::output {

// A temporary file name beside `path`, unique to this process and call:
// "<path>.<pid>.<n>.partial".
std::string temporary_beside(const std::string& path);

// A file written whole or not at all: the text goes to a temporary file
// beside `path`; commit() flushes it to disk (fsync) and renames it over
// `path`, so readers see the old file or the new one, never a part. Without
// commit() (an error, an exception) the temporary file is removed. Errors
// throw std::runtime_error "cannot write '<path>': <the system's reason>".
class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  void write(const char* data, std::size_t size);
  void write(const std::string& text) { write(text.data(), text.size()); }
  void commit();

 private:
  [[noreturn]] void fail(int err);
  std::string path_, tmp_;
  int fd_ = -1;
};

// AtomicFile(path), write(content), commit().
void write_file_atomically(const std::string& path, const std::string& content);

// log.csv written while a run goes: the header when opened, each row added to
// a buffer that is written out when it holds ~64 KiB or when `flush_every`
// of wall time has passed since the last write (checked at each row), and at
// close(). Only whole rows are written, so a killed process (SIGKILL, power
// loss) leaves every row written so far readable (read_csv ignores an
// unterminated last line). Memory does not grow with the run's length.
// Write errors (disk full, EIO) do not throw: the first is kept in error()
// and later rows are dropped; close() returns false then.
class LogStream {
 public:
  // Creates (truncates) `path`. Throws std::runtime_error in our words if it
  // cannot be created.
  LogStream(const std::string& path, const std::vector<Column>& columns,
            std::chrono::milliseconds flush_every = std::chrono::milliseconds(1000));
  ~LogStream();
  LogStream(const LogStream&) = delete;
  LogStream& operator=(const LogStream&) = delete;

  // One row of columns().size() values.
  void append(const double* row);
  // Writes what is buffered, fsyncs and closes. Returns false (see error())
  // on any failure. Idempotent.
  bool close();

  const std::string& path() const { return path_; }
  const std::string& error() const { return error_; }
  std::uint64_t rows() const { return rows_; }

 private:
  void write_buffer();

  std::string path_;
  std::vector<Column> columns_;
  std::chrono::milliseconds flush_every_;
  std::chrono::steady_clock::time_point last_write_;
  std::string buffer_;
  std::string error_;
  std::uint64_t rows_ = 0;
  int fd_ = -1;
};

// The system's reason for errno `err`, in words ("No space left on device"),
// for messages: the one place that turns an errno into text.
std::string system_reason(int err);

}  // namespace servosim::output
