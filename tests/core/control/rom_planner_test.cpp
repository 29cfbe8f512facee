// The ROM MPC planner: exact derivatives of its NLP, plans of the LIP against its closed-form
// solution, turning, bad commands, and a closed-loop ROM-only walk.
#include <gtest/gtest.h>

#include "nlp_differences.h"

#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "romopt/common/error.h"
#include "romopt/control/lip_walk.h"
#include "romopt/control/rom_planner.h"
#include "romopt/control/walking_fsm.h"
#include "romopt/rom/bases.h"

using namespace romopt;
using namespace romopt::control;

namespace {

constexpr double kG = 9.80665;

/// The LIP in the Table I layout from core classes: embedding monomials (1, x, y, z) of the CoM
/// relative to the stance foot, dynamics [g y1/y3, g y2/y3] + monomials of (y, ẏ) up to `order`.
/// `noise` puts random weights on the extra dynamics features (a non-LIP ROM).
rom::Rom lip(int order, double noise = 0.0, unsigned seed = 1) {
  auto emb = std::make_shared<rom::MonomialBasis>(3, 1);
  std::vector<rom::CompositeBasis::Part> parts;
  parts.push_back({std::make_shared<rom::LipDynamicsBasis>(3, kG), "lip_dynamics", {{"dimension", 3}}});
  if (order > 0)
    parts.push_back({std::make_shared<rom::MonomialBasis>(6, order), "monomial", {{"input_size", 6}, {"order", order}}});
  auto dyn = std::make_shared<rom::CompositeBasis>(parts);
  rom::Rom r(3, 0, rom::BasisRef{"monomial", {{"input_size", 3}, {"order", 1}}, emb},
             rom::BasisRef{"composite", {}, dyn});
  Eigen::MatrixXd Te = Eigen::MatrixXd::Zero(3, 4);
  for (int i = 0; i < 3; ++i) Te(i, 1 + i) = 1.0;
  Eigen::MatrixXd Td = Eigen::MatrixXd::Zero(3, r.n_phi_d());
  Td(0, 0) = 1.0;
  Td(1, 1) = 1.0;
  if (noise > 0) {
    std::mt19937 gen(seed);
    std::uniform_real_distribution<double> U(-noise, noise);
    for (int i = 0; i < 3; ++i)
      for (int j = 2; j < r.n_phi_d(); ++j) Td(i, j) = U(gen);
  }
  r.set_theta_e(Te);
  r.set_theta_d(Td);
  r.embedding_signals = {"com_rel_stance_foot"};
  r.origin = "test LIP";
  return r;
}

using romopt::test::dense_jacobian;

RomPlannerParameters generic_parameters(const RomPlannerProblem& pr) {
  RomPlannerParameters p;
  const int S = pr.n_strides();
  p.durations.assign(S, 0.4);
  p.durations[0] = 0.23;
  for (int j = 0; j <= S; ++j) {
    p.stance.push_back(j % 2 == 0 ? Side::kRight : Side::kLeft);
    p.heading.push_back(0.4 + 0.17 * j);
  }
  p.z0 = Eigen::VectorXd::Zero(6);
  p.z0 << 0.05, 0.08, 0.92, 0.3, -0.2, 0.01;
  p.vx = 0.5;
  p.vy = 0.1;
  p.height = 0.95;
  p.goal = Eigen::Vector2d(0.3, 0.1);
  for (int j = 0; j < S; ++j) p.ground_slope.push_back(Eigen::Vector2d(0.2 - 0.05 * j, -0.1));  // an incline
  return p;
}

Eigen::VectorXd random_point(const RomPlannerProblem& pr, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> U(-0.3, 0.3);
  Eigen::VectorXd x(pr.num_variables());
  for (int i = 0; i < x.size(); ++i) x[i] = U(gen);
  auto fix_height = [&](int var) { x[var + 2] = 0.9 + U(gen) * 0.5; };
  for (int j = 0; j < pr.n_strides(); ++j) {
    for (int k = 0; k < pr.knots_per_stride(); ++k) fix_height(pr.knot(j, k));
    for (int i = 0; i + 1 < pr.knots_per_stride(); ++i) fix_height(pr.midpoint(j, i));
  }
  fix_height(pr.final_knot());
  return x;
}

PlannerInput standing_input() {
  PlannerInput in;
  in.time = 0.0;
  in.time_in_stride = 0.0;
  in.stance = Side::kLeft;
  in.stance_foot = Eigen::Vector3d(0.0, 0.1, 0.0);
  in.stance_heading = 0.0;
  in.z0 << 0.0, 0.0, 0.9, 0.0, 0.0, 0.0;
  in.command.vx = 0.5;
  return in;
}

/// The LIP's closed form from (x0, ẋ0) over t at height z.
double lip_x(double x0, double v0, double z, double t) {
  const double w = std::sqrt(kG / z);
  return x0 * std::cosh(w * t) + v0 / w * std::sinh(w * t);
}

}  // namespace

