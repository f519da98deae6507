#pragma once

// Running a command line from a test, as a user would in a shell.

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace pickplace::testing {

/// What a command printed (stdout and stderr together) and its exit status (-1 when it could not
/// be started or did not exit normally).
struct CommandResult {
  int status = -1;
  std::string out;
};

/// Runs `command` through the shell with stderr joined to stdout, and waits for it.
inline CommandResult RunCommand(const std::string& command) {
  CommandResult r;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), n);
  const int raw = pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

}  // namespace pickplace::testing
