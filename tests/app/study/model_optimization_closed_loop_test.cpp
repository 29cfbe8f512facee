// Model optimization's closed-loop validation (settings.closed_loop_validation), run as a user
// runs it (experiments/model_optimization_cassie_example5_closed_loop_quick.json: Cassie in
// MuJoCo under the general-ROM planner): every validated ROM is the training's iterate with its
// own gait library, its score is computed from its runs as documented, the best one is kept,
// and a resumed run continues the validation history exactly.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "romopt_require.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using romopt::test::CliRun;
using romopt::test::romopt;

fs::path temp_dir() { return romopt::test::temp_dir("romopt_modelopt_closed_loop_test_"); }

json read(const fs::path& f) { return json::parse(std::ifstream(f)); }

std::string quick(int iterations, const std::string& name) {
  json e = read(fs::path(ROMOPT_SOURCE_DIR) / "experiments/model_optimization_cassie_example5_closed_loop_quick.json");
  e["settings"]["iterations"] = iterations;
  // the experiment names the LIP's library relative to the source tree (the controller's
  // options are checked before the validated ROMs replace its "rom")
  json& lib = e["controller"]["options"]["lip_gait_library"];
  lib = (fs::path(ROMOPT_SOURCE_DIR) / lib.get<std::string>()).string();
  const fs::path p = temp_dir() / name;
  std::ofstream(p) << e.dump(2);
  return p.string();
}

/// A validation history without its timings (what a resumed run must reproduce exactly).
json without_timings(json history) {
  for (auto& r : history) {
    r.erase("wall_seconds");
    r.erase("gait_library_seconds");
    for (auto& run : r["runs"]) run.erase("wall_seconds");
  }
  return history;
}