TEST(RomPlannerProblem, ExactDerivativesMatchFiniteDifferences) {
  auto rom = std::make_shared<const rom::Rom>(lip(2, 0.3));
  for (bool three : {false, true}) {
    RomPlannerProblem pr(rom, three ? 3 : 2, three ? 3 : 4);
    EXPECT_TRUE(optim::check_problem(pr).empty());
    pr.set_parameters(generic_parameters(pr));
    const Eigen::VectorXd x = random_point(pr, three ? 3 : 2);
    const int n = pr.num_variables(), m = pr.num_constraints();
    const Eigen::MatrixXd J = dense_jacobian(pr, x);
    Eigen::MatrixXd Jfd(m, n);
    Eigen::VectorXd grad(n), gfd(n);
    ASSERT_TRUE(pr.gradient(x, grad));
    const double eps = 1e-6;
    for (int i = 0; i < n; ++i) {
      Eigen::VectorXd xp = x, xm = x;
      xp[i] += eps;
      xm[i] -= eps;
      Eigen::VectorXd cp(m), cm(m);
      ASSERT_TRUE(pr.constraints(xp, cp));
      ASSERT_TRUE(pr.constraints(xm, cm));
      Jfd.col(i) = (cp - cm) / (2 * eps);
      double fp, fm;
      pr.objective(xp, fp);
      pr.objective(xm, fm);
      gfd[i] = (fp - fm) / (2 * eps);
    }
    EXPECT_LT((J - Jfd).cwiseAbs().maxCoeff(), 1e-6 * (1 + J.cwiseAbs().maxCoeff()));
    EXPECT_LT((grad - gfd).cwiseAbs().maxCoeff(), 1e-5 * (1 + grad.cwiseAbs().maxCoeff()));
    // Hessian of the Lagrangian against differences of its gradient σ∇f + Jᵀλ.
    std::mt19937 gen(5);
    std::normal_distribution<double> N(0.0, 1.0);
    Eigen::VectorXd lambda(m);
    for (int i = 0; i < m; ++i) lambda[i] = N(gen);
    const double sigma = 0.7;
    const optim::SparsityPattern hs = pr.hessian_structure();
    Eigen::VectorXd hv(hs.nnz());
    ASSERT_TRUE(pr.hessian(x, sigma, lambda, hv));
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
    for (int k = 0; k < hs.nnz(); ++k) {
      ASSERT_GE(hs.rows[k], hs.cols[k]);
      H(hs.rows[k], hs.cols[k]) += hv[k];
      if (hs.rows[k] != hs.cols[k]) H(hs.cols[k], hs.rows[k]) += hv[k];
    }
    auto lag_grad = [&](const Eigen::VectorXd& xx) {
      Eigen::VectorXd g(n);
      pr.gradient(xx, g);
      return Eigen::VectorXd(sigma * g + dense_jacobian(pr, xx).transpose() * lambda);
    };
    Eigen::MatrixXd Hfd(n, n);
    for (int i = 0; i < n; ++i) {
      Eigen::VectorXd xp = x, xm = x;
      xp[i] += eps;
      xm[i] -= eps;
      Hfd.col(i) = (lag_grad(xp) - lag_grad(xm)) / (2 * eps);
    }
    EXPECT_LT((H - Hfd).cwiseAbs().maxCoeff(), 1e-5 * (1 + H.cwiseAbs().maxCoeff()));
    // The forward-difference Hessian of the exact Jacobian is close to the exact one.
    pr.set_fd_hessian(true);
    Eigen::VectorXd hv2(hs.nnz());
    ASSERT_TRUE(pr.hessian(x, sigma, lambda, hv2));
    EXPECT_LT((hv2 - hv).cwiseAbs().maxCoeff(), 1e-5 * (1 + hv.cwiseAbs().maxCoeff()));
  }
}

TEST(RomPlanner, RefusesOtherEmbeddings) {
  rom::Rom r = lip(0);
  Eigen::MatrixXd Te = r.theta_e();
  Te(0, 2) = 0.3;  // x mixed with y: not the CoM
  r.set_theta_e(Te);
  EXPECT_THROW(RomPlanner(r, {}), InputError);
  rom::Rom s = lip(0);
  s.embedding_signals = {"joints"};
  EXPECT_THROW(RomPlanner(s, {}), InputError);
  try {
    RomPlanner p(s, {});
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("com_rel_stance_foot"), std::string::npos);
  }
}

