// Cassie walks in Bullet with the LIP under `rom_mpc` (issue 7's closed-loop criteria), through
// the `simulate` study as a user runs it: the three experiments of experiments/ (10 s each).
//  * flat, 0.5 m/s: mean speed over the last 4 s within 0.1 m/s of the command, pelvis never
//    below 0.6 m, a periodic gait found (Table III criteria), no planner or QP failure;
//  * turning at 0.3 rad/s: the measured turning rate within 0.05 rad/s of the command;
//  * up a 0.1 rad slope: no fall, moving forward at > 0.3 m/s;
//  * with an optimized ROM: the ROM of Table I Example 5's quick model optimization (only g
//    trained, so the embedding stays the CoM relative to the stance foot), the same three runs
//    with the same criteria (flat, turn, slope).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_runner.h"

namespace fs = std::filesystem;

namespace {

nlohmann::json run(const std::string& experiment, const std::string& file = "") {
  const fs::path out = romopt::test::temp_dir("romopt_rom_mpc_walk_") / experiment;
  fs::remove_all(out);
  const std::string exp =
      file.empty() ? std::string(ROMOPT_SOURCE_DIR) + "/experiments/" + experiment + ".json" : file;
  const auto r = romopt::test::romopt("run " + exp + " --out " + out.string() + " --quiet");
  EXPECT_EQ(r.code, 0) << r.out;
  return nlohmann::json::parse(std::ifstream(out / "result.json"));
}

}  // namespace

TEST(RomMpcWalking, CassieWalksAtHalfAMetrePerSecondOnFlatGround) {
  const auto r = run("simulate_cassie_walk");
  EXPECT_FALSE(r["fell"].get<bool>());
  EXPECT_GT(r["min_pelvis_height"].get<double>(), 0.6);
  EXPECT_NEAR(r["speed"]["forward_velocity"].get<double>(), 0.5, 0.1);
  EXPECT_GE(r["speed"]["window_s"].get<double>(), 3.9);
  EXPECT_FALSE(r["periodic_gait"].is_null()) << "no periodic window of 4 footsteps";
  EXPECT_EQ(r["planner_failures"].get<long>(), 0);
  EXPECT_EQ(r["qp_failures"].get<long>(), 0);
  EXPECT_GE(r["footsteps"].size(), 20u);
  // The LIP plans with the LIP: its prediction error is the reference's, and the robot follows
  // the LIP's CoM acceleration to within a tenth of g (RMS over the run, per axis).
  const auto& pe = r["controller_statistics"]["rom_prediction_error"];
  EXPECT_GT(pe["samples"].get<int>(), 500);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(pe["rom"]["rms"][a].get<double>(), pe["reference"]["rms"][a].get<double>(), 1e-9) << pe.dump();
    EXPECT_LT(pe["rom"]["rms"][a].get<double>(), 0.98) << pe.dump();
  }
}

TEST(RomMpcWalking, CassieTurnsAtTheCommandedRate) {
  const auto r = run("simulate_cassie_turn");
  EXPECT_FALSE(r["fell"].get<bool>());
  EXPECT_GT(r["min_pelvis_height"].get<double>(), 0.6);
  EXPECT_NEAR(r["speed"]["turning_rate"].get<double>(), 0.3, 0.05);
  EXPECT_GT(r["speed"]["forward_velocity"].get<double>(), 0.3);
  // the heading follows the path: no walking sideways in the pelvis frame (with the heading
  // re-measured from the stance foot every stride: 0.19 m/s)
  EXPECT_LT(std::abs(r["speed"]["lateral_velocity"].get<double>()), 0.05);
}

