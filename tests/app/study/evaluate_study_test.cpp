// The `evaluate` study as a user runs it (experiments/evaluate_five_link_quick.json): a 2 × 2
// C1 grid of the five-link walker, LIP (R2) against the ROM of two quick model-optimization
// iterations (R3). The result's numbers are consistent (ratio = cost_R3 / cost_R2 exactly, the
// gained / lost flags follow the statuses, the summary's largest reduction is the smallest ratio
// and its task, the CSV has a row per task and ROM); a run killed (SIGKILL) after its first
// checkpoint and resumed gives the same result as an uninterrupted one; bad settings are named.
// With Bullet: one C2 point on Cassie (LIP against the LIP saved as a ROM file).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "cli_runner.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using romopt::test::CliRun;
CliRun cli(const std::string& args) { return romopt::test::romopt(args); }

fs::path temp_dir() { return romopt::test::temp_dir("romopt_evaluate_test_"); }
json read(const fs::path& p) { return json::parse(std::ifstream(p)); }
json source(const std::string& rel) { return read(fs::path(ROMOPT_SOURCE_DIR) / rel); }

std::string write(const json& e, const std::string& name) {
  const fs::path p = temp_dir() / name;
  std::ofstream(p) << e.dump(2);
  return p.string();
}

/// A ROM file from `iterations` iterations of a model-optimization experiment.
std::string trained_rom(const std::string& experiment, int iterations, const std::string& name) {
  json e = source(experiment);
  e["settings"]["iterations"] = iterations;
  e["settings"]["plot"] = false;
  // no gait library: the ROM's walking runs are regularized as the LIP's (by the command)
  e["settings"].erase("gait_library");
  const fs::path out = temp_dir() / name;
  fs::remove_all(out);
  const CliRun r = cli("run " + write(e, name + ".json") + " --quiet --out " + out.string());
  EXPECT_EQ(r.code, 0) << r.out;
  return (out / "rom.json").string();
}

/// The result without what depends on the machine (times).
json strip_times(json j) {
  if (j.is_object()) {
    json o = json::object();
    for (auto it = j.begin(); it != j.end(); ++it)
      if (it.key() != "solve_seconds" && it.key() != "wall_seconds") o[it.key()] = strip_times(it.value());
    return o;
  }
  if (j.is_array())
    for (auto& x : j) x = strip_times(x);
  return j;
}

/// ratio = cost_R3 / cost_R2, gained / lost follow the statuses, the summary matches the points.
void check_consistent(const json& ev, const std::string& r3, int points) {
  ASSERT_EQ(ev["points"].size(), static_cast<size_t>(points));
  double min_ratio = 1e300;
  json min_task;
  int both = 0, gained = 0, lost = 0, neither = 0;
  for (const auto& p : ev["points"]) {
    const json& a = p["results"]["lip"];
    const json& b = p["results"][r3];
    const bool ok2 = a["status"] == "ok", ok3 = b["status"] == "ok";
    for (const json* e : {&a, &b}) {
      if ((*e)["status"] == "ok") {
        EXPECT_TRUE((*e)["cost"].is_number());
        EXPECT_GT((*e)["cost"].get<double>(), 0.0);
      } else {
        EXPECT_TRUE((*e)["cost"].is_null());
        EXPECT_FALSE((*e)["reason"].get<std::string>().empty());
      }
    }
    EXPECT_EQ(p["gained"][r3].get<bool>(), ok3 && !ok2);
    EXPECT_EQ(p["lost"][r3].get<bool>(), ok2 && !ok3);
    if (ok2 && ok3) {
      ++both;
      const double r = b["cost"].get<double>() / a["cost"].get<double>();
      EXPECT_EQ(p["ratio"][r3].get<double>(), r);
      if (r < min_ratio) {
        min_ratio = r;
        min_task = p["task"];
      }
    } else {
      EXPECT_TRUE(p["ratio"][r3].is_null());
      (ok3 ? gained : ok2 ? lost : neither)++;
    }
  }
  const json& s = ev["summary"][r3];
  EXPECT_EQ(s["both_succeed"], both);
  EXPECT_EQ(s["gained"], gained);
  EXPECT_EQ(s["lost"], lost);
  EXPECT_EQ(s["neither"], neither);
  if (both > 0) {
    EXPECT_EQ(s["min_ratio"].get<double>(), min_ratio);
    EXPECT_DOUBLE_EQ(s["max_reduction"].get<double>(), 1.0 - min_ratio);
    EXPECT_EQ(s["max_reduction_at"]["task"], min_task);
  }
}

}  // namespace

