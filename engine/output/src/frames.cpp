#include "servosim/output/frames.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <system_error>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "servosim/output/file_io.hpp"

namespace servosim::output {

namespace fs = std::filesystem;

namespace {

// Colours, BGR as OpenCV draws them.
const cv::Scalar kMeasured(40, 40, 230);    // red
const cv::Scalar kDesired(40, 210, 40);     // green
const cv::Vec3b kTrajectory(40, 215, 245);  // yellow
const cv::Scalar kText(255, 255, 255);
const cv::Scalar kTextShadow(0, 0, 0);

// OpenCV draws at 1/16 pixel (shift 4): sub-pixel positions keep their place.
constexpr int kShift = 4;
constexpr double kSubpixel = 1 << kShift;
// Farther out than this a point is not drawn (nor any line to it): OpenCV's
// integer coordinates would overflow, and no such point is in the image.
constexpr double kFarthest = 1e5;

bool drawable(const OverlayPoint& p) {
  return p.valid && std::isfinite(p.u) && std::isfinite(p.v) && std::abs(p.u) < kFarthest &&
         std::abs(p.v) < kFarthest;
}

cv::Point subpixel(const OverlayPoint& p) {
  return {static_cast<int>(std::lround(p.u * kSubpixel)), static_cast<int>(std::lround(p.v * kSubpixel))};
}

std::string numbered(const char* prefix, std::int64_t iteration) {
  char digits[32];
  std::snprintf(digits, sizeof digits, "%06lld", static_cast<long long>(iteration));
  return prefix + std::string(digits) + ".png";
}

// frame_<digits>.png / depth_<digits>.png, or a temporary of
// write_file_atomically beside one ("<name>.<pid>.<n>.partial").
bool is_our_frame_file(const std::string& name) {
  std::size_t i;
  if (name.rfind("frame_", 0) == 0)
    i = 6;
  else if (name.rfind("depth_", 0) == 0)
    i = 6;
  else
    return false;
  const std::size_t digits_from = i;
  while (i < name.size() && name[i] >= '0' && name[i] <= '9') ++i;
  if (i - digits_from < 6 || name.compare(i, 4, ".png") != 0) return false;
  i += 4;
  if (i == name.size()) return true;
  const std::string partial = ".partial";
  if (name.size() < i + partial.size() || name.compare(name.size() - partial.size(), partial.size(), partial) != 0)
    return false;
  // ".<pid>.<n>" between ".png" and ".partial".
  const std::string middle = name.substr(i, name.size() - partial.size() - i);
  int dots = 0;
  for (std::size_t k = 0; k < middle.size(); ++k) {
    if (middle[k] == '.') {
      if (k + 1 == middle.size() || middle[k + 1] == '.') return false;
      ++dots;
    } else if (middle[k] < '0' || middle[k] > '9') {
      return false;
    }
  }
  return dots == 2 && middle[0] == '.';
}

void remove_file(const fs::path& path) {
  if (::unlink(path.c_str()) == 0) return;
  const int err = errno;
  if (err != ENOENT && err != ENOTDIR)  // nothing there: nothing to remove
    throw std::runtime_error("cannot remove the earlier run's '" + path.string() + "': " + system_reason(err));
}

// The files of ours in a camera's folder (frames and their temporaries).
void remove_stale_frames(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  fs::directory_iterator it(dir, ec);
  if (ec) throw std::runtime_error("cannot read the folder '" + dir.string() + "': " + ec.message());
  std::vector<fs::path> stale;
  for (const fs::directory_entry& e : it)
    if (is_our_frame_file(e.path().filename().string())) stale.push_back(e.path());
  for (const fs::path& p : stale) remove_file(p);
  ::rmdir(dir.c_str());  // only when empty: a folder that holds anything else stays
}

// The camera's name as drawn: printable ASCII kept, the rest '?'.
std::string printable(const std::string& name) {
  std::string out;
  for (char c : name) out += (c >= 0x20 && c < 0x7f) ? c : '?';
  return out;
}

void put_text(cv::Mat& image, const std::string& text, cv::Point at) {
  constexpr double scale = 0.4;
  cv::putText(image, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, kTextShadow, 3, cv::LINE_AA);
  cv::putText(image, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, kText, 1, cv::LINE_AA);
}

void check_colour(const std::string& camera, std::int64_t iteration, const render::Image<std::uint8_t>& c) {
  if (c.width <= 0 || c.height <= 0 || c.channels != 3 || c.stride < static_cast<std::size_t>(c.width) * 3 ||
      c.pixels.size() < c.stride * static_cast<std::size_t>(c.height - 1) + static_cast<std::size_t>(c.width) * 3)
    throw std::invalid_argument("FrameWriter: camera '" + camera + "', iteration " + std::to_string(iteration) +
                                ": the colour image is not RGB8 of its size (" + std::to_string(c.width) + " x " +
                                std::to_string(c.height) + ", " + std::to_string(c.channels) + " channels)");
}

void check_depth(const std::string& camera, std::int64_t iteration, const render::Image<float>& d) {
  if (d.width <= 0 || d.height <= 0 || d.channels != 1 || d.stride < static_cast<std::size_t>(d.width) ||
      d.pixels.size() < d.stride * static_cast<std::size_t>(d.height - 1) + static_cast<std::size_t>(d.width))
    throw std::invalid_argument("FrameWriter: camera '" + camera + "', iteration " + std::to_string(iteration) +
                                ": the depth image is not one float channel of its size (" +
                                std::to_string(d.width) + " x " + std::to_string(d.height) + ")");
}

// The frame's colour as BGR, a copy to draw on.
cv::Mat bgr_of(const render::Image<std::uint8_t>& c) {
  const cv::Mat rgb(c.height, c.width, CV_8UC3, const_cast<std::uint8_t*>(c.pixels.data()), c.stride);
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

// False colour: TURBO over [near, far] of the finite depths, near red, far
// blue; black where nothing was drawn (+inf, or not finite); the range and a
// colour bar in the top-left corner.
cv::Mat false_colour(const render::Image<float>& d) {
  double near = std::numeric_limits<double>::infinity(), far = -near;
  for (int v = 0; v < d.height; ++v)
    for (int u = 0; u < d.width; ++u) {
      const double z = d.at(u, v);
      if (!std::isfinite(z)) continue;
      near = std::min(near, z);
      far = std::max(far, z);
    }
  const bool any = near <= far;
  const double span = any && far > near ? far - near : 1.0;
  cv::Mat level(d.height, d.width, CV_8UC1, cv::Scalar(0));
  cv::Mat empty(d.height, d.width, CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < d.height; ++v)
    for (int u = 0; u < d.width; ++u) {
      const double z = d.at(u, v);
      if (!std::isfinite(z)) {
        empty.at<std::uint8_t>(v, u) = 255;
        continue;
      }
      const double t = far > near ? (far - z) / span : 0.5;  // near: 1 (red), far: 0 (blue)
      level.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(std::lround(std::clamp(t, 0.0, 1.0) * 255.0));
    }
  cv::Mat out;
  cv::applyColorMap(level, out, cv::COLORMAP_TURBO);
  out.setTo(cv::Scalar(0, 0, 0), empty);
  if (!any) {
    put_text(out, "no depth", {4, 14});
    return out;
  }
  // The bar: near (red) on the left, far (blue) on the right, under the text.
  const int bar_w = std::min(64, d.width - 8), bar_h = std::min(6, d.height / 8);
  if (bar_w > 1 && bar_h > 0) {
    cv::Mat ramp(1, bar_w, CV_8UC1);
    for (int i = 0; i < bar_w; ++i) ramp.at<std::uint8_t>(0, i) = static_cast<std::uint8_t>(255 - 255 * i / (bar_w - 1));
    cv::Mat bar;
    cv::applyColorMap(ramp, bar, cv::COLORMAP_TURBO);
    cv::resize(bar, bar, cv::Size(bar_w, bar_h), 0, 0, cv::INTER_NEAREST);
    const int top = std::min(18, d.height - bar_h);
    bar.copyTo(out(cv::Rect(4, top, bar_w, bar_h)));
  }
  char text[96];
  std::snprintf(text, sizeof text, "%.3g - %.3g m", near, far);
  put_text(out, text, {4, 14});
  return out;
}

void write_png(const std::string& path, const cv::Mat& bgr) {
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", bgr, png)) throw std::runtime_error("cannot encode '" + path + "' as PNG");
  write_file_atomically(path, std::string(png.begin(), png.end()));
}

}  // namespace

OverlayPoint overlay_point(double x, double y, bool pixels, const OverlayCamera& K) {
  OverlayPoint p;
  p.valid = std::isfinite(x) && std::isfinite(y);
  if (!p.valid) return p;
  if (pixels) {  // undistorted model pixels: back to normalized first
    x = (x - K.cx) / K.fx;
    y = (y - K.cy) / K.fy;
  }
  const Eigen::Vector2d d = render::distort(Eigen::Vector2d(x, y), K.distortion);  // [6.17] after the lens
  p.u = K.cx + K.fx * d.x();
  p.v = K.cy + K.fy * d.y();
  return p;
}

std::vector<OverlayPoint> overlay_line(double rho, double theta, bool pixels, const OverlayCamera& K) {
  if (!std::isfinite(rho) || !std::isfinite(theta)) return {};
  // In undistorted normalized coordinates: n . x = c, |n| = 1 [6.27].
  Eigen::Vector2d n(std::cos(theta), std::sin(theta));
  double c = rho;
  if (pixels) {  // u = cx + fx x, v = cy + fy y
    c = rho - n.x() * K.cx - n.y() * K.cy;
    n = Eigen::Vector2d(n.x() * K.fx, n.y() * K.fy);
    c /= n.norm();
    n.normalize();
  }
  // The image's rectangle, a quarter wider each way; x(t) = c n + t d clipped to it (Liang-Barsky).
  const Eigen::Vector2d lo(-K.cx / K.fx, -K.cy / K.fy), hi((K.width - K.cx) / K.fx, (K.height - K.cy) / K.fy);
  const Eigen::Vector2d box_lo = lo - 0.25 * (hi - lo), box_hi = hi + 0.25 * (hi - lo);
  const Eigen::Vector2d o = c * n, d(-n.y(), n.x());
  double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 2; ++i) {
    if (std::abs(d[i]) < 1e-15) {
      if (o[i] < box_lo[i] || o[i] > box_hi[i]) return {};
      continue;
    }
    double a = (box_lo[i] - o[i]) / d[i], b = (box_hi[i] - o[i]) / d[i];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  if (!(t0 < t1)) return {};
  constexpr int kSegments = 64;
  std::vector<OverlayPoint> polyline;
  polyline.reserve(kSegments + 1);
  for (int k = 0; k <= kSegments; ++k) {
    const Eigen::Vector2d x = o + (t0 + (t1 - t0) * k / kSegments) * d;
    polyline.push_back(overlay_point(x.x(), x.y(), false, K));
  }
  return polyline;
}

std::string camera_file_stem(const std::string& camera) {
  std::string stem;
  for (char c : camera) {
    if (stem.size() == 64) break;
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
    stem += ok ? c : '_';
  }
  return stem;
}

namespace {

// One camera's state over the run.
struct Camera {
  std::string name, stem;
  fs::path frames_dir;
  std::string video_path, video_partial;
  std::int64_t last_iteration = -1;

