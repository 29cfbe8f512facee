#pragma once
// The temporary folders of a test process: temp_dir(prefix) is <TMPDIR>/<prefix><pid>, created on
// first use. They are removed when the process ends, so that running the suite leaves nothing in
// TMPDIR (scripts/test.sh checks it), and kept, with one line on stderr naming them, when a test of
// the process failed (its output is what one looks at next) or ROMOPT_KEEP_TEST_OUTPUT=1 is set.
// Every test that writes temporary files takes its folder from here.
//
// The removal runs from an atexit handler, after RUN_ALL_TESTS has returned, in the process that
// made the folders only: a forked child that exits (a worker, a death test) leaves them alone.
// Children writing into them must be finished by then: `romopt run` children are waited for by
// shell() (pclose) or waitpid, and under mpirun every rank has ended when mpirun returns. A child
// still running at exit (one a test forgot to wait for) is waited for a while, and if it outlives
// that the folders are kept rather than removed under it.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace romopt::test {

namespace detail {

struct TempDirs {
  std::mutex mutex;
  pid_t owner = 0;
  std::vector<std::filesystem::path> dirs;
};

// Never destroyed: the atexit handler below reads it after static destructors may have run.
inline TempDirs& temp_dirs() {
  static TempDirs* t = new TempDirs;
  return *t;
}

/// Waits (up to `limit`) for the children of this process to end, reaping them; false when one is
/// still running after that.
inline bool children_ended(std::chrono::milliseconds limit) {
  const auto until = std::chrono::steady_clock::now() + limit;
  for (;;) {
    int status = 0;
    const pid_t r = waitpid(-1, &status, WNOHANG);
    if (r > 0) continue;                                      // one ended: look again
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) return true;                                   // ECHILD: no children left
    if (std::chrono::steady_clock::now() >= until) return false;  // r == 0: one still runs
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

inline void remove_temp_dirs() {
  TempDirs& t = temp_dirs();
  std::lock_guard<std::mutex> lock(t.mutex);
  if (getpid() != t.owner || t.dirs.empty()) return;
  std::string why;
  const char* keep = std::getenv("ROMOPT_KEEP_TEST_OUTPUT");
  if (keep && std::strcmp(keep, "1") == 0)
    why = "ROMOPT_KEEP_TEST_OUTPUT=1";
  else if (::testing::UnitTest::GetInstance()->Failed())
    why = "a test failed";
  else if (!children_ended(std::chrono::seconds(10)))
    why = "a child process is still running";
  std::string kept;
  for (const auto& d : t.dirs) {
    if (why.empty()) {
      // A few tries: a program the test ran may leave a last file appearing while its folder goes.
      std::error_code ec;
      for (int i = 0; i < 5; ++i) {
        ec.clear();
        std::filesystem::remove_all(d, ec);
        if (!ec) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
      if (!ec) continue;
      std::fprintf(stderr, "romopt test: could not remove %s: %s\n", d.c_str(), ec.message().c_str());
    } else {
      kept += ' ';
      kept += d.string();
    }
  }
  if (!kept.empty()) std::fprintf(stderr, "romopt test: kept the test output (%s):%s\n", why.c_str(), kept.c_str());
}

}  // namespace detail

/// <TMPDIR>/<prefix><pid>, created; removed when the process ends unless kept (see above).
inline std::filesystem::path temp_dir(const char* prefix) {
  std::string name = prefix;
  name += std::to_string(getpid());
  const std::filesystem::path d = std::filesystem::temp_directory_path() / name;
  detail::TempDirs& t = detail::temp_dirs();
  {
    std::lock_guard<std::mutex> lock(t.mutex);
    if (t.owner != getpid()) {  // the first folder of this process (a forked child starts afresh)
      t.owner = getpid();
      t.dirs.clear();
      // The handler reads the UnitTest singleton: it must exist before the handler is registered,
      // so that it is destroyed after the handler runs.
      ::testing::UnitTest::GetInstance();
      std::atexit(detail::remove_temp_dirs);
    }
    bool known = false;
    for (const auto& k : t.dirs) known = known || k == d;
    if (!known) t.dirs.push_back(d);
  }
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace romopt::test
