// `romopt run --resume` from what a killed run left (the quick five-link model optimization,
// experiments/model_optimization_five_link_quick.json): its result folder under assembly,
// R.partial-XXXXXX, resumes into R and is removed once the result is in place; a resume that
// fails keeps it, and a finished result that is resumed from is never removed.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "cli_runner.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using romopt::test::CliRun;
using romopt::test::romopt;

fs::path temp_dir() { return romopt::test::temp_dir("romopt_cli_resume_test_"); }

/// The quick experiment with `iterations` (and `seed`), written to a temp file.
std::string quick(int iterations, const std::string& name, int seed = 1) {
  json e = json::parse(std::ifstream(std::string(ROMOPT_SOURCE_DIR) + "/experiments/model_optimization_five_link_quick.json"));
  e["settings"]["iterations"] = iterations;
  e["settings"]["seed"] = seed;
  const fs::path p = temp_dir() / name;
  std::ofstream(p) << e.dump(2);
  return p.string();
}

/// The names in `dir` that start with `prefix`.
std::vector<std::string> entries(const fs::path& dir, const std::string& prefix) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().rfind(prefix, 0) == 0) out.push_back(e.path().filename().string());
  return out;
}

TEST(CliResume, ASuccessfulResumeRemovesThePartialFolderItResumedFrom) {
  const fs::path dir = temp_dir() / "partial";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path out = dir / "r";
  // a run of many iterations, killed (SIGKILL) as soon as it has checkpointed one
  const std::string long_exp = quick(100, "hundred.json");
  const std::string live = out.string() + ".checkpoint/checkpoint.json";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(ROMOPT_CLI, ROMOPT_CLI, "run", long_exp.c_str(), "--quiet", "--out", out.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  bool seen = false;
  for (int i = 0; i < 6000 && !seen; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    seen = fs::exists(live);
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(seen) << "no checkpoint appeared";
  ASSERT_FALSE(fs::exists(out)) << "the killed run finished";
  const auto partials = entries(dir, "r.partial-");
  ASSERT_EQ(partials.size(), 1u);
  const fs::path partial = dir / partials[0];
  ASSERT_TRUE(fs::exists(partial / "checkpoint.json"));  // written before the live checkpoint
  const int done = json::parse(std::ifstream(partial / "checkpoint.json"))["iteration"].get<int>();
  const std::string exp = quick(done + 2, "more.json");  // iterations may change on a resume
  // the temporary file of a write that a kill interrupts (io::write_file_atomic)
  std::ofstream(partial / "iterations.csv.tmp-12345") << "iteration,mean";

  // a resume that fails (the checkpoint was made with another seed: bad input) keeps it
  CliRun r = romopt("run " + quick(done + 2, "other_seed.json", 99) + " --quiet --resume " + partial.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("checkpoint was made with other settings"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(partial / "checkpoint.json"));
  EXPECT_TRUE(fs::exists(partial / "iterations.csv.tmp-12345"));
  EXPECT_FALSE(fs::exists(out));

  // the resume writes R (the folder the killed run was writing), and removes the partial folder
  r = romopt("run " + exp + " --resume " + partial.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("removed " + partial.string()), std::string::npos) << r.out;
  ASSERT_TRUE(fs::exists(out / "result.json")) << r.out;
  const json res = json::parse(std::ifstream(out / "result.json"));
  EXPECT_EQ(res["iterations_done"], done + 2);
  EXPECT_FALSE(fs::exists(partial));
  EXPECT_TRUE(entries(dir, "r.").empty()) << entries(dir, "r.")[0];  // no partial, checkpoint or old folder
  // a finished result that is resumed from (into another folder) stays: it is not a leftover
  r = romopt("run " + quick(done + 3, "more2.json") + " --quiet --resume " + out.string() + " --out " + (dir / "r2").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(out / "result.json"));
  EXPECT_EQ(json::parse(std::ifstream(dir / "r2" / "result.json"))["iterations_done"], done + 3);
}

}  // namespace
