// A run's camera frames: PNGs every N iterations, false-colour depth PNGs and
// one MJPEG video per camera, with the image points of s and s* and their
// trajectories drawn on them (docs/outputs.md, "Frames and videos").
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "servosim/render/distortion.hpp"
#include "servosim/render/image.hpp"

namespace servosim::output {

// One image point, in pixels of the image: (u, v) = (i, j) is the centre of
// column i, row j (row 0 at the top), as render::Frame and OpenCV have it.
struct OverlayPoint {
  double u = 0, v = 0;
  bool valid = false;  // not measured (lost, behind the camera): not drawn, its trajectory breaks there
};

// What is drawn over one camera's image at one iteration.
struct CameraOverlay {
  std::vector<OverlayPoint> measured;  // the image points of s: point i of the sensors on this camera
  std::vector<OverlayPoint> desired;   // the same points of s*
  // The image lines of s and s*, each as a polyline of pixels (the caller
  // samples a line through the lens, so a distorted one is a curve; a line
  // not measured is empty, an invalid sample breaks the polyline).
  std::vector<std::vector<OverlayPoint>> measured_lines, desired_lines;
};

// A camera as the controller's model has it (its intrinsics and
// distortion): the image features of s and s* are in its coordinates, and
// are drawn where that model sees them (on the true image, where the model's
// errors show).
struct OverlayCamera {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  int width = 0, height = 0;
  render::Distortion distortion{};
};

// An image point of the model (normalized x, y, or undistorted model pixels
// when `pixels`) as the pixel where the model sees it: its distortion and
// intrinsics [6.17]. Invalid when x or y is not finite.
OverlayPoint overlay_point(double x, double y, bool pixels, const OverlayCamera& model);

// The image line x cos(theta) + y sin(theta) = rho [6.27] of the model (u, v
// for x, y when `pixels`) as a polyline of pixels: 65 samples along its part
// inside the image widened by a quarter each way (for the lens), each put
// through overlay_point, so that a distorted model draws it curved. Empty
// when rho or theta is not finite or the line misses that area.
std::vector<OverlayPoint> overlay_line(double rho, double theta, bool pixels, const OverlayCamera& model);

struct FrameOptions {
  int every = 0;        // a PNG every N iterations (0: none); iteration 0 and the last are always written when N > 0
  bool depth = false;   // with each PNG, a false-colour depth PNG
  bool video = false;   // one video per camera, of every rendered frame
  double fps = 25.0;    // the videos' frame rate: the camera's rate, 1 / control period
};

// The file-name stem of a camera: its name kept to [A-Za-z0-9_-] (any other
// character becomes '_'), at most 64 characters. A FrameWriter adds
// "_<n>" (n: the camera's rank among those it has seen, from 1) when the stem
// is empty or another camera of the run already has it.
std::string camera_file_stem(const std::string& camera);

// Writes a run's camera frames into run_dir:
//   frames/<stem>/frame_<iteration>.png  colour, with the overlay (6 digits or more: frame_000040.png)
//   frames/<stem>/depth_<iteration>.png  depth in false colour (TURBO over the frame's finite depths, near red,
//                                        far blue, black where nothing was drawn; the range written in a corner)
//   <stem>.avi                           MJPEG in AVI (OpenCV's built-in writer), every rendered frame, overlaid
// Overlay: each measured point's trajectory so far (thin yellow polyline,
// broken where the point was invalid), the desired lines (thin green), the
// measured lines (red), the desired points (green circle and cross), the
// measured points (red dots), "<camera>  it <N>" bottom left.
//
// Nothing stale, nothing half-written: at construction every frame_*.png and
// depth_*.png of run_dir/frames/*/ (only names of this form, and their
// temporaries) is removed, and when a camera is first seen its
// <stem>.avi and <stem>.partial.avi, so an earlier run's frames never stand
// beside this run's. Each PNG is written atomically (write_file_atomically).
// A video is recorded into <stem>.partial.avi (OpenCV's built-in AVI writer
// opens only names ending in ".avi") and renamed to <stem>.avi by finish();
// if the writer is destroyed without finish() (an exception unwinding the
// run), the destructor still closes each video and renames it: a readable
// video of the frames recorded so far. A process killed outright leaves the
// .partial.avi, which the next run's writer removes.
//
// Errors throw std::runtime_error in our words naming the file and the
// system's reason ("cannot write 'out/frames/cam/frame_000010.png': No space
// left on device"); a wrong argument (a frame that is not RGB8, a frame size
// that changes, iterations not increasing) std::invalid_argument.
// One thread at a time; several writers (runs) may work at once on
// different run_dirs.
class FrameWriter {
 public:
  // Throws std::invalid_argument for every < 0 or fps not finite > 0, and
  // std::runtime_error when a stale file cannot be removed.
  FrameWriter(std::string run_dir, FrameOptions options);
  // Closes and renames the videos if finish() was not called; never throws.
  ~FrameWriter();
  // A moved-from writer may only be destroyed or assigned to.
  FrameWriter(FrameWriter&&) noexcept;
  FrameWriter& operator=(FrameWriter&&) noexcept;
  FrameWriter(const FrameWriter&) = delete;
  FrameWriter& operator=(const FrameWriter&) = delete;

  // Whether the caller should render this iteration: a PNG is due
  // (every > 0 and iteration % every == 0, or `last`) or the video is on.
  bool wants_frame(std::int64_t iteration, bool last = false) const;

  // Every iteration (iterations increasing), for every camera, rendered or
  // not, so that the trajectories are complete; `frame` non-null when
  // rendered (its colour RGB8, its depth when options.depth). Writes the PNGs
  // due (only for a given frame) and adds the frame to the camera's video.
  // `last`: the run's last iteration (its PNG is written whatever `every`).
  void add(const std::string& camera, std::int64_t iteration, const CameraOverlay& overlay,
           const render::Frame* frame, bool last = false);

  // Closes the videos and renames them into place; returns every file
  // written, in the order written (videos last). Idempotent; add() after it
  // is an error (std::logic_error).
  std::vector<std::string> finish();

  const FrameOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace servosim::output