TEST(EvaluateStudy, QuickGridIsConsistentAndResumesAfterAKill) {
  const std::string rom = trained_rom("experiments/model_optimization_five_link_quick.json", 2, "rom_five_link");
  json e = source("experiments/evaluate_five_link_quick.json");
  e["settings"]["rom"] = {"lip", rom};
  const std::string exp = write(e, "quick.json");
  const fs::path ref = temp_dir() / "ref", out = temp_dir() / "killed";
  fs::remove_all(ref);
  fs::remove_all(out);

  CliRun r = cli("run " + exp + " --quiet --out " + ref.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const json a = read(ref / "result.json");
  EXPECT_EQ(a["schema"], "romopt.evaluate/1");
  EXPECT_EQ(a["grid"]["x"]["parameter"], "stride_length");
  EXPECT_EQ(a["grid"]["y"]["values"], json({-0.02, 0.02}));
  ASSERT_TRUE(a["evaluations"].contains("trajopt"));
  EXPECT_FALSE(a["evaluations"].contains("closed_loop"));
  check_consistent(a["evaluations"]["trajopt"], rom, 4);
  EXPECT_EQ(a["evaluations"]["trajopt"]["summary"][rom]["both_succeed"], 4);  // easy tasks: all solve
  // warm starts: column 1 of each row starts from column 0's solution
  for (const auto& p : a["evaluations"]["trajopt"]["points"])
    for (const auto& [name, res] : p["results"].items()) {
      EXPECT_GE(res["iterations"].get<int>(), 1);
      EXPECT_EQ(res["start"], p["i"] == 0 ? "nominal gait" : "column 0 of this row") << name;
    }
  {  // CSV: header and a row per task and ROM
    std::ifstream csv(ref / "trajopt.csv");
    std::string line;
    std::getline(csv, line);
    EXPECT_EQ(line.rfind("i,j,stride_length,ground_incline,rom,setting,status,cost", 0), 0u) << line;
    int rows = 0;
    while (std::getline(csv, line)) ++rows;
    EXPECT_EQ(rows, 8);
  }
  EXPECT_FALSE(fs::exists(ref.string() + ".checkpoint"));

  // killed after its first checkpoint (the whole process group: the executor's workers too)
  const std::string live = fs::absolute(out).string() + ".checkpoint/checkpoint.json";
  fs::remove_all(fs::absolute(out).string() + ".checkpoint");
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    setpgid(0, 0);
    execl(ROMOPT_CLI, ROMOPT_CLI, "run", exp.c_str(), "--quiet", "--out", out.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  bool seen = false;
  for (int i = 0; i < 3000 && !seen; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    seen = fs::exists(live);
  }
  kill(-pid, SIGKILL);
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(seen) << "no checkpoint appeared";
  EXPECT_FALSE(fs::exists(out / "result.json"));
  const size_t done = read(live)["done"].size();
  EXPECT_GE(done, 1u);
  EXPECT_LT(done, 8u);  // killed before the end
  for (const auto& d : fs::directory_iterator(temp_dir()))
    if (d.path().filename().string().rfind("killed.partial-", 0) == 0) fs::remove_all(d.path());
  r = cli("run " + exp + " --quiet --resume " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const json b = read(out / "result.json");
  EXPECT_EQ(strip_times(b["evaluations"]), strip_times(a["evaluations"]));
  EXPECT_FALSE(fs::exists(fs::absolute(out).string() + ".checkpoint"));
}

// Model optimization lowers the cost: the shipped quick five-link experiment's 4 iterations from
// the LIP (the same iterations as `romopt run` of it), then the LIP (R2) and the trained ROM (R3)
// solved on the same 2 x 2 grid of tasks inside the training box. R3/R2 is the ratio of the two
// normalized costs (J / J_R1) of each task, so the mean of the grid's ratios is the mean
// normalized cost's change over these tasks. It fails if training does not move θ downhill (a
// wrong sign or scale of the envelope gradient, a step rule that does not step, a rom.json that
// is not the trained θ: the LIP against itself gives exactly 1), or if the reduction is less than
// kMargin of the LIP's normalized cost.
TEST(EvaluateStudy, AShortModelOptimizationLowersTheMeanNormalizedCost) {
  constexpr double kMargin = 0.08;
  const json quick = source("experiments/model_optimization_five_link_quick.json");
  ASSERT_EQ(quick["settings"]["iterations"], 4);
  const std::string rom = trained_rom("experiments/model_optimization_five_link_quick.json", 4, "rom_lowers");
  json e = source("experiments/evaluate_five_link_quick.json");
  // inside the training box (stride 0.2425-0.2575 m, incline ±0.025 rad, duration 0.4 s its centre)
  e["settings"]["grid"] = {{"x", {{"parameter", "stride_length"}, {"values", {0.245, 0.255}}}},
                           {"y", {{"parameter", "ground_incline"}, {"values", {-0.02, 0.02}}}}};
  e["settings"]["rom"] = {"lip", rom};
  const fs::path out = temp_dir() / "lowers";
  fs::remove_all(out);
  const CliRun r = cli("run " + write(e, "lowers.json") + " --quiet --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const json ev = read(out / "result.json")["evaluations"]["trajopt"];
  check_consistent(ev, rom, 4);
  const json& s = ev["summary"][rom];
  ASSERT_EQ(s["both_succeed"], 4) << s.dump();
  EXPECT_LT(s["mean_ratio"].get<double>(), 1.0 - kMargin) << s.dump();
  for (const auto& p : ev["points"]) EXPECT_LT(p["ratio"][rom].get<double>(), 1.0) << p["task"].dump();
}

TEST(EvaluateStudy, BadSettingsAreNamed) {
  json e = source("experiments/evaluate_five_link_quick.json");
  e["settings"]["grid"]["x"]["parameter"] = "speed";
  CliRun r = cli("run " + write(e, "bad1.json") + " --quiet --out " + (temp_dir() / "bad1").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("/settings/grid/x/parameter"), std::string::npos) << r.out;

  e = source("experiments/evaluate_five_link_quick.json");
  e["settings"]["grid"]["y"] = {{"parameter", "duration"}, {"range", {0.3, 0.4}}};
  r = cli("run " + write(e, "bad2.json") + " --quiet --out " + (temp_dir() / "bad2").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("/settings/grid/y/points"), std::string::npos) << r.out;

  e = source("experiments/evaluate_five_link_quick.json");
  e["settings"]["rom"] = {"none"};
  r = cli("run " + write(e, "bad3.json") + " --quiet --out " + (temp_dir() / "bad3").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("/settings/rom"), std::string::npos) << r.out;

  e = source("experiments/evaluate_five_link_quick.json");
  e["settings"]["evaluations"] = {"closed_loop"};  // needs a simulator and a controller
  r = cli("run " + write(e, "bad4.json") + " --quiet --out " + (temp_dir() / "bad4").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("/simulator"), std::string::npos) << r.out;
}

#ifdef ROMOPT_HAVE_BULLET
TEST(EvaluateStudy, TheClosedLoopProxyAndPushesReachEachRunAndAreCheckedThere) {
  json e = source("experiments/evaluate_cassie_turning.json");
  e["settings"]["rom"] = {"lip", std::string(ROMOPT_SOURCE_DIR) + "/models/cassie_example5.json"};
  e["settings"]["evaluations"] = {"closed_loop"};
  e["settings"]["closed_loop"] = {{"proxy", {{"motor_limits", true}, {"actuation_delay", 0.002}}},
                                  {"pushes", {{{"t", 5.0}, {"duration", 0.1}, {"impulse", {0, 5, 0}}}}}};
  CliRun r = cli("validate " + write(e, "proxy_ok.json"));
  EXPECT_EQ(r.code, 0) << r.out;
  e["settings"]["closed_loop"]["proxy"]["actuation_delay"] = 0.0012;  // not a whole number of steps
  for (const std::string verb : {"validate ", "run "}) {
    r = cli(verb + write(e, "proxy_bad.json") + (verb == "run " ? " --quiet --out " + (temp_dir() / "proxy_bad").string() : ""));
    EXPECT_EQ(r.code, 2) << verb << r.out;
    EXPECT_NE(r.out.find("/settings/proxy/actuation_delay"), std::string::npos) << r.out;
  }
  e["settings"]["closed_loop"]["proxy"]["actuation_delay"] = 0.002;
  e["settings"]["closed_loop"]["pushes"][0]["body"] = "head";
  r = cli("validate " + write(e, "push_bad.json"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("/settings/pushes/0/body"), std::string::npos) << r.out;
}

TEST(EvaluateStudy, OneClosedLoopPoint) {
  // R3 = the Example 5 LIP (order-4 bases) saved as a ROM file (0 iterations): the same model
  // as R2, so the ratio is 1
  const std::string rom = trained_rom("experiments/model_optimization_cassie_example5_quick.json", 0, "rom_lip4");
  json e = source("experiments/evaluate_cassie_turning.json");
  e.erase("solver");
  e["settings"]["grid"] = {{"x", {{"parameter", "stride_length"}, {"values", {0.14}}}},
                           {"y", {{"parameter", "turning_rate"}, {"values", {0.0}}}}};
  e["settings"]["rom"] = {"lip", rom};
  e["settings"]["evaluations"] = {"closed_loop"};
  // short: 4 s, the command from 1 s; loose periodic-gait criteria over 2 footsteps; every run
  // from the same seeded perturbed start (passed to simulate)
  e["settings"]["closed_loop"] = {{"duration", 4.0}, {"command_start", 1.0},
                                  {"gait_criteria", {{"window", 2}, {"stride_length", 0.1}, {"side_step", 0.1},
                                                     {"pelvis_height", 0.1}, {"pelvis_yaw", 0.5}}},
                                  {"initial_perturbation", {{"base_velocity", 0.01}, {"seed", 2}}}};
  const fs::path out = temp_dir() / "c2";
  fs::remove_all(out);
  CliRun r = cli("run " + write(e, "c2.json") + " --quiet --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const json a = read(out / "result.json");
  const json& ev = a["evaluations"]["closed_loop"];
  check_consistent(ev, rom, 1);
  const json& p = ev["points"][0];
  for (const auto& [name, res] : p["results"].items()) {
    ASSERT_TRUE(res.contains("dir")) << name;
    const json sim = read(out / res["dir"].get<std::string>() / "result.json");  // the kept simulate run
    EXPECT_EQ(sim["schema"], "romopt.simulate/1");
    EXPECT_EQ(sim["initial_perturbation"]["seed"], 2) << sim["initial_perturbation"].dump();
    EXPECT_DOUBLE_EQ(sim["commands"].back()["requested"]["forward_velocity"].get<double>(), 0.14 / 0.35);
    // walks at the task's pelvis height (0.8 m in evaluate_cassie_turning.json), not the controller's default
    for (const auto& c : sim["commands"]) EXPECT_DOUBLE_EQ(c["requested"]["pelvis_height"].get<double>(), 0.8);
    EXPECT_DOUBLE_EQ(sim["commands"].back()["applied"]["pelvis_height"].get<double>(), 0.8);
    EXPECT_EQ(res["fell"], sim["fell"]);
    EXPECT_EQ(res["rom_prediction_error"], sim["controller_statistics"]["rom_prediction_error"]);
    EXPECT_GT(res["rom_prediction_error"]["samples"].get<int>(), 100);
    if (res["status"] == "ok") {
      EXPECT_EQ(res["cost"], sim["periodic_gait"]["torque_cost_per_second"]);
      // per metre at the speed the run measured
      EXPECT_DOUBLE_EQ(res["cost_per_metre"].get<double>(),
                       res["cost"].get<double>() / sim["speed"]["forward_velocity"].get<double>());
    }
  }
  // the same model, deterministic simulation from the same start: the same periodic gait
  // (measured: ratio exactly 1)
  ASSERT_EQ(p["results"]["lip"]["status"], "ok") << p["results"]["lip"].dump();
  ASSERT_EQ(p["results"][rom]["status"], "ok") << p["results"][rom].dump();
  EXPECT_NEAR(p["ratio"][rom].get<double>(), 1.0, 1e-6);
  // per metre = per second over the speed ratio, in the point and in the summary
  EXPECT_NEAR(p["ratio_per_metre"][rom].get<double>(), p["ratio"][rom].get<double>() / p["speed_ratio"][rom].get<double>(), 1e-12);
  EXPECT_EQ(ev["summary"][rom]["mean_ratio_per_metre"], p["ratio_per_metre"][rom]);
  EXPECT_EQ(ev["summary"][rom]["mean_speed_ratio"], p["speed_ratio"][rom]);
}
#endif

namespace {
const std::string kShippedExample5 = std::string(ROMOPT_SOURCE_DIR) + "/models/cassie_example5.json";
const std::string kShippedExample1 = std::string(ROMOPT_SOURCE_DIR) + "/models/cassie_example1.json";

// C1 (trajectory optimization only) of the LIP against a shipped ROM: `experiment`'s settings
// (its LIP, knots, weights) with the grid `strides` × `y` at `values`; the points, each with both
// solves ok.
json shipped_rom_points(const std::string& experiment, const std::string& rom, const std::vector<double>& strides,
                        const std::string& y, const std::vector<double>& values, const std::string& name) {
  json e = source(experiment);
  e["settings"]["grid"] = {{"x", {{"parameter", "stride_length"}, {"values", strides}}},
                           {"y", {{"parameter", y}, {"values", values}}}};
  e["settings"]["rom"] = {"lip", rom};
  e["settings"]["evaluations"] = {"trajopt"};
  e["settings"]["plot"] = false;
  const fs::path out = temp_dir() / name;
  fs::remove_all(out);
  const CliRun r = cli("run " + write(e, name + ".json") + " --quiet --out " + out.string());
  EXPECT_EQ(r.code, 0) << r.out;
  if (r.code != 0) return json::array();
  const json a = read(out / "result.json");
  EXPECT_TRUE(a["evaluations"].contains("trajopt")) << a["evaluations"].dump().substr(0, 400);
  const json points = a["evaluations"]["trajopt"].value("points", json::array());
  for (const auto& p : points) {
    EXPECT_EQ(p["results"]["lip"]["status"], "ok") << p["results"]["lip"].dump();
    EXPECT_EQ(p["results"][rom]["status"], "ok") << p["results"][rom].dump();
  }
  return points;
}

json shipped_example5_points(const std::string& experiment, const std::string& y, const std::vector<double>& values,
                             const std::string& name) {
  return shipped_rom_points(experiment, kShippedExample5, {0.21}, y, values, name);
}

// The shipped Example 5 ROM is cheaper than the LIP at its training box's centre in trajectory
// optimization (C1), by what docs/results.md reports (R3/R2 0.872 at stride 0.21 m, no turning, the
// "C1, stride × turning rate" table); the LIP against itself would give 1.
TEST(EvaluateStudy, TheShippedExample5RomReproducesItsCentreTaskSaving) {
  const json points = shipped_example5_points("experiments/evaluate_cassie_turning.json", "turning_rate", {0.0}, "centre");
  ASSERT_FALSE(HasFailure());
  ASSERT_EQ(points.size(), 1u);
  // 3 % of the documented figure: the solves are deterministic for a build, but a new build's
  // rounding may end Ipopt in a neighbouring point of the same optimum
  EXPECT_NEAR(points[0]["ratio"][kShippedExample5].get<double>(), 0.872, 0.026);
}

// The same ROM on the slopes of its training box (incline ±0.35 rad at stride 0.21 m, the
// "C1, stride × incline" table of docs/results.md: R3/R2 0.814 downhill, 0.906 uphill), within the
// same 3 %. It fails if the ROM file, the ROM rows of the walking problem on an incline, or the
// solver's path to these optima changes what the documented landscape says.
TEST(EvaluateStudy, TheShippedExample5RomReproducesItsSlopeSavings) {
  const json points =
      shipped_example5_points("experiments/evaluate_cassie_incline.json", "ground_incline", {-0.35, 0.35}, "slopes");
  ASSERT_FALSE(HasFailure());
  ASSERT_EQ(points.size(), 2u);
  const std::map<double, double> documented = {{-0.35, 0.814}, {0.35, 0.906}};
  for (const auto& p : points) {
    const double incline = p["task"]["ground_incline"].get<double>();
    SCOPED_TRACE("incline " + std::to_string(incline));
    EXPECT_NEAR(p["ratio"][kShippedExample5].get<double>(), documented.at(incline), 0.03 * documented.at(incline));
  }
}

// The shipped Example 1 ROM (trained embedding and dynamics) against the LIP of its own bases
// (order 2, both trained) at Table I Example 1's box centre and forward edge, pelvis 0.95 m
// (experiments/evaluate_cassie_height.json's settings; docs/results.md, "C1, stride × pelvis
// height": R3/R2 0.762 at stride 0, 0.647 at 0.4 m), within the same 3 %.
TEST(EvaluateStudy, TheShippedExample1RomReproducesItsSavingsAtItsBoxCentre) {
  const json points = shipped_rom_points("experiments/evaluate_cassie_height.json", kShippedExample1, {0.0, 0.4},
                                         "pelvis_height", {0.95}, "example1");
  ASSERT_FALSE(HasFailure());
  ASSERT_EQ(points.size(), 2u);
  const std::map<double, double> documented = {{0.0, 0.762}, {0.4, 0.647}};
  for (const auto& p : points) {
    const double stride = p["task"]["stride_length"].get<double>();
    SCOPED_TRACE("stride " + std::to_string(stride));
    EXPECT_NEAR(p["ratio"][kShippedExample1].get<double>(), documented.at(stride), 0.03 * documented.at(stride));
  }
}
}  // namespace
