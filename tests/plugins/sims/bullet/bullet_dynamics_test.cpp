// Was the btMultiBody built right? Kinematics of the contact points against the project's
// forward kinematics, and one small step in the air against the project's dynamics with the
// loop closures (mass matrix with armature, Coriolis, gravity, damping, input map).
//
// Bullet's step is semi-implicit Euler with velocity-level constraints: v⁺ = v + dt M⁻¹(τ − h + Jᵀλ)
// with J v⁺ = 0. From a state with J v = 0 and φ(q) = 0 that is v̇ from
//   [M Jᵀ; J 0] [v̇; −λ] = [τ − h; 0],
// i.e. constrained forward dynamics without the J̇ v term. The test compares with that, at a step
// of 1e-5 s so that the frame conversions of the floating base (O(dt)) do not matter.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "romopt/multibody/multibody.h"
#include "sim_test_util.h"

using romopt::terrain::Terrain;
using namespace romopt::sim::testing;
namespace mb = romopt::multibody;

namespace {

/// A state in the air that satisfies the loop closures: the standing pose lifted 2 m with a
/// random base orientation, the joints outside the closed chains (hip roll/yaw/pitch, toe)
/// perturbed, v random and projected onto J_loop v = 0.
void random_air_state(const romopt::robot::Robot& robot, unsigned seed, Eigen::VectorXd& q, Eigen::VectorXd& v) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const auto& s = robot.spec();
  q = robot.standing_pose();
  const bool floating = s.base_type == romopt::robot::BaseType::kFloating;
  if (floating) {
    q[0] = U(rng);
    q[1] = U(rng);
    q[2] = 3.0;
    Eigen::Quaterniond r(Eigen::Vector4d(U(rng), U(rng), U(rng), U(rng)).normalized());
    q.segment<4>(3) << r.x(), r.y(), r.z(), r.w();
  } else {
    q[0] = U(rng);
    q[1] = 3.0;
    q[2] = 0.5 * U(rng);
  }
  for (const auto& j : s.joints) {
    if (j.v_index < s.base_nv) continue;
    const bool in_loop = j.name.find("knee") != std::string::npos || j.name.find("ankle") != std::string::npos;
    if (in_loop && !s.loop_closures.empty()) continue;
    q[j.q_index] = std::clamp(q[j.q_index] + 0.15 * U(rng), j.lower + 0.05, j.upper - 0.05);
  }
  v.resize(s.nv);
  for (int k = 0; k < s.nv; ++k) v[k] = U(rng);
  if (!s.loop_closures.empty()) {
    const auto loops = robot.loop_closure_constraints();
    mb::Data<double> d(robot.model());
    mb::ConstraintData<double> cd(robot.model(), loops);
    mb::computeConstraints<double>(robot.model(), d, loops, cd, q);
    const Eigen::MatrixXd J = cd.J;
    v -= J.transpose() * (J * J.transpose()).ldlt().solve(J * v);
  }
}

/// v̇ of Bullet's scheme from the model: KKT with the loop closures, no J̇v term.
Eigen::VectorXd model_vdot(const romopt::robot::Robot& robot, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                           const Eigen::VectorXd& tau, bool with_jdotv) {
  const auto& model = robot.model();
  mb::Data<double> d(model);
  if (robot.spec().loop_closures.empty()) return mb::forwardDynamics<double>(model, d, q, v, tau);
  const auto loops = robot.loop_closure_constraints();
  mb::ConstraintData<double> cd(model, loops);
  if (with_jdotv) {
    mb::constrainedForwardDynamics<double>(model, d, loops, cd, q, v, tau);
    return cd.ddq;
  }
  const Eigen::MatrixXd M = mb::crba<double>(model, d, q);
  const Eigen::VectorXd h = mb::bias<double>(model, d, q, v);
  mb::computeConstraints<double>(model, d, loops, cd, q);
  const int n = model.nv, m = cd.m;
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + m, n + m);
  K.topLeftCorner(n, n) = M;
  K.topRightCorner(n, m) = cd.J.transpose();
  K.bottomLeftCorner(m, n) = cd.J;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n + m);
  rhs.head(n) = tau - h;
  return K.fullPivLu().solve(rhs).head(n);
}

struct Case {
  std::string robot, solver;
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.robot << " / " << c.solver; }