TEST(RomPlanner, StandingStartAcceleratesForwardLikeTheLip) {
  RomPlanner planner(lip(2));
  const PlannerInput in = standing_input();
  const PlannerResult r = planner.plan(in);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(r.warnings.empty());
  const RomPlan& plan = planner.plan();
  ASSERT_EQ(plan.strides.size(), 2u);
  EXPECT_NEAR(plan.touchdown_time(), 0.4, 1e-12);
  // The final CoM velocity is forward and the footsteps advance.
  const PlanSample end = plan.sample(plan.strides.back().t_end);
  EXPECT_GT(end.ydot.x(), 0.3);
  const auto steps = plan.footsteps();
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_GT(steps[1].x(), steps[0].x() + 0.05);
  EXPECT_GT(steps[1].x(), in.stance_foot.x() + 0.05);
  // Legs do not cross: the first step (right foot) lands to the right of the left foot.
  EXPECT_LT(steps[0].y(), in.stance_foot.y() - 0.099);
  // The NLP's dynamics rows hold at the solution (Ipopt's constr_viol_tol 1e-4).
  const RomPlannerProblem& pr = planner.problem();
  Eigen::VectorXd c(pr.num_constraints());
  ASSERT_TRUE(pr.constraints(plan.x, c));
  EXPECT_LT(c.cwiseAbs().maxCoeff(), 1e-4);
  // The plan between footsteps is the LIP's closed form from each stride's first knot, within the
  // collocation error; the ROM dynamics hold at the collocation points.
  for (const RomPlan::Stride& s : plan.strides) {
    const double z = s.z(2, 0);
    for (int i = 0; i <= 20; ++i) {
      const double t = s.t_begin + (s.t_end - s.t_begin) * i / 20.0;
      const PlanSample q = plan.sample_rom(std::min(t, s.t_end - 1e-12));
      for (int d = 0; d < 2; ++d) EXPECT_NEAR(q.y[d], lip_x(s.z(d, 0), s.z(3 + d, 0), z, t - s.t_begin), 2e-3);
      EXPECT_NEAR(q.y[2], z, 1e-6);
    }
    for (int k = 0; k + 1 < static_cast<int>(s.t.size()); ++k) {  // the last knot belongs to the next stride
      const Eigen::Vector3d g(kG * s.z(0, k) / s.z(2, k), kG * s.z(1, k) / s.z(2, k), 0.0);
      EXPECT_LT((s.ydd.col(k) - g).norm(), 1e-9);
      const PlanSample q = plan.sample_rom(s.t[k]);
      EXPECT_LT((q.yddot - g).norm(), 1e-6);  // ÿ_d = g(z) at the knots
    }
  }
  // Standing LIP: the first stride does not move (CoM above the foot at rest is an equilibrium).
  EXPECT_NEAR(plan.strides[0].z(0, 3), 0.0, 1e-6);
}

TEST(RomPlanner, TurningCommandTurnsTheFootsteps) {
  RomPlanner straight(lip(2)), turning(lip(2));
  PlannerInput in = standing_input();
  in.z0 << 0.0, -0.05, 0.9, 0.5, 0.1, 0.0;
  ASSERT_TRUE(straight.plan(in).ok());
  in.command.turning_rate = 0.5;
  ASSERT_TRUE(turning.plan(in).ok());
  const auto hs = turning.plan().footstep_headings();
  EXPECT_NEAR(hs[0], 0.5 * 0.4, 1e-12);
  EXPECT_NEAR(hs[1], 0.5 * 0.8, 1e-12);
  // The turning plan's later footstep lies to the left of the straight one.
  EXPECT_GT(turning.plan().footsteps()[1].y(), straight.plan().footsteps()[1].y() + 0.01);
  // A desired heading turns the same way.
  RomPlanner heading(lip(2));
  in.command.turning_rate = 0.0;
  in.command.heading = 0.3;
  ASSERT_TRUE(heading.plan(in).ok());
  EXPECT_GT(heading.plan().footstep_headings()[0], 0.0);
}

TEST(RomPlanner, BadCommandsAreClampedOrRefused) {
  RomPlannerOptions o;
  o.max_forward_speed = 1.0;
  RomPlanner planner(lip(2), o);
  PlannerInput in = standing_input();
  in.command.vx = std::nan("");
  PlannerResult r = planner.plan(in);
  EXPECT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("NaN"), std::string::npos);
  in.command.vx = 50.0;
  in.command.turning_rate = std::numeric_limits<double>::infinity();
  in.command.com_height = -3.0;
  r = planner.plan(in);
  EXPECT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.warnings.size(), 3u);
  const int failures = planner.failures();
  const RomPlan before = planner.plan();
  in.z0[0] = std::nan("");
  r = planner.plan(in);
  EXPECT_EQ(r.status, PlanStatus::kBadInput);
  EXPECT_FALSE(r.message.empty());
  EXPECT_EQ(planner.failures(), failures + 1);
  EXPECT_TRUE(planner.plan().valid);
  EXPECT_EQ(planner.plan().x, before.x);  // the previous plan is kept
}

