// The three directional derivatives of the optimal walking cost (modelopt/gradient_check.h) on
// the five-link with a small problem (LIP ROM with embedding_order 1 and dynamics_order 1, 8
// knots, Ipopt tol 1e-9): the Envelope-Theorem gradient and the implicit-function-theorem
// sensitivity against central finite differences of the re-solved optimal cost.
#include <gtest/gtest.h>

#include "romopt/modelopt/gradient_check.h"
#include "romopt/plugin/registry.h"
#include "romopt/trajopt/lip_rom.h"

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

}  // namespace
