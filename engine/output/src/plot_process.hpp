// Drawing plots in a child process. Internal to engine/output.
//
// PLplot ends the process on a fatal error (plexit() calls exit()) and prints
// banners on stderr; cairo, pango and fontconfig can crash on bad input. So
// write_plots() draws in a child: fork() under the process-wide PLplot mutex
// (no other thread is inside PLplot or its libraries then), the child sends
// its stdout and stderr and a result per plot through one pipe and leaves
// with _exit(), and the parent turns whatever happened to it into a result
// per plot. The parent only reads the pipe: a child that dies cannot raise
// SIGPIPE in it.
#pragma once

#include <cstddef>
#include <functional>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

namespace servosim::output::detail {

struct PlotJob {
  std::string path;  // the PNG to write
  std::string what;  // the plot, for messages: "velocity plot"
  // Runs in the child: draws `path` (through a PlotStream, which writes a
  // temporary file and renames it) and adds what a user should know about
  // the data to `warnings`. Throws on failure.
  std::function<void(const std::string& path, std::vector<std::string>& warnings)> draw;
};

struct PlotOutcome {
  bool written = false;
  std::string error;                  // when not written: a sentence naming the plot and the file
  std::vector<std::string> warnings;  // when written: each a sentence naming the plot
};

// Runs the jobs in order, in child processes, and says what became of each.
// A job that kills its child (PLplot's exit, a crash, a signal, a hang past
// kPlotTimeLimitS) fails alone: the jobs after it run in a new child. A
// failed job leaves neither its temporary file nor a file at `path` (one
// from an earlier run is removed). Never throws for what happens in a child;
// a failed fork() fails the jobs it would have run.
std::vector<PlotOutcome> run_plot_jobs(const std::vector<PlotJob>& jobs);

// In an AddressSanitizer build, a lock that write_plots() holds for its whole
// call, so that no other plotting thread allocates while one forks (see
// plot_process.cpp); elsewhere an empty lock.
std::unique_lock<std::mutex> serialize_for_sanitizer();

// Longest time one plot may take, in seconds: then its child is killed.
inline constexpr int kPlotTimeLimitS = 120;
// Test hook (tests/output only): another limit, in seconds; 0 restores kPlotTimeLimitS.
void set_plot_time_limit_for_test(int seconds);

// Text a child printed (PLplot's, cairo's, pango's), made fit for one line of
// a message: PLplot's banners dropped, terminal escapes and other control
// characters removed, invalid UTF-8 replaced by '?', a line seen again counted, not repeated,
// lines joined by "; ", cut to about `max_chars` bytes ("..." marks a cut).
std::string clean_child_text(std::string_view raw, std::size_t max_chars = 300);

}  // namespace servosim::output::detail