namespace {

struct WalkLog {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> com;
  std::vector<double> heading;
  int failures = 0, solves = 0, warm = 0;
};

/// The LIP itself walking under the planner (control/lip_walk.h).
WalkLog walk(RomPlanner& planner, const PlannerCommand& cmd, double duration, double dt) {
  WalkLog log;
  for (const auto& s : walk_lip(planner, cmd, duration, dt)) {
    log.failures += s.result.ok() ? 0 : 1;
    log.warm += s.result.warm ? 1 : 0;
    ++log.solves;
    log.t.push_back(s.t + dt);
    log.com.push_back(s.com);
    log.heading.push_back(s.heading);
  }
  return log;
}

}  // namespace

TEST(RomPlanner, ClosedLoopLipWalksAtTheCommandedSpeed) {
  RomPlanner planner(lip(2));
  PlannerCommand cmd;
  cmd.vx = 0.5;
  const double dt = 0.02, duration = 3.2;
  const WalkLog log = walk(planner, cmd, duration, dt);
  EXPECT_EQ(log.failures, 0);
  EXPECT_GT(log.warm, log.solves - 3);
  // Mean velocity over the last gait cycle (two strides) from t = 2.4 s.
  const int n = static_cast<int>(log.t.size());
  const int cycle = static_cast<int>(std::lround(0.8 / dt));
  const Eigen::Vector3d d = log.com[n - 1] - log.com[n - 1 - cycle];
  EXPECT_NEAR(d.x() / 0.8, 0.5, 0.05);
  EXPECT_NEAR(d.y() / 0.8, 0.0, 0.05);
  // and over the cycle before (t = 1.6 .. 2.4 s).
  const Eigen::Vector3d d2 = log.com[n - 1 - cycle] - log.com[n - 1 - 2 * cycle];
  EXPECT_NEAR(d2.x() / 0.8, 0.5, 0.05);
  std::printf("closed loop: %d solves, %d warm, speed %.3f m/s (last cycle), %.3f (before)\n", log.solves, log.warm,
              d.x() / 0.8, d2.x() / 0.8);
}

TEST(RomPlanner, ClosedLoopLipTurnsAtTheCommandedRate) {
  RomPlanner planner(lip(2));
  PlannerCommand cmd;
  cmd.vx = 0.5;
  cmd.turning_rate = 0.3;
  const double dt = 0.02, duration = 4.8;
  const WalkLog log = walk(planner, cmd, duration, dt);
  EXPECT_EQ(log.failures, 0);
  const int n = static_cast<int>(log.t.size());
  const int cycle = static_cast<int>(std::lround(0.8 / dt));
  // Heading rate over the last cycle; the walking direction turns at the same rate and stays
  // close to the heading of the stance foot (ψ_j is the path direction at the start of stride j,
  // so over strides 6–7 the path's mean direction is about ψ_7).
  const double rate = (log.heading[n - 1] - log.heading[n - 1 - cycle]) / 0.8;
  EXPECT_NEAR(rate, 0.3, 0.02);
  auto direction = [&](int end) {
    const Eigen::Vector3d d = log.com[end] - log.com[end - cycle];
    return std::atan2(d.y(), d.x());
  };
  const Eigen::Vector3d d = log.com[n - 1] - log.com[n - 1 - cycle];
  const double dir = direction(n - 1), dir_before = direction(n - 1 - cycle);
  EXPECT_NEAR(std::remainder(dir - dir_before, 2 * M_PI) / 0.8, 0.3, 0.03);
  EXPECT_NEAR(std::remainder(dir - log.heading[n - 1], 2 * M_PI), 0.0, 0.15);
  EXPECT_NEAR(d.head<2>().norm() / 0.8, 0.5, 0.05);
  std::printf("turning: heading rate %.3f rad/s, direction rate %.3f rad/s, direction - heading %.3f rad, speed %.3f m/s\n",
              rate, std::remainder(dir - dir_before, 2 * M_PI) / 0.8, std::remainder(dir - log.heading[n - 1], 2 * M_PI),
              d.head<2>().norm() / 0.8);
}

TEST(RomPlanner, OptionsFromJson) {
  const RomPlannerOptions o = RomPlannerOptions::from_json(
      {{"n_strides", 3}, {"stride_duration", 0.35}, {"com_min", {-0.3, -0.4, 0.6}}, {"solver_options", {{"max_iter", 50}}}});
  EXPECT_EQ(o.n_strides, 3);
  EXPECT_DOUBLE_EQ(o.stride_duration, 0.35);
  EXPECT_DOUBLE_EQ(o.com_min[2], 0.6);
  EXPECT_EQ(o.solver_options["max_iter"], 50);
  EXPECT_DOUBLE_EQ(o.solver_options["tol"].get<double>(), 1e-2);  // defaults kept
  EXPECT_THROW(RomPlannerOptions::from_json({{"n_strdes", 3}}), InputError);
  EXPECT_THROW(RomPlannerOptions::from_json({{"w_goal", "big"}}), InputError);
  RomPlannerOptions bad;
  bad.min_step_width = 1.0;
  EXPECT_THROW(RomPlanner(lip(0), bad), InputError);
}

