// WarmStart: the move of a nearby task's solution by the nominal gait's change (base position
// and joints; the orientation kept, floating and planar bases), its JSON form, size checks, and
// that a moved start solves to the same stride as a cold one.
#include <gtest/gtest.h>

#include "romopt/common/error.h"
#include "romopt/multibody/multibody.h"
#include "romopt/plugin/registry.h"
#include "romopt/trajopt/lip_rom.h"
#include "romopt/trajopt/nominal_gait.h"
#include "romopt/trajopt/walking_solution.h"
#include "romopt/trajopt/warm_start.h"

namespace {

using namespace romopt;
using namespace romopt::trajopt;

std::shared_ptr<const robot::Robot> make_robot(const std::string& name) {
  return plugin::Registry::global().create<robot::Robot>(name);
}

Task cassie_task(double stride) {
  Task t;
  t.stride_length = stride;
  t.pelvis_height = 0.95;
  t.duration = 0.35;
  return t;
}

Task five_link_task(double stride) {
  Task t;
  t.stride_length = stride;
  t.duration = 0.4;
  return t;
}

WalkingOptions few_knots(const robot::Robot& r, int knots) {
  WalkingOptions o = WalkingOptions::defaults_for(r);
  o.knots = knots;
  return o;
}

optim::NlpResult result_of(const Eigen::VectorXd& x, int m) {
  optim::NlpResult r;
  r.x = x;
  r.lambda_g = Eigen::VectorXd::LinSpaced(m, -1.0, 1.0);
  r.lambda_x = Eigen::VectorXd::Constant(x.size(), 0.25);
  return r;
}

TEST(WarmStart, MovesBasePositionAndJointsByTheNominalChangeAndKeepsTheOrientation) {
  auto robot = make_robot("cassie");
  const WalkingOptions opt = few_knots(*robot, 6);
  Task ta = cassie_task(0.1), tb = cassie_task(0.16);
  tb.turning_rate = 0.4;  // the nominal's base orientation changes too: it must not move
  WalkingProblem a(robot, ta, opt), b(robot, tb, opt);
  const Eigen::VectorXd qa = nominal_configurations(a);
  Eigen::VectorXd qb = nominal_configurations(b);
  const auto& model = robot->model();
  const int nq = model.nq;
  ASSERT_EQ(qa.size(), 6 * nq);
  ASSERT_EQ(qb.size(), 6 * nq);
  // the new nominal's base orientation barely changes with the task: turn it by 0.2 rad about z
  // here, so that keeping the orientation is seen
  for (int k = 0; k < 6; ++k) {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(model.nv);
    v(5) = 0.2;
    qb.segment(k * nq, nq) = multibody::integrate<double>(model, qb.segment(k * nq, nq), v, 1.0);
  }
  ASSERT_GT((qb - qa).head(3).norm(), 1e-3);             // the nominals differ: base position,
  ASSERT_GT((qb - qa).segment<4>(3).norm(), 1e-2);       // orientation
  ASSERT_GT((qb - qa).segment(7, nq - 7).norm(), 1e-3);  // and joints
  // a point that is not a's nominal gait: its knots turned about z by 0.3 rad and raised 2 cm
  Eigen::VectorXd x = nominal_gait(a);
  for (const auto& k : a.layout().knots) {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(model.nv);
    v(2) = 0.02;
    v(5) = 0.3;
    x.segment(k.q.offset, nq) = multibody::integrate<double>(model, k.q.of(x), v, 1.0);
  }
  const WarmStart w = WarmStart::of(a.task(), result_of(x, a.num_constraints()), qa);
  const optim::NlpStart s = w.start_for(b, qb);
  for (size_t k = 0; k < b.layout().knots.size(); ++k) {
    const auto& kn = b.layout().knots[k];
    const Eigen::VectorXd q = kn.q.of(s.x0), q0 = kn.q.of(x);
    const Eigen::VectorXd d = qb.segment(k * nq, nq) - qa.segment(k * nq, nq);
    EXPECT_LT((q.head(3) - q0.head(3) - d.head(3)).norm(), 1e-15) << "knot " << k;            // base position
    EXPECT_EQ(q.segment<4>(3), q0.segment<4>(3)) << "knot " << k;                             // orientation kept
    EXPECT_LT((q.tail(nq - 7) - q0.tail(nq - 7) - d.tail(nq - 7)).norm(), 1e-15) << "knot " << k;  // joints
    // everything else at the knot is kept
    EXPECT_EQ(kn.v.of(s.x0), kn.v.of(x));
    EXPECT_EQ(kn.u.of(s.x0), kn.u.of(x));
    EXPECT_EQ(kn.lambda.of(s.x0), kn.lambda.of(x));
  }
  EXPECT_EQ(s.lambda_g, w.lambda_g);
  EXPECT_EQ(s.lambda_x, w.lambda_x);
}

TEST(WarmStart, PlanarBaseKeepsItsPitch) {
  auto robot = make_robot("five_link");
  const WalkingOptions opt = few_knots(*robot, 6);
  const Task ta = five_link_task(0.2), tb = five_link_task(0.3);
  WalkingProblem a(robot, ta, opt), b(robot, tb, opt);
  const Eigen::VectorXd qa = nominal_configurations(a), qb = nominal_configurations(b);
  const Eigen::VectorXd x = nominal_gait(a);
  const optim::NlpStart s = WarmStart::of(ta, result_of(x, a.num_constraints()), qa).start_for(b, qb);
  const int nq = robot->model().nq;  // x, z, pitch, joints
  ASSERT_EQ(nq, 7);
  for (size_t k = 0; k < b.layout().knots.size(); ++k) {
    const Eigen::VectorXd q = b.layout().knots[k].q.of(s.x0), q0 = a.layout().knots[k].q.of(x);
    const Eigen::VectorXd d = qb.segment(k * nq, nq) - qa.segment(k * nq, nq);
    EXPECT_LT((q.head(2) - q0.head(2) - d.head(2)).norm(), 1e-15) << "knot " << k;
    EXPECT_EQ(q(2), q0(2)) << "knot " << k;
    EXPECT_LT((q.tail(4) - q0.tail(4) - d.tail(4)).norm(), 1e-15) << "knot " << k;
  }
}

TEST(WarmStart, UnmovedWithoutBothNominalsAndSameTaskIsTheIdentity) {
  auto robot = make_robot("five_link");
  const WalkingOptions opt = few_knots(*robot, 6);
  const Task t = five_link_task(0.25);
  WalkingProblem p(robot, t, opt);
  const Eigen::VectorXd x = nominal_gait(p) + Eigen::VectorXd::Constant(p.num_variables(), 1e-3);
  const Eigen::VectorXd q = nominal_configurations(p);
  const WarmStart kept = WarmStart::of(t, result_of(x, p.num_constraints()), Eigen::VectorXd());
  EXPECT_EQ(kept.start_for(p, q).x0, x);  // no nominal kept: not moved
  const WarmStart w = WarmStart::of(t, result_of(x, p.num_constraints()), q);
  EXPECT_EQ(w.start_for(p).x0, x);  // no nominal given: not moved
  EXPECT_LT((w.start_for(p, q).x0 - x).norm(), 1e-14);  // the same task: moved by nothing
}

TEST(WarmStart, NominalGaitGivesTheColdStartAndItsConfigurations) {
  auto robot = make_robot("five_link");
  WalkingProblem p(robot, five_link_task(0.25), few_knots(*robot, 6));
  NominalGait nominal(p);
  const Eigen::VectorXd& q = nominal.configurations();
  const Eigen::VectorXd& x = nominal.x();
  EXPECT_EQ(x, nominal_gait(p));
  EXPECT_EQ(q, knot_configurations(p, x));
  EXPECT_EQ(nominal_configurations(p), q);
}

TEST(WarmStart, JsonRoundTripAndSizeChecks) {
  auto robot = make_robot("five_link");
  const WalkingOptions opt = few_knots(*robot, 6);
  const Task t = five_link_task(0.2);
  WalkingProblem p(robot, t, opt);
  const WarmStart w = WarmStart::of(t, result_of(nominal_gait(p), p.num_constraints()), nominal_configurations(p));
  const WarmStart r = WarmStart::from_json(nlohmann::json::parse(w.to_json().dump()), "test");
  EXPECT_EQ(r.x, w.x);
  EXPECT_EQ(r.lambda_g, w.lambda_g);
  EXPECT_EQ(r.lambda_x, w.lambda_x);
  EXPECT_EQ(r.nominal_q, w.nominal_q);
  EXPECT_EQ(r.task.to_json(), w.task.to_json());
  nlohmann::json old = w.to_json();  // written before nominal_q existed: read, not moved
  old.erase("nominal_q");
  EXPECT_EQ(WarmStart::from_json(old, "test").nominal_q.size(), 0);
  // a point of another layout (more knots) does not fit, and says so
  WalkingProblem other(robot, t, few_knots(*robot, 8));
  EXPECT_FALSE(w.fits(other));
  EXPECT_THROW(w.start_for(other), InputError);
  // a nominal of the wrong size is ignored (not moved), not read out of bounds
  EXPECT_EQ(w.start_for(p, Eigen::VectorXd::Zero(3)).x0, w.x);
}

TEST(WarmStart, MovedStartSolvesToTheColdStartsStride) {
  // Cassie R2, 8 knots: a solution of stride 0.10 m moved to stride 0.15 m ends where the cold
  // start from the nominal gait ends, in fewer iterations than the unmoved start.
  auto robot = make_robot("cassie");
  const WalkingOptions opt = few_knots(*robot, 8);
  auto lip = std::make_shared<const rom::Rom>(lip_rom(*robot, {2, 2, rom::Trainable::kBoth}));
  auto solver = plugin::Registry::global().create<optim::NlpSolver>(
      "ipopt", {{"tol", 1e-6}, {"constr_viol_tol", 1e-8}, {"bound_relax_factor", 1e-10}, {"max_iter", 500}});
  WalkingProblem a(robot, cassie_task(0.10), opt, lip), b(robot, cassie_task(0.15), opt, lip);
  const WalkingSolution sa = solve_walking(a, *solver, optim::NlpStart(nominal_gait(a)));
  ASSERT_TRUE(sa.solved) << sa.result.message;
  const WalkingSolution cold = solve_walking(b, *solver, optim::NlpStart(nominal_gait(b)));
  ASSERT_TRUE(cold.solved) << cold.result.message;
  const WarmStart w = WarmStart::of(a.task(), sa.result, nominal_configurations(a));
  const WalkingSolution moved = solve_walking(b, *solver, w.start_for(b, nominal_configurations(b)));
  const WalkingSolution unmoved = solve_walking(b, *solver, w.start_for(b));
  ASSERT_TRUE(moved.solved) << moved.result.message;
  ASSERT_TRUE(unmoved.solved) << unmoved.result.message;
  EXPECT_NEAR(moved.cost, cold.cost, 1e-6 * cold.cost);
  EXPECT_LT(moved.violation.max, 1e-6);
  EXPECT_LT(moved.result.iterations, unmoved.result.iterations);
  std::printf("stride 0.10 -> 0.15 m: cold %d, unmoved %d, moved %d iterations\n", cold.result.iterations,
              unmoved.result.iterations, moved.result.iterations);
}

}  // namespace
