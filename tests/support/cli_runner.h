#pragma once
// Running the `romopt` CLI (or any command line) from the tests: exit code and output; and the
// per-process temp folder (temp_dir.h) that the runs write into.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <string>

#include "temp_dir.h"

namespace romopt::test {

struct CliRun {
  int code;
  std::string out;  ///< stdout and stderr together
};

/// Runs `cmd` in a shell (stderr joined to stdout).
inline CliRun shell(const std::string& cmd) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

/// Runs `romopt args`.
inline CliRun romopt(const std::string& args) { return shell(std::string(ROMOPT_CLI) + " " + args); }

}  // namespace romopt::test
