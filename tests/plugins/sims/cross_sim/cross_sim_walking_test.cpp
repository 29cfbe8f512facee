// Bullet vs MuJoCo, closed loop: Cassie walks with the LIP under `rom_mpc` (ROM planner + OSC)
// at 0.5 m/s for 10 s in both engines, through the `simulate` study as a user runs it — the same
// experiment with only "simulator": {"plugin": ...} changed (experiments/simulate_cassie_walk.json
// and simulate_cassie_walk_mujoco.json). Both must walk (no fall, speed near the command, a
// periodic gait, no planner or QP failure), and walk alike: the forward speed, the step length and
// width over the periodic window, the pelvis height, the number of footsteps and the torque cost
// per second of one engine within tolerances of the other's (see kCross below); the differences
// are printed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_runner.h"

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

// The engines run the same model, controller and 2 kHz semi-implicit time step; they differ in the
// contact model (Bullet: rigid contacts, positional friction anchors, a sequential-impulse solver;
// MuJoCo: soft contacts with a 5 ms time constant that let the toes sink a fraction of a
// millimetre, an elliptic friction cone, a Newton solver and a no-slip pass) and in the Cassie
// rods (a Bullet constraint, a soft MuJoCo equality). The closed loop absorbs most of it: the
// planner steers both to the commanded speed with the same step timing. What is left shows in
// where the feet land and in the touchdown transients, and that sets the tolerances:
struct CrossTolerances {
  // The planner sets the speed. 0.01 m/s (2 % of the command) is 3.5 mm of travel per 0.35 s
  // step: a few times the sub-millimetre sinking and creep by which a soft and a rigid contact can
  // differ in where a stance foot stays, and less than a real error in one engine moves it: a
  // MuJoCo friction of 0.3 instead of 0.8, a Bullet without the rotor inertia, or MuJoCo's own
  // contact defaults (4x softer) each move the speed by more.
  // The step length is the speed times the step period (the same FSM timing in both), so its
  // tolerance is this one times the period.
  double forward_speed = 0.01;  // m/s
  // The swing foot goes where the LIP's capture point is, √(h/g) ≈ 0.32 s times the lateral
  // velocity, and MuJoCo's contact settings alone (friction cone, softness, no-slip pass) change
  // Cassie's lateral velocity by up to 0.05 m/s (docs/notes/2026-12-components.md, "Simulators:
  // MuJoCo vs Bullet"): 0.016 m. A Bullet friction of 0.3 widens the steps by more.
  double step_width = 0.016;  // m
  // The operational-space controller holds the same pelvis height in both; the engines differ by
  // the ground penetration (MuJoCo's toes sink about 0.15 mm under the standing weight and a few
  // times that under touchdown forces; Bullet's not at all) and the rods' compliance
  // (micrometres). 2 mm is several times that, and less than a 4x softer contact lowers the
  // pelvis by.
  double pelvis_height = 0.002;  // m, the lowest, and the mean at touchdown in the window
  // Σu² is dominated by the stance leg holding the weight and driving the same planned motion,
  // the same in both. The engines change the touchdown: a soft contact spreads the impact over its
  // 5 ms time constant, a rigid one takes it at once, and the controller's response to it fills a
  // small part of each step. 1 % of the cost leaves that part tens of percent of room; a MuJoCo
  // friction of 0.3 (the feet slip, the controller works against it) costs more than that.
  double torque_cost_relative = 0.01;
  // The FSM touches down every 0.35 s in both; the count can differ by one at the ends of the run,
  // more only if a foot lands early or late (a missing rotor inertia adds four).
  long footsteps = 1;
};
constexpr CrossTolerances kCross;

double mean_touchdown_pelvis_height(const nlohmann::json& x) {
  const auto& g = x["periodic_gait"];
  const int first = g["first_footstep"].get<int>(), last = g["last_footstep"].get<int>();
  double h = 0;
  for (int i = first; i <= last; ++i) h += x["footsteps"][i]["pelvis_height"].get<double>();
  return h / (last - first + 1);
}

/// The mean time between touchdowns in the periodic window (the FSM's period, give or take the
/// instant a foot is detected on the ground).
double step_period(const nlohmann::json& x) {
  const auto& g = x["periodic_gait"];
  return (g["t_end"].get<double>() - g["t_begin"].get<double>()) /
         (g["last_footstep"].get<int>() - g["first_footstep"].get<int>());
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
  std::printf("  step width, m                 %-30.4f %-30.4f\n", num(b, "periodic_gait", "side_step"),
              num(m, "periodic_gait", "side_step"));
  std::printf("  footsteps                     %-30zu %-30zu\n", b["footsteps"].size(), m["footsteps"].size());
  std::printf("  real-time factor (cpu)        %-30.2f %-30.2f\n", b["real_time_factor_cpu"].get<double>(),
              m["real_time_factor_cpu"].get<double>());

  // Bullet against MuJoCo (kCross)
  ASSERT_FALSE(b["periodic_gait"].is_null() || m["periodic_gait"].is_null());
  const auto& gb = b["periodic_gait"];
  const auto& gm = m["periodic_gait"];
  EXPECT_NEAR(b["speed"]["forward_velocity"].get<double>(), m["speed"]["forward_velocity"].get<double>(),
              kCross.forward_speed);
  EXPECT_NEAR(gb["stride_length"].get<double>(), gm["stride_length"].get<double>(),
              kCross.forward_speed * 0.5 * (step_period(b) + step_period(m)));
  EXPECT_NEAR(gb["side_step"].get<double>(), gm["side_step"].get<double>(), kCross.step_width);
  EXPECT_NEAR(b["min_pelvis_height"].get<double>(), m["min_pelvis_height"].get<double>(), kCross.pelvis_height);
  std::printf("  pelvis at touchdown, m        %-30.4f %-30.4f\n", mean_touchdown_pelvis_height(b),
              mean_touchdown_pelvis_height(m));
  EXPECT_NEAR(mean_touchdown_pelvis_height(b), mean_touchdown_pelvis_height(m), kCross.pelvis_height);
  const double cb = gb["torque_cost_per_second"].get<double>(), cm = gm["torque_cost_per_second"].get<double>();
  EXPECT_LE(std::abs(cb - cm), kCross.torque_cost_relative * std::max(cb, cm));
  EXPECT_LE(std::labs(static_cast<long>(b["footsteps"].size()) - static_cast<long>(m["footsteps"].size())),
            kCross.footsteps);
}
