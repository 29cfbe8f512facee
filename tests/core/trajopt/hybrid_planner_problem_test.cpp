// The general-ROM planner's NLP: its exact Jacobian (the hybrid constraints, the impact map, the
// collocation with n_τ > 0) against central finite differences, for the LIP, a trained embedding
// (the shipped Example 1 ROM) and a ROM with an input.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "nlp_differences.h"
#include "romopt/common/error.h"
#include "romopt/optim/nlp_problem.h"
#include "romopt/plugin/registry.h"
#include "romopt/trajopt/hybrid_planner_problem.h"
#include "romopt/trajopt/lip_rom.h"
#include "romopt/trajopt/rom_embedding_output.h"
#include "romopt/multibody/multibody.h"

namespace {

using namespace romopt::trajopt;
using romopt::control::Side;

std::shared_ptr<const romopt::robot::Robot> cassie() {
  static auto r = romopt::plugin::Registry::global().create<romopt::robot::Robot>("cassie");
  return r;
}

HybridPlannerParameters parameters(const HybridPlannerProblem& p, const romopt::robot::Robot& robot, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  const int S = p.n_strides(), K = p.knots_per_stride(), nz = 2 * p.n_y();
  HybridPlannerParameters h;
  Eigen::VectorXd q0 = robot.standing_pose();
  for (int i = 7; i < q0.size(); ++i) q0(i) += 0.05 * n(rng);
  h.q0 = q0;
  h.v0 = 0.3 * Eigen::VectorXd::NullaryExpr(robot.nv(), [&] { return n(rng); });
  for (int j = 0; j < S; ++j) h.durations.push_back(0.3 + 0.05 * j);
  for (int j = 0; j <= S; ++j) {
    h.stance.push_back(j % 2 == 0 ? Side::kLeft : Side::kRight);
    h.heading.push_back(0.15 * j);
    h.origin.push_back(Eigen::Vector3d(0.3 * j, (j % 2 == 0 ? 0.0 : -0.2), 0.02 * j));
  }
  h.z_reg = Eigen::MatrixXd::Random(nz, S * K);
  h.w_z = Eigen::VectorXd::Ones(nz);
  h.w_q = Eigen::VectorXd::Constant(robot.nq(), 0.1);
  h.w_v = Eigen::VectorXd::Constant(robot.nv(), 0.01);
  for (int j = 0; j < S; ++j) {
    h.q_reg.push_back(q0);
    h.vm_reg.push_back(Eigen::VectorXd::Zero(robot.nv()));
    h.vp_reg.push_back(Eigen::VectorXd::Zero(robot.nv()));
  }
  h.ground_normal = Eigen::Vector3d(0.1, 0.05, 1.0);
  return h;
}

/// A point with every variable away from special values: random ROM knots and inputs, perturbed
/// standing poses (a non-unit quaternion, so the normalization is differentiated too), random
/// velocities and impulses.
Eigen::VectorXd test_point(const HybridPlannerProblem& p, const romopt::robot::Robot& robot, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::VectorXd x = Eigen::VectorXd::NullaryExpr(p.num_variables(), [&] { return 0.3 * n(rng); });
  for (int j = 0; j < p.n_strides(); ++j) {
    for (int k = 0; k < p.knots_per_stride(); ++k) x(p.knot(j, k) + p.n_y() - 1) = 0.9 + 0.05 * n(rng);  // ROM "height"
    for (int i = 0; i + 1 < p.knots_per_stride(); ++i) x(p.midpoint(j, i) + p.n_y() - 1) = 0.9;
    Eigen::VectorXd q = robot.standing_pose();
    for (int i = 0; i < q.size(); ++i) q(i) += 0.05 * n(rng);
    q.segment<4>(3) *= 1.03;
    x.segment(p.td_q(j), robot.nq()) = q;
  }
  return x;
}

void expect_jacobian_matches(const HybridPlannerProblem& p, const Eigen::VectorXd& x) {
  const int n = p.num_variables(), m = p.num_constraints();
  const Eigen::MatrixXd J = romopt::test::dense_jacobian(p, x);
  const Eigen::MatrixXd F = romopt::test::central_difference_jacobian(p, x);
  // every entry outside the pattern must be zero in the differences too
  const double scale = std::max(1.0, F.cwiseAbs().maxCoeff());
  double worst = 0;
  int wr = 0, wc = 0;
  for (int r = 0; r < m; ++r)
    for (int c = 0; c < n; ++c) {
      const double e = std::abs(J(r, c) - F(r, c)) / (1.0 + std::abs(F(r, c)));
      if (e > worst) worst = e, wr = r, wc = c;
    }
  EXPECT_LT(worst, 2e-6 * scale) << "row " << wr << " col " << wc << ": exact " << J(wr, wc) << ", differences "
                                 << F(wr, wc);
}

TEST(HybridPlannerProblem, LipJacobianMatchesFiniteDifferences) {
  auto robot = cassie();
  auto rom = std::make_shared<const romopt::rom::Rom>(lip_rom(*robot, {2, 2, romopt::rom::Trainable::kBoth}));
  HybridPlannerProblem p(robot, rom, rom->embedding_signals, 2, 3);
  p.set_parameters(parameters(p, *robot, 1));
  EXPECT_TRUE(romopt::optim::check_problem(p).empty());
  expect_jacobian_matches(p, test_point(p, *robot, 2));
}

TEST(HybridPlannerProblem, TrainedEmbeddingJacobianMatchesFiniteDifferences) {
  auto robot = cassie();
  auto rom = std::make_shared<const romopt::rom::Rom>(
      romopt::rom::Rom::load(std::string(ROMOPT_SOURCE_DIR) + "/models/cassie_example1.json"));
  HybridPlannerProblem p(robot, rom, rom->embedding_signals, 2, 3);
  p.set_parameters(parameters(p, *robot, 3));
  expect_jacobian_matches(p, test_point(p, *robot, 4));
}

TEST(HybridPlannerProblem, RomInputJacobianMatchesFiniteDifferences) {
  auto robot = cassie();
  const romopt::rom::Rom lip = lip_rom(*robot, {1, 2, romopt::rom::Trainable::kBoth});
  auto rom = std::make_shared<romopt::rom::Rom>(3, 2, lip.embedding_basis(), lip.dynamics_basis());
  rom->embedding_signals = lip.embedding_signals;
  rom->set_theta_e(lip.theta_e());
  rom->set_theta_d(lip.theta_d() + 0.01 * Eigen::MatrixXd::Random(3, lip.n_phi_d()));
  rom->set_B(Eigen::MatrixXd::Random(3, 2));
  HybridPlannerProblem p(robot, rom, rom->embedding_signals, 2, 3);
  p.set_parameters(parameters(p, *robot, 5));
  expect_jacobian_matches(p, test_point(p, *robot, 6));
}

// Per-touchdown landing planes (the terrain under each predicted footstep): a plane moved by Δ
// along its normal moves exactly that touchdown's guard rows by −Δ (one per landing point), a
// tilted one keeps the Jacobian exact, and a wrong count is refused.
TEST(HybridPlannerProblem, EachTouchdownLandsOnItsOwnPlane) {
  auto robot = cassie();
  auto rom = std::make_shared<const romopt::rom::Rom>(lip_rom(*robot));
  HybridPlannerProblem p(robot, rom, rom->embedding_signals, 2, 3);
  HybridPlannerParameters h = parameters(p, *robot, 11);
  const Eigen::VectorXd x = test_point(p, *robot, 12);
  p.set_parameters(h);
  Eigen::VectorXd g0(p.num_constraints()), g1(p.num_constraints());
  ASSERT_TRUE(p.constraints(x, g0));
  const Eigen::Vector3d n = h.ground_normal.normalized();
  const double d = h.ground_offset / h.ground_normal.norm(), delta = 0.07;
  h.landing_normal = {n, n};
  h.landing_offset = {d, d + delta};
  p.set_parameters(h);
  ASSERT_TRUE(p.constraints(x, g1));
  const Eigen::VectorXd dg = g1 - g0;
  int moved = 0;
  for (int i = 0; i < dg.size(); ++i) {
    if (std::abs(dg(i)) < 1e-12) continue;
    ++moved;
    EXPECT_NEAR(dg(i), -delta, 1e-12) << "row " << i;
  }
  const int landing_points = static_cast<int>(robot->spec().feet[p.foot(h.stance[2])].points.size());
  EXPECT_EQ(moved, landing_points);
  h.landing_normal = {n, Eigen::Vector3d(-0.2, 0.1, 1.0)};  // a slope ahead, not unit: normalized
  h.landing_offset = {d, 0.05};
  p.set_parameters(h);
  expect_jacobian_matches(p, x);
  h.landing_offset.pop_back();
  EXPECT_THROW(p.set_parameters(h), romopt::InputError);
}

// Elastic later guards: a problem built with them has, per touchdown after the first, s⁺ then
// s⁻ (one of each per landing point, bounded below by 0) at the end of the variables; at the same
// point otherwise, exactly those guard rows move by −(s⁺ − s⁻), the cost by w·Σ(s⁺ + s⁻), the
// Jacobian stays exact, the first touchdown's guard stays hard, and a zero weight is refused.
TEST(HybridPlannerProblem, LaterGuardSlacksSoftenOnlyTheLaterTouchdowns) {
  auto robot = cassie();
  auto rom = std::make_shared<const romopt::rom::Rom>(lip_rom(*robot));
  HybridPlannerProblem hard(robot, rom, rom->embedding_signals, 3, 3);
  HybridPlannerProblem soft(robot, rom, rom->embedding_signals, 3, 3, true);
  const int pts = static_cast<int>(robot->spec().feet[hard.foot(Side::kLeft)].points.size());
  const int n = hard.num_variables();
  ASSERT_EQ(soft.num_variables(), n + 4 * pts);
  EXPECT_EQ(soft.num_constraints(), hard.num_constraints());
  EXPECT_EQ(hard.guard_slack(1), -1);
  EXPECT_EQ(soft.guard_slack(0), -1);
  EXPECT_EQ(soft.guard_slack(1), n);
  EXPECT_EQ(soft.guard_slack(2), n + 2 * pts);
  HybridPlannerParameters h = parameters(hard, *robot, 21);
  hard.set_parameters(h);
  EXPECT_THROW(soft.set_parameters(h), romopt::InputError);  // no weight on the slacks
  h.guard_slack_weight = 100;
  soft.set_parameters(h);
  const romopt::optim::NlpBounds bounds(soft);
  for (int i = n; i < soft.num_variables(); ++i) {
    EXPECT_EQ(bounds.x_lb[i], 0.0) << i;
    EXPECT_GT(bounds.x_ub[i], 1e19) << i;
  }
  const Eigen::VectorXd xh = test_point(hard, *robot, 22);
  const Eigen::VectorXd s = Eigen::VectorXd::LinSpaced(4 * pts, 0.01, 0.09);
  Eigen::VectorXd xs(soft.num_variables());
  xs << xh, s;
  Eigen::VectorXd gh(hard.num_constraints()), gs(soft.num_constraints());
  ASSERT_TRUE(hard.constraints(xh, gh));
  ASSERT_TRUE(soft.constraints(xs, gs));
  const Eigen::VectorXd dg = gs - gh;
  std::vector<double> moved;
  for (int i = 0; i < dg.size(); ++i)
    if (std::abs(dg(i)) > 1e-12) moved.push_back(-dg(i));
  ASSERT_EQ(static_cast<int>(moved.size()), 2 * pts);
  for (int j = 0; j < 2; ++j)
    for (int k = 0; k < pts; ++k)
      EXPECT_NEAR(moved[j * pts + k], s(2 * j * pts + k) - s(2 * j * pts + pts + k), 1e-12) << j << " " << k;
  double fh = 0, fs = 0;
  ASSERT_TRUE(hard.objective(xh, fh));
  ASSERT_TRUE(soft.objective(xs, fs));
  EXPECT_NEAR(fs - fh, 100 * s.sum(), 1e-9 * std::abs(fs));
  Eigen::VectorXd grad(soft.num_variables());
  ASSERT_TRUE(soft.gradient(xs, grad));
  for (int i = n; i < soft.num_variables(); ++i) EXPECT_DOUBLE_EQ(grad(i), 100.0);
  EXPECT_TRUE(romopt::optim::check_problem(soft).empty());
  expect_jacobian_matches(soft, xs);
}

TEST(HybridPlannerProblem, RefusesWhatItCannotPlan) {
  auto robot = cassie();
  auto rom = std::make_shared<const romopt::rom::Rom>(lip_rom(*robot));
  EXPECT_THROW(HybridPlannerProblem(robot, rom, rom->embedding_signals, 0, 3), romopt::InputError);
  EXPECT_THROW(HybridPlannerProblem(robot, rom, {"com_rel_stance_foot"}, 2, 3), romopt::InputError);
  HybridPlannerProblem p(robot, rom, rom->embedding_signals, 2, 3);
  HybridPlannerParameters h = parameters(p, *robot, 7);
  h.stance[1] = h.stance[0];
  EXPECT_THROW(p.set_parameters(h), romopt::InputError);
}

// The learned impact correction moves the post-impact ROM velocity rows by exactly −Δẏ (the
// constraint is z₊ − (r, ṙ + Δẏ)) and nothing else, the Jacobian stays the same, and a wrong
// size is refused.
TEST(HybridPlannerProblem, PostImpactVelocityChangeShiftsOnlyThePostImpactVelocity) {
  auto robot = cassie();
  auto rom = std::make_shared<const romopt::rom::Rom>(lip_rom(*robot));
  HybridPlannerProblem p(robot, rom, rom->embedding_signals, 2, 3);
  HybridPlannerParameters h = parameters(p, *robot, 11);
  const Eigen::VectorXd x = test_point(p, *robot, 12);
  p.set_parameters(h);
  Eigen::VectorXd g0(p.num_constraints()), g1(p.num_constraints());
  ASSERT_TRUE(p.constraints(x, g0));
  const Eigen::MatrixXd J0 = romopt::test::dense_jacobian(p, x);
  const Eigen::Vector3d dv(0.1, -0.2, 0.3);
  h.post_impact_velocity_change = dv;
  p.set_parameters(h);
  ASSERT_TRUE(p.constraints(x, g1));
  std::vector<int> moved;
  for (int r = 0; r < p.num_constraints(); ++r)
    if (g1(r) != g0(r)) moved.push_back(r);
  ASSERT_EQ(moved.size(), 3u);  // one touchdown with a successor stride, its 3 velocity rows
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(moved[i], moved[0] + i);
    EXPECT_NEAR(g1(moved[i]) - g0(moved[i]), -dv(i), 1e-12);
  }
  EXPECT_EQ((romopt::test::dense_jacobian(p, x) - J0).cwiseAbs().maxCoeff(), 0.0);
  h.post_impact_velocity_change = Eigen::Vector2d(0.1, 0.2);
  EXPECT_THROW(p.set_parameters(h), romopt::InputError);
}

