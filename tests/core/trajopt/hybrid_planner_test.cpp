// The general-ROM planner on Cassie: from a state of the ROM's own optimal gait it plans that
// gait again (its footstep and ROM output), with the LIP it agrees with the CoM planner, and on
// recorded closed-loop states its damped Hessian and best-point acceptance do what they claim.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <chrono>
#include <fstream>
#include <iostream>
#include <sstream>

#include "romopt/common/error.h"
#include "romopt/control/gait_library.h"
#include "romopt/control/rom_planner.h"
#include "romopt/control/walking_fsm.h"
#include "romopt/plugin/registry.h"
#include "romopt/trajopt/gait_library.h"
#include "romopt/trajopt/hybrid_planner.h"
#include "romopt/trajopt/lip_rom.h"
#include "romopt/multibody/multibody.h"

namespace {

using namespace romopt;
using namespace romopt::trajopt;
using control::Side;

struct Fixture {
  std::shared_ptr<const robot::Robot> robot = plugin::Registry::global().create<robot::Robot>("cassie");
  std::shared_ptr<const rom::Rom> rom = std::make_shared<const rom::Rom>(lip_rom(*robot, {2, 2, rom::Trainable::kBoth}));
  std::shared_ptr<const control::GaitLibrary> library;
  Fixture() {
    WalkingOptions opt;
    opt.knots = 8;
    auto solver = plugin::Registry::global().create<optim::NlpSolver>(
        "ipopt", {{"tol", 1e-6}, {"constr_viol_tol", 1e-8}, {"max_iter", 500}, {"print_level", 0}});
    const GaitGrid grid =
        read_gait_grid({{"stride_length", {0.1, 0.2}}}, {{"pelvis_height", 0.9}, {"duration", 0.35}}, "test");
    nlohmann::json solves;
    auto lib = build_gait_library(robot, rom, opt, *solver, grid, true, solves);
    if (lib) library = std::make_shared<const control::GaitLibrary>(*lib);
  }
};

const Fixture& fixture() {
  static Fixture f;
  return f;
}

/// The state right after the gait's touchdown: the landed (right) foot becomes the stance foot.
HybridPlannerInput after_touchdown(const control::Gait& g, double speed) {
  HybridPlannerInput in;
  in.q = g.q_touchdown;
  in.q.segment<4>(3).normalize();
  in.v = g.v_plus;
  in.stance = Side::kRight;
  in.forward_velocity = speed;
  in.pelvis_height = 0.9;
  return in;
}

TEST(HybridPlanner, ReplansTheRomsOwnGait) {
  const Fixture& f = fixture();
  ASSERT_TRUE(f.library) << "the gait library's trajectory optimizations failed";
  const control::Gait g = f.library->at({0.2, 0.0, 0.0, 0.9});
  ASSERT_TRUE(g.has_rom_output() && g.has_touchdown());
  HybridPlanner planner(f.robot, f.rom, f.library, HybridPlannerOptions{});
  const HybridPlannerInput in = after_touchdown(g, 0.2 / 0.35);
  HybridPlan plan;
  const optim::NlpResult r = planner.plan(in, plan);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_TRUE(plan.valid);
  // the first footstep: the gait's step from the new (right) stance foot, mirrored
  const Eigen::Vector3d foot = planner.problem().foot_centre(planner.problem().foot(Side::kRight), in.q);
  const Eigen::Vector3d target = foot + Eigen::Vector3d(g.step.x(), -g.step.y(), 0.0);
  EXPECT_LT((plan.footsteps[0] - target).head<2>().norm(), 0.015);
  // the ROM state along the first stride: the gait's to the planner's 4-knot collocation of the
  // LIP against the trajectory optimization's 8 knots (the ROM holds there only at the knots)
  const Eigen::MatrixXd dz = plan.z[0] - plan.parameters.z_reg.leftCols(planner.options().knots_per_stride);
  EXPECT_LT(dz.topRows(3).cwiseAbs().maxCoeff(), 0.01);
  EXPECT_LT(dz.bottomRows(3).cwiseAbs().maxCoeff(), 0.05);
  // warm from its own solution: nothing left to do
  HybridPlan again;
  const optim::NlpResult r2 = planner.plan(in, again);
  ASSERT_TRUE(r2.ok());
  EXPECT_LE(r2.iterations, 1);
  EXPECT_LT((again.footsteps[0] - plan.footsteps[0]).norm(), 1e-3);
}

}  // namespace


