// The three directional derivatives of the optimal walking cost (modelopt/gradient_check.h) on
// the five-link with a small problem (LIP ROM with embedding_order 1 and dynamics_order 1, 8
// knots, Ipopt tol 1e-9): the Envelope-Theorem gradient and the implicit-function-theorem
// sensitivity against central finite differences of the re-solved optimal cost; and the envelope
// gradient on Cassie with the shipped Table I Example 5 ROM at a turning, uphill task.
#include <gtest/gtest.h>

#include "romopt/modelopt/envelope_gradient.h"
#include "romopt/modelopt/gradient_check.h"
#include "romopt/plugin/registry.h"
#include "romopt/trajopt/lip_rom.h"
#include "romopt/trajopt/nominal_gait.h"
#include "romopt/trajopt/walking_solution.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace {

using namespace romopt;

TEST(GradientCheck, EnvelopeAndIftMatchFiniteDifferencesOfTheReSolvedCost) {
  modelopt::WalkingCase c;
  c.robot = plugin::Registry::global().create<robot::Robot>("five_link");
  auto solver = plugin::Registry::global().create<optim::NlpSolver>(
      "ipopt", {{"tol", 1e-9}, {"constr_viol_tol", 1e-10}, {"max_iter", 3000}});
  c.options = trajopt::WalkingOptions::defaults_for(*c.robot);
  c.options.knots = 8;
  c.task.stride_length = 0.25;
  c.task.duration = 0.4;
  const rom::Rom rom = trajopt::lip_rom(*c.robot, {.embedding_order = 1, .dynamics_order = 1});

  modelopt::GradientCheckOptions opt;
  opt.directions = 3;
  // 1e-5: at 1e-4 the central difference is already off by 1.2e-3 (curvature), at 1e-3 by 8 %
  // (active-set changes); below, the tol-1e-9 solves still give 5+ digits.
  opt.epsilon = 1e-5;
  const modelopt::GradientCheck r = modelopt::check_gradient(c, rom, *solver, opt);
  ASSERT_TRUE(r.solved) << r.message;
  ASSERT_TRUE(r.ift_ok) << r.ift_message;
  ASSERT_EQ(r.gradient.size(), rom.n_theta());
  EXPECT_GT(r.gradient.norm(), 0.0);
  // WalkingProblem has no exact Hessian yet (another branch adds one): then the coloured FD one
  if (r.ift.hessian == "finite differences") {
    EXPECT_GT(r.ift.hessian_colors, 0);
    EXPECT_LT(r.ift.hessian_colors, r.ift.free_variables);
  } else {
    EXPECT_EQ(r.ift.hessian, "exact");
  }
  EXPECT_EQ(r.ift.kkt_rank, r.ift.kkt_size);
  ASSERT_EQ(r.directions.size(), 3u);
  for (std::size_t k = 0; k < r.directions.size(); ++k) {
    const auto& d = r.directions[k];
    ASSERT_TRUE(d.fd_ok) << "direction " << k << ": " << d.fd_message;
    EXPECT_NEAR(d.d.norm(), 1.0, 1e-12);
    // measured (13 Dec, 8 knots): envelope vs fd 3e-7 .. 1.2e-5
    EXPECT_LT(modelopt::relative_difference(d.envelope, d.fd), 1e-3)
        << "direction " << k << ": envelope " << d.envelope << ", fd " << d.fd;
    // ∇f·dx equals λᵀ∂g/∂θ·d up to the KKT residual and the solve (ift_sensitivity.h), so the
    // IFT's derivative can be no closer to fd than the envelope is: the same 1e-3 (measured 5e-8
    // .. 1.2e-5); against the envelope itself it is tight (measured ≤ 4e-7)
    EXPECT_LT(modelopt::relative_difference(d.ift, d.fd), 1e-3) << "direction " << k << ": ift " << d.ift << ", fd " << d.fd;
    EXPECT_LT(modelopt::relative_difference(d.ift, d.envelope), 1e-5)
        << "direction " << k << ": ift " << d.ift << ", envelope " << d.envelope;
    // the IFT's own content, dx, against the re-solved (x*(θ+εd) − x*(θ−εd))/2ε: measured
    // 3e-5 .. 1.8e-4 (‖dx‖ ~ 1e5: the reduced Hessian's eigenvalues are 1e-5 .. 1e-3)
    EXPECT_LT(d.dx_relative_difference, 1e-2) << "direction " << k;
    EXPECT_LT(d.ift_residual, 1e-8) << "direction " << k;
    // the active set holds along the linear path well beyond ±ε (measured 4e-3 .. 6e-3)
    EXPECT_GT(d.ift_step_limit, 10 * opt.epsilon) << "direction " << k;
  }
  EXPECT_TRUE(r.ok());
}

// The Cassie check below: Ipopt's tol, the largest fd step, and the bound on |envelope − fd| / |fd|
// (the fd's own error, the two costs' errors over 2ε, is far below it at this tol and ε; a wrong
// gradient component is off by far more).
constexpr double kCassieTol = 1e-10, kCassieMaxEpsilon = 1e-5, kCassieRelTol = 1e-4;