// lateral_dynamics "lip": the planner's ROM keeps the trained x and z rows of g and predicts the
// untracked lateral output with the LIP's g·y2/y3; "rom" (the default) keeps the ROM as it is.
TEST(RomPlanner, LipLateralDynamicsReplacesOnlyTheLateralRow) {
  const rom::Rom trained = lip(2, 0.3, 7);
  const rom::Rom r = RomPlanner::with_lip_lateral_dynamics(trained);
  EXPECT_EQ(r.n_phi_d(), trained.n_phi_d() + 2);
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> U(-0.4, 0.4);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd y(3), yd(3);
    y << U(gen), U(gen), 0.9 + U(gen);
    yd << U(gen), U(gen), U(gen);
    const Eigen::VectorXd a = trained.ydd(y, yd, Eigen::VectorXd()), b = r.ydd(y, yd, Eigen::VectorXd());
    EXPECT_NEAR(b[0], a[0], 1e-12);
    EXPECT_NEAR(b[2], a[2], 1e-12);
    EXPECT_NEAR(b[1], kG * y[1] / y[2], 1e-12);
    EXPECT_GT(std::abs(a[1] - b[1]), 1e-6);  // the trained row was not the LIP's
  }
  // the planner's problem sees the replaced row; the option is parsed and checked
  RomPlannerOptions o = RomPlannerOptions::from_json({{"lateral_dynamics", "lip"}});
  EXPECT_EQ(o.lateral_dynamics, "lip");
  EXPECT_EQ(RomPlannerOptions{}.lateral_dynamics, "rom");
  RomPlanner with_lip(trained, o), as_trained(trained);
  Eigen::VectorXd z(6);
  z << 0.05, -0.08, 0.85, 0.3, 0.2, -0.1;
  EXPECT_NEAR(with_lip.problem().dynamics(z)[1], kG * z[1] / z[2], 1e-12);
  EXPECT_NEAR(with_lip.problem().dynamics(z)[0], as_trained.problem().dynamics(z)[0], 1e-12);
  EXPECT_NEAR(as_trained.problem().dynamics(z)[1], trained.ydd(z.head(3), z.tail(3), Eigen::VectorXd())[1], 1e-12);
  const PlannerResult res = with_lip.plan(standing_input());
  EXPECT_TRUE(res.ok()) << res.message;
  for (const nlohmann::json& bad_value : {nlohmann::json(1), nlohmann::json("pendulum")})
    try {
      RomPlannerOptions::from_json({{"lateral_dynamics", bad_value}}, "rom_mpc/planner");
      ADD_FAILURE() << "no error for " << bad_value;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("rom_mpc/planner/lateral_dynamics"), std::string::npos) << e.what();
    }
  RomPlannerOptions bad;
  bad.lateral_dynamics = "pendulum";
  try {
    RomPlanner p(trained, bad);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("lateral_dynamics"), std::string::npos) << e.what();
  }
}

// On an incline the footsteps land on the ground: after each touchdown the CoM is lower above
// the new stance foot by the step's rise (uphill) — on flat ground the height carries over.
TEST(RomPlanner, TouchdownOnAnInclineLowersTheCoMByTheStepsRise) {
  for (double heading : {0.0, 0.6}) {
    RomPlanner planner(lip(0));
    PlannerInput in = standing_input();
    in.stance_heading = heading;
    in.time_in_stride = 0.1;
    in.z0 << -0.05, -0.05, 0.9, 0.4, 0.05, 0.0;
    const Eigen::Vector2d grad(0.3 * std::cos(heading), 0.3 * std::sin(heading));  // rising along the heading
    in.ground_gradient = grad;
    const PlannerResult r = planner.plan(in);
    ASSERT_TRUE(r.ok()) << r.message;
    const RomPlan& plan = planner.plan();
    for (size_t j = 0; j + 1 < plan.strides.size(); ++j) {
      const auto& a = plan.strides[j];
      const auto& b = plan.strides[j + 1];
      const Eigen::Vector2d step_world = (b.foot - a.foot).head<2>();  // footsteps at the stance height
      const double rise = grad.dot(step_world);
      EXPECT_GT(step_world.dot(grad.normalized()), 0.05);  // walking uphill
      EXPECT_NEAR(b.z(2, 0), a.z(2, a.z.cols() - 1) - rise, 1e-3) << "heading " << heading << " stride " << j;
    }
  }
  PlannerInput bad = standing_input();
  bad.ground_gradient = Eigen::Vector2d(NAN, 0);
  RomPlanner p(lip(0));
  EXPECT_EQ(p.plan(bad).status, PlanStatus::kBadInput);
}