  // The trajectories: an alpha layer of the image's size, each point's
  // segments drawn into it once (so a frame costs the same at iteration 10
  // and 10000); before the first frame, the points wait in `pending`.
  cv::Size size;  // of the first frame; empty before it
  cv::Mat trail;  // CV_8UC1 alpha
  std::vector<OverlayPoint> previous;             // per point: its position at the previous iteration
  std::vector<std::vector<OverlayPoint>> pending;  // per iteration not yet drawn: the measured points

  cv::VideoWriter video;
  bool frames_dir_made = false;
};

void draw_segments(Camera& cam, const std::vector<OverlayPoint>& measured) {
  if (cam.previous.size() < measured.size()) cam.previous.resize(measured.size());
  for (std::size_t i = 0; i < cam.previous.size(); ++i) {
    const OverlayPoint now = i < measured.size() ? measured[i] : OverlayPoint{};
    if (drawable(cam.previous[i]) && drawable(now))
      cv::line(cam.trail, subpixel(cam.previous[i]), subpixel(now), cv::Scalar(255), 1, cv::LINE_AA, kShift);
    cam.previous[i] = now;
  }
}

// The trajectories blended in, then the desired and measured lines and points, then the text.
void draw_overlay(cv::Mat& bgr, const Camera& cam, std::int64_t iteration, const CameraOverlay& overlay) {
  for (int v = 0; v < bgr.rows; ++v) {
    const std::uint8_t* a = cam.trail.ptr<std::uint8_t>(v);
    cv::Vec3b* px = bgr.ptr<cv::Vec3b>(v);
    for (int u = 0; u < bgr.cols; ++u) {
      if (a[u] == 0) continue;
      for (int c = 0; c < 3; ++c)
        px[u][c] = static_cast<std::uint8_t>((px[u][c] * (255 - a[u]) + kTrajectory[c] * a[u] + 127) / 255);
    }
  }
  const auto polyline = [&](const std::vector<OverlayPoint>& line, const cv::Scalar& colour, int thickness) {
    for (std::size_t i = 1; i < line.size(); ++i)
      if (drawable(line[i - 1]) && drawable(line[i]))
        cv::line(bgr, subpixel(line[i - 1]), subpixel(line[i]), colour, thickness, cv::LINE_AA, kShift);
  };
  for (const auto& line : overlay.desired_lines) polyline(line, kDesired, 1);
  for (const auto& line : overlay.measured_lines) polyline(line, kMeasured, 2);
  constexpr int r_desired = 6, arm = 5, r_measured = 3;
  for (const OverlayPoint& p : overlay.desired) {
    if (!drawable(p)) continue;
    const cv::Point c = subpixel(p);
    const int s = static_cast<int>(kSubpixel);
    cv::circle(bgr, c, r_desired * s, kDesired, 1, cv::LINE_AA, kShift);
    cv::line(bgr, c - cv::Point(arm * s, 0), c + cv::Point(arm * s, 0), kDesired, 1, cv::LINE_AA, kShift);
    cv::line(bgr, c - cv::Point(0, arm * s), c + cv::Point(0, arm * s), kDesired, 1, cv::LINE_AA, kShift);
  }
  for (const OverlayPoint& p : overlay.measured)
    if (drawable(p))
      cv::circle(bgr, subpixel(p), r_measured * static_cast<int>(kSubpixel), kMeasured, cv::FILLED, cv::LINE_AA,
                 kShift);
  put_text(bgr, printable(cam.name) + "  it " + std::to_string(iteration), {4, bgr.rows - 6});
}

}  // namespace

struct FrameWriter::Impl {
  fs::path run_dir;
  FrameOptions options;
  std::map<std::string, Camera> cameras;
  std::set<std::string> stems;
  std::vector<std::string> written;
  bool finished = false;

