// Plots are drawn in a child process: whatever PLplot or its libraries do
// there (exit, crash, print, hang) becomes a failure or a warning of one
// plot, never the end of the test process or text on its terminal.
#include "plot_process.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "plplot_stream.hpp"
#include "servosim/output/log_columns.hpp"
#include "servosim/output/plots.hpp"
#include "test_files.hpp"

namespace servosim::output {
namespace {

namespace fs = std::filesystem;
using detail::TestFault;

fs::path test_dir(const std::string& name) {
  const fs::path dir = test::temp_path("plot_process_test", name);
  fs::remove_all(dir);
  return dir;
}

// A short run with the standard columns: two image points converging.
RunLog small_run(int n = 40) {
  RunLog log(standard_columns({"x1", "y1", "x2", "y2"}));
  for (int k = 0; k < n; ++k) {
    double* row = log.append_row();
    const double d = std::exp(-0.1 * k);
    std::size_t c = 0;
    row[c++] = k;
    row[c++] = 0.1 * k;
    row[c++] = 0.2 * d;
    row[c++] = 0.5;
    for (int j = 0; j < 6; ++j) row[c++] = (j + 1) * 0.01 * d;
    for (int j = 0; j < 6; ++j) row[c++] = 0.1 * j * d;
    const double s[4] = {-0.1 - 0.1 * d, -0.1 + 0.05 * d, 0.1 + 0.1 * d, 0.1 - 0.05 * d};
    const double s_star[4] = {-0.1, -0.1, 0.1, 0.1};
    for (int i = 0; i < 4; ++i) {
      row[c++] = s[i];
      row[c++] = s_star[i];
      row[c++] = s[i] - s_star[i];
    }
    row[c++] = 4;
    row[c++] = 2.0;
    row[c++] = 0.5;
  }
  return log;
}

PlotSpec small_spec() {
  PlotSpec spec;
  ImageView view;
  view.camera = "cam";
  view.points = {image_point_from_features("1", "x1", "y1"), image_point_from_features("2", "x2", "y2")};
  view.area = ImageArea{-0.4, 0.4, -0.3, 0.3};
  spec.image_views = {view};
  return spec;
}

const char* const kAllPlots[] = {plot_files::image_trajectories, plot_files::velocity, plot_files::error,
                                 plot_files::camera_trajectory, plot_files::features};

std::string issues(const PlotResult& r) {
  std::string out;
  for (const PlotIssue& f : r.failures) out += "\n  failure: " + f.message;
  for (const PlotIssue& w : r.warnings) out += "\n  warning: " + w.message;
  return out;
}

bool has_control_characters(const std::string& s) {
  for (unsigned char c : s)
    if (c < 0x20 || c == 0x7f) return true;
  return false;
}

std::vector<std::string> files_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::vector<std::string> all_but(const char* missing) {
  std::vector<std::string> names;
  for (const char* n : kAllPlots)
    if (std::string(n) != missing) names.push_back(n);
  std::sort(names.begin(), names.end());
  return names;
}

// Marks that the parent's atexit handlers or static destructors ran in a
// child: a child must leave with _exit().
std::string g_marker_path;
pid_t g_test_pid = 0;

void mark_if_child(const char* what) {
  if (getpid() == g_test_pid || g_marker_path.empty()) return;
  std::ofstream(g_marker_path, std::ios::app) << what << " ran in pid " << getpid() << "\n";
}

struct StaticWithDestructor {
  ~StaticWithDestructor() { mark_if_child("a static destructor"); }
} g_static_with_destructor;

class PlotProcess : public ::testing::Test {
 protected:
  void SetUp() override {
    g_test_pid = getpid();
    g_marker_path = test::temp_path("plot_process_test", "child_ran_exit_handlers.txt");
    fs::remove(g_marker_path);
    static bool registered = false;
    if (!registered) {
      std::atexit([] { mark_if_child("an atexit handler"); });
      registered = true;
    }
  }
  void TearDown() override {
    detail::set_test_fault({});
    detail::set_plot_time_limit_for_test(0);
    EXPECT_FALSE(fs::exists(g_marker_path)) << test::read_file(g_marker_path);
  }

