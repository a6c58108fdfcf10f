// PlotStream: one PLplot stream writing one PNG. Internal to engine/output.
//
// A PlotStream is used only inside a plotting child process (plot_process.hpp),
// where one thread runs: it makes a fresh stream and ends it (plend1) in the
// destructor, then restores the stream that was current, so nothing of one
// plot leaks into the next. It draws into temp_path(path, getpid()) and
// renames that to `path` on commit(), so a failed plot leaves no partial PNG.
// PLplot's abort messages (plabort) go into the stream instead of stderr;
// commit() throws if there was one.
#pragma once

#include <string>

#include <sys/types.h>

namespace servosim::output::detail {

// cmap0 indices set by PlotStream.
enum PlotColor : int {
  kBackground = 0,  // white
  kForeground = 1,  // black: axes, labels
  kGrid = 2,        // light gray
  kMuted = 3,       // mid gray
  kSeries0 = 4,     // first of kNumSeries distinct series colors
};
inline constexpr int kNumSeries = 10;

// The temporary file the process `pid` draws `path` into: "<path>.<pid>.partial".
// Unique to the process, so two processes plotting into one folder never
// share one, and the parent knows its dead child's file.
std::string temp_path(const std::string& path, pid_t pid);

class PlotStream {
 public:
  PlotStream(const std::string& path, int width_px, int height_px);
  ~PlotStream();
  PlotStream(const PlotStream&) = delete;
  PlotStream& operator=(const PlotStream&) = delete;

  // Ends the stream (the PNG is written then) and moves it to `path`.
  // Throws std::runtime_error if PLplot reported an error or the file
  // cannot be moved.
  void commit();

  // Series color index for the i-th line (cycles).
  static int series(int i) { return kSeries0 + (i % kNumSeries); }

 private:
  void end();

  std::string path_, tmp_path_;
  int previous_stream_ = 0;
  bool open_ = false;
};

// ---- test hook: for tests/output only, never set by the engine ---------
//
// Makes the plot written to a file named `file` ("velocity.png"; empty: every
// plot) fail the way PLplot, its libraries or the system can: PlotStream::commit
// acts before ending the stream, that is while the plot is being drawn, inside
// the plotting child. Lives in the parent's memory and reaches the child
// through fork().
struct TestFault {
  enum class Kind {
    none,
    plexit,      // PLplot's plexit(): the exit that ends a process
    signal,      // raise(signal) in the child: a crash (SIGSEGV), SIGPIPE, SIGKILL
    noise,       // 256 KiB of banners, escapes and control characters on stderr, then a normal end
    hang,        // never ends (with set_plot_time_limit_for_test, plot_process.hpp)
    fork_fails,  // fork() fails with EAGAIN (checked in plot_process.cpp)
  };
  Kind kind = Kind::none;
  std::string file;
  int signal = 0;
};
void set_test_fault(TestFault fault);
const TestFault& test_fault();

}  // namespace servosim::output::detail
