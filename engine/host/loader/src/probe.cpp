// probe_library(): loading a library in a child process first, so that one
// whose code crashes or hangs when loaded cannot take `servosim plugins` down.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <string>
#include <thread>

#include "servosim/loader/plugin_registry.hpp"
#include "servosim/loader/shared_library.hpp"

namespace servosim::loader {

std::string probe_library(const std::string& file, int timeout_seconds) {
  const pid_t pid = ::fork();
  if (pid < 0) return "";  // cannot probe: load it as before (the registry still checks it)
  if (pid == 0) {
    // The child: what the registry does, then leave without running the
    // parent's atexit handlers or static destructors.
    try {
      const SharedLibrary library = SharedLibrary::open(file);
      if (void* entry = library.symbol(SERVOSIM_ENTRY_POINT)) {
        PluginCode code;
        read_descriptor(reinterpret_cast<servosim_plugin_entry_fn>(entry)(SERVOSIM_ABI_VERSION), code);
      }
    } catch (...) {
    }
    ::_exit(0);
  }
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(timeout_seconds);
  int status = 0;
  while (true) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (r < 0) return "";
    if (std::chrono::steady_clock::now() > until) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return "loading it did not finish within " + std::to_string(timeout_seconds) + " s (not loaded)";
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (WIFSIGNALED(status))
    return "loading it crashed the probe process (signal " + std::to_string(WTERMSIG(status)) + ", " +
           strsignal(WTERMSIG(status)) + "): not loaded";
  if (WIFEXITED(status) && WEXITSTATUS(status) != 0)
    return "loading it ended the probe process (exit status " + std::to_string(WEXITSTATUS(status)) +
           "): not loaded";
  return "";
}

}  // namespace servosim::loader
