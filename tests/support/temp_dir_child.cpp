// The program test_temp_dir runs (not a test itself): one gtest case that uses temp_dir() the way
// ROMOPT_TEMP_DIR_CHILD says, so that the test can look at what the process leaves when it ends.
//   pass:        writes into two folders and passes
//   fail:        writes into one folder and fails
//   fork:        a forked child of the process exits through exit() (running the atexit handlers
//                it inherited); the folder must still be there afterwards
//   late_writer: a forked child, not waited for, writes into the folder 0.3 s later (recreating
//                it if need be) and ends
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "temp_dir.h"

namespace fs = std::filesystem;

TEST(TempDirChild, UsesTempDirAsTold) {
  const char* s = std::getenv("ROMOPT_TEMP_DIR_CHILD");
  ASSERT_NE(s, nullptr);
  const std::string scenario = s;
  const fs::path d = romopt::test::temp_dir("romopt_temp_dir_child_");
  std::ofstream(d / "output.txt") << scenario << "\n";
  if (scenario == "pass") {
    std::ofstream(romopt::test::temp_dir("romopt_temp_dir_child_other_") / "output.txt") << "other\n";
  } else if (scenario == "fail") {
    ADD_FAILURE() << "failing as told";
  } else if (scenario == "fork") {
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) std::exit(0);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(fs::exists(d / "output.txt")) << "the forked child's exit removed its parent's folder";
  } else if (scenario == "late_writer") {
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      std::error_code ec;
      fs::create_directories(d, ec);
      std::ofstream(d / "late.txt") << "late\n";
      _exit(0);
    }
  } else {
    FAIL() << "unknown scenario " << scenario;
  }
}
