// The `vector_field` study through the CLI: for the LIP (lip_rom on Cassie and on the planar five-link
// robot) the sampled g equals the closed form g·(x/z, y/z, 0) at every grid point, the compared
// LIP field equals it and the difference is zero; files and schema; input errors name their JSON
// pointer.
#include <gtest/gtest.h>

#include <cmath>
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

constexpr double kG = 9.80665;

fs::path temp_dir() { return romopt::test::temp_dir("romopt_vector_field_test_"); }

std::string write(const json& e, const std::string& name) {
  const fs::path p = temp_dir() / name;
  std::ofstream(p) << e.dump(2);
  return p.string();
}

json result(const fs::path& dir) { return json::parse(std::ifstream(dir / "result.json")); }

int csv_lines(const fs::path& p) {
  std::ifstream f(p);
  std::string line;
  int n = 0;
  while (std::getline(f, line)) ++n;
  return n;
}

}  // namespace

TEST(VectorFieldStudy, LipOnCassieIsTheClosedForm) {
  const json e = {{"study", "vector_field"},
                  {"robot", {{"plugin", "cassie"}}},
                  {"settings",
                   {{"rom", "lip"},
                    {"lip", {{"embedding_order", 1}, {"dynamics_order", 2}}},
                    {"y", {0.0, -0.2}},
                    {"x_range", {-0.3, 0.2}},
                    {"z_range", {0.7, 1.0}},
                    {"grid", {5, 4}},
                    {"ydot", {0.3, -0.1, 0.05}},
                    {"plot", false}}}};
  const fs::path out = temp_dir() / "cassie";
  fs::remove_all(out);
  const CliRun r = cli("run " + write(e, "cassie.json") + " --quiet --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const json a = result(out);
  EXPECT_EQ(a["schema"], "romopt.vector_field/1");
  EXPECT_EQ(a["rom"]["n_y"], 3);
  EXPECT_EQ(a["compare"]["kind"], "lip_closed_form");
  EXPECT_EQ(a["coordinates"], json({{"x", 0}, {"y", 1}, {"z", 2}}));
  ASSERT_EQ(a["x"].size(), 5u);
  ASSERT_EQ(a["z"].size(), 4u);
  EXPECT_DOUBLE_EQ(a["x"][0].get<double>(), -0.3);
  EXPECT_DOUBLE_EQ(a["z"][3].get<double>(), 1.0);
  ASSERT_EQ(a["slices"].size(), 2u);
  for (const auto& s : a["slices"]) {
    const double y = s["y"].get<double>();
    for (std::size_t j = 0; j < 4; ++j)
      for (std::size_t i = 0; i < 5; ++i) {
        const double x = a["x"][i].get<double>(), z = a["z"][j].get<double>();
        EXPECT_NEAR(s["rom"]["gx"][j][i].get<double>(), kG * x / z, 1e-12);
        EXPECT_NEAR(s["rom"]["gy"][j][i].get<double>(), kG * y / z, 1e-12);
        EXPECT_NEAR(s["rom"]["gz"][j][i].get<double>(), 0.0, 1e-12);
        EXPECT_NEAR(s["compare"]["gx"][j][i].get<double>(), kG * x / z, 1e-12);
        EXPECT_NEAR(s["difference"]["gx"][j][i].get<double>(), 0.0, 1e-12);
        EXPECT_NEAR(s["difference"]["gz"][j][i].get<double>(), 0.0, 1e-12);
      }
    for (const auto& zx : s["rom"]["zero_gx_x"]) EXPECT_NEAR(zx.get<double>(), 0.0, 1e-12);  // the LIP: g_x = 0 at x = 0
    EXPECT_NEAR(s["difference"]["max_norm"].get<double>(), 0.0, 1e-12);
  }
  EXPECT_EQ(csv_lines(out / "vector_field.csv"), 1 + 2 * 5 * 4);
  EXPECT_TRUE(fs::exists(out / "experiment.json"));
}

TEST(VectorFieldStudy, PlanarLipAndPlots) {
  const json e = {{"study", "vector_field"},
                  {"robot", {{"plugin", "five_link"}}},
                  {"settings", {{"rom", "lip"}, {"grid", {4, 3}}, {"z_range", {0.5, 0.8}}, {"plot", true}}}};
  const fs::path out = temp_dir() / "planar";
  fs::remove_all(out);
  const CliRun r = cli("run " + write(e, "planar.json") + " --quiet --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const json a = result(out);
  EXPECT_EQ(a["rom"]["n_y"], 2);
  EXPECT_EQ(a["coordinates"], json({{"x", 0}, {"y", -1}, {"z", 1}}));
  ASSERT_EQ(a["slices"].size(), 1u);
  const auto& s = a["slices"][0];
  EXPECT_TRUE(s["y"].is_null());
  for (std::size_t j = 0; j < 3; ++j)
    for (std::size_t i = 0; i < 4; ++i) {
      const double x = a["x"][i].get<double>(), z = a["z"][j].get<double>();
      EXPECT_NEAR(s["rom"]["gx"][j][i].get<double>(), kG * x / z, 1e-12);
      EXPECT_NEAR(s["rom"]["gz"][j][i].get<double>(), 0.0, 1e-12);
    }
  // the plots are a view: present when matplotlib is
  if (fs::exists("/usr/bin/python3")) {
    EXPECT_TRUE(fs::exists(out / "vector_field.png"));
    EXPECT_TRUE(fs::exists(out / "vector_field_magnitude.png"));
  }
}

TEST(VectorFieldStudy, InputErrorsNameTheirPointer) {
  json e = {{"study", "vector_field"}, {"settings", {{"rom", "lip"}, {"plot", false}}}};
  CliRun r = cli("run " + write(e, "norobot.json") + " --quiet --out " + (temp_dir() / "x").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("/settings/rom"), std::string::npos) << r.out;
  e["settings"]["rom"] = "no/such/rom.json";
  r = cli("run " + write(e, "nofile.json") + " --quiet --out " + (temp_dir() / "y").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("not found"), std::string::npos) << r.out;
  e = {{"study", "vector_field"},
       {"robot", {{"plugin", "cassie"}}},
       {"settings", {{"rom", "lip"}, {"coordinates", {0, 1, 7}}, {"plot", false}}}};
  r = cli("run " + write(e, "coords.json") + " --quiet --out " + (temp_dir() / "z").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("/settings/coordinates"), std::string::npos) << r.out;
}
