// The `rom_mpc` controller plugin's contract (it does not walk Cassie yet: docs/control.md):
// it starts on Cassie and plans, refuses a robot it cannot walk, clamps bad commands with a
// message, and its first ticks give finite torques within the limits, with the planner solving.
#include <gtest/gtest.h>

#include <cmath>

#include "romopt/common/error.h"
#include "romopt/control/controller.h"
#include "romopt/plugin/registry.h"
#include "romopt/robot/robot.h"

using namespace romopt;

namespace {
std::shared_ptr<control::Controller> mpc() {
  return plugin::Registry::global().create<control::Controller>("rom_mpc", nlohmann::json::object());
}
}  // namespace

TEST(RomMpc, RefusesARobotWithoutAFloatingBase) {
  auto five = plugin::Registry::global().create<robot::Robot>("five_link", nlohmann::json::object());
  auto c = mpc();
  EXPECT_THROW(c->start({five, sim::Terrain::flat(), five->standing_pose(), Eigen::VectorXd::Zero(five->nv()), 0.0}),
               InputError);
}

TEST(RomMpc, PlansAndGivesFiniteLimitedTorquesOnCassie) {
  auto cassie = plugin::Registry::global().create<robot::Robot>("cassie", nlohmann::json::object());
  // no start phase: the first tick walks (plans) at once
  auto c = plugin::Registry::global().create<control::Controller>("rom_mpc", {{"start_duration", 0.0}});
  const Eigen::VectorXd q0 = cassie->standing_pose();
  const Eigen::VectorXd v0 = Eigen::VectorXd::Zero(cassie->nv());
  c->start({cassie, sim::Terrain::flat(), q0, v0, 0.0});
  control::WalkingCommand bad;
  bad.forward_velocity = 5.0;
  bad.turning_rate = std::nan("");
  const auto check = c->set_command(bad);
  EXPECT_EQ(check.messages.size(), 2u);
  EXPECT_LE(check.applied.forward_velocity, 1.5);
  EXPECT_EQ(check.applied.turning_rate, 0.0);
  Eigen::VectorXd u(cassie->nu());
  for (int k = 0; k < 20; ++k) {
    c->compute(k * c->period(), q0, v0, u);
    ASSERT_TRUE(u.allFinite());
    EXPECT_LE((u.cwiseAbs() - cassie->spec().torque_limit).maxCoeff(), 1e-9);
  }
  const auto tick = c->last_tick();
  EXPECT_FALSE(tick.qp_failed);
  const auto stats = c->statistics();
  EXPECT_GE(stats["planner_solves"].get<int>(), 2);
  EXPECT_EQ(stats["planner_failures"].get<int>(), 0) << stats.dump();
}

TEST(RomMpc, MalformedGainsAreRefusedNamingTheOption) {
  for (const auto& gains : {nlohmann::json{{"rom", {{"Kd", {1.0, 2.0}}}}}, nlohmann::json{{"rom", {{"Kq", {1, 2, 3}}}}},
                            nlohmann::json{{"ankle", {{"W", {1, 2, 3}}}}}}) {
    try {
      plugin::Registry::global().create<control::Controller>("rom_mpc", {{"gains", gains}});
      ADD_FAILURE() << "accepted " << gains.dump();
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("/gains/"), std::string::npos) << e.what();
    }
  }
}

// What the general planner needs is checked with the options (so `validate` refuses it before
// any work): a gait library with touchdown states for the LIP, weights of the ROM's dimension.
TEST(RomMpc, WhatTheGeneralPlannerNeedsIsCheckedWithTheOptions) {
  const std::string src = ROMOPT_SOURCE_DIR;
  const std::vector<std::pair<nlohmann::json, std::string>> bad = {
      {{{"planner_type", "hybrid"}}, "/planner_type"},  // the LIP without lip_gait_library
      {{{"planner_type", "hybrid"}, {"rom", src + "/models/cassie_example5.json"}, {"hybrid_planner", {{"w_y", {1, 2}}}}},
       "/hybrid_planner/w_y"},
      {{{"planner_type", "hybrid"}, {"rom", src + "/models/cassie_example5.json"}, {"hybrid_planner", {{"goal", "x"}}}},
       "/hybrid_planner/goal"},
      {{{"planner_type", "fast"}}, "/planner_type"},
      {{{"impact_adaptation", {0.5, 0.0}}}, "/impact_adaptation"},
      {{{"impact_adaptation", {0.5, 0.0, 1.5}}}, "/impact_adaptation"},
      {{{"impact_adaptation", "x"}}, "/impact_adaptation"},
      {{{"speed_feedback", 1.5}}, "/speed_feedback"},
      {{{"swing_start", "touchdown"}}, "/swing_start"},
      {{{"planner_type", "hybrid"}, {"rom", src + "/models/cassie_example5.json"},
        {"hybrid_planner", {{"first_velocity_weight", -1}}}},
       "/hybrid_planner/first_velocity_weight"}};
  for (const auto& [opt, key] : bad) {
    try {
      plugin::Registry::global().create<control::Controller>("rom_mpc", opt);
      ADD_FAILURE() << "accepted " << opt.dump();
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(plugin::Registry::global().create<control::Controller>(
      "rom_mpc", {{"planner_type", "hybrid"}, {"lip_gait_library", src + "/models/gait_library_cassie_lip.json"}}));
  EXPECT_NO_THROW(plugin::Registry::global().create<control::Controller>("rom_mpc", {{"swing_start", "liftoff"}}));
  for (const nlohmann::json& gains : {nlohmann::json(0.5), nlohmann::json{0.5, 0.0, 0.0}})
    EXPECT_NO_THROW(plugin::Registry::global().create<control::Controller>("rom_mpc", {{"impact_adaptation", gains}}));
}
