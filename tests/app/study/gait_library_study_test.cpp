// The `gait_library` study as a user runs it: Cassie with the LIP embedded over two stride
// lengths, the library's files, the gaits against the ROM's own output (the LIP's y is the CoM
// relative to the stance foot), and bad input refused before any solve.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "romopt/control/gait_library.h"
#include "romopt/rom/rom.h"
#include "romopt/study/gait_library_study.h"

namespace fs = std::filesystem;
using romopt::test::CliRun;

namespace {

fs::path temp_dir() { return romopt::test::temp_dir("romopt_gait_library_test_"); }

std::string write_experiment(const std::string& name, const nlohmann::json& settings) {
  const nlohmann::json e = {
      {"study", "gait_library"},
      {"robot", {{"plugin", "cassie"}}},
      {"solver", {{"plugin", "ipopt"}, {"options", {{"tol", 1e-6}, {"constr_viol_tol", 1e-8}, {"max_iter", 500}}}}},
      {"settings", settings}};
  const fs::path p = temp_dir() / name;
  std::ofstream(p) << e.dump(2);
  return p.string();
}

}  // namespace

TEST(GaitLibraryStudy, CassieLipGaitsAreTheRomOutputAndLoadFromTheRomFile) {
  const std::string file = write_experiment(
      "lip.json", {{"rom", "lip"},
                   {"grid", {{"stride_length", {0.1, 0.2}}}},
                   {"task", {{"pelvis_height", 0.9}, {"duration", 0.35}}},
                   {"trajopt", {{"knots", 8}}},
                   {"plot", false}});
  const fs::path out = temp_dir() / "lip_out";
  fs::remove_all(out);
  const CliRun r = romopt::test::romopt("run " + file + " --quiet --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto res = nlohmann::json::parse(std::ifstream(out / "result.json"));
  ASSERT_EQ(res["solves"].size(), 2u);
  const romopt::control::GaitLibrary lib = romopt::control::GaitLibrary::load((out / "gait_library.json").string());
  ASSERT_EQ(lib.gaits().size(), 2u);
  EXPECT_EQ(lib.knots(), 8);
  EXPECT_NEAR(lib.duration(), 0.35, 1e-12);
  // the ROM file carries the same library, and is still a ROM file
  const romopt::control::GaitLibrary carried = romopt::control::GaitLibrary::load((out / "rom.json").string());
  EXPECT_EQ(carried.gaits()[1].y, lib.gaits()[1].y);
  const romopt::rom::Rom rom = romopt::rom::Rom::load((out / "rom.json").string());
  EXPECT_TRUE(rom.metadata.contains("gait_library"));
  for (int i = 0; i < 2; ++i) {
    const auto& g = lib.gaits()[i];
    const auto& s = res["solves"][i];
    ASSERT_TRUE(s["solved"].get<bool>()) << s["status"];
    // the swing foot lands one stride ahead, on the other side (left support: to the right);
    // the gait's frame is the stance foot's line, a fraction of a degree off the stride's x
    EXPECT_NEAR(g.step.x(), i == 0 ? 0.1 : 0.2, 5e-3);
    EXPECT_LT(g.step.y(), -0.1);
    EXPECT_NEAR(g.cost, s["cost"].get<double>(), 1e-12);
    // the LIP's y is the CoM relative to the stance foot in world axes: the gait is that output
    // turned by one angle, the stance foot's yaw, at every knot
    const double yaw0 = std::atan2(s["rom_y"][0][1].get<double>(), s["rom_y"][0][0].get<double>()) -
                        std::atan2(g.y(1, 0), g.y(0, 0));
    EXPECT_LT(std::abs(yaw0), 0.02);
    for (int k = 0; k < g.knots(); ++k) {
      const Eigen::Vector3d w(s["rom_y"][k][0].get<double>(), s["rom_y"][k][1].get<double>(),
                              s["rom_y"][k][2].get<double>());
      const Eigen::Vector3d turned(std::cos(yaw0) * g.y(0, k) - std::sin(yaw0) * g.y(1, k),
                                   std::sin(yaw0) * g.y(0, k) + std::cos(yaw0) * g.y(1, k), g.y(2, k));
      EXPECT_LT((turned - w).norm(), 1e-9) << i << " " << k;
    }
    // the height is the task's pelvis height's CoM, roughly; the CoM moves forward through the stride
    EXPECT_GT(g.y(2, 0), 0.6);
    EXPECT_GT(g.y(0, g.knots() - 1), g.y(0, 0));
    EXPECT_GT(g.ydot(0, g.knots() / 2), 0.0);
  }
}

TEST(GaitLibraryStudy, BadGridIsRefusedBeforeAnySolve) {
  const fs::path out = temp_dir() / "bad_out";
  for (const auto& [name, grid, where] :
       std::vector<std::tuple<std::string, nlohmann::json, std::string>>{
           {"unknown.json", {{"speed", {0.1}}}, "/settings/grid/speed"},
           {"unsorted.json", {{"stride_length", {0.2, 0.1}}}, "/settings/grid/stride_length"},
           {"empty.json", nlohmann::json::object(), "/settings/grid"}}) {
    const std::string file = write_experiment(name, {{"rom", "lip"}, {"grid", grid}, {"plot", false}});
    fs::remove_all(out);
    const CliRun r = romopt::test::romopt("run " + file + " --quiet --out " + out.string());
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find(where), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("gait_library cassie"), std::string::npos) << r.out;  // no progress: nothing ran
  }
}

// A grid the first pass does not solve: with Ipopt held to 40 iterations, the LIP's gait at
// stride 0.3 m and pelvis 0.8 m fails from the row-major previous task (0 m, 1.0 m) and from the
// nominal gait; the continuation solves it from its grid neighbour (0 m, 0.8 m) through the task
// halfway, and the library is written.
TEST(GaitLibraryStudy, AFailedTaskIsSolvedFromItsGridNeighbour) {
  nlohmann::json e = {
      {"study", "gait_library"},
      {"robot", {{"plugin", "cassie"}}},
      {"solver", {{"plugin", "ipopt"}, {"options", {{"tol", 1e-6}, {"constr_viol_tol", 1e-8}, {"max_iter", 40}}}}},
      {"settings",
       {{"rom", "lip"},
        {"grid", {{"stride_length", {0.0, 0.3}}, {"pelvis_height", {0.8, 1.0}}}},
        {"task", {{"duration", 0.35}}},
        {"trajopt", {{"knots", 8}}},
        {"plot", false}}}};
  const fs::path file = temp_dir() / "continuation.json", out = temp_dir() / "continuation_out";
  std::ofstream(file) << e.dump(2);
  fs::remove_all(out);
  const CliRun r = romopt::test::romopt("run " + file.string() + " --quiet --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto res = nlohmann::json::parse(std::ifstream(out / "result.json"));
  ASSERT_EQ(res["solves"].size(), 4u);
  EXPECT_EQ(res["failed"].get<int>(), 0);
  const auto& s = res["solves"][2];
  EXPECT_NEAR(s["task"]["stride_length"].get<double>(), 0.3, 1e-12);
  EXPECT_NEAR(s["task"]["pelvis_height"].get<double>(), 0.8, 1e-12);
  EXPECT_TRUE(s["solved"].get<bool>());
  EXPECT_EQ(s["start"].get<std::string>().rfind("grid neighbour 0", 0), 0u) << s["start"];
  EXPECT_GE(s["attempts"].get<int>(), 3);  // the first pass's two starts failed
  EXPECT_EQ(romopt::control::GaitLibrary::load((out / "gait_library.json").string()).gaits().size(), 4u);
}
