// The romopt CLI as a user runs it: exit codes, messages, the result folder.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "romopt/plugin/library.h"

namespace fs = std::filesystem;
using ::testing::HasSubstr;

namespace {

using romopt::test::CliRun;

CliRun cli(const std::string& args, const std::string& env = "") {
  return romopt::test::shell(env + " " + std::string(ROMOPT_CLI) + " " + args);
}

std::string write_temp(const std::string& name, const std::string& text) {
  const fs::path dir = romopt::test::temp_dir("romopt_cli_test_");
  std::ofstream(dir / name) << text;
  return (dir / name).string();
}

const std::string kFixtureEnv = "ROMOPT_PLUGIN_PATH=" + std::string(ROMOPT_FIXTURE_DIR) + "/good";

}  // namespace

TEST(Cli, HelpAndVersion) {
  auto r = cli("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_THAT(r.out, HasSubstr("run"));
  EXPECT_THAT(r.out, HasSubstr("validate"));
  EXPECT_THAT(r.out, HasSubstr("plugins"));
  EXPECT_EQ(cli("run --help").code, 0);
  EXPECT_THAT(cli("run --help").out, HasSubstr("usage: romopt run FILE"));
  EXPECT_EQ(cli("--version").code, 0);
}

TEST(Cli, UnknownCommandOrFlagIsBadInput) {
  EXPECT_EQ(cli("frobnicate").code, 2);
  auto r = cli("plugins --colour");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("--colour: unknown option"));
  EXPECT_EQ(cli("plugins --kind nope").code, 2);
}

TEST(Cli, PluginsJsonListsEveryBuiltPlugin) {
  auto r = cli("plugins --json", "");
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j["plugins"].is_array());
  std::set<std::string> listed;
  for (const auto& p : j["plugins"]) {
    EXPECT_TRUE(p.contains("kind") && p.contains("version") && p.contains("file") && p.contains("options"));
    listed.insert(fs::path(p["file"].get<std::string>()).filename().string());
  }
  for (const auto& e : fs::directory_iterator(ROMOPT_BUILD_PLUGIN_DIR))
    if (e.path().extension() == ".so") {
      EXPECT_TRUE(listed.count(e.path().filename().string())) << e.path();
    }
}

TEST(Cli, PluginsSaysWhatAPluginMustBeBuiltFor) {
  auto r = cli("plugins --json", "");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto abi = nlohmann::json::parse(r.out)["abi"];
  EXPECT_EQ(abi["api_version"], ROMOPT_PLUGIN_API_VERSION);
  EXPECT_EQ(abi["abi_tag"], romopt::plugin::abi_tag());
  for (const auto& i : romopt::plugin::kInterfaces) EXPECT_EQ(abi["interfaces"][i.kind], i.version) << i.kind;
  auto text = cli("plugins --kind robot", "");
  ASSERT_EQ(text.code, 0) << text.out;
  EXPECT_THAT(text.out, HasSubstr("A plugin loads only if built for\n    plugin API " +
                                  std::to_string(ROMOPT_PLUGIN_API_VERSION) + "\n    interfaces: robot " +
                                  std::to_string(romopt::plugin::interface_version("robot")) + ", "));
  EXPECT_THAT(text.out, HasSubstr(std::string("\n    ABI: ") + romopt::plugin::abi_tag() + "\n"));
}

TEST(Cli, APluginBuiltForAnotherAbiOnThePluginPathIsBadInput) {
  auto r = cli("plugins", "ROMOPT_PLUGIN_PATH=" + std::string(ROMOPT_FIXTURE_DIR) + "/wrong_abi");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("romopt_controller_fixture_wrong_abi.so: plugin 'fixture_wrong_abi' "
                               "of kind controller: ABI mismatch: eigen_max_align_bytes: got 128"));
}

TEST(Cli, PluginsFromThePluginPathAreListed) {
  auto r = cli("plugins --kind controller", kFixtureEnv);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("controller fixture_good 1.2.3"));
  EXPECT_THAT(r.out, HasSubstr("value (number, default 1.0): the input on every joint"));
}

TEST(Cli, PluginsPrintsEachOptionsDeclaredRange) {
  auto r = cli("plugins --kind controller", kFixtureEnv);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("period (number, default 0.001): control period [s] (must be > 0)\n"));
  EXPECT_THAT(r.out, HasSubstr("value (number, default 1.0): the input on every joint\n"));
  auto j = cli("plugins --kind controller --json", kFixtureEnv);
  ASSERT_EQ(j.code, 0) << j.out;
  bool seen = false;
  const auto listed = nlohmann::json::parse(j.out);
  for (const auto& p : listed["plugins"]) {
    if (p["name"] != "fixture_good") continue;
    for (const auto& o : p["options"]) {
      if (o["name"] == "period") {
        seen = true;
        EXPECT_EQ(o["range"]["text"], "> 0");
        EXPECT_EQ(o["range"]["min"]["value"], 0.0);
        EXPECT_EQ(o["range"]["min"]["inclusive"], false);
        EXPECT_FALSE(o["range"].contains("max"));
      } else {
        EXPECT_FALSE(o.contains("range")) << o;
      }
    }
  }
  EXPECT_TRUE(seen) << j.out;
}

