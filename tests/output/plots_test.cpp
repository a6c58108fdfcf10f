#include "servosim/output/plots.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <thread>

#include <Eigen/SVD>

#include "servosim/math/se3.hpp"
#include "servosim/output/log_columns.hpp"
#include "test_files.hpp"

#ifdef SERVOSIM_TEST_HAVE_OPENCV
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#endif

namespace servosim::output {
namespace {

namespace fs = std::filesystem;

// A fresh (removed) folder for one test's plots.
fs::path test_dir(const std::string& name) {
  const fs::path dir = test::temp_path("plots_test", name);
  fs::remove_all(dir);
  return dir;
}

using test::read_file;

// A four-point IBVS run with the exact interaction matrix [6.11] and
// C = L^+, as in the chapter's Figure 6.16 set-up: a square of side 0.2 m,
// the desired camera 0.5 m in front of it, the initial camera rotated and
// shifted. Logged with the standard columns.
RunLog ibvs_run(const Vector3& start_theta_u_deg, const Vector3& start_t, int iterations = 300) {
  const double lambda = 0.1, dt = 1.0;  // per iteration, as the chapter's plots
  const std::vector<Vector3> oP = {{-0.1, -0.1, 0}, {0.1, -0.1, 0}, {0.1, 0.1, 0}, {-0.1, 0.1, 0}};
  // World = object frame. The desired camera sits at z = 0.5, turned by pi
  // about x so that its optical axis points at the square.
  const Pose wMcd = pose_from_translation_theta_u(Vector3(0, 0, 0.5), Vector3(3.14159265358979323846, 0, 0));
  const Pose wMc0 = wMcd * pose_from_translation_theta_u(start_t, start_theta_u_deg * (3.14159265358979323846 / 180));

  auto project = [&](const Pose& wMc) {
    const Pose cMw = inverse(wMc);
    VectorX s(8);
    for (int i = 0; i < 4; ++i) {
      const Vector3 c = cMw * oP[i];
      s(2 * i) = c.x() / c.z();
      s(2 * i + 1) = c.y() / c.z();
    }
    return s;
  };
  auto interaction = [&](const Pose& wMc) {
    const Pose cMw = inverse(wMc);
    MatrixX L(8, 6);
    for (int i = 0; i < 4; ++i) {
      const Vector3 c = cMw * oP[i];
      const double x = c.x() / c.z(), y = c.y() / c.z(), Z = c.z();
      L.row(2 * i) << -1 / Z, 0, x / Z, x * y, -(1 + x * x), y;  // [6.11]
      L.row(2 * i + 1) << 0, -1 / Z, y / Z, 1 + y * y, -x * y, -x;
    }
    return L;
  };

  std::vector<std::string> names;
  for (int i = 1; i <= 4; ++i) {
    names.push_back("x" + std::to_string(i));
    names.push_back("y" + std::to_string(i));
  }
  RunLog log(standard_columns(names));
  log.reserve(iterations);
  const VectorX s_star = project(wMcd);
  Pose wMc = wMc0;
  for (int k = 0; k < iterations; ++k) {
    const VectorX s = project(wMc);
    const VectorX e = s - s_star;
    const MatrixX L = interaction(wMc);
    Eigen::JacobiSVD<MatrixX> svd(L, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Vector6 v = -lambda * svd.solve(e);  // [6.83] with C = L^+
    double* row = log.append_row();
    std::size_t c = 0;
    row[c++] = k;
    row[c++] = k * dt;
    row[c++] = e.norm();
    row[c++] = lambda;
    for (int j = 0; j < 6; ++j) row[c++] = v(j);
    for (int j = 0; j < 3; ++j) row[c++] = wMc.translation()(j);
    const Eigen::AngleAxisd aa(wMc.rotation());
    for (int j = 0; j < 3; ++j) row[c++] = aa.angle() * aa.axis()(j);
    for (int i = 0; i < 8; ++i) {
      row[c++] = s(i);
      row[c++] = s_star(i);
      row[c++] = e(i);
    }
    row[c++] = 6;
    row[c++] = svd.singularValues()(0) / svd.singularValues()(5);
    wMc = wMc * se3_exp(v * dt);
  }
  return log;
}

ImageView four_points(const std::string& camera, const ImageArea& area) {
  ImageView view;
  view.camera = camera;
  for (int i = 1; i <= 4; ++i)
    view.points.push_back(
        image_point_from_features(std::to_string(i), "x" + std::to_string(i), "y" + std::to_string(i)));
  view.area = area;
  return view;
}

PlotSpec ibvs_spec(const Pose& wMcd) {
  PlotSpec spec;
  spec.title = "four points, C = L^+";
  spec.image_views.push_back(four_points("cam", ImageArea{-0.4, 0.4, -0.3, 0.3}));
  spec.wMr = wMcd;
  spec.frame_name = "c*";
  return spec;
}

// The failures and warnings of a result, for a test's message.
std::string issues(const PlotResult& r) {
  std::string out;
  for (const PlotIssue& f : r.failures) out += "\n  failure: " + f.message;
  for (const PlotIssue& w : r.warnings) out += "\n  warning: " + w.message;
  return out;
}

const Pose kWMcd = pose_from_translation_theta_u(Vector3(0, 0, 0.5), Vector3(3.14159265358979323846, 0, 0));

using test::png_info;
using test::PngInfo;

const char* const kAllPlots[] = {plot_files::image_trajectories, plot_files::velocity, plot_files::error,
                                 plot_files::camera_trajectory, plot_files::features};

// Pixels that are not white: a blank plot has none but for its frame; ours
// draw lines of several colors.
struct Ink {
  double dark_fraction = 0;  // pixels far from white
  int colored = 0;           // pixels clearly not gray
};

#ifdef SERVOSIM_TEST_HAVE_OPENCV
Ink ink(const fs::path& path) {
  const cv::Mat img = cv::imread(path.string(), cv::IMREAD_COLOR);
  Ink out;
  if (img.empty()) return out;
  int dark = 0;
  for (int r = 0; r < img.rows; ++r)
    for (int c = 0; c < img.cols; ++c) {
      const cv::Vec3b p = img.at<cv::Vec3b>(r, c);
      const int mx = std::max({p[0], p[1], p[2]}), mn = std::min({p[0], p[1], p[2]});
      if (mn < 200) ++dark;
      if (mx - mn > 60) ++out.colored;
    }
  out.dark_fraction = static_cast<double>(dark) / (img.rows * img.cols);
  return out;
}
#endif

TEST(Plots, WritesEveryPlotAsAValidPng) {
  const RunLog log = ibvs_run(Vector3(20, -15, 45), Vector3(0.05, -0.04, -0.15));
  const fs::path dir = test_dir("ibvs");
  PlotSpec spec = ibvs_spec(kWMcd);
  spec.width_px = 900;
  spec.height_px = 700;
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  const PlotResult result = write_plots(log, spec, dir.string());
  const std::string out = ::testing::internal::GetCapturedStdout();
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(out, "") << "PLplot printed to stdout";
  EXPECT_EQ(err, "") << "PLplot printed to stderr";
  EXPECT_TRUE(result.complete()) << issues(result);
  EXPECT_TRUE(result.warnings.empty()) << issues(result);
  const std::vector<std::string>& written = result.written;

  ASSERT_EQ(written.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(written[i], (dir / kAllPlots[i]).string());
    const std::string bytes = read_file(written[i]);
    const PngInfo info = png_info(bytes);
    EXPECT_TRUE(info.signature) << written[i];
    EXPECT_EQ(info.width, 900u) << written[i];
    EXPECT_EQ(info.height, 700u) << written[i];
    EXPECT_GT(bytes.size(), 8000u) << written[i] << ": too small to hold a plot";
#ifdef SERVOSIM_TEST_HAVE_OPENCV
    const Ink k = ink(written[i]);
    EXPECT_GT(k.dark_fraction, 0.005) << written[i];
    EXPECT_LT(k.dark_fraction, 0.5) << written[i];
    EXPECT_GT(k.colored, 500) << written[i] << ": no colored line";
#endif
  }
  // No temporary file is left behind.
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    ++files;
    EXPECT_EQ(entry.path().extension(), ".png") << entry.path();
  }
  EXPECT_EQ(files, 5);
}

TEST(Plots, SameDataSameBytesOtherDataOtherBytes) {
  const RunLog a = ibvs_run(Vector3(20, -15, 45), Vector3(0.05, -0.04, -0.15));
  const RunLog b = ibvs_run(Vector3(-10, 25, -60), Vector3(-0.08, 0.02, 0.1));
  const fs::path da = test_dir("a"), da2 = test_dir("a2"), db = test_dir("b");
  ASSERT_TRUE(write_plots(a, ibvs_spec(kWMcd), da.string()).complete());
  ASSERT_TRUE(write_plots(a, ibvs_spec(kWMcd), da2.string()).complete());
  ASSERT_TRUE(write_plots(b, ibvs_spec(kWMcd), db.string()).complete());
  for (const char* name : kAllPlots) {
    EXPECT_EQ(read_file(da / name), read_file(da2 / name)) << name;
    EXPECT_NE(read_file(da / name), read_file(db / name)) << name;
  }
}

TEST(Plots, PlotsFromSeveralThreadsDoNotInterfere) {
  const RunLog a = ibvs_run(Vector3(20, -15, 45), Vector3(0.05, -0.04, -0.15), 120);
  const fs::path ref = test_dir("ref");
  ASSERT_TRUE(write_plots(a, ibvs_spec(kWMcd), ref.string()).complete());
  std::vector<std::thread> threads;
  std::vector<std::string> dirs;
  std::vector<PlotResult> results(4);
  for (int t = 0; t < 4; ++t) dirs.push_back(test_dir("thread" + std::to_string(t)).string());
  const PlotSpec spec = ibvs_spec(kWMcd);
  // Threads 0..2 write their own folders; thread 3 writes thread 0's too: the
  // files there are one thread's or the other's, whole.
  // The threads allocate nothing outside write_plots() while another may be
  // forking (they start and end together): write_plots() makes that safe under
  // AddressSanitizer only for its own threads (plot_process.cpp).
  std::atomic<int> ready{0}, done{0};
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      ++ready;
      while (ready.load() < 4) std::this_thread::yield();
      results[t] = write_plots(a, spec, dirs[t == 3 ? 0 : t]);
      ++done;
      while (done.load() < 4) std::this_thread::yield();
    });
  for (auto& th : threads) th.join();
  for (const PlotResult& r : results) EXPECT_TRUE(r.complete()) << issues(r);
  for (int t = 0; t < 3; ++t) {
    const fs::path d(dirs[t]);
    for (const char* name : kAllPlots) EXPECT_EQ(read_file(d / name), read_file(ref / name)) << d / name;
    for (const auto& entry : fs::directory_iterator(d)) EXPECT_EQ(entry.path().extension(), ".png") << entry.path();
  }
}

