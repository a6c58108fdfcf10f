#include "plplot_stream.hpp"

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include <unistd.h>

#include <plplot.h>

// Declared in PLplot's private header plplotP.h; exported by libplplot.
extern "C" void plexit(PLCHAR_VECTOR errormsg);
extern "C" void plwarn(PLCHAR_VECTOR errormsg);

namespace servosim::output::detail {

namespace {

// PLplot's abort handler is global; a plotting child runs one PlotStream at
// a time, and this holds that stream's messages.
std::string g_abort_messages;

void on_plabort(PLCHAR_VECTOR message) {
  if (!g_abort_messages.empty()) g_abort_messages += "; ";
  g_abort_messages += message ? message : "(no message)";
}

TestFault& fault() {
  static TestFault f;
  return f;
}

// The test hook, where a plot is being drawn.
void act_on_test_fault(const std::string& path) {
  const TestFault& f = fault();
  if (f.kind == TestFault::Kind::none || f.kind == TestFault::Kind::fork_fails) return;
  if (!f.file.empty() && std::filesystem::path(path).filename() != f.file) return;
  switch (f.kind) {
    case TestFault::Kind::plexit:
      plexit("servosim test hook: forced plexit()\n\x1b[1;31mwhile\x1b[0m\tdrawing\x07");
      break;
    case TestFault::Kind::signal:
      std::raise(f.signal);
      break;
    case TestFault::Kind::noise: {
      std::string chunk = "*** PLPLOT WARNING ***\nnoise \x1b[31mred\x1b[0m\r\x01\x02 ü \xff\xfe\n";
      for (std::size_t written = 0; written < 256 * 1024; written += chunk.size())
        std::fwrite(chunk.data(), 1, chunk.size(), stderr);
      std::printf("stdout noise\n");
      plwarn("test hook warning");
      break;
    }
    case TestFault::Kind::hang:
      for (;;) pause();
    default:
      break;
  }
}

// cmap0: background, foreground, grid, muted, then 10 series colors
// (matplotlib's "tab10", distinct and readable on white).
constexpr int kCmap0[][3] = {
    {255, 255, 255}, {0, 0, 0},       {225, 225, 225}, {130, 130, 130},
    {31, 119, 180},  {255, 127, 14},  {44, 160, 44},   {214, 39, 40},   {148, 103, 189},
    {140, 86, 75},   {227, 119, 194}, {127, 127, 127}, {188, 189, 34},  {23, 190, 207},
};
constexpr int kCmap0Size = sizeof(kCmap0) / sizeof(kCmap0[0]);
static_assert(kCmap0Size == kSeries0 + kNumSeries);

}  // namespace

void set_test_fault(TestFault f) { fault() = std::move(f); }
const TestFault& test_fault() { return fault(); }

std::string temp_path(const std::string& path, pid_t pid) {
  return path + "." + std::to_string(static_cast<long>(pid)) + ".partial";
}

PlotStream::PlotStream(const std::string& path, int width_px, int height_px)
    : path_(path), tmp_path_(temp_path(path, getpid())) {
  // PLplot exits the process when it cannot open its file: open it here first.
  std::FILE* probe = std::fopen(tmp_path_.c_str(), "wb");
  if (!probe) throw std::runtime_error("cannot write '" + tmp_path_ + "': " + std::strerror(errno));
  std::fclose(probe);

  g_abort_messages.clear();
  plsabort(on_plabort);

  plgstrm(&previous_stream_);
  PLINT stream = -1;
  plmkstrm(&stream);
  if (stream < 0) {
    plsabort(nullptr);
    std::remove(tmp_path_.c_str());
    throw std::runtime_error("PLplot has no free stream");
  }
  open_ = true;

  PLINT r[kCmap0Size], g[kCmap0Size], b[kCmap0Size];
  for (int i = 0; i < kCmap0Size; ++i) {
    r[i] = kCmap0[i][0];
    g[i] = kCmap0[i][1];
    b[i] = kCmap0[i][2];
  }
  plsdev("pngcairo");
  plsfnam(tmp_path_.c_str());
  plspage(0.0, 0.0, width_px, height_px, 0, 0);
  plscmap0n(kCmap0Size);  // before plscmap0, before plinit: the background is index 0
  plscmap0(r, g, b, kCmap0Size);
  plinit();
  plfont(1);  // sans serif
  plwidth(1.5);
}

void PlotStream::end() {
  if (!open_) return;
  plend1();  // writes the PNG and frees the stream
  plsstrm(previous_stream_);
  plsabort(nullptr);
  open_ = false;
}

void PlotStream::commit() {
  act_on_test_fault(path_);
  end();
  if (!g_abort_messages.empty()) {
    std::remove(tmp_path_.c_str());
    throw std::runtime_error("PLplot reported an error while drawing it: " + g_abort_messages);
  }
  if (std::rename(tmp_path_.c_str(), path_.c_str()) != 0) {
    const int err = errno;
    std::remove(tmp_path_.c_str());
    throw std::runtime_error("cannot move '" + tmp_path_ + "' to '" + path_ + "': " + std::strerror(err));
  }
}

PlotStream::~PlotStream() {
  if (open_) {
    end();
    std::remove(tmp_path_.c_str());  // not committed: leave no partial file
  }
}

}  // namespace servosim::output::detail