TEST(RomPlanner, FourthOrderBasisAndThreeStrides) {
  RomPlannerOptions o;
  o.n_strides = 3;
  RomPlanner planner(lip(4), o);
  PlannerInput in = standing_input();
  in.z0 << 0.0, -0.05, 0.9, 0.4, 0.1, 0.0;
  in.time_in_stride = 0.15;
  const PlannerResult r = planner.plan(in);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(planner.plan().strides.size(), 3u);
  EXPECT_NEAR(planner.plan().touchdown_time(), 0.25, 1e-12);
  // Re-plan 10 ms later: warm-started from the shifted plan.
  in.time += 0.01;
  in.time_in_stride += 0.01;
  in.z0.head<3>() = planner.plan().sample(in.time).y;
  in.z0.tail<3>() = planner.plan().sample(in.time).ydot;
  const PlannerResult r2 = planner.plan(in);
  ASSERT_TRUE(r2.ok()) << r2.message;
  EXPECT_TRUE(r2.warm);
  EXPECT_LE(r2.iterations, r.iterations);
}

// The default solver is the dense `sqp` plugin; Ipopt stays selectable and finds the same plan.
TEST(RomPlanner, SqpDefaultAndIpoptAgree) {
  EXPECT_EQ(RomPlannerOptions{}.solver, "sqp");
  PlannerInput in = standing_input();
  in.z0 << 0.0, -0.05, 0.9, 0.4, 0.1, 0.0;
  in.time_in_stride = 0.15;
  in.command.turning_rate = 0.3;
  RomPlanner sqp(lip(2));
  RomPlannerOptions io;
  io.solver = "ipopt";
  RomPlanner ipopt(lip(2), io);
  const PlannerResult rs = sqp.plan(in), ri = ipopt.plan(in);
  ASSERT_TRUE(rs.ok()) << rs.message;
  ASSERT_TRUE(ri.ok()) << ri.message;
  const auto fs = sqp.plan().footsteps(), fi = ipopt.plan().footsteps();
  ASSERT_EQ(fs.size(), fi.size());
  for (std::size_t j = 0; j < fs.size(); ++j) EXPECT_LT((fs[j] - fi[j]).norm(), 0.01) << "footstep " << j;
  // Both hold the dynamics rows to the shared constr_viol_tol 1e-4.
  for (const RomPlanner* p : {&sqp, &ipopt}) {
    Eigen::VectorXd g(p->problem().num_constraints());
    ASSERT_TRUE(p->problem().constraints(p->plan().x, g));
    EXPECT_LE(g.cwiseAbs().maxCoeff(), 1e-4);
  }
}

TEST(RomPlanner, ReturnedMultipliersSatisfyStationarity) {
  RomPlanner planner(lip(2));
  PlannerInput in = standing_input();
  in.z0 << 0.0, -0.05, 0.9, 0.4, 0.1, 0.0;
  in.time_in_stride = 0.15;
  ASSERT_TRUE(planner.plan(in).ok());
  const RomPlan& plan = planner.plan();
  const RomPlannerProblem& pr = planner.problem();
  Eigen::VectorXd grad(pr.num_variables());
  ASSERT_TRUE(pr.gradient(plan.x, grad));
  const Eigen::VectorXd r = grad + dense_jacobian(pr, plan.x).transpose() * plan.lambda_g + plan.lambda_x;
  Eigen::Index i;
  const double worst = r.cwiseAbs().maxCoeff(&i);
  EXPECT_LT(worst, 1e-3) << "at variable " << i;
  // Re-planning the same input from its own solution: the solver accepts the start at iteration 0.
  const PlannerResult again = planner.plan(in);
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(again.warm);
  EXPECT_EQ(again.iterations, 0);
  PlannerInput later = in;
  later.time += 0.01;
  later.time_in_stride += 0.01;
  later.z0.head<3>() = planner.plan().sample(later.time).y;
  later.z0.tail<3>() = planner.plan().sample(later.time).ydot;
  const PlannerResult shifted = planner.plan(later);
  ASSERT_TRUE(shifted.ok());
  // the converged plan, shifted 10 ms along itself, is a warm start next to the optimum: what this
  // protects is that the warm start is used and kept (a bound, not a count, so that another
  // BLAS's rounding may cost an iteration more)
  EXPECT_LE(shifted.iterations, 2);
}

