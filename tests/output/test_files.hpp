// Files the engine/output tests write and read back, under the build tree
// (SERVOSIM_OUTPUT_TEST_DIR): each test file in a folder of its own.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace servosim::test {

// <test dir>/<folder>/<name>, the folder created.
inline std::string temp_path(const std::string& folder, const std::string& name) {
  const auto dir = std::filesystem::path(SERVOSIM_OUTPUT_TEST_DIR) / folder;
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

// A file's bytes; "" when it cannot be read.
inline std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace servosim::test