TEST(RomMpcWalking, CassieWalksUpATenthOfARadianSlope) {
  const auto r = run("simulate_cassie_slope");
  EXPECT_FALSE(r["fell"].get<bool>());
  EXPECT_GT(r["min_pelvis_height"].get<double>(), 0.6);
  EXPECT_GT(r["speed"]["forward_velocity"].get<double>(), 0.3);
  // it went up: the last footsteps are higher than the first
  const auto& f = r["footsteps"];
  ASSERT_GE(f.size(), 10u);
  EXPECT_GT(f.back()["position"][2].get<double>(), f.front()["position"][2].get<double>() + 0.1);
}

/// The optimized ROM: one step of Example 5's model optimization (quick variant: 2 samples, 6
/// knots; only g trained, order-4 bases), run once for the three optimized-ROM walks. Empty when it
/// failed (the first test that asks reports it).
const fs::path& optimized_rom() {
  static const fs::path rom = [] {
    const fs::path mo = romopt::test::temp_dir("romopt_rom_mpc_walk_") / "example5_quick";
    fs::remove_all(mo);
    const auto r0 = romopt::test::romopt("run " + std::string(ROMOPT_SOURCE_DIR) +
                                         "/experiments/model_optimization_cassie_example5_quick.json --out " +
                                         mo.string() + " --quiet");
    EXPECT_EQ(r0.code, 0) << r0.out;
    return fs::exists(mo / "rom.json") ? mo / "rom.json" : fs::path();
  }();
  return rom;
}

/// `experiment` (of experiments/) with the optimized ROM instead of the LIP.
nlohmann::json run_optimized(const std::string& experiment) {
  const fs::path& rom = optimized_rom();
  if (rom.empty()) {
    ADD_FAILURE() << "the quick model optimization wrote no rom.json";
    return nullptr;
  }
  auto e = nlohmann::json::parse(std::ifstream(std::string(ROMOPT_SOURCE_DIR) + "/experiments/" + experiment + ".json"));
  e["controller"]["options"]["rom"] = rom.string();
  const fs::path exp = romopt::test::temp_dir("romopt_rom_mpc_walk_") / (experiment + "_optimized.json");
  std::ofstream(exp) << e.dump(2);
  return run(experiment + "_optimized", exp.string());
}

TEST(RomMpcWalking, CassieWalksWithAnOptimizedRom) {
  const auto r = run_optimized("simulate_cassie_walk");
  ASSERT_FALSE(r.is_null());
  EXPECT_FALSE(r["fell"].get<bool>());
  EXPECT_GT(r["min_pelvis_height"].get<double>(), 0.6);
  EXPECT_NEAR(r["speed"]["forward_velocity"].get<double>(), 0.5, 0.1);
  EXPECT_EQ(r["planner_failures"].get<long>(), 0);
}

TEST(RomMpcWalking, CassieTurnsWithAnOptimizedRom) {
  const auto r = run_optimized("simulate_cassie_turn");
  ASSERT_FALSE(r.is_null());
  EXPECT_FALSE(r["fell"].get<bool>());
  EXPECT_GT(r["min_pelvis_height"].get<double>(), 0.6);
  EXPECT_NEAR(r["speed"]["turning_rate"].get<double>(), 0.3, 0.05);
  EXPECT_GT(r["speed"]["forward_velocity"].get<double>(), 0.3);
  EXPECT_EQ(r["planner_failures"].get<long>(), 0);
}

TEST(RomMpcWalking, CassieWalksUpTheSlopeWithAnOptimizedRom) {
  const auto r = run_optimized("simulate_cassie_slope");
  ASSERT_FALSE(r.is_null());
  EXPECT_FALSE(r["fell"].get<bool>());
  EXPECT_GT(r["min_pelvis_height"].get<double>(), 0.6);
  EXPECT_GT(r["speed"]["forward_velocity"].get<double>(), 0.3);
  const auto& f = r["footsteps"];
  ASSERT_GE(f.size(), 10u);
  EXPECT_GT(f.back()["position"][2].get<double>(), f.front()["position"][2].get<double>() + 0.1);
  EXPECT_EQ(r["planner_failures"].get<long>(), 0);
}