// A soft first velocity: the first knot's y keeps its equal bounds at the measurement, its ẏ
// loses them and instead costs w‖ẏ − ṙ(q0, v0)‖² (objective and gradient exactly that term
// more than with the bound), and the constraints do not change.
TEST(HybridPlannerProblem, SoftFirstVelocityFreesOnlyTheMeasuredRomVelocity) {
  auto robot = cassie();
  auto rom = std::make_shared<const romopt::rom::Rom>(lip_rom(*robot));
  HybridPlannerProblem p(robot, rom, rom->embedding_signals, 2, 3);
  HybridPlannerParameters h = parameters(p, *robot, 13);
  const int n = p.num_variables(), m = p.num_constraints(), ny = p.n_y(), k0 = p.knot(0, 0);
  const Eigen::VectorXd x = test_point(p, *robot, 14);
  auto evaluate = [&](Eigen::VectorXd& xl, Eigen::VectorXd& xu, Eigen::VectorXd& g, double& f, Eigen::VectorXd& grad) {
    xl.resize(n), xu.resize(n), g.resize(m), grad.resize(n);
    Eigen::VectorXd gl(m), gu(m);
    p.bounds(xl, xu, gl, gu);
    ASSERT_TRUE(p.constraints(x, g));
    ASSERT_TRUE(p.objective(x, f));
    ASSERT_TRUE(p.gradient(x, grad));
  };
  Eigen::VectorXd xl0, xu0, g0, grad0, xl1, xu1, g1, grad1;
  double f0 = 0, f1 = 0;
  p.set_parameters(h);
  evaluate(xl0, xu0, g0, f0, grad0);
  const Eigen::VectorXd z00 = p.first_knot();
  ASSERT_EQ(xl0.segment(k0, 2 * ny), z00);  // the paper's x₀: the whole first knot fixed
  ASSERT_EQ(xu0.segment(k0, 2 * ny), z00);
  const double w = 7.0;
  h.first_velocity_weight = w;
  p.set_parameters(h);
  evaluate(xl1, xu1, g1, f1, grad1);
  EXPECT_EQ(p.first_knot(), z00);
  EXPECT_EQ(xl1.segment(k0, ny), z00.head(ny));
  EXPECT_EQ(xu1.segment(k0, ny), z00.head(ny));
  for (int i = 0; i < ny; ++i) {
    EXPECT_EQ(xl1(k0 + ny + i), -romopt::optim::kNlpInfinity);
    EXPECT_EQ(xu1(k0 + ny + i), romopt::optim::kNlpInfinity);
  }
  xl1.segment(k0 + ny, ny) = xl0.segment(k0 + ny, ny);  // nothing else moved
  xu1.segment(k0 + ny, ny) = xu0.segment(k0 + ny, ny);
  EXPECT_EQ(xl1, xl0);
  EXPECT_EQ(xu1, xu0);
  EXPECT_EQ(g1, g0);
  const Eigen::VectorXd e = x.segment(k0 + ny, ny) - z00.tail(ny);
  EXPECT_NEAR(f1 - f0, w * e.squaredNorm(), 1e-9 * (1 + std::abs(f1)));
  Eigen::VectorXd dgrad = Eigen::VectorXd::Zero(n);
  dgrad.segment(k0 + ny, ny) = 2 * w * e;
  EXPECT_LT((grad1 - grad0 - dgrad).cwiseAbs().maxCoeff(), 1e-9);
}

