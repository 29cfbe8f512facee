// The `model_optimization` study as a user runs it (experiments/model_optimization_five_link_quick.json):
// outputs, reproducibility, and checkpoints: a run stopped after 2 iterations (finished, or
// killed with SIGKILL) and resumed ends with the same θ, bit for bit, as an uninterrupted one.
#include <gtest/gtest.h>

#include "cli_runner.h"
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using romopt::test::CliRun;
using romopt::test::romopt;

fs::path temp_dir() { return romopt::test::temp_dir("romopt_modelopt_test_"); }

/// The quick experiment with `iterations`, written to a temp file.
std::string quick(int iterations, const std::string& name, int rom_every = 0) {
  json e = json::parse(std::ifstream(std::string(ROMOPT_SOURCE_DIR) + "/experiments/model_optimization_five_link_quick.json"));
  e["settings"]["iterations"] = iterations;
  if (rom_every) e["settings"]["rom_every"] = rom_every;
  const fs::path p = temp_dir() / name;
  std::ofstream(p) << e.dump(2);
  return p.string();
}

json result(const fs::path& dir) { return json::parse(std::ifstream(dir / "result.json")); }

TEST(ModelOptimizationStudy, ResumedRunEndsWithTheSameTheta) {
  const fs::path full = temp_dir() / "full", part = temp_dir() / "part";
  fs::remove_all(full);
  fs::remove_all(part);
  CliRun r = romopt("run " + quick(4, "four_snap.json", 2) + " --quiet --out " + full.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const json a = result(full);
  // the snapshots (rom_every 2): after 2 and 4 iterations; the last one is rom.json
  auto theta_of = [](const fs::path& f) {
    const json j = json::parse(std::ifstream(f));
    return json::array({j.at("theta_e"), j.at("theta_d")});
  };
  ASSERT_TRUE(fs::exists(full / "roms/rom_0002.json"));
  ASSERT_TRUE(fs::exists(full / "roms/rom_0004.json"));
  EXPECT_FALSE(fs::exists(full / "roms/rom_0001.json"));
  EXPECT_EQ(theta_of(full / "roms/rom_0004.json"), theta_of(full / "rom.json"));
  EXPECT_NE(theta_of(full / "roms/rom_0002.json"), theta_of(full / "rom.json"));
  EXPECT_EQ(a["schema"], "romopt.model_optimization/1");
  EXPECT_EQ(a["iterations_done"], 4);
  ASSERT_EQ(a["history"].size(), 4u);
  for (const char* f : {"iterations.csv", "rom.json", "checkpoint.json", "experiment.json"})
    EXPECT_TRUE(fs::exists(full / f)) << f;
  // the LIP is iteration 0; a normalized cost is a ratio to the full model: ≥ 1 up to tolerance
  for (const auto& h : a["history"]) {
    EXPECT_GT(h["gradient_norm"].get<double>(), 0.0);
    // the solve time split into the full-model (R1) and the ROM solves (bench_modelopt --split)
    EXPECT_NEAR(h["r1_seconds"].get<double>() + h["rom_seconds"].get<double>(), h["solve_seconds"].get<double>(), 1e-9);
    EXPECT_GT(h["rom_seconds"].get<double>(), 0.0);
    if (h["iteration"] == 0) {
      EXPECT_GT(h["r1_seconds"].get<double>(), 0.0);  // every R1 solved there
    }
    // the samples retried from the nominal gait: sample indices (none at iteration 0: all cold)
    ASSERT_TRUE(h["retried_from_nominal_gait"].is_array());
    if (h["iteration"] == 0) {
      EXPECT_TRUE(h["retried_from_nominal_gait"].empty());
    }
    for (const auto& i : h["retried_from_nominal_gait"]) EXPECT_LT(i.get<int>(), static_cast<int>(h["tasks"].size()));
    // the quick five-link's solves all converge with the exact Hessian: no first-order retry
    ASSERT_TRUE(h["retried_without_hessian"].is_array());
    EXPECT_TRUE(h["retried_without_hessian"].empty());
    for (const auto& c : h["normalized_costs"]) {
      if (c.is_null()) continue;
      EXPECT_GT(c.get<double>(), 0.99);
    }
  }
  {  // the CSV has a header and one row per iteration
    std::ifstream csv(full / "iterations.csv");
    std::string line;
    int lines = 0;
    std::getline(csv, line);
    EXPECT_EQ(line.rfind("iteration,mean_normalized_cost,gradient_norm", 0), 0u) << line;
    while (std::getline(csv, line)) ++lines;
    EXPECT_EQ(lines, 4);
  }
  EXPECT_FALSE(fs::exists(full.string() + ".checkpoint"));  // removed once the result is in place

  // 2 iterations, then --resume for 2 more
  r = romopt("run " + quick(2, "two.json", 2) + " --quiet --out " + part.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(result(part)["iterations_done"], 2);
  r = romopt("run " + quick(4, "four.json", 2) + " --quiet --resume " + part.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const json b = result(part);
  // the first run's snapshot is kept through the resume, the same as the uninterrupted run's
  EXPECT_EQ(theta_of(part / "roms/rom_0002.json"), theta_of(full / "roms/rom_0002.json"));
  EXPECT_EQ(theta_of(part / "roms/rom_0004.json"), theta_of(full / "roms/rom_0004.json"));
  EXPECT_EQ(b["iterations_done"], 4);
  ASSERT_EQ(b["history"].size(), 4u);
  EXPECT_EQ(b["theta"], a["theta"]);  // exactly: same samples, warm starts and steps
  EXPECT_EQ(b["history"][3]["mean_normalized_cost"], a["history"][3]["mean_normalized_cost"]);
}

TEST(ModelOptimizationStudy, KilledRunResumesFromTheLiveCheckpoint) {
  const fs::path out = temp_dir() / "killed", ref = temp_dir() / "ref";
  fs::remove_all(out);
  fs::remove_all(ref);
  const std::string live_dir = fs::absolute(out).string() + ".checkpoint";
  const std::string live = live_dir + "/checkpoint.json";
  fs::remove_all(live_dir);
  const std::string exp = quick(4, "four_k.json", 1);  // a ROM snapshot every iteration
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(ROMOPT_CLI, ROMOPT_CLI, "run", exp.c_str(), "--quiet", "--out", out.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // kill it as soon as one iteration is checkpointed
  bool seen = false;
  for (int i = 0; i < 600 && !seen; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (fs::exists(live)) seen = true;
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(seen) << "no checkpoint appeared";
  EXPECT_FALSE(fs::exists(out / "result.json"));  // the result folder never appeared
  for (const auto& e : fs::directory_iterator(temp_dir()))  // the killed run's partial folder
    if (e.path().filename().string().rfind("killed.partial-", 0) == 0) fs::remove_all(e.path());
  const int done = json::parse(std::ifstream(live))["iteration"].get<int>();
  EXPECT_GE(done, 1);
  // the plain form: --resume names the result folder; the live checkpoint beside it is found
  CliRun r = romopt("run " + exp + " --quiet --resume " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  r = romopt("run " + exp + " --quiet --out " + ref.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(result(out)["iterations_done"], 4);
  EXPECT_EQ(result(out)["theta"], result(ref)["theta"]);
  EXPECT_FALSE(fs::exists(live_dir));
  // the snapshots of the killed run's iterations came back from the live checkpoint
  for (int k = 1; k <= 4; ++k) {
    const std::string f = "roms/rom_000" + std::to_string(k) + ".json";
    ASSERT_TRUE(fs::exists(out / f)) << f;
    const json a = json::parse(std::ifstream(out / f)), b = json::parse(std::ifstream(ref / f));
    EXPECT_EQ(a["theta_d"], b["theta_d"]) << f;
    EXPECT_EQ(a["theta_e"], b["theta_e"]) << f;
  }
}

TEST(ModelOptimizationStudy, BadInputIsNamed) {
  json e = json::parse(std::ifstream(std::string(ROMOPT_SOURCE_DIR) + "/experiments/model_optimization_five_link_quick.json"));
  e["settings"]["step"]["momentum"] = 2;
  const fs::path p = temp_dir() / "bad.json";
  std::ofstream(p) << e.dump();
  CliRun r = romopt("run " + p.string() + " --quiet --out " + (temp_dir() / "bad_out").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("/settings/step/momentum"), std::string::npos) << r.out;
  e["settings"]["step"]["momentum"] = 0.8;
  e["settings"]["rom_every"] = -1;
  std::ofstream(p) << e.dump();
  r = romopt("run " + p.string() + " --quiet --out " + (temp_dir() / "bad_out").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("/settings/rom_every"), std::string::npos) << r.out;
  e["settings"].erase("rom_every");
  // stratified tasks: N must be a multiple of the strata
  e["settings"]["tasks"]["stride_length"] = {{"uniform", {0.24, 0.26}}, {"cells", 3}};
  e["settings"]["samples"] = 2;
  std::ofstream(p) << e.dump();
  r = romopt("run " + p.string() + " --quiet --out " + (temp_dir() / "bad_out").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("/settings/samples"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("3 strata"), std::string::npos) << r.out;
  // resuming with other settings is refused
  const fs::path two = temp_dir() / "two_other";
  fs::remove_all(two);
  ASSERT_EQ(romopt("run " + quick(1, "one.json") + " --quiet --out " + two.string()).code, 0);
  e = json::parse(std::ifstream(quick(3, "three_other.json")));
  e["settings"]["seed"] = 99;
  const fs::path q = temp_dir() / "other_seed.json";
  std::ofstream(q) << e.dump();
  r = romopt("run " + q.string() + " --quiet --resume " + two.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("checkpoint was made with other settings"), std::string::npos) << r.out;
}

// A checkpoint written before a setting existed resumes when the run leaves that setting at its
// default, and is refused when it does not.
TEST(ModelOptimizationStudy, OlderCheckpointWithoutANewSettingResumes) {
  const fs::path one = temp_dir() / "older";
  fs::remove_all(one);
  ASSERT_EQ(romopt("run " + quick(1, "one_older.json") + " --quiet --out " + one.string()).code, 0);
  json ck = json::parse(std::ifstream(one / "checkpoint.json"));
  ASSERT_TRUE(ck["fingerprint"]["settings"].contains("warm_start_shift"));
  ck["fingerprint"]["settings"].erase("warm_start_shift");  // as before the setting existed
  std::ofstream(one / "checkpoint.json") << ck.dump();
  json e = json::parse(std::ifstream(quick(2, "two_older.json")));
  e["settings"]["warm_start_shift"] = false;  // not the default: refused
  const fs::path off = temp_dir() / "two_older_off.json";
  std::ofstream(off) << e.dump();
  CliRun r = romopt("run " + off.string() + " --quiet --resume " + one.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("checkpoint was made with other settings"), std::string::npos) << r.out;
  r = romopt("run " + quick(2, "two_older.json") + " --quiet --resume " + one.string());  // the default: resumes
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(result(one)["iterations_done"], 2);
}

TEST(ModelOptimizationStudy, StratifiedSamplesCoverTheCells) {
  json e = json::parse(std::ifstream(quick(1, "strat_base.json")));
  e["settings"]["tasks"]["stride_length"] = {{"uniform", {0.2425, 0.2575}}, {"cells", 2}};
  const fs::path p = temp_dir() / "strat.json";
  std::ofstream(p) << e.dump();
  const fs::path out = temp_dir() / "strat_out";
  fs::remove_all(out);
  CliRun r = romopt("run " + p.string() + " --quiet --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const json res = result(out);
  EXPECT_EQ(res["tasks"]["stride_length"]["cells"], 2);
  const json& tasks = res["history"][0]["tasks"];
  ASSERT_EQ(tasks.size(), 2u);  // samples 2 = one per cell
  EXPECT_LT(tasks[0]["stride_length"].get<double>(), 0.25);
  EXPECT_GE(tasks[0]["stride_length"].get<double>(), 0.2425);
  EXPECT_GE(tasks[1]["stride_length"].get<double>(), 0.25);
  EXPECT_LE(tasks[1]["stride_length"].get<double>(), 0.2575);
}

}  // namespace

TEST(ModelOptimizationStudy, TheTrainedRomCarriesItsGaitLibrary) {
  // With `gait_library`, the run ends by solving the trained ROM's own strides over that grid:
  // rom.json carries them (what rom_mpc regularizes toward), θ is the run's; a bad grid is
  // refused before any iteration.
  json e = json::parse(std::ifstream(std::string(ROMOPT_SOURCE_DIR) + "/experiments/model_optimization_five_link_quick.json"));
  e["settings"]["iterations"] = 1;
  e["settings"]["gait_library"] = {{"grid", {{"stride_length", {0.2, 0.25}}}}, {"task", {{"duration", 0.4}}}};
  const fs::path file = temp_dir() / "gaits.json", out = temp_dir() / "gaits_out";
  std::ofstream(file) << e.dump(2);
  fs::remove_all(out);
  CliRun r = romopt::test::romopt("run " + file.string() + " --quiet --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const json rom = json::parse(std::ifstream(out / "rom.json"));
  ASSERT_TRUE(rom["metadata"].contains("gait_library")) << rom["metadata"].dump();
  const auto& lib = rom["metadata"]["gait_library"];
  EXPECT_EQ(lib["schema"], "romopt.gait_library/1");
  ASSERT_EQ(lib["gaits"].size(), 2u);
  EXPECT_EQ(lib["axes"][0]["parameter"], "stride_length");
  EXPECT_NEAR(lib["gaits"][1]["duration"].get<double>(), 0.4, 1e-12);
  EXPECT_NEAR(lib["gaits"][1]["step"][0].get<double>(), 0.25, 1e-3);
  EXPECT_EQ(lib["info"]["iterations"], 1);
  EXPECT_EQ(json::parse(std::ifstream(out / "gait_library.json")), lib);
  // a bad axis: exit 2, before the first iteration
  e["settings"]["gait_library"]["grid"] = {{"stride_length", {0.25, 0.2}}};
  std::ofstream(file) << e.dump(2);
  fs::remove_all(out);
  r = romopt::test::romopt("run " + file.string() + " --quiet --out " + out.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("/settings/gait_library/grid/stride_length"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out / "result.json"));
}

// The README's first command (experiments/main_five_link.json), shortened to 5 of its 60
// iterations: one line per iteration with its cost, the cost lower at the end than at the LIP,
// and the paths of the cost curve, the ROM and the viewer printed (the viewer's page itself:
// tests/core/viewer).
TEST(ModelOptimizationStudy, TheMainJobPrintsItsFallingCostAndWhereItsOutputsAre) {
  json e = json::parse(std::ifstream(std::string(ROMOPT_SOURCE_DIR) + "/experiments/main_five_link.json"));
  EXPECT_EQ(e["settings"]["iterations"], 60);
  e["settings"]["iterations"] = 5;
  e["settings"]["plot"] = false;
  const fs::path exp = temp_dir() / "main.json", out = temp_dir() / "main_out";
  std::ofstream(exp) << e.dump(2);
  fs::remove_all(out);
  const CliRun r = romopt::test::romopt("run " + exp.string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  for (int k = 0; k < 5; ++k) EXPECT_NE(r.out.find("iter " + std::to_string(k) + ": cost "), std::string::npos) << r.out;
  const json h = result(out)["history"];
  ASSERT_EQ(h.size(), 5u);
  EXPECT_LT(h.back()["mean_normalized_cost"].get<double>(), h.front()["mean_normalized_cost"].get<double>());
  for (const std::string f : {"iterations.csv", "rom.json", "viewer.html"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
    EXPECT_NE(r.out.find((out / f).string()), std::string::npos) << f << " not printed:\n" << r.out;
  }
  EXPECT_NE(r.out.find("romopt view " + out.string()), std::string::npos) << r.out;
}
