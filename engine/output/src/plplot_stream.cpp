#include "plplot_stream.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include <plplot.h>

namespace servosim::output::detail {

namespace {

std::mutex& plplot_mutex() {
  static std::mutex m;
  return m;
}

// PLplot's abort handler is global: while a PlotStream holds the mutex it
// points at that stream's message buffer.
std::string* g_abort_messages = nullptr;

void on_plabort(PLCHAR_VECTOR message) {
  if (!g_abort_messages) return;
  if (!g_abort_messages->empty()) *g_abort_messages += "; ";
  *g_abort_messages += message ? message : "(no message)";
}

std::string g_messages;  // guarded by plplot_mutex()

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

PlotStream::PlotStream(const std::string& path, int width_px, int height_px)
    : lock_(plplot_mutex()), path_(path), tmp_path_(path + ".partial") {
  if (width_px < 100 || height_px < 100 || width_px > 10000 || height_px > 10000)
    throw std::invalid_argument("write_plots: plot size " + std::to_string(width_px) + "x" +
                                std::to_string(height_px) + " px must be within 100..10000 on each side");
  // PLplot exits the process when it cannot open its file: open it here first.
  std::FILE* probe = std::fopen(tmp_path_.c_str(), "wb");
  if (!probe) throw std::runtime_error("write_plots: cannot write '" + tmp_path_ + "': " + std::strerror(errno));
  std::fclose(probe);

  g_messages.clear();
  g_abort_messages = &g_messages;
  plsabort(on_plabort);

  plgstrm(&previous_stream_);
  PLINT stream = -1;
  plmkstrm(&stream);
  if (stream < 0) {
    plsabort(nullptr);
    g_abort_messages = nullptr;
    std::remove(tmp_path_.c_str());
    throw std::runtime_error("write_plots: PLplot has no free stream");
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
  g_abort_messages = nullptr;
  open_ = false;
}

void PlotStream::commit() {
  end();
  if (!g_messages.empty()) {
    std::remove(tmp_path_.c_str());
    throw std::runtime_error("write_plots: PLplot failed on '" + path_ + "': " + g_messages);
  }
  if (std::rename(tmp_path_.c_str(), path_.c_str()) != 0) {
    const int err = errno;
    std::remove(tmp_path_.c_str());
    throw std::runtime_error("write_plots: cannot move '" + tmp_path_ + "' to '" + path_ + "': " + std::strerror(err));
  }
}

PlotStream::~PlotStream() {
  if (open_) {
    end();
    std::remove(tmp_path_.c_str());  // not committed: leave no partial file
  }
}

}  // namespace servosim::output::detail
