// The servosim command as a user runs it, from a test: its exit code and
// what it printed (stdout and stderr together). SERVOSIM_CLI is the path of
// the built command (a compile definition of the tests that use it).
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace servosim::test {

struct CommandResult {
  int code = -1;       // the exit code; -1 when it did not exit (a signal) or could not start
  std::string output;  // stdout and stderr
};

inline CommandResult run_command(const std::string& command) {
  const std::string cmd = command + " 2>&1";
  CommandResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return r;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) r.output.append(buf, n);
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

#ifdef SERVOSIM_CLI
// `servosim <args>`.
inline CommandResult servosim(const std::string& args) { return run_command(std::string(SERVOSIM_CLI) + " " + args); }
#endif

}  // namespace servosim::test