TEST(Plots, SelectedPlotsOnlyAndPixelImages) {
  RunLog log;
  log.add_column("iteration", ColumnType::integer);
  log.add_column("u");
  log.add_column("v");
  for (int k = 0; k < 50; ++k) log.append(std::vector<double>{double(k), 320 + 200 * std::exp(-0.1 * k), 240 - 150 * std::exp(-0.1 * k)});
  PlotSpec spec;
  spec.velocity = spec.error = spec.camera_trajectory = spec.features = false;
  ImagePoint p;
  p.label = "P";
  p.x_column = "u";
  p.y_column = "v";
  p.x_desired = 320;
  p.y_desired = 240;
  ImageView view;
  view.camera = "left";
  view.points = {p};
  view.units = ImageUnits::pixels;
  view.area = ImageArea{0, 640, 0, 480};
  spec.image_views = {view};
  spec.width_px = 640;
  spec.height_px = 480;
  const fs::path dir = test_dir("pixels");
  const PlotResult result = write_plots(log, spec, dir.string());
  const std::vector<std::string>& written = result.written;
  ASSERT_EQ(written.size(), 1u) << issues(result);
  EXPECT_EQ(written[0], (dir / plot_files::image_trajectories).string());
  const PngInfo info = png_info(read_file(written[0]));
  EXPECT_TRUE(info.signature);
  EXPECT_EQ(info.width, 640u);
  EXPECT_EQ(info.height, 480u);
}

