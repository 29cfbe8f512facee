// The `push_recovery` study as a user runs it: Cassie standing under `osc_balance` in Bullet,
// pushed to its left at 0, 3 and 60 N·s. It stands through the first two and falls under the
// third; the summary reads the threshold off the runs; bad input is exit 2 at its pointer.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "romopt_require.h"

namespace fs = std::filesystem;

#ifdef ROMOPT_HAVE_BULLET

namespace {

nlohmann::json experiment(const nlohmann::json& settings) {
  return {{"study", "push_recovery"},
          {"robot", {{"plugin", "cassie"}}},
          {"simulator", {{"plugin", "bullet"}}},
          {"controller", {{"plugin", "osc_balance"}}},
          {"settings", settings}};
}

nlohmann::json standing_settings() {
  return {{"roms", {{{"name", "balance"}}}},
          {"impulses", {0, 3, 60}},
          {"push", {{"t", 0.3}, {"duration", 0.1}, {"direction", {0, 1, 0}}}},
          {"simulate", {{"duration", 1.5}, {"record_rate", 100}}},
          {"plot", false}};
}

fs::path write(const fs::path& dir, const std::string& name, const nlohmann::json& e) {
  const fs::path p = dir / (name + ".json");
  std::ofstream(p) << e.dump(2);
  return p;
}

/// The largest lateral pelvis position of a run's trajectory.csv.
double max_base_y(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  int col = 0, yc = -1;
  for (size_t a = 0, b; a <= line.size(); a = b + 1, ++col) {
    b = line.find(',', a);
    if (b == std::string::npos) b = line.size();
    if (line.substr(a, b - a) == "q_base_y") yc = col;
  }
  EXPECT_GE(yc, 0);
  double m = -1e300;
  while (std::getline(in, line)) {
    size_t a = 0;
    for (int c = 0; c < yc; ++c) a = line.find(',', a) + 1;
    m = std::max(m, std::stod(line.substr(a)));
  }
  return m;
}

}  // namespace

TEST(PushRecoveryStudy, AStandingRobotWithstandsASmallPushAndFallsUnderALargeOne) {
  const fs::path d = romopt::test::temp_dir("romopt_push_test_");
  const fs::path exp = write(d, "push", experiment(standing_settings()));
  const fs::path out = d / "push_out";
  const auto r = romopt::test::romopt("run " + exp.string() + " --out " + out.string() + " --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto res = nlohmann::json::parse(std::ifstream(out / "result.json"));
  EXPECT_EQ(res["schema"], "romopt.push_recovery/1");
  ASSERT_EQ(res["runs"].size(), 3u);
  const auto& runs = res["runs"];
  EXPECT_TRUE(runs[0]["survived"].get<bool>());
  EXPECT_TRUE(runs[1]["survived"].get<bool>());
  EXPECT_FALSE(runs[2]["survived"].get<bool>());
  EXPECT_TRUE(runs[2]["fell"].get<bool>());
  EXPECT_GT(runs[2]["fall_time"].get<double>(), 0.3);  // after the push
  // the push went in at its time, to the left, with its impulse
  for (int k = 1; k < 3; ++k) {
    const auto& p = runs[k]["push"];
    EXPECT_NEAR(p["start"].get<double>(), 0.3, 1e-9);
    EXPECT_NEAR(p["impulse_world"][1].get<double>(), runs[k]["impulse"].get<double>(), 1e-6);
    // along the heading frame's y: the standing pelvis's yaw is not exactly 0
    EXPECT_NEAR(p["impulse_world"][0].get<double>(), 0.0, 1e-3 * runs[k]["impulse"].get<double>());
  }
  // and moved the pelvis that way (unpushed it stays within 1e-6 m)
  EXPECT_GT(max_base_y(out / runs[1]["dir"].get<std::string>() / "trajectory.csv"),
            max_base_y(out / runs[0]["dir"].get<std::string>() / "trajectory.csv") + 0.002);
  ASSERT_EQ(res["summary"].size(), 1u);
  EXPECT_EQ(res["summary"][0]["largest_survived"].get<double>(), 3.0);
  EXPECT_EQ(res["summary"][0]["first_failed"].get<double>(), 60.0);
  EXPECT_TRUE(fs::exists(out / "push_recovery.csv"));
}

TEST(PushRecoveryStudy, BadSettingsAreExit2AtTheirPointerForValidateAndRun) {
  const fs::path d = romopt::test::temp_dir("romopt_push_bad_");
  const std::vector<std::pair<nlohmann::json, std::string>> cases = {
      {{{"impulses", {0, 5, 5}}}, "/settings/impulses/2"},
      {{{"impulses", {-1}}}, "/settings/impulses/0"},
      {{{"push", {{"t", 0.3}, {"force", {0, 1, 0}}}}}, "/settings/push/force"},
      {{{"push", {{"t", 0.3}, {"direction", {0, 0, 0}}}}}, "/settings/push/direction"},
      {{{"push", {{"t", 0.3}, {"duration", 5}}}}, "/settings/pushes/0/duration"},
      {{{"push", {{"t", 0.3}, {"body", "head"}}}}, "has no body 'head'"},
      {{{"simulate", {{"pushes", nlohmann::json::array()}}}}, "/settings/simulate/pushes"},
      {{{"simulate", {{"duration", -1}}}}, "/settings/duration"},
      {{{"roms", {{{"rom", 3}}}}}, "/settings/roms/0"},
  };
  int i = 0;
  for (const auto& [patch, pointer] : cases) {
    nlohmann::json st = standing_settings();
    st.merge_patch(patch);
    const fs::path exp = write(d, "bad" + std::to_string(i++), experiment(st));
    for (const std::string verb : {"validate ", "run "}) {
      fs::path o = d / "out";
      o += std::to_string(i);
      std::string args = verb + exp.string() + " --quiet";
      if (verb == "run ") args += " --out " + o.string();
      const auto rr = romopt::test::romopt(args);
      EXPECT_EQ(rr.code, 2) << verb << patch.dump() << ": " << rr.out;
      EXPECT_NE(rr.out.find(pointer), std::string::npos) << verb << patch.dump() << ": " << rr.out;
      EXPECT_FALSE(fs::exists(o / "result.json"));
    }
  }
}

#else
TEST(PushRecoveryStudy, NeedsBullet) { ROMOPT_SKIP_MISSING("the bullet simulator plugin"); }
#endif