namespace {
// With the LIP, the general planner and the CoM planner plan the same ROM toward the same gait;
// they differ in what they add: the CoM planner's impact-free touchdown and footstep/goal terms,
// the general planner's full-order impact and touchdown state.
TEST(HybridPlanner, AgreesWithTheComPlannerOnTheLip) {
  const Fixture& f = fixture();
  ASSERT_TRUE(f.library);
  const control::Gait g = f.library->at({0.2, 0.0, 0.0, 0.9});
  const HybridPlannerInput in = after_touchdown(g, 0.2 / 0.35);
  HybridPlanner hybrid(f.robot, f.rom, f.library, HybridPlannerOptions{});
  HybridPlan hp;
  ASSERT_TRUE(hybrid.plan(in, hp).ok());

  control::RomPlannerOptions co;
  co.stride_duration = 0.35;
  co.regularization = "gait";
  control::RomPlanner com(*f.rom, co);
  com.set_gait_library(f.library);
  const auto& model = f.robot->model();
  multibody::Data<double> d(model);
  multibody::forwardKinematics<double>(model, d, in.q, in.v);
  const Eigen::Vector3d foot = hybrid.problem().foot_centre(hybrid.problem().foot(Side::kRight), in.q);
  control::PlannerInput ci;
  ci.stance = Side::kRight;
  ci.stance_foot = foot;
  ci.z0.resize(6);
  ci.z0 << multibody::centerOfMass<double>(model, d) - foot, multibody::centerOfMassVelocity<double>(model, d);
  ci.command.vx = in.forward_velocity;
  ci.command.pelvis_height = 0.9;
  const control::PlannerResult cr = com.plan(ci);
  ASSERT_TRUE(cr.ok()) << cr.message;
  const control::RomPlan& cp = com.plan();
  const Eigen::Vector3d step_com = cp.next_footstep(), step_hyb = hp.footsteps[0];
  const Eigen::MatrixXd& zc = cp.strides[0].z;
  const Eigen::MatrixXd& zh = hp.z[0];
  std::cout << "footstep: CoM planner " << step_com.transpose() << ", general " << step_hyb.transpose() << "\n"
            << "touchdown z: CoM planner " << zc.col(zc.cols() - 1).transpose() << "\n             general     "
            << zh.col(zh.cols() - 1).transpose() << "\n";
  // The first stride is the LIP from the same measured state in both (no input), so its end agrees
  // to the collocation's accuracy when the general planner's embedding of the measured full state
  // is the CoM planner's z0; the footstep differs by what the planners add (impact, terms): 4 mm
  // here, a fifth of the OSC's swing-foot tracking error (2 cm max in the closed-loop walks).
  EXPECT_LT((step_com - step_hyb).head<2>().norm(), 0.01);
  EXPECT_LT((zc.col(zc.cols() - 1) - zh.col(zh.cols() - 1)).norm(), 5e-3);
}
}  // namespace