// The first stride's states follow from the measured state alone: a measured state whose motion
// leaves the position box before the first touchdown (here the LIP's CoM passes x = 0.4 m ahead
// of the stance foot) still gets a plan; from the first touchdown on, the box holds.
TEST(RomPlanner, FirstStrideIsNotBoundedByThePositionBox) {
  RomPlanner planner(lip(2));
  PlannerInput in = standing_input();
  in.time_in_stride = 0.2;  // 0.2 s to the touchdown
  in.z0 << 0.3, -0.05, 0.9, 0.3, 0.1, 0.0;
  ASSERT_GT(lip_x(0.3, 0.3, 0.9, 0.2), 0.42);  // the open-loop CoM passes the box's 0.4 m
  const PlannerResult r = planner.plan(in);
  ASSERT_TRUE(r.ok()) << r.message;
  const RomPlan& plan = planner.plan();
  const RomPlan::Stride& s0 = plan.strides[0];
  EXPECT_GT(s0.z(0, s0.z.cols() - 1), 0.42);  // the plan follows the LIP through the touchdown
  const RomPlannerProblem& pr = planner.problem();
  Eigen::VectorXd xl(pr.num_variables()), xu(pr.num_variables()), gl(pr.num_constraints()), gu(pr.num_constraints());
  pr.bounds(xl, xu, gl, gu);
  const RomPlannerOptions o;
  for (int k = 1; k < pr.knots_per_stride(); ++k)
    for (int d = 0; d < 3; ++d) {
      EXPECT_LE(xl[pr.knot(0, k) + d], -optim::kNlpInfinity);  // stride 0: no position box
      EXPECT_DOUBLE_EQ(xu[pr.knot(0, k) + 3 + d], o.max_speed);  // the speed bound stays
      EXPECT_DOUBLE_EQ(xu[pr.knot(1, k) + d], o.com_max[d]);     // stride 1: the box
    }
  for (int d = 0; d < 3; ++d) EXPECT_DOUBLE_EQ(xl[pr.midpoint(0, 0) + d], -optim::kNlpInfinity);
  // the state after the first touchdown is inside the box
  for (int d = 0; d < 3; ++d) {
    EXPECT_GE(plan.strides[1].z(d, 0), o.com_min[d] - 1e-6);
    EXPECT_LE(plan.strides[1].z(d, 0), o.com_max[d] + 1e-6);
  }
}

namespace {

/// The LIP's periodic orbit as a one-gait library: stride T at height z, speed v, step width W
/// (left support: the CoM passes right of the foot), x = A sinh ω(t − T/2), y = B cosh ω(t − T/2).
GaitLibrary lip_orbit_library(double T, double z, double v, double W, int K = 21) {
  const double w = std::sqrt(kG / z);
  const double A = v * T / (2 * std::sinh(w * T / 2)), B = -W / (2 * std::cosh(w * T / 2));
  Gait g;
  g.duration = T;
  g.y.resize(3, K);
  g.ydot.resize(3, K);
  g.yddot.resize(3, K);
  for (int k = 0; k < K; ++k) {
    const double s = w * (k * T / (K - 1) - T / 2);
    g.y.col(k) << A * std::sinh(s), B * std::cosh(s), z;
    g.ydot.col(k) << A * w * std::cosh(s), B * w * std::sinh(s), 0.0;
    g.yddot.col(k) << A * w * w * std::sinh(s), B * w * w * std::cosh(s), 0.0;
  }
  g.step = Eigen::Vector2d(v * T, -W);
  return GaitLibrary({}, {g});
}

}  // namespace

TEST(RomPlanner, GaitRegularizationPlansTheGaitItIsGiven) {
  // The LIP's periodic orbit at 0.5 m/s with 0.3 m wide steps (the command's terminal target is
  // half of min_step_width 0.1 instead): from the orbit's start, the planner regularized toward
  // it plans that orbit; regularized toward the command it plans narrower steps.
  const double T = 0.4, z = 0.9, v = 0.5, W = 0.3;
  auto lib = std::make_shared<GaitLibrary>(lip_orbit_library(T, z, v, W));
  Eigen::Vector3d y0, yd0;
  lib->gaits()[0].sample(0.0, y0, yd0);
  PlannerInput in = standing_input();
  in.z0 << y0, yd0;
  in.command.vx = v;
  in.command.com_height = z;
  RomPlannerOptions o;
  o.regularization = "gait";
  RomPlanner gait(lip(2), o);
  EXPECT_FALSE(gait.plan(in).ok());  // no library yet: refused, with the reason
  gait.set_gait_library(lib);
  ASSERT_TRUE(gait.uses_gaits());
  const PlannerResult r = gait.plan(in);
  ASSERT_TRUE(r.ok()) << r.message;
  o.regularization = "command";
  RomPlanner command(lip(2), o);
  command.set_gait_library(lib);
  EXPECT_FALSE(command.uses_gaits());
  ASSERT_TRUE(command.plan(in).ok());
  for (int j = 0; j < 2; ++j) {
    const RomPlan::Stride& s = gait.plan().strides[j];
    EXPECT_NEAR(s.step.x(), v * T, 5e-3) << j;
    EXPECT_NEAR(s.step.y(), -W, 5e-3) << j;
    for (int k = 0; k < 4; ++k) {
      Eigen::Vector3d y, yd;
      lib->gaits()[0].sample(k / 3.0, y, yd);
      EXPECT_LT((s.z.col(k).head<3>() - y).norm(), 5e-3) << j << " " << k;
      EXPECT_LT((s.z.col(k).tail<3>() - yd).norm(), 2e-2) << j << " " << k;
    }
  }
  EXPECT_GT(std::abs(command.plan().strides[1].step.y() + W), 0.03);
  // "auto" regularizes toward the library when there is one, toward the command without
  o.regularization = "auto";
  RomPlanner automatic(lip(2), o);
  EXPECT_FALSE(automatic.uses_gaits());
  ASSERT_TRUE(automatic.plan(in).ok());
  EXPECT_EQ(automatic.plan().x, command.plan().x);
  automatic.set_gait_library(lib);
  automatic.reset();
  ASSERT_TRUE(automatic.plan(in).ok());
  EXPECT_LT((automatic.plan().x - gait.plan().x).norm(), 1e-9);
  // a library for other strides is refused
  RomPlannerOptions fast;
  fast.stride_duration = 0.3;
  RomPlanner other(lip(2), fast);
  EXPECT_THROW(other.set_gait_library(lib), InputError);
}

