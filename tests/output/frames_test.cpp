#include "servosim/output/frames.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "test_files.hpp"

namespace servosim::output {
namespace {

namespace fs = std::filesystem;

constexpr float kInf = std::numeric_limits<float>::infinity();

// A fresh (removed) run folder for one test.
fs::path run_dir(const std::string& name) {
  const fs::path dir = test::temp_path("frames_test", name);
  fs::remove_all(dir);
  return dir;
}

// A grey image with a dark dot at (dot_u, dot_v), depth 1 m (+inf left of
// column `empty_left`), as the renderer gives it.
render::Frame synthetic_frame(int width = 80, int height = 60, int empty_left = 0) {
  render::Frame f;
  f.colour.width = width;
  f.colour.height = height;
  f.colour.channels = 3;
  f.colour.stride = static_cast<std::size_t>(width) * 3 + 6;  // rows padded: the stride is honoured
  f.colour.pixels.assign(f.colour.stride * height, 128);
  const int dot_u = width - 12, dot_v = height / 2;
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u)
      if ((u - dot_u) * (u - dot_u) + (v - dot_v) * (v - dot_v) <= 9)
        for (int c = 0; c < 3; ++c) f.colour.pixels[v * f.colour.stride + u * 3 + c] = 30;
  f.depth.width = width;
  f.depth.height = height;
  f.depth.channels = 1;
  f.depth.stride = width;
  f.depth.pixels.resize(static_cast<std::size_t>(width) * height);
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u)
      f.depth.pixels[v * width + u] = u < empty_left ? kInf : 0.5f + static_cast<float>(u) / width;
  f.segmentation.width = width;
  f.segmentation.height = height;
  f.segmentation.stride = width;
  f.segmentation.pixels.assign(static_cast<std::size_t>(width) * height, 1);
  return f;
}

OverlayPoint at(double u, double v) { return {u, v, true}; }

// An overlay of points only.
CameraOverlay points(std::vector<OverlayPoint> measured, std::vector<OverlayPoint> desired) {
  CameraOverlay o;
  o.measured = std::move(measured);
  o.desired = std::move(desired);
  return o;
}

