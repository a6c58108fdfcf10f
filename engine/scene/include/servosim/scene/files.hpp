// The files a scene names (the scene itself, its includes, mesh files, robot
// descriptions), checked before they are opened:
// the path holds no control character, the file exists and is a regular file
// (a directory, a FIFO or a device is refused as such, and a FIFO is never
// opened), and it is no larger than its limit (servosim/scene/limits.hpp),
// so that a huge file is refused without being read.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace servosim::scene::files {

// What is wrong with `path` as written, in our words ("holds the control
// character \x01 at byte 3"); nullopt when it may be used.
std::optional<std::string> path_problem(const std::string& path);

struct FileCheck {
  std::string problem;  // empty: a regular file within the limit
  std::uintmax_t size = 0;
};

// stat()s `path` (never opens it). `what` names the file's role in the
// problem text: "a scene file", "a mesh file".
FileCheck check_regular_file(const std::string& path, std::uintmax_t max_bytes, const std::string& what);

struct FileRead {
  std::string problem;  // empty: read
  std::string contents;
};

// check_regular_file, then reads it whole (opened non-blocking, and checked
// again once open, so that a file swapped for a FIFO cannot block the read).
FileRead read_regular_file(const std::string& path, std::uintmax_t max_bytes, const std::string& what);

// "16 MiB", "1.5 GiB", "300 bytes".
std::string format_bytes(std::uintmax_t bytes);

}  // namespace servosim::scene::files