TEST(ModelOptimizationClosedLoop, ValidatesEveryIterateKeepsTheBestAndResumesExactly) {
#ifndef ROMOPT_HAVE_MUJOCO
  ROMOPT_SKIP_MISSING("the MuJoCo simulator plugin");
#endif
  const fs::path full = temp_dir() / "full", part = temp_dir() / "part";
  fs::remove_all(full);
  fs::remove_all(part);
  CliRun r = romopt("run " + quick(2, "two.json") + " --quiet --out " + full.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const json res = read(full / "result.json");
  const json& v = res.at("closed_loop_validation");
  const json& h = v.at("history");
  // every 1 iteration and after the last: the ROMs after 0, 1 and 2 iterations
  ASSERT_EQ(h.size(), 3u) << v.dump();
  const auto theta = [](const json& rom) { return json::array({rom.at("theta_e"), rom.at("theta_d")}); };
  const json final_rom = read(full / "rom.json");
  for (int k = 0; k < 3; ++k) {
    const json& rec = h[k];
    EXPECT_EQ(rec["iteration"], k);
    ASSERT_EQ(rec["runs"].size(), 1u);
    const json& run = rec["runs"][0];
    ASSERT_EQ(run["status"], "ok") << run.dump();  // 0.4 m/s on flat ground: every iterate walks it
    EXPECT_FALSE(run["fell"].get<bool>());
    // per metre: C2's torque cost per second over the measured forward speed
    const double speed = run["speed"]["forward_velocity"].get<double>();
    EXPECT_GT(speed, 0.05);
    EXPECT_NEAR(run["cost"].get<double>(), run["periodic_gait"]["torque_cost_per_second"].get<double>() / speed, 1e-9);
    // the score: the cost over the first validation's (iteration 0, the LIP)
    EXPECT_NEAR(run["score"].get<double>(), run["cost"].get<double>() / v["reference_costs"][0].get<double>(), 1e-12);
    EXPECT_NEAR(rec["score"].get<double>(), run["score"].get<double>(), 1e-12);
    // the validated ROM is the training's iterate, with its own gait library on the grid
    const json rom = read(full / "closed_loop_validation" / rec["rom"].get<std::string>());
    ASSERT_TRUE(rom["metadata"].contains("gait_library"));
    EXPECT_EQ(rom["metadata"]["gait_library"]["gaits"].size(), 2u);
    if (k == 2) {
      EXPECT_EQ(theta(rom), theta(final_rom));
    } else {
      EXPECT_NE(theta(rom), theta(final_rom));
    }
  }
  EXPECT_EQ(h[0]["score"].get<double>(), 1.0);
  // the best: the lowest score, kept as rom_closed_loop_best.json
  int best = 0;
  for (int k = 1; k < 3; ++k)
    if (h[k]["score"].get<double>() < h[best]["score"].get<double>()) best = k;
  EXPECT_EQ(v["best_iteration"], best);
  EXPECT_EQ(read(full / "rom_closed_loop_best.json"), read(full / "closed_loop_validation" / h[best]["rom"].get<std::string>()));
  EXPECT_TRUE(fs::exists(full / "closed_loop_validation.csv"));
  EXPECT_TRUE(fs::exists(full / "closed_loop_validation/it1_task0/viewer.html"));

  // validation does not change training: the same θ without it
  {
    json e = read(quick(2, "two.json"));
    e["settings"].erase("closed_loop_validation");
    const fs::path p = temp_dir() / "plain.json", plain = temp_dir() / "plain";
    std::ofstream(p) << e.dump(2);
    fs::remove_all(plain);
    r = romopt("run " + p.string() + " --quiet --out " + plain.string());
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_EQ(read(plain / "result.json")["theta"], res["theta"]);
    EXPECT_TRUE(read(plain / "result.json")["closed_loop_validation"].is_null());
  }

  // stopped after 1 iteration and resumed to 2: the same history, and nothing validated twice
  r = romopt("run " + quick(1, "one.json") + " --quiet --out " + part.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(read(part / "result.json")["closed_loop_validation"]["history"].size(), 2u);
  r = romopt("run " + quick(2, "two_again.json") + " --quiet --resume " + part.string() + " --out " + (part.string() + "_2"));
  ASSERT_EQ(r.code, 0) << r.out;
  const json resumed = read(part.string() + "_2/result.json")["closed_loop_validation"];
  EXPECT_EQ(without_timings(resumed["history"]), without_timings(h));
  EXPECT_EQ(resumed["best_iteration"], v["best_iteration"]);
  EXPECT_TRUE(fs::exists(fs::path(part.string() + "_2") / "closed_loop_validation/rom_0000.json"));
}

TEST(ModelOptimizationClosedLoop, BadValidationSettingsAreRefusedBeforeAnyWork) {
  const fs::path src = fs::path(ROMOPT_SOURCE_DIR) / "experiments/model_optimization_cassie_example5_closed_loop_quick.json";
  auto refused = [&](json e, const std::string& pointer) {
    if (e.contains("controller")) {
      json& lib = e["controller"]["options"]["lip_gait_library"];
      lib = (fs::path(ROMOPT_SOURCE_DIR) / lib.get<std::string>()).string();
    }
    const fs::path p = temp_dir() / "bad.json", out = temp_dir() / "bad_out";
    std::ofstream(p) << e.dump(2);
    fs::remove_all(out);
    for (const std::string& cmd : {"validate " + p.string(), "run " + p.string() + " --quiet --out " + out.string()}) {
      CliRun r = romopt(cmd);
      EXPECT_EQ(r.code, 2) << cmd << ": " << pointer << ": " << r.out;
      EXPECT_NE(r.out.find(pointer), std::string::npos) << cmd << ": " << r.out;
    }
    EXPECT_FALSE(fs::exists(out / "result.json"));
  };
  json e = read(src);
  e["settings"]["closed_loop_validation"]["every"] = 0;
  refused(e, "/settings/closed_loop_validation/every");
  e = read(src);
  e["settings"]["closed_loop_validation"]["tasks"][0]["stride_length"] = 0.0;  // per metre needs forward walking
  refused(e, "/settings/closed_loop_validation/tasks/0/stride_length");
  e = read(src);
  e.erase("simulator");
  refused(e, "/simulator");
  e = read(src);  // a setting of the validation's simulate runs, refused by their own check
  e["settings"]["closed_loop_validation"]["closed_loop"]["gait_criteria"] = {{"window", "two"}};
  refused(e, "/settings/gait_criteria/window");
  e = read(src);
  e["settings"]["closed_loop_validation"]["gait_library"]["grid"]["stride_length"] = {0.14, 0.0};
  refused(e, "/settings/closed_loop_validation/gait_library/grid/stride_length");
}

}  // namespace
