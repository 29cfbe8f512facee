// `romopt check-gradient` as a user runs it: every bad input is exit 2 with the option or the
// JSON pointer named; a solve that does not converge is exit 1 and says so; a run on the quick
// five-link experiment prints the table and writes its JSON.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_runner.h"

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;

namespace {

using romopt::test::romopt;

const std::string kSource = ROMOPT_SOURCE_DIR;
const std::string kQuick = kSource + "/experiments/model_optimization_five_link_quick.json";

fs::path temp_dir() { return romopt::test::temp_dir("romopt_check_gradient_test_"); }

/// The quick experiment changed by `edit`, written to a temp file.
template <class F>
std::string quick_with(const std::string& name, F edit) {
  json e = json::parse(std::ifstream(kQuick));
  edit(e);
  const fs::path p = temp_dir() / name;
  std::ofstream(p) << e.dump(2);
  return p.string();
}

void expect_bad_input(const std::string& args, const std::string& message) {
  const auto r = romopt("check-gradient " + args);
  EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
  EXPECT_THAT(r.out, HasSubstr(message)) << args;
}

TEST(CheckGradientCli, BadInputIsExitTwoNamingWhere) {
  expect_bad_input("", "missing argument: EXP");
  expect_bad_input("/no/such/exp.json", "/no/such/exp.json: cannot read file");
  expect_bad_input(kSource + "/experiments/trajopt_five_link.json", "trajopt_five_link.json:/study: check-gradient takes a model_optimization experiment");
  expect_bad_input(kQuick + " --task '{'", "--task: not valid JSON");
  expect_bad_input(kQuick + " --task '[1]'", "--task: expected a JSON object");
  expect_bad_input(kQuick + " --task '{\"stride\": 0.2}'", "--task/stride: unknown task parameter");
  expect_bad_input(kQuick + " --task '{\"stride_length\": \"far\"}'", "--task/stride_length: must be a number");
  expect_bad_input(kQuick + " --directions 0", "--directions: expected an integer >= 1, got '0'");
  expect_bad_input(kQuick + " --directions 2x", "--directions: expected an integer >= 1, got '2x'");
  expect_bad_input(kQuick + " --epsilon -1e-5", "--epsilon: expected a positive number, got '-1e-5'");
  expect_bad_input(kQuick + " --hessian-step abc", "--hessian-step: expected a positive number");
  expect_bad_input(kQuick + " --seed -3", "--seed: expected an integer >= 0");
  expect_bad_input(kQuick + " --frobnicate", "--frobnicate: unknown option");
  expect_bad_input(kQuick + " --rom /no/such/rom.json", "/no/such/rom.json");
  expect_bad_input(kQuick + " extra", "unexpected argument 'extra'");
  const std::string bad_lip = quick_with("bad_lip.json", [](json& e) { e["settings"]["lip"]["embedding_order"] = -1; });
  expect_bad_input(bad_lip, "bad_lip.json:/settings/lip/embedding_order: must be an integer >= 0");
  const std::string bad_task = quick_with("bad_tasks.json", [](json& e) { e["settings"]["tasks"]["speed"] = 1; });
  expect_bad_input(bad_task, "bad_tasks.json:/settings/tasks/speed");
}

TEST(CheckGradientCli, ASolveThatDoesNotConvergeIsExitOne) {
  const std::string f = quick_with("two_iterations.json", [](json& e) { e["solver"]["options"]["max_iter"] = 2; });
  const fs::path out = temp_dir() / "failed.json";
  fs::remove(out);
  const auto r = romopt("check-gradient " + f + " --directions 1 --out " + out.string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("the solve at θ did not converge (iteration_limit"));
  ASSERT_TRUE(fs::exists(out));
  const json j = json::parse(std::ifstream(out));
  EXPECT_FALSE(j["ok"].get<bool>());
  EXPECT_FALSE(j["solved"].get<bool>());
}

TEST(CheckGradientCli, PrintsTheTableAndWritesJson) {
  // the quick experiment (6 knots) with tight solves, at a task off the centre
  const std::string f = quick_with("tight.json", [](json& e) {
    e["solver"]["options"]["tol"] = 1e-9;
    e["solver"]["options"]["constr_viol_tol"] = 1e-10;
  });
  const fs::path out = temp_dir() / "check.json";
  fs::remove(out);
  const auto r = romopt("check-gradient " + f + " --task '{\"stride_length\": 0.25}' --directions 1 --seed 3 --out " +
                        out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("envelope"));
  EXPECT_THAT(r.out, HasSubstr("IFT: Hessian "));  // exact or finite differences
  EXPECT_THAT(r.out, HasSubstr("dx-fd rel"));
  ASSERT_TRUE(fs::exists(out));
  const json j = json::parse(std::ifstream(out));
  EXPECT_EQ(j["schema"], "romopt.check_gradient/1");
  EXPECT_TRUE(j["ok"].get<bool>());
  EXPECT_EQ(j["task"]["stride_length"], 0.25);
  EXPECT_EQ(j["options"]["seed"], 3);
  ASSERT_EQ(j["directions"].size(), 1u);
  const json& d = j["directions"][0];
  EXPECT_LT(d["envelope_vs_fd"].get<double>(), 1e-3) << d.dump();
  EXPECT_LT(d["ift_vs_fd"].get<double>(), 1e-3) << d.dump();
  EXPECT_GT(d["fd_seconds"].get<double>(), 0.0);
  // no temporary file beside the result
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    EXPECT_EQ(e.path().filename().string().find("check.json."), std::string::npos) << e.path();
}

}  // namespace