  Camera& camera(const std::string& name);
  void open_video(Camera& cam);
  // Closes and renames every open video; the first failure, or "".
  std::string close_videos();
};

Camera& FrameWriter::Impl::camera(const std::string& name) {
  auto found = cameras.find(name);
  if (found != cameras.end()) return found->second;
  std::string stem = camera_file_stem(name);
  if (stem.empty() || stems.count(stem)) {
    const std::string n = std::to_string(cameras.size() + 1);
    stem = stem.empty() ? "camera_" + n : stem + "_" + n;
    while (stems.count(stem)) stem += "_" + n;
  }
  const std::string video_path = (run_dir / (stem + ".avi")).string();
  const std::string video_partial = (run_dir / (stem + ".partial.avi")).string();
  // An earlier run's video of this camera would pass for this run's.
  remove_file(video_path);
  remove_file(video_partial);
  stems.insert(stem);
  Camera& cam = cameras[name];  // in place: a cv::VideoWriter is not to be copied
  cam.name = name;
  cam.stem = stem;
  cam.frames_dir = run_dir / "frames" / stem;
  cam.video_path = video_path;
  cam.video_partial = video_partial;
  return cam;
}

void FrameWriter::Impl::open_video(Camera& cam) {
  std::error_code ec;
  fs::create_directories(run_dir, ec);
  if (ec) throw std::runtime_error("cannot write '" + cam.video_path + "': " + ec.message());
  // OpenCV says only whether it opened the file: try it ourselves first, for the system's reason.
  const int fd = ::open(cam.video_partial.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    throw std::runtime_error("cannot write '" + cam.video_path + "' (recorded as '" + cam.video_partial +
                             "'): " + system_reason(errno));
  ::close(fd);
  // The built-in AVI/MJPEG writer: no FFmpeg or GStreamer needed.
  cam.video.open(cam.video_partial, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                 options.fps, cam.size, true);
  if (!cam.video.isOpened()) {
    ::unlink(cam.video_partial.c_str());
    throw std::runtime_error("cannot write '" + cam.video_path + "': OpenCV's MJPEG writer (CAP_OPENCV_MJPEG) " +
                             "did not open '" + cam.video_partial + "'");
  }
}

std::string FrameWriter::Impl::close_videos() {
  std::string first_error;
  for (auto& [name, cam] : cameras) {
    if (!cam.video.isOpened()) continue;
    cam.video.release();
    if (::rename(cam.video_partial.c_str(), cam.video_path.c_str()) != 0) {
      if (first_error.empty())
        first_error = "cannot write '" + cam.video_path + "': renaming '" + cam.video_partial +
                      "' failed: " + system_reason(errno);
      continue;
    }
    written.push_back(cam.video_path);
  }
  return first_error;
}

FrameWriter::FrameWriter(std::string run_dir, FrameOptions options) : impl_(std::make_unique<Impl>()) {
  if (options.every < 0)
    throw std::invalid_argument("FrameWriter: every must be >= 0 (0: no PNG frames), got " +
                                std::to_string(options.every));
  if (!std::isfinite(options.fps) || options.fps <= 0)
    throw std::invalid_argument("FrameWriter: the video's fps must be finite and > 0, got " +
                                std::to_string(options.fps));
  impl_->run_dir = run_dir;
  impl_->options = options;
  // Every camera folder of an earlier run: a camera it had and this one has not keeps no frames either.
  const fs::path frames = impl_->run_dir / "frames";
  std::error_code ec;
  if (fs::is_directory(frames, ec)) {
    fs::directory_iterator it(frames, ec);
    if (ec) throw std::runtime_error("cannot read the folder '" + frames.string() + "': " + ec.message());
    std::vector<fs::path> dirs;
    for (const fs::directory_entry& e : it)
      if (e.is_directory(ec) && !e.is_symlink(ec)) dirs.push_back(e.path());
    for (const fs::path& d : dirs) remove_stale_frames(d);
    ::rmdir(frames.c_str());  // only when empty
  }
}

FrameWriter::~FrameWriter() {
  if (!impl_ || impl_->finished) return;
  try {
    impl_->close_videos();  // errors are lost here: nothing can be reported from a destructor
  } catch (...) {
  }
}

FrameWriter::FrameWriter(FrameWriter&&) noexcept = default;

FrameWriter& FrameWriter::operator=(FrameWriter&& other) noexcept {
  if (this != &other) {
    FrameWriter dying(std::move(*this));  // closes what this one had open
    impl_ = std::move(other.impl_);
  }
  return *this;
}

const FrameOptions& FrameWriter::options() const { return impl_->options; }

bool FrameWriter::wants_frame(std::int64_t iteration, bool last) const {
  const FrameOptions& o = impl_->options;
  return o.video || (o.every > 0 && (last || iteration % o.every == 0));
}

void FrameWriter::add(const std::string& camera, std::int64_t iteration, const CameraOverlay& overlay,
                      const render::Frame* frame, bool last) {
  Impl& w = *impl_;
  if (w.finished) throw std::logic_error("FrameWriter::add after finish()");
  Camera& cam = w.camera(camera);
  if (iteration < 0 || iteration <= cam.last_iteration)
    throw std::invalid_argument("FrameWriter: camera '" + camera + "': iteration " + std::to_string(iteration) +
                                " after " + std::to_string(cam.last_iteration) + " (iterations must increase)");
  cam.last_iteration = iteration;
  const bool png_due = w.options.every > 0 && (last || iteration % w.options.every == 0);
  if (w.options.every == 0 && !w.options.video) return;  // nothing to draw: no trajectory kept either

  if (!frame) {
    if (cam.size.empty())
      cam.pending.push_back(overlay.measured);
    else
      draw_segments(cam, overlay.measured);
    return;
  }
  check_colour(camera, iteration, frame->colour);
  const cv::Size size(frame->colour.width, frame->colour.height);
  if (cam.size.empty()) {
    cam.size = size;
    cam.trail = cv::Mat(size, CV_8UC1, cv::Scalar(0));
    for (const std::vector<OverlayPoint>& m : cam.pending) draw_segments(cam, m);
    cam.pending.clear();
    cam.pending.shrink_to_fit();
  } else if (size != cam.size) {
    throw std::invalid_argument("FrameWriter: camera '" + camera + "': a frame of " + std::to_string(size.width) +
                                " x " + std::to_string(size.height) + " px at iteration " +
                                std::to_string(iteration) + ", after frames of " + std::to_string(cam.size.width) +
                                " x " + std::to_string(cam.size.height));
  }
  draw_segments(cam, overlay.measured);

  if (!png_due && !w.options.video) return;
  cv::Mat bgr = bgr_of(frame->colour);
  draw_overlay(bgr, cam, iteration, overlay);

  if (png_due) {
    if (!cam.frames_dir_made) {
      std::error_code ec;
      fs::create_directories(cam.frames_dir, ec);
      if (ec) throw std::runtime_error("cannot create the folder '" + cam.frames_dir.string() + "': " + ec.message());
      cam.frames_dir_made = true;
    }
    const std::string png = (cam.frames_dir / numbered("frame_", iteration)).string();
    write_png(png, bgr);
    w.written.push_back(png);
    if (w.options.depth) {
      check_depth(camera, iteration, frame->depth);
      const std::string depth = (cam.frames_dir / numbered("depth_", iteration)).string();
      write_png(depth, false_colour(frame->depth));
      w.written.push_back(depth);
    }
  }
  if (w.options.video) {
    if (!cam.video.isOpened()) w.open_video(cam);
    cam.video.write(bgr);
  }
}

std::vector<std::string> FrameWriter::finish() {
  Impl& w = *impl_;
  if (!w.finished) {
    w.finished = true;
    const std::string error = w.close_videos();
    if (!error.empty()) throw std::runtime_error(error);
  }
  return w.written;
}

}  // namespace servosim::output