// Image lines (rho, theta) [6.27]: drawn at start, end and desired; a line
// never finite is warned about; a view with lines needs its area and its columns.
TEST(Plots, ImageLinesAreDrawnAndChecked) {
  RunLog log;
  log.add_column("iteration", ColumnType::integer);
  for (const char* c : {"s_rho1", "s_theta1", "sstar_rho1", "sstar_theta1", "s_rho2", "s_theta2"}) log.add_column(c);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int k = 0; k < 40; ++k) {
    const double f = std::exp(-0.1 * k);
    log.append(std::vector<double>{double(k), 0.1 + 0.2 * f, 0.8 * f, 0.1, 0.0, nan, nan});
  }
  PlotSpec spec;
  spec.velocity = spec.error = spec.camera_trajectory = spec.features = false;
  ImageView view;
  view.camera = "cam";
  view.area = ImageArea{-0.4, 0.4, -0.3, 0.3};
  view.lines = {image_line_from_features("1", "rho1", "theta1")};
  spec.image_views = {view};
  const fs::path dir = test_dir("lines");
  PlotResult result = write_plots(log, spec, dir.string());
  ASSERT_EQ(result.written.size(), 1u) << issues(result);
  EXPECT_TRUE(result.warnings.empty()) << issues(result);
  EXPECT_TRUE(png_info(read_file(result.written[0])).signature);
