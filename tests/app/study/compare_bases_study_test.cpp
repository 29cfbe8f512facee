// The `compare_bases` study through the CLI on the five-link robot: two configurations (monomial
// "both" vs trigonometric dynamics features, g only), 1 iteration, 6 knots. The table's rows
// match each configuration's own model_optimization result, the parameter counts match the bases'
// sizes, the planner column is n/a with its reason (a planar ROM), and a bad configuration is an
// InputError naming its JSON pointer before anything runs.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_runner.h"

namespace fs = std::filesystem;
using nlohmann::json;
namespace {

using romopt::test::CliRun;
CliRun cli(const std::string& args) { return romopt::test::romopt(args); }

fs::path temp_dir() { return romopt::test::temp_dir("romopt_compare_bases_test_"); }

json experiment() {
  json e = json::parse(std::ifstream(std::string(ROMOPT_SOURCE_DIR) + "/experiments/compare_bases_five_link.json"));
  e["settings"]["model_optimization"]["iterations"] = 1;
  e["settings"]["plot"] = false;
  return e;
}

std::string write(const json& e, const std::string& name) {
  const fs::path p = temp_dir() / name;
  std::ofstream(p) << e.dump(2);
  return p.string();
}

json read(const fs::path& p) { return json::parse(std::ifstream(p)); }

}  // namespace

TEST(CompareBasesStudy, RowsMatchEachConfigurationsRun) {
  const json e = experiment();
  ASSERT_EQ(e["settings"]["configurations"].size(), 2u);
  const fs::path out = temp_dir() / "run";
  fs::remove_all(out);
  const CliRun r = cli("run " + write(e, "e.json") + " --quiet --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const json a = read(out / "result.json");
  EXPECT_EQ(a["schema"], "romopt.compare_bases/1");
  EXPECT_EQ(a["robot"], "five_link");
  ASSERT_EQ(a["configurations"].size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const json& row = a["configurations"][i];
    const std::string name = e["settings"]["configurations"][i]["name"];
    EXPECT_EQ(row["name"], name);
    for (const char* f : {"result.json", "rom.json", "iterations.csv", "checkpoint.json", "experiment.json"})
      EXPECT_TRUE(fs::exists(out / name / f)) << name << "/" << f;
    const json sub = read(out / name / "result.json");
    EXPECT_EQ(sub["schema"], "romopt.model_optimization/1");
    EXPECT_EQ(row["iterations_done"], sub["iterations_done"]);
    EXPECT_EQ(row["iterations_done"], 1);
    EXPECT_EQ(row["final_cost"], sub["last_mean_normalized_cost"]);
    EXPECT_EQ(row["first_cost"], sub["first_mean_normalized_cost"]);
    EXPECT_GT(row["final_cost"].get<double>(), 0.99);  // a ratio to the full model
    EXPECT_GT(row["seconds_per_iteration"].get<double>(), 0.0);
    // the per-iteration costs, and the tail: their last (here the only) iteration's mean, and the
    // paired ratio to the first configuration (1 for the first itself)
    ASSERT_EQ(row["costs"].size(), sub["history"].size());
    for (std::size_t k = 0; k < row["costs"].size(); ++k)
      EXPECT_EQ(row["costs"][k], sub["history"][k]["mean_normalized_cost"]);
    EXPECT_EQ(row["tail_iterations"], 1);
    EXPECT_EQ(row["tail_cost"], sub["last_mean_normalized_cost"]);
    const double first_last = a["configurations"][0]["final_cost"].get<double>();
    EXPECT_NEAR(row["tail_ratio_to_first"].get<double>(), row["final_cost"].get<double>() / first_last, 1e-12);
    // parameters: θ of the run, and n_y × (basis sizes) of the trained ROM's bases
    const json rom = read(out / name / "rom.json");
    const int ny = rom["n_y"], ne = rom["embedding"]["size"], nd = rom["dynamics"]["size"];
    EXPECT_EQ(row["n_phi_e"], ne);
    EXPECT_EQ(row["n_phi_d"], nd);
    EXPECT_EQ(row["n_theta"].get<std::size_t>(), sub["theta"].size());
    const bool both = row["trainable"] == "both";
    EXPECT_EQ(row["n_theta"].get<int>(), both ? ny * (ne + nd) : ny * nd);
    EXPECT_EQ(rom["dynamics"]["plugin"], "composite");
    // the planar ROM is outside the planner's class: n/a with the reason
    EXPECT_FALSE(row["planner"]["available"].get<bool>());
    EXPECT_NE(row["planner"]["reason"].get<std::string>().find("n_y = 2"), std::string::npos);
  }
  // the configurations differ as asked: trigonometric dynamics features in the second
  const json rom1 = read(out / e["settings"]["configurations"][1]["name"].get<std::string>() / "rom.json");
  EXPECT_NE(rom1["dynamics"]["options"].dump().find("trigonometric"), std::string::npos);
  EXPECT_EQ(a["configurations"][1]["trainable"], "dynamics_only");
  {
    std::ifstream csv(out / "compare_bases.csv");
    std::string line;
    int n = 0;
    std::getline(csv, line);
    EXPECT_EQ(line.rfind("name,embedding_basis,dynamics_basis", 0), 0u) << line;
    while (std::getline(csv, line)) ++n;
    EXPECT_EQ(n, 2);
  }
  EXPECT_FALSE(fs::exists(out.string() + ".checkpoint"));

  // resuming the finished run with the same budget reruns nothing and gives the same table
  const CliRun again = cli("run " + write(e, "e.json") + " --quiet --resume " + out.string());
  ASSERT_EQ(again.code, 0) << again.out;
  const json b = read(out / "result.json");
  for (std::size_t i = 0; i < 2; ++i)
    EXPECT_EQ(b["configurations"][i]["final_cost"], a["configurations"][i]["final_cost"]);
}

TEST(CompareBasesStudy, BadConfigurationIsAnInputErrorAtItsPointer) {
  json e = experiment();
  e["settings"]["configurations"][1]["embedding_basis"] = "no_such_basis";
  CliRun r = cli("run " + write(e, "bad1.json") + " --quiet --out " + (temp_dir() / "bad1").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("/settings/configurations/1/embedding_basis"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(temp_dir() / "bad1"));

  e = experiment();
  e["settings"]["configurations"][0]["lip"]["dynamics_ordr"] = 2;
  r = cli("run " + write(e, "bad2.json") + " --quiet --out " + (temp_dir() / "bad2").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("/settings/configurations/0/lip/dynamics_ordr"), std::string::npos) << r.out;

  e = experiment();
  e["settings"]["configurations"][0]["colour"] = "red";
  r = cli("run " + write(e, "bad3.json") + " --quiet --out " + (temp_dir() / "bad3").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("/settings/configurations/0/colour"), std::string::npos) << r.out;

  e = experiment();
  e["settings"]["model_optimization"]["sampels"] = 2;
  r = cli("run " + write(e, "bad4.json") + " --quiet --out " + (temp_dir() / "bad4").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("/settings/model_optimization/sampels"), std::string::npos) << r.out;

  e = experiment();
  e["settings"]["planner"]["plant"] = "bullet";
  r = cli("run " + write(e, "bad5.json") + " --quiet --out " + (temp_dir() / "bad5").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("/settings/planner/plant"), std::string::npos) << r.out;
}
