// Files the engine/output tests write and read back, under the build tree
// (SERVOSIM_OUTPUT_TEST_DIR): each test file in a folder of its own;
// read_file() (tests/support) reads them back.
#pragma once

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

}  // namespace servosim::test
