#include "output_dir.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <system_error>

#include "servosim/output/file_io.hpp"
#include "servosim/output/plots.hpp"
#include "servosim/output/sweep_plots.hpp"
#include "servosim/output/sweep_results.hpp"

namespace fs = std::filesystem;

namespace servosim::cli {

namespace {

bool is_run_output(const std::string& name) {
  using namespace output::plot_files;
  for (const char* f : {"log.csv", "summary.json", image_trajectories, velocity, error, camera_trajectory, features,
                        output::sweep_files::results, output::sweep_plot_files::convergence_domain,
                        output::sweep_plot_files::iterations, output::sweep_plot_files::outcomes})
    if (name == f) return true;
  const auto ends_with = [&](const std::string& suffix) {
    return name.size() >= suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  // image_trajectories_<camera>.png of a multi-camera scene; a killed run's
  // temporary files (<name>.<pid>.<n>.partial).
  return (name.rfind("image_trajectories_", 0) == 0 && ends_with(".png")) || ends_with(".partial");
}

}  // namespace

OutputDir::OutputDir(const std::string& path) : path_(path) {
  if (path.empty()) throw OutputError("the output directory (--out) is an empty name");
  const std::string what = "cannot use the output directory '" + path + "': ";
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    if (!S_ISDIR(st.st_mode)) throw OutputError(what + "it exists and is not a directory");
  } else if (errno == ENAMETOOLONG) {
    throw OutputError(what + "the name is too long for this file system");
  } else {
    std::error_code ec;
    fs::create_directories(path, ec);
    if (ec) throw OutputError(what + "cannot create it: " + output::system_reason(ec.value()));
  }
  const std::string lock = file(".servosim.lock");
  lock_fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd_ < 0) throw OutputError(what + "cannot write there: " + output::system_reason(errno));
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    char pid[32] = "";
    const ssize_t n = ::pread(lock_fd_, pid, sizeof pid - 1, 0);
    ::close(lock_fd_);
    lock_fd_ = -1;
    if (err == EWOULDBLOCK)
      throw OutputError(what + "another servosim run is writing into it" +
                        (n > 0 ? " (process " + std::string(pid, static_cast<std::size_t>(n)) + ")" : std::string()) +
                        "; choose another --out or wait for it to end");
    throw OutputError(what + "cannot lock it: " + output::system_reason(err));
  }
  const std::string me = std::to_string(::getpid());
  if (::ftruncate(lock_fd_, 0) != 0 || ::pwrite(lock_fd_, me.data(), me.size(), 0) != static_cast<ssize_t>(me.size()))
    throw OutputError(what + "cannot write there: " + output::system_reason(errno));
  // An earlier run's outputs go: this run's are then all that the directory holds.
  std::error_code ec;
  for (fs::directory_iterator it(path, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    std::error_code type_ec;
    if (is_run_output(name) && it->is_regular_file(type_ec)) {
      std::error_code rm;
      fs::remove(it->path(), rm);
      if (rm) throw OutputError(what + "cannot remove the earlier run's '" + name + "': " +
                                output::system_reason(rm.value()));
    }
  }
  if (ec) throw OutputError(what + "cannot read it: " + output::system_reason(ec.value()));
}

OutputDir::~OutputDir() {
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the flock
}

}  // namespace servosim::cli
