#include "servosim/output/sweep_plots.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>

#include "plplot_stream.hpp"
#include "test_files.hpp"

#ifdef SERVOSIM_TEST_HAVE_OPENCV
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#endif

namespace servosim::output {
namespace {

namespace fs = std::filesystem;
using test::read_file;

fs::path test_dir(const std::string& name) {
  const fs::path dir = test::temp_path("sweep_plots_test", name);
  fs::remove_all(dir);
  return dir;
}

std::string issues(const PlotResult& r) {
  std::string out;
  for (const PlotIssue& f : r.failures) out += "\n  failure: " + f.message;
  for (const PlotIssue& w : r.warnings) out += "\n  warning: " + w.message;
  return out;
}

const char* const kAllPlots[] = {sweep_plot_files::convergence_domain, sweep_plot_files::iterations,
                                 sweep_plot_files::outcomes};

SweepRow row(std::size_t sample, const std::string& scene, std::vector<double> varied, const std::string& outcome,
             std::int64_t iterations) {
  SweepRow r;
  r.sample = sample;
  r.scene = scene;
  r.varied = std::move(varied);
  r.seed = 1000 + sample;
  r.outcome = outcome;
  r.iterations = iterations;
  return r;
}

// One law over angle_deg = 0, 10, ..., 180, `per_angle` samples each (a
// second varied column, noise_seed, takes one value): converged below
// `limit_deg` (in 40 + angle iterations), stuck in a local minimum at and
// above it.
SweepTable threshold_table(double limit_deg, std::size_t per_angle = 10, const std::string& scene = "ibvs") {
  SweepTable t;
  t.varied_columns = {"noise_seed", "angle_deg"};
  for (int a = 0; a <= 180; a += 10)
    for (std::size_t k = 0; k < per_angle; ++k) {
      const bool ok = a < limit_deg;
      t.rows.push_back(row(t.rows.size(), scene, {7.0, double(a)}, ok ? "converged" : "local_minimum",
                           ok ? 40 + a + static_cast<std::int64_t>(k) : 1500));
    }
  return t;
}

// Three laws, as a sweep of the five standard laws has them: interleaved
// rows, outcomes of several kinds.
SweepTable three_laws() {
  SweepTable t;
  t.varied_columns = {"angle_deg"};
  for (int a = 0; a <= 180; a += 10) {
    t.rows.push_back(row(t.rows.size(), "ibvs", {double(a)}, a < 150 ? "converged" : "local_minimum", 30 + a));
    t.rows.push_back(row(t.rows.size(), "pbvs", {double(a)}, "converged", 60));
    t.rows.push_back(row(t.rows.size(), "mean", {double(a)},
                         a < 120 ? "converged" : a < 170 ? "max_iterations" : "singular_task", 45 + a / 2));
  }
  return t;
}

using test::png_info;
using test::PngInfo;

// The files in a folder, by name.
std::vector<std::string> files_in(const fs::path& dir) {
  std::vector<std::string> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

#ifdef SERVOSIM_TEST_HAVE_OPENCV
// The palette's colours (plplot_stream.cpp: matplotlib's tab10), as RGB.
struct Rgb {
  int r, g, b;
};
constexpr Rgb kBlue{31, 119, 180};   // series 0: the first scene
constexpr Rgb kGreen{44, 160, 44};   // converged
constexpr Rgb kRed{214, 39, 40};     // local_minimum

// A rectangle of pixels, from the top left.
struct Box {
  int x0 = 0, x1 = 0, y0 = 0, y1 = 0;
};

// How far from white a pixel is at most, over its channels' brightest: 0..255.
int ink_of(const cv::Vec3b& p) { return 255 - std::max({p[0], p[1], p[2]}); }

// A black line of one pixel that falls between two pixels draws them both
// gray: a pixel and its neighbour (right, or below) together dark count.
bool dark_h(const cv::Mat& img, int r, int c) {
  return c + 1 < img.cols && ink_of(img.at<cv::Vec3b>(r, c)) + ink_of(img.at<cv::Vec3b>(r, c + 1)) > 180;
}
bool dark_v(const cv::Mat& img, int r, int c) {
  return r + 1 < img.rows && ink_of(img.at<cv::Vec3b>(r, c)) + ink_of(img.at<cv::Vec3b>(r + 1, c)) > 180;
}

// The plot's frame, black: the outermost columns dark over 40 % of the
// page's height (stacked panels' frames count together), and the outermost
// rows dark over half the frame's width.
Box frame(const cv::Mat& img) {
  Box b{img.cols, -1, img.rows, -1};
  for (int c = 0; c < img.cols; ++c) {
    int n = 0;
    for (int r = 0; r < img.rows; ++r) n += dark_h(img, r, c);
    if (n > img.rows * 2 / 5) {
      b.x0 = std::min(b.x0, c);
      b.x1 = std::max(b.x1, c);
    }
  }
  for (int r = 0; r < img.rows && b.x1 > b.x0; ++r) {
    int n = 0;
    for (int c = b.x0; c <= b.x1; ++c) n += dark_v(img, r, c);
    if (n > (b.x1 - b.x0) / 2) {
      b.y0 = std::min(b.y0, r);
      b.y1 = std::max(b.y1, r);
    }
  }
  return b;
}

// Pixels of colour `c` (within a small tolerance: antialiased edges are not
// counted) in [x0, x1) x [y0, y1) of the box `in`, as fractions of its width
// and height from its top left.
int pixels(const cv::Mat& img, Rgb c, const Box& in, double x0, double x1, double y0, double y1) {
  int n = 0;
  const double w = in.x1 - in.x0, h = in.y1 - in.y0;
  for (int r = in.y0 + static_cast<int>(y0 * h); r < in.y0 + static_cast<int>(y1 * h); ++r)
    for (int col = in.x0 + static_cast<int>(x0 * w); col < in.x0 + static_cast<int>(x1 * w); ++col) {
      const cv::Vec3b p = img.at<cv::Vec3b>(r, col);  // BGR
      if (std::abs(p[2] - c.r) < 30 && std::abs(p[1] - c.g) < 30 && std::abs(p[0] - c.b) < 30) ++n;
    }
  return n;
}

Box page(const cv::Mat& img) { return Box{0, img.cols, 0, img.rows}; }
#endif

TEST(SweepPlots, WritesEachPlotAsAValidPngOfTheAskedSize) {
  const fs::path dir = test_dir("three_laws");
  SweepPlotSpec spec;
  spec.title = "rotation #1";  // '#' is PLplot's escape: drawn as is
  spec.width_px = 800;
  spec.height_px = 600;
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  const PlotResult r = write_sweep_plots(three_laws(), spec, dir.string());
  EXPECT_EQ(::testing::internal::GetCapturedStdout(), "") << "PLplot printed to stdout";
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "") << "PLplot printed to stderr";
  EXPECT_TRUE(r.complete()) << issues(r);
  EXPECT_TRUE(r.warnings.empty()) << issues(r);
  ASSERT_EQ(r.written.size(), 3u) << issues(r);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(r.written[i], (dir / kAllPlots[i]).string());
    const std::string bytes = read_file(r.written[i]);
    const PngInfo info = png_info(bytes);
    EXPECT_TRUE(info.signature) << r.written[i];
    EXPECT_EQ(info.width, 800u) << r.written[i];
    EXPECT_EQ(info.height, 600u) << r.written[i];
    EXPECT_GT(bytes.size(), 8000u) << r.written[i] << ": too small to hold a plot";
#ifdef SERVOSIM_TEST_HAVE_OPENCV
    const cv::Mat img = cv::imread(r.written[i], cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty()) << r.written[i] << ": OpenCV cannot decode it";
    EXPECT_EQ(img.cols, 800);
    EXPECT_EQ(img.rows, 600);
    EXPECT_GT(pixels(img, kBlue, page(img), 0, 1, 0, 1) + pixels(img, kGreen, page(img), 0, 1, 0, 1), 500)
        << r.written[i];
#endif
  }
  // The three PNGs and nothing else: no temporary file is left.
  EXPECT_EQ(files_in(dir), (std::vector<std::string>{sweep_plot_files::convergence_domain,
                                                     sweep_plot_files::iterations, sweep_plot_files::outcomes}));
}

// Success at small angles, failure at large ones: the curve's ink is at the
// top on the left and at the bottom on the right; the outcome bars are green
// on the left and red on the right.
TEST(SweepPlots, InkSitsWhereTheLawSucceedsAndWhereItFails) {
  const fs::path dir = test_dir("threshold");
  const PlotResult r = write_sweep_plots(threshold_table(90.0), SweepPlotSpec{}, dir.string());
  ASSERT_TRUE(r.complete()) << issues(r);
  EXPECT_TRUE(r.warnings.empty()) << issues(r);
#ifdef SERVOSIM_TEST_HAVE_OPENCV
  // Within the plot's frame, angle 0..180 spans about 0.04..0.96 of its
  // width and success 1..0 about 0.04..0.96 of its height. The step is at
  // 85 degrees (0.46 of the width). With 10 samples a bin the Wilson
  // intervals reach down to 0.72 (success) and up to 0.28 (failure).
  const cv::Mat cd = cv::imread((dir / sweep_plot_files::convergence_domain).string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(cd.empty());
  const Box f = frame(cd);
  ASSERT_GT(f.x1 - f.x0, cd.cols / 3) << "no frame found";
  ASSERT_GT(f.y1 - f.y0, cd.rows / 2) << "no frame found";
  const int top_left = pixels(cd, kBlue, f, 0.0, 0.4, 0.0, 0.3), bottom_left = pixels(cd, kBlue, f, 0.0, 0.4, 0.7, 1.0);
  const int top_right = pixels(cd, kBlue, f, 0.55, 1.0, 0.0, 0.3), bottom_right = pixels(cd, kBlue, f, 0.55, 1.0, 0.7, 1.0);
  EXPECT_GT(top_left, 300) << "the converged angles' marks and curve";
  EXPECT_GT(bottom_right, 300) << "the failed angles' marks and curve";
  EXPECT_LT(bottom_left, top_left / 20) << "no failure drawn at small angles";
  EXPECT_LT(top_right, bottom_right / 20) << "no success drawn at large angles";

  const cv::Mat oc = cv::imread((dir / sweep_plot_files::outcomes).string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(oc.empty());
  const Box g = frame(oc);
  ASSERT_GT(g.x1 - g.x0, oc.cols / 3) << "no frame found";
  const int green_left = pixels(oc, kGreen, g, 0.0, 0.4, 0, 1), green_right = pixels(oc, kGreen, g, 0.55, 1.0, 0, 1);
  const int red_left = pixels(oc, kRed, g, 0.0, 0.4, 0, 1), red_right = pixels(oc, kRed, g, 0.55, 1.0, 0, 1);
  EXPECT_GT(green_left, 10000) << "converged bars at small angles";
  EXPECT_GT(red_right, 10000) << "local-minimum bars at large angles";
  EXPECT_EQ(green_right, 0);
  EXPECT_EQ(red_left, 0);
#endif
  // The threshold moved: other bytes.
  const fs::path moved = test_dir("threshold_moved");
  ASSERT_TRUE(write_sweep_plots(threshold_table(120.0), SweepPlotSpec{}, moved.string()).complete());
  for (const char* name : kAllPlots) EXPECT_NE(read_file(dir / name), read_file(moved / name)) << name;
}

TEST(SweepPlots, SameTableSameBytes) {
  const fs::path a = test_dir("same_a"), b = test_dir("same_b");
  ASSERT_TRUE(write_sweep_plots(three_laws(), SweepPlotSpec{}, a.string()).complete());
  ASSERT_TRUE(write_sweep_plots(three_laws(), SweepPlotSpec{}, b.string()).complete());
  for (const char* name : kAllPlots) {
    EXPECT_FALSE(read_file(a / name).empty()) << name;
    EXPECT_EQ(read_file(a / name), read_file(b / name)) << name;
  }
}

TEST(SweepPlots, AnEmptyTableWarnsAndDrawsNothing) {
  const fs::path dir = test_dir("empty");
  fs::create_directories(dir);
  std::ofstream((dir / sweep_plot_files::outcomes).string()) << "an earlier sweep's plot";
  SweepTable empty;
  empty.varied_columns = {"angle_deg"};
  const PlotResult r = write_sweep_plots(empty, SweepPlotSpec{}, dir.string());
  EXPECT_TRUE(r.complete()) << issues(r);
  EXPECT_TRUE(r.written.empty());
  ASSERT_EQ(r.warnings.size(), 3u) << issues(r);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(r.warnings[i].path, (dir / kAllPlots[i]).string());
    EXPECT_NE(r.warnings[i].message.find("no samples"), std::string::npos) << r.warnings[i].message;
  }
  EXPECT_TRUE(files_in(dir).empty()) << "the earlier sweep's outcomes.png is removed";

  SweepPlotSpec one;
  one.convergence_domain = one.outcomes = false;
  EXPECT_EQ(write_sweep_plots(empty, one, dir.string()).warnings.size(), 1u);
}

// No varied column (or none that varies): one bar per scene.
TEST(SweepPlots, WithoutAVariedColumnOneBarPerScene) {
  SweepTable t;
  t.varied_columns = {"angle_deg"};  // constant
  for (int k = 0; k < 12; ++k) {
    t.rows.push_back(row(t.rows.size(), "always", {30.0}, "converged", 50 + k));
    t.rows.push_back(row(t.rows.size(), "half", {30.0}, k % 2 ? "converged" : "feature_lost", 80));
    t.rows.push_back(row(t.rows.size(), "never", {30.0}, "local_minimum", 1500));
  }
  EXPECT_EQ(sweep_plot_column(t, SweepPlotSpec{}), 1u) << "no column varies";
  const fs::path dir = test_dir("by_scene");
  const PlotResult r = write_sweep_plots(t, SweepPlotSpec{}, dir.string());
  ASSERT_EQ(r.written.size(), 3u) << issues(r);
  EXPECT_TRUE(r.warnings.empty()) << issues(r);
#ifdef SERVOSIM_TEST_HAVE_OPENCV
  // Three stacked bars across the frame: green first, red last.
  const cv::Mat oc = cv::imread((dir / sweep_plot_files::outcomes).string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(oc.empty());
  const Box f = frame(oc);
  ASSERT_GT(f.x1 - f.x0, oc.cols / 3) << "no frame found";
  EXPECT_GT(pixels(oc, kGreen, f, 0.0, 0.33, 0, 1), 5000);
  EXPECT_EQ(pixels(oc, kRed, f, 0.0, 0.33, 0, 1), 0);
  EXPECT_GT(pixels(oc, kRed, f, 0.67, 1.0, 0, 1), 5000);
  EXPECT_EQ(pixels(oc, kGreen, f, 0.67, 1.0, 0, 1), 0);
#endif
  t.varied_columns.clear();
  for (SweepRow& x : t.rows) x.varied.clear();
  const PlotResult none = write_sweep_plots(t, SweepPlotSpec{}, test_dir("no_column").string());
  EXPECT_EQ(none.written.size(), 3u) << issues(none);
  EXPECT_TRUE(none.warnings.empty()) << issues(none);
}

TEST(SweepPlots, NoConvergedRunAndNonFiniteValuesAreWarned) {
  SweepTable t = threshold_table(-1.0, 2);  // nothing converges
  t.rows[0].varied[1] = std::numeric_limits<double>::quiet_NaN();
  t.rows[1].varied[1] = 1e200;  // beyond what the plots draw
  const fs::path dir = test_dir("warned");
  const PlotResult r = write_sweep_plots(t, SweepPlotSpec{}, dir.string());
  ASSERT_EQ(r.written.size(), 3u) << issues(r);
  ASSERT_EQ(r.warnings.size(), 3u) << issues(r);
  EXPECT_EQ(r.warnings[0].path, (dir / sweep_plot_files::convergence_domain).string());
  EXPECT_NE(r.warnings[0].message.find("2 samples with no finite value of 'angle_deg' left out"), std::string::npos)
      << issues(r);
  EXPECT_EQ(r.warnings[1].path, (dir / sweep_plot_files::iterations).string());
  EXPECT_NE(r.warnings[1].message.find("no converged run"), std::string::npos) << issues(r);
  EXPECT_EQ(r.warnings[2].path, (dir / sweep_plot_files::outcomes).string());
}

TEST(SweepPlots, BadSpecsAreRefusedBeforeDrawing) {
  const fs::path dir = test_dir("refused");
  SweepPlotSpec spec;
  spec.column = "angle";
  try {
    (void)write_sweep_plots(three_laws(), spec, dir.string());
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'angle' is not a varied column"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'angle_deg'"), std::string::npos) << e.what();
  }
  spec.column.clear();
  spec.width_px = 50;
  EXPECT_THROW((void)write_sweep_plots(three_laws(), spec, dir.string()), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir));
}

