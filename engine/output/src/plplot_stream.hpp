// PlotStream: one PLplot stream writing one PNG, with PLplot's global state
// fenced off. Internal to engine/output.
//
// PLplot keeps global state (current stream, handlers), so a PlotStream holds
// a process-wide mutex for its lifetime, makes a fresh stream and ends it
// (plend1) in the destructor, then restores the stream that was current. It
// draws into a temporary file next to the target and renames it on commit(),
// so a failed plot leaves no partial PNG. PLplot's abort messages go into
// the stream instead of stderr; commit() throws if there was one.
#pragma once

#include <mutex>
#include <string>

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

  std::unique_lock<std::mutex> lock_;
  std::string path_, tmp_path_;
  int previous_stream_ = 0;
  bool open_ = false;
};

}  // namespace servosim::output::detail
