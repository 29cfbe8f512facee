#include "romopt/io/plot.h"

#include <dlfcn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>

namespace fs = std::filesystem;

namespace romopt::io {

std::string plot_script_dir() {
  if (const char* env = std::getenv("ROMOPT_PLOT_DIR")) return env;
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&plot_script_dir), &info) && info.dli_fname) {
    std::error_code ec;
    fs::path lib = fs::canonical(info.dli_fname, ec).parent_path();
    fs::path installed = lib.parent_path() / "share/romopt/plots";
    if (!ec && fs::is_directory(installed)) return installed.string();
  }
#ifdef ROMOPT_SOURCE_DIR
  return std::string(ROMOPT_SOURCE_DIR) + "/scripts/plots";
#else
  return "";
#endif
}

bool run_plot(const std::string& script, const std::vector<std::string>& args) {
  const std::string python = "/usr/bin/python3";
  const std::string path = plot_script_dir() + "/" + script;
  if (!fs::exists(path)) {
    std::cerr << "warning: plot script not found: " << path << "\n";
    return false;
  }
  if (access(python.c_str(), X_OK) != 0) {
    std::cerr << "warning: " << python << " not found; skipping plot " << script << "\n";
    return false;
  }
  pid_t pid = fork();
  if (pid == 0) {
    std::vector<std::string> argv_s{python, path};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& s : argv_s) argv.push_back(s.data());
    argv.push_back(nullptr);
    setenv("MPLBACKEND", "Agg", 1);
    execv(python.c_str(), argv.data());
    _exit(127);
  }
  int status = 0;
  if (pid < 0 || waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::cerr << "warning: plot " << script << " failed (is python3-matplotlib installed?)\n";
    return false;
  }
  return true;
}

}  // namespace romopt::io
