// The claims a user relies on, asserted on the shipped experiment and model: with the Table I
// Example 5 ROM (models/cassie_example5.json, regularized toward its own gait library) Cassie
// climbs a 0.2 rad slope in MuJoCo faster and with less torque than with the LIP
// (experiments/evaluate_cassie_uphill_speed.json, docs/results.md "Closed loop with the ROM's own
// gaits"). Deterministic: the same build gives the same runs. Also: it walks through a push the LIP
// falls under (experiments/push_recovery_cassie_mujoco.json).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_runner.h"
#include "romopt/plugin/registry.h"
#include "romopt/rom/rom.h"
#include "romopt/trajopt/lip_rom.h"

namespace fs = std::filesystem;

namespace {

/// The highest stride of the sweep up to which every stride was walked (no fall, a periodic gait).
double top_walked_stride(const nlohmann::json& points, const std::string& rom) {
  double top = 0.0;
  for (const auto& p : points) {
    if (p["results"][rom]["status"] != "ok") break;
    top = p["task"]["stride_length"].get<double>();
  }
  return top;
}

}  // namespace

TEST(RomMpcClaims, TheOptimalRomClimbsAPointTwoRadianSlopeFasterAndCheaperThanTheLip) {
  const fs::path out = romopt::test::temp_dir("romopt_rom_mpc_claims_") / "uphill";
  fs::remove_all(out);
  const std::string exp = std::string(ROMOPT_SOURCE_DIR) + "/experiments/evaluate_cassie_uphill_speed.json";
  // from the source tree: the experiment names the model relative to it
  const auto r = romopt::test::shell("cd " + std::string(ROMOPT_SOURCE_DIR) + " && " + ROMOPT_CLI + " run " + exp +
                                     " --out " + out.string() + " --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto res = nlohmann::json::parse(std::ifstream(out / "result.json"));
  const auto& c2 = res["evaluations"]["closed_loop"];
  const std::string rom = "models/cassie_example5.json";
  const auto& s = c2["summary"][rom];
  // where both walk, the ROM pays less torque; it walks every task the LIP walks, and more
  EXPECT_GE(s["both_succeed"].get<int>(), 4) << s.dump();
  EXPECT_EQ(s["lost"].get<int>(), 0) << s.dump();
  EXPECT_GE(s["gained"].get<int>(), 1) << s.dump();
  EXPECT_LT(s["mean_ratio"].get<double>(), 0.98) << s.dump();
  // the top speed walked: higher than the LIP's (measured 1.14 times; the paper: 1.54)
  const double lip_top = top_walked_stride(c2["points"], "lip"), rom_top = top_walked_stride(c2["points"], rom);
  EXPECT_GT(lip_top, 0.0);
  EXPECT_GT(rom_top, lip_top + 0.01) << "LIP " << lip_top << " m, ROM " << rom_top << " m per 0.35 s stride";
  // the ROM's runs regularize toward its own gaits, the LIP's toward the command
  for (const auto& p : c2["points"]) {
    const auto rr = nlohmann::json::parse(std::ifstream(out / p["results"][rom]["dir"].get<std::string>() / "result.json"));
    EXPECT_EQ(rr["controller_statistics"]["regularization"], "gait");
    const auto lr = nlohmann::json::parse(std::ifstream(out / p["results"]["lip"]["dir"].get<std::string>() / "result.json"));
    EXPECT_EQ(lr["controller_statistics"]["regularization"], "command");
    break;
  }
}

namespace {

/// Runs `exp` from the source folder (its relative paths as a user's) into a fresh folder named
/// `name`, expecting exit code `code`; its result.json.
nlohmann::json run_file(const std::string& exp, const std::string& name, int code) {
  const fs::path out = romopt::test::temp_dir("romopt_rom_mpc_claims_") / name;
  fs::remove_all(out);
  const auto r = romopt::test::shell("cd " + std::string(ROMOPT_SOURCE_DIR) + " && " + ROMOPT_CLI + " run " + exp +
                                     " --out " + out.string() + " --quiet");
  EXPECT_EQ(r.code, code) << r.out;
  return nlohmann::json::parse(std::ifstream(out / "result.json"));
}

/// `falls`: the run is expected to fall, which `simulate` reports with exit code 1.
nlohmann::json run_simulate(const std::string& name, bool falls = false) {
  return run_file(std::string(ROMOPT_SOURCE_DIR) + "/experiments/" + name + ".json", name, falls ? 1 : 0);
}

/// The shipped experiment `name` with `edit` applied (and no plot), run as run_file does.
nlohmann::json run_edited(const std::string& name, const std::function<void(nlohmann::json&)>& edit) {
  nlohmann::json e = nlohmann::json::parse(std::ifstream(std::string(ROMOPT_SOURCE_DIR) + "/experiments/" + name + ".json"));
  edit(e);
  e["settings"]["plot"] = false;
  const fs::path exp = romopt::test::temp_dir("romopt_rom_mpc_claims_") / (name + "_edited.json");
  std::ofstream(exp) << e.dump(1);
  return run_file(exp.string(), name + "_edited", 0);
}

}  // namespace

// A trained embedding walks: the Example 1 ROM (y = Θe φe(q) over the CoM, the base height and
// every joint) under the general-ROM planner, the OSC tracking its own y, 10 s in MuJoCo at a
// commanded 0.5 m/s (measured 0.304 m/s; the CoM planner refuses this ROM).
TEST(RomMpcClaims, ATrainedEmbeddingWalksUnderTheGeneralPlanner) {
  const auto res = run_simulate("simulate_cassie_walk_example1_hybrid_mujoco");
  EXPECT_FALSE(res["fell"].get<bool>());
  EXPECT_NEAR(res["duration_simulated"].get<double>(), 10.0, 1e-6);
  EXPECT_EQ(res["controller_statistics"]["planner_type"], "hybrid");
  EXPECT_GT(res["speed"]["forward_velocity"].get<double>(), 0.3) << res["speed"].dump();
  EXPECT_LT(std::abs(res["speed"]["lateral_velocity"].get<double>()), 0.05) << res["speed"].dump();
}

// The Example 5 ROM under the general planner: 10 s at 0.5 m/s in MuJoCo (measured 0.456 m/s,
// steps 0.25 m apart as its gaits'), no planner failure.
TEST(RomMpcClaims, TheOptimalRomWalksUnderTheGeneralPlanner) {
  const auto res = run_simulate("simulate_cassie_walk_hybrid_mujoco");
  EXPECT_FALSE(res["fell"].get<bool>());
  EXPECT_EQ(res["planner_failures"].get<int>(), 0);
  EXPECT_GT(res["speed"]["forward_velocity"].get<double>(), 0.42) << res["speed"].dump();
  EXPECT_LT(std::abs(res["speed"]["lateral_velocity"].get<double>()), 0.05) << res["speed"].dump();
}

// A closed-loop claim the LIP fails: commanded 2.6 m/s up a 0.2 rad slope in MuJoCo under the
// general planner (the fastest task of experiments/evaluate_cassie_uphill_speed_hybrid.json), the
// Example 5 ROM keeps walking for 8 s (measured 1.91 m/s) and the LIP, under the same controller
// and planner with its own gaits, falls (measured at 5.4 s). The same assertion on both.
TEST(RomMpcClaims, TheOptimalRomClimbsAtTwoPointSixMetresPerSecondWhereTheLipFalls) {
  const auto rom = run_simulate("simulate_cassie_uphill_fast_hybrid_mujoco");
  const auto lip = run_simulate("simulate_cassie_uphill_fast_hybrid_lip_mujoco", true);
  auto climbs = [](const nlohmann::json& r) {
    return !r["fell"].get<bool>() && std::abs(r["duration_simulated"].get<double>() - 8.0) < 1e-6 &&
           r["speed"]["forward_velocity"].get<double>() > 1.5;
  };
  EXPECT_TRUE(climbs(rom)) << "ROM: fell " << rom["fell"] << ", speed " << rom["speed"].dump();
  EXPECT_FALSE(climbs(lip)) << "LIP: fell " << lip["fell"] << ", speed " << lip["speed"].dump();
  EXPECT_EQ(rom["controller_statistics"]["planner_type"], "hybrid");
  EXPECT_EQ(lip["controller_statistics"]["planner_type"], "hybrid");
}

// Speed feedback makes the general planner walk the commanded speed: the Example 5 ROM commanded
// 1.0 m/s on flat ground in MuJoCo walks 0.88 m/s without it (the touchdowns lose more forward
// velocity than the planner's impact map predicts, docs/control.md) and within 3 % of the
// command with rom_mpc's speed_feedback 0.3 (measured 1.011 m/s), steps lengthened to match.
TEST(RomMpcClaims, SpeedFeedbackMakesTheGeneralPlannerWalkTheCommandedSpeed) {
  const auto plain = run_simulate("simulate_cassie_walk_fast_hybrid_mujoco");
  const auto fed = run_simulate("simulate_cassie_walk_fast_hybrid_speed_feedback_mujoco");
  for (const auto* r : {&plain, &fed}) {
    EXPECT_FALSE((*r)["fell"].get<bool>());
    EXPECT_GE((*r)["speed"]["window_s"].get<double>(), 3.9);
  }
  const double v0 = plain["speed"]["forward_velocity"].get<double>(), v1 = fed["speed"]["forward_velocity"].get<double>();
  EXPECT_NEAR(v1, 1.0, 0.03) << fed["speed"].dump();
  EXPECT_GT(std::abs(v0 - 1.0), 3 * std::abs(v1 - 1.0)) << "without feedback " << v0 << ", with " << v1;
  EXPECT_GT(fed["controller_statistics"]["speed_scale"].get<double>(), 1.05);
  EXPECT_EQ(plain["controller_statistics"]["speed_scale"].get<double>(), 1.0);
}

namespace {

// With the measured state as the plan's fixed first knot (the paper's x₀) the general planner
// stops at its iteration limit once a stride, 10 ms after the old stance foot's contact is
// released (blend_time 0.03 s: the measured state jolts there), on the Example 5 ROM at 1.5 m/s
// in MuJoCo; with the first ROM velocity a target of weight 10 no plan fails, and the walk still
// holds the command.
TEST(RomMpcClaims, ASoftFirstVelocityRemovesThePlannerFailuresAtTheContactRelease) {
  const auto hard = run_simulate("simulate_cassie_walk_1_5_hybrid_mujoco");
  const auto soft = run_simulate("simulate_cassie_walk_1_5_hybrid_soft_start_mujoco");
  for (const auto* r : {&hard, &soft}) EXPECT_FALSE((*r)["fell"].get<bool>());
  const auto& log = hard["controller_statistics"]["planner_failure_log"];
  EXPECT_GE(hard["planner_failures"].get<long>(), 8);
  int at_release = 0;
  for (const auto& f : log) at_release += std::abs(f["time_in_stride"].get<double>() - 0.04) < 1e-6;
  EXPECT_GE(at_release, static_cast<int>(log.size()) - 2) << log.dump();
  // planner_failure_kinds counts every failure once, by status and the planner's worst_violation:
  // iteration limits, with a named constraint kind or variable bound
  long counted = 0;
  for (const auto& [kind, n] : hard["controller_statistics"]["planner_failure_kinds"].items()) {
    counted += n.get<long>();
    EXPECT_EQ(kind.rfind("iteration_limit: ", 0), 0u) << kind;
    EXPECT_GT(kind.size(), std::string("iteration_limit: ").size()) << kind;
  }
  EXPECT_EQ(counted, hard["planner_failures"].get<long>());
  EXPECT_EQ(soft["planner_failures"].get<long>(), 0) << soft["controller_statistics"]["planner_failure_log"].dump();
  EXPECT_NEAR(soft["speed"]["forward_velocity"].get<double>(), 1.5, 0.075) << soft["speed"].dump();
  EXPECT_LE(soft["controller_statistics"]["planner_iterations"]["p99"].get<int>(), 60);
}

// Under the track's settings (experiments/track_cassie_hybrid_mujoco_soft_start.json) a plan
// warm-started from the last one can end at the 300-iteration limit without a feasible point,
// 0.04 s into a stride: on the MuJoCo track with the Example 5 ROM at speed scale 1.5 that happens
// at 20.04 s with the retry off. With the experiment's retry "cold" the same solve is done once
// more from the gait's own point, which plans it: no failure in those 20.5 s. The runs are equal
// up to that solve, so the difference is the retry's.
nlohmann::json run_track_to(double duration, const std::string& retry, const std::string& name) {
  const fs::path dir = romopt::test::temp_dir("romopt_rom_mpc_claims_") / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto e = nlohmann::json::parse(
      std::ifstream(std::string(ROMOPT_SOURCE_DIR) + "/experiments/track_cassie_hybrid_mujoco_soft_start.json"));
  EXPECT_EQ(e["controller"]["options"]["hybrid_planner"]["retry"], "cold");  // the track's settings
  e["controller"]["options"]["hybrid_planner"]["retry"] = retry;
  e["settings"]["duration"] = duration;
  e["settings"]["roms"] = {{{"name", "optimal"}, {"rom", "models/cassie_example5.json"}, {"speed_scale", 1.5}}};
  const fs::path exp = dir / "experiment.json";
  std::ofstream(exp) << e.dump(1);
  const auto r = romopt::test::shell("cd " + std::string(ROMOPT_SOURCE_DIR) + " && " + ROMOPT_CLI + " run " +
                                     exp.string() + " --out " + (dir / "out").string() + " --quiet");
  EXPECT_EQ(r.code, 1) << r.out;  // the course is not finished in 20.5 s: a run that stops short
  return nlohmann::json::parse(std::ifstream(dir / "out" / "optimal" / "result.json"));
}

TEST(RomMpcClaims, AColdRetryPlansTheTracksWarmStartFailure) {
  const auto off = run_track_to(20.5, "none", "track_retry_none");
  const auto cold = run_track_to(20.5, "cold", "track_retry_cold");
  for (const auto* r : {&off, &cold}) {
    EXPECT_FALSE((*r)["fell"].get<bool>());
    EXPECT_NEAR((*r)["duration_simulated"].get<double>(), 20.5, 1e-3);
  }
  const auto& log = off["controller_statistics"]["planner_failure_log"];
  ASSERT_GE(off["planner_failures"].get<long>(), 1) << log.dump();
  EXPECT_NEAR(log[0]["time_in_stride"].get<double>(), 0.04, 1e-6) << log.dump();
  EXPECT_EQ(off["controller_statistics"]["planner_cold_retries_succeeded"].get<long>(), 0);
  EXPECT_EQ(cold["planner_failures"].get<long>(), 0) << cold["controller_statistics"]["planner_failure_log"].dump();
  EXPECT_GE(cold["controller_statistics"]["planner_cold_retries_succeeded"].get<long>(), 1);
}

}  // namespace

// The claims above with the Example 5 ROM are about a trained ROM, not the LIP in disguise: along
// every gait of its own library (the ROM states the walking controller regularizes toward), its
// dynamics ÿ = Θd φd(y, ẏ) differs from the LIP's at the same (y, ẏ) by more than kFar of the
// LIP's ÿ on average, and its θ from the LIP's of the same bases (order 4, dynamics_only) by more
// than kFar of the LIP's θ. It fails if models/cassie_example5.json is replaced by a ROM that
// training barely moved from the LIP (a quick optimization's, or the LIP saved as a ROM file),
// which these closed-loop claims would then not be testing. (The Example 1 ROM of
// ATrainedEmbeddingWalksUnderTheGeneralPlanner is not held to this: by this measure it is close
// to the LIP, its θ and its dynamics along its gaits within 1 % of the LIP's; that test is about
// walking with a trained embedding at all.)
TEST(RomMpcClaims, TheExample5RomOfTheClaimsIsFarFromTheLip) {
  constexpr double kFar = 0.05;
  auto robot = romopt::plugin::Registry::global().create<romopt::robot::Robot>("cassie");
  const std::string path = std::string(ROMOPT_SOURCE_DIR) + "/models/cassie_example5.json";
  const romopt::rom::Rom rom = romopt::rom::Rom::load(path);
  const romopt::rom::Rom lip = romopt::trajopt::lip_rom(*robot, {4, 4, romopt::rom::Trainable::kDynamicsOnly});
  ASSERT_EQ(rom.trainable(), lip.trainable());
  ASSERT_EQ(rom.n_theta(), lip.n_theta());
  const double theta_distance = (rom.theta() - lip.theta()).norm() / lip.theta().norm();
  EXPECT_GT(theta_distance, kFar);
  const auto gaits = nlohmann::json::parse(std::ifstream(path))["metadata"]["gait_library"]["gaits"];
  ASSERT_GE(gaits.size(), 1u);
  double sum = 0;
  int n = 0;
  const Eigen::VectorXd no_tau(0);
  for (const auto& g : gaits)
    for (std::size_t k = 0; k < g["rom"]["y"].size(); ++k) {
      const auto y = g["rom"]["y"][k].get<std::vector<double>>(), yd = g["rom"]["ydot"][k].get<std::vector<double>>();
      const Eigen::Map<const Eigen::VectorXd> yv(y.data(), 3), ydv(yd.data(), 3);
      const Eigen::VectorXd a = rom.ydd(yv, ydv, no_tau), b = lip.ydd(yv, ydv, no_tau);
      sum += (a - b).norm() / b.norm();
      ++n;
    }
  EXPECT_GT(sum / n, kFar) << "over " << n << " knots; theta " << theta_distance;
}

// The optimal ROM walks through a harder push: in experiments/push_recovery_cassie_mujoco.json
// (0.5 m/s, the track's settings, MuJoCo) an 11 N·s push on the pelvis toward the swing leg at
// mid-stance, which the LIP falls under (it survives 10), and the Example 5 ROM walks on (it
// survives 12; docs/results.md, "Push recovery").
TEST(RomMpcClaims, TheOptimalRomWalksThroughAPushTheLipFallsUnder) {
  const auto res = run_edited("push_recovery_cassie_mujoco", [](nlohmann::json& e) { e["settings"]["impulses"] = {11}; });
  ASSERT_EQ(res["runs"].size(), 2u);
  for (const auto& run : res["runs"]) {
    EXPECT_NEAR(run["push"]["impulse_world"][1].get<double>(), 11.0, 0.02) << run["name"];  // to the left, heading ≈ +x
    EXPECT_FALSE(run["push"]["start"].is_null()) << run["name"];
  }
  EXPECT_EQ(res["runs"][0]["name"], "LIP");
  EXPECT_FALSE(res["runs"][0]["survived"].get<bool>()) << res["runs"][0].dump();
  EXPECT_EQ(res["runs"][1]["name"], "optimal");
  EXPECT_TRUE(res["runs"][1]["survived"].get<bool>()) << res["runs"][1].dump();
}

// The state estimator on a recorded walk: the Example 5 ROM walks 12 s of
// experiments/simulate_cassie_walk_proxy_sensors_hybrid_mujoco.json (the proxy with its springs
// fixed, sensors with noise, the base state from the estimator) and the estimate stays near the
// truth (measured: base velocity RMS 0.015 / 0.011 / 0.007 m/s, height RMS 0.3 mm, 1.4 cm of
// horizontal drift at most).
TEST(RomMpcClaims, TheEstimatorTracksTheTruthOnAWalk) {
  const auto res = run_edited("simulate_cassie_walk_proxy_sensors_hybrid_mujoco", [](nlohmann::json& e) {
    e["settings"]["duration"] = 12.0;
    EXPECT_TRUE(e["settings"]["proxy"].contains("estimator"));
  });
  EXPECT_FALSE(res["fell"].get<bool>());
  EXPECT_GT(res["speed"]["forward_velocity"].get<double>(), 0.45);
  const auto& err = res["proxy"]["estimator_errors"];
  ASSERT_TRUE(err.is_object()) << res["proxy"].dump();
  EXPECT_GT(err["ticks"].get<long>(), 10000);
  for (int k = 0; k < 3; ++k) EXPECT_LT(err["base_velocity_rms"][k].get<double>(), 0.04) << k;
  EXPECT_LT(err["height_rms"].get<double>(), 0.003);
  EXPECT_LT(err["horizontal_position_max"].get<double>(), 0.05);
}
