#include "plot_process.hpp"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <mutex>
#include <thread>

#include <fcntl.h>
#include <poll.h>
#include <stdio_ext.h>
#include <sys/wait.h>
#include <unistd.h>

#include <plplot.h>

#include "plplot_stream.hpp"

namespace servosim::output::detail {

namespace {

// Held around pipe2() + fork() + closing the parent's write end: no other
// thread is then inside PLplot (or cairo, pango, fontconfig), and no other
// plotting child inherits this child's write end (its pipe would never end).
std::mutex& plplot_mutex() {
  static std::mutex m;
  return m;
}

// The libasan of GCC 12 (Debian 12) takes no lock of its allocator around
// fork(): a child made while another thread holds one deadlocks at its next
// allocation of that size (seen in pango's font-map thread). There, plotting
// threads take turns for a whole write_plots() call; the time limit ends a
// child that another thread's allocation still blocks.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSerializePlotting = true;
#else
constexpr bool kSerializePlotting = false;
#endif

std::mutex& sanitizer_mutex() {
  static std::mutex m;
  return m;
}

std::atomic<int> g_time_limit_for_test{0};

int time_limit_s() {
  const int t = g_time_limit_for_test.load();
  return t > 0 ? t : kPlotTimeLimitS;
}

// ---- the pipe's protocol ----------------------------------------------
//
// The child's stdout and stderr and its reports share one pipe, so that text
// lands between the reports of the plot that printed it. A report is a frame:
// NUL "SVP" (printed text never holds a NUL), a kind, the job index and the
// payload's length (native uint32), the payload. One frame fits PIPE_BUF.

constexpr char kMagic[4] = {'\0', 'S', 'V', 'P'};
constexpr std::size_t kHeaderSize = 4 + 1 + 4 + 4;
constexpr std::size_t kMaxPayload = 3500;
constexpr std::size_t kMaxTextPerJob = 64 * 1024;  // printed text kept per plot; the rest is read and dropped

enum FrameKind : char {
  kBegin = 'B',   // the child starts drawing job i
  kDone = 'D',    // job i written; payload: its warnings, one per line
  kFailed = 'F',  // job i not written; payload: why (an exception's text)
  kFatal = 'X',   // PLplot's plexit() during job i; payload: its message. The child ends.
};

constexpr int kExitFatal = 70;       // the child's status after plexit()
constexpr int kExitLostParent = 71;  // the pipe broke

// ---- the child ---------------------------------------------------------

// The child's own state (one thread there): where reports go, which job runs.
struct ChildState {
  int fd = -1;
  std::uint32_t job = 0;
};
ChildState g_child;

bool write_all(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

void report(FrameKind kind, std::uint32_t job, std::string_view payload) {
  std::fflush(stdout);  // text printed so far lands before the report
  if (payload.size() > kMaxPayload) payload = payload.substr(0, kMaxPayload);
  char frame[kHeaderSize + kMaxPayload];
  const auto size = static_cast<std::uint32_t>(payload.size());
  std::memcpy(frame, kMagic, 4);
  frame[4] = kind;
  std::memcpy(frame + 5, &job, 4);
  std::memcpy(frame + 9, &size, 4);
  if (!payload.empty()) std::memcpy(frame + kHeaderSize, payload.data(), payload.size());
  if (!write_all(g_child.fd, frame, kHeaderSize + payload.size())) _exit(kExitLostParent);
}

// plsexit(): called by plexit() before its banner, plend() and exit(). We
// leave here instead: _exit() runs no atexit handler and no static destructor
// of the parent's copy.
int on_plexit(PLCHAR_VECTOR message) {
  report(kFatal, g_child.job, message ? message : "");
  _exit(kExitFatal);
}

[[noreturn]] void child_main(const std::vector<PlotJob>& jobs, std::size_t first, int fd) {
  // The parent's unwritten stdio buffers came along: drop them, or they would
  // be written twice.
  __fpurge(stdout);
  __fpurge(stderr);
  if (dup2(fd, STDOUT_FILENO) < 0 || dup2(fd, STDERR_FILENO) < 0) _exit(kExitLostParent);
  g_child.fd = fd;
  // The parent's handlers are not for this process. Ctrl-C reaches the whole
  // process group: the parent decides what an interrupt means, the child
  // finishes its plots. SIGPIPE: the parent is gone, so stop.
  std::signal(SIGINT, SIG_IGN);
  for (int sig : {SIGTERM, SIGHUP, SIGQUIT, SIGUSR1, SIGUSR2, SIGALRM, SIGCHLD, SIGPIPE}) std::signal(sig, SIG_DFL);
  plsexit(on_plexit);

  for (std::size_t i = first; i < jobs.size(); ++i) {
    g_child.job = static_cast<std::uint32_t>(i);
    report(kBegin, g_child.job, {});
    try {
      std::vector<std::string> warnings;
      jobs[i].draw(jobs[i].path, warnings);
      std::string text;
      for (const std::string& w : warnings) text += w + "\n";
      report(kDone, g_child.job, text);
    } catch (const std::exception& e) {
      report(kFailed, g_child.job, e.what());
    } catch (...) {
      report(kFailed, g_child.job, "an unknown exception");
    }
  }
  std::fflush(stdout);
  _exit(0);
}

// ---- the parent --------------------------------------------------------

pid_t start_child() {
  if (test_fault().kind == TestFault::Kind::fork_fails) {
    errno = EAGAIN;
    return -1;
  }
  // EAGAIN: a process limit, often passing: try a little later, twice.
  for (int attempt = 0;; ++attempt) {
    const pid_t pid = fork();
    if (pid >= 0 || errno != EAGAIN || attempt == 2) return pid;
    std::this_thread::sleep_for(std::chrono::milliseconds(attempt == 0 ? 10 : 100));
  }
}

// What the parent learnt about each job from one child.
struct JobTrace {
  bool begun = false, finished = false;
  char end = 0;          // kDone, kFailed or kFatal
  std::string payload;   // of that end
  std::string text;      // what the child printed while on this job (its first kMaxTextPerJob bytes)
};

class StreamParser {
 public:
  StreamParser(std::vector<JobTrace>& traces, std::size_t first) : traces_(traces), current_(first) {}

  void feed(const char* data, std::size_t size) {
    buffer_.append(data, size);
    parse(false);
  }
  void finish() { parse(true); }
  // Jobs begun so far: each restarts the parent's clock.
  std::size_t begun() const { return begun_; }

 private:
  void text(std::string_view t) {
    if (current_ >= traces_.size() || t.empty()) return;
    JobTrace& j = traces_[current_];
    const std::size_t room = kMaxTextPerJob > j.text.size() ? kMaxTextPerJob - j.text.size() : 0;
    j.text.append(t.substr(0, room));
  }

  void frame(char kind, std::uint32_t job, std::string payload) {
    if (job >= traces_.size()) return;
    JobTrace& j = traces_[job];
    if (kind == kBegin) {
      j.begun = true;
      current_ = job;
      ++begun_;
    } else if (kind == kDone || kind == kFailed || kind == kFatal) {
      j.begun = j.finished = true;
      j.end = kind;
      j.payload = std::move(payload);
    }
  }

  void parse(bool at_end) {
    std::size_t pos = 0;
    while (pos < buffer_.size()) {
      const std::size_t nul = buffer_.find('\0', pos);
      if (nul == std::string::npos) {
        text(std::string_view(buffer_).substr(pos));
        pos = buffer_.size();
        break;
      }
      text(std::string_view(buffer_).substr(pos, nul - pos));
      pos = nul;
      const std::size_t left = buffer_.size() - pos;
      const std::size_t magic = std::min<std::size_t>(left, 4);
      if (buffer_.compare(pos, magic, kMagic, magic) != 0) {
        ++pos;  // a NUL that starts no frame: dropped
        continue;
      }
      if (left < kHeaderSize) break;  // wait for the rest
      std::uint32_t job = 0, size = 0;
      std::memcpy(&job, buffer_.data() + pos + 5, 4);
      std::memcpy(&size, buffer_.data() + pos + 9, 4);
      if (size > kMaxPayload) {  // not one of ours
        ++pos;
        continue;
      }
      if (left < kHeaderSize + size) break;
      frame(buffer_[pos + 4], job, buffer_.substr(pos + kHeaderSize, size));
      pos += kHeaderSize + size;
    }
    buffer_.erase(0, pos);
    if (at_end && !buffer_.empty()) {  // a frame cut short: the child died writing it
      buffer_.clear();
    }
  }

  std::vector<JobTrace>& traces_;
  std::size_t current_;
  std::size_t begun_ = 0;
  std::string buffer_;
};

struct ChildEnd {
  bool known = false;  // false: waitpid() could not tell (SIGCHLD ignored or reaped elsewhere)
  int status = 0;
  bool timed_out = false;
};

// Reads the child's pipe until it ends or the child ends; kills a child whose
// plot runs past the time limit (text it prints does not count as progress).
ChildEnd follow_child(pid_t pid, int fd, StreamParser& parser) {
  ChildEnd end;
  const int flags = fcntl(fd, F_GETFL);
  if (flags >= 0) fcntl(fd, F_SETFL, flags | O_NONBLOCK);
  using Clock = std::chrono::steady_clock;
  auto deadline = Clock::now() + std::chrono::seconds(time_limit_s());
  bool reaped = false;
  char buf[16384];
  auto drain = [&]() {  // false at the pipe's end
    for (;;) {
      const ssize_t n = ::read(fd, buf, sizeof buf);
      if (n > 0) {
        const std::size_t begun = parser.begun();
        parser.feed(buf, static_cast<std::size_t>(n));
        if (parser.begun() != begun && !end.timed_out) deadline = Clock::now() + std::chrono::seconds(time_limit_s());
        continue;
      }
      if (n == 0) return false;
      if (errno == EINTR) continue;
      return errno == EAGAIN || errno == EWOULDBLOCK;  // another error: treat as the end
    }
  };
  auto reap = [&](int options) {
    for (;;) {
      int status = 0;
      const pid_t r = waitpid(pid, &status, options);
      if (r == pid) {
        end.known = true;
        end.status = status;
        return true;
      }
      if (r == 0) return false;  // WNOHANG: still running
      if (errno == EINTR) continue;
      return true;  // ECHILD: gone, status unknown
    }
  };
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    const int r = poll(&p, 1, 250);
    if (r < 0 && errno != EINTR) break;
    if (r > 0 && !drain()) break;
    // A child that ended while another process still holds its pipe open:
    // what it wrote is in the pipe, read it and stop.
    if (r == 0 && !reaped && reap(WNOHANG)) {
      reaped = true;
      drain();
      break;
    }
    if (Clock::now() > deadline && !end.timed_out) {
      end.timed_out = true;
      kill(pid, SIGKILL);
      deadline = Clock::now() + std::chrono::seconds(5);  // to see the pipe end
    } else if (end.timed_out && Clock::now() > deadline) {
      break;
    }
  }
  parser.finish();
  if (!reaped) reap(0);
  return end;
}

// `when`: "while drawing it" or "before drawing it".
std::string how_it_ended(const ChildEnd& end, const char* when) {
  if (end.timed_out)
    return "drawing it took longer than " + std::to_string(time_limit_s()) + " s, so the plotting process was stopped";
  if (end.known && WIFSIGNALED(end.status)) {
    const int sig = WTERMSIG(end.status);
    const char* name = strsignal(sig);
    return "the plotting process was killed by signal " + std::to_string(sig) +
           (name ? std::string(" (") + name + ")" : "") + " " + when;
  }
  if (end.known && WIFEXITED(end.status))
    return "the plotting process exited with status " + std::to_string(WEXITSTATUS(end.status)) + " " + when;
  return std::string("the plotting process ended ") + when;
}

std::string printed(const JobTrace& t) {
  const std::string c = clean_child_text(t.text);
  return c.empty() ? c : "; it printed: " + c;
}

std::string not_written(const PlotJob& job, const std::string& why) {
  return "write_plots: the " + job.what + " ('" + job.path + "') was not written: " + why;
}

void remove_leftovers(const PlotJob& job, pid_t pid) {
  std::remove(temp_path(job.path, pid).c_str());
  std::remove(job.path.c_str());  // an earlier run's file would pass for this run's
}

// Runs jobs[first..] in one child; returns the index where the next child starts.
std::size_t run_in_child(const std::vector<PlotJob>& jobs, std::size_t first, std::vector<PlotOutcome>& out) {
  int fds[2] = {-1, -1};
  pid_t pid = -1;
  std::string start_error;
  {
    std::lock_guard<std::mutex> lock(plplot_mutex());
    if (pipe2(fds, O_CLOEXEC) != 0) {
      start_error = std::string("cannot make a pipe: ") + std::strerror(errno);
    } else {
      pid = start_child();
      if (pid == 0) {
        ::close(fds[0]);
        child_main(jobs, first, fds[1]);
      }
      const int err = errno;
      ::close(fds[1]);
      if (pid < 0) {
        ::close(fds[0]);
        start_error = std::string("cannot start a plotting process: fork: ") + std::strerror(err);
      }
    }
  }
  if (pid < 0) {
    for (std::size_t i = first; i < jobs.size(); ++i) {
      out[i].error = not_written(jobs[i], start_error);
      std::remove(jobs[i].path.c_str());
    }
    return jobs.size();
  }

  std::vector<JobTrace> traces(jobs.size());
  StreamParser parser(traces, first);
  const ChildEnd end = follow_child(pid, fds[0], parser);
  ::close(fds[0]);

  for (std::size_t i = first; i < jobs.size(); ++i) {
    const JobTrace& t = traces[i];
    PlotOutcome& o = out[i];
    if (t.finished && t.end == kDone) {
      o.written = true;
      std::string_view w = t.payload;
      while (!w.empty()) {
        const std::size_t nl = w.find('\n');
        const std::string_view line = w.substr(0, nl);
        if (!line.empty()) o.warnings.push_back("write_plots: the " + jobs[i].what + ": " + std::string(line));
        w = nl == std::string_view::npos ? std::string_view() : w.substr(nl + 1);
      }
      const std::string c = clean_child_text(t.text);
      if (!c.empty())
        o.warnings.push_back("write_plots: the " + jobs[i].what + ": PLplot or its libraries printed: " + c);
      continue;
    }
    if (t.finished) {
      o.error = not_written(jobs[i], t.end == kFatal ? "PLplot stopped with a fatal error while drawing it: " +
                                                           clean_child_text(t.payload)
                                                     : clean_child_text(t.payload));
      o.error += printed(t);
      remove_leftovers(jobs[i], pid);
      if (t.end == kFatal) return i + 1;  // the child is gone: the next one goes on
      continue;
    }
    // Not finished: this job ended the child (or the child ended before it).
    o.error = not_written(jobs[i], how_it_ended(end, t.begun ? "while drawing it" : "before drawing it") + printed(t));
    remove_leftovers(jobs[i], pid);
    return i + 1;
  }
  return jobs.size();
}

// A UTF-8 character at s[i], or '?' for a byte that starts none.
void append_utf8_or_mark(std::string& out, std::string_view s, std::size_t& i) {
  const auto c = static_cast<unsigned char>(s[i]);
  const std::size_t n = c >= 0xC2 && c <= 0xDF ? 2 : c >= 0xE0 && c <= 0xEF ? 3 : c >= 0xF0 && c <= 0xF4 ? 4 : 0;
  bool ok = n > 0 && i + n <= s.size();
  for (std::size_t k = 1; ok && k < n; ++k) ok = (static_cast<unsigned char>(s[i + k]) & 0xC0) == 0x80;
  if (ok) {
    out.append(s.substr(i, n));
    i += n;
  } else {
    out += '?';
    ++i;
  }
}

// One line without escapes or control characters, spaces collapsed.
std::string clean_line(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c == 0x1b) {  // ESC: a CSI sequence ESC [ ... final, or ESC and one character
      ++i;
      if (i < s.size() && s[i] == '[') {
        ++i;
        while (i < s.size() && !(s[i] >= 0x40 && s[i] <= 0x7e)) ++i;
      }
      if (i < s.size()) ++i;
      continue;
    }
    if (c < 0x20 || c == 0x7f) {
      out += ' ';
      ++i;
    } else if (c < 0x80) {
      out += static_cast<char>(c);
      ++i;
    } else {
      append_utf8_or_mark(out, s, i);
    }
  }
  std::string collapsed;
  for (char c : out) {
    if (c == ' ' && (collapsed.empty() || collapsed.back() == ' ')) continue;
    collapsed += c;
  }
  while (!collapsed.empty() && collapsed.back() == ' ') collapsed.pop_back();
  return collapsed;
}