#ifdef SERVOSIM_TEST_HAVE_OPENCV
  EXPECT_GT(ink(result.written[0]).colored, 300) << "the coloured lines";
#endif
  ImageLine never = image_line_from_features("2", "rho2", "theta2");
  never.rho_desired_column = never.theta_desired_column = "";
  spec.image_views[0].lines.push_back(never);
  result = write_plots(log, spec, dir.string());
  ASSERT_EQ(result.warnings.size(), 1u) << issues(result);
  EXPECT_NE(result.warnings[0].message.find("no finite position of line 2"), std::string::npos) << issues(result);

  PlotSpec bad = spec;
  bad.image_views[0].area.reset();
  EXPECT_THROW((void)write_plots(log, bad, dir.string()), std::invalid_argument);  // lines need the image's border
  bad = spec;
  bad.image_views[0].lines[0].theta_column = "s_theta9";
  try {
    (void)write_plots(log, bad, dir.string());
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'s_theta9'"), std::string::npos) << e.what();
  }
}

TEST(Plots, NaNsAndZerosDoNotBreakPlots) {
  RunLog log = ibvs_run(Vector3(20, -15, 45), Vector3(0.05, -0.04, -0.15), 60);
  RunLog holes(log.columns());
  for (std::size_t r = 0; r < log.num_rows(); ++r) {
    std::vector<double> row(log.row(r), log.row(r) + log.num_columns());
    if (r % 7 == 3)
      for (std::size_t c = 1; c < row.size(); ++c) row[c] = std::numeric_limits<double>::quiet_NaN();
    if (r > 50) row[log.index("error_norm")] = 0.0;
    holes.append(row);
  }
  const fs::path dir = test_dir("holes");
  ::testing::internal::CaptureStderr();
  const PlotResult r = write_plots(holes, ibvs_spec(kWMcd), dir.string());
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  EXPECT_EQ(r.written.size(), 5u) << issues(r);
  EXPECT_TRUE(r.warnings.empty()) << issues(r);
  // A single row and a constant error still plot.
  RunLog one(log.columns());
  one.append(log.row(0));
  const PlotResult r1 = write_plots(one, ibvs_spec(kWMcd), test_dir("one").string());
  EXPECT_EQ(r1.written.size(), 5u) << issues(r1);
  EXPECT_TRUE(r1.warnings.empty()) << issues(r1);
}