TEST(SweepPlots, TheColumnIsTheFirstThatVariesOrTheChosenOne) {
  const SweepTable t = threshold_table(90.0, 1);  // noise_seed constant, angle_deg varies
  EXPECT_EQ(sweep_plot_column(t, SweepPlotSpec{}), 1u);
  SweepPlotSpec spec;
  spec.column = "noise_seed";
  EXPECT_EQ(sweep_plot_column(t, spec), 0u);
}

TEST(SweepPlots, BinsAreDistinctValuesUpTo50ElseTwentyEqualOnes) {
  std::vector<double> v;
  for (int i = 0; i < 50; ++i) v.push_back(i * 0.5);
  v.push_back(3.0);  // again
  v.push_back(std::numeric_limits<double>::quiet_NaN());
  SweepBins b = sweep_bins(v);
  EXPECT_TRUE(b.distinct);
  ASSERT_EQ(b.centers.size(), 50u);
  EXPECT_EQ(b.index(3.0), 6u);
  EXPECT_EQ(b.index(3.1), 50u) << "not one of the values";
  EXPECT_EQ(b.index(std::numeric_limits<double>::quiet_NaN()), 50u);

  v.push_back(100.0);  // 51 distinct values, 0..100
  b = sweep_bins(v);
  EXPECT_FALSE(b.distinct);
  ASSERT_EQ(b.centers.size(), 20u);
  ASSERT_EQ(b.edges.size(), 21u);
  EXPECT_EQ(b.edges.front(), 0.0);
  EXPECT_EQ(b.edges.back(), 100.0);
  EXPECT_DOUBLE_EQ(b.centers[0], 2.5);
  EXPECT_EQ(b.index(0.0), 0u);
  EXPECT_EQ(b.index(4.99), 0u);
  EXPECT_EQ(b.index(5.0), 1u);
  EXPECT_EQ(b.index(100.0), 19u) << "the last bin is closed";
  EXPECT_EQ(b.index(100.5), 20u);
  EXPECT_TRUE(sweep_bins({}).centers.empty());
}