  // write_plots with stdout and stderr captured: both must stay empty.
  PlotResult plot(const fs::path& dir, const PlotSpec& spec = small_spec()) {
    ::testing::internal::CaptureStdout();
    ::testing::internal::CaptureStderr();
    PlotResult r = write_plots(small_run(), spec, dir.string());
    EXPECT_EQ(::testing::internal::GetCapturedStdout(), "");
    EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
    return r;
  }
};

TEST_F(PlotProcess, PlexitInTheChildFailsOnePlotOnly) {
  const fs::path dir = test_dir("plexit");
  fs::create_directories(dir);
  std::ofstream((dir / plot_files::velocity).string()) << "an earlier run's plot";  // stale
  detail::set_test_fault({TestFault::Kind::plexit, plot_files::velocity, 0});
  const PlotResult r = plot(dir);

  ASSERT_EQ(r.failures.size(), 1u) << issues(r);
  const PlotIssue& f = r.failures[0];
  EXPECT_EQ(f.path, (dir / plot_files::velocity).string());
  EXPECT_NE(f.message.find("write_plots: the velocity plot ('" + f.path + "') was not written"), std::string::npos)
      << f.message;
  EXPECT_NE(f.message.find("PLplot stopped with a fatal error while drawing it"), std::string::npos) << f.message;
  EXPECT_NE(f.message.find("fatal error while drawing it: servosim test hook: forced plexit(); while drawing"),
            std::string::npos)
      << f.message;
  EXPECT_EQ(f.message.find("PLPLOT"), std::string::npos) << f.message;
  EXPECT_FALSE(has_control_characters(f.message)) << f.message;
  // The other plots are drawn (the error plot and after in a second child);
  // no partial file, and the stale plot is gone.
  EXPECT_EQ(r.written.size(), 4u) << issues(r);
  EXPECT_EQ(files_in(dir), all_but(plot_files::velocity));
}

TEST_F(PlotProcess, PlexitOnEveryPlotFailsEachInItsOwnWords) {
  const fs::path dir = test_dir("plexit_all");
  detail::set_test_fault({TestFault::Kind::plexit, "", 0});
  const PlotResult r = plot(dir);
  EXPECT_TRUE(r.written.empty());
  ASSERT_EQ(r.failures.size(), 5u);
  const char* const what[] = {"image trajectories plot of camera 'cam'", "velocity plot", "error plot",
                              "camera trajectory plot", "features plot"};
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_NE(r.failures[i].message.find("the " + std::string(what[i]) + " ("), std::string::npos)
        << r.failures[i].message;
    EXPECT_EQ(r.failures[i].path, (dir / kAllPlots[i]).string());
  }
  EXPECT_TRUE(files_in(dir).empty());
}

TEST_F(PlotProcess, ACrashOrASignalInTheChildFailsThatPlot) {
  // SIGPIPE too: it kills the child, never the parent, which only reads.
  for (const int sig : {SIGSEGV, SIGPIPE, SIGKILL}) {
    const fs::path dir = test_dir("signal" + std::to_string(sig));
    detail::set_test_fault({TestFault::Kind::signal, plot_files::error, sig});
    const PlotResult r = plot(dir);
    ASSERT_EQ(r.failures.size(), 1u) << sig << issues(r);
    const std::string& m = r.failures[0].message;
    EXPECT_NE(m.find("the error plot ("), std::string::npos) << m;
    // Killed by the signal; under AddressSanitizer its SEGV handler ends the child instead.
    EXPECT_TRUE(m.find("the plotting process was killed by signal " + std::to_string(sig)) != std::string::npos ||
                (sig == SIGSEGV && m.find("the plotting process ") != std::string::npos))
        << m;
    EXPECT_NE(m.find("while drawing it"), std::string::npos) << m;
    EXPECT_FALSE(has_control_characters(m)) << m;
    EXPECT_LE(m.size(), 700u) << m;
    EXPECT_EQ(r.written.size(), 4u) << sig;
    EXPECT_EQ(files_in(dir), all_but(plot_files::error)) << sig;
  }
}

TEST_F(PlotProcess, WhatTheChildPrintsIsCleanedIntoAWarning) {
  const fs::path dir = test_dir("noise");
  detail::set_test_fault({TestFault::Kind::noise, plot_files::camera_trajectory, 0});
  const PlotResult r = plot(dir);  // 256 KiB on its stderr: more than a pipe holds
  EXPECT_TRUE(r.complete()) << issues(r);
  EXPECT_EQ(r.written.size(), 5u);
  ASSERT_EQ(r.warnings.size(), 1u) << issues(r);
  const PlotIssue& w = r.warnings[0];
  EXPECT_EQ(w.path, (dir / plot_files::camera_trajectory).string());
  EXPECT_NE(w.message.find("the camera trajectory plot: PLplot or its libraries printed: "), std::string::npos)
      << w.message;
  EXPECT_NE(w.message.find("noise red"), std::string::npos) << w.message;
  EXPECT_NE(w.message.find("times)"), std::string::npos) << w.message;  // repeated lines counted
  EXPECT_EQ(w.message.find("PLPLOT"), std::string::npos) << w.message;
  EXPECT_FALSE(has_control_characters(w.message)) << w.message;
  EXPECT_LE(w.message.size(), 450u) << w.message;
}

TEST_F(PlotProcess, AHangingPlotIsStopped) {
  const fs::path dir = test_dir("hang");
  detail::set_plot_time_limit_for_test(1);
  detail::set_test_fault({TestFault::Kind::hang, plot_files::features, 0});
  const PlotResult r = plot(dir);
  ASSERT_EQ(r.failures.size(), 1u) << issues(r);
  EXPECT_NE(r.failures[0].message.find("the features plot ("), std::string::npos) << r.failures[0].message;
  EXPECT_NE(r.failures[0].message.find("took longer than 1 s"), std::string::npos) << r.failures[0].message;
  EXPECT_EQ(files_in(dir), all_but(plot_files::features));
}

TEST_F(PlotProcess, AFailedForkIsAnErrorPerPlot) {
  const fs::path dir = test_dir("no_fork");
  detail::set_test_fault({TestFault::Kind::fork_fails, "", 0});
  const PlotResult r = plot(dir);
  EXPECT_TRUE(r.written.empty());
  ASSERT_EQ(r.failures.size(), 5u);
  for (const PlotIssue& f : r.failures) {
    EXPECT_NE(f.message.find("cannot start a plotting process: fork: "), std::string::npos) << f.message;
    EXPECT_NE(f.message.find(std::strerror(EAGAIN)), std::string::npos) << f.message;
  }
  EXPECT_TRUE(files_in(dir).empty());
}

TEST_F(PlotProcess, TheParentsUnwrittenOutputIsNotRepeated) {
  // Buffered, not yet written when the child is made: the child must not
  // write it again (into its pipe or anywhere).
  ::testing::internal::CaptureStdout();
  std::fputs("parent line", stdout);  // no line end: stays in the buffer
  const PlotResult r = write_plots(small_run(), small_spec(), test_dir("stdio").string());
  std::fflush(stdout);
  EXPECT_EQ(::testing::internal::GetCapturedStdout(), "parent line");
  EXPECT_TRUE(r.complete()) << issues(r);
  EXPECT_TRUE(r.warnings.empty()) << issues(r);
}

TEST(CleanChildText, DropsBannersEscapesAndControlCharacters) {
  using detail::clean_child_text;
  EXPECT_EQ(clean_child_text(""), "");
  EXPECT_EQ(clean_child_text("\n*** PLPLOT ERROR, IMMEDIATE EXIT ***\nplwind: bad range\nProgram aborted\n"),
            "plwind: bad range");
  EXPECT_EQ(clean_child_text("*** PLPLOT WARNING ***\n\x1b[1;31mred\x1b[0m\ttab\x07 bell"), "red tab bell");
  EXPECT_EQ(clean_child_text("a\na\nb\r\na\nb"), "a (3 times); b (2 times)");
  EXPECT_EQ(clean_child_text("ω ok \xff\xc3"), "ω ok ??");
  const std::string cut = clean_child_text(std::string(1000, 'x'), 100);
  EXPECT_EQ(cut, std::string(100, 'x') + "...");
  // Not cut inside a UTF-8 character.
  const std::string omegas = clean_child_text(std::string(200, 'a') + "ωωωω", 201);
  EXPECT_EQ(omegas, std::string(200, 'a') + "...");
}

}  // namespace
}  // namespace servosim::output