class BulletDynamics : public ::testing::TestWithParam<Case> {};

}  // namespace

TEST_P(BulletDynamics, ContactPointsSitWhereTheModelPutsThem) {
  auto robot = make_robot(GetParam().robot);
  auto sim = make_sim("bullet");
  sim->load(*robot, Terrain::flat());
  const auto points = robot->spec().contact_points();
  const auto frames = robot->contact_frame_ids();
  for (unsigned seed = 0; seed < 5; ++seed) {
    Eigen::VectorXd q, v;
    random_air_state(*robot, seed, q, v);
    sim->set_state(q, v);
    mb::Data<double> d(robot->model());
    mb::forwardKinematics<double>(robot->model(), d, q);
    for (size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3d p = mb::pointPosition<double>(robot->model(), d, frames[i], points[i].point);
      EXPECT_LT((sim->state().contacts[i].position - p).norm(), 1e-12) << points[i].name;
    }
  }
}

TEST_P(BulletDynamics, OneSmallStepInTheAirMatchesTheModel) {
  auto robot = make_robot(GetParam().robot);
  const double dt = 1e-5;
  auto sim = make_sim("bullet", {{"time_step", dt}, {"solver", GetParam().solver}, {"solver_iterations", 400},
                                 {"warm_start", false}});
  sim->load(*robot, Terrain::flat());
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  double worst = 0.0, worst_jdotv = 0.0;
  for (unsigned seed = 0; seed < 10; ++seed) {
    Eigen::VectorXd q, v;
    random_air_state(*robot, seed, q, v);
    Eigen::VectorXd u(robot->nu());
    for (int i = 0; i < u.size(); ++i) u[i] = 0.3 * robot->spec().torque_limit[i] * U(rng);
    sim->set_state(q, v);
    sim->step(u);
    const Eigen::VectorXd vdot = (sim->state().v - v) / dt;
    const Eigen::VectorXd tau = robot->B() * u;
    const Eigen::VectorXd expect = model_vdot(*robot, q, v, tau, false);
    const double err = (vdot - expect).norm() / expect.norm();
    worst = std::max(worst, err);
    worst_jdotv = std::max(worst_jdotv, (vdot - model_vdot(*robot, q, v, tau, true)).norm() / expect.norm());
    // joint positions moved by dt · v⁺
    const auto& s = robot->spec();
    for (const auto& j : s.joints) {
      if (j.v_index < s.base_nv) continue;
      EXPECT_NEAR(sim->state().q[j.q_index], q[j.q_index] + dt * sim->state().v[j.v_index], 1e-12) << j.name;
    }
  }
  RecordProperty("max_relative_vdot_error", std::to_string(worst));
  std::printf("[ %s / %s ] max relative v̇ error %.2e (against full constrained FD with J̇v: %.2e)\n",
              GetParam().robot.c_str(), GetParam().solver.c_str(), worst, worst_jdotv);
  EXPECT_LT(worst, 1e-5);
}

TEST_P(BulletDynamics, WithoutArmatureTheJointInertiaDrops) {
  // the armature option is the flywheels: switched off, v̇ matches a model without armature
  auto robot = make_robot(GetParam().robot);
  if (robot->model().armature().norm() == 0.0) GTEST_SKIP() << "no armature in this robot";
  const double dt = 1e-5;
  auto sim = make_sim("bullet", {{"time_step", dt}, {"armature", false}, {"solver_iterations", 400},
                                 {"solver", GetParam().solver}, {"warm_start", false}});
  sim->load(*robot, Terrain::flat());
  Eigen::VectorXd q, v;
  random_air_state(*robot, 3, q, v);
  const Eigen::VectorXd u = 0.2 * robot->spec().torque_limit;
  sim->set_state(q, v);
  sim->step(u);
  const Eigen::VectorXd vdot = (sim->state().v - v) / dt;
  const Eigen::VectorXd with = model_vdot(*robot, q, v, robot->B() * u, false);
  EXPECT_GT((vdot - with).norm() / with.norm(), 1e-2);  // armature matters
}

INSTANTIATE_TEST_SUITE_P(Bullet, BulletDynamics,
                         ::testing::Values(Case{"cassie", "pgs"}, Case{"five_link", "pgs"}, Case{"cassie", "dantzig"}),
                         [](const auto& p) { return p.param.robot + "_" + p.param.solver; });
