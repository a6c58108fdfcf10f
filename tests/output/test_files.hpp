// Files the engine/output tests write and read back, under the build tree
// (SERVOSIM_OUTPUT_TEST_DIR): each test file in a folder of its own;
// read_file() (tests/support) reads them back.
#pragma once

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <string>

#include "read_file.hpp"

namespace servosim::test {

// <test dir>/<folder>/<name>, the folder created.
inline std::string temp_path(const std::string& folder, const std::string& name) {
  const auto dir = std::filesystem::path(SERVOSIM_OUTPUT_TEST_DIR) / folder;
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

// A PNG's signature and size, from its header (the IHDR chunk).
struct PngInfo {
  bool signature = false;
  std::uint32_t width = 0, height = 0;
};

inline PngInfo png_info(const std::string& bytes) {
  PngInfo info;
  static const unsigned char kSig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() < 33) return info;
  info.signature = std::equal(kSig, kSig + 8, reinterpret_cast<const unsigned char*>(bytes.data()));
  if (bytes.compare(12, 4, "IHDR") != 0) return info;
  auto be32 = [&](std::size_t at) {
    const auto* p = reinterpret_cast<const unsigned char*>(bytes.data() + at);
    return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) | p[3];
  };
  info.width = be32(16);
  info.height = be32(20);
  return info;
}

}  // namespace servosim::test