// A planner failure names what is violated most, as fields (rom_mpc counts failures by `what`)
// and as text: a joint far past its limit at the second touchdown, then (within bounds again) the
// unit quaternion there.
TEST(HybridPlannerProblem, NamesItsWorstViolation) {
  auto robot = cassie();
  auto rom = std::make_shared<const romopt::rom::Rom>(lip_rom(*robot));
  HybridPlannerProblem p(robot, rom, rom->embedding_signals, 2, 3);
  p.set_parameters(parameters(p, *robot, 9));
  Eigen::VectorXd x = test_point(p, *robot, 9);
  x(p.td_q(1) + 10) = 1e3;
  auto v = p.worst_violation(x);
  EXPECT_EQ(v.what, "the bound of q[10]");
  EXPECT_EQ(v.stride, 1);
  EXPECT_EQ(v.row, -1);
  EXPECT_GT(v.size, 1e2);
  EXPECT_NE(v.text().find("in the bound of q[10] (stride/touchdown 1)"), std::string::npos) << v.text();
  x(p.td_q(1) + 10) = robot->standing_pose()(10);
  x.segment<4>(p.td_q(1) + 3) *= 1e2;
  v = p.worst_violation(x);
  EXPECT_EQ(v.what, "unit quaternion");
  EXPECT_EQ(v.stride, 1);
  EXPECT_GE(v.row, 0);
  EXPECT_NE(v.text().find("in unit quaternion (stride/touchdown 1, row "), std::string::npos) << v.text();
}

}  // namespace

