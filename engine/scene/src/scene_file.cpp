#include "servosim/scene/files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>

#include "echo.hpp"
#include "servosim/scene/limits.hpp"

namespace servosim::scene::files {

namespace {

// errno of a failed stat() or open(), in our words.
std::string reason(int error) {
  switch (error) {
    case ENOENT: return "no such file";
    case EACCES:
    case EPERM: return "permission denied";
    case ENOTDIR: return "a directory on its path is not a directory";
    case ELOOP: return "too many levels of symbolic links";
    case ENAMETOOLONG: return "the path is too long";
    case EIO: return "an input/output error";
    case ENOMEM: return "out of memory";
    case EOVERFLOW: return "too large to read";
    default: return "cannot be read (system error " + std::to_string(error) + ")";
  }
}

// A file's type, when it is not a regular file.
std::string not_regular(mode_t mode) {
  if (S_ISDIR(mode)) return "it is a directory, expected a file";
  if (S_ISFIFO(mode)) return "it is a FIFO (named pipe), expected a file";
  if (S_ISCHR(mode)) return "it is a character device, expected a file";
  if (S_ISBLK(mode)) return "it is a block device, expected a file";
  if (S_ISSOCK(mode)) return "it is a socket, expected a file";
  return "it is not a regular file";
}

std::string too_large(std::uintmax_t size, std::uintmax_t max_bytes, const std::string& what) {
  return "it is " + format_bytes(size) + ", larger than the " + format_bytes(max_bytes) + " " + what + " may have";
}

}  // namespace

std::string format_bytes(std::uintmax_t bytes) {
  const char* units[] = {"bytes", "KiB", "MiB", "GiB", "TiB"};
  if (bytes < 1024) return std::to_string(bytes) + (bytes == 1 ? " byte" : " bytes");
  double value = static_cast<double>(bytes);
  int unit = 0;
  while (value >= 1024.0 && unit < 4) {
    value /= 1024.0;
    ++unit;
  }
  char buf[32];
  if (value == static_cast<double>(static_cast<long>(value))) std::snprintf(buf, sizeof buf, "%ld %s", static_cast<long>(value), units[unit]);
  else std::snprintf(buf, sizeof buf, "%.1f %s", value, units[unit]);
  return buf;
}

std::optional<std::string> path_problem(const std::string& path) {
  if (path.empty()) return std::string("the path is empty");
  for (std::size_t i = 0; i < path.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(path[i]);
    if (c < 0x20 || c == 0x7f)
      return "the path holds the control character " + detail::printable(path.substr(i, 1)) + " (at byte " +
             std::to_string(i + 1) + ")";
  }
  if (path.size() > limits::kMaxPathBytes)
    return "the path is " + std::to_string(path.size()) + " bytes long, longer than the " +
           std::to_string(limits::kMaxPathBytes) + " a path may have";
  return std::nullopt;
}

FileCheck check_regular_file(const std::string& path, std::uintmax_t max_bytes, const std::string& what) {
  FileCheck out;
  if (const auto problem = path_problem(path)) {
    out.problem = *problem;
    return out;
  }
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    out.problem = reason(errno);
    return out;
  }
  if (!S_ISREG(st.st_mode)) {
    out.problem = not_regular(st.st_mode);
    return out;
  }
  out.size = static_cast<std::uintmax_t>(st.st_size);
  if (out.size > max_bytes) out.problem = too_large(out.size, max_bytes, what);
  return out;
}

FileRead read_regular_file(const std::string& path, std::uintmax_t max_bytes, const std::string& what) {
  FileRead out;
  const FileCheck check = check_regular_file(path, max_bytes, what);
  if (!check.problem.empty()) {
    out.problem = check.problem;
    return out;
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) {
    out.problem = reason(errno);
    return out;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) out.problem = reason(errno);
  else if (!S_ISREG(st.st_mode)) out.problem = not_regular(st.st_mode);  // swapped since the stat above
  if (!out.problem.empty()) {
    ::close(fd);
    return out;
  }
  const std::uintmax_t size = static_cast<std::uintmax_t>(st.st_size);
  if (size > max_bytes) {
    out.problem = too_large(size, max_bytes, what);
    ::close(fd);
    return out;
  }
  out.contents.resize(static_cast<std::size_t>(size));
  std::size_t have = 0;
  // Read to the end, never past the limit: a file that grows while read is cut there and refused.
  while (true) {
    if (have == out.contents.size()) {
      if (out.contents.size() > max_bytes) break;
      out.contents.resize(std::min<std::uintmax_t>(max_bytes + 1, out.contents.size() + 4096));
    }
    const ssize_t n = ::read(fd, out.contents.data() + have, out.contents.size() - have);
    if (n < 0) {
      if (errno == EINTR) continue;
      out.problem = reason(errno);
      break;
    }
    if (n == 0) break;
    have += static_cast<std::size_t>(n);
  }
  ::close(fd);
  if (out.problem.empty() && have > max_bytes) out.problem = too_large(have, max_bytes, what);
  out.contents.resize(have);
  if (!out.problem.empty()) out.contents.clear();
  return out;
}

}  // namespace servosim::scene::files
