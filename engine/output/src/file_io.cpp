#include "servosim/output/file_io.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace servosim::output {

namespace {

// Writes all of [data, data + size) to fd; 0 or the errno of the failure.
int write_all(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    if (n == 0) return EIO;
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return 0;
}

}  // namespace

std::string system_reason(int err) {
  char buffer[256];
  // The GNU strerror_r returns the message (which may not be in the buffer).
  const char* text = strerror_r(err, buffer, sizeof buffer);
  return text ? text : "error " + std::to_string(err);
}

std::string temporary_beside(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  return path + "." + std::to_string(::getpid()) + "." + std::to_string(counter++) + ".partial";
}

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)), tmp_(temporary_beside(path_)) {
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error("cannot write '" + path_ + "': " + system_reason(errno));
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) {
    ::close(fd_);
    ::unlink(tmp_.c_str());
  }
}

void AtomicFile::fail(int err) {
  ::close(fd_);
  fd_ = -1;
  ::unlink(tmp_.c_str());
  throw std::runtime_error("cannot write '" + path_ + "': " + system_reason(err));
}

void AtomicFile::write(const char* data, std::size_t size) {
  if (fd_ < 0) throw std::logic_error("AtomicFile: write after commit");
  if (const int err = write_all(fd_, data, size)) fail(err);
}

void AtomicFile::commit() {
  if (fd_ < 0) throw std::logic_error("AtomicFile: commit twice");
  int err = ::fsync(fd_) != 0 ? errno : 0;
  if (err == EINVAL || err == EROFS) err = 0;  // a file system that cannot sync: nothing to wait for
  if (err != 0) fail(err);
  if (::close(fd_) != 0) {
    fd_ = -1;
    const int e = errno;
    ::unlink(tmp_.c_str());
    throw std::runtime_error("cannot write '" + path_ + "': " + system_reason(e));
  }
  fd_ = -1;
  if (::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp_.c_str());
    throw std::runtime_error("cannot write '" + path_ + "': " + system_reason(e));
  }
}

void write_file_atomically(const std::string& path, const std::string& content) {
  AtomicFile f(path);
  f.write(content);
  f.commit();
}

LogStream::LogStream(const std::string& path, const std::vector<Column>& columns,
                     std::chrono::milliseconds flush_every)
    : path_(path), columns_(columns), flush_every_(flush_every), last_write_(std::chrono::steady_clock::now()) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error("cannot create '" + path + "': " + system_reason(errno));
  buffer_.reserve(1 << 17);
  for (std::size_t c = 0; c < columns_.size(); ++c) {
    if (c) buffer_ += ',';
    buffer_ += columns_[c].name;
  }
  buffer_ += '\n';
  write_buffer();  // the header is there at once: a killed run still names its columns
}

LogStream::~LogStream() { close(); }

void LogStream::append(const double* row) {
  if (fd_ < 0) return;
  for (std::size_t c = 0; c < columns_.size(); ++c) {
    if (c) buffer_ += ',';
    format_cell(buffer_, row[c], columns_[c].type);
  }
  buffer_ += '\n';
  ++rows_;
  if (buffer_.size() >= (1u << 16) || (rows_ % 64 == 0 && std::chrono::steady_clock::now() - last_write_ >= flush_every_))
    write_buffer();
}

void LogStream::write_buffer() {
  if (fd_ < 0 || buffer_.empty()) return;
  const int err = write_all(fd_, buffer_.data(), buffer_.size());
  buffer_.clear();
  last_write_ = std::chrono::steady_clock::now();
  if (err != 0 && error_.empty()) {
    error_ = "cannot write '" + path_ + "': " + system_reason(err) + " (the rows from there on are lost)";
    ::close(fd_);
    fd_ = -1;
  }
}

bool LogStream::close() {
  if (fd_ >= 0) {
    write_buffer();
    if (fd_ >= 0) {
      int err = ::fsync(fd_) != 0 ? errno : 0;
      if (err == EINVAL || err == EROFS) err = 0;  // a file that cannot be synced (e.g. /dev/full's kin): nothing lost
      if (::close(fd_) != 0 && err == 0) err = errno;
      fd_ = -1;
      if (err != 0 && error_.empty()) error_ = "cannot write '" + path_ + "': " + system_reason(err);
    }
  }
  return error_.empty();
}

}  // namespace servosim::output