namespace {

// The OSC output of a general ROM: ẏ = J v and J̇v against differences along q(t) = q ⊕ v t, for
// the trained Example 1 embedding on both stance sides in a turned, shifted stride frame.
TEST(RomEmbeddingOutput, JacobianAndBiasMatchDifferences) {
  auto robot = cassie();
  auto rom = std::make_shared<const romopt::rom::Rom>(
      romopt::rom::Rom::load(std::string(ROMOPT_SOURCE_DIR) + "/models/cassie_example1.json"));
  const auto& model = robot->model();
  romopt::multibody::Data<double> data(model);
  for (Side side : {Side::kLeft, Side::kRight}) {
    RomEmbeddingOutput out(*robot, rom, side, "rom");
    out.set_frame(Eigen::Vector3d(0.3, -0.1, 0.05), 0.4);
    std::mt19937 rng(side == Side::kLeft ? 11 : 12);
    std::normal_distribution<double> n(0.0, 1.0);
    Eigen::VectorXd q = robot->standing_pose();
    for (int i = 7; i < q.size(); ++i) q(i) += 0.05 * n(rng);
    const Eigen::VectorXd v = Eigen::VectorXd::NullaryExpr(robot->nv(), [&] { return n(rng); });
    romopt::control::OscOutputValue a, p, m;
    out.evaluate(model, data, q, v, a);
    const double h = 1e-6;
    out.evaluate(model, data, romopt::multibody::integrate(model, q, v, h), v, p);
    out.evaluate(model, data, romopt::multibody::integrate(model, q, v, -h), v, m);
    EXPECT_LT((a.J * v - (p.y - m.y) / (2 * h)).norm(), 1e-6 * std::max(1.0, a.ydot.norm()));
    EXPECT_LT((a.ydot - a.J * v).norm(), 1e-12);
    EXPECT_LT((a.Jdotv - (p.ydot - m.ydot) / (2 * h)).norm(), 1e-5 * std::max(1.0, a.Jdotv.norm()));
  }
}

}  // namespace