// A plot whose child dies (PLplot's exit) fails alone and leaves no file.
TEST(SweepPlots, AFailedPlotFailsAloneAndLeavesNoFile) {
  const fs::path dir = test_dir("fault");
  fs::create_directories(dir);
  std::ofstream((dir / sweep_plot_files::iterations).string()) << "an earlier sweep's plot";
  detail::set_test_fault({detail::TestFault::Kind::plexit, sweep_plot_files::iterations, 0});
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  const PlotResult r = write_sweep_plots(three_laws(), SweepPlotSpec{}, dir.string());
  EXPECT_EQ(::testing::internal::GetCapturedStdout(), "");
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  detail::set_test_fault({});
  ASSERT_EQ(r.failures.size(), 1u) << issues(r);
  EXPECT_EQ(r.failures[0].path, (dir / sweep_plot_files::iterations).string());
  EXPECT_NE(r.failures[0].message.find("iterations plot"), std::string::npos) << r.failures[0].message;
  EXPECT_EQ(r.written, (std::vector<std::string>{(dir / sweep_plot_files::convergence_domain).string(),
                                                 (dir / sweep_plot_files::outcomes).string()}));
  EXPECT_EQ(files_in(dir), (std::vector<std::string>{sweep_plot_files::convergence_domain,
                                                     sweep_plot_files::outcomes}));
}

// Draws the plots of a real sweep's results.csv, for a person to look at:
// SERVOSIM_SWEEP_RESULTS=<results.csv> SERVOSIM_SWEEP_PLOTS_DIR=<dir>
// output_test --gtest_also_run_disabled_tests --gtest_filter='*DISABLED_FromResultsCsv'
TEST(SweepPlots, DISABLED_FromResultsCsv) {
  const char* csv = std::getenv("SERVOSIM_SWEEP_RESULTS");
  const char* out = std::getenv("SERVOSIM_SWEEP_PLOTS_DIR");
  if (!csv || !out) GTEST_SKIP() << "set SERVOSIM_SWEEP_RESULTS and SERVOSIM_SWEEP_PLOTS_DIR";
  SweepPlotSpec spec;
  if (const char* column = std::getenv("SERVOSIM_SWEEP_PLOTS_COLUMN")) spec.column = column;
  const PlotResult r = write_sweep_plots(parse_results_csv(read_file(csv), csv), spec, out);
  EXPECT_TRUE(r.complete()) << issues(r);
  for (const std::string& w : r.written) std::printf("wrote %s\n", w.c_str());
  std::printf("%s\n", issues(r).c_str());
}

}  // namespace
}  // namespace servosim::output
