// CPU images read back from the renderer.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace servosim::render {

// Row-major pixels, row 0 the top of the image (v = 0).
template <typename T>
struct Image {
  int width = 0, height = 0;
  int channels = 1;
  std::size_t stride = 0;  // elements of T from one row to the next
  std::vector<T> pixels;

  // Packed rows of `channels` values a pixel; the buffer is reused when it is large enough.
  void reshape(int w, int h, int c) {
    width = w;
    height = h;
    channels = c;
    stride = static_cast<std::size_t>(w) * static_cast<std::size_t>(c);
    pixels.resize(stride * static_cast<std::size_t>(h));
  }

  T at(int u, int v, int channel = 0) const {
    return pixels[static_cast<std::size_t>(v) * stride + static_cast<std::size_t>(u * channels + channel)];
  }
};

struct Frame {
  Image<std::uint8_t> colour;         // RGB8, 3 channels
  Image<float> depth;                 // Z in metres in the camera frame; +infinity where nothing was drawn
  Image<std::uint32_t> segmentation;  // the object's id; 0 where nothing was drawn

  // Every image at width x height (colour 3 channels, the others 1).
  void reshape(int width, int height) {
    colour.reshape(width, height, 3);
    depth.reshape(width, height, 1);
    segmentation.reshape(width, height, 1);
  }
};

}  // namespace servosim::render
