#pragma once
// Running the `romopt` CLI (or any command line) from the tests: exit code and output, and a per-process temp
// folder.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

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

/// <tmp>/<prefix><pid>, created.
inline std::filesystem::path temp_dir(const char* prefix) {
  std::string name = prefix;
  name += std::to_string(getpid());
  std::filesystem::path d = std::filesystem::temp_directory_path() / name;
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace romopt::test
