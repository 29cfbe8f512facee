// The `trajopt` study as a user runs it: `romopt run` on a small five-link experiment (R1 and R2),
// the result file's contents, and bad input (unknown option, infeasible task).
#include <gtest/gtest.h>

#include "cli_runner.h"
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

namespace fs = std::filesystem;

namespace {

using romopt::test::CliRun;
using romopt::test::romopt;

fs::path temp_dir() { return romopt::test::temp_dir("romopt_trajopt_test_"); }

std::string experiment(const nlohmann::json& settings, int max_iter = 3000) {
  nlohmann::json e = {{"study", "trajopt"},
                      {"robot", {{"plugin", "five_link"}}},
                      {"solver", {{"plugin", "ipopt"}, {"options", {{"tol", 1e-6}, {"constr_viol_tol", 1e-8}, {"bound_relax_factor", 1e-10}, {"max_iter", max_iter}}}}},
                      {"settings", settings}};
  return e.dump(2);
}

std::string write(const std::string& name, const std::string& text) {
  const fs::path p = temp_dir() / name;
  std::ofstream(p) << text;
  return p.string();
}

TEST(TrajoptStudy, FiveLinkFullModelAndLip) {
  const std::string file = write("five.json", experiment({{"tasks", {{{"stride_length", 0.25}, {"duration", 0.4}}}},
                                                         {"rom", {"none", "lip"}},
                                                         {"trajopt", {{"knots", 10}}},
                                                         {"plot", false}}));
  const fs::path out = temp_dir() / "five_out";
  fs::remove_all(out);
  const CliRun r = romopt("run " + file + " --quiet --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto res = nlohmann::json::parse(std::ifstream(out / "result.json"));
  EXPECT_EQ(res["schema"], "romopt.trajopt/1");
  ASSERT_EQ(res["solves"].size(), 2u);
  const auto& r1 = res["solves"][0];
  const auto& r2 = res["solves"][1];
  EXPECT_EQ(r1["setting"], "R1");
  EXPECT_EQ(r2["setting"], "R2");
  for (const auto& s : {r1, r2}) {
    EXPECT_EQ(s["status"], "solved") << s["message"];
    EXPECT_LT(s["constraint_violation"]["max"].get<double>(), 1e-6) << s["constraint_violation"]["where"];
    EXPECT_EQ(s["trajectory"]["q"].size(), 10u);
    EXPECT_EQ(s["trajectory"]["q"][0].size(), 7u);
    EXPECT_GT(s["cost"].get<double>(), 0.0);
  }
  // the LIP restricts the motion: it cannot be cheaper than the full model
  EXPECT_GT(r2["cost_ratio_to_full_model"].get<double>(), 1.0);
  EXPECT_EQ(r2["trajectory"]["y"].size(), 10u);
  // y = CoM − stance foot: its height stays constant under the LIP (ÿ_z = 0, ẏ_z periodic)
  const double z0 = r2["trajectory"]["y"][0][1], z9 = r2["trajectory"]["y"][9][1];
  EXPECT_NEAR(z0, z9, 1e-3);
  EXPECT_TRUE(fs::exists(out / "viewer.html"));  // both strides (the page: tests/core/viewer)
}

TEST(TrajoptStudy, WarmStartsAreMovedUnlessTurnedOff) {
  // the second task starts from the first's solution, moved by the nominal gait's change (or not,
  // with warm_start_shift false); both end at the same stride
  std::map<bool, nlohmann::json> solves;
  for (bool shift : {true, false}) {
    const std::string file = write("chain.json", experiment({{"tasks", {{{"stride_length", 0.25}, {"duration", 0.4}},
                                                                       {{"stride_length", 0.3}, {"duration", 0.4}}}},
                                                            {"rom", "lip"},
                                                            {"trajopt", {{"knots", 10}}},
                                                            {"warm_start_shift", shift},
                                                            {"plot", false}}));
    const fs::path out = temp_dir() / "chain_out";
    fs::remove_all(out);
    const CliRun r = romopt("run " + file + " --quiet --out " + out.string());
    ASSERT_EQ(r.code, 0) << r.out;
    solves[shift] = nlohmann::json::parse(std::ifstream(out / "result.json"))["solves"];
    ASSERT_EQ(solves[shift].size(), 2u);
    EXPECT_EQ(solves[shift][0]["start"], "nominal gait");
    EXPECT_EQ(solves[shift][1]["start"], shift ? "previous task, shifted" : "previous task");
    EXPECT_EQ(solves[shift][1]["status"], "solved");
  }
  EXPECT_NEAR(solves[true][1]["cost"].get<double>(), solves[false][1]["cost"].get<double>(),
              1e-6 * solves[false][1]["cost"].get<double>());
}

TEST(TrajoptStudy, UnknownOptionIsAnInputError) {
  const std::string file = write("bad.json", experiment({{"trajopt", {{"knotz", 10}}}}));
  const CliRun r = romopt("run " + file + " --quiet --out " + (temp_dir() / "bad_out").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("/settings/trajopt/knotz"), std::string::npos) << r.out;
}

TEST(TrajoptStudy, InfeasibleTaskIsReportedNotACrash) {
  // a 3 m stride is beyond the five-link's 1 m legs
  const std::string file = write("far.json", experiment({{"tasks", {{{"stride_length", 3.0}, {"duration", 0.4}}}},
                                                        {"trajopt", {{"knots", 6}}},
                                                        {"plot", false}},
                                                       150));
  const fs::path out = temp_dir() / "far_out";
  fs::remove_all(out);
  const CliRun r = romopt("run " + file + " --quiet --out " + out.string());
  EXPECT_EQ(r.code, 1) << r.out;
  const auto res = nlohmann::json::parse(std::ifstream(out / "result.json"));
  EXPECT_EQ(res["failed"], 1);
  EXPECT_NE(res["solves"][0]["status"], "solved");
}

}  // namespace