TEST(Plots, RejectsMissingColumnsBeforeDrawing) {
  const RunLog log = ibvs_run(Vector3(20, -15, 45), Vector3(0.05, -0.04, -0.15), 20);
  PlotSpec spec = ibvs_spec(kWMcd);
  spec.camera_position_columns[2] = "cam_q";
  const fs::path dir = test_dir("missing");
  try {
    (void)write_plots(log, spec, dir.string());
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'cam_q'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("camera_trajectory"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / plot_files::velocity));  // nothing drawn
  EXPECT_THROW((void)write_plots(RunLog(log.columns()), ibvs_spec(kWMcd), dir.string()), std::invalid_argument);
  PlotSpec no_features;
  RunLog bare;
  bare.add_column("iteration");
  bare.append_row()[0] = 0;
  no_features.velocity = no_features.error = no_features.camera_trajectory = false;
  EXPECT_THROW((void)write_plots(bare, no_features, dir.string()), std::invalid_argument);  // no s_* column

  PlotSpec bad = ibvs_spec(kWMcd);
  bad.image_views.push_back(ImageView{"right", {}, ImageUnits::normalized, std::nullopt, {}});
  EXPECT_THROW((void)write_plots(log, bad, dir.string()), std::invalid_argument);  // a view without points
  bad = ibvs_spec(kWMcd);
  bad.image_views[0].area = ImageArea{0.4, -0.4, -0.3, 0.3};
  EXPECT_THROW((void)write_plots(log, bad, dir.string()), std::invalid_argument);  // min > max
  bad = ibvs_spec(kWMcd);
  bad.image_views[0].points[2].y_column = "s_y9";
  try {
    (void)write_plots(log, bad, dir.string());
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'s_y9'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("camera 'cam'"), std::string::npos) << e.what();
  }
  bad = ibvs_spec(kWMcd);
  bad.width_px = 50;
  EXPECT_THROW((void)write_plots(log, bad, dir.string()), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir));  // nothing drawn, not even the folder
}

TEST(Plots, UnwritableDirectoryFailsEveryPlot) {
  const RunLog log = ibvs_run(Vector3(20, -15, 45), Vector3(0.05, -0.04, -0.15), 20);
  const fs::path file = test_dir("blocker");
  fs::create_directories(file.parent_path());
  std::ofstream(file.string()) << "x";  // a file where the directory should be
  const PlotResult r = write_plots(log, ibvs_spec(kWMcd), file.string());
  EXPECT_TRUE(r.written.empty());
  ASSERT_EQ(r.failures.size(), 5u);
  EXPECT_NE(r.failures[1].message.find("velocity plot"), std::string::npos) << r.failures[1].message;
  EXPECT_NE(r.failures[1].message.find("cannot create the folder"), std::string::npos) << r.failures[1].message;
}

TEST(Plots, OneImagePlotPerView) {
  const RunLog log = ibvs_run(Vector3(20, -15, 45), Vector3(0.05, -0.04, -0.15), 150);
  PlotSpec spec = ibvs_spec(kWMcd);
  spec.velocity = spec.error = spec.camera_trajectory = spec.features = false;
  // Two cameras of other fields of view (the same points, for the test).
  spec.image_views = {four_points("front", ImageArea{-0.4, 0.4, -0.3, 0.3}),
                      four_points("wide cam/2", ImageArea{-1.2, 1.2, -0.9, 0.9})};
  const fs::path dir = test_dir("views");
  const PlotResult r = write_plots(log, spec, dir.string());
  ASSERT_TRUE(r.complete()) << issues(r);
  const std::vector<std::string> expected = {(dir / "image_trajectories.png").string(),
                                             (dir / "image_trajectories_wide_cam_2.png").string()};
  EXPECT_EQ(r.written, expected);
  EXPECT_EQ(image_trajectory_files(spec.image_views),
            (std::vector<std::string>{"image_trajectories.png", "image_trajectories_wide_cam_2.png"}));
  for (const std::string& path : expected) {
    const PngInfo info = png_info(read_file(path));
    EXPECT_TRUE(info.signature) << path;
    EXPECT_EQ(info.width, 900u) << path;
    EXPECT_EQ(info.height, 700u) << path;
  }
  // The borders differ, so the drawings do.
  EXPECT_NE(read_file(expected[0]), read_file(expected[1]));
#ifdef SERVOSIM_TEST_HAVE_OPENCV
  for (const std::string& path : expected) EXPECT_GT(ink(path).colored, 500) << path;
#endif
}

