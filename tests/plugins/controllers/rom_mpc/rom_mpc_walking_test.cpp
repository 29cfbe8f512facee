// Cassie walks in Bullet with the LIP under `rom_mpc` (issue 7's closed-loop criteria), through
// the `simulate` study as a user runs it: the three experiments of experiments/ (10 s each).
//  * flat, 0.5 m/s: mean speed over the last 4 s within 0.1 m/s of the command, pelvis never
//    below 0.6 m, a periodic gait found (Table III criteria), no planner or QP failure;
//  * turning at 0.3 rad/s: the measured turning rate within 0.05 rad/s of the command;
//  * up a 0.1 rad slope: no fall, moving forward at > 0.3 m/s.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../../../core/study/cli_runner.h"

namespace fs = std::filesystem;

namespace {

nlohmann::json run(const std::string& experiment) {
  const fs::path out = romopt::test::temp_dir("romopt_rom_mpc_walk_") / experiment;
  fs::remove_all(out);
  const std::string exp = std::string(ROMOPT_SOURCE_DIR) + "/experiments/" + experiment + ".json";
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
}

TEST(RomMpcWalking, CassieTurnsAtTheCommandedRate) {
  const auto r = run("simulate_cassie_turn");
  EXPECT_FALSE(r["fell"].get<bool>());
  EXPECT_GT(r["min_pelvis_height"].get<double>(), 0.6);
  EXPECT_NEAR(r["speed"]["turning_rate"].get<double>(), 0.3, 0.05);
  EXPECT_GT(r["speed"]["forward_velocity"].get<double>(), 0.3);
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