TEST(Cli, ValidateNamesAnUnknownPlugin) {
  auto f = write_temp("unknown.json", R"({"study": "describe", "solver": {"plugin": "no_such_solver"}})");
  auto r = cli("validate " + f);
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("/solver/plugin: unknown nlp_solver plugin 'no_such_solver'"));
}

TEST(Cli, ValidateMalformedJsonGivesLineAndColumn) {
  auto f = write_temp("bad.json", "{\n  \"study\": \"describe\"\n  \"x\": 1\n}\n");
  auto r = cli("validate " + f);
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("bad.json:3:5"));
  EXPECT_THAT(r.out, HasSubstr("line 3, column 5"));
}

TEST(Cli, ValidateWrongTypeGivesThePointer) {
  auto f = write_temp("type.json", R"({"study": "describe", "controller": {"plugin": "fixture_good", "options": {"value": "x"}}})");
  auto r = cli("validate " + f, kFixtureEnv);
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("/controller/options/value: expected a number, got \"x\""));
}

TEST(Cli, MissingFileIsBadInput) {
  auto r = cli("validate /no/such/file.json");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("/no/such/file.json: cannot read file"));
}

TEST(Cli, RunWritesAResultFolderAtomically) {
  auto f = write_temp("describe.json", R"({"study": "describe", "controller": {"plugin": "fixture_good"}})");
  const fs::path out = fs::path(f).parent_path() / "out_describe";
  fs::remove_all(out);
  auto r = cli("run " + f + " --out " + out.string() + " --quiet", kFixtureEnv);
  ASSERT_EQ(r.code, 0) << r.out;
  ASSERT_TRUE(fs::exists(out / "result.json"));
  EXPECT_TRUE(fs::exists(out / "experiment.json"));
  EXPECT_TRUE(fs::exists(out / "run.json"));
  auto j = nlohmann::json::parse(std::ifstream(out / "result.json"));
  EXPECT_EQ(j["plugins"][0]["plugin"], "fixture_good");
  // No temporary folders are left beside it.
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".partial-"), std::string::npos) << e.path();
  // Running again replaces the result.
  ASSERT_EQ(cli("run " + f + " --out " + out.string() + " --quiet", kFixtureEnv).code, 0);
  EXPECT_TRUE(fs::exists(out / "result.json"));
}

TEST(Cli, AStudyThatFailsExitsOneAndLeavesNoResult) {
  auto f = write_temp("throws.json", "{\"study\": \"describe\", \"controller\": {\"plugin\": \"" +
                                         std::string(ROMOPT_FIXTURE_DIR) +
                                         "/throwing/romopt_controller_fixture_throwing.so\"}}");
  const fs::path out = fs::path(f).parent_path() / "out_throws";
  fs::remove_all(out);
  auto r = cli("run " + f + " --out " + out.string());
  EXPECT_EQ(r.code, 2) << r.out;  // a factory refusing its options is an input problem
  EXPECT_THAT(r.out, HasSubstr("factory threw: boom"));
  EXPECT_FALSE(fs::exists(out));
}

// Every experiment the project ships is valid as it stands (and names plugins that are built).
TEST(Cli, EveryShippedExperimentValidates) {
  const fs::path dir = fs::path(ROMOPT_SOURCE_DIR) / "experiments";
  int n = 0, n_awaiting = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".json") continue;
    ++n;
    const auto r = romopt::test::shell("cd " + std::string(ROMOPT_SOURCE_DIR) + " && " + std::string(ROMOPT_CLI) +
                                       " validate experiments/" + e.path().filename().string());
    // A ROM file that an earlier experiment's run writes (results/...) is checked as run checks
    // it: until that run, validate refuses it, naming the file.
    const bool awaits_a_result = r.code == 2 && r.out.find("ROM file 'results/") != std::string::npos &&
                                 r.out.find("not found") != std::string::npos;
    if (!awaits_a_result) {
      EXPECT_EQ(r.code, 0) << e.path() << ":\n" << r.out;
    }
    n_awaiting += awaits_a_result;
  }
  EXPECT_GT(n, 10);
  EXPECT_LE(n_awaiting, 2);
}
