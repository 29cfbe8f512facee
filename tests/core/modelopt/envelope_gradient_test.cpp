// The Envelope-Theorem gradient of the optimal walking cost against central finite differences
// of the re-solved optimal cost (five-link, LIP ROM with small bases, tight tolerance).
#include <gtest/gtest.h>

#include <random>

#include "romopt/modelopt/envelope_gradient.h"
#include "romopt/plugin/registry.h"
#include "romopt/trajopt/lip_rom.h"
#include "romopt/trajopt/nominal_gait.h"

namespace {

using namespace romopt;
using namespace romopt::trajopt;

struct Fixture {
  std::shared_ptr<const robot::Robot> robot = plugin::Registry::global().create<robot::Robot>("five_link");
  std::shared_ptr<optim::NlpSolver> solver = plugin::Registry::global().create<optim::NlpSolver>(
      "ipopt", {{"tol", 1e-9}, {"constr_viol_tol", 1e-10}, {"max_iter", 3000}});
  WalkingOptions options = WalkingOptions::defaults_for(*robot);
  Task task;
  Fixture() {
    options.knots = 8;
    task.stride_length = 0.25;
    task.duration = 0.4;
  }
  /// Solves with `rom` from `start` (nominal gait when empty).
  std::pair<WalkingSolution, std::unique_ptr<WalkingProblem>> solve(const rom::Rom& rom,
                                                                    const optim::NlpStart* start = nullptr) {
    auto p = std::make_unique<WalkingProblem>(robot, task, options, std::make_shared<const rom::Rom>(rom));
    const optim::NlpStart s = start ? *start : optim::NlpStart(nominal_gait(*p));
    WalkingSolution sol = solve_walking(*p, *solver, s);
    return {std::move(sol), std::move(p)};
  }
};

TEST(EnvelopeGradient, NoRomGivesEmpty) {
  Fixture s;
  WalkingProblem p(s.robot, s.task, s.options);
  const Eigen::VectorXd x = nominal_gait(p);
  EXPECT_EQ(modelopt::envelope_gradient(p, x, Eigen::VectorXd::Zero(p.num_constraints())).size(), 0);
}

TEST(EnvelopeGradient, MatchesFiniteDifferenceOfReSolvedCost) {
  Fixture s;
  const rom::Rom rom = lip_rom(*s.robot, {.embedding_order = 1, .dynamics_order = 1});
  auto [sol, problem] = s.solve(rom);
  ASSERT_TRUE(sol.solved) << sol.result.message;
  // the cost is the full objective f
  EXPECT_NEAR(sol.cost, sol.result.f, 1e-12 * std::abs(sol.cost));
  const Eigen::VectorXd grad = modelopt::envelope_gradient(*problem, sol);
  ASSERT_EQ(grad.size(), rom.n_theta());
  EXPECT_GT(grad.norm(), 0.0);
  const Eigen::VectorXd theta0 = rom.theta();
  const optim::NlpStart warm = optim::NlpStart::from(sol.result);

  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  // 1e-5: at 1e-4 the central difference is already off by 1.2e-3 (curvature), at 1e-3 by 8 %
  // (active-set changes); below, the tol-1e-9 solves still give 5+ digits.
  const double eps = 1e-5;
  for (int k = 0; k < 3; ++k) {
    Eigen::VectorXd d(rom.n_theta());
    for (int i = 0; i < d.size(); ++i) d[i] = normal(rng);
    d.normalize();
    double J[2];
    for (int side = 0; side < 2; ++side) {
      rom::Rom r = rom;
      r.set_theta(theta0 + (side == 0 ? eps : -eps) * d);
      auto [si, pi] = s.solve(r, &warm);
      ASSERT_TRUE(si.solved) << "direction " << k << ": " << si.result.message;
      J[side] = si.cost;
    }
    const double fd = (J[0] - J[1]) / (2 * eps);
    const double env = grad.dot(d);
    EXPECT_LT(std::abs(env - fd), 1e-3 * std::abs(fd)) << "direction " << k << ": envelope " << env << ", fd " << fd;
  }
}

}  // namespace
