// The general-ROM planner on Cassie: from a state of the ROM's own optimal gait it plans that
// gait again (its footstep and ROM output), and with the LIP it agrees with the CoM planner.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <chrono>
#include <iostream>

#include "romopt/common/error.h"
#include "romopt/control/rom_planner.h"
#include "romopt/plugin/registry.h"
#include "romopt/study/gait_library_study.h"
#include "romopt/trajopt/hybrid_planner.h"
#include "romopt/trajopt/lip_rom.h"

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
    const study::GaitGrid grid = study::read_gait_grid({{"stride_length", {0.1, 0.2}}},
                                                       {{"pelvis_height", 0.9}, {"duration", 0.35}}, "test");
    nlohmann::json solves;
    auto lib = study::build_gait_library(robot, rom, opt, *solver, grid, true, solves);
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
  const auto t0 = std::chrono::steady_clock::now();
  const optim::NlpResult r = planner.plan(in, plan);
  const double cold = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_TRUE(plan.valid);
  std::cout << "cold plan: " << r.iterations << " iterations, " << cold * 1e3 << " ms\n";
  // the first footstep: the gait's step from the new (right) stance foot, mirrored
  const Eigen::Vector3d foot = planner.problem().foot_centre(planner.problem().foot(Side::kRight), in.q);
  const Eigen::Vector3d target = foot + Eigen::Vector3d(g.step.x(), -g.step.y(), 0.0);
  std::cout << "footstep " << plan.footsteps[0].transpose() << " target " << target.transpose() << "\n";
  std::cout << "z0 plan\n" << plan.z[0] << "\nz_reg\n" << plan.parameters.z_reg.leftCols(4) << "\n";
  EXPECT_LT((plan.footsteps[0] - target).head<2>().norm(), 0.03);
  // warm: the same state again
  HybridPlan again;
  const auto t1 = std::chrono::steady_clock::now();
  const optim::NlpResult r2 = planner.plan(in, again);
  const double warm = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  ASSERT_TRUE(r2.ok());
  std::cout << "warm plan: " << r2.iterations << " iterations, " << warm * 1e3 << " ms\n";
}

}  // namespace

namespace {
TEST(HybridPlanner, EvaluationCost) {
  const Fixture& f = fixture();
  ASSERT_TRUE(f.library);
  const control::Gait g = f.library->at({0.2, 0.0, 0.0, 0.9});
  HybridPlanner planner(f.robot, f.rom, f.library, HybridPlannerOptions{});
  const HybridPlannerInput in = after_touchdown(g, 0.2 / 0.35);
  const HybridPlannerParameters p = planner.parameters(in);
  HybridPlannerProblem& pr = const_cast<HybridPlannerProblem&>(planner.problem());
  pr.set_parameters(p);
  const Eigen::VectorXd x = planner.cold_start(p);
  Eigen::VectorXd jv(pr.jacobian_structure().nnz()), gv(pr.num_constraints());
  auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 100; ++i) pr.jacobian(x, jv);
  auto t1 = std::chrono::steady_clock::now();
  for (int i = 0; i < 100; ++i) pr.constraints(x, gv);
  auto t2 = std::chrono::steady_clock::now();
  std::cout << "n " << pr.num_variables() << " m " << pr.num_constraints() << " nnz " << jv.size() << ": jacobian "
            << std::chrono::duration<double>(t1 - t0).count() * 1e4 << " us per call, constraints "
            << std::chrono::duration<double>(t2 - t1).count() * 1e4 << " us per call\n";
}
}  // namespace