namespace {
// Recorded states of a closed-loop walk replanned every 10 ms as rom_mpc replans them (the data
// file's header says where they come from). On them the cost-only Hessian's iteration cycles at
// the contact release (0.04 s into a stride) until the iteration limit; the options that stop it
// are checked against that.
struct ReplayOutcome {
  int plans = 0, failures = 0, at_limit = 0;  ///< at_limit: plans that used every iteration
  double longest = 0.0;                          ///< the longest plan's last solve's wall time, s
  double longest_plan = 0.0;                     ///< the longest plan() call, every solve in it, s
  int retries_without_time = 0;                  ///< failures whose cold retry had no budget left
  int most_iterations_after_first = 0;
  double worst_accepted_violation = 0.0;
};

ReplayOutcome replay_recorded_walk(const nlohmann::json& options) {
  auto robot = plugin::Registry::global().create<robot::Robot>("cassie");
  const std::string rom_file = std::string(ROMOPT_SOURCE_DIR) + "/models/cassie_example5.json";
  auto rom = std::make_shared<const rom::Rom>(rom::Rom::load(rom_file));
  auto library = std::make_shared<const control::GaitLibrary>(control::GaitLibrary::load(rom_file));
  HybridPlanner planner(robot, rom, library, HybridPlannerOptions::from_json(options));
  std::ifstream in(std::string(ROMOPT_SOURCE_DIR) + "/tests/core/trajopt/data/walk_1_5_soft_start_states.csv");
  EXPECT_TRUE(in.good());
  std::string line;
  while (std::getline(in, line) && line.rfind("#", 0) == 0) {
  }  // the header's comment lines, then the column names
  const control::WalkingFsm fsm(0.35, Side::kLeft, 0.4);
  const int nq = robot->nq(), nv = robot->nv(), max_iter = planner.options().solver_options.value("max_iter", 100);
  ReplayOutcome out;
  while (std::getline(in, line)) {
    std::vector<double> x;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) x.push_back(std::stod(c));
    EXPECT_EQ(static_cast<int>(x.size()), 2 + nq + nv);
    const control::WalkingFsmState st = fsm.state(x[0]);
    HybridPlannerInput hi;
    hi.q = Eigen::Map<const Eigen::VectorXd>(&x[2], nq);
    hi.v = Eigen::Map<const Eigen::VectorXd>(&x[2 + nq], nv);
    hi.stance = st.stance;
    hi.time_in_stride = st.time_in_stride;
    hi.forward_velocity = x[1];
    hi.pelvis_height = 1.0;
    hi.ground_offset = planner.problem().foot_centre(planner.problem().foot(st.stance), hi.q).z();
    HybridPlan plan;
    const auto t0 = std::chrono::steady_clock::now();
    const optim::NlpResult r = planner.plan(hi, plan);
    out.longest_plan =
        std::max(out.longest_plan, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    out.retries_without_time += r.message.find("no time left") != std::string::npos;
    out.failures += !r.ok();
    out.at_limit += r.iterations >= max_iter;
    out.longest = std::max(out.longest, r.wall_time);
    if (out.plans > 0) out.most_iterations_after_first = std::max(out.most_iterations_after_first, r.iterations);
    if (r.ok()) out.worst_accepted_violation = std::max(out.worst_accepted_violation, planner.problem().worst_violation(r.x).size);
    ++out.plans;
  }
  return out;
}

const nlohmann::json kTrackSettings = {{"first_velocity_weight", 10}};

TEST(HybridPlanner, WithoutDampingTheRecordedWalkCyclesToTheIterationLimit) {
  const ReplayOutcome o = replay_recorded_walk(kTrackSettings);
  EXPECT_EQ(o.plans, 41);
  EXPECT_GE(o.at_limit, 2);   // 2.54 s (its last iterate feasible, accepted) and 2.89 s (not)
  EXPECT_GE(o.failures, 1);
}

TEST(HybridPlanner, ADampedCostHessianConvergesOnTheRecordedWalk) {
  nlohmann::json o = kTrackSettings;
  o["hessian_damping"] = 0.03;
  const ReplayOutcome r = replay_recorded_walk(o);
  EXPECT_EQ(r.plans, 41);
  EXPECT_EQ(r.failures, 0);
  EXPECT_EQ(r.at_limit, 0);
  EXPECT_LE(r.most_iterations_after_first, 20);  // warm-started plans: a few iterations each
  EXPECT_LE(r.worst_accepted_violation, 1e-3);
}

// The cold retry (options' retry "cold") re-solves only a failed warm-started plan: on the damped
// walk, where no plan fails, it changes nothing. It is no stand-in for the damping: without it
// the cost-only Hessian cycles to the limit from the gait's point too (the failure at 2.89 s
// stays). Where it helps, on the track: RomMpcClaims.AColdRetryPlansTheTracksWarmStartFailure.
TEST(HybridPlanner, AColdRetryChangesOnlyFailedPlans) {
  nlohmann::json damped = kTrackSettings;
  damped["hessian_damping"] = 0.03;
  nlohmann::json retried = damped;
  retried["retry"] = "cold";
  const ReplayOutcome a = replay_recorded_walk(damped), b = replay_recorded_walk(retried);
  EXPECT_EQ(b.failures, 0);
  EXPECT_EQ(b.at_limit, a.at_limit);
  EXPECT_EQ(b.most_iterations_after_first, a.most_iterations_after_first);
  EXPECT_EQ(b.worst_accepted_violation, a.worst_accepted_violation);
  nlohmann::json undamped = kTrackSettings;
  undamped["retry"] = "cold";
  EXPECT_GE(replay_recorded_walk(undamped).failures, 1);
  EXPECT_THROW(HybridPlannerOptions::from_json({{"retry", "warm"}}), InputError);
}

TEST(HybridPlanner, TheBestFeasiblePointStandsInForACyclingSolvesLastIterate) {
  nlohmann::json o = kTrackSettings;
  o["accept_point"] = "best";
  const ReplayOutcome r = replay_recorded_walk(o);
  EXPECT_EQ(r.failures, 0);
  EXPECT_GE(r.at_limit, 2);  // still cycling: damping, not this, removes that
  EXPECT_LE(r.worst_accepted_violation, 1e-3);  // every accepted plan within accept_violation
}

/// The track's settings with Ipopt stopped by a 0.2 s wall-clock budget, not by its iterations.
nlohmann::json with_time_budget() {
  nlohmann::json o = kTrackSettings;
  o["solver_options"] = HybridPlannerOptions::default_solver_options("ipopt");
  o["solver_options"]["max_iter"] = 20000;
  o["solver_options"]["time_limit"] = 0.2;
  return o;
}

// A real-time budget: the solver's time limit (Ipopt's time_limit) stops the cycling solves
// instead of the iteration limit, and such a solve yields a plan as the iteration limit's do (its
// feasible last iterate or, with accept_point "best", the cheapest feasible point evaluated).
// The budget, 0.2 s, is far above a converging plan's few milliseconds and far below the cycling
// solves' 20 000 iterations, so which solves it stops does not depend on the machine's speed.
TEST(HybridPlanner, ASolveStoppedByItsTimeLimitYieldsAFeasiblePlan) {
  nlohmann::json o = with_time_budget();
  o["accept_point"] = "best";
  const ReplayOutcome r = replay_recorded_walk(o);
  EXPECT_EQ(r.plans, 41);
  EXPECT_EQ(r.at_limit, 0);
  EXPECT_GE(r.longest, 0.2);  // at least one solve ran into the budget
  EXPECT_LT(r.longest, 1.0);
  EXPECT_EQ(r.failures, 0);
  EXPECT_LE(r.worst_accepted_violation, 1e-3);
  o["accept_violation"] = 0.0;  // nothing accepted short of convergence
  EXPECT_GE(replay_recorded_walk(o).failures, 1);
}

// With a time limit the cold retry shares the plan's budget: it gets what the warm solve left,
// and none when the warm solve used it all, so a plan takes the budget, not twice it. The cycling
// solves of the undamped replay (as in the test above) run into it.
TEST(HybridPlanner, TheColdRetrySharesThePlansTimeBudget) {
  nlohmann::json o = with_time_budget();
  o["retry"] = "cold";
  o["accept_violation"] = 0.0;
  const ReplayOutcome r = replay_recorded_walk(o);
  EXPECT_GE(r.failures, 1);
  EXPECT_GE(r.retries_without_time, 1);
  EXPECT_GE(r.longest_plan, 0.2);
  EXPECT_LT(r.longest_plan, 0.3);
}
}  // namespace