bool is_banner(const std::string& line) {
  if (line == "Program aborted") return true;
  return line.size() > 6 && line.compare(0, 3, "***") == 0 && line.compare(line.size() - 3, 3, "***") == 0 &&
         line.find("PLPLOT") != std::string::npos;
}

}  // namespace

void set_plot_time_limit_for_test(int seconds) { g_time_limit_for_test.store(seconds); }

std::unique_lock<std::mutex> serialize_for_sanitizer() {
  if (!kSerializePlotting) return {};
  return std::unique_lock<std::mutex>(sanitizer_mutex());
}

std::string clean_child_text(std::string_view raw, std::size_t max_chars) {
  std::vector<std::pair<std::string, int>> lines;  // line, times repeated
  std::size_t start = 0;
  while (start <= raw.size()) {
    std::size_t stop = raw.find_first_of("\r\n", start);
    if (stop == std::string_view::npos) stop = raw.size();
    const std::string line = clean_line(raw.substr(start, stop - start));
    start = stop + 1;
    if (line.empty() || is_banner(line)) continue;
    const auto seen = std::find_if(lines.begin(), lines.end(), [&](const auto& l) { return l.first == line; });
    if (seen != lines.end()) {
      ++seen->second;
      continue;
    }
    lines.emplace_back(line, 1);
    // Enough to fill the message: skip the rest of a long output.
    std::size_t total = 0;
    for (const auto& l : lines) total += l.first.size() + 2;
    if (total > 4 * max_chars) break;
  }
  std::string out;
  for (const auto& [line, times] : lines) {
    if (!out.empty()) out += "; ";
    out += line;
    if (times > 1) out += " (" + std::to_string(times) + " times)";
  }
  if (out.size() > max_chars) {
    std::size_t cut = max_chars;
    while (cut > 0 && (static_cast<unsigned char>(out[cut]) & 0xC0) == 0x80) --cut;  // not inside a UTF-8 character
    out.resize(cut);
    while (!out.empty() && out.back() == ' ') out.pop_back();
    out += "...";
  }
  return out;
}

std::vector<PlotOutcome> run_plot_jobs(const std::vector<PlotJob>& jobs) {
  std::vector<PlotOutcome> out(jobs.size());
  std::size_t next = 0;
  while (next < jobs.size()) next = run_in_child(jobs, next, out);
  return out;
}

}  // namespace servosim::output::detail
