#include "servosim/render/texture.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "servosim/render/renderer.hpp"

namespace servosim::render {

std::shared_ptr<const Texture> load_texture(const std::string& path, double size) {
  const std::string what = "cannot read texture '" + path + "': ";
  if (!(std::isfinite(size) && size >= 0.0)) throw RenderError(what + "its size must be finite and >= 0 m");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw RenderError(what + "no such file");
  cv::Mat image;
  try {
    image = cv::imread(path, cv::IMREAD_COLOR);  // BGR8, whatever the file's channels and depth
  } catch (const cv::Exception&) {
    image.release();
  }
  if (image.empty() || image.type() != CV_8UC3)
    throw RenderError(what + "not an image PNG/JPEG could decode");
  cv::Mat rgb;
  cv::cvtColor(image, rgb, cv::COLOR_BGR2RGB);
  auto texture = std::make_shared<Texture>();
  texture->width = rgb.cols;
  texture->height = rgb.rows;
  texture->size = size;
  const std::size_t row = static_cast<std::size_t>(rgb.cols) * 3;
  texture->rgb.resize(row * static_cast<std::size_t>(rgb.rows));
  for (int j = 0; j < rgb.rows; ++j) std::memcpy(texture->rgb.data() + row * static_cast<std::size_t>(j), rgb.ptr(j), row);
  return texture;
}

}  // namespace servosim::render