// The envelope gradient on Cassie with the Table I Example 5 ROM as shipped
// (models/cassie_example5.json: order-4 monomial bases, only Θd trainable, so θ = vec(Θd)) at a
// turning, uphill task (stride 0.2 m, incline 0.15 rad, turning 0.4 rad/s, pelvis 0.8 m, 0.35 s;
// the Example 5 weights, 6 knots as its quick variant), against central differences of the
// re-solved optimal cost: along two random unit directions of θ and along the gradient itself
// (where the envelope predicts ∇J*·d = |∇J*|, so a wrong sign or scale of any large component
// shows). Cassie's optimum has many nearly active inequalities (friction cone, λ_n ≥ 0), and a
// step ε beyond the next active-set change differences across a kink of J*(θ), which is no
// derivative: ε is kept well inside the largest step for which the IFT's linear path keeps the
// active set (ift_step_limit, a property of the solution's KKT system, not of the envelope
// formula). The solves are tight (kCassieTol) so that the two costs' errors are far below the
// cost change 2ε∇J*·d. It fails if the envelope gradient λᵀ∂g/∂θ, the dynamics_only layout of
// θ in the ROM rows or their θ-Jacobian is wrong beyond kCassieRelTol in any checked direction.
TEST(GradientCheck, CassieExample5RomEnvelopeMatchesReSolvedDifferencesTurningUphill) {
  modelopt::WalkingCase c;
  c.robot = plugin::Registry::global().create<robot::Robot>("cassie");
  c.options = trajopt::WalkingOptions::defaults_for(*c.robot);
  c.options.apply_json({{"knots", 6}, {"weights", {{"u", 2e-4}, {"v", 0.1}, {"vdot", 1e-5}}}}, *c.robot, "trajopt");
  c.task = trajopt::Task::from_json({{"stride_length", 0.2}, {"ground_incline", 0.15}, {"turning_rate", 0.4},
                                     {"pelvis_height", 0.8}, {"duration", 0.35}},
                                    "task");
  const rom::Rom rom = rom::Rom::load(std::string(ROMOPT_SOURCE_DIR) + "/models/cassie_example5.json");
  ASSERT_EQ(rom.trainable(), rom::Trainable::kDynamicsOnly);
  ASSERT_EQ(rom.n_theta(), rom.theta_d().size());
  // acceptable_iter 0: no stop at Ipopt's looser acceptable level
  auto solver = plugin::Registry::global().create<optim::NlpSolver>(
      "ipopt", {{"tol", kCassieTol}, {"constr_viol_tol", 1e-2 * kCassieTol}, {"acceptable_iter", 0},
                {"bound_relax_factor", 1e-10}, {"mumps_pivot_order", 5}, {"max_iter", 3000}});

  modelopt::GradientCheckOptions opt;
  opt.directions = 2;
  opt.fd = false;  // first the active set's step limits along each direction
  const modelopt::GradientCheck limits = modelopt::check_gradient(c, rom, *solver, opt);
  ASSERT_TRUE(limits.solved) << limits.message;
  ASSERT_TRUE(limits.ift_ok) << limits.ift_message;
  ASSERT_EQ(limits.gradient.size(), rom.n_theta());
  double t_max = std::numeric_limits<double>::infinity();
  for (const auto& d : limits.directions) t_max = std::min(t_max, d.ift_step_limit);
  ASSERT_TRUE(std::isfinite(t_max) && t_max > 0) << t_max;
  opt.fd = true;
  opt.epsilon = std::min(kCassieMaxEpsilon, t_max / 100);
  const modelopt::GradientCheck r = modelopt::check_gradient(c, rom, *solver, opt);
  ASSERT_TRUE(r.solved) << r.message;
  ASSERT_EQ(r.directions.size(), 2u);
  for (std::size_t k = 0; k < r.directions.size(); ++k) {
    const auto& d = r.directions[k];
    ASSERT_TRUE(d.fd_ok) << "direction " << k << ": " << d.fd_message;
    EXPECT_EQ(d.fd_status, "solved/solved") << "direction " << k;
    EXPECT_LT(modelopt::relative_difference(d.envelope, d.fd), kCassieRelTol)
        << "direction " << k << ": envelope " << d.envelope << ", fd " << d.fd << ", epsilon " << opt.epsilon;
  }

  // along the gradient
  auto p = c.problem(rom);
  const trajopt::WalkingSolution sol = trajopt::solve_walking(*p, *solver, optim::NlpStart(trajopt::nominal_gait(*p)));
  ASSERT_TRUE(sol.solved);
  const Eigen::VectorXd g = modelopt::envelope_gradient(*p, sol);
  ASSERT_GT(g.norm(), 0.0);
  const modelopt::CostDifference fd =
      modelopt::resolved_cost_difference(c, rom, *solver, optim::NlpStart::from(sol.result), g.normalized(), opt.epsilon);
  ASSERT_TRUE(fd.ok) << fd.message;
  EXPECT_LT(modelopt::relative_difference(g.norm(), fd.derivative), kCassieRelTol)
      << "|gradient| " << g.norm() << ", fd along it " << fd.derivative << ", epsilon " << opt.epsilon;
}

}  // namespace
