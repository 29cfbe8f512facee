// The paper's Table I experiments for Cassie (experiments/model_optimization_cassie_example{1..5}.json):
// each full experiment says what Table I says, its quick variant differs only in size, and every
// quick variant runs through the CLI: result files written, finite costs, a ROM file that loads.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_runner.h"
#include "romopt/rom/rom.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json read(const fs::path& p) { return json::parse(std::ifstream(p)); }

std::string experiment(int n, bool quick) {
  std::string s = ROMOPT_SOURCE_DIR;
  s += "/experiments/model_optimization_cassie_example";
  s += std::to_string(n);
  s += quick ? "_quick.json" : ".json";
  return s;
}

json uniform(double lo, double hi) { return {{"uniform", {lo, hi}}}; }

// Table I of the paper.
struct Row {
  json stride, pelvis, incline, turning;
  int order;
  bool vdot_dominant;
  std::string trainable;
};
Row table(int n) {
  const json box_pelvis = uniform(0.87, 1.03);
  switch (n) {
    case 1: return {uniform(-0.4, 0.4), box_pelvis, 0.0, 0.0, 2, false, "both"};
    case 2: return {uniform(-0.4, 0.4), box_pelvis, 0.0, 0.0, 4, false, "both"};
    case 3: return {uniform(-0.4, 0.4), box_pelvis, 0.0, 0.0, 2, true, "both"};
    case 4: return {uniform(0.3, 0.4), box_pelvis, 0.0, 0.0, 2, true, "both"};
    default: return {uniform(0.0, 0.42), 0.8, uniform(-0.35, 0.35), uniform(-0.72, 0.72), 4, false, "dynamics_only"};
  }
}

class CassieExample : public ::testing::TestWithParam<int> {};

TEST_P(CassieExample, FullExperimentIsTableI) {
  const int n = GetParam();
  const json e = read(experiment(n, false)), s = e["settings"];
  const Row r = table(n);
  EXPECT_EQ(e["study"], "model_optimization");
  EXPECT_EQ(e["robot"]["plugin"], "cassie");
  EXPECT_TRUE(e["description"].is_string());
  EXPECT_EQ(s["tasks"]["stride_length"], r.stride);
  EXPECT_EQ(s["tasks"]["pelvis_height"], r.pelvis);
  EXPECT_EQ(s["tasks"]["ground_incline"], r.incline);
  EXPECT_EQ(s["tasks"]["turning_rate"], r.turning);
  EXPECT_EQ(s["tasks"]["duration"], 0.35);
  EXPECT_EQ(s["lip"]["embedding_order"], r.order);
  EXPECT_EQ(s["lip"]["dynamics_order"], r.order);
  EXPECT_EQ(s["lip"]["trainable"], r.trainable);
  EXPECT_EQ(s["samples"], 8);
  EXPECT_EQ(s["iterations"], 300);
  EXPECT_EQ(s["trajopt"]["knots"], 20);
  EXPECT_EQ(s["step"], json::parse(R"({"h": 1e-3, "momentum": 0.8, "normalize": true, "shrink": 0.5})"));
  const json w = s["trajopt"]["weights"];
  EXPECT_EQ(w["u"], 2e-4);
  if (r.vdot_dominant) {
    EXPECT_GT(w["vdot"].get<double>(), 1e-5);  // raised from the u-dominant default
  } else {
    EXPECT_EQ(w, json::parse(R"({"u": 2e-4, "v": 0.1, "vdot": 1e-5})"));  // the Cassie defaults
  }
}

TEST_P(CassieExample, QuickVariantDiffersOnlyInSize) {
  const int n = GetParam();
  json full = read(experiment(n, false)), quick = read(experiment(n, true));
  EXPECT_EQ(quick["settings"]["trajopt"]["knots"], 6);
  EXPECT_EQ(quick["settings"]["samples"], 2);
  EXPECT_LE(quick["settings"]["iterations"].get<int>(), 2);
  for (json* e : {&full, &quick}) {
    e->erase("description");
    e->erase("solver");
    // sizes, and the gait library built after the run (its grid: the quick one has one stride)
    for (const char* k : {"samples", "iterations", "plot", "gait_library"}) (*e)["settings"].erase(k);
    (*e)["settings"]["trajopt"].erase("knots");
  }
  EXPECT_EQ(quick, full);
}

// Runs the quick variant: 1 iteration of N = 2 (2 R1 + 2 ROM solves at 6 knots).
TEST_P(CassieExample, QuickVariantRuns) {
  const int n = GetParam();
  const fs::path dir = romopt::test::temp_dir("romopt_cassie_examples_test_");
  const fs::path out = dir / ("example" + std::to_string(n));
  fs::remove_all(out);
  const romopt::test::CliRun r = romopt::test::romopt("run " + experiment(n, true) + " --quiet --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* f : {"result.json", "iterations.csv", "rom.json", "checkpoint.json", "experiment.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const json res = read(out / "result.json");
  EXPECT_EQ(res["schema"], "romopt.model_optimization/1");
  EXPECT_EQ(res["robot"], "cassie");
  EXPECT_EQ(res["iterations_done"], 1);
  ASSERT_EQ(res["history"].size(), 1u);
  const json& h = res["history"][0];
  int solved = 0;
  for (size_t i = 0; i < h["costs"].size(); ++i) {
    if (h["costs"][i].is_null()) continue;  // a failed sample is recorded, not fatal
    ++solved;
    EXPECT_TRUE(std::isfinite(h["costs"][i].get<double>()));
    EXPECT_GT(h["costs"][i].get<double>(), 0.0);
    const double c = h["normalized_costs"][i].get<double>();
    EXPECT_TRUE(std::isfinite(c));
    EXPECT_GT(c, 0.9);  // J / J_R1 ≥ 1 up to the loose tolerance
  }
  EXPECT_GE(solved, 1);
  EXPECT_EQ(static_cast<int>(h["failures"].size()), 2 - solved);
  EXPECT_TRUE(std::isfinite(h["gradient_norm"].get<double>()));
  EXPECT_TRUE(std::isfinite(res["last_mean_normalized_cost"].get<double>()));
  // the final ROM loads, with the experiment's bases and what is trainable (and, where the
  // experiment asks for one, its gait library)
  const romopt::rom::Rom rom = romopt::rom::Rom::load((out / "rom.json").string());
  if (read(experiment(n, true))["settings"].contains("gait_library")) {
    ASSERT_TRUE(rom.metadata.contains("gait_library")) << rom.metadata.dump().substr(0, 300);
    EXPECT_EQ(rom.metadata["gait_library"]["gaits"].size(), 1u);
  }
  EXPECT_EQ(rom.robot, "cassie");
  EXPECT_EQ(rom.n_y(), 3);
  EXPECT_EQ(rom.n_theta(), static_cast<int>(res["theta"].size()));
  EXPECT_EQ(rom.trainable() == romopt::rom::Trainable::kDynamicsOnly, n == 5);
  EXPECT_TRUE(rom.theta().allFinite());
  fs::remove_all(out);
}

INSTANTIATE_TEST_SUITE_P(TableI, CassieExample, ::testing::Range(1, 6),
                         [](const ::testing::TestParamInfo<int>& i) { return "Example" + std::to_string(i.param); });

}  // namespace