std::set<std::string> names_in(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

// BGR pixel of a decoded PNG.
cv::Vec3b pixel(const cv::Mat& img, int u, int v) { return img.at<cv::Vec3b>(v, u); }
bool red(cv::Vec3b p) { return p[2] > 180 && p[1] < 90 && p[0] < 90; }
bool green(cv::Vec3b p) { return p[1] > 150 && p[2] < 110 && p[0] < 110; }
bool yellow(cv::Vec3b p) { return p[2] > 180 && p[1] > 160 && p[0] < 100; }
bool grey(cv::Vec3b p) { return p[0] == 128 && p[1] == 128 && p[2] == 128; }

// Frames, counted by decoding them all (the AVI header's count is not trusted).
struct VideoRead {
  bool opened = false;
  int frames = 0;
  cv::Size size;
};
VideoRead read_video(const fs::path& path) {
  VideoRead r;
  cv::VideoCapture cap(path.string(), cv::CAP_OPENCV_MJPEG);
  r.opened = cap.isOpened();
  cv::Mat f;
  while (r.opened && cap.read(f)) {
    ++r.frames;
    r.size = f.size();
  }
  return r;
}

TEST(FrameWriter, WantsFrame) {
  const fs::path dir = run_dir("wants");
  FrameWriter none(dir.string(), {});
  EXPECT_FALSE(none.wants_frame(0));
  EXPECT_FALSE(none.wants_frame(7, true));
  FrameWriter every(dir.string(), FrameOptions{5, false, false, 25.0});
  for (int k = 0; k < 12; ++k) EXPECT_EQ(every.wants_frame(k), k % 5 == 0) << k;
  EXPECT_TRUE(every.wants_frame(7, true));
  FrameWriter video(dir.string(), FrameOptions{0, false, true, 25.0});
  for (int k = 0; k < 4; ++k) EXPECT_TRUE(video.wants_frame(k));
  EXPECT_THROW(FrameWriter(dir.string(), FrameOptions{-1, false, false, 25.0}), std::invalid_argument);
  EXPECT_THROW(FrameWriter(dir.string(), FrameOptions{1, false, true, 0.0}), std::invalid_argument);
}

// every: 3 over iterations 0..10: 0, 3, 6, 9 and the last, 10; per camera,
// the odd name made a file name.
TEST(FrameWriter, EveryNNamesAndFiles) {
  const fs::path dir = run_dir("every");
  const render::Frame frame = synthetic_frame();
  FrameWriter writer(dir.string(), FrameOptions{3, false, false, 25.0});
  const CameraOverlay overlay = points({at(20, 20)}, {at(40, 40)});
  for (int k = 0; k <= 10; ++k) {
    const bool last = k == 10;
    const bool render = writer.wants_frame(k, last);
    for (const char* cam : {"cam", "eye/in hand"}) writer.add(cam, k, overlay, render ? &frame : nullptr, last);
  }
  const std::vector<std::string> written = writer.finish();
  const std::set<std::string> expected = {"frame_000000.png", "frame_000003.png", "frame_000006.png",
                                          "frame_000009.png", "frame_000010.png"};
  EXPECT_EQ(names_in(dir / "frames" / "cam"), expected);
  EXPECT_EQ(names_in(dir / "frames" / "eye_in_hand"), expected);
  EXPECT_EQ(names_in(dir / "frames"), (std::set<std::string>{"cam", "eye_in_hand"}));
  EXPECT_EQ(names_in(dir), (std::set<std::string>{"frames"}));  // no video, nothing else
  ASSERT_EQ(written.size(), 10u);
  EXPECT_EQ(written.front(), (dir / "frames" / "cam" / "frame_000000.png").string());
  EXPECT_EQ(written.back(), (dir / "frames" / "eye_in_hand" / "frame_000010.png").string());
  for (const std::string& f : written) EXPECT_TRUE(fs::is_regular_file(f)) << f;
  EXPECT_EQ(writer.finish(), written);  // idempotent
  EXPECT_THROW(writer.add("cam", 11, overlay, &frame), std::logic_error);
}

TEST(FrameWriter, FileStems) {
  EXPECT_EQ(camera_file_stem("cam-1_a"), "cam-1_a");
  EXPECT_EQ(camera_file_stem("../x y"), "___x_y");
  EXPECT_EQ(camera_file_stem(std::string(100, 'a')).size(), 64u);
  // Two cameras whose names meet, and an empty one.
  const fs::path dir = run_dir("stems");
  const render::Frame frame = synthetic_frame();
  FrameWriter writer(dir.string(), FrameOptions{1, false, false, 25.0});
  for (const char* cam : {"a b", "a/b", ""}) writer.add(cam, 0, {}, &frame);
  writer.finish();
  EXPECT_EQ(names_in(dir / "frames"), (std::set<std::string>{"a_b", "a_b_2", "camera_3"}));
}

// Measured red, desired green, the trajectory through earlier measured
// points yellow, broken where a point was invalid.
TEST(FrameWriter, OverlayDrawn) {
  const fs::path dir = run_dir("overlay");
  const render::Frame frame = synthetic_frame(80, 60);
  FrameWriter writer(dir.string(), FrameOptions{3, false, false, 25.0});
  // Point 0: (10,10) -> (30,10) -> (30,30) -> invalid -> (60,30) ; point 1 fixed at (60,40).
  const std::vector<OverlayPoint> p0 = {at(10, 10), at(30, 10), at(30, 30), OverlayPoint{}};
  for (int k = 0; k < 4; ++k)
    writer.add("cam", k, points({p0[k], at(60, 40)}, {at(50, 12), at(60, 40)}), writer.wants_frame(k) ? &frame : nullptr);
  writer.add("cam", 4, points({at(60, 30), at(60, 40)}, {at(50, 12), at(60, 40)}), &frame, true);
  writer.finish();

  const cv::Mat first = cv::imread((dir / "frames/cam/frame_000000.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(first.empty());
  EXPECT_EQ(first.cols, 80);
  EXPECT_EQ(first.rows, 60);
  EXPECT_TRUE(red(pixel(first, 10, 10))) << pixel(first, 10, 10);
  EXPECT_TRUE(green(pixel(first, 50, 12))) << pixel(first, 50, 12);  // the cross's centre
  EXPECT_TRUE(grey(pixel(first, 20, 10))) << "no trajectory yet: " << pixel(first, 20, 10);
  EXPECT_TRUE(pixel(first, 68, 30)[0] < 60) << "the scene's dark dot is still there";

  const cv::Mat last = cv::imread((dir / "frames/cam/frame_000004.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(last.empty());
  EXPECT_TRUE(red(pixel(last, 60, 30))) << pixel(last, 60, 30);
  EXPECT_TRUE(yellow(pixel(last, 20, 10))) << "on the segment it 0 -> it 1: " << pixel(last, 20, 10);
  EXPECT_TRUE(yellow(pixel(last, 30, 20))) << "on the segment it 1 -> it 2: " << pixel(last, 30, 20);
  EXPECT_TRUE(grey(pixel(last, 45, 30))) << "no line across the invalid point: " << pixel(last, 45, 30);
  EXPECT_TRUE(red(pixel(last, 60, 40)) || green(pixel(last, 60, 40)));
  EXPECT_TRUE(grey(pixel(last, 75, 5))) << "nothing drawn elsewhere";
  // The frame of it 3 (due, every 3) draws no measured point 0: it is invalid.
  const cv::Mat third = cv::imread((dir / "frames/cam/frame_000003.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(third.empty());
  EXPECT_TRUE(yellow(pixel(third, 30, 29))) << pixel(third, 30, 29);
}

// overlay_point / overlay_line: the model's features placed on the image,
// checked against the line equation [6.27] through the inverse model.
TEST(OverlayGeometry, LinesAreSampledOnTheLineThroughTheLens) {
  OverlayCamera K{600.0, 580.0, 330.0, 235.0, 640, 480, {}};
  const double rho = 0.12, theta = 0.7;
  const auto on_line = [&](const OverlayPoint& p, const render::Distortion& k) {
    const Eigen::Vector2d x = render::undistort(Eigen::Vector2d((p.u - K.cx) / K.fx, (p.v - K.cy) / K.fy), k);
    return x.x() * std::cos(theta) + x.y() * std::sin(theta) - rho;
  };
  const std::vector<OverlayPoint> plain = overlay_line(rho, theta, false, K);
  ASSERT_EQ(plain.size(), 65u);
  for (const OverlayPoint& p : plain) {
    ASSERT_TRUE(p.valid);
    EXPECT_NEAR(on_line(p, K.distortion), 0.0, 1e-12);
  }
  // Its ends on the image's rectangle widened by a quarter: u in [-160, 800], v in [-120, 600].
  for (const OverlayPoint* end : {&plain.front(), &plain.back()}) {
    const bool on_u = std::abs(end->u + 160) < 1e-6 || std::abs(end->u - 800) < 1e-6;
    const bool on_v = std::abs(end->v + 120) < 1e-6 || std::abs(end->v - 600) < 1e-6;
    EXPECT_TRUE(on_u || on_v) << end->u << ", " << end->v;
  }
  // The same line in pixels: u cos(t') + v sin(t') = rho'.
  const double a = std::cos(theta) / K.fx, b = std::sin(theta) / K.fy, c = rho + a * K.cx + b * K.cy;
  const double norm = std::hypot(a, b);
  const std::vector<OverlayPoint> in_pixels = overlay_line(c / norm, std::atan2(b, a), true, K);
  ASSERT_EQ(in_pixels.size(), plain.size());
  for (std::size_t i = 0; i < plain.size(); ++i) {
    EXPECT_NEAR(in_pixels[i].u, plain[i].u, 1e-9);
    EXPECT_NEAR(in_pixels[i].v, plain[i].v, 1e-9);
  }
  // Through a lens: still on the line once undistorted, but curved.
  K.distortion = {-0.25, 0.08, 0.001, -0.0005, 0.0};
  const std::vector<OverlayPoint> curved = overlay_line(rho, theta, false, K);
  ASSERT_EQ(curved.size(), 65u);
  double moved = 0.0;
  for (std::size_t i = 0; i < curved.size(); ++i) {
    EXPECT_NEAR(on_line(curved[i], K.distortion), 0.0, 1e-9);
    moved = std::max(moved, std::hypot(curved[i].u - plain[i].u, curved[i].v - plain[i].v));
  }
  EXPECT_GT(moved, 3.0) << "the lens moves the line's image";
  // Nothing to draw.
  EXPECT_TRUE(overlay_line(5.0, theta, false, K).empty()) << "far outside the image";
  EXPECT_TRUE(overlay_line(std::nan(""), theta, false, K).empty());
  EXPECT_FALSE(overlay_point(0.1, std::nan(""), false, K).valid);
  const OverlayPoint centre = overlay_point(330.0, 235.0, true, K);
  EXPECT_NEAR(centre.u, 330.0, 1e-12);
  EXPECT_NEAR(centre.v, 235.0, 1e-12);
}

// Lines: the measured polyline red, the desired one green, broken at an
// invalid sample; an empty line draws nothing.
TEST(FrameWriter, LinesDrawn) {
  const fs::path dir = run_dir("lines");
  const render::Frame frame = synthetic_frame(80, 60);
  FrameWriter writer(dir.string(), FrameOptions{1, false, false, 25.0});
  CameraOverlay overlay;
  overlay.measured_lines = {{at(5, 20), at(40, 20), OverlayPoint{}, at(75, 20)}, {}};  // broken after u = 40
  overlay.desired_lines = {{at(20, 5), at(20, 55)}, {}};
  writer.add("cam", 0, overlay, &frame, true);
  writer.finish();
  const cv::Mat img = cv::imread((dir / "frames/cam/frame_000000.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_TRUE(red(pixel(img, 10, 20))) << pixel(img, 10, 20);
  EXPECT_TRUE(red(pixel(img, 35, 20))) << pixel(img, 35, 20);
  EXPECT_TRUE(grey(pixel(img, 60, 20))) << "the invalid sample breaks the line: " << pixel(img, 60, 20);
  EXPECT_TRUE(green(pixel(img, 20, 40))) << pixel(img, 20, 40);
  EXPECT_TRUE(red(pixel(img, 20, 20))) << "measured over desired: " << pixel(img, 20, 20);
  EXPECT_TRUE(grey(pixel(img, 60, 8))) << "nothing drawn elsewhere: " << pixel(img, 60, 8);
}

// A new run in the same folder leaves none of the earlier run's frames or
// videos, and nothing else is touched.
TEST(FrameWriter, StaleFramesRemoved) {
  const fs::path dir = run_dir("stale");
  fs::create_directories(dir / "frames" / "cam");
  fs::create_directories(dir / "frames" / "gone");
  for (const fs::path& p : {dir / "frames/cam/frame_000099.png", dir / "frames/cam/depth_000099.png",
                            dir / "frames/cam/frame_000007.png.123.4.partial", dir / "frames/cam/notes.txt",
                            dir / "frames/cam/frame_12.png", dir / "frames/gone/frame_000001.png", dir / "cam.avi",
                            dir / "cam.partial.avi", dir / "other.avi"})
    std::ofstream(p) << "old";
  const render::Frame frame = synthetic_frame();
  FrameWriter writer(dir.string(), FrameOptions{10, false, false, 25.0});
  EXPECT_FALSE(fs::exists(dir / "frames/gone")) << "a camera of the earlier run only: its emptied folder goes";
  writer.add("cam", 0, {}, &frame);
  writer.finish();
  EXPECT_EQ(names_in(dir / "frames/cam"), (std::set<std::string>{"frame_000000.png", "notes.txt", "frame_12.png"}));
  EXPECT_FALSE(fs::exists(dir / "cam.avi"));
  EXPECT_FALSE(fs::exists(dir / "cam.partial.avi"));
  EXPECT_TRUE(fs::exists(dir / "other.avi"));
}

TEST(FrameWriter, DepthPng) {
  const fs::path dir = run_dir("depth");
  const render::Frame frame = synthetic_frame(80, 60, 30);  // columns 0..29 empty (+inf)
  FrameWriter writer(dir.string(), FrameOptions{1, true, false, 25.0});
  writer.add("cam", 0, points({at(50, 40)}, {}), &frame, true);
  const std::vector<std::string> written = writer.finish();
  EXPECT_EQ(written.size(), 2u);
  const cv::Mat depth = cv::imread((dir / "frames/cam/depth_000000.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(depth.empty());
  EXPECT_EQ(depth.cols, 80);
  EXPECT_EQ(depth.rows, 60);
  // Black where empty (below the range text and bar in the corner), coloured elsewhere, near warmer than far.
  EXPECT_EQ(pixel(depth, 10, 45), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(pixel(depth, 29, 59), cv::Vec3b(0, 0, 0));
  const cv::Vec3b near = pixel(depth, 31, 45), far = pixel(depth, 79, 45);
  EXPECT_GT(near[0] + near[1] + near[2], 60) << near;
  EXPECT_GT(far[0] + far[1] + far[2], 60) << far;
  EXPECT_GT(near[2], near[0]) << "near is red: " << near;
  EXPECT_GT(far[0], far[2]) << "far is blue: " << far;
  // The colour PNG has no depth overlay drawn into it: the overlay is the colour frame's.
  const cv::Mat colour = cv::imread((dir / "frames/cam/frame_000000.png").string(), cv::IMREAD_COLOR);
  EXPECT_TRUE(red(pixel(colour, 50, 40)));
}

TEST(FrameWriter, VideoReadableAfterFinish) {
  const fs::path dir = run_dir("video");
  const render::Frame frame = synthetic_frame(64, 48);
  FrameWriter writer(dir.string(), FrameOptions{0, false, true, 10.0});
  for (int k = 0; k < 12; ++k) writer.add("cam 1", k, points({at(10 + 3 * k, 20)}, {at(50, 20)}), &frame, k == 11);
  EXPECT_TRUE(fs::exists(dir / "cam_1.partial.avi"));
  EXPECT_FALSE(fs::exists(dir / "cam_1.avi"));
  const std::vector<std::string> written = writer.finish();
  EXPECT_EQ(written, std::vector<std::string>{(dir / "cam_1.avi").string()});
  EXPECT_FALSE(fs::exists(dir / "cam_1.partial.avi"));
  EXPECT_FALSE(fs::exists(dir / "frames")) << "every: 0 writes no PNG";
  ASSERT_TRUE(fs::is_regular_file(dir / "cam_1.avi"));
  EXPECT_GT(fs::file_size(dir / "cam_1.avi"), 0u);
  const VideoRead r = read_video(dir / "cam_1.avi");
  ASSERT_TRUE(r.opened) << "OpenCV's MJPEG reader cannot open the video";
  EXPECT_EQ(r.frames, 12);
  EXPECT_EQ(r.size, cv::Size(64, 48));
  cv::VideoCapture cap((dir / "cam_1.avi").string(), cv::CAP_OPENCV_MJPEG);
  EXPECT_NEAR(cap.get(cv::CAP_PROP_FPS), 10.0, 1e-6);
}

// An exception unwinding the run: the destructor closes the video and
// renames it, a readable video of the frames recorded.
TEST(FrameWriter, DestructorKeepsPartialVideo) {
  const fs::path dir = run_dir("unwound");
  const render::Frame frame = synthetic_frame(64, 48);
  try {
    FrameWriter writer(dir.string(), FrameOptions{2, false, true, 25.0});
    for (int k = 0; k < 5; ++k) writer.add("cam", k, points({at(20, 20)}, {}), &frame);
    ASSERT_TRUE(fs::exists(dir / "cam.partial.avi"));
    throw std::runtime_error("the run failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_FALSE(fs::exists(dir / "cam.partial.avi"));
  const VideoRead r = read_video(dir / "cam.avi");
  ASSERT_TRUE(r.opened);
  EXPECT_EQ(r.frames, 5);
  EXPECT_EQ(r.size, cv::Size(64, 48));
  EXPECT_EQ(names_in(dir / "frames/cam"), (std::set<std::string>{"frame_000000.png", "frame_000002.png",
                                                                  "frame_000004.png"}));
}

TEST(FrameWriter, Errors) {
  const fs::path dir = run_dir("errors");
  fs::create_directories(dir);
  const fs::path file = dir / "a_file";
  std::ofstream(file) << "x";
  const render::Frame frame = synthetic_frame();
  {
    FrameWriter writer((file / "run").string(), FrameOptions{1, false, false, 25.0});
    try {
      writer.add("cam", 0, {}, &frame);
      FAIL() << "no error";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find((file / "run" / "frames" / "cam").string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("Not a directory"), std::string::npos) << e.what();
    }
  }
  {
    FrameWriter writer((file / "run").string(), FrameOptions{0, false, true, 25.0});
    try {
      writer.add("cam", 0, {}, &frame);
      FAIL() << "no error";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("cam.avi"), std::string::npos) << e.what();
    }
  }
  FrameWriter writer(dir.string(), FrameOptions{1, false, false, 25.0});
  writer.add("cam", 0, {}, &frame);
  EXPECT_THROW(writer.add("cam", 0, {}, &frame), std::invalid_argument);  // iterations increase
  const render::Frame other = synthetic_frame(40, 30);
  EXPECT_THROW(writer.add("cam", 1, {}, &other), std::invalid_argument);  // one size per camera
  render::Frame grey_only = synthetic_frame();
  grey_only.colour.channels = 1;
  EXPECT_THROW(writer.add("cam2", 0, {}, &grey_only), std::invalid_argument);
}

}  // namespace
}  // namespace servosim::output
