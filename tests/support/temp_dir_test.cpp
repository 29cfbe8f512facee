// temp_dir.h: a test process's temporary folders go when it ends with every test passed, and stay,
// named by one line on stderr, when a test failed or ROMOPT_KEEP_TEST_OUTPUT=1 is set; a forked
// child's exit does not remove them, and a child still writing is waited for. Each case runs
// temp_dir_child (a gtest program using temp_dir) with TMPDIR set to an empty folder, and looks at
// what is left in it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli_runner.h"

namespace fs = std::filesystem;

namespace {

struct ChildRun {
  int code;
  std::string out;                ///< its stdout and stderr
  std::vector<fs::path> left;     ///< what it left in its TMPDIR
};

ChildRun child(const std::string& scenario, const std::string& env = "") {
  const fs::path tmp = romopt::test::temp_dir("romopt_temp_dir_test_") / scenario;
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  const auto r = romopt::test::shell("env TMPDIR=" + tmp.string() + " ROMOPT_TEMP_DIR_CHILD=" + scenario +
                                     " ROMOPT_KEEP_TEST_OUTPUT= " + env + " " + ROMOPT_TEMP_DIR_CHILD);
  ChildRun c{r.code, r.out, {}};
  for (const auto& e : fs::directory_iterator(tmp)) c.left.push_back(e.path());
  return c;
}

int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

}  // namespace

TEST(TempDir, APassingProcessRemovesItsFolders) {
  const ChildRun r = child("pass");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(r.left.empty()) << r.left.front();
  EXPECT_EQ(count(r.out, "romopt test:"), 0) << r.out;
}

TEST(TempDir, AFailedTestKeepsThemAndSaysWhere) {
  const ChildRun r = child("fail");
  EXPECT_NE(r.code, 0) << r.out;
  ASSERT_EQ(r.left.size(), 1u) << r.out;
  EXPECT_EQ(r.left[0].filename().string().rfind("romopt_temp_dir_child_", 0), 0u) << r.left[0];
  EXPECT_TRUE(fs::exists(r.left[0] / "output.txt"));
  EXPECT_EQ(count(r.out, "romopt test: kept the test output (a test failed): " + r.left[0].string() + "\n"), 1)
      << r.out;
}

TEST(TempDir, KeepTestOutputKeepsThemAfterAPass) {
  const ChildRun r = child("pass", "ROMOPT_KEEP_TEST_OUTPUT=1");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.left.size(), 2u) << r.out;
  const std::string said = "romopt test: kept the test output (ROMOPT_KEEP_TEST_OUTPUT=1):";
  EXPECT_EQ(count(r.out, said), 1) << r.out;
  const auto at = r.out.find(said);
  ASSERT_NE(at, std::string::npos);
  const std::string line = r.out.substr(at, r.out.find('\n', at) - at);
  for (const auto& d : r.left) {
    EXPECT_TRUE(fs::exists(d / "output.txt")) << d;
    EXPECT_EQ(count(line, d.string()), 1) << line;  // both on the one line
  }
}

TEST(TempDir, AForkedChildsExitLeavesThemToItsParent) {
  const ChildRun r = child("fork");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(r.left.empty()) << r.left.front();
}

TEST(TempDir, AChildStillWritingIsWaitedForBeforeTheRemoval) {
  const ChildRun r = child("late_writer");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(r.left.empty()) << r.left.front();
}