TEST(RomPlanner, GaitTargetsFollowThePhaseTheTaskAndTheMirror) {
  // Two gaits along the turning rate that differ only in their steps (x: 0.1 at −1 rad/s, 0.3 at
  // +1 rad/s) and by a constant CoM offset: the targets are those gaits sampled at each knot's
  // phase of its stride, at the stride's own turning rate in ROM coordinates (mirrored in right
  // support).
  const double T = 0.4;
  GaitLibrary base = lip_orbit_library(T, 0.9, 0.5, 0.2);
  Gait slow = base.gaits()[0], fast = base.gaits()[0];
  slow.step.x() = 0.1;
  fast.step.x() = 0.3;
  fast.y.row(2).array() += 0.02;
  auto lib = std::make_shared<GaitLibrary>(std::vector<GaitLibrary::Axis>{{"turning_rate", {-1.0, 1.0}}},
                                           std::vector<Gait>{slow, fast});
  RomPlanner planner(lip(2));
  planner.set_gait_library(lib);
  PlannerInput in = standing_input();
  in.time_in_stride = 0.1;  // stride 0 covers the phases 0.25 .. 1
  in.command.turning_rate = 0.5;
  ASSERT_TRUE(planner.plan(in).ok());
  const RomPlannerParameters& p = planner.problem().parameters();
  ASSERT_EQ(p.z_ref.cols(), 2 * 4 + 1);
  ASSERT_EQ(p.step_ref.size(), 2u);
  EXPECT_NEAR(p.step_ref[0].x(), 0.25, 1e-12);  // left support: +0.5 rad/s
  EXPECT_NEAR(p.step_ref[1].x(), 0.15, 1e-12);  // right support: −0.5 rad/s in its mirror image
  const Gait g0 = lib->at([] { GaitQuery q; q.turning_rate = 0.5; return q; }());
  for (int k = 0; k < 4; ++k) {
    Eigen::Vector3d y, yd;
    g0.sample((0.1 + k * 0.3 / 3) / T, y, yd);
    EXPECT_LT((p.z_ref.col(k).head<3>() - y).norm(), 1e-12) << k;
    EXPECT_LT((p.z_ref.col(k).tail<3>() - yd).norm(), 1e-12) << k;
  }
  Eigen::Vector3d yf, ydf;
  g0.sample(0.0, yf, ydf);  // after the second touchdown: left support again
  EXPECT_LT((p.z_ref.col(8).head<3>() - yf).norm(), 1e-12);
  EXPECT_LT((p.terminal - yf.head<2>()).norm(), 1e-12);
}

TEST(RomPlanner, TouchdownVelocityChangeIsAddedAtEveryTouchdown) {
  // The impact's velocity change (ROM coordinates of the new stride) enters each touchdown row:
  // the post-touchdown velocity is the mirrored pre-touchdown one plus δ; a non-finite δ is refused.
  RomPlanner planner(lip(2));
  PlannerInput in = standing_input();
  in.z0 << -0.05, -0.1, 0.9, 0.4, 0.1, 0.0;
  in.touchdown_velocity_change = Eigen::Vector3d(-0.08, 0.03, -0.01);
  ASSERT_TRUE(planner.plan(in).ok());
  const RomPlan& plan = planner.plan();
  for (int j = 0; j < 2; ++j) {
    const RomPlan::Stride& s = plan.strides[j];
    const Eigen::VectorXd post = j + 1 < 2 ? Eigen::VectorXd(plan.strides[j + 1].z.col(0)) : plan.z_final;
    const Eigen::Vector3d pre = s.z.col(s.z.cols() - 1).tail<3>();
    // no turning: from one side's ROM coordinates into the other's the lateral axis flips
    const Eigen::Vector3d expected(pre.x() - 0.08, -pre.y() + 0.03, pre.z() - 0.01);
    EXPECT_LT((post.tail<3>() - expected).norm(), 1e-6) << j;
  }
  in.touchdown_velocity_change.x() = std::nan("");
  const PlannerResult r = planner.plan(in);
  EXPECT_EQ(r.status, PlanStatus::kBadInput);
  EXPECT_NE(r.message.find("touchdown velocity change"), std::string::npos) << r.message;
}
