// The `rom_mpc` controller plugin's contract, tick by tick (its walks are in rom_mpc_walking_test
// and rom_mpc_claims_test): it starts on Cassie and plans, refuses a robot it cannot walk, clamps
// bad commands with a message, its first ticks give finite torques within the limits with the
// planner solving, and the swing foot's spline starts where swing_start says.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <vector>

#include "romopt/common/error.h"
#include "romopt/io/json_file.h"
#include "romopt/control/controller.h"
#include "romopt/multibody/multibody.h"
#include "romopt/plugin/registry.h"
#include "romopt/robot/robot.h"
#include "temp_dir.h"

using namespace romopt;

namespace {
std::shared_ptr<control::Controller> mpc() {
  return plugin::Registry::global().create<control::Controller>("rom_mpc", nlohmann::json::object());
}
}  // namespace

TEST(RomMpc, RefusesARobotWithoutAFloatingBase) {
  auto five = plugin::Registry::global().create<robot::Robot>("five_link", nlohmann::json::object());
  auto c = mpc();
  EXPECT_THROW(c->start({five, terrain::Terrain::flat(), five->standing_pose(), Eigen::VectorXd::Zero(five->nv()), 0.0}),
               InputError);
}

TEST(RomMpc, PlansAndGivesFiniteLimitedTorquesOnCassie) {
  auto cassie = plugin::Registry::global().create<robot::Robot>("cassie", nlohmann::json::object());
  // no start phase: the first tick walks (plans) at once
  auto c = plugin::Registry::global().create<control::Controller>("rom_mpc", {{"start_duration", 0.0}});
  const Eigen::VectorXd q0 = cassie->standing_pose();
  const Eigen::VectorXd v0 = Eigen::VectorXd::Zero(cassie->nv());
  c->start({cassie, terrain::Terrain::flat(), q0, v0, 0.0});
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

// What the tick reports for the viewer's overlays: NaN in the start phase (no plan yet), then the
// measured y as a world point (for the LIP, y = CoM − stance foot: the CoM itself, in left and in
// right stance) and the planned landing point of the swing foot, on the ground beside the stance
// foot within the planners' step bounds. Under both planners.
TEST(RomMpc, TheTickReportsTheRomYAndTheSwingTargetOnceAPlanExists) {
  const std::string src = ROMOPT_SOURCE_DIR;
  auto cassie = plugin::Registry::global().create<robot::Robot>("cassie", nlohmann::json::object());
  const Eigen::VectorXd q0 = cassie->standing_pose();
  const Eigen::VectorXd v0 = Eigen::VectorXd::Zero(cassie->nv());
  const auto& model = cassie->model();
  multibody::Data<double> d(model);
  multibody::forwardKinematics<double>(model, d, q0);
  const Eigen::Vector3d com = multibody::centerOfMass(model, d);
  auto foot = [&](int f) {  // the foot's reference point: the mean of its contact points
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (const auto& pt : cassie->spec().feet[f].points)
      p += multibody::pointPosition(model, d, model.frameId(pt.frame), Eigen::Vector3d(pt.point));
    return Eigen::Vector3d(p / static_cast<double>(cassie->spec().feet[f].points.size()));
  };
  // The general planner's right-stance y is the mirrored configuration's (CoM − foot), mirrored
  // back: Cassie's model is not exactly symmetric, so that is the mirrored robot's CoM reflected,
  // 0.3 mm from the CoM (a y not un-mirrored would be 0.26 m off, beyond the other foot).
  const Eigen::Vector3d com_mirrored = [&] {
    multibody::Data<double> dm(model);
    multibody::forwardKinematics<double>(model, dm, cassie->mirror_q(q0));
    const Eigen::Vector3d c = multibody::centerOfMass(model, dm);
    return Eigen::Vector3d(c.x(), -c.y(), c.z());
  }();
  const int left = cassie->spec().feet[0].name.find("left") != std::string::npos ? 0 : 1;
  const double start = 0.05, stride = 0.35;
  for (const nlohmann::json& options :
       {nlohmann::json{{"start_duration", start}},
        nlohmann::json{{"start_duration", start}, {"planner_type", "hybrid"},
                       {"lip_gait_library", src + "/models/gait_library_cassie_lip.json"}}}) {
    SCOPED_TRACE(options.dump());
    auto c = plugin::Registry::global().create<control::Controller>("rom_mpc", options);
    c->start({cassie, terrain::Terrain::flat(), q0, v0, 0.0});
    Eigen::VectorXd u(cassie->nu());
    c->compute(0.0, q0, v0, u);  // the start phase: no plan
    EXPECT_TRUE(c->last_tick().rom_y_world.array().isNaN().all());
    EXPECT_TRUE(c->last_tick().swing_target.array().isNaN().all());
    // the first stride (left stance), then the second (right stance)
    const bool hybrid = options.contains("planner_type");
    for (const auto& [t, stance] : {std::pair{start, left}, std::pair{start + stride + 0.01, 1 - left}}) {
      SCOPED_TRACE("t = " + std::to_string(t));
      c->compute(t, q0, v0, u);
      const auto tick = c->last_tick();
      ASSERT_FALSE(tick.planner_failed);
      ASSERT_TRUE(tick.rom_y_world.allFinite());
      ASSERT_TRUE(tick.swing_target.allFinite());
      const Eigen::Vector3d want = hybrid && stance != left ? com_mirrored : com;
      EXPECT_LT((tick.rom_y_world - want).norm(), 1e-6) << tick.rom_y_world.transpose() << " vs " << want.transpose();
      // within the planners' step bounds (both: |x| ≤ 0.6, width in [0.1, 0.6]; the standing
      // pose's heading is 0), on the ground, toward the swing foot's side
      const Eigen::Vector3d sf = foot(stance), to = tick.swing_target - sf, side = foot(1 - stance) - sf;
      const double width = std::abs(to.y()), tol = 1e-3;  // the solvers' constraint tolerance
      EXPECT_LT(std::abs(tick.swing_target.z()), 0.03) << tick.swing_target.transpose();
      EXPECT_LE(std::abs(to.x()), 0.6 + tol) << tick.swing_target.transpose() << " vs stance foot " << sf.transpose();
      EXPECT_GE(width, 0.1 - tol) << tick.swing_target.transpose() << " vs stance foot " << sf.transpose();
      EXPECT_LE(width, 0.6 + tol) << tick.swing_target.transpose() << " vs stance foot " << sf.transpose();
      EXPECT_GT(to.y() * side.y(), 0.0) << tick.swing_target.transpose();
    }
  }
}

// swing_start: with "liftoff" the swing spline starts at the blend's end from where the foot is
// then, at rest, so the swing foot's tracking error there is nil; with "stride" (the default) the
// spline started at the stride's start, so at the blend's end it already asks the foot to be up
// and rising (a clamped cubic to a 0.1 m apex over the stride: over a millimetre after 0.03 s). The
// robot stands still at q0, so the foot has not moved since the stride began.
TEST(RomMpc, ALiftoffSwingStartsItsSplineFromTheFootAtTheBlendsEnd) {
  auto cassie = plugin::Registry::global().create<robot::Robot>("cassie", nlohmann::json::object());
  const Eigen::VectorXd q0 = cassie->standing_pose();
  const Eigen::VectorXd v0 = Eigen::VectorXd::Zero(cassie->nv());
  const double start = 0.05, blend = 0.03;
  // the swing foot's tracking error at the last of the ticks at start + each of `after`
  auto swing_error = [&](const std::string& swing_start, std::vector<double> after) {
    auto c = plugin::Registry::global().create<control::Controller>(
        "rom_mpc", {{"start_duration", start}, {"blend_time", blend}, {"swing_start", swing_start}});
    c->start({cassie, terrain::Terrain::flat(), q0, v0, 0.0});
    Eigen::VectorXd u(cassie->nu());
    c->compute(0.0, q0, v0, u);
    c->compute(start, q0, v0, u);  // the first stride begins: plan, spline (for "stride")
    for (double a : after) c->compute(start + a, q0, v0, u);
    double e = std::numeric_limits<double>::quiet_NaN();
    int swings = 0;
    for (const auto& te : c->last_tick().tracking)
      if (te.output.size() > 6 && te.output.compare(te.output.size() - 6, 6, " swing") == 0) e = te.error, ++swings;
    EXPECT_EQ(swings, 1) << swing_start;
    return e;
  };
  const double past = blend + 0.002;  // the first tick past the blend
  EXPECT_LT(swing_error("liftoff", {past}), 1e-9);
  EXPECT_GT(swing_error("stride", {past}), 1e-3);
  // 50 ms on, the lift-off spline too asks the standing foot to be up
  EXPECT_GT(swing_error("liftoff", {past, past + 0.05}), 1e-3);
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

// The general planner's library check reads each file once per version: the same options checked
// again see a file changed since (an evaluate study checks them for every task, the files are
// megabytes). A ROM file given as gait_library without a library of its own is refused by name.
TEST(RomMpc, TheLibraryCheckSeesAFileChangedBetweenChecks) {
  const std::string src = ROMOPT_SOURCE_DIR;
  const std::filesystem::path lib = romopt::test::temp_dir("rom_mpc_library_") / "lib.json";
  const nlohmann::json good = io::read_json_file(src + "/models/gait_library_cassie_lip.json");
  nlohmann::json stripped = good;
  for (auto& g : stripped["gaits"]) g.erase("touchdown");
  const nlohmann::json options = {{"planner_type", "hybrid"}, {"lip_gait_library", lib.string()}};
  auto error = [&] {
    try {
      plugin::Registry::global().create<control::Controller>("rom_mpc", options);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  std::ofstream(lib) << stripped.dump();
  EXPECT_NE(error().find("touchdown"), std::string::npos);
  std::ofstream(lib) << good.dump();  // another size: another version of the file
  EXPECT_EQ(error(), "");
  std::ofstream(lib) << stripped.dump();
  EXPECT_NE(error().find("touchdown"), std::string::npos);
  const nlohmann::json rom_as_library = {{"planner_type", "hybrid"}, {"gait_library", src + "/models/cassie_example5_cl_0.json"}};
  nlohmann::json bare = io::read_json_file(src + "/models/cassie_example5_cl_0.json");
  bare["metadata"].erase("gait_library");
  const std::filesystem::path rom = romopt::test::temp_dir("rom_mpc_library_") / "rom.json";
  std::ofstream(rom) << bare.dump();
  try {
    plugin::Registry::global().create<control::Controller>("rom_mpc", {{"planner_type", "hybrid"}, {"gait_library", rom.string()}});
    ADD_FAILURE() << "a ROM file without a library accepted as gait_library";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/gait_library"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("carries none"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(plugin::Registry::global().create<control::Controller>("rom_mpc", rom_as_library));
}

// plan_delay: a plan is tracked only from plan_delay after the state it was planned from, the one
// before it until then, so the tracked plan's age stays within [delay, delay + replan_period];
// without a delay each plan is tracked in the tick that made it. Under both planners, standing at
// q0 and re-planning every 10 ms at 1 kHz for 0.1 s.
TEST(RomMpc, APlanDelayTracksEachPlanFromItsArrival) {
  const std::string src = ROMOPT_SOURCE_DIR;
  auto cassie = plugin::Registry::global().create<robot::Robot>("cassie", nlohmann::json::object());
  const Eigen::VectorXd q0 = cassie->standing_pose();
  const Eigen::VectorXd v0 = Eigen::VectorXd::Zero(cassie->nv());
  for (const nlohmann::json& base :
       {nlohmann::json{{"start_duration", 0.0}},
        nlohmann::json{{"start_duration", 0.0}, {"planner_type", "hybrid"},
                       {"lip_gait_library", src + "/models/gait_library_cassie_lip.json"}}}) {
    for (const double delay : {0.0, 0.025}) {
      nlohmann::json options = base;
      options["plan_delay"] = delay;
      SCOPED_TRACE(options.dump());
      auto c = plugin::Registry::global().create<control::Controller>("rom_mpc", options);
      c->start({cassie, terrain::Terrain::flat(), q0, v0, 0.0});
      Eigen::VectorXd u(cassie->nu());
      int first_tracked = -1;
      for (int k = 0; k <= 100; ++k) {
        c->compute(k * 1e-3, q0, v0, u);
        ASSERT_FALSE(c->last_tick().planner_failed);
        if (first_tracked < 0 && c->last_tick().swing_target.allFinite()) first_tracked = k;
      }
      EXPECT_EQ(first_tracked, static_cast<int>(std::lround(delay * 1e3)));
      const auto age = c->statistics()["plan_age"];
      ASSERT_TRUE(age.is_object()) << c->statistics().dump();
      EXPECT_NEAR(age["min"].get<double>(), delay, 1e-9);
      EXPECT_NEAR(age["max"].get<double>(), delay + 0.009, 1e-9);
    }
  }
  auto refuse = [&](const nlohmann::json& o) {
    try {
      plugin::Registry::global().create<control::Controller>("rom_mpc", o, "e.json:/controller");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(refuse({{"plan_delay", -0.01}}).find("/controller/options/plan_delay"), std::string::npos);
}
