// Bullet vs MuJoCo, closed loop: Cassie walks with the LIP under `rom_mpc` (ROM planner + OSC)
// at 0.5 m/s for 10 s in both engines, through the `simulate` study as a user runs it — the same
// experiment with only "simulator": {"plugin": ...} changed (experiments/simulate_cassie_walk.json
// and simulate_cassie_walk_mujoco.json). Both must walk (no fall, speed near the command, a
// periodic gait, no planner or QP failure); the differences are printed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../../../core/study/cli_runner.h"

namespace fs = std::filesystem;

namespace {

nlohmann::json run(const std::string& experiment) {
  const fs::path out = romopt::test::temp_dir("romopt_cross_sim_walk_") / experiment;
  fs::remove_all(out);
  const auto r = romopt::test::romopt("run " + std::string(ROMOPT_SOURCE_DIR) + "/experiments/" + experiment +
                                      ".json --out " + out.string() + " --quiet");
  EXPECT_EQ(r.code, 0) << r.out;
  return nlohmann::json::parse(std::ifstream(out / "result.json"));
}

}  // namespace

TEST(CrossSimWalking, CassieWalksAtHalfAMetrePerSecondInBulletAndInMujoco) {
  const auto b = run("simulate_cassie_walk"), m = run("simulate_cassie_walk_mujoco");
  EXPECT_EQ(m["engine"].get<std::string>().rfind("mujoco", 0), 0u);
  for (const auto* r : {&b, &m}) {
    const auto& x = *r;
    SCOPED_TRACE(x["engine"].get<std::string>());
    EXPECT_FALSE(x["fell"].get<bool>());
    EXPECT_GT(x["min_pelvis_height"].get<double>(), 0.6);
    EXPECT_NEAR(x["speed"]["forward_velocity"].get<double>(), 0.5, 0.1);
    EXPECT_FALSE(x["periodic_gait"].is_null());
    EXPECT_EQ(x["planner_failures"].get<long>(), 0);
    EXPECT_EQ(x["qp_failures"].get<long>(), 0);
  }
  auto num = [](const nlohmann::json& x, const char* a, const char* k) {
    return x[a].is_null() ? NAN : x[a][k].get<double>();
  };
  std::printf("[ walking 10 s, 0.5 m/s ]        %-30s %-30s\n", b["engine"].get<std::string>().c_str(),
              m["engine"].get<std::string>().c_str());
  std::printf("  speed (last 4 s), m/s         %-30.4f %-30.4f\n", num(b, "speed", "forward_velocity"),
              num(m, "speed", "forward_velocity"));
  std::printf("  lateral velocity, m/s         %-30.4f %-30.4f\n", num(b, "speed", "lateral_velocity"),
              num(m, "speed", "lateral_velocity"));
  std::printf("  min pelvis height, m          %-30.4f %-30.4f\n", b["min_pelvis_height"].get<double>(),
              m["min_pelvis_height"].get<double>());
  std::printf("  stride length, m              %-30.4f %-30.4f\n", num(b, "periodic_gait", "stride_length"),
              num(m, "periodic_gait", "stride_length"));
  std::printf("  torque cost per s, N^2 m^2    %-30.0f %-30.0f\n", num(b, "periodic_gait", "torque_cost_per_second"),
              num(m, "periodic_gait", "torque_cost_per_second"));
  std::printf("  footsteps                     %-30zu %-30zu\n", b["footsteps"].size(), m["footsteps"].size());
  std::printf("  real-time factor (cpu)        %-30.2f %-30.2f\n", b["real_time_factor_cpu"].get<double>(),
              m["real_time_factor_cpu"].get<double>());
}