TEST(Plots, ImageTrajectoryFileNames) {
  auto view = [](const std::string& camera) { return ImageView{camera, {}, ImageUnits::normalized, std::nullopt, {}}; };
  EXPECT_EQ(image_trajectory_files({}), std::vector<std::string>{});
  EXPECT_EQ(image_trajectory_files({view("left")}), std::vector<std::string>{"image_trajectories.png"});
  EXPECT_EQ(image_trajectory_files({view("left"), view("right"), view("../x y"), view(""), view("right"),
                                    view("right_5"), view(std::string(100, 'c'))}),
            (std::vector<std::string>{"image_trajectories.png", "image_trajectories_right.png",
                                      "image_trajectories____x_y.png", "image_trajectories_4.png",
                                      "image_trajectories_right_5.png", "image_trajectories_right_5_6.png",
                                      "image_trajectories_" + std::string(64, 'c') + ".png"}));
}

// Degenerate data: a constant column, a column of NaN only, values at the end
// of the double range, denormals. Each plot is drawn sensibly or warned about.
TEST(Plots, DegenerateRangesAreDrawnOrWarned) {
  const RunLog base = ibvs_run(Vector3(20, -15, 45), Vector3(0.05, -0.04, -0.15), 60);
  const std::size_t vx = base.index("v_x"), vy = base.index("v_y"), cam_x = base.index("cam_x"),
                    sx1 = base.index("s_x1"), err = base.index("error_norm");
  struct Case {
    const char* name;
    std::function<void(double* row, std::size_t k)> edit;
    std::vector<const char*> warned;  // files with a warning
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Case> cases = {
      {"constant", [&](double* row, std::size_t) { row[vx] = 0.25; row[cam_x] = 1.0; row[sx1] = -0.1; }, {}},
      {"all_nan",
       [&](double* row, std::size_t) {
         for (std::size_t c = 2; c < base.num_columns(); ++c) row[c] = nan;
       },
       {plot_files::image_trajectories, plot_files::velocity, plot_files::error, plot_files::camera_trajectory,
        plot_files::features}},
      {"huge",
       [&](double* row, std::size_t k) {
         row[vy] = k % 2 ? 1e308 : -1e308;
         row[sx1] = k % 2 ? 1e300 : -1e300;
         row[err] = 1e300;
       },
       {plot_files::image_trajectories, plot_files::velocity, plot_files::error, plot_files::features}},
      {"large", [&](double* row, std::size_t k) { row[vy] = 1e149 * (k % 3); row[sx1] = 1e140 * k; }, {}},
      {"denormal",
       [&](double* row, std::size_t k) {
         for (std::size_t c = 2; c < base.num_columns(); ++c) row[c] = 5e-324 * double(k % 4);
       },
       {}},
  };
  for (const Case& c : cases) {
    RunLog log(base.columns());
    for (std::size_t r = 0; r < base.num_rows(); ++r) {
      std::vector<double> row(base.row(r), base.row(r) + base.num_columns());
      c.edit(row.data(), r);
      log.append(row);
    }
    const fs::path dir = test_dir(std::string("degenerate_") + c.name);
    ::testing::internal::CaptureStderr();
    const PlotResult result = write_plots(log, ibvs_spec(kWMcd), dir.string());
    EXPECT_EQ(::testing::internal::GetCapturedStderr(), "") << c.name;
    EXPECT_TRUE(result.complete()) << c.name << ": " << issues(result);
    EXPECT_EQ(result.written.size(), 5u) << c.name;
    std::vector<std::string> warned;
    for (const PlotIssue& w : result.warnings) {
      warned.push_back(fs::path(w.path).filename().string());
      EXPECT_NE(w.message.find("plot"), std::string::npos) << w.message;
    }
    warned.erase(std::unique(warned.begin(), warned.end()), warned.end());
    EXPECT_EQ(warned, std::vector<std::string>(c.warned.begin(), c.warned.end())) << c.name << issues(result);
    for (const std::string& path : result.written) {
      const std::string bytes = read_file(path);
      EXPECT_TRUE(png_info(bytes).signature) << path;
#ifdef SERVOSIM_TEST_HAVE_OPENCV
      // Never blank: at least the axes and the title.
      EXPECT_GT(ink(path).dark_fraction, 0.002) << path;
#endif
    }
  }
}

}  // namespace
}  // namespace servosim::output
